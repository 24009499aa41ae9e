//! Numbers the car takes from outside its settings: a ground's answers and gravity, impulses,
//! restored states and engine bodies. Each bad one is a named error and leaves the car as it
//! was; none becomes a NaN state (issue 14, item 6).

use wallwheel::{
    Cast, Controls, Ground, GroundError, Hit, Model, PlaceError, Placement, Plane, Quat, RigidBody,
    StepError, Surface, Vec3, Vehicle, VehicleSettings, World, HASH_SEED, MAX_STATE_POSITION,
    MAX_STATE_SPEED,
};

const DT: f64 = 1.0 / 60.0;

fn hash(v: &Vehicle) -> u64 {
    let mut h = HASH_SEED;
    v.state().hash_into(&mut h);
    h
}

fn parked() -> Vehicle {
    let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
    v.place(&Plane::flat(), Placement::at(0.0, 0.0).moving(10.0))
        .unwrap();
    v.step(&Plane::flat(), &Controls::default(), DT).unwrap();
    v
}

/// Flat ground that spoils one part of its hits.
struct Spoiled(fn(&mut Hit));

impl Ground for Spoiled {
    fn cast(&self, cast: &Cast) -> Option<Hit> {
        let mut h = Plane::flat().cast(cast)?;
        (self.0)(&mut h);
        Some(h)
    }
}

/// A ground's cast hit with a NaN or infinite number, a normal that is not a unit vector, a
/// negative distance or friction: the step is refused naming the hit's field, and the car is
/// bit for bit what it was. Without the check the NaN normal reached the body's velocity in the
/// same step.
#[test]
fn bad_cast_hits_are_named_errors_and_the_car_is_unchanged() {
    type Spoil = fn(&mut Hit);
    let cases: [(&str, Spoil); 7] = [
        ("hit.normal_ws", |h| {
            h.normal_ws = Vec3::new(f64::NAN, 1.0, 0.0)
        }),
        ("hit.normal_ws", |h| h.normal_ws = Vec3::new(0.0, 2.0, 0.0)),
        ("hit.point_ws", |h| h.point_ws.y = f64::INFINITY),
        ("hit.distance", |h| h.distance = f64::NAN),
        ("hit.distance", |h| h.distance = -1.0),
        ("hit.surface.friction", |h| h.surface.friction = -0.5),
        ("hit.velocity_ws", |h| h.velocity_ws.x = f64::NEG_INFINITY),
    ];
    for (field, spoil) in cases {
        let mut v = parked();
        let before = hash(&v);
        let telemetry = *v.telemetry();
        let e = v
            .step(&Spoiled(spoil), &Controls::default(), DT)
            .unwrap_err();
        match &e {
            StepError::Ground(GroundError::Answer { field: f, .. }) => assert_eq!(*f, field),
            other => panic!("{field}: {other:?}"),
        }
        assert!(e.to_string().contains(field), "{e}");
        assert_eq!(hash(&v), before, "{field}: the car changed");
        assert_eq!(*v.telemetry(), telemetry);
        // The engine's wheel step refuses it too.
        let e = v
            .step_wheels(&Spoiled(spoil), &Controls::default(), DT)
            .unwrap_err();
        assert!(matches!(e, StepError::Ground(_)), "{e:?}");
        assert_eq!(hash(&v), before);
        // And the car goes on on good ground.
        v.step(&Plane::flat(), &Controls::default(), DT).unwrap();
    }
}

/// A broken plane (NaN slope) and a ground whose sample is NaN: placing on them is a named error
/// and the car stays where it was.
#[test]
fn bad_grounds_and_samples_are_named_errors() {
    let broken = Plane::new(f64::NAN, Surface::ASPHALT);
    let mut v = parked();
    let before = hash(&v);
    let e = v.place(&broken, Placement::at(0.0, 0.0)).unwrap_err();
    assert!(
        matches!(e, PlaceError::Ground(GroundError::Answer { .. })),
        "{e:?}"
    );
    assert_eq!(hash(&v), before);
    // Its casts answer nothing (the plane's own NaN test): the car falls, on finite numbers.
    v.step(&broken, &Controls::default(), DT).unwrap();
    assert!(v.body().position_ws.is_finite() && v.body().velocity_ws.is_finite());
    v.restore(&parked().snapshot()).unwrap();
    let before = hash(&v);

    struct NanSample;
    impl Ground for NanSample {
        fn cast(&self, cast: &Cast) -> Option<Hit> {
            Plane::flat().cast(cast)
        }
        fn sample(&self, x: f64, z: f64) -> Option<wallwheel::GroundSample> {
            let mut g = Plane::flat().sample(x, z)?;
            g.height = f64::NAN;
            Some(g)
        }
    }
    let e = v.place(&NanSample, Placement::at(0.0, 0.0)).unwrap_err();
    match e {
        PlaceError::Ground(GroundError::Answer { field, .. }) => {
            assert_eq!(field, "sample.height")
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(hash(&v), before);
}

/// A world whose gravity is NaN, infinite, negative or above 100 m/s²: placing and stepping are
/// named errors (before, a NaN gravity made every number of the state NaN in one step).
#[test]
fn a_world_with_bad_gravity_is_refused() {
    for g in [f64::NAN, f64::INFINITY, -1.0, 100.5] {
        let world = World {
            ground: Plane::flat(),
            gravity: g,
        };
        let mut v = parked();
        let before = hash(&v);
        let e = v.step(&world, &Controls::default(), DT).unwrap_err();
        assert!(
            matches!(e, StepError::Ground(GroundError::Gravity(x)) if x.to_bits() == g.to_bits()),
            "{e:?}"
        );
        assert!(e.to_string().contains("gravity"), "{e}");
        let e = v.place(&world, Placement::at(0.0, 0.0)).unwrap_err();
        assert!(matches!(e, PlaceError::Ground(GroundError::Gravity(_))));
        assert_eq!(hash(&v), before);
    }
    // The bounds themselves are worlds.
    for g in [0.0, 100.0] {
        let world = World {
            ground: Plane::flat(),
            gravity: g,
        };
        parked().step(&world, &Controls::default(), DT).unwrap();
    }
}

/// `apply_impulse` with a NaN or infinite impulse or point, or an impulse that would send the
/// car beyond `MAX_STATE_SPEED`, is a named error and changes nothing; a real one applies.
#[test]
fn bad_impulses_are_named_errors() {
    let p = Vec3::new(0.5, 0.5, 1.0);
    for (field, j, at) in [
        ("j_ws", Vec3::new(f64::NAN, 0.0, 0.0), p),
        ("j_ws", Vec3::new(0.0, f64::INFINITY, 0.0), p),
        ("j_ws", Vec3::new(1e300, 0.0, 0.0), p),
        (
            "p_ws",
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, f64::NAN, 0.0),
        ),
    ] {
        let mut v = parked();
        let before = hash(&v);
        let e = v.apply_impulse(j, at).unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(e.to_string().contains(field) && e.to_string().contains("must be"));
        assert_eq!(hash(&v), before);
    }
    let mut v = parked();
    let speed = v.body().velocity_ws.z;
    v.apply_impulse(Vec3::new(0.0, 0.0, 1093.3), v.body().position_ws)
        .unwrap();
    assert!((v.body().velocity_ws.z - speed - 1.0).abs() < 1e-9);
}

/// States the car cannot hold: `restore` names the field and keeps the car's own state. A
/// snapshot of the car itself restores.
#[test]
fn bad_restored_states_are_named_errors() {
    type Spoil = fn(&mut wallwheel::VehicleState);
    let cases: [(&str, Spoil); 14] = [
        ("body.velocity_ws", |s| s.body.velocity_ws.x = f64::NAN),
        ("body.velocity_ws", |s| s.body.velocity_ws.x = 1e200),
        ("body.position_ws", |s| s.body.position_ws.y = f64::INFINITY),
        ("body.angular_velocity_ws", |s| {
            s.body.angular_velocity_ws.z = f64::NAN
        }),
        ("body.orientation", |s| {
            s.body.orientation = Quat {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 0.0,
            }
        }),
        ("body.mass", |s| s.body.mass = 0.0),
        // The inertia, too small for the mass and box.
        ("body.inertia_vs", |s| {
            s.body.inertia_vs = Vec3::new(0.01, 0.01, 0.01)
        }),
        ("wheels.suspension_length", |s| {
            s.wheels[2].suspension_length = -1.0
        }),
        ("wheels.impulse.normal", |s| {
            s.wheels[0].impulse.normal = f64::NAN
        }),
        ("drivetrain.gear", |s| s.drivetrain.gear = 7.0),
        ("drivetrain.engine_speed", |s| {
            s.drivetrain.engine_speed = -5.0
        }),
        ("steer", |s| s.steer = 3.0),
        ("block_bounds", |s| s.block_bounds[4] = 0.5),
        ("block_bounds", |s| s.block_bounds[12] = f64::NAN),
    ];
    for (field, spoil) in cases {
        let mut v = parked();
        let before = hash(&v);
        let mut s = v.snapshot();
        spoil(&mut s);
        let e = v.restore(&s).unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert_eq!(hash(&v), before);
    }
    let mut v = parked();
    let s = v.snapshot();
    v.step(&Plane::flat(), &Controls::default(), DT).unwrap();
    v.restore(&s).unwrap();
    assert_eq!(v.snapshot(), s);
}

/// `set_body` (an engine's body before `step_wheels`) checks the body as `restore` does.
#[test]
fn bad_engine_bodies_are_named_errors() {
    let mut v = parked();
    let good = *v.body();
    let before = hash(&v);
    let mut bad = good;
    bad.velocity_ws.y = f64::NAN;
    assert_eq!(v.set_body(bad).unwrap_err().field, "body.velocity_ws");
    // 500 t on the preset's inertia: refused as the settings would be.
    let mut heavy = good;
    heavy.mass = 500_000.0;
    assert_eq!(v.set_body(heavy).unwrap_err().field, "body.inertia_vs");
    let mut unit = RigidBody::new(good.mass, good.inertia_vs);
    unit.orientation = Quat::from_axis_angle(Vec3::Y, 0.3);
    assert_eq!(hash(&v), before);
    v.set_body(unit).unwrap();
    v.set_body(good).unwrap();
}

/// Found by the `step` fuzz target: `place` took a speed of −3.4e305 m/s (only finiteness was
/// checked), a state that `restore` refuses. A placement beyond what a state may hold is a named
/// error (field, value, limit), and so is a placed state beyond a state's limits; either leaves
/// the car as it was. Just inside the limits it places a car whose snapshot restores.
#[test]
fn placements_beyond_a_states_limits_are_named_errors() {
    let mut v = parked();
    let before = hash(&v);
    let r = v.settings().body.wheel_radius;
    let fastest = MAX_STATE_SPEED * r.min(1.0);
    let far = MAX_STATE_POSITION;
    for (p, field) in [
        (Placement::at(0.0, 0.0).moving(-3.4e305), "speed"),
        (Placement::at(0.0, 0.0).moving(1.001 * fastest), "speed"),
        (Placement::at(2.0 * far, 0.0), "x"),
        (Placement::at(0.0, -2.0 * far), "z"),
        (Placement::at(0.0, 0.0).below(1.5 * far), "y"),
    ] {
        let e = v.place(&Plane::flat(), p).unwrap_err();
        match e {
            PlaceError::OutOfRange(f, _, _) => assert_eq!(f, field, "{p:?}"),
            ref other => panic!("{p:?}: {other:?}"),
        }
        assert!(e.to_string().contains(field), "{e}");
        assert_eq!(hash(&v), before, "{p:?}: the car changed");
    }
    // Each number in range, but the position's length beyond 1e15 m: the placed state is
    // refused as `restore` would refuse it.
    let e = v
        .place(&Plane::flat(), Placement::at(0.8 * far, 0.8 * far))
        .unwrap_err();
    match e {
        PlaceError::State(ref s) => assert_eq!(s.field, "body.position_ws", "{e}"),
        ref other => panic!("{other:?}"),
    }
    assert_eq!(hash(&v), before);
    v.place(
        &Plane::flat(),
        Placement::at(0.0, 0.0).moving(0.999 * fastest),
    )
    .unwrap();
    let snap = v.snapshot();
    v.restore(&snap).unwrap();
}
