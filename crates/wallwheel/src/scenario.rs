//! Scenario files: one car, a terrain, a start and a control timeline, in TOML.
//!
//! The format is a public contract (see `docs/scenario.md`); unknown fields are errors, and every
//! error names the line and column where there is one, and the field. One parser serves the
//! runner, the tests, the benchmarks, the figures and the game.

use crate::files::{read_capped, MAX_INPUT_BYTES};
use crate::ground::load::{load_mesh_with, read_file, MeshOptions, ReadFile};
use crate::ground::{Heightfield, Plane, Surface, SurfaceKind, Terrain, World};
use crate::settings::{Controls, KeyError, Model, VehicleSettings, PRESETS};
use crate::text::{one_line, shown, shown_tail};
use crate::vehicle::{euler_angles, Placement, Vehicle, HASH_SEED};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use toml::Spanned;

/// A scenario file that could not be used: where, which field, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The file, when known (set by [`Scenario::load`]).
    pub file: Option<String>,
    /// 1-based line and column, when the error has a place in the file.
    pub line: Option<(usize, usize)>,
    /// The field, as `section.key` (e.g. `vehicle.mass`, `controls[2].t`), when there is one.
    pub field: Option<String>,
    pub message: String,
}

impl core::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}", shown_tail(file))?;
            if let Some((l, c)) = self.line {
                write!(f, ":{l}:{c}")?;
            }
            write!(f, ": ")?;
        } else if let Some((l, c)) = self.line {
            write!(f, "line {l}, column {c}: ")?;
        }
        if let Some(field) = &self.field {
            write!(f, "`{}`: ", shown(field))?;
        }
        // One line of bounded length, always: values the message quotes are cut and control
        // characters escaped.
        write!(f, "{}", one_line(&self.message))
    }
}
impl std::error::Error for ScenarioError {}

/// Where the car starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Initial {
    /// (m); the car is placed resting on the ground under (x, z); y is used only on a mesh,
    /// where the car goes on the highest surface at or below y + 2 m.
    pub position: [f64; 3],
    /// Yaw about +Y (degrees); 0 faces +Z, 90 faces +X.
    pub heading_deg: f64,
    /// Speed along the heading (m/s).
    pub speed: f64,
}

/// Controls that hold from time `t` (s) until the next point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlPoint {
    pub t: f64,
    pub controls: Controls,
}

/// Vehicle keys from before the drivetrain, still read (docs/scenario.md, "Keys from before the
/// drivetrain"): the largest drive force at the wheels, forward and in reverse (N).
const LEGACY_FORCES: [&str; 2] = ["engine_force", "reverse_force"];

/// Translate a force key from before the drivetrain: `engine_force` scales the torque curve so
/// that first gear at the curve's peak torque pushes with that force at the tyres;
/// `reverse_force` sets the reverse ratio so that reverse does (at least 0.01).
fn legacy_force(s: &mut VehicleSettings, key: &str, force: f64) {
    let d = &mut s.drivetrain;
    let r = s.body.wheel_radius;
    let peak = d.torque_curve.iter().map(|p| p[1]).fold(0.0, f64::max);
    let per_ratio = peak * d.final_drive * d.driveline_efficiency / r;
    if per_ratio <= 0.0 {
        return;
    }
    if key == "engine_force" {
        let scale = force / (per_ratio * d.gear_ratios.first().copied().unwrap_or(1.0));
        for p in &mut d.torque_curve {
            p[1] *= scale;
        }
    } else {
        d.reverse_ratio = (force / per_ratio).max(0.01);
    }
}

/// The valid range of `gravity`, for its error message.
const GRAVITY_RANGE: &str = "in [0, 100] (m/s²)";

/// A parsed, validated scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Fixed step (s), in (0, 0.1].
    pub dt: f64,
    /// Simulated time (s), in [0, 3600].
    pub duration: f64,
    pub model: Model,
    pub settings: VehicleSettings,
    pub terrain: Terrain,
    /// Gravitational acceleration along world −Y (m/s²), [0, 100]; the world's, not the car's.
    pub gravity: f64,
    pub initial: Initial,
    /// Ascending in `t`, the first at t = 0 (empty: all controls zero).
    pub controls: Vec<ControlPoint>,
}

/// One step of a run, as the runner writes it (see `docs/scenario.md` for the CSV).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub position: [f64; 3],
    pub yaw: f64,
    pub pitch: f64,
    pub roll: f64,
    pub velocity: [f64; 3],
    pub speed: f64,
    pub yaw_rate: f64,
    pub lat_speed: f64,
    pub contact: [bool; 4],
    pub load: [f64; 4],
    pub sliding: [bool; 4],
    /// Engine speed (rpm), gear, clutch engagement [0, 1], the throttle after the assists
    /// [0, 1], and whether each assist acted in the step.
    pub rpm: f64,
    pub gear: i32,
    pub clutch: f64,
    pub throttle: f64,
    pub abs: bool,
    pub tcs: bool,
    pub esc: bool,
    /// Per wheel: angular velocity (rad/s), slip ratio, slip angle (rad), drive and brake
    /// torque (N·m).
    pub spin: [f64; 4],
    pub slip_ratio: [f64; 4],
    pub slip_angle: [f64; 4],
    pub drive_torque: [f64; 4],
    pub brake_torque: [f64; 4],
}

/// The CSV header, in column order.
pub fn csv_header() -> String {
    let mut h = String::from("t,x,y,z,yaw,pitch,roll,vx,vy,vz,speed,yaw_rate,lat_speed");
    for i in 0..4 {
        h.push_str(&format!(",w{i}_contact,w{i}_load,w{i}_sliding"));
    }
    // Appended with the drivetrain: the format's first 25 columns never change.
    h.push_str(",rpm,gear,clutch,throttle,abs,tcs,esc");
    for i in 0..4 {
        h.push_str(&format!(
            ",w{i}_spin,w{i}_slip_ratio,w{i}_slip_angle,w{i}_drive_torque,w{i}_brake_torque"
        ));
    }
    h
}

impl Sample {
    /// Read the car's state after a step.
    pub fn of(v: &Vehicle) -> Sample {
        let b = v.body();
        let (yaw, pitch, roll) = euler_angles(b.orientation);
        let (left, up, _) = b.axes_ws();
        let tl = v.telemetry();
        let car = v.vehicle_telemetry();
        Sample {
            t: v.state().time,
            position: b.position_ws.to_array(),
            yaw,
            pitch,
            roll,
            velocity: b.velocity_ws.to_array(),
            speed: b.velocity_ws.length(),
            yaw_rate: b.angular_velocity_ws.dot(up),
            lat_speed: b.velocity_ws.dot(left),
            contact: tl.map(|w| w.in_contact),
            load: tl.map(|w| w.load),
            sliding: tl.map(|w| w.sliding),
            rpm: car.engine_rpm,
            gear: car.gear,
            clutch: car.clutch,
            throttle: car.throttle,
            abs: car.abs,
            tcs: car.tcs,
            esc: car.esc,
            spin: tl.map(|w| w.angular_velocity),
            slip_ratio: tl.map(|w| w.slip_ratio),
            slip_angle: tl.map(|w| w.slip_angle),
            drive_torque: tl.map(|w| w.drive_torque),
            brake_torque: tl.map(|w| w.brake_torque),
        }
    }

    /// One CSV row (no newline), numbers in Rust's shortest round-trip form.
    pub fn csv_row(&self) -> String {
        let p = self.position;
        let v = self.velocity;
        let mut r = format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.t,
            p[0],
            p[1],
            p[2],
            self.yaw,
            self.pitch,
            self.roll,
            v[0],
            v[1],
            v[2],
            self.speed,
            self.yaw_rate,
            self.lat_speed
        );
        for i in 0..4 {
            r.push_str(&format!(
                ",{},{},{}",
                self.contact[i] as u8, self.load[i], self.sliding[i] as u8
            ));
        }
        r.push_str(&format!(
            ",{},{},{},{},{},{},{}",
            self.rpm,
            self.gear,
            self.clutch,
            self.throttle,
            self.abs as u8,
            self.tcs as u8,
            self.esc as u8
        ));
        for i in 0..4 {
            r.push_str(&format!(
                ",{},{},{},{},{}",
                self.spin[i],
                self.slip_ratio[i],
                self.slip_angle[i],
                self.drive_torque[i],
                self.brake_torque[i]
            ));
        }
        r
    }
}

/// What a whole run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    pub steps: u64,
    pub final_sample: Sample,
    /// Path length of the centre of mass (m).
    pub distance: f64,
    /// Largest |lat_speed| over the run (m/s).
    pub max_lat_speed: f64,
    /// FNV-1a 64 of the bit patterns of the whole state at the start and after every step.
    pub hash: u64,
}

impl Scenario {
    /// Read and validate a scenario file of at most [`MAX_INPUT_BYTES`] (64 MiB).
    pub fn load(path: &std::path::Path) -> Result<Scenario, ScenarioError> {
        let name = path.display().to_string();
        let with_file = |mut e: ScenarioError| {
            e.file = Some(name.clone());
            e
        };
        let bytes = read_capped(path, MAX_INPUT_BYTES).map_err(|e| {
            with_file(ScenarioError {
                file: None,
                line: None,
                field: None,
                message: e.to_string(),
            })
        })?;
        let src = String::from_utf8(bytes).map_err(|e| {
            with_file(ScenarioError {
                file: None,
                line: None,
                field: None,
                message: format!(
                    "not a text file: invalid UTF-8 at byte {}",
                    e.utf8_error().valid_up_to()
                ),
            })
        })?;
        Scenario::parse_with(&src, path.parent(), &read_file).map_err(with_file)
    }

    /// Parse and validate scenario text. A mesh terrain's `path` is taken relative to the
    /// current folder.
    pub fn parse(src: &str) -> Result<Scenario, ScenarioError> {
        Scenario::parse_with(src, None, &read_file)
    }

    /// Parse and validate scenario text whose mesh terrain's `path` is relative to `folder`
    /// (`None`: as written), its files read with `read` (from disk, or from memory in a
    /// browser).
    pub fn parse_with(
        src: &str,
        folder: Option<&Path>,
        read: ReadFile,
    ) -> Result<Scenario, ScenarioError> {
        // The TOML parser needs about 200 bytes per value: bound the values before it runs.
        let values = value_bound(src);
        if values > MAX_VALUES {
            return Err(ScenarioError {
                file: None,
                line: None,
                field: None,
                message: format!(
                    "too many values: up to {values} (counting `,` `=` `[` `{{` and key dots), at most {MAX_VALUES}; a heightfield has at most {MAX_HEIGHTS} heights"
                ),
            });
        }
        let raw: RawScenario = toml::from_str(src).map_err(|e| toml_error(src, &e))?;
        let cx = Cx { src, folder, read };
        let dt = cx.number(&raw.dt, "dt", |v| v > 0.0 && v <= 0.1, "in (0, 0.1] (s)")?;
        let duration = cx.number(
            &raw.duration,
            "duration",
            |v| (0.0..=3600.0).contains(&v),
            "in [0, 3600] (s)",
        )?;
        if duration / dt > 1e8 {
            return Err(cx.err(
                raw.duration.span(),
                "duration",
                format!("duration / dt = {} steps: at most 1e8", duration / dt),
            ));
        }
        let model = match &raw.model {
            None => Model::Default,
            Some(m) => Model::from_name(m.get_ref()).ok_or_else(|| {
                cx.err(
                    m.span(),
                    "model",
                    format!(
                        "unknown model \"{}\": expected one of {}",
                        shown(m.get_ref()),
                        Model::ALL.map(|m| format!("\"{}\"", m.name())).join(", ")
                    ),
                )
            })?,
        };
        let (settings, old_gravity) = cx.vehicle(raw.vehicle.unwrap_or_default())?;
        // `gravity` is the world's; scenario files from before it moved there set it under
        // `[vehicle]`, which still works.
        let in_range = |v: f64| (0.0..=100.0).contains(&v);
        let gravity = match (&raw.gravity, old_gravity) {
            (Some(_), Some(old)) => {
                return Err(cx.err(
                    old.span(),
                    "vehicle.gravity",
                    "gravity is set twice: keep the top-level `gravity` and remove this one".into(),
                ))
            }
            (Some(g), None) => cx.number(g, "gravity", in_range, GRAVITY_RANGE)?,
            (None, Some(old)) => {
                let g = match old.get_ref() {
                    toml::Value::Float(x) => *x,
                    toml::Value::Integer(i) => *i as f64,
                    other => {
                        return Err(cx.err(
                            old.span(),
                            "vehicle.gravity",
                            format!("invalid type: {}, expected a number", other.type_str()),
                        ))
                    }
                };
                let g = Spanned::new(old.span(), g);
                cx.number(&g, "vehicle.gravity", in_range, GRAVITY_RANGE)?
            }
            (None, None) => crate::ground::STANDARD_GRAVITY,
        };
        let terrain = cx.terrain(raw.terrain)?;
        let initial = cx.initial(raw.initial)?;
        let controls = cx.controls(raw.controls)?;
        Ok(Scenario {
            dt,
            duration,
            model,
            settings,
            terrain,
            gravity,
            initial,
            controls,
        })
    }

    /// The world the car drives in: the terrain with the scenario's gravity.
    pub fn world(&self) -> World<&Terrain> {
        World {
            ground: &self.terrain,
            gravity: self.gravity,
        }
    }

    /// Number of steps: duration / dt, rounded to the nearest whole step.
    pub fn steps(&self) -> u64 {
        libm::round(self.duration / self.dt) as u64
    }

    /// The controls in force at time `t` (s): the last point with `t_i ≤ t` (1 ns tolerance).
    pub fn controls_at(&self, t: f64) -> Controls {
        let k = self.controls.partition_point(|p| p.t <= t + 1e-9);
        if k == 0 {
            Controls::default()
        } else {
            self.controls[k - 1].controls
        }
    }

    /// The car, placed at the start.
    pub fn vehicle(&self) -> Result<Vehicle, ScenarioError> {
        let err = |field: &str, message: String| ScenarioError {
            file: None,
            line: None,
            field: Some(field.into()),
            message,
        };
        let mut v = Vehicle::new(self.settings.clone(), self.model)
            .map_err(|e| err(&format!("vehicle.{}", e.field), e.to_string()))?;
        let p = self.initial.position;
        let at = Placement::at(p[0], p[2])
            .facing(self.initial.heading_deg.to_radians())
            .moving(self.initial.speed);
        // On a mesh the start's y picks the surface (on a bridge or under it): the highest at
        // or below y + 2 m. Every other kind has one surface under (x, z).
        let at = match self.terrain {
            Terrain::Mesh(_) => at.below(p[1]),
            _ => at,
        };
        v.place(&self.world(), at)
            .map_err(|e| err("initial.position", e.to_string()))?;
        Ok(v)
    }

    /// Run the whole scenario, calling `each` after every step.
    pub fn run(&self, mut each: impl FnMut(&Vehicle)) -> Result<RunSummary, ScenarioError> {
        self.run_while(|v| {
            each(v);
            true
        })
    }

    /// Run the scenario, calling `each` after every step, until it returns false (a writer
    /// that failed stops the run at once); the summary then covers the steps run.
    pub fn run_while(
        &self,
        mut each: impl FnMut(&Vehicle) -> bool,
    ) -> Result<RunSummary, ScenarioError> {
        let mut v = self.vehicle()?;
        let mut hash = HASH_SEED;
        v.state().hash_into(&mut hash);
        let mut steps = self.steps();
        let mut distance = 0.0;
        let mut max_lat: f64 = 0.0;
        let mut last = v.body().position_ws;
        for k in 0..steps {
            let c = self.controls_at(k as f64 * self.dt);
            v.step(&self.world(), &c, self.dt)
                .map_err(|e| ScenarioError {
                    file: None,
                    line: None,
                    field: None,
                    message: format!("step {k}: {e}"),
                })?;
            v.state().hash_into(&mut hash);
            let p = v.body().position_ws;
            distance += (p - last).length();
            last = p;
            let (left, _, _) = v.body().axes_ws();
            max_lat = max_lat.max(libm::fabs(v.body().velocity_ws.dot(left)));
            if !each(&v) {
                steps = k + 1;
                break;
            }
        }
        Ok(RunSummary {
            steps,
            final_sample: Sample::of(&v),
            distance,
            max_lat_speed: max_lat,
            hash,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Parsing

/// The most heights a `heightfield` terrain may list: 2^22 = 4 194 304 (2048 × 2048). The
/// TOML parser needs about 200 bytes per number (863 MB peak for this many), so the limit is on
/// what a file may make the parser hold, not on the grid (builders go to 4096 × 4096).
pub const MAX_HEIGHTS: usize = 1 << 22;

/// The most values a scenario file may hold, counted (from above) by [`value_bound`] before
/// the TOML parser runs: the heights of the largest heightfield and 65 536 more.
pub const MAX_VALUES: usize = MAX_HEIGHTS + (1 << 16);

/// An upper bound on the number of TOML keys, values and tables in `src`, from its bytes
/// alone, in one pass and without allocating: every array element but an array's last is
/// followed by `,`; every key has `=`, a table header, or a dot (in a dotted key); arrays,
/// table headers and inline tables open with `[` and `{`. Dots inside numbers (`0.5`) are not
/// counted; separators in strings and comments are, which only makes the bound larger.
pub fn value_bound(src: &str) -> usize {
    let mut n = 1;
    // Whether the previous byte is in a run of digits that began where a number may begin.
    let mut number = false;
    let mut prev = b'\n';
    for &b in src.as_bytes() {
        match b {
            // An element, an inline table.
            b',' | b'{' => n += 1,
            // A key and its value (a pair needs about 500 bytes in the parser: three units).
            b'=' => n += 3,
            // An array and its last element, or a table and its key.
            b'[' => n += 2,
            // A key of a dotted key (its implicit table).
            b'.' if !number => n += 1,
            _ => {}
        }
        let digit = b.is_ascii_digit() || b == b'_';
        number = if digit && !(prev.is_ascii_digit() || prev == b'_') {
            matches!(
                prev,
                b' ' | b'\t' | b'\n' | b'\r' | b'=' | b',' | b'[' | b'+' | b'-'
            )
        } else {
            digit && number
        };
        prev = b;
    }
    n
}

type Table = BTreeMap<Spanned<String>, Spanned<toml::Value>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    dt: Spanned<f64>,
    duration: Spanned<f64>,
    model: Option<Spanned<String>>,
    gravity: Option<Spanned<f64>>,
    vehicle: Option<Table>,
    terrain: Option<Table>,
    initial: Option<RawInitial>,
    #[serde(default)]
    controls: Vec<RawControl>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    position: Option<Spanned<[f64; 3]>>,
    heading_deg: Option<Spanned<f64>>,
    speed: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawControl {
    t: Spanned<f64>,
    throttle: Option<Spanned<f64>>,
    brake: Option<Spanned<f64>>,
    steer: Option<Spanned<f64>>,
    handbrake: Option<bool>,
    reverse: Option<bool>,
    clutch: Option<Spanned<f64>>,
    shift_up: Option<bool>,
    shift_down: Option<bool>,
    abs_off: Option<bool>,
    tcs_off: Option<bool>,
    esc_off: Option<bool>,
}

fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let before = &src.as_bytes()[..offset];
    let line = before.iter().filter(|b| **b == b'\n').count() + 1;
    let col = offset
        - before
            .iter()
            .rposition(|b| *b == b'\n')
            .map_or(0, |p| p + 1)
        + 1;
    (line, col)
}

/// A TOML or serde error, on one line, with its place and (from the source line) its field.
fn toml_error(src: &str, e: &toml::de::Error) -> ScenarioError {
    let line = e.span().map(|s| line_col(src, s.start));
    let field = e.span().and_then(|s| {
        let start = src[..s.start.min(src.len())]
            .rfind('\n')
            .map_or(0, |p| p + 1);
        let text = src[start..].lines().next().unwrap_or("");
        let key = text.split('=').next()?.trim();
        let ok = !key.is_empty()
            && text.contains('=')
            && key
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        ok.then(|| key.to_string())
    });
    ScenarioError {
        file: None,
        line,
        field,
        message: e.message().to_string(),
    }
}

/// A TOML value as a message shows it: a string quoted and cut (see [`shown`]), a long array
/// or a table by its size, anything else as written.
fn value_shown(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("\"{}\"", shown(s)),
        toml::Value::Table(t) => format!("a table of {} keys", t.len()),
        toml::Value::Array(a) => {
            let text = v.to_string();
            if text.chars().count() <= crate::text::QUOTE_MAX {
                text
            } else {
                format!("an array of {} elements", a.len())
            }
        }
        other => other.to_string(),
    }
}

struct Cx<'a> {
    src: &'a str,
    /// Where a mesh terrain's `path` is relative to.
    folder: Option<&'a Path>,
    read: ReadFile<'a>,
}

impl Cx<'_> {
    fn err(&self, span: std::ops::Range<usize>, field: &str, message: String) -> ScenarioError {
        ScenarioError {
            file: None,
            line: Some(line_col(self.src, span.start)),
            field: Some(field.to_string()),
            message,
        }
    }

    fn number(
        &self,
        v: &Spanned<f64>,
        field: &str,
        ok: fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64, ScenarioError> {
        let x = *v.get_ref();
        if x.is_finite() && ok(x) {
            Ok(x)
        } else {
            Err(self.err(
                v.span(),
                field,
                format!("{x} is out of range: must be {expected}"),
            ))
        }
    }

    /// The car's settings, and the old place of the world's `gravity` if the table has it.
    fn vehicle(
        &self,
        table: Table,
    ) -> Result<(VehicleSettings, Option<Spanned<toml::Value>>), ScenarioError> {
        let mut base = VehicleSettings::bmw320i();
        let mut user = Vec::new();
        let mut gravity = None;
        let mut legacy = Vec::new();
        for (k, v) in table {
            if k.get_ref() == "gravity" {
                gravity = Some(v);
            } else if LEGACY_FORCES.contains(&k.get_ref().as_str()) {
                legacy.push((k, v));
            } else if k.get_ref() == "preset" {
                let name = v.get_ref().as_str().unwrap_or("");
                base = VehicleSettings::preset(name).ok_or_else(|| {
                    self.err(
                        v.span(),
                        "vehicle.preset",
                        format!(
                            "unknown preset {}: expected one of {}",
                            value_shown(v.get_ref()),
                            PRESETS.map(|p| format!("\"{p}\"")).join(", ")
                        ),
                    )
                })?;
            } else {
                user.push((k, v));
            }
        }
        let keys: Vec<(&str, &toml::Value)> = user
            .iter()
            .map(|(k, v)| (k.get_ref().as_str(), v.get_ref()))
            .collect();
        let mut settings = base.with_keys(&keys).map_err(|e| match e {
            KeyError::Unknown(key) => {
                let span = user
                    .iter()
                    .find(|(k, _)| *k.get_ref() == key)
                    .map(|(k, _)| k.span());
                self.err(
                    span.unwrap_or_default(),
                    &format!("vehicle.{key}"),
                    "unknown vehicle setting (see docs/scenario.md for the list)".into(),
                )
            }
            KeyError::Type { key, message } => {
                let span = user
                    .iter()
                    .find(|(k, _)| *k.get_ref() == key)
                    .map(|(_, v)| v.span());
                self.err(span.unwrap_or_default(), &format!("vehicle.{key}"), message)
            }
            KeyError::Together(message) => ScenarioError {
                file: None,
                line: None,
                field: Some("vehicle".into()),
                message,
            },
        })?;
        for (k, v) in &legacy {
            let field = format!("vehicle.{}", k.get_ref());
            let force = match v.get_ref() {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(i) => *i as f64,
                other => {
                    return Err(self.err(
                        v.span(),
                        &field,
                        format!("invalid type: {}, expected a number", other.type_str()),
                    ))
                }
            };
            let force = self.number(
                &Spanned::new(v.span(), force),
                &field,
                |x| (0.0..=1e6).contains(&x),
                "in [0, 1e6] (N)",
            )?;
            legacy_force(&mut settings, k.get_ref(), force);
        }
        settings.validate().map_err(|e| {
            let base_field = e.field.split('[').next().unwrap_or(e.field);
            let span = user
                .iter()
                .find(|(k, _)| k.get_ref() == base_field)
                .map(|(_, v)| v.span());
            let message = format!("{} is out of range: must be {}", e.value, e.expected);
            match span {
                Some(s) => self.err(s, &format!("vehicle.{}", e.field), message),
                None => ScenarioError {
                    file: None,
                    line: None,
                    field: Some(format!("vehicle.{}", e.field)),
                    message,
                },
            }
        })?;
        Ok((settings, gravity))
    }

    fn terrain(&self, table: Option<Table>) -> Result<Terrain, ScenarioError> {
        let Some(table) = table else {
            return Ok(Terrain::Plane(Plane::flat()));
        };
        let mut f = Fields {
            cx: self,
            map: table,
            used: Vec::new(),
        };
        let kind = f.string("kind", Some("plane"))?;
        let surface = f.surface()?;
        let terrain = match kind.as_str() {
            "plane" => {
                let slope = f.num(
                    "slope_deg",
                    Some(0.0),
                    |v| (0.0..90.0).contains(&v),
                    "in [0, 90) (degrees)",
                )?;
                Terrain::Plane(Plane::new(slope.to_radians(), surface))
            }
            "slope" => {
                let slope = f.num(
                    "slope_deg",
                    Some(0.0),
                    |v| (0.0..90.0).contains(&v),
                    "in [0, 90) (degrees)",
                )?;
                let size = f.num(
                    "size",
                    Some(200.0),
                    |v| v > 0.0 && v <= 10_000.0,
                    "in (0, 10000] (m)",
                )?;
                let cell = f.cell()?;
                Terrain::Heightfield(f.hf(Heightfield::slope(
                    size,
                    cell,
                    slope.to_radians(),
                    surface,
                ))?)
            }
            "banked-curve" => {
                let radius = f.num(
                    "radius",
                    Some(40.0),
                    |v| v > 1.0 && v <= 2000.0,
                    "in (1, 2000] (m)",
                )?;
                let width = f.num(
                    "width",
                    Some(12.0),
                    |v| v > 0.0 && v <= 100.0,
                    "in (0, 100] (m)",
                )?;
                let bank = f.num(
                    "bank_deg",
                    Some(10.0),
                    |v| (-45.0..=45.0).contains(&v),
                    "in [-45, 45] (degrees)",
                )?;
                let slope = f.num(
                    "slope_deg",
                    Some(0.0),
                    |v| (0.0..45.0).contains(&v),
                    "in [0, 45) (degrees)",
                )?;
                let cell = f.cell()?;
                Terrain::Heightfield(f.hf(Heightfield::banked_curve(
                    radius,
                    width,
                    bank.to_radians(),
                    slope.to_radians(),
                    cell,
                ))?)
            }
            "bumpy-road" => {
                let length = f.num(
                    "length",
                    Some(200.0),
                    |v| v > 0.0 && v <= 10_000.0,
                    "in (0, 10000] (m)",
                )?;
                let width = f.num(
                    "width",
                    Some(12.0),
                    |v| v > 2.0 && v <= 100.0,
                    "in (2, 100] (m)",
                )?;
                let h = f.num(
                    "bump_height",
                    Some(0.08),
                    |v| (0.0..=2.0).contains(&v),
                    "in [0, 2] (m)",
                )?;
                let bl = f.num(
                    "bump_length",
                    Some(1.5),
                    |v| v > 0.0 && v <= 100.0,
                    "in (0, 100] (m)",
                )?;
                let sp = f.num(
                    "spacing",
                    Some(6.0),
                    |v| v > 0.0 && v <= 1000.0,
                    "in (0, 1000] (m)",
                )?;
                let cell = f.num(
                    "cell",
                    Some(0.1),
                    |v| (0.01..=10.0).contains(&v),
                    "in [0.01, 10] (m)",
                )?;
                Terrain::Heightfield(f.hf(Heightfield::bumpy_road(length, width, h, bl, sp, cell))?)
            }
            "curb" => {
                let width = f.num(
                    "width",
                    Some(20.0),
                    |v| v > 0.0 && v <= 1000.0,
                    "in (0, 1000] (m)",
                )?;
                let length = f.num(
                    "length",
                    Some(200.0),
                    |v| v > 0.0 && v <= 10_000.0,
                    "in (0, 10000] (m)",
                )?;
                let z0 = f.num(
                    "z0",
                    Some(50.0),
                    |v| (-10.0..=10_000.0).contains(&v),
                    "in [-10, 10000] (m)",
                )?;
                let depth = f.num(
                    "depth",
                    Some(0.3),
                    |v| v > 0.0 && v <= 100.0,
                    "in (0, 100] (m)",
                )?;
                let height = f.num(
                    "height",
                    Some(0.1),
                    |v| (-2.0..=2.0).contains(&v),
                    "in [-2, 2] (m)",
                )?;
                let cell = f.num(
                    "cell",
                    Some(0.05),
                    |v| (0.01..=10.0).contains(&v),
                    "in [0.01, 10] (m)",
                )?;
                Terrain::Heightfield(
                    f.hf(Heightfield::curb(width, length, z0, depth, height, cell))?,
                )
            }
            "heightfield" => {
                let nx = f.num(
                    "nx",
                    None,
                    |v| (2.0..=4096.0).contains(&v) && v.fract() == 0.0,
                    "a whole number in [2, 4096]",
                )? as usize;
                let nz = f.num(
                    "nz",
                    None,
                    |v| (2.0..=4096.0).contains(&v) && v.fract() == 0.0,
                    "a whole number in [2, 4096]",
                )? as usize;
                if nx * nz > MAX_HEIGHTS {
                    let span = f.span_of("nz");
                    return Err(self.err(
                        span,
                        "terrain.nz",
                        format!(
                            "nx * nz = {nx} * {nz} = {}: at most {MAX_HEIGHTS} heights",
                            nx * nz
                        ),
                    ));
                }
                let cell = f.num("cell", None, |v| v > 0.0 && v <= 1000.0, "in (0, 1000] (m)")?;
                let origin = f.pair("origin", [0.0, 0.0])?;
                let (heights, span) = f.heights("heights", nx * nz)?;
                let hf = Heightfield::from_heights(
                    nx,
                    nz,
                    cell,
                    (origin[0], origin[1]),
                    heights,
                    surface,
                )
                .map_err(|e| self.err(span, "terrain.heights", e.0))?;
                Terrain::Heightfield(hf)
            }
            "mesh" => Terrain::Mesh(f.mesh(surface)?),
            other => {
                let span = f.span_of("kind");
                return Err(self.err(span, "terrain.kind", format!(
                    "unknown terrain kind \"{}\": expected one of \"plane\", \"slope\", \"banked-curve\", \"bumpy-road\", \"curb\", \"heightfield\", \"mesh\"",
                    shown(other)
                )));
            }
        };
        f.finish()?;
        Ok(terrain)
    }

    fn initial(&self, raw: Option<RawInitial>) -> Result<Initial, ScenarioError> {
        let mut out = Initial {
            position: [0.0; 3],
            heading_deg: 0.0,
            speed: 0.0,
        };
        let Some(raw) = raw else { return Ok(out) };
        if let Some(p) = raw.position {
            for x in p.get_ref() {
                if !(x.is_finite() && x.abs() <= 1e6) {
                    return Err(self.err(
                        p.span(),
                        "initial.position",
                        format!("{x} is out of range: each coordinate must be in [-1e6, 1e6] (m)"),
                    ));
                }
            }
            out.position = *p.get_ref();
        }
        if let Some(h) = raw.heading_deg {
            out.heading_deg = self.number(
                &h,
                "initial.heading_deg",
                |v| v.abs() <= 3600.0,
                "in [-3600, 3600] (degrees)",
            )?;
        }
        if let Some(s) = raw.speed {
            out.speed = self.number(
                &s,
                "initial.speed",
                |v| v.abs() <= 300.0,
                "in [-300, 300] (m/s)",
            )?;
        }
        Ok(out)
    }

    fn controls(&self, raw: Vec<RawControl>) -> Result<Vec<ControlPoint>, ScenarioError> {
        let mut out: Vec<ControlPoint> = Vec::with_capacity(raw.len());
        for (i, c) in raw.into_iter().enumerate() {
            let name = |k: &str| format!("controls[{i}].{k}");
            let t = self.number(&c.t, &name("t"), |v| v >= 0.0, ">= 0 (s)")?;
            if i == 0 && t != 0.0 {
                return Err(self.err(
                    c.t.span(),
                    &name("t"),
                    format!("{t}: the first control point must be at t = 0"),
                ));
            }
            if let Some(prev) = out.last() {
                if t <= prev.t {
                    return Err(self.err(c.t.span(), &name("t"), format!(
                        "{t} is not after the previous point's t = {}: control points must be in ascending t",
                        prev.t
                    )));
                }
            }
            let unit = |v: &Option<Spanned<f64>>, k: &str| -> Result<f64, ScenarioError> {
                v.as_ref().map_or(Ok(0.0), |v| {
                    self.number(v, &name(k), |x| (0.0..=1.0).contains(&x), "in [0, 1]")
                })
            };
            let throttle = unit(&c.throttle, "throttle")?;
            let brake = unit(&c.brake, "brake")?;
            let clutch = unit(&c.clutch, "clutch")?;
            let steer = c.steer.as_ref().map_or(Ok(0.0), |v| {
                self.number(
                    v,
                    &name("steer"),
                    |x| x.abs() <= core::f64::consts::FRAC_PI_2,
                    "in [-pi/2, pi/2] (rad; the car clamps it to its max_steer)",
                )
            })?;
            out.push(ControlPoint {
                t,
                controls: Controls {
                    throttle,
                    brake,
                    steer,
                    handbrake: c.handbrake.unwrap_or(false),
                    reverse: c.reverse.unwrap_or(false),
                    clutch,
                    shift_up: c.shift_up.unwrap_or(false),
                    shift_down: c.shift_down.unwrap_or(false),
                    abs_off: c.abs_off.unwrap_or(false),
                    tcs_off: c.tcs_off.unwrap_or(false),
                    esc_off: c.esc_off.unwrap_or(false),
                },
            });
        }
        Ok(out)
    }
}

/// Typed access to a table's keys that remembers which were used, so leftovers are errors.
struct Fields<'a, 'b> {
    cx: &'b Cx<'a>,
    map: Table,
    used: Vec<String>,
}

impl Fields<'_, '_> {
    fn get(&mut self, key: &str) -> Option<&Spanned<toml::Value>> {
        self.used.push(key.to_string());
        self.map
            .iter()
            .find(|(k, _)| k.get_ref() == key)
            .map(|(_, v)| v)
    }

    fn span_of(&self, key: &str) -> std::ops::Range<usize> {
        self.map
            .iter()
            .find(|(k, _)| k.get_ref() == key)
            .map_or(0..0, |(_, v)| v.span())
    }

    fn type_err(&self, v: &Spanned<toml::Value>, key: &str, expected: &str) -> ScenarioError {
        self.cx.err(
            v.span(),
            &format!("terrain.{key}"),
            format!(
                "invalid type: {} {}, expected {expected}",
                v.get_ref().type_str(),
                value_shown(v.get_ref())
            ),
        )
    }

    fn string(&mut self, key: &str, default: Option<&str>) -> Result<String, ScenarioError> {
        match self.get(key).cloned() {
            Some(v) => v
                .get_ref()
                .as_str()
                .map(str::to_string)
                .ok_or_else(|| self.type_err(&v, key, "a string")),
            None => default.map(str::to_string).ok_or_else(|| self.missing(key)),
        }
    }

    fn missing(&self, key: &str) -> ScenarioError {
        ScenarioError {
            file: None,
            line: None,
            field: Some(format!("terrain.{key}")),
            message: "missing field".into(),
        }
    }

    fn num(
        &mut self,
        key: &str,
        default: Option<f64>,
        ok: fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64, ScenarioError> {
        let Some(v) = self.get(key).cloned() else {
            return default.ok_or_else(|| self.missing(key));
        };
        let x = match v.get_ref() {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            _ => return Err(self.type_err(&v, key, "a number")),
        };
        if x.is_finite() && ok(x) {
            Ok(x)
        } else {
            Err(self.cx.err(
                v.span(),
                &format!("terrain.{key}"),
                format!("{x} is out of range: must be {expected}"),
            ))
        }
    }

    fn cell(&mut self) -> Result<f64, ScenarioError> {
        self.num(
            "cell",
            Some(1.0),
            |v| (0.05..=100.0).contains(&v),
            "in [0.05, 100] (m)",
        )
    }

    /// A number in an array: a float or an integer, anything else is `None`.
    fn element(x: &toml::Value) -> Option<f64> {
        match x {
            toml::Value::Float(f) => Some(*f),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        }
    }

    fn pair(&mut self, key: &str, default: [f64; 2]) -> Result<[f64; 2], ScenarioError> {
        let Some(v) = self.get(key).cloned() else {
            return Ok(default);
        };
        let expected = "an array of two finite numbers [x, z] (m)";
        let Some(a) = v.get_ref().as_array().filter(|a| a.len() == 2) else {
            return Err(self.type_err(&v, key, expected));
        };
        let mut out = [0.0; 2];
        for (k, x) in a.iter().enumerate() {
            match Self::element(x) {
                Some(n) if n.is_finite() => out[k] = n,
                _ => {
                    return Err(self.cx.err(
                        v.span(),
                        &format!("terrain.{key}[{k}]"),
                        format!(
                            "{} {} is not a finite number: {key} must be {expected}",
                            x.type_str(),
                            value_shown(x)
                        ),
                    ))
                }
            }
        }
        Ok(out)
    }

    /// The heights array: its length is checked first, then each element (by index), without
    /// copying the parsed array.
    fn heights(
        &mut self,
        key: &str,
        n: usize,
    ) -> Result<(Vec<f64>, std::ops::Range<usize>), ScenarioError> {
        self.used.push(key.to_string());
        let Some((_, v)) = self.map.iter().find(|(k, _)| k.get_ref() == key) else {
            return Err(self.missing(key));
        };
        let arr = v
            .get_ref()
            .as_array()
            .ok_or_else(|| self.type_err(v, key, "an array of numbers"))?;
        if arr.len() != n {
            return Err(self.cx.err(
                v.span(),
                &format!("terrain.{key}"),
                format!("has {} heights: expected nx * nz = {n}", arr.len()),
            ));
        }
        let mut out = Vec::with_capacity(n);
        for (k, x) in arr.iter().enumerate() {
            match Self::element(x) {
                Some(h) if h.is_finite() && h.abs() <= 1e5 => out.push(h),
                _ => {
                    return Err(self.cx.err(
                        v.span(),
                        &format!("terrain.{key}[{k}]"),
                        format!(
                            "{} {} is not a finite height in [-1e5, 1e5] (m)",
                            x.type_str(),
                            value_shown(x)
                        ),
                    ))
                }
            }
        }
        Ok((out, v.span()))
    }

    fn surface(&mut self) -> Result<Surface, ScenarioError> {
        let name = self.string("surface", Some("asphalt"))?;
        let kind = SurfaceKind::deserialize(toml::Value::String(name.clone())).map_err(|_| {
            self.cx.err(self.span_of("surface"), "terrain.surface", format!(
                "unknown surface \"{}\": expected one of \"asphalt\", \"concrete\", \"gravel\", \"grass\", \"sand\", \"ice\"",
                shown(&name)
            ))
        })?;
        let mut s = kind.surface();
        if self.map.iter().any(|(k, _)| k.get_ref() == "friction") {
            s.friction = self.num("friction", None, |v| (0.0..=5.0).contains(&v), "in [0, 5]")?;
        }
        self.used.push("friction".into());
        Ok(s)
    }

    /// A `mesh` terrain: `path` (relative to the scenario's folder), `scale`, the default
    /// `surface` (and `friction`), and `[terrain.surfaces]`, names to surface kinds.
    fn mesh(&mut self, default: Surface) -> Result<crate::ground::Mesh, ScenarioError> {
        let path = self.string("path", None)?;
        let path_span = self.span_of("path");
        let scale = self.num(
            "scale",
            Some(1.0),
            |v| v > 0.0 && v <= 1e6,
            "in (0, 1e6] (file units to m)",
        )?;
        let mut surfaces = Vec::new();
        if let Some(v) = self.get("surfaces").cloned() {
            let table = v
                .get_ref()
                .as_table()
                .ok_or_else(|| self.type_err(&v, "surfaces", "a table of name = \"surface\""))?;
            for (name, kind) in table {
                let field = format!("terrain.surfaces.{}", shown(name));
                let k = kind
                    .as_str()
                    .and_then(SurfaceKind::from_name)
                    .ok_or_else(|| {
                        self.cx.err(v.span(), &field, format!(
                            "{}: expected one of \"asphalt\", \"concrete\", \"gravel\", \"grass\", \"sand\", \"ice\"",
                            shown(&kind.to_string())
                        ))
                    })?;
                surfaces.push((name.clone(), k.surface()));
            }
        }
        let options = MeshOptions {
            scale,
            default,
            surfaces,
        };
        let file = match self.cx.folder {
            Some(dir) => dir.join(&path),
            None => Path::new(&path).to_path_buf(),
        };
        load_mesh_with(&file, &options, self.cx.read).map_err(|e| {
            self.cx.err(
                path_span,
                "terrain.path",
                format!("{}: {e}", shown(&file.display().to_string())),
            )
        })
    }

    fn hf(
        &self,
        r: Result<Heightfield, crate::ground::HeightfieldError>,
    ) -> Result<Heightfield, ScenarioError> {
        r.map_err(|e| ScenarioError {
            file: None,
            line: None,
            field: Some("terrain".into()),
            message: e.0,
        })
    }

    fn finish(&self) -> Result<(), ScenarioError> {
        for k in self.map.keys() {
            if !self.used.iter().any(|u| u == k.get_ref()) {
                return Err(self.cx.err(
                    k.span(),
                    &format!("terrain.{}", k.get_ref()),
                    format!(
                        "unknown field for this terrain kind (known: {})",
                        self.used.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = "dt = 0.01\nduration = 1.0\n";

    fn err(src: &str) -> ScenarioError {
        Scenario::parse(src).expect_err(src)
    }

    #[test]
    fn the_issue_example_parses() {
        let s = Scenario::parse(
            r#"dt = 0.008333333
duration = 10.0
model = "default"
[vehicle]
preset = "bmw320i"
mu_max = 1.0
v_theta = 60.0
[terrain]
kind = "plane"
slope_deg = 0.0
[initial]
position = [0.0, 0.0, 0.0]
heading_deg = 0.0
speed = 0.0
[[controls]]
t = 0.0
throttle = 0.0
brake = 0.0
steer = 0.0
handbrake = false
"#,
        )
        .unwrap();
        assert_eq!(s.steps(), 1200);
        assert_eq!(s.model, Model::Default);
    }

    #[test]
    fn errors_name_line_column_and_field() {
        let e = err(&format!("{MIN}[vehicle]\nmass = -3.0\n"));
        assert_eq!(e.field.as_deref(), Some("vehicle.mass"));
        assert_eq!(e.line, Some((4, 8)));
        let e = err(&format!("{MIN}bogus = 1\n"));
        assert!(e.message.contains("unknown field `bogus`"), "{e}");
        assert_eq!(e.line.map(|l| l.0), Some(3));
        let e = err(&format!("{MIN}[vehicle]\nmass = \"heavy\"\n"));
        assert_eq!(e.field.as_deref(), Some("vehicle.mass"));
        let e = err(&format!("{MIN}[vehicle]\nwarp = 9\n"));
        assert_eq!(e.field.as_deref(), Some("vehicle.warp"));
        let e = err(&format!(
            "{MIN}[terrain]\nkind = \"plane\"\nslope_deg = 95\n"
        ));
        assert_eq!(e.field.as_deref(), Some("terrain.slope_deg"));
        let e = err(&format!("{MIN}[terrain]\nkind = \"plane\"\nradius = 5\n"));
        assert_eq!(e.field.as_deref(), Some("terrain.radius"));
        let e = err(&format!("{MIN}[[controls]]\nt = 0.0\nthrottle = nan\n"));
        assert_eq!(e.field.as_deref(), Some("controls[0].throttle"));
        let e = err(&format!(
            "{MIN}[[controls]]\nt = 0.0\n[[controls]]\nt = 0.0\n"
        ));
        assert_eq!(e.field.as_deref(), Some("controls[1].t"));
        let e = err(&format!("{MIN}[[controls]]\nt = 1.0\n"));
        assert_eq!(e.field.as_deref(), Some("controls[0].t"));
        let e = err("dt = 0.5\nduration = 1\n");
        assert_eq!(e.field.as_deref(), Some("dt"));
        let e = err("");
        assert!(e.message.contains("missing field"), "{e}");
        let e = err("dt = [\n");
        assert!(e.line.is_some(), "{e}");
        let e = err(&format!("{MIN}model = \"magic\"\n"));
        assert_eq!(e.field.as_deref(), Some("model"));
        for e in [
            err(&format!("{MIN}[vehicle]\nmass = -3.0\n")),
            err("dt = [\n"),
        ] {
            assert!(!e.to_string().contains('\n'));
        }
    }

    /// Gravity is the world's: the top-level key sets it, the old `[vehicle] gravity` still
    /// does, both at once is an error naming the old one, and the car falls accordingly.
    #[test]
    fn gravity_is_the_worlds_and_the_old_key_still_works() {
        let top = Scenario::parse(&format!("gravity = 1.62\n{MIN}")).unwrap();
        let old = Scenario::parse(&format!("{MIN}[vehicle]\ngravity = 1.62\n")).unwrap();
        assert_eq!((top.gravity, old.gravity), (1.62, 1.62));
        assert_eq!(top.run(|_| {}).unwrap().hash, old.run(|_| {}).unwrap().hash);
        let earth = Scenario::parse(MIN).unwrap();
        assert_eq!(earth.gravity, crate::ground::STANDARD_GRAVITY);
        assert_ne!(
            earth.run(|_| {}).unwrap().hash,
            top.run(|_| {}).unwrap().hash
        );
        let e = err(&format!("gravity = 1.62\n{MIN}[vehicle]\ngravity = 2\n"));
        assert_eq!(e.field.as_deref(), Some("vehicle.gravity"));
        let e = err(&format!("gravity = -1\n{MIN}"));
        assert_eq!(e.field.as_deref(), Some("gravity"));
        let e = err(&format!("{MIN}[vehicle]\ngravity = \"down\"\n"));
        assert_eq!(e.field.as_deref(), Some("vehicle.gravity"));
    }

    /// A scenario file from before the drivetrain, with every vehicle key it could set, still
    /// runs: the force keys translate into the torque curve and the reverse ratio.
    #[test]
    fn files_from_before_the_drivetrain_still_run() {
        let old = Scenario::parse(&format!(
            "{MIN}[vehicle]\npreset = \"sport\"\nengine_force = 9000\nengine_power = 250000.0\n\
             top_speed = 75\nreverse_force = 3000\nreverse_top_speed = 8\nbrake_force = 16000\n\
             handbrake_force = 7000\ngravity = 9.81\n[[controls]]\nt = 0\nthrottle = 1\n"
        ))
        .unwrap();
        let s = &old.settings;
        let d = &s.drivetrain;
        let peak = d.torque_curve.iter().map(|p| p[1]).fold(0.0, f64::max);
        let first =
            peak * d.gear_ratios[0] * d.final_drive * d.driveline_efficiency / s.body.wheel_radius;
        assert!((first - 9000.0).abs() < 1e-6, "first gear pushes {first} N");
        let back =
            peak * d.reverse_ratio * d.final_drive * d.driveline_efficiency / s.body.wheel_radius;
        assert!((back - 3000.0).abs() < 1e-6, "reverse pushes {back} N");
        assert!(old.run(|_| {}).unwrap().final_sample.speed > 1.0);
        let e = err(&format!("{MIN}[vehicle]\nengine_force = -5\n"));
        assert_eq!(e.field.as_deref(), Some("vehicle.engine_force"));
    }

    #[test]
    fn controls_are_piecewise_constant() {
        let s = Scenario::parse(&format!(
            "{MIN}[[controls]]\nt = 0\nthrottle = 1\n[[controls]]\nt = 0.5\nsteer = 0.1\n"
        ))
        .unwrap();
        assert_eq!(s.controls_at(0.49).throttle, 1.0);
        assert_eq!(s.controls_at(0.5).throttle, 0.0);
        assert_eq!(s.controls_at(0.5).steer, 0.1);
    }
    /// Every terrain kind with none of its fields set builds with the documented defaults,
    /// and the car can be placed on it (`kind = "curb"` alone used to need 4001 vertices a
    /// side, one more than the builders allowed).
    #[test]
    fn every_terrain_kind_builds_with_its_documented_defaults() {
        for kind in ["plane", "slope", "banked-curve", "bumpy-road", "curb"] {
            let src = format!("{MIN}[terrain]\nkind = \"{kind}\"\n");
            let s = Scenario::parse(&src).unwrap_or_else(|e| panic!("{kind}: {e}"));
            s.vehicle().unwrap_or_else(|e| panic!("{kind}: {e}"));
        }
        let s = Scenario::parse(&format!("{MIN}[terrain]\nkind = \"curb\"\n")).unwrap();
        let Terrain::Heightfield(h) = &s.terrain else {
            panic!()
        };
        assert_eq!((h.nx, h.nz), (401, 4001));
    }

    /// The documented maxima are accepted; one past them is a named error, found before the
    /// heights are read.
    #[test]
    fn documented_maxima_are_accepted() {
        let hf = |nx: usize, nz: usize, heights: &str| {
            format!("{MIN}[terrain]\nkind = \"heightfield\"\nnx = {nx}\nnz = {nz}\ncell = 0.01\norigin = [-1, -1]\nheights = [{heights}]\n")
        };
        let all = vec!["0.5"; MAX_HEIGHTS].join(",");
        let s = Scenario::parse(&hf(4096, MAX_HEIGHTS / 4096, &all)).unwrap();
        let Terrain::Heightfield(h) = &s.terrain else {
            panic!()
        };
        assert_eq!(h.heights.len(), MAX_HEIGHTS);
        let e = err(&hf(4096, 4096, "0"));
        assert_eq!(e.field.as_deref(), Some("terrain.nz"));
        assert!(e.message.contains("at most 4194304"), "{e}");
        let e = err(&hf(4097, 2, "0"));
        assert_eq!(e.field.as_deref(), Some("terrain.nx"));
        for ok in [
            "dt = 0.1\nduration = 3600\n[terrain]\nkind = \"plane\"\nslope_deg = 89.9\n",
            "dt = 0.01\nduration = 1\n[terrain]\nkind = \"banked-curve\"\nbank_deg = 45\n",
            "dt = 0.01\nduration = 1\n[terrain]\nkind = \"banked-curve\"\nbank_deg = -45\n",
            "dt = 0.01\nduration = 1\n[initial]\nspeed = -300\nheading_deg = 3600\n",
        ] {
            Scenario::parse(ok).unwrap_or_else(|e| panic!("{ok}: {e}"));
        }
    }

    /// Heights are taken by index, never by position: far-away origins and tiny cells used to
    /// round a vertex onto the wrong index (origin 1e16, cell 0.7: index 9 of 9, a panic).
    #[test]
    fn far_away_origins_and_tiny_cells_never_panic() {
        let grid = |cell: &str, origin: &str| {
            format!("{MIN}[terrain]\nkind = \"heightfield\"\nnx = 3\nnz = 3\ncell = {cell}\norigin = {origin}\nheights = [0, 1, 2, 3, 4, 5, 6, 7, 8]\n")
        };
        for (cell, origin) in [
            ("0.7", "[1e16, 1e16]"),
            ("1", "[1e17, -1e17]"),
            ("1000", "[-1.7e308, 1.7e308]"),
            ("1e-300", "[0, 0]"),
            ("0.3", "[-0.6, -0.6]"),
        ] {
            let s = Scenario::parse(&grid(cell, origin)).unwrap_or_else(|e| panic!("{e}"));
            let Terrain::Heightfield(h) = &s.terrain else {
                panic!()
            };
            assert_eq!(h.height_at_vertex(2, 2), Some(8.0));
            assert_eq!(h.height_at_vertex(1, 0), Some(1.0));
            // Placing and running is an error (no ground) or a run, never a panic.
            let _ = s.run(|_| {});
        }
        let e = err(&grid("1", "[0, 1e309]"));
        assert!(e.to_string().contains("origin"), "{e}");
    }

    /// An array element of the wrong type is an error naming the element, never dropped
    /// (`origin = [0, "x", 1]` used to be read as [0, 1]).
    #[test]
    fn an_array_element_of_the_wrong_type_is_an_error() {
        let grid = |origin: &str, heights: &str| {
            format!("{MIN}[terrain]\nkind = \"heightfield\"\nnx = 2\nnz = 2\ncell = 1\norigin = {origin}\nheights = {heights}\n")
        };
        for (origin, field) in [
            ("[0, \"x\", 1]", "terrain.origin"),
            ("[0, \"x\"]", "terrain.origin[1]"),
            ("[true, 0]", "terrain.origin[0]"),
            ("[[1], 0]", "terrain.origin[0]"),
            ("[0]", "terrain.origin"),
        ] {
            let e = err(&grid(origin, "[0, 0, 0, 0]"));
            assert_eq!(e.field.as_deref(), Some(field), "{origin}: {e}");
        }
        for (heights, field) in [
            ("[0, 0, 0, \"a\"]", "terrain.heights[3]"),
            ("[0, [0], 0, 0]", "terrain.heights[1]"),
            ("[0, 0, 0, 0, \"a\"]", "terrain.heights"),
            ("[0, 0, 0, 1e6]", "terrain.heights[3]"),
        ] {
            let e = err(&grid("[0, 0]", heights));
            assert_eq!(e.field.as_deref(), Some(field), "{heights}: {e}");
        }
    }

    /// A file with more values than any valid scenario needs is refused before the TOML
    /// parser allocates for them (5 million numbers used to take about 1 GB to refuse).
    #[test]
    fn too_many_values_are_refused_before_parsing() {
        let n = MAX_VALUES + 1;
        let src = format!("{MIN}x = [{}]\n", vec!["0"; n].join(","));
        let e = err(&src);
        assert!(e.message.contains("too many values"), "{e}");
        assert!(e.line.is_none());
        // The bound counts what costs memory, and only that.
        assert_eq!(value_bound("a = [1,2,3]"), 1 + 3 + 2 + 2);
        assert_eq!(value_bound("x = [0.5, -1.25, 1_000.5]"), 1 + 3 + 2 + 2);
        assert_eq!(value_bound("a.b.c = 1"), 1 + 2 + 3);
        assert_eq!(value_bound("1.2.3 = 0"), 1 + 1 + 3);
        // Every scene is far below the limit.
        assert!(value_bound(include_str!("../../../scenes/golden.toml")) < 200);
    }

    /// Messages are one line of bounded length, whatever the file: a megabyte-long value is
    /// shown as its first 100 characters, control characters escaped.
    #[test]
    fn messages_are_one_line_and_bounded() {
        let long = "x".repeat(1_000_000);
        for src in [
            format!("{MIN}model = \"{long}\\u0007\\n\\u001b[31m\"\n"),
            format!("{MIN}model = \"a\\u001b[31mb\\nc\"\n"),
            format!("{MIN}{long} = 1\n"),
            format!("{MIN}[terrain]\n{long} = 1\n"),
            format!("{MIN}[terrain]\nkind = \"{long}\"\n"),
            format!("{MIN}[terrain]\nsurface = \"{long}\"\n"),
            format!("{MIN}[vehicle]\npreset = \"{long}\"\n"),
            format!("{MIN}[vehicle]\nmass = \"{long}\"\n"),
            format!("{MIN}[vehicle]\n{long} = 1\n"),
            format!("{MIN}[terrain]\nkind = \"heightfield\"\nnx = 2\nnz = 2\ncell = 1\norigin = [\"{long}\", 0]\nheights = [0, 0, 0, 0]\n"),
            format!("{MIN}[terrain]\nkind = \"heightfield\"\nnx = 2\nnz = 2\ncell = 1\norigin = [{}]\nheights = [0, 0, 0, 0]\n", vec!["1"; 100_000].join(",")),
        ] {
            let e = err(&src).to_string();
            let start: String = e.chars().take(300).collect();
            assert!(e.chars().count() < 700, "{} chars: {start}", e.len());
            assert!(!e.chars().any(|c| c.is_control()), "{e}");
        }
        // A cut value keeps the rest of the message.
        let e = err(&format!("{MIN}[terrain]\nkind = \"heightfield\"\nnx = 2\nnz = 2\ncell = 1\norigin = [0, \"{long}\"]\nheights = [0, 0, 0, 0]\n"));
        assert!(e.to_string().ends_with("…\" is not a finite number: origin must be an array of two finite numbers [x, z] (m)"), "{e}");
        let e = err(&format!("{MIN}[vehicle]\nmass = \"{long}\"\n"));
        assert!(e.to_string().ends_with("…\", expected f64"), "{e}");
    }
    /// Every number of the format, one at a time, set to extremes (0, ±1e-300, ±1e300, the
    /// integer limits, 4096 and 4097, NaN, ±∞): parsing, placing and running give a result
    /// or an error, never a panic.
    #[test]
    fn extreme_numbers_in_every_field_never_panic() {
        let extremes = [
            "0",
            "-0.0",
            "1e-300",
            "-1e-300",
            "1e300",
            "-1e300",
            "4096",
            "4097",
            "0.05",
            "9223372036854775807",
            "-9223372036854775808",
            "nan",
            "inf",
            "-inf",
        ];
        let hf = "kind = \"heightfield\"\nnx = NX\nnz = NZ\ncell = CELL\norigin = [OX, OZ]\nheights = [0, H, 0, 0]\nfriction = F\n";
        let hf_default = [
            ("NX", "2"),
            ("NZ", "2"),
            ("CELL", "1"),
            ("OX", "-1"),
            ("OZ", "-1"),
            ("H", "0"),
            ("F", "1"),
        ];
        let mut sources = Vec::new();
        for (k, _) in hf_default {
            for x in extremes {
                let mut t = hf.to_string();
                for (k2, d) in hf_default {
                    t = t.replace(k2, if k2 == k { x } else { d });
                }
                sources.push(format!("{MIN}[terrain]\n{t}"));
            }
        }
        let kinds: [(&str, &[&str]); 5] = [
            ("plane", &["slope_deg", "friction"]),
            ("slope", &["slope_deg", "size", "cell"]),
            (
                "banked-curve",
                &["radius", "width", "bank_deg", "slope_deg", "cell"],
            ),
            (
                "bumpy-road",
                &[
                    "length",
                    "width",
                    "bump_height",
                    "bump_length",
                    "spacing",
                    "cell",
                ],
            ),
            (
                "curb",
                &["width", "length", "z0", "depth", "height", "cell"],
            ),
        ];
        for (kind, fields) in kinds {
            for field in fields {
                for x in extremes {
                    sources.push(format!(
                        "{MIN}[terrain]\nkind = \"{kind}\"\n{field} = {x}\n"
                    ));
                }
            }
        }
        for x in extremes {
            sources.push(format!("dt = {x}\nduration = 1\n"));
            sources.push(format!("dt = 0.01\nduration = {x}\n"));
            sources.push(format!("{MIN}gravity = {x}\n"));
            for p in [
                format!("[{x}, 0, 0]"),
                format!("[0, {x}, 0]"),
                format!("[0, 0, {x}]"),
            ] {
                sources.push(format!("{MIN}[initial]\nposition = {p}\n"));
            }
            for field in ["heading_deg", "speed"] {
                sources.push(format!("{MIN}[initial]\n{field} = {x}\n"));
            }
            sources.push(format!("{MIN}[[controls]]\nt = 0\n[[controls]]\nt = {x}\n"));
            for field in ["throttle", "brake", "steer"] {
                sources.push(format!("{MIN}[[controls]]\nt = 0\n{field} = {x}\n"));
            }
        }
        let mut ran = 0;
        for src in &sources {
            let r = std::panic::catch_unwind(|| match Scenario::parse(src) {
                Ok(s) => s.run(|_| {}).is_ok(),
                Err(e) => {
                    assert!(!e.to_string().contains('\n'));
                    false
                }
            });
            match r {
                Ok(true) => ran += 1,
                Ok(false) => {}
                Err(_) => panic!("panicked on:\n{src}"),
            }
        }
        // 130 of the 574 are valid and run to the end.
        assert!(ran > 100, "{ran} of {} ran", sources.len());
    }

    /// A mesh terrain's keys, each seen in what the car stands on. The OBJ (given from memory,
    /// as a browser gives it) is two 20 m squares at file height 1: the left one of material
    /// `Deck`, the right one of `Rest` (a name of no surface). `scale = 2` puts them 2 m up;
    /// `[terrain.surfaces]` makes the deck ice; `surface` and `friction` make every triangle
    /// whose names match nothing gravel of μ 0.3. Bad values are errors naming their field, and
    /// for a terrain other than a mesh the start's y changes nothing.
    #[test]
    fn mesh_keys_scale_name_and_default_the_surfaces() {
        use crate::ground::{Cast, Ground};
        use crate::math::Vec3;
        const OBJ: &str = "v -20 1 -10\nv 0 1 -10\nv 0 1 10\nv -20 1 10\nv 20 1 -10\nv 20 1 10\n\
                           usemtl Deck\nf 1 2 3\nf 1 3 4\nusemtl Rest\nf 2 5 6\nf 2 6 3\n";
        let read = |p: &Path| -> Result<Vec<u8>, crate::ground::MeshError> {
            assert_eq!(
                p,
                Path::new("tracks/two.obj"),
                "the path is the scenario's folder's"
            );
            Ok(OBJ.as_bytes().to_vec())
        };
        let parse = |terrain: &str| {
            Scenario::parse_with(
                &format!("{MIN}[terrain]\nkind = \"mesh\"\npath = \"two.obj\"\n{terrain}"),
                Some(Path::new("tracks")),
                &read,
            )
        };
        let s = parse(
            "scale = 2.0\nsurface = \"gravel\"\nfriction = 0.3\n[terrain.surfaces]\nDeck = \"ice\"\n",
        )
        .unwrap();
        let down = |x: f64| {
            s.world()
                .ground
                .cast(&Cast::ray(Vec3::new(x, 10.0, 0.0), -Vec3::Y, 20.0))
                .expect("the squares are under x = ±10")
        };
        let (deck, rest) = (down(-10.0), down(10.0));
        assert!(
            (deck.point_ws.y - 2.0).abs() < 1e-12,
            "scaled: {}",
            deck.point_ws.y
        );
        assert_eq!(deck.surface.kind, SurfaceKind::Ice);
        assert_eq!(deck.surface.friction, SurfaceKind::Ice.surface().friction);
        assert_eq!(rest.surface.kind, SurfaceKind::Gravel);
        assert_eq!(rest.surface.friction, 0.3);
        // Unscaled, the squares are at the file's height; the deck's name alone maps nothing
        // (it names no surface), so it is the default asphalt too.
        let plain = parse("").unwrap();
        let hit = plain
            .world()
            .ground
            .cast(&Cast::ray(Vec3::new(-10.0, 10.0, 0.0), -Vec3::Y, 20.0))
            .unwrap();
        assert!((hit.point_ws.y - 1.0).abs() < 1e-12);
        assert_eq!(hit.surface, Surface::ASPHALT);
        for (terrain, field) in [
            ("scale = 0.0\n", "terrain.scale"),
            ("scale = 2e6\n", "terrain.scale"),
            (
                "[terrain.surfaces]\nDeck = \"lava\"\n",
                "terrain.surfaces.Deck",
            ),
            ("surfaces = 3\n", "terrain.surfaces"),
            ("friction = -1.0\n", "terrain.friction"),
        ] {
            let e = parse(terrain).expect_err(terrain);
            assert_eq!(e.field.as_deref(), Some(field), "{terrain}: {e}");
        }
        // Other terrains: the car starts on the ground whatever y says.
        let at = |y: f64| {
            Scenario::parse(&format!(
                "{MIN}[terrain]\nkind = \"plane\"\n[initial]\nposition = [3.0, {y}, 4.0]\nspeed = 5.0\n"
            ))
            .unwrap()
            .run(|_| {})
            .unwrap()
            .hash
        };
        assert_eq!(at(0.0), at(50.0));
    }
}
