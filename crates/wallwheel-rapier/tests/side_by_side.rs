//! wallwheel and Rapier's `DynamicRayCastVehicleController`, the same car (the `bmw320i`) in
//! the same Rapier world, scene by scene (`wallwheel_rapier::compare`; docs/rapier.md has the
//! figures). Each test narrates what should happen and asserts it for both.

use wallwheel::VehicleSettings;
use wallwheel_rapier::compare::{self, Which};

/// Parked across a 15° slope with the brakes on for 30 s. wallwheel's rest hold stiffens the
/// walls and the friction circle holds the car like static friction: it moves less than 1 mm
/// (measured 0.12 mm). Rapier's controller creeps downhill: more than 0.5 m (measured 1.02 m).
#[test]
fn parked_on_a_15_degree_slope_for_30_s() {
    let (ww, _) = compare::creep(Which::Wallwheel, 15.0, 30.0);
    let (rp, _) = compare::creep(Which::Rapier, 15.0, 30.0);
    assert!(ww < 1e-3, "wallwheel crept {ww} m");
    assert!(rp > 0.5, "rapier crept {rp} m");
}

/// Full brakes from 15 m/s straight down a 10° slope. The tyres can give at most μ g cos θ,
/// gravity pulls g sin θ downhill: with μ = 1 the car stops in v² / (2 g (cos θ − sin θ)) =
/// 14.14 m at best. wallwheel stops within 3 % of it (measured 14.20 m, 1.93 s). Rapier's
/// controller stops in less than half of it (measured 6.77 m in 1.15 s: 1.7 g of braking on a
/// μ = 1 road): its brake impulse is not bounded by the tyre's grip.
#[test]
fn braking_on_a_10_degree_slope() {
    let s = VehicleSettings::bmw320i();
    let a = 10f64.to_radians();
    let mu = s.tyre.tyre_grip; // asphalt's friction is 1
    let best = 15.0f64.powi(2) / (2.0 * 9.81 * (mu * libm::cos(a) - libm::sin(a)));
    let (ww, _) = compare::braking(Which::Wallwheel, 10.0, 15.0);
    let (rp, _) = compare::braking(Which::Rapier, 10.0, 15.0);
    let (d, _) = ww.expect("wallwheel stops");
    assert!(
        (d / best - 1.0).abs() < 0.03,
        "wallwheel {d} m, friction-limited {best} m"
    );
    let (d, _) = rp.expect("rapier stops");
    assert!(d < 0.5 * best, "rapier {d} m");
}

/// A 1000 kg plank on frictionless ground, the car on it, 2 s of full throttle. Nothing outside
/// pushes along the ground, so the momentum of car and plank together must stay zero. wallwheel
/// applies each wheel's impulse to the plank too: the plank slides back (measured −5.6 m/s) and
/// the total momentum is 0.2 % of the car's (−8.9 of 5560 kg·m/s). Rapier's controller pushes
/// only the car: the plank does not move and the momentum grows with the car's.
#[test]
fn a_plank_on_ice_moves_back_and_momentum_is_conserved() {
    let ww = compare::plank_on_ice(Which::Wallwheel);
    let rp = compare::plank_on_ice(Which::Rapier);
    assert!(ww.car_v > 3.0 && ww.plank_v < -3.0, "{ww:?}");
    assert!(ww.total_p.abs() < 0.01 * ww.car_p, "{ww:?}");
    assert!(rp.plank_v.abs() < 1e-6, "{rp:?}");
    assert!((rp.total_p - rp.car_p).abs() < 1e-6 * rp.car_p, "{rp:?}");
}

/// A seesaw whose collider the chassis does not touch: only the wheels can tip it. Driving over
/// it, wallwheel's wheels push it down ahead of the hinge and it tips to the other side
/// (+5.3° to −5.3°). Under Rapier's controller the car drives up it and off its raised end
/// while it stays where it was, to a millionth of a radian.
#[test]
fn a_seesaw_tips_under_the_wheels() {
    let (start, lo, _) = compare::seesaw(Which::Wallwheel);
    assert!(
        start > 0.09 && lo < -0.09,
        "wallwheel: from {start} to {lo} rad"
    );
    let (start, lo, hi) = compare::seesaw(Which::Rapier);
    assert!(hi - lo < 1e-6, "rapier: {start} {lo} {hi}");
}

/// A 200 kg crate 4 m ahead, full throttle for 4 s: Rapier handles the chassis' contact with it
/// for both cars, so both push it away (wallwheel 14.3 m, Rapier's controller 23.6 m: it has no
/// drivetrain and is given wallwheel's first-gear peak force all the way).
#[test]
fn pushing_a_200_kg_crate() {
    for w in Which::BOTH {
        let (moved, car_v, crate_v) = compare::push_crate(w);
        assert!(moved > 10.0, "{w:?}: the crate moved {moved} m");
        assert!(
            (car_v - crate_v).abs() < 0.5,
            "{w:?}: pushing it: {car_v} {crate_v}"
        );
    }
}

/// A jump off a 15° ramp 1.2 m high at 20 m/s: both fly (wallwheel 1.15 s, 17.6 m; Rapier's
/// controller 1.28 s, 21.5 m) and land upright on four wheels.
#[test]
fn jumping_a_ramp_and_landing() {
    for w in Which::BOTH {
        let ((up, down, air, pitch, upright), _) = compare::jump(w);
        assert!(
            air > 0.8 && down - up > 12.0,
            "{w:?}: {air} s, {up}..{down} m"
        );
        assert!(
            pitch < 0.3 && upright,
            "{w:?}: pitch {pitch}, upright {upright}"
        );
    }
}

/// A platform moving sideways at 2 m/s under a parked car. wallwheel's wheels hold the car
/// relative to the ground under them: it is carried along (it slips 0.21 m while the platform
/// jumps from rest to 2 m/s) and stays on. Rapier's controller holds the car still in the world:
/// the platform slides away beneath it (7.4 m in 4 s) and the car falls off.
#[test]
fn riding_a_moving_platform() {
    let (slid, on) = compare::platform(Which::Wallwheel);
    assert!(slid < 0.3 && on, "wallwheel slid {slid} m, on: {on}");
    let (slid, on) = compare::platform(Which::Rapier);
    assert!(slid > 5.0 && !on, "rapier slid {slid} m, on: {on}");
}

/// docs/rapier.md's figures are what the scenes draw today: each committed SVG in docs/figures/
/// has the bytes [`wallwheel_rapier::figures::figures`] gives. A change that moves a scene reruns
/// `cargo run --release -p wallwheel-rapier --example side_by_side` and commits the figures (and
/// the table's numbers it prints).
#[test]
fn the_committed_figures_are_current() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/figures");
    let figures = wallwheel_rapier::figures::figures();
    assert_eq!(figures.len(), 4);
    let stale: Vec<&str> = figures
        .iter()
        .filter(|(name, svg)| {
            std::fs::read_to_string(dir.join(format!("{name}.svg")))
                .ok()
                .as_ref()
                != Some(svg)
        })
        .map(|(name, _)| *name)
        .collect();
    assert!(
        stale.is_empty(),
        "docs/figures/{{{}}}.svg differ from what the scenes draw: rerun `cargo run --release -p \
         wallwheel-rapier --example side_by_side`",
        stale.join(",")
    );
}
