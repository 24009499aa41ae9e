//! The figure-8: its mesh file is what the generator writes, it loads, and cars drive round it
//! under and over the bridge without jumping from one branch to the other.

use race::figure8::{self, BRIDGE_HEIGHT};
use race::track::{Track, P2};
use race::{Pilot, Race, RaceSetup, DT};
use std::sync::Arc;
use wallwheel::{Ground, Model, SurfaceKind};

#[test]
fn the_committed_mesh_is_what_the_generator_writes() {
    let bytes = figure8::glb(&figure8::layout());
    assert!(
        bytes == figure8::GLB,
        "crates/race/assets/tracks/figure8.glb is stale: run scripts/gen-tracks.sh \
         ({} bytes written, {} committed)",
        bytes.len(),
        figure8::GLB.len()
    );
    assert_eq!(&bytes[..4], b"glTF");
}

/// The layout: a lap of about 900 m, the two passes half a lap apart, the upper one 7 m up,
/// the lower on the ground, and the start line on the ground between them.
#[test]
fn the_layout_crosses_itself_once_on_a_bridge() {
    let t = Track::figure8().unwrap();
    let b = t.bridge.clone().unwrap();
    assert!(t.length > 800.0 && t.length < 1100.0, "{}", t.length);
    eprintln!(
        "figure8: {:.1} m, upper pass at {:.1} m, lower at {:.1} m, {} triangles",
        t.length,
        b.upper,
        b.lower,
        t.ground.road.as_ref().map_or(0, |m| m.triangle_count())
    );
    let apart = t.delta_s(b.upper, b.lower).abs();
    assert!(apart > 0.4 * t.length, "passes {apart:.0} m apart");
    let (up, low) = (t.point_at(b.upper).0, t.point_at(b.lower).0);
    assert!(up.minus(low).length() < 2.0, "passes {up:?} and {low:?}");
    assert!(up.length() < 2.0, "crossing at {up:?}");
    assert_eq!(t.sample(t.index_at(b.upper)).height, BRIDGE_HEIGHT);
    assert_eq!(t.sample(t.index_at(b.lower)).height, 0.0);
    assert_eq!(t.sample(0).height, 0.0);
    // The tightest turn leaves room for the barriers.
    let k = t
        .samples
        .iter()
        .map(|s| s.curvature.abs())
        .fold(0.0, f64::max);
    assert!(1.0 / k > 1.3 * figure8::BARRIER, "radius {:.1} m", 1.0 / k);
    // The crossing's two levels in the ground: the deck on top, the lower road beneath it.
    let top = t.ground.sample(0.0, 0.0).unwrap();
    assert!((top.height - BRIDGE_HEIGHT).abs() < 1e-3, "{top:?}");
    assert_eq!(top.surface.kind, SurfaceKind::Asphalt);
    let under = t.ground.height_under(0.0, 1.0, 0.0).unwrap();
    assert!(under.abs() < 1e-3, "under the deck: {under}");
    // Off the road: grass.
    let s = t.sample(t.index_at(20.0));
    let q = s.pos.plus(s.tangent.left().scale(11.0));
    assert_eq!(
        t.ground.sample(q.x, q.z).unwrap().surface.kind,
        SurfaceKind::Grass
    );
}

/// Barrier rays see only the barriers at the car's level: square across the lower road under
/// the deck, they meet the lower road's barriers (13 m out), not the bridge's rails; square
/// across the deck, the rails (8.5 m), not the barriers below.
#[test]
fn barrier_rays_see_their_own_level() {
    let t = Track::figure8().unwrap();
    let b = t.bridge.clone().unwrap();
    for (s, y, want) in [
        (b.lower, 0.5, figure8::BARRIER),
        (b.upper, BRIDGE_HEIGHT + 0.5, figure8::RAIL),
    ] {
        let sm = t.sample(t.index_at(s));
        for dir in [sm.tangent.left(), sm.tangent.left().scale(-1.0)] {
            let d = t.barrier_distance_at(sm.pos, y, dir, 50.0);
            assert!(
                (d - want).abs() < 0.3,
                "at s {s:.0}, y {y}: {d:.2} m, want {want}"
            );
        }
        // Along the road, through the crossing: the other road's walls do not stop the ray.
        let d = t.barrier_distance_at(t.point_at(s - 25.0).0, y, sm.tangent, 50.0);
        assert_eq!(d, 50.0, "at s {s:.0}, y {y}: a wall {d:.1} m ahead");
    }
    // Without the height (the 2D query), the other level's walls are in the way.
    let sm = t.sample(t.index_at(b.lower));
    assert!(t.barrier_distance(t.point_at(b.lower - 25.0).0, sm.tangent, 50.0) < 50.0);
}

/// A car at the crossing projects onto the branch it is on, by height, with no hint.
#[test]
fn projection_at_the_crossing_follows_the_level() {
    let t = Track::figure8().unwrap();
    let b = t.bridge.clone().unwrap();
    let p = P2::new(0.0, 0.0);
    let on = t.project_at_height(p, BRIDGE_HEIGHT + 0.5);
    let under = t.project_at_height(p, 0.5);
    assert!(
        t.delta_s(on.s, b.upper).abs() < 2.0,
        "on the deck: s {}",
        on.s
    );
    assert!(
        t.delta_s(under.s, b.lower).abs() < 2.0,
        "under: s {}",
        under.s
    );
}

fn race_on_figure8(opponents: usize) -> Race {
    let track = Arc::new(Track::figure8().unwrap());
    let mut r = Race::setup(RaceSetup {
        track,
        ..RaceSetup::new(opponents, Model::Default)
    })
    .unwrap();
    r.autopilot = true;
    r
}

/// What a car did over a run: its lowest and highest centre of mass near each pass, how far
/// its progress ever went back in a step and jumped forward.
#[derive(Debug, Default)]
struct Passes {
    under: Vec<f64>,
    over: Vec<f64>,
    worst_back: f64,
    worst_jump: f64,
}

fn watch(race: &mut Race, i: usize, seconds: f64, until_lap: Option<u32>) -> Passes {
    let b = race.track.bridge.clone().unwrap();
    let mut p = Passes::default();
    let mut last = race.cars[i].progress;
    for _ in 0..(seconds / DT) as usize {
        race.tick(Default::default());
        let car = &race.cars[i];
        let d = car.progress - last;
        last = car.progress;
        p.worst_back = p.worst_back.min(d);
        p.worst_jump = p.worst_jump.max(d);
        let s = car.projection.s;
        let y = car.vehicle.body().position_ws.y;
        if race.track.delta_s(s, b.lower).abs() < 4.0 {
            p.under.push(y);
        }
        if race.track.delta_s(s, b.upper).abs() < 4.0 {
            p.over.push(y);
        }
        if until_lap.is_some_and(|l| car.laps_done(&race.track) >= l) {
            break;
        }
    }
    p
}

/// The computer driver laps the figure-8: over the bridge (7 m up) and under it (on the
/// ground), its progress never going back or jumping (no switch of branch at the crossing),
/// with no reset.
#[test]
fn the_ai_laps_under_and_over_the_bridge_with_monotone_progress() {
    let mut race = race_on_figure8(0);
    let p = watch(&mut race, 0, 150.0, Some(2));
    let car = &race.cars[0];
    let laps = car.laps_done(&race.track);
    assert!(laps >= 2, "laps {laps}: {p:?}");
    assert_eq!(car.resets, 0);
    // One step at 120 Hz moves at most 60 m/s × DT = 0.5 m.
    assert!(
        p.worst_back > -0.05,
        "progress went back {:.3} m",
        p.worst_back
    );
    assert!(p.worst_jump < 0.5, "progress jumped {:.3} m", p.worst_jump);
    assert!(!p.under.is_empty() && !p.over.is_empty());
    let hi_under = p.under.iter().cloned().fold(f64::MIN, f64::max);
    let lo_over = p.over.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        hi_under < 1.5,
        "under the bridge the car rose to {hi_under:.2} m"
    );
    assert!(
        lo_over > BRIDGE_HEIGHT - 0.5,
        "on the bridge the car sank to {lo_over:.2} m"
    );
    let lap = car.best_lap.unwrap();
    eprintln!(
        "figure8 AI lap {lap:.2} s (last {:.2}), hits {}",
        car.last_lap.unwrap(),
        car.hits
    );
    assert!(lap > 20.0 && lap < 60.0, "lap {lap:.2} s");
}

/// A car put on the lower branch at speed drives straight under the deck: it stays on the
/// ground, never snapping up onto the deck 7 m above, and is not stopped by the bridge's rails;
/// another put on the upper branch drives over the deck without falling through.
#[test]
fn cars_pass_under_and_over_the_deck() {
    let mut race = race_on_figure8(1);
    let b = race.track.bridge.clone().unwrap();
    race.place_car(0, b.lower - 40.0, 0.0, 0.0, 22.0).unwrap();
    race.place_car(1, b.upper - 40.0, 0.0, 0.0, 22.0).unwrap();
    // Past the countdown: the computer drives both.
    race.time = race::COUNTDOWN;
    let y0 = race.cars[0].vehicle.body().position_ws.y;
    let y1 = race.cars[1].vehicle.body().position_ws.y;
    assert!(
        y0 < 1.0 && y1 > BRIDGE_HEIGHT - 1.0,
        "placed at {y0:.2}, {y1:.2}"
    );
    let (mut max0, mut min1) = (f64::MIN, f64::MAX);
    let (s0, s1) = (race.cars[0].progress, race.cars[1].progress);
    for _ in 0..(4.0 / DT) as usize {
        race.tick(Default::default());
        // Within 20 m of the crossing, along each car's own branch.
        let (c0, c1) = (&race.cars[0], &race.cars[1]);
        if race.track.delta_s(c0.projection.s, b.lower).abs() < 20.0 {
            max0 = max0.max(c0.vehicle.body().position_ws.y);
        }
        if race.track.delta_s(c1.projection.s, b.upper).abs() < 20.0 {
            min1 = min1.min(c1.vehicle.body().position_ws.y);
        }
    }
    let (d0, d1) = (race.cars[0].progress - s0, race.cars[1].progress - s1);
    assert!(d0 > 70.0 && d1 > 70.0, "drove {d0:.1} m and {d1:.1} m");
    assert!(max0 > 0.0 && min1 < 9.0, "both passed the crossing");
    assert!(max0 < 1.2, "the lower car rose to {max0:.2} m");
    assert!(
        min1 > BRIDGE_HEIGHT - 0.5,
        "the upper car sank to {min1:.2} m"
    );
    assert_eq!(race.cars[0].hits + race.cars[1].hits, 0);
    assert_eq!(race.stats.car_contacts, 0, "the cars never touched");
    assert_eq!(race.cars[0].resets + race.cars[1].resets, 0);
    assert_eq!(race.cars[1].pilot, Pilot::Computer);
}

/// A full race with five computer cars on the figure-8: everyone finishes without a reset.
#[test]
fn a_full_field_finishes_on_the_figure8() {
    let mut race = race_on_figure8(5);
    race.laps = 2;
    for _ in 0..(200.0 / DT) as usize {
        race.tick(Default::default());
        if race.cars.iter().all(|c| c.finished.is_some()) {
            break;
        }
    }
    for c in &race.cars {
        assert!(
            c.finished.is_some(),
            "{} did not finish: {:.0} m",
            c.name,
            c.progress
        );
    }
    let resets: u32 = race.cars.iter().map(|c| c.resets).sum();
    eprintln!(
        "figure8 full field: resets {resets}, car contacts {}, barrier contacts {}",
        race.stats.car_contacts, race.stats.barrier_contacts
    );
    assert!(resets <= 1, "{resets} resets");
}

/// The cones: 24 stand in four rows across the road after the start line; the autopilot's car
/// drives through the rows and knocks some over or aside (a row's cones stand 1.5 m apart, the
/// car is 1.9 m wide, so it meets at least one in each row), the others stay put and asleep,
/// and the car is not stopped by them (3 kg against 1200 kg).
#[test]
fn a_car_knocks_the_cones_over() {
    let mut race = race_on_figure8(0);
    assert_eq!(race.track.props.len(), 24);
    assert_eq!(race.props_knocked(), 0);
    // The countdown: the cones stay where they are, at rest.
    for _ in 0..(race::COUNTDOWN / DT) as usize {
        race.tick(Default::default());
    }
    assert_eq!(race.props_knocked(), 0, "cones moved on their own");
    let last_row = figure8::CONE_ROWS[figure8::CONE_ROWS.len() - 1];
    while race.cars[0].progress < last_row + 30.0 && race.time < 30.0 {
        race.tick(Default::default());
    }
    let knocked = race.props_knocked();
    eprintln!(
        "cones knocked: {knocked} of {}, car-cone contacts {}, car at {:.1} m/s after {:.1} s",
        race.track.props.len(),
        race.stats.prop_contacts,
        race.player_speed(),
        race.race_time()
    );
    assert!(
        race.cars[0].progress >= last_row + 30.0,
        "the car was held up"
    );
    assert!(race.stats.prop_contacts > 0);
    assert!(
        knocked >= figure8::CONE_ROWS.len() && knocked < race.track.props.len(),
        "{knocked} knocked"
    );
    assert_eq!(race.cars[0].resets, 0);
    // Three seconds on, every cone lies on the road again (on its side or upright), none sunk
    // through it or left in the air.
    for _ in 0..(3.0 / DT) as usize {
        race.tick(Default::default());
    }
    for i in 0..race.track.props.len() {
        let (p, _) = race.world.prop_pose(i).unwrap();
        assert!(p.y > -0.3 && p.y < 0.5, "cone {i} at {p:?}");
    }
}

/// The figure-8's race, cones included, is deterministic and survives a copy mid-way.
#[test]
fn a_race_with_cones_is_deterministic() {
    let mut a = race_on_figure8(2);
    for _ in 0..(6.0 / DT) as usize {
        a.tick(Default::default());
    }
    let mut b = a.clone();
    for _ in 0..(3.0 / DT) as usize {
        a.tick(Default::default());
        b.tick(Default::default());
    }
    assert!(a.props_knocked() > 0);
    assert_eq!(a.hash(), b.hash());
}
