//! 100 cars on a triangle-mesh track in one Rapier world, driven by wallwheel's controller or by
//! Rapier's `DynamicRayCastVehicleController`: the cost per vehicle-step (the controllers'
//! updates and the world's step, divided by cars × steps). Count it with callgrind:
//!
//!     cargo build --release -p wallwheel-rapier --example hundred_cars
//!     valgrind --tool=callgrind --toggle-collect='*measured_steps*' \
//!         target/release/examples/hundred_cars wallwheel
//!
//! (and `rapier` for the other). The track: hills 0.25 m high, 40 m long, as a Rapier trimesh of
//! 2 m cells (28 800 triangles, 240 m square); the cars 20 m apart on a 10 × 10 grid, every one
//! at half throttle, steering 0.3 rad from 2 s on (the bench's manoeuvre), 60 warm-up steps
//! then `STEPS` (100) measured ones at 60 Hz. Prints the wall time of the measured steps and
//! where the cars are, so that a run that crashed shows.

use rapier3d_f64::prelude::*;
use std::hint::black_box;
use std::time::Instant;
use wallwheel::{Controls, Placement};
use wallwheel_rapier::compare::{Car, Scene, Which, DT};
use wallwheel_rapier::{chassis_body, chassis_collider};

const N: usize = 100;
const WARMUP: usize = 60;
const STEPS: usize = 100;
const CELL: f64 = 2.0;
const SIZE: usize = 120;

fn track(world: &mut PhysicsWorld) {
    let o = -0.5 * SIZE as f64 * CELL;
    let k = 2.0 * core::f64::consts::PI / 40.0;
    let mut v = Vec::new();
    for j in 0..=SIZE {
        for i in 0..=SIZE {
            let (x, z) = (o + i as f64 * CELL, o + j as f64 * CELL);
            v.push(Vector::new(x, 0.25 * (k * x).sin() * (k * z).cos(), z));
        }
    }
    let mut t = Vec::new();
    let w = SIZE as u32 + 1;
    for j in 0..SIZE as u32 {
        for i in 0..SIZE as u32 {
            let a = j * w + i;
            t.push([a, a + w + 1, a + 1]);
            t.push([a, a + w, a + w + 1]);
        }
    }
    world.insert_collider(
        ColliderBuilder::trimesh(v, t)
            .expect("a valid mesh")
            .friction(1.0),
        None,
    );
}

fn controls(k: usize) -> Controls {
    Controls {
        throttle: 0.5,
        steer: if k as f64 * DT >= 2.0 - 1e-9 {
            0.3
        } else {
            0.0
        },
        ..Default::default()
    }
}

/// All cars' controllers, then one world step.
fn step(world: &mut PhysicsWorld, cars: &mut [Car], chassis: &[RigidBodyHandle], k: usize) {
    let c = controls(k);
    for (car, &h) in cars.iter_mut().zip(chassis) {
        match car {
            Car::Wallwheel(car) => car.update_world(world, &c).expect("a valid step"),
            Car::Rapier(car) => {
                Scene::drive_rapier(car, &wallwheel::VehicleSettings::bmw320i(), &c);
                let q = world.broad_phase.as_query_pipeline_mut(
                    world.narrow_phase.query_dispatcher(),
                    &mut world.bodies,
                    &mut world.colliders,
                    QueryFilter::default().exclude_rigid_body(h),
                );
                car.update_vehicle(DT, q);
            }
        }
    }
    world.step();
}

#[inline(never)]
fn warm_up(world: &mut PhysicsWorld, cars: &mut [Car], chassis: &[RigidBodyHandle]) {
    for k in 0..WARMUP {
        step(world, cars, chassis, k);
    }
}

#[inline(never)]
fn measured_steps(world: &mut PhysicsWorld, cars: &mut [Car], chassis: &[RigidBodyHandle]) {
    for k in WARMUP..WARMUP + STEPS {
        step(black_box(world), cars, chassis, k);
    }
}

fn main() {
    let which = match std::env::args().nth(1).as_deref() {
        Some("rapier") => Which::Rapier,
        _ => Which::Wallwheel,
    };
    let (mut world, settings) = Scene::empty();
    track(&mut world);
    let mut cars = Vec::new();
    let mut chassis = Vec::new();
    for i in 0..N {
        let (x, z) = ((i % 10) as f64 * 20.0 - 90.0, (i / 10) as f64 * 20.0 - 90.0);
        let (h, _) = world.insert(chassis_body(&settings), chassis_collider(&settings));
        let car = Scene::car_on(&mut world, &settings, which, h, Placement::at(x, z));
        cars.push(car);
        chassis.push(h);
    }
    warm_up(&mut world, &mut cars, &chassis);
    let t = Instant::now();
    measured_steps(&mut world, &mut cars, &chassis);
    let s = t.elapsed().as_secs_f64();
    let upright = chassis
        .iter()
        .filter(|h| (*world.bodies[**h].rotation() * Vector::Y).y > 0.9)
        .count();
    let far = chassis
        .iter()
        .zip(0..)
        .map(|(h, i)| {
            let p = world.bodies[*h].translation();
            let (x, z) = ((i % 10) as f64 * 20.0 - 90.0, (i / 10) as f64 * 20.0 - 90.0);
            ((p.x - x).powi(2) + (p.z - z).powi(2)).sqrt()
        })
        .fold(0.0f64, f64::max);
    println!(
        "{}: {N} cars x {STEPS} steps in {:.3} s ({:.0} vehicle-steps/s); {upright} upright, farthest {far:.1} m from its start",
        which.name(),
        s,
        (N * STEPS) as f64 / s
    );
    // The count is of the scene only if the scene ran: every car upright, none far off
    // (each drives a circle within about 20 m of its start) and none left standing.
    if upright != N || !(far > 2.0 && far < 25.0) {
        eprintln!(
            "the scene did not run as it should: {upright} of {N} upright, farthest {far:.1} m"
        );
        std::process::exit(1);
    }
}
