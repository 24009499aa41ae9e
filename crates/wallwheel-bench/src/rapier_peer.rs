//! The scene in rapier3d: N chassis boxes with a `DynamicRayCastVehicleController` each, one
//! `PhysicsWorld`, the same ground, car and controls as wallwheel's run (f32, Rapier's default).
//!
//! Mapping of the bench box: a 1500 kg cuboid 4.5 × 1.8 × 1.4 m, wheels at (±0.8, 0, ±1.4) m,
//! radius 0.33 m, suspension rest length 0.32 m; Rapier's suspension stiffness and damping are
//! per unit chassis mass, so wallwheel's 30 kN/m and 2.8 kN·s/m become 20 and 1.87. Rear-wheel
//! drive with the same engine force; the front wheels steer.

use crate::*;
use rapier3d::control::{DynamicRayCastVehicleController, WheelTuning};
use rapier3d::prelude::*;
use std::time::Instant;

/// The peers' engine force at the rear wheels (N), the Bullet harness's `ENGINE_FORCE`: they
/// have no drivetrain, so they get the constant force of the bench box before it had one.
const ENGINE_FORCE: f64 = 5000.0;

pub struct RapierScene {
    world: PhysicsWorld,
    cars: Vec<DynamicRayCastVehicleController>,
}

impl RapierScene {
    pub fn new(scene: SceneKind, n: usize) -> RapierScene {
        let mut world = PhysicsWorld::new();
        world.integration_parameters.dt = DT as Real;
        let v = grid(n).0;
        let size = (v - 1) as f64 * CELL;
        match scene {
            SceneKind::Flat => {
                let h = 0.5 * size as Real;
                world.insert_collider(
                    ColliderBuilder::cuboid(h, 0.5, h).translation(Vector::new(0.0, -0.5, 0.0)),
                    None,
                );
            }
            SceneKind::Heightfield | SceneKind::Heightfield1M => {
                // The same grid as wallwheel's heightfield. Rapier's rows advance along z and
                // its columns along x, in column-major storage: the element (row j, column i)
                // is vertex (i, j).
                let wallwheel::Terrain::Heightfield(h) = ground(scene, n) else {
                    unreachable!("the heightfield scenes are heightfields")
                };
                let mut data = Vec::with_capacity(h.nx * h.nz);
                for i in 0..h.nx {
                    for j in 0..h.nz {
                        data.push(h.heights[j * h.nx + i] as Real);
                    }
                }
                let heights = Array2::new(h.nz, h.nx, data);
                let s = size as Real;
                world.insert_collider(
                    ColliderBuilder::heightfield(heights, Vector::new(s, 1.0, s)),
                    None,
                );
            }
            SceneKind::Mesh | SceneKind::Mesh1M => {
                // The same triangles as wallwheel's mesh, as a Rapier trimesh.
                let wallwheel::Terrain::Mesh(m) = ground(scene, n) else {
                    unreachable!("the mesh scenes are meshes")
                };
                let vertices = m
                    .vertices()
                    .iter()
                    .map(|p| Vector::new(p.x as Real, p.y as Real, p.z as Real))
                    .collect();
                let trimesh = ColliderBuilder::trimesh(vertices, m.triangles().to_vec())
                    .expect("the bench's mesh is a valid trimesh");
                world.insert_collider(trimesh, None);
            }
        }
        let s = wallwheel::VehicleSettings::bench_box();
        let tuning = WheelTuning {
            suspension_stiffness: (s.suspension.suspension_stiffness / s.body.mass) as Real,
            suspension_compression: (s.suspension.suspension_damping / s.body.mass) as Real,
            suspension_damping: (s.suspension.suspension_damping / s.body.mass) as Real,
            max_suspension_travel: s.suspension.suspension_rest_length as Real,
            max_suspension_force: 50_000.0,
            ..WheelTuning::default()
        };
        let half = [
            0.5 * s.body.chassis_size[0] as Real,
            0.5 * s.body.chassis_size[1] as Real,
            0.5 * s.body.chassis_size[2] as Real,
        ];
        let i = s.inertia_vs();
        let inertia = Vector::new(i.x as Real, i.y as Real, i.z as Real);
        let mut cars = Vec::with_capacity(n);
        for i in 0..n {
            let (x, z) = start(i, n);
            let y = match scene {
                SceneKind::Flat => 0.0,
                SceneKind::Heightfield
                | SceneKind::Heightfield1M
                | SceneKind::Mesh
                | SceneKind::Mesh1M => hill(x, z),
            } + 0.55;
            // Mass and inertia at the body origin (wallwheel's centre of mass), the box 0.2 m
            // above it as in the bench box; the collider itself is massless.
            let body = RigidBodyBuilder::dynamic()
                .translation(Vector::new(x as Real, y as Real, z as Real))
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    s.body.mass as Real,
                    inertia,
                ))
                .can_sleep(false);
            let collider = ColliderBuilder::cuboid(half[0], half[1], half[2])
                .translation(Vector::new(
                    s.body.chassis_offset[0] as Real,
                    s.body.chassis_offset[1] as Real,
                    s.body.chassis_offset[2] as Real,
                ))
                .density(0.0);
            let (handle, _) = world.insert(body, collider);
            let mut car = DynamicRayCastVehicleController::new(handle);
            car.index_forward_axis = 2;
            for (wx, wz) in [(0.8, 1.4), (-0.8, 1.4), (0.8, -1.4), (-0.8, -1.4)] {
                car.add_wheel(
                    Vector::new(wx, s.suspension.mount_height as Real, wz),
                    -Vector::Y,
                    -Vector::X,
                    s.suspension.suspension_rest_length as Real,
                    s.body.wheel_radius as Real,
                    &tuning,
                );
            }
            cars.push(car);
        }
        RapierScene { world, cars }
    }

    /// One step of every car: controls, each controller's update, then the world's step.
    pub fn step(&mut self, k: usize) {
        let c = controls(k);
        let engine = (c.throttle * ENGINE_FORCE * 0.5) as Real;
        for car in &mut self.cars {
            let w = car.wheels_mut();
            w[0].steering = c.steer as Real;
            w[1].steering = c.steer as Real;
            w[2].engine_force = engine;
            w[3].engine_force = engine;
            let handle = car.chassis;
            let q = self.world.broad_phase.as_query_pipeline_mut(
                self.world.narrow_phase.query_dispatcher(),
                &mut self.world.bodies,
                &mut self.world.colliders,
                QueryFilter::exclude_dynamic().exclude_rigid_body(handle),
            );
            car.update_vehicle(DT as Real, q);
        }
        self.world.step();
    }

    /// (all upright, farthest distance from the start (m)).
    pub fn sanity(&self, n: usize) -> (bool, f64) {
        let mut ok = true;
        let mut far: f64 = 0.0;
        for (i, car) in self.cars.iter().enumerate() {
            let b = &self.world.bodies[car.chassis];
            let p = b.translation();
            let (x, z) = start(i, n);
            far = far.max(((p.x as f64 - x).powi(2) + (p.z as f64 - z).powi(2)).sqrt());
            let up = b.rotation() * Vector::Y;
            ok &= up.y > 0.5 && p.y.is_finite();
        }
        (ok, far)
    }
}

/// The warm-up, kept out of callgrind's count.
#[inline(never)]
pub fn rapier_warm_up(scene: &mut RapierScene) {
    for k in 0..WARMUP {
        scene.step(k);
    }
}

/// The measured loop, not inlined so that callgrind can count exactly this.
#[inline(never)]
pub fn rapier_measured_steps(scene: &mut RapierScene, first: usize, steps: usize) {
    for k in first..first + steps {
        scene.step(k);
    }
}

/// Warm up, then time the measured steps: (seconds, all upright, farthest car (m)).
pub fn run(scene: SceneKind, n: usize, steps: usize) -> (f64, bool, f64) {
    let mut s = RapierScene::new(scene, n);
    rapier_warm_up(&mut s);
    let t = Instant::now();
    rapier_measured_steps(&mut s, WARMUP, steps);
    let seconds = t.elapsed().as_secs_f64();
    let (ok, far) = s.sanity(n);
    (seconds, ok, far)
}
