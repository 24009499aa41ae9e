//! Writes docs/rapier.md's figures (SVG, into docs/figures/: [`wallwheel_rapier::figures`])
//! and prints the numbers of the side-by-side scenes of `wallwheel_rapier::compare` that the
//! tests assert and docs/rapier.md's table gives.
//!
//!     cargo run --release -p wallwheel-rapier --example side_by_side [-- OUT_DIR]

use wallwheel_rapier::compare::{self, Which};

fn main() {
    // docs/figures of the repository, wherever it is run from.
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/figures").into());
    std::fs::create_dir_all(&out).expect("output folder");
    for (name, svg) in wallwheel_rapier::figures::figures() {
        let path = format!("{out}/{name}.svg");
        std::fs::write(&path, svg).expect("figure written");
        println!("wrote {path}");
    }
    for w in Which::BOTH {
        let (d, _) = compare::creep(w, 15.0, 30.0);
        println!("creep on 15° for 30 s, {}: {:.3} mm", w.name(), d * 1000.0);
        let (r, _) = compare::braking(w, 10.0, 15.0);
        println!("braking from 15 m/s down 10°, {}: {:?} (m, s)", w.name(), r);
        let (a, lo, hi, _) = compare::seesaw_trace(w);
        println!(
            "seesaw, {}: start {:.2}°, range {:.2}° .. {:.2}°",
            w.name(),
            a.to_degrees(),
            lo.to_degrees(),
            hi.to_degrees()
        );
        let (r, _) = compare::jump(w);
        println!(
            "jump, {}: takeoff z {:.2} m, landing z {:.2} m ({:.2} m flown), {:.2} s in the air, pitch after landing ≤ {:.3} rad, upright {}",
            w.name(),
            r.0,
            r.1,
            r.1 - r.0,
            r.2,
            r.3,
            r.4
        );
    }
    for w in Which::BOTH {
        let p = compare::plank_on_ice(w);
        let (moved, car_v, crate_v) = compare::push_crate(w);
        let (slid, on) = compare::platform(w);
        println!(
            "{}: plank on ice: car {:.2} m/s, plank {:.2} m/s, momentum {:.1} of the car's {:.1} kg·m/s; crate moved {:.2} m (car {:.2}, crate {:.2} m/s); platform: slid {:.2} m, on it {}",
            w.name(),
            p.car_v,
            p.plank_v,
            p.total_p,
            p.car_p,
            moved,
            car_v,
            crate_v,
            slid,
            on
        );
    }
}
