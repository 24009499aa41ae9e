//! # wallwheel-rapier
//!
//! wallwheel cars in a Rapier world. The car's chassis is a Rapier rigid body in your own
//! [`RigidBodySet`], with your colliders and your pipeline; Rapier handles every collision of
//! the chassis (walls, other cars, crates). wallwheel handles the wheels: each casts a sphere of
//! its radius down its suspension axis through Rapier's query pipeline (skipping the car's own
//! colliders, honouring collision groups), and the wheel's suspension, tyre and drivetrain
//! impulses go to the chassis, with the equal and opposite impulses on any dynamic body a wheel
//! stands on: a car pushes a plank down, tips a seesaw, and rides a moving platform.
//!
//! The idiom is Rapier's own vehicle controller's: build a [`VehicleController`] for a body
//! handle, then call [`VehicleController::update`] before each world step.
//!
//! ```
//! use rapier3d_f64::prelude::*;
//! use wallwheel::{Controls, Model, Placement, VehicleSettings};
//! use wallwheel_rapier::VehicleController;
//!
//! let mut world = PhysicsWorld::new();
//! world.integration_parameters.dt = 1.0 / 60.0;
//! // Flat ground, 200 m square; friction 1 is asphalt's.
//! world.insert_collider(
//!     ColliderBuilder::cuboid(100.0, 0.5, 100.0)
//!         .translation(Vector::new(0.0, -0.5, 0.0))
//!         .friction(1.0),
//!     None,
//! );
//! let settings = VehicleSettings::bmw320i();
//! let (chassis, _) = world.insert(
//!     wallwheel_rapier::chassis_body(&settings),
//!     wallwheel_rapier::chassis_collider(&settings),
//! );
//! let mut car = VehicleController::new(chassis, settings, Model::Default).unwrap();
//! car.place(&mut world, Placement::at(0.0, 0.0)).unwrap();
//! let throttle = Controls { throttle: 1.0, ..Default::default() };
//! for _ in 0..120 {
//!     car.update_world(&mut world, &throttle).unwrap();
//!     world.step();
//! }
//! let v = world.bodies[chassis].linvel();
//! assert!(v.z > 5.0, "two seconds of throttle along +Z: {v:?}");
//! ```
//!
//! Conventions are wallwheel's: right-handed, +Y up, the car's frame +Z forward, +Y up, +X left,
//! its origin at the centre of mass; SI units. Rapier's gravity must point along −Y.

pub mod compare;
pub mod figures;

use rapier3d_f64::parry::bounding_volume::Aabb;
use rapier3d_f64::parry::partitioning::{Bvh, BvhBuildStrategy};
use rapier3d_f64::parry::query::ShapeCastOptions;
use rapier3d_f64::parry::shape::{Ball, Triangle};
use rapier3d_f64::prelude::*;
use wallwheel::{
    BodyId, Cast, Controls, Ground, Hit, Mat3, Model, PlaceError, Placement, Quat as WQuat,
    RigidBody as WBody, SettingsError, StateError, StepError, Surface, SurfaceKind, Vec3 as WVec3,
    Vehicle, VehicleSettings,
};

/// Why a controller could not be built, placed or updated.
#[derive(Clone, Debug, PartialEq)]
pub enum ControllerError {
    /// The settings are invalid (the field, its value and the valid range).
    Settings(SettingsError),
    /// The kinematic models move the body themselves: a Rapier body needs an impulse model.
    Kinematic(Model),
    /// No rigid body with the chassis handle in the set.
    NoChassis,
    /// The chassis body is not dynamic (fixed or kinematic), or has no mass.
    NotDynamic,
    /// The chassis body's inertia tensor is not diagonal in its own frame (the largest
    /// off-diagonal term, relative to the largest moment): the car's axes must be principal
    /// axes (give it [`chassis_mass_properties`], or a box collider aligned with the body).
    InertiaFrame(f64),
    /// Gravity has a horizontal part (m/s²): wallwheel's gravity is along −Y.
    Gravity([f64; 3]),
    /// [`step_on_ground`]'s chassis has a gravity scale (this one) other than 0: the step
    /// applies the gravity itself.
    GravityScale(f64),
    /// A step was refused (a bad `dt` or a NaN control).
    Step(StepError),
    /// The car could not be placed (no ground under it).
    Place(PlaceError),
    /// The chassis body is one the car cannot take: a number NaN or beyond wallwheel's state
    /// bounds, or a mass and inertia the settings' rules refuse for the car's chassis box
    /// ([`Vehicle::set_body`]).
    Body(StateError),
}

impl core::fmt::Display for ControllerError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ControllerError::Settings(e) => write!(f, "{e}"),
            ControllerError::Kinematic(m) => write!(
                f,
                "model \"{}\" is kinematic: a Rapier chassis needs an impulse model",
                m.name()
            ),
            ControllerError::NoChassis => write!(f, "the chassis handle names no rigid body"),
            ControllerError::NotDynamic => {
                write!(f, "the chassis must be a dynamic rigid body with a mass > 0")
            }
            ControllerError::InertiaFrame(a) => write!(
                f,
                "the chassis' inertia tensor is not diagonal in its frame (off-diagonal {a} of the largest moment): the car's axes must be its principal axes"
            ),
            ControllerError::Gravity(g) => write!(
                f,
                "gravity ({}, {}, {}) m/s² is not along -Y",
                g[0], g[1], g[2]
            ),
            ControllerError::GravityScale(k) => write!(
                f,
                "the chassis' gravity scale is {k}: it must be 0 (the car's step applies gravity)"
            ),
            ControllerError::Step(e) => write!(f, "{e}"),
            ControllerError::Place(e) => write!(f, "{e}"),
            ControllerError::Body(e) => write!(f, "the chassis body: {e}"),
        }
    }
}
impl std::error::Error for ControllerError {}

/// The opaque id wallwheel carries for a Rapier rigid body (its handle's index and generation).
pub fn body_id(handle: RigidBodyHandle) -> BodyId {
    let (index, generation) = handle.0.into_raw_parts();
    BodyId(((generation as u64) << 32) | index as u64)
}

/// The Rapier handle of a [`body_id`].
pub fn body_handle(id: BodyId) -> RigidBodyHandle {
    RigidBodyHandle::from_raw_parts(id.0 as u32, (id.0 >> 32) as u32)
}

/// The surface kind a collider stands for, from the low byte of its `user_data`: 0 asphalt,
/// 1 concrete, 2 gravel, 3 grass, 4 sand, 5 ice (as [`SurfaceKind::ALL`]); anything else is
/// asphalt. The surface's friction μ is always the collider's own `friction` (Rapier's
/// default is 0.5; asphalt is 1.0).
pub fn surface_kind(collider: &Collider) -> SurfaceKind {
    SurfaceKind::ALL
        .get((collider.user_data & 0xff) as usize)
        .copied()
        .unwrap_or(SurfaceKind::Asphalt)
}

#[inline]
fn v(a: WVec3) -> Vector {
    Vector::new(a.x, a.y, a.z)
}
#[inline]
fn w(a: Vector) -> WVec3 {
    WVec3::new(a.x, a.y, a.z)
}

/// A Rapier world seen as a wallwheel [`Ground`]: casts go through the query pipeline (with its
/// filter), hits name the rigid body and its velocity at the contact point; gravity is
/// Rapier's (along −Y). A sphere cast meets a triangle mesh or heightfield collider exactly,
/// by wallwheel's own triangle test on its triangles in reach, and any other shape by parry's
/// shape cast; a ray is Rapier's ray cast.
pub struct RapierGround<'a> {
    pub query: QueryPipeline<'a>,
    /// Gravitational acceleration along −Y (m/s²).
    pub gravity: f64,
}

impl RapierGround<'_> {
    /// The nearest contact of a sphere cast (radius > 0) with the colliders its swept box
    /// reaches: (collider, distance, point, normal), world frame. On a triangle mesh or a
    /// heightfield, wallwheel's exact triangle test ([`Cast::triangle`], the one its own meshes
    /// use) on the triangles in the cast's swept box (found through the mesh's hierarchy or the
    /// field's grid), with only triangles that face the cast enough; on any other shape,
    /// parry's shape cast, kept when it faces the cast enough. On a tie, the collider found
    /// first.
    fn sphere_cast(&self, c: &Cast) -> Option<(ColliderHandle, f64, Vector, Vector)> {
        let (o, d) = (v(c.origin), v(c.dir));
        let end = o + d * c.max;
        let r = Vector::splat(c.radius);
        let swept = Aabb::new(o.min(end) - r, o.max(end) + r);
        let ball = Ball::new(c.radius);
        let at = Pose::from_translation(o);
        let mut best: Option<(ColliderHandle, f64, Vector, Vector)> = None;
        for (h, co) in self.query.intersect_aabb_conservative(swept) {
            let limit = best.map_or(c.max, |b| b.1);
            let pose = co.position();
            let shape = co.shape();
            let hit = if let Some(mesh) = shape.as_trimesh() {
                exact_cast(c, pose, limit, |local_box, each| {
                    for k in mesh.bvh().leaves(|n| n.aabb().intersects(local_box)) {
                        each(&mesh.triangle(k));
                    }
                })
            } else if let Some(field) = shape.as_heightfield() {
                exact_cast(c, pose, limit, |local_box, each| {
                    field.map_elements_in_local_aabb(local_box, &mut |_, t| each(t));
                })
            } else {
                let options = ShapeCastOptions {
                    max_time_of_impact: limit,
                    target_distance: 0.0,
                    stop_at_penetration: false,
                    compute_impact_geometry_on_penetration: true,
                };
                self.query
                    .dispatcher
                    .cast_shapes(
                        &pose.inv_mul(&at),
                        pose.rotation.inverse() * d,
                        co.shape(),
                        &ball,
                        options,
                    )
                    .ok()
                    .flatten()
                    .map(|hit| hit.transform1_by(pose))
                    .and_then(|hit| {
                        let n = hit.normal1.try_normalize()?;
                        // A surface met from behind faces the cast all the same.
                        let n = if n.dot(d) > 0.0 { -n } else { n };
                        (-n.dot(d) >= c.facing).then_some((hit.time_of_impact, hit.witness1, n))
                    })
            };
            if let Some((dist, p, n)) = hit {
                if best.is_none_or(|b| dist < b.1) {
                    best = Some((h, dist, p, n));
                }
            }
        }
        best
    }
}

impl Ground for RapierGround<'_> {
    fn cast(&self, c: &Cast) -> Option<Hit> {
        if !c.is_valid() {
            return None;
        }
        let (origin, dir) = (v(c.origin), v(c.dir));
        let (handle, distance, point, normal) = if c.radius > 0.0 {
            self.sphere_cast(c)?
        } else {
            let (h, hit) =
                self.query
                    .cast_ray_and_get_normal(&Ray::new(origin, dir), c.max, false)?;
            (
                h,
                hit.time_of_impact,
                origin + dir * hit.time_of_impact,
                hit.normal,
            )
        };
        let mut n = w(normal).try_normalize()?;
        // A surface met from behind (a triangle's back) faces the cast all the same.
        if n.dot(c.dir) > 0.0 {
            n = -n;
        }
        if -n.dot(c.dir) < c.facing {
            return None;
        }
        let collider = self.query.colliders.get(handle)?;
        let surface = Surface {
            kind: surface_kind(collider),
            friction: collider.friction(),
        };
        let (body, velocity_ws) = match collider.parent() {
            Some(b) => (
                Some(body_id(b)),
                self.query
                    .bodies
                    .get(b)
                    .map_or(WVec3::ZERO, |rb| w(rb.velocity_at_point(point))),
            ),
            None => (None, WVec3::ZERO),
        };
        Some(Hit {
            distance,
            point_ws: w(point),
            normal_ws: n,
            surface,
            body,
            velocity_ws,
        })
    }

    fn gravity(&self) -> f64 {
        self.gravity
    }
}

/// The nearest contact of the sphere cast `c` (world) with the triangles of a shape posed at
/// `pose`, if it comes no later than `limit`: `triangles` calls its second argument on every
/// triangle of the shape that may meet the box it is given (the cast's swept box, in the
/// shape's frame). Returns (distance, point, normal), world frame.
fn exact_cast(
    c: &Cast,
    pose: &Pose,
    limit: f64,
    triangles: impl FnOnce(&Aabb, &mut dyn FnMut(&Triangle)),
) -> Option<(f64, Vector, Vector)> {
    let lo = pose.inverse_transform_point(v(c.origin));
    let ld = pose.rotation.inverse() * v(c.dir);
    let end = lo + ld * c.max;
    let r = Vector::splat(c.radius);
    let local_box = Aabb::new(lo.min(end) - r, lo.max(end) + r);
    let local = Cast {
        origin: w(lo),
        dir: w(ld),
        ..*c
    };
    let mut near: Option<(f64, WVec3, WVec3)> = None;
    triangles(&local_box, &mut |t: &Triangle| {
        let before = near.map_or(limit, |n| n.0);
        if let Some(h) = local.triangle(w(t.a), w(t.b), w(t.c), before) {
            if near.is_none_or(|b| h.0 < b.0) {
                near = Some(h);
            }
        }
    });
    near.map(|(d, p, n)| (d, pose.transform_point(v(p)), pose.rotation * v(n)))
}

/// The chassis' mass properties from the settings: the settings' mass and principal inertia,
/// the centre of mass at the body's origin, the principal axes the body's (the car's frame).
pub fn chassis_mass_properties(s: &VehicleSettings) -> MassProperties {
    let i = s.inertia_vs();
    MassProperties::new(Vector::ZERO, s.body.mass, Vector::new(i.x, i.y, i.z))
}

/// A dynamic body for a chassis: the settings' mass and inertia (the colliders add none if
/// they come from [`chassis_collider`]), never asleep, gravity scale 0: the controller applies
/// the world's gravity to it within the wheels' solve (see [`VehicleController::update`]).
pub fn chassis_body(s: &VehicleSettings) -> RigidBodyBuilder {
    RigidBodyBuilder::dynamic()
        .additional_mass_properties(chassis_mass_properties(s))
        .gravity_scale(0.0)
        .can_sleep(false)
}

/// The chassis box of the settings (`chassis_size` at `chassis_offset` from the centre of
/// mass), massless (the body carries the mass), friction 0.5.
pub fn chassis_collider(s: &VehicleSettings) -> ColliderBuilder {
    let [x, y, z] = s.body.chassis_size;
    let [ox, oy, oz] = s.body.chassis_offset;
    ColliderBuilder::cuboid(0.5 * x, 0.5 * y, 0.5 * z)
        .translation(Vector::new(ox, oy, oz))
        .density(0.0)
}

/// A wallwheel car on a Rapier rigid body.
#[derive(Clone, Debug)]
pub struct VehicleController {
    chassis: RigidBodyHandle,
    vehicle: Vehicle,
    /// The groups the wheels' casts use when the query filter gives none (`None`: the
    /// chassis' first collider's).
    pub wheel_groups: Option<InteractionGroups>,
    /// Rapier's solver substeps (`IntegrationParameters::num_solver_iterations`, 4 by default;
    /// [`VehicleController::update_world`] takes the world's). Used only for a chassis whose
    /// gravity scale is not 0 (see [`VehicleController::update`]).
    pub substeps: usize,
}

impl VehicleController {
    /// A controller for the dynamic body `chassis` with these settings and wheel model (an
    /// impulse model: `default`, `paper` or `pacejka`).
    pub fn new(
        chassis: RigidBodyHandle,
        settings: VehicleSettings,
        model: Model,
    ) -> Result<VehicleController, ControllerError> {
        if model.is_kinematic() {
            return Err(ControllerError::Kinematic(model));
        }
        let vehicle = Vehicle::new(settings, model).map_err(ControllerError::Settings)?;
        Ok(VehicleController {
            chassis,
            vehicle,
            wheel_groups: None,
            substeps: IntegrationParameters::default().num_solver_iterations,
        })
    }

    /// The chassis body's handle.
    pub fn chassis(&self) -> RigidBodyHandle {
        self.chassis
    }

    /// The car: its settings, state and last update's telemetry
    /// ([`Vehicle::telemetry`], [`Vehicle::ground_impulses`]).
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The chassis body as wallwheel sees it: centre of mass, principal frame, velocities,
    /// mass and principal inertia. A body just inserted has its mass properties computed first
    /// (Rapier does it in its next step).
    fn read(
        &self,
        bodies: &mut RigidBodySet,
        colliders: &ColliderSet,
    ) -> Result<WBody, ControllerError> {
        let b = bodies
            .get_mut(self.chassis)
            .ok_or(ControllerError::NoChassis)?;
        if b.is_dynamic() && b.mass_properties().local_mprops.inv_mass == 0.0 {
            b.recompute_mass_properties_from_colliders(colliders);
        }
        let m = b.mass_properties().local_mprops;
        if !b.is_dynamic() || m.inv_mass.is_nan() || m.inv_mass <= 0.0 {
            return Err(ControllerError::NotDynamic);
        }
        // The inertia tensor in the body's frame must be diagonal (principal axes along the
        // car's, in any order or sign, as an eigen-decomposition may give them).
        let f = m.principal_inertia_local_frame;
        let r = WQuat {
            x: f.x,
            y: f.y,
            z: f.z,
            w: f.w,
        }
        .to_mat3();
        let p = m.principal_inertia();
        let t = r
            .mul_mat(&Mat3::diagonal(WVec3::new(p.x, p.y, p.z)))
            .mul_mat(&r.transpose());
        let i = WVec3::new(t.row(0).x, t.row(1).y, t.row(2).z);
        let off = [t.row(0).y, t.row(0).z, t.row(1).z]
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        let scale = i.x.max(i.y).max(i.z);
        if off > 1e-9 * scale {
            return Err(ControllerError::InertiaFrame(off / scale));
        }
        let mut body = WBody::new(b.mass(), i);
        copy_motion(b, &mut body);
        Ok(body)
    }

    /// The query filter of the wheels' casts: the caller's, without the chassis' colliders,
    /// without sensors, with the wheel groups when the caller gives none.
    fn ground<'a>(
        &self,
        query: QueryPipeline<'a>,
        gravity: Vector,
    ) -> Result<(QueryPipeline<'a>, f64), ControllerError> {
        if gravity.x != 0.0 || gravity.z != 0.0 || !gravity.is_finite() {
            return Err(ControllerError::Gravity([gravity.x, gravity.y, gravity.z]));
        }
        let chassis_groups = query
            .bodies
            .get(self.chassis)
            .and_then(|b| b.colliders().first())
            .and_then(|h| query.colliders.get(*h))
            .map(|c| c.collision_groups());
        let mut filter = query.filter;
        filter.groups = filter.groups.or(self.wheel_groups).or(chassis_groups);
        filter.flags |= QueryFilterFlags::EXCLUDE_SENSORS;
        Ok((query.with_filter(filter), -gravity.y))
    }

    /// Run the wheel part of a step (wallwheel's [`Vehicle::step_wheels`]) on the chassis and
    /// hand the result to Rapier: the chassis gets the velocity the wheels gave it, and every
    /// dynamic body a wheel stands on gets the opposite of that wheel's impulse at its contact
    /// point. Call it before the world steps, with the step's `dt` and the world's gravity.
    /// `queries` is the pipeline the wheels cast through (its filter is honoured; the chassis
    /// body is always skipped).
    pub fn update(
        &mut self,
        dt: f64,
        queries: QueryPipelineMut,
        gravity: Vector,
        controls: &Controls,
    ) -> Result<(), ControllerError> {
        let body = self.read(queries.bodies, queries.colliders)?;
        let chassis = self.chassis;
        // Skip the chassis' colliders, whatever else the caller's filter skips.
        let user = queries.filter;
        let other = user.exclude_rigid_body.filter(|h| *h != chassis);
        let predicate = move |h: ColliderHandle, c: &Collider| {
            (other.is_none() || c.parent() != other) && user.predicate.is_none_or(|p| p(h, c))
        };
        let filter = QueryFilter {
            exclude_rigid_body: Some(chassis),
            predicate: Some(&predicate),
            ..user
        };
        // Before the world's first step its broad phase holds no collider yet: cast against a
        // hierarchy of every collider instead (so the first update sees the ground too).
        let fresh;
        let bvh = if queries.bvh.is_empty() && !queries.colliders.is_empty() {
            fresh = every_collider(queries.colliders);
            &fresh
        } else {
            queries.bvh
        };
        let view = QueryPipeline {
            dispatcher: queries.dispatcher,
            bvh,
            bodies: &*queries.bodies,
            colliders: &*queries.colliders,
            filter,
        };
        let (query, g) = self.ground(view, gravity)?;
        self.vehicle.set_body(body).map_err(ControllerError::Body)?;
        self.vehicle
            .step_wheels(&RapierGround { query, gravity: g }, controls, dt)
            .map_err(ControllerError::Step)?;
        let b = *self.vehicle.body();
        let rb = &mut queries.bodies[chassis];
        // Gravity: see `hand_over`.
        hand_over(&b, rb, g, dt, self.substeps);
        for g in self.vehicle.ground_impulses().iter().flatten() {
            let Some(id) = g.body else { continue };
            let h = body_handle(id);
            if h == chassis {
                continue;
            }
            if let Some(other) = queries.bodies.get_mut(h) {
                if other.is_dynamic() {
                    other.apply_impulse_at_point(-v(g.impulse_ws), v(g.point_ws), true);
                }
            }
        }
        Ok(())
    }

    /// [`VehicleController::update`] on a [`PhysicsWorld`]: its query pipeline (no filter of
    /// its own), its `dt` and its gravity.
    pub fn update_world(
        &mut self,
        world: &mut PhysicsWorld,
        controls: &Controls,
    ) -> Result<(), ControllerError> {
        let dt = world.integration_parameters.dt;
        self.substeps = world.integration_parameters.num_solver_iterations;
        let gravity = world.gravity;
        let queries = world.broad_phase.as_query_pipeline_mut(
            world.narrow_phase.query_dispatcher(),
            &mut world.bodies,
            &mut world.colliders,
            QueryFilter::default(),
        );
        self.update(dt, queries, gravity, controls)
    }

    /// Put the car at rest on the ground under `(p.x, p.z)` (wallwheel's [`Vehicle::place`]
    /// through the world's colliders): sets the chassis body's pose and velocities. It casts
    /// against every collider as it is now, including those inserted since the last step
    /// (which the broad phase does not hold yet), and changes nothing else in the world.
    pub fn place(&mut self, world: &mut PhysicsWorld, p: Placement) -> Result<(), ControllerError> {
        let body = self.read(&mut world.bodies, &world.colliders)?;
        {
            // A hierarchy of every collider's box, for the placement's few casts.
            let bvh = every_collider(&world.colliders);
            let queries = QueryPipeline {
                dispatcher: world.narrow_phase.query_dispatcher(),
                bvh: &bvh,
                bodies: &world.bodies,
                colliders: &world.colliders,
                filter: QueryFilter::default().exclude_rigid_body(self.chassis),
            };
            let (query, g) = self.ground(queries, world.gravity)?;
            self.vehicle.set_body(body).map_err(ControllerError::Body)?;
            self.vehicle
                .place(&RapierGround { query, gravity: g }, p)
                .map_err(ControllerError::Place)?;
        }
        let mut b = *self.vehicle.body();
        b.angular_velocity_ws = WVec3::ZERO;
        put_body(&b, &mut world.bodies[self.chassis]);
        Ok(())
    }
}

/// The chassis body's velocity after the wheels' solve of `b` (see
/// [`VehicleController::update`]): the wheels' solve had gravity in it and handed back one
/// step of it, g·dt, for the engine to add. Rapier adds `gravity_scale` × g over its substeps,
/// integrating the position after each: with n substeps the position then moves (n+1)/(2n) of
/// a step's gravity fall, not the whole of it, and a car parked on a slope would creep up it
/// by (n−1)/(2n)·g·dt² sin θ a step (3/8 of it at 4 substeps: 0.48 m in 30 s on 15°, as
/// measured before this correction). So the velocity handed over is the one whose substepped
/// fall moves the body exactly as the solve did. `chassis_body` sets gravity_scale 0: then
/// wallwheel's solve is all the gravity there is, and nothing is corrected.
fn hand_over(b: &WBody, rb: &mut RigidBody, g: f64, dt: f64, substeps: usize) {
    let n = (substeps.max(1) + rb.additional_solver_iterations()) as f64;
    let scale = rb.gravity_scale();
    let fall = g * dt * (1.0 - scale * (n + 1.0) / (2.0 * n));
    rb.set_linvel(v(b.velocity_ws) - Vector::Y * fall, true);
    rb.set_angvel(v(b.angular_velocity_ws), true);
}

/// Put the pose and velocities of a wallwheel body (centre of mass, orientation, linear and
/// angular velocity, world frame) on the Rapier body `rb` (woken up); its mass properties are
/// left as they are, and must be current: Rapier computes them at its step, so after inserting a
/// body call `recompute_mass_properties_from_colliders` first (until then its centre of mass
/// is its colliders'). For a car whose state lives in a [`Vehicle`] between steps (a game that
/// places, restores or replays its cars): see [`step_on_ground`].
pub fn put_body(b: &WBody, rb: &mut RigidBody) {
    let rotation = Rotation::from_xyzw(
        b.orientation.x,
        b.orientation.y,
        b.orientation.z,
        b.orientation.w,
    );
    let translation = v(b.position_ws) - rotation * rb.local_center_of_mass();
    // A pose the body has already (the car's last step took it from Rapier) is not set again:
    // setting it makes Rapier recompute the body's mass properties and pairs.
    if rb.translation() != translation || *rb.rotation() != rotation {
        rb.set_position(Pose::from_parts(translation, rotation), true);
    }
    rb.set_linvel(v(b.velocity_ws), true);
    rb.set_angvel(v(b.angular_velocity_ws), true);
}

/// Take the pose and velocities of the Rapier body `rb` (after the world stepped) into the
/// car, keeping the car's own mass and inertia: the car is then where Rapier's contacts and
/// integration put it. A pose the car refuses ([`Vehicle::set_body`]: NaN, or a speed beyond
/// wallwheel's bounds) is a named error, and the car keeps its own.
pub fn take_body(vehicle: &mut Vehicle, rb: &RigidBody) -> Result<(), ControllerError> {
    let mut b = *vehicle.body();
    copy_motion(rb, &mut b);
    vehicle.set_body(b).map_err(ControllerError::Body)
}

/// A Rapier body's pose and velocities onto a wallwheel body: its centre of mass, rotation,
/// linear and angular velocity (world frame; mass and inertia untouched).
fn copy_motion(rb: &RigidBody, b: &mut WBody) {
    let q = rb.rotation();
    b.position_ws = w(rb.center_of_mass());
    b.orientation = WQuat {
        x: q.x,
        y: q.y,
        z: q.z,
        w: q.w,
    };
    b.velocity_ws = w(rb.linvel());
    b.angular_velocity_ws = w(rb.angvel());
}

/// A whole wallwheel step on a ground of the caller's own, for a car whose state lives in
/// `vehicle` and whose chassis is the dynamic body `rb`, moved by Rapier. The step is
/// [`Vehicle::step`] on `ground` (any wallwheel [`Ground`]: a heightfield, a mesh with a
/// surface per triangle, a compound): wheels, chassis corners against that ground, substeps,
/// every model, the kinematic ones included. Rapier then owns the motion: the body gets the
/// car's pose from before the step and its velocities from after it ([`put_body`]), so that
/// the world's step integrates them together with every other contact of the chassis (walls,
/// other cars, props); take the result back with [`take_body`]. The step's velocity has the
/// step's gravity in it, so the body must not get Rapier's too: a gravity scale other than 0
/// (see [`chassis_body`]) is a named error. The ground's hits name no Rapier body, so no
/// reaction goes to one: use [`VehicleController::update`] (casts through Rapier's query
/// pipeline) for wheels that stand on dynamic bodies. A refused step (bad `dt`, NaN controls)
/// changes nothing.
pub fn step_on_ground<G: Ground + ?Sized>(
    vehicle: &mut Vehicle,
    rb: &mut RigidBody,
    ground: &G,
    controls: &Controls,
    dt: f64,
) -> Result<(), ControllerError> {
    if !rb.is_dynamic() {
        return Err(ControllerError::NotDynamic);
    }
    if rb.gravity_scale() != 0.0 {
        return Err(ControllerError::GravityScale(rb.gravity_scale()));
    }
    let mut b = *vehicle.body();
    vehicle
        .step(ground, controls, dt)
        .map_err(ControllerError::Step)?;
    let after = vehicle.body();
    b.velocity_ws = after.velocity_ws;
    b.angular_velocity_ws = after.angular_velocity_ws;
    put_body(&b, rb);
    Ok(())
}

/// A hierarchy of every collider's box, leaves indexed as the query pipeline expects.
fn every_collider(colliders: &ColliderSet) -> Bvh {
    Bvh::from_iter(
        BvhBuildStrategy::Binned,
        colliders
            .iter()
            .map(|(h, c)| (h.0.into_raw_parts().0 as usize, c.compute_aabb())),
    )
}
