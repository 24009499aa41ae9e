//! `step_on_ground`, `put_body` and `take_body`: a car whose state lives in its `Vehicle`,
//! stepped on a wallwheel ground of the caller's and moved by Rapier (the racing game's use).

use rapier3d_f64::prelude::*;
use wallwheel::{Controls, Ground, Model, Placement, Plane, Vehicle, VehicleSettings};
use wallwheel_rapier::{
    chassis_body, chassis_collider, put_body, step_on_ground, take_body, ControllerError,
};

const DT: f64 = 1.0 / 120.0;

/// A world with no ground collider (the ground is wallwheel's plane) and the car's chassis.
fn world(s: &VehicleSettings) -> (PhysicsWorld, RigidBodyHandle) {
    let mut w = PhysicsWorld::new();
    w.integration_parameters.dt = DT;
    let (h, _) = w.insert(chassis_body(s), chassis_collider(s));
    let colliders = &w.colliders;
    w.bodies[h].recompute_mass_properties_from_colliders(colliders);
    (w, h)
}

fn step(car: &mut Vehicle, w: &mut PhysicsWorld, h: RigidBodyHandle, c: &Controls) {
    step_on_ground(car, &mut w.bodies[h], &Plane::flat(), c, DT).unwrap();
    w.step();
    take_body(car, &w.bodies[h]).unwrap();
}

/// With nothing to touch, the car under Rapier drives as the car alone does: two seconds of
/// full throttle from rest on flat asphalt end within a millimetre and 1 mm/s of
/// `Vehicle::step`'s own run (Rapier integrates the same velocities; the orientation's update
/// rounds differently).
#[test]
fn alone_it_drives_as_the_car_does() {
    let s = VehicleSettings::sport();
    let (mut w, h) = world(&s);
    let mut car = Vehicle::new(s, Model::Default).unwrap();
    car.place(&Plane::flat(), Placement::at(0.0, 0.0)).unwrap();
    let mut alone = car.clone();
    let go = Controls {
        throttle: 1.0,
        ..Default::default()
    };
    for _ in 0..240 {
        step(&mut car, &mut w, h, &go);
        alone.step(&Plane::flat(), &go, DT).unwrap();
    }
    let (a, b) = (car.body(), alone.body());
    let d = (a.position_ws - b.position_ws).length();
    let dv = (a.velocity_ws - b.velocity_ws).length();
    assert!(b.velocity_ws.z > 10.0, "{:?}", b.velocity_ws);
    assert!(d < 1e-3 && dv < 1e-3, "{d} m, {dv} m/s apart");
    // put_body then take_body is the identity on the pose and velocities.
    let before = *car.body();
    put_body(&before, &mut w.bodies[h]);
    take_body(&mut car, &w.bodies[h]).unwrap();
    assert_eq!(*car.body(), before);
}

/// A wall (a fixed Rapier box 1 m thick) across the road 20 m ahead: the car driven into it at
/// full throttle is stopped by Rapier's contact, and never passes it.
#[test]
fn a_rapier_wall_stops_the_car() {
    let s = VehicleSettings::sport();
    let (mut w, h) = world(&s);
    w.insert_collider(
        ColliderBuilder::cuboid(10.0, 1.5, 0.5).translation(Vector::new(0.0, 1.0, 20.5)),
        None,
    );
    let mut car = Vehicle::new(s.clone(), Model::Default).unwrap();
    car.place(&Plane::flat(), Placement::at(0.0, 0.0).moving(25.0))
        .unwrap();
    let go = Controls {
        throttle: 1.0,
        ..Default::default()
    };
    let mut front = f64::MIN;
    for _ in 0..360 {
        step(&mut car, &mut w, h, &go);
        front = front.max(car.body().position_ws.z + 0.5 * s.body.chassis_size[2]);
    }
    assert!(
        front < 20.1,
        "the front reached {front:.3} m (the wall at 20 m)"
    );
    assert!(front > 19.8, "never reached the wall: {front:.3} m");
    assert!(car.body().velocity_ws.z.abs() < 1.0);
}

/// A chassis Rapier would also pull down (gravity scale 1), or a fixed one, is refused by name,
/// and the car is left as it was.
#[test]
fn a_chassis_with_gravity_is_refused() {
    let s = VehicleSettings::sport();
    let mut car = Vehicle::new(s.clone(), Model::Default).unwrap();
    car.place(&Plane::flat(), Placement::at(0.0, 0.0)).unwrap();
    let before = car.snapshot();
    let mut rb = chassis_body(&s).gravity_scale(1.0).build();
    let e =
        step_on_ground(&mut car, &mut rb, &Plane::flat(), &Controls::default(), DT).unwrap_err();
    assert_eq!(e, ControllerError::GravityScale(1.0));
    assert!(e.to_string().contains("gravity scale"), "{e}");
    let mut fixed = RigidBodyBuilder::fixed().build();
    let e = step_on_ground(
        &mut car,
        &mut fixed,
        &Plane::flat(),
        &Controls::default(),
        DT,
    )
    .unwrap_err();
    assert_eq!(e, ControllerError::NotDynamic);
    assert_eq!(car.snapshot(), before);
    assert!(Plane::flat().gravity() > 0.0);
}
