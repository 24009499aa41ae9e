//! The rules between settings. Each field in its range is not enough: a car whose inertia is
//! too small for its mass and box, whose springs cannot carry it, or whose engine pushes it
//! with fifty times its weight is not a car, and the step cannot make one of it (an inertia of
//! 0.01 kg·m² on the bmw320i left it 464 m below flat ground after 10 s; 500 t on the preset's
//! inertia, 476 m). [`check`] runs after every field's range and names the field a rule
//! breaks, with the numbers.
//!
//! Forces are compared with the car's weight at standard gravity, `m g₀` with g₀ =
//! [`STANDARD_GRAVITY`]: a scale, not the world's gravity (a car valid on Earth stays valid on
//! the Moon).

use super::{Contact, SettingsError, VehicleSettings};
use crate::body::RigidBody;
use crate::ground::STANDARD_GRAVITY;
use crate::math::{Quat, Vec3};

/// Each principal moment of inertia is within this factor, either way, of the solid chassis
/// box's moment about the same axis, `m (a² + b²) / 12`. A body whose mass all sits at the box's
/// corners has 3 times it; a real car has 0.8–1.2 times it (the bmw320i's yaw inertia is 0.86
/// times its box's). Below a quarter, the chassis corners' impulses spin the body more than
/// they lift it and a tenth of the box's inertia already let a corner 0.4 m into bumpy ground.
pub const INERTIA_FACTOR: f64 = 4.0;
/// Natural frequency of one corner on its spring, `√(4k/m) / 2π` (Hz): road cars 1–2 Hz,
/// race cars 3–6 Hz. Softer cannot carry a car; stiffer is a rigid wheel (`contact = "rigid"`).
pub const SUSPENSION_HZ: [f64; 2] = [0.5, 20.0];
/// Largest damping ratio of one corner, `c / (2 √(k m / 4))`: road cars 0.2–0.7.
pub const MAX_DAMPING_RATIO: f64 = 5.0;
/// Largest force the engine pushes with at its peak torque through the largest gear ratio
/// (forward or reverse), and engine braking's pull, as multiples of the car's weight `m g₀`:
/// the presets push with 0.7–1.2, a top-fuel dragster with about 5.
pub const MAX_DRIVE_WEIGHTS: f64 = 5.0;
/// Largest force the fully engaged clutch passes through the largest gear ratio, in weights:
/// the presets' clutches carry about twice their engines' peak torque (1.6–2.6 weights).
pub const MAX_CLUTCH_WEIGHTS: f64 = 10.0;
/// Largest total brake force, and handbrake force, in weights (the presets: 0.95–1.5).
pub const MAX_BRAKE_WEIGHTS: f64 = 10.0;
/// Largest downforce at `top_speed`, in weights (the sport preset: 0.14).
pub const MAX_DOWNFORCE_WEIGHTS: f64 = 5.0;

/// An error naming `field` with `value` and what it must be.
fn fail(field: &'static str, value: f64, expected: String) -> SettingsError {
    SettingsError {
        field,
        value: format!("{value}"),
        expected,
    }
}

/// The three inertia fields, for naming the one a rule breaks.
const INERTIA: [&str; 3] = ["inertia[0]", "inertia[1]", "inertia[2]"];

/// A body's principal inertia `inertia` (kg·m², about X, Y, Z) against its mass `mass` (kg) and
/// the chassis box `size` (m): the triangle inequalities `I_a ≤ I_b + I_c` of every rigid body,
/// and each moment within [`INERTIA_FACTOR`] of the solid box's. Also used for the bodies an
/// engine or a snapshot gives the car.
pub(crate) fn check_inertia(mass: f64, inertia: Vec3, size: Vec3) -> Result<(), SettingsError> {
    let i = inertia.to_array();
    let boxed = RigidBody::box_inertia(mass, size).to_array();
    for k in 0..3 {
        let others = i[(k + 1) % 3] + i[(k + 2) % 3];
        if i[k] > others * (1.0 + 1e-9) {
            return Err(fail(
                INERTIA[k],
                i[k],
                format!(
                    "at most {} + {} = {others} (kg·m²): no rigid body has one principal moment \
                     above the sum of the other two",
                    INERTIA[(k + 1) % 3],
                    INERTIA[(k + 2) % 3]
                ),
            ));
        }
    }
    for k in 0..3 {
        let (lo, hi) = (boxed[k] / INERTIA_FACTOR, boxed[k] * INERTIA_FACTOR);
        if !(i[k] >= lo && i[k] <= hi) {
            return Err(fail(
                INERTIA[k],
                i[k],
                format!(
                    "in [{lo:.4}, {hi:.4}] (kg·m²): within a factor {INERTIA_FACTOR} of the solid \
                     chassis box's {:.4} (mass {mass} kg, chassis_size [{}, {}, {}] m), or \
                     [0, 0, 0] to use the box's",
                    boxed[k], size.x, size.y, size.z
                ),
            ));
        }
    }
    Ok(())
}

/// The rules between fields, each in range already.
pub(super) fn check(s: &VehicleSettings) -> Result<(), SettingsError> {
    let b = &s.body;
    let m = b.mass;
    let weight = m * STANDARD_GRAVITY;
    let weights = |force: f64| force / weight;
    if b.inertia != [0.0, 0.0, 0.0] {
        check_inertia(
            m,
            Vec3::from_array(b.inertia),
            Vec3::from_array(b.chassis_size),
        )?;
    }
    // A wheel is at most a ring of its radius, and the four weigh no more than the car.
    let r = b.wheel_radius;
    let ring = 0.25 * m * r * r;
    if b.wheel_inertia > ring {
        return Err(fail(
            "wheel_inertia",
            b.wheel_inertia,
            format!(
                "at most {ring:.4} (kg·m²): a quarter of the car's mass as a ring of the wheel's \
                 radius, m r² / 4 (mass {m} kg, wheel_radius {r} m)"
            ),
        ));
    }
    suspension(s)?;
    clearance(s)?;
    drive(s, weight)?;
    let br = &s.brakes;
    for (field, force) in [
        ("brake_force", br.brake_force),
        ("handbrake_force", br.handbrake_force),
    ] {
        if weights(force) > MAX_BRAKE_WEIGHTS {
            return Err(fail(
                field,
                force,
                format!(
                    "at most {:.1} (N): {MAX_BRAKE_WEIGHTS} times the car's weight (mass {m} kg \
                     × {STANDARD_GRAVITY} m/s²); {force} N is {:.1} times",
                    MAX_BRAKE_WEIGHTS * weight,
                    weights(force)
                ),
            ));
        }
    }
    let v = s.drivetrain.top_speed;
    let down = b.downforce * v * v;
    if weights(down) > MAX_DOWNFORCE_WEIGHTS {
        return Err(fail(
            "downforce",
            b.downforce,
            format!(
                "at most {:.4} (N·s²/m²): at top_speed {v} m/s it presses with {down:.0} N, \
                 {:.1} times the car's weight (mass {m} kg); at most {MAX_DOWNFORCE_WEIGHTS}",
                MAX_DOWNFORCE_WEIGHTS * weight / (v * v),
                weights(down)
            ),
        ));
    }
    Ok(())
}

/// The springs: each corner's natural frequency and damping ratio within bounds, the springs
/// strong enough to carry the car at standard gravity, and the anti-roll bars no stiffer than
/// the frequency bound allows a wheel in roll.
fn suspension(s: &VehicleSettings) -> Result<(), SettingsError> {
    let sp = &s.suspension;
    if sp.contact != Contact::Suspension {
        return Ok(());
    }
    let corner = 0.25 * s.body.mass;
    let k = sp.suspension_stiffness;
    let hz = |k: f64| f64::sqrt(k / corner) / (2.0 * core::f64::consts::PI);
    let stiffness = |f: f64| corner * (2.0 * core::f64::consts::PI * f).powi(2);
    let [lo, hi] = SUSPENSION_HZ;
    if !(hz(k) >= lo && hz(k) <= hi) {
        return Err(fail(
            "suspension_stiffness",
            k,
            format!(
                "in [{:.1}, {:.1}] (N/m): one corner (a quarter of mass {} kg) on it rings at \
                 {:.3} Hz, and must at {lo}–{hi} Hz",
                stiffness(lo),
                stiffness(hi),
                s.body.mass,
                hz(k)
            ),
        ));
    }
    // The more loaded axle: its share of the weight over its two springs.
    let l = s.wheelbase();
    let share = s.body.cg_to_front.max(s.body.cg_to_rear) / l;
    let load = 0.5 * share * s.body.mass * STANDARD_GRAVITY;
    let sag = load / k;
    if sag >= sp.suspension_rest_length {
        return Err(fail(
            "suspension_stiffness",
            k,
            format!(
                "above {:.1} (N/m): the more loaded axle's springs carry {load:.1} N each at \
                 standard gravity and would compress {sag:.4} m, more than \
                 suspension_rest_length {} m",
                load / sp.suspension_rest_length,
                sp.suspension_rest_length
            ),
        ));
    }
    let critical = 2.0 * f64::sqrt(k * corner);
    let zeta = sp.suspension_damping / critical;
    if zeta > MAX_DAMPING_RATIO {
        return Err(fail(
            "suspension_damping",
            sp.suspension_damping,
            format!(
                "at most {:.1} (N·s/m): damping ratio {zeta:.2} of one corner (critical \
                 {critical:.1} N·s/m with suspension_stiffness {k} N/m and a quarter of the \
                 mass); at most {MAX_DAMPING_RATIO}",
                MAX_DAMPING_RATIO * critical
            ),
        ));
    }
    // In roll a bar adds 2 k_bar to each wheel's stiffness.
    for (field, bar) in [
        ("anti_roll_front", sp.anti_roll_front),
        ("anti_roll_rear", sp.anti_roll_rear),
    ] {
        if hz(k + 2.0 * bar) > hi {
            return Err(fail(
                field,
                bar,
                format!(
                    "at most {:.1} (N/m): in roll a wheel on its spring and the bar \
                     (suspension_stiffness + 2 × bar) rings at {:.2} Hz, above {hi} Hz",
                    0.5 * (stiffness(hi) - k),
                    hz(k + 2.0 * bar)
                ),
            ));
        }
    }
    Ok(())
}

/// At rest on flat ground at standard gravity, on its springs' static compression (or its rigid
/// wheels), the chassis box's floor is above the ground: a car whose box starts on the ground
/// is not carried by its wheels.
fn clearance(s: &VehicleSettings) -> Result<(), SettingsError> {
    let (height, pitch) = crate::vehicle::static_ride(s, STANDARD_GRAVITY);
    let q = Quat::from_axis_angle(Vec3::X, pitch);
    let b = &s.body;
    let [hx, hy, hz] = b.chassis_size.map(|v| 0.5 * v);
    let o = Vec3::from_array(b.chassis_offset);
    let floor = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .map(|(x, z)| height + q.rotate(o + Vec3::new(x * hx, -hy, z * hz)).y)
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    if floor > 0.0 {
        return Ok(());
    }
    Err(fail(
        "chassis_offset[1]",
        b.chassis_offset[1],
        format!(
            "above {:.4} (m): at rest the centre of mass rides {height:.4} m above the ground \
             (suspension_rest_length {} m less the springs' compression at standard gravity, \
             + wheel_radius {} m − mount_height {} m, pitch {pitch:.4} rad), and the chassis \
             box's floor {:.4} m below it would be {:.4} m into the ground; raise the box, \
             make it lower (chassis_size[1]) or the springs stiffer",
            b.chassis_offset[1] - floor,
            s.suspension.suspension_rest_length,
            b.wheel_radius,
            s.suspension.mount_height,
            height - floor,
            -floor
        ),
    ))
}

/// The engine's push, its braking and the clutch through the largest gear ratio, in weights.
fn drive(s: &VehicleSettings, weight: f64) -> Result<(), SettingsError> {
    let d = &s.drivetrain;
    let r = s.body.wheel_radius;
    let forward = d.gear_ratios.iter().copied().fold(0.0, f64::max);
    let (ratio, gear) = if d.reverse_ratio > forward {
        (d.reverse_ratio, "reverse".to_string())
    } else {
        let k = d
            .gear_ratios
            .iter()
            .position(|&g| g == forward)
            .unwrap_or(0);
        (forward, format!("gear {}", k + 1))
    };
    let total = ratio * d.final_drive;
    let through = |torque: f64| torque * total / r;
    let peak = d.torque_curve.iter().map(|p| p[1]).fold(0.0, f64::max);
    let push = through(peak * d.driveline_efficiency);
    let how = |what: &str, force: f64| {
        format!(
            "{what} through {gear} (ratio {ratio} × final_drive {} / wheel_radius {r} m) is \
             {force:.0} N at the tyres, {:.2} times the car's weight ({} kg × {STANDARD_GRAVITY} \
             m/s² = {weight:.0} N)",
            d.final_drive,
            force / weight,
            s.body.mass
        )
    };
    if push > MAX_DRIVE_WEIGHTS * weight {
        return Err(fail(
            "torque_curve",
            peak,
            format!(
                "a peak torque of at most {:.1} (N·m): {}; at most {MAX_DRIVE_WEIGHTS}",
                MAX_DRIVE_WEIGHTS * weight * r / (total * d.driveline_efficiency),
                how(
                    &format!(
                        "{peak} N·m × driveline_efficiency {}",
                        d.driveline_efficiency
                    ),
                    push
                )
            ),
        ));
    }
    for (field, torque, most, what) in [
        (
            "engine_braking",
            d.engine_braking,
            MAX_DRIVE_WEIGHTS,
            "engine braking",
        ),
        (
            "clutch_torque",
            d.clutch_torque,
            MAX_CLUTCH_WEIGHTS,
            "the clutch's torque",
        ),
    ] {
        let force = through(torque);
        if force > most * weight {
            return Err(fail(
                field,
                torque,
                format!(
                    "at most {:.1} (N·m): {}; at most {most}",
                    most * weight * r / total,
                    how(what, force)
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each rule, broken on the bmw320i with every field in range, names the field and gives
    /// the numbers it compared.
    #[test]
    fn each_rule_names_its_field_and_gives_its_numbers() {
        type Edit = fn(&mut VehicleSettings);
        let cases: [(&str, &str, Edit); 15] = [
            // The reproducers: 464 m under flat ground after 10 s, and 476 m.
            ("inertia[0]", "within a factor 4", |s| {
                s.body.inertia = [0.01; 3]
            }),
            ("inertia[0]", "within a factor 4", |s| {
                s.body.mass = 500_000.0
            }),
            ("inertia[1]", "sum of the other two", |s| {
                s.body.inertia = [500.0, 2000.0, 600.0]
            }),
            ("inertia[2]", "within a factor 4", |s| {
                let i = s.inertia_vs();
                s.body.inertia = [
                    i.x,
                    i.y,
                    4.1 * RigidBody::box_inertia(
                        s.body.mass,
                        Vec3::from_array(s.body.chassis_size),
                    )
                    .z,
                ];
            }),
            ("wheel_inertia", "m r² / 4", |s| {
                s.body.wheel_inertia = 40.0
            }),
            ("suspension_stiffness", "Hz", |s| {
                s.suspension.suspension_stiffness = 1e7
            }),
            ("suspension_stiffness", "compress", |s| {
                s.suspension.suspension_rest_length = 0.05
            }),
            ("suspension_damping", "damping ratio", |s| {
                s.suspension.suspension_damping = 1e5
            }),
            ("anti_roll_rear", "in roll", |s| {
                s.suspension.anti_roll_rear = 3e6
            }),
            ("chassis_offset[1]", "into the ground", |s| {
                s.body.chassis_offset[1] = -0.2
            }),
            ("torque_curve", "times the car's weight", |s| {
                s.drivetrain.torque_curve[4][1] = 2000.0
            }),
            ("engine_braking", "engine braking through", |s| {
                s.drivetrain.engine_braking = 5000.0
            }),
            ("clutch_torque", "the clutch's torque", |s| {
                s.drivetrain.clutch_torque = 5000.0
            }),
            ("handbrake_force", "times the car's weight", |s| {
                s.brakes.handbrake_force = 2e5
            }),
            ("downforce", "at top_speed", |s| s.body.downforce = 20.0),
        ];
        for (field, words, edit) in cases {
            let mut s = VehicleSettings::bmw320i();
            edit(&mut s);
            let e = s.validate().expect_err(field);
            assert_eq!(e.field, field, "{e}");
            let msg = e.to_string();
            assert!(msg.contains(words), "{msg}");
            assert!(
                msg.matches(|c: char| c.is_ascii_digit()).count() >= 4,
                "the numbers: {msg}"
            );
        }
    }

    /// A rigid-wheeled car has no springs to check: its suspension fields are not used.
    #[test]
    fn rigid_wheels_skip_the_spring_rules() {
        let mut s = VehicleSettings::bmw320i();
        s.suspension.suspension_stiffness = 1.0;
        assert_eq!(s.validate().unwrap_err().field, "suspension_stiffness");
        s.suspension.contact = Contact::Rigid;
        s.validate().unwrap();
    }

    /// Every preset keeps every rule with room to spare: its numbers, against the bounds.
    #[test]
    fn presets_keep_every_rule_with_room() {
        for name in super::super::PRESETS {
            let s = VehicleSettings::preset(name).unwrap();
            let m = s.body.mass;
            let i = s.inertia_vs().to_array();
            let b = RigidBody::box_inertia(m, Vec3::from_array(s.body.chassis_size)).to_array();
            for k in 0..3 {
                let f = i[k] / b[k];
                assert!((0.5..=2.0).contains(&f), "{name} inertia[{k}] {f}");
            }
            let hz = f64::sqrt(4.0 * s.suspension.suspension_stiffness / m)
                / (2.0 * core::f64::consts::PI);
            assert!((1.0..=3.0).contains(&hz), "{name} {hz} Hz");
            let w = m * STANDARD_GRAVITY;
            assert!(s.brakes.brake_force / w < 2.0, "{name}");
        }
    }
}
