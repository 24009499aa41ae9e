//! docs/rapier.md's figures: the side-by-side scenes of [`crate::compare`], each drawn for
//! both controllers as an SVG line plot. `cargo run --release -p wallwheel-rapier --example
//! side_by_side` writes them into docs/figures/, and a test checks that the committed files
//! are what [`figures`] draws.

use crate::compare::{self, Sample, Which};
use std::fmt::Write as _;

/// Every figure, in docs/rapier.md's order: its file name without the extension
/// (`rapier-creep`, `rapier-braking`, `rapier-seesaw`, `rapier-jump`) and its SVG. It runs
/// those four scenes for both controllers (a few seconds in a release build); the same bytes on
/// every platform (the scenes are deterministic, and the numbers are formatted by Rust).
pub fn figures() -> Vec<(&'static str, String)> {
    // Distance (m) in the ground plane (x, z) from the trace's first sample.
    let from_start = |trace: &[Sample], s: &Sample| {
        let (dx, dz) = (s.p[0] - trace[0].p[0], s.p[2] - trace[0].p[2]);
        f64::sqrt(dx * dx + dz * dz)
    };
    let both = |points: &dyn Fn(Which) -> Vec<(f64, f64)>| -> Vec<Series<'static>> {
        Which::BOTH
            .into_iter()
            .enumerate()
            .map(|(k, w)| (w.name(), COLOUR[k], points(w)))
            .collect()
    };
    let creep = Plot {
        title: "Parked across a 15° slope, brakes on",
        x: "time (s)",
        y: "distance from the parking spot (mm)",
        series: both(&|w| {
            let (_, trace) = compare::creep(w, 15.0, 30.0);
            trace
                .iter()
                .map(|s| (s.t, from_start(&trace, s) * 1000.0))
                .collect()
        }),
    };
    let braking = Plot {
        title: "Full brakes from 15 m/s down a 10° slope",
        x: "distance (m)",
        y: "speed (m/s)",
        series: both(&|w| {
            let (_, trace) = compare::braking(w, 10.0, 15.0);
            let speed = |v: [f64; 3]| f64::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            trace
                .iter()
                .map(|s| (from_start(&trace, s), speed(s.v)))
                .collect()
        }),
    };
    let seesaw = Plot {
        title: "A seesaw only the wheels touch (hinge at z = 0)",
        x: "car z (m)",
        y: "plank tilt (°, + far end up)",
        series: both(&|w| {
            let (_, _, _, trace) = compare::seesaw_trace(w);
            trace.iter().map(|&(z, a)| (z, a.to_degrees())).collect()
        }),
    };
    let jump = Plot {
        title: "A 15° ramp 1.2 m high at z = 30 m, taken at 20 m/s",
        x: "z (m)",
        y: "centre of mass height (m)",
        series: both(&|w| {
            let (_, trace) = compare::jump(w);
            trace.iter().map(|s| (s.p[2], s.p[1])).collect()
        }),
    };
    vec![
        ("rapier-creep", creep.svg()),
        ("rapier-braking", braking.svg()),
        ("rapier-seesaw", seesaw.svg()),
        ("rapier-jump", jump.svg()),
    ]
}

/// One line of a plot: a name, a colour and its (x, y) points.
type Series<'a> = (&'a str, &'a str, Vec<(f64, f64)>);

/// A line plot.
struct Plot<'a> {
    title: &'a str,
    x: &'a str,
    y: &'a str,
    series: Vec<Series<'a>>,
}

impl Plot<'_> {
    fn svg(&self) -> String {
        let (w, h, l, r, t, b) = (640.0, 360.0, 70.0, 20.0, 40.0, 50.0);
        let pts = self.series.iter().flat_map(|s| s.2.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if y1 - y0 < 1e-9 {
            y0 -= 1.0;
            y1 += 1.0;
        }
        let pad = 0.05 * (y1 - y0);
        let (y0, y1) = (y0 - pad, y1 + pad);
        let sx = |x: f64| l + (x - x0) / (x1 - x0) * (w - l - r);
        let sy = |y: f64| h - b - (y - y0) / (y1 - y0) * (h - t - b);
        let mut s = String::new();
        let _ = write!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/><text x="{}" y="22" font-size="15" text-anchor="middle">{}</text>"#,
            w / 2.0,
            self.title
        );
        let _ = write!(
            s,
            r#"<line x1="{l}" y1="{}" x2="{}" y2="{}" stroke="black"/><line x1="{l}" y1="{t}" x2="{l}" y2="{}" stroke="black"/>"#,
            h - b,
            w - r,
            h - b,
            h - b
        );
        for k in 0..=5 {
            let fx = x0 + (x1 - x0) * k as f64 / 5.0;
            let fy = y0 + (y1 - y0) * k as f64 / 5.0;
            let _ = write!(
                s,
                r#"<text x="{:.1}" y="{}" text-anchor="middle">{}</text><text x="{}" y="{:.1}" text-anchor="end">{}</text><line x1="{l}" y1="{:.1}" x2="{}" y2="{:.1}" stroke="rgb(221,221,221)"/>"#,
                sx(fx),
                h - b + 16.0,
                tick(fx),
                l - 6.0,
                sy(fy) + 4.0,
                tick(fy),
                sy(fy),
                w - r,
                sy(fy)
            );
        }
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text><text x="16" y="{}" text-anchor="middle" transform="rotate(-90 16 {})">{}</text>"#,
            (l + w - r) / 2.0,
            h - 12.0,
            self.x,
            (t + h - b) / 2.0,
            (t + h - b) / 2.0,
            self.y
        );
        for (k, (name, colour, p)) in self.series.iter().enumerate() {
            let path: Vec<String> = p
                .iter()
                .map(|&(x, y)| format!("{:.1},{:.1}", sx(x), sy(y)))
                .collect();
            let _ = write!(
                s,
                r#"<polyline fill="none" stroke="{colour}" stroke-width="2" points="{}"/><rect x="{}" y="{}" width="14" height="4" fill="{colour}"/><text x="{}" y="{}">{name}</text>"#,
                path.join(" "),
                w - r - 150.0,
                t + 8.0 + 18.0 * k as f64,
                w - r - 130.0,
                t + 13.0 + 18.0 * k as f64
            );
        }
        s.push_str("</svg>\n");
        s
    }
}

fn tick(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    }
}

const COLOUR: [&str; 2] = ["#1f77b4", "#d62728"];
