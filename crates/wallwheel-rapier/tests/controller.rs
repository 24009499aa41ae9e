//! The controller's contract: named errors, collision groups, its own chassis skipped, the same
//! bits on every run.

use rapier3d_f64::prelude::*;
use wallwheel::{Controls, Model, Placement, VehicleSettings};
use wallwheel_rapier::{
    chassis_body, chassis_collider, compare, ControllerError, VehicleController,
};

fn world_with_car() -> (PhysicsWorld, RigidBodyHandle, VehicleSettings) {
    let (mut world, s) = compare::Scene::empty();
    compare::flat(&mut world);
    let (h, _) = world.insert(chassis_body(&s), chassis_collider(&s));
    (world, h, s)
}

/// Every misuse is a named error, never a panic: a kinematic model, a chassis handle that is
/// gone, a fixed body as chassis, gravity with a horizontal part, a NaN control.
#[test]
fn misuse_is_a_named_error() {
    let (mut world, h, s) = world_with_car();
    let e = VehicleController::new(h, s.clone(), Model::AngularVelocity).unwrap_err();
    assert_eq!(e, ControllerError::Kinematic(Model::AngularVelocity));
    assert!(e.to_string().contains("kinematic"));
    let mut car = VehicleController::new(h, s.clone(), Model::Default).unwrap();
    car.place(&mut world, Placement::at(0.0, 0.0)).unwrap();
    world.gravity = Vector::new(1.0, -9.81, 0.0);
    let e = car
        .update_world(&mut world, &Controls::default())
        .unwrap_err();
    assert!(matches!(e, ControllerError::Gravity(_)), "{e}");
    world.gravity = Vector::new(0.0, -9.81, 0.0);
    let nan = Controls {
        throttle: f64::NAN,
        ..Default::default()
    };
    let e = car.update_world(&mut world, &nan).unwrap_err();
    assert!(e.to_string().contains("throttle"), "{e}");
    let fixed = world.insert_body(RigidBodyBuilder::fixed());
    let mut bad = VehicleController::new(fixed, s.clone(), Model::Default).unwrap();
    assert_eq!(
        bad.update_world(&mut world, &Controls::default()),
        Err(ControllerError::NotDynamic)
    );
    world.remove_body(h);
    assert_eq!(
        car.update_world(&mut world, &Controls::default()),
        Err(ControllerError::NoChassis)
    );
}

/// The wheels honour collision groups: a deck 1 m above the ground that the wheels' groups
/// leave out is not there for them, so the car placed above it drops through to the ground; the
/// same deck in the groups holds it up. Without wheel groups of their own the wheels take the
/// chassis collider's, which leave the deck out too.
#[test]
fn wheels_honour_collision_groups() {
    let all = InteractionGroups::all();
    let no_deck = InteractionGroups::new(Group::ALL, !Group::GROUP_3, InteractionTestMode::And);
    for (groups, expect_y) in [(Some(all), 1.0), (Some(no_deck), 0.0), (None, 0.0)] {
        let (mut world, h, s) = world_with_car();
        let deck = InteractionGroups::new(Group::GROUP_3, Group::ALL, InteractionTestMode::And);
        let body = world.insert_body(RigidBodyBuilder::fixed());
        world.insert_collider(
            ColliderBuilder::cuboid(10.0, 0.05, 10.0)
                .translation(Vector::new(0.0, 0.95, 0.0))
                .friction(1.0)
                .collision_groups(deck),
            Some(body),
        );
        // The chassis does not collide with the deck either way: only the wheels decide.
        let cc = world.bodies[h].colliders()[0];
        world.colliders[cc].set_collision_groups(InteractionGroups::new(
            Group::GROUP_1,
            !Group::GROUP_3,
            InteractionTestMode::And,
        ));
        let mut car = VehicleController::new(h, s, Model::Default).unwrap();
        car.wheel_groups = groups;
        car.place(&mut world, Placement::at(0.0, 0.0).below(3.0))
            .unwrap();
        for _ in 0..180 {
            car.update_world(&mut world, &Controls::default()).unwrap();
            world.step();
        }
        let y = world.bodies[h].center_of_mass().y - 0.58;
        assert!(
            (y - expect_y).abs() < 0.1,
            "wheel groups {groups:?}: car {y} m up"
        );
    }
}

/// The wheels never see their own chassis: a second, massless collider on the chassis body
/// that reaches 1.5 m below it, through every wheel's cast (in no solver group, so Rapier
/// applies no contact of its), leaves the car riding where it rides without it. Seen by the
/// wheels, it would be ground at their mounts.
#[test]
fn the_wheels_never_see_their_own_chassis() {
    let ride = |skirt: bool| {
        let (mut world, h, s) = world_with_car();
        if skirt {
            // In the wheels' collision groups, out of every solver group: Rapier finds its
            // contacts with the ground but applies none.
            world.insert_collider(
                ColliderBuilder::cuboid(1.5, 0.75, 2.5)
                    .translation(Vector::new(0.0, -0.75, 0.0))
                    .density(0.0)
                    .solver_groups(InteractionGroups::none()),
                Some(h),
            );
        }
        let mut car = VehicleController::new(h, s, Model::Default).unwrap();
        car.place(&mut world, Placement::at(0.0, 0.0)).unwrap();
        for _ in 0..120 {
            car.update_world(&mut world, &Controls::default()).unwrap();
            world.step();
        }
        let b = &world.bodies[h];
        (b.center_of_mass().y, b.linvel().length())
    };
    let ((y0, v0), (y1, v1)) = (ride(false), ride(true));
    assert!(v0 < 1e-3 && v1 < 1e-3, "at rest: {v0} and {v1} m/s");
    assert!(
        (y1 - y0).abs() < 1e-6,
        "with the skirt {y1} m, without {y0} m"
    );
}

/// The same scene run twice gives the same bits: the chassis state after the crate push.
#[test]
fn a_run_repeats_bit_for_bit() {
    let run = || {
        let (world, s) = compare::Scene::empty();
        let mut world = world;
        compare::flat(&mut world);
        compare::dynamic_box(&mut world, [0.5, 0.5, 0.5], [0.0, 0.5, 7.0], 200.0, 0.6);
        let mut scene = compare::Scene::with_car(
            world,
            s,
            compare::Which::Wallwheel,
            Placement::at(0.0, 0.0),
            0.5,
        );
        let c = Controls {
            throttle: 1.0,
            steer: 0.1,
            ..Default::default()
        };
        scene.run(&c, 3.0);
        let b = scene.body();
        let (p, v, q) = (b.translation(), b.linvel(), *b.rotation());
        [p.x, p.y, p.z, v.x, v.y, v.z, q.x, q.y, q.z, q.w].map(f64::to_bits)
    };
    assert_eq!(run(), run());
}

/// Cars push and are pushed: two wallwheel cars in one world, Rapier handling the chassis
/// contact between them. The first rolls at 10 m/s (coasting in gear, it slows to about
/// 8.9 m/s) into the second, parked 12 m ahead with nothing on (no brakes, no throttle).
/// Rapier's contacts have no restitution, so the impact is inelastic: two equal masses share
/// the momentum and move on together at half the striker's speed (measured 8.87 m/s, then
/// 4.36 and 4.47 m/s). Over the impact's step the pair's momentum is conserved within 1 %
/// (measured 0.2 %); afterwards the ground is an outside force again: the striker's wheels and
/// engine, still turning at its old speed, drive the pair on a little, and half a second later
/// the cars still move together.
#[test]
fn a_car_rear_ends_a_parked_car_and_pushes_it() {
    let (mut world, s) = compare::Scene::empty();
    compare::flat(&mut world);
    let (a, _) = world.insert(chassis_body(&s), chassis_collider(&s));
    let (b, _) = world.insert(chassis_body(&s), chassis_collider(&s));
    let mut striker = VehicleController::new(a, s.clone(), Model::Default).unwrap();
    let mut parked = VehicleController::new(b, s.clone(), Model::Default).unwrap();
    striker
        .place(&mut world, Placement::at(0.0, 0.0).moving(10.0))
        .unwrap();
    parked.place(&mut world, Placement::at(0.0, 12.0)).unwrap();
    let coast = Controls::default();
    let m = s.body.mass;
    // (step, striker's speed, the pair's momentum) before the parked car moves, just after
    // the impact, half a second later.
    let mut before = (0, 0.0, 0.0);
    let mut impact = None;
    let mut later = None;
    for k in 0..240 {
        let (va, vb) = (world.bodies[a].linvel().z, world.bodies[b].linvel().z);
        if vb < 0.1 {
            before = (k, va, m * (va + vb));
        } else if k == before.0 + 1 {
            impact = Some((m * (va + vb), va, vb));
        } else if k == before.0 + 31 {
            later = Some((va, vb));
        }
        striker.update_world(&mut world, &coast).unwrap();
        parked.update_world(&mut world, &coast).unwrap();
        world.step();
    }
    let (_, v0, p0) = before;
    let (p1, va, vb) = impact.expect("the cars met");
    assert!(v0 > 8.0, "the striker came at {v0} m/s");
    assert!((p1 / p0 - 1.0).abs() < 0.01, "momentum {p0} then {p1}");
    for v in [va, vb] {
        assert!(
            (v / (0.5 * v0) - 1.0).abs() < 0.05,
            "{va} and {vb} m/s after the impact at {v0} m/s"
        );
    }
    let (va, vb) = later.unwrap();
    assert!(
        vb > 0.4 * v0 && (va - vb).abs() < 0.5,
        "then {va}, {vb} m/s"
    );
    assert!(world.bodies[b].translation().z > 14.0);
}
