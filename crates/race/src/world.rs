//! The race's Rapier world: every car's chassis is a Rapier rigid body, the barriers are fixed
//! colliders, the track's props (cones) are dynamic bodies; Rapier finds and resolves every
//! contact between them (car–barrier, car–car, car–prop, prop–prop) and integrates the bodies.
//!
//! The wheels stay wallwheel's: each car's wheels cast against the track's own ground
//! ([`crate::track::TrackGround`]: a heightfield, or a road mesh over one, with a surface per
//! cell or triangle), which Rapier could not give (one surface per collider). So a step is:
//! the car takes a whole wallwheel step on the track ground (wheels, chassis corners,
//! substeps) and hands its body the new velocities from its pose before the step
//! ([`wallwheel_rapier::step_on_ground`]), Rapier steps, and the car takes the body's pose and
//! velocities back ([`wallwheel_rapier::take_body`]). A step where nothing can touch anything
//! (every prop asleep, and no car's swept chassis box near a barrier's box, a prop or another
//! car: `World::untouched`) skips Rapier's step: it would only integrate the cars' velocities,
//! which their own steps have integrated already, so each car keeps its own pose and its body
//! takes it. Between steps the
//! [`Vehicle`] holds the car's state (what is placed, restored, replayed and hashed), and its
//! Rapier body follows it.
//!
//! **Colliders.** Each barrier is one compound collider of boxes, one per polyline segment,
//! [`WALL_THICKNESS`] m thick on the outer side of the line and spanning the road's height
//! there (on a one-level track, the terrain's at the barrier too) from [`WALL_BELOW`] m below
//! to [`WALL_ABOVE`] m above, so that a barrier under a
//! bridge does not reach the deck, nor the deck's rails the road below. The boxes overlap
//! their neighbours by [`WALL_OVERLAP`] m, so a car sliding along a barrier meets no seam.
//! The shapes are built once per track ([`TrackShapes`]) and shared by every race on it. Cars
//! never collide with the ground (their wheels carry them). Props rest on the road: the plane
//! y = 0 of its level stretches, and its raised triangles (ramps and deck, the same triangles
//! the wheels drive on) as a Rapier triangle mesh, so a cone pushed onto a ramp or the bridge
//! lies on it; the barriers keep the props on the road.
//!
//! **Tunnelling.** At 70 m/s a car moves 0.58 m per 1/120 s step; a wall is 1 m thick and a
//! chassis 1.9 m wide, so no continuous collision detection is needed, and none is paid for:
//! Rapier's automatic CCD of fast bodies is off (`max_ccd_substeps = 0`; it swept every flying
//! cone through the ground's triangles). In a six-car race on the figure-8 (40 s, measured) the
//! fastest cone moved at 39 m/s, 0.33 m a step against a 1 m barrier, and the fastest fell at
//! 4.1 m/s, 0.034 m a step, which Rapier's speculative contacts catch on the road.

use crate::race::Car;
use crate::track::{PropKind, Track};
use rapier3d_f64::prelude::*;
use wallwheel::{Controls, Ground, Vehicle};

/// Thickness of a barrier's boxes, outward from the barrier line (m).
pub const WALL_THICKNESS: f64 = 1.0;
/// A barrier's boxes reach this far below the lower of their two ends' road heights (m).
pub const WALL_BELOW: f64 = 1.0;
/// A barrier's boxes reach this far above the higher of their two ends' road heights (m).
pub const WALL_ABOVE: f64 = 1.5;
/// How far each box runs on past each end of its segment (m).
pub const WALL_OVERLAP: f64 = 0.3;
/// Friction coefficient of a barrier (Rapier combines it with the chassis' by averaging).
pub const BARRIER_FRICTION: f64 = 0.25;
/// Restitution of a barrier hit (dimensionless, [0, 1]).
pub const BARRIER_RESTITUTION: f64 = 0.2;
/// Friction coefficient of a chassis (car–car and, averaged, car–barrier contacts).
pub const CAR_FRICTION: f64 = 0.3;
/// Restitution of a chassis.
pub const CAR_RESTITUTION: f64 = 0.3;
/// A traffic cone: height (m), base radius (m), mass (kg).
pub const CONE_HEIGHT: f64 = 0.7;
pub const CONE_RADIUS: f64 = 0.18;
pub const CONE_MASS: f64 = 3.0;
/// How near (m) a car's swept chassis box may come to a barrier, a prop or another car's before
/// the world's step is Rapier's again (see `World::untouched`): well above Rapier's prediction
/// distance and rounding.
pub const FREE_MARGIN: f64 = 0.05;

/// Rapier's solver substeps per race step (its default is 4): at 1/120 s one is enough for
/// cars against walls, each other and cones, and it saves 5,000 instructions of the env-step's
/// 126,400 (callgrind, 64 environments on the circuit).
pub const SOLVER_SUBSTEPS: usize = 1;

/// How long a prop must stay still (Rapier's thresholds: moving under 0.05 m/s, its pose
/// included) before Rapier puts it to sleep (s; Rapier's default is 0.5). A new world wakes
/// every prop (Rapier wakes a body when a contact starts, and each cone's contact with the road
/// starts at the first step), and on the figure-8 its 24 awake cones cost ~300,000
/// instructions a step, three times the car's; at 0.1 s they settle and sleep after 13 steps
/// instead of 60. A flying or tumbling cone is never that still for 0.1 s (gravity alone
/// changes its speed by 0.98 m/s in that time), so none stops in the air.
pub const PROP_TIME_UNTIL_SLEEP: f64 = 0.1;

const CARS: Group = Group::GROUP_1;
const BARRIERS: Group = Group::GROUP_2;
const PROPS: Group = Group::GROUP_3;
const PROP_GROUND: Group = Group::GROUP_4;

/// Road vertices at most this high (m) lie on the level road's plane y = 0 (the props' ground).
const LEVEL_ROAD: f64 = 0.01;

/// Triangles of a wallwheel mesh as a Rapier triangle mesh, two-sided like the wheels' ground,
/// with the internal edges fixed so that a cone sliding over a seam is not kicked up.
fn triangle_mesh(vertices: &[wallwheel::Vec3], triangles: Vec<[u32; 3]>) -> SharedShape {
    let vertices: Vec<Vector> = vertices
        .iter()
        .map(|p| Vector::new(p.x, p.y, p.z))
        .collect();
    SharedShape::trimesh_with_flags(
        vertices.clone(),
        triangles.clone(),
        TriMeshFlags::FIX_INTERNAL_EDGES_TWO_SIDED,
    )
    .or_else(|_| SharedShape::trimesh(vertices, triangles))
    .expect("a wallwheel mesh's triangles are finite and not degenerate")
}

/// A track's Rapier shapes, built once and shared (cheap to clone).
#[derive(Clone)]
pub struct TrackShapes {
    /// One compound per barrier.
    pub barriers: Vec<SharedShape>,
    /// What the props rest on: the level road's plane y = 0 and the road's raised triangles
    /// as one triangle mesh (empty on a track without props).
    pub prop_ground: Vec<SharedShape>,
}

impl core::fmt::Debug for TrackShapes {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "TrackShapes({} barriers, {} prop grounds)",
            self.barriers.len(),
            self.prop_ground.len()
        )
    }
}

impl TrackShapes {
    /// The shapes of `track`'s barriers (see the module's docs).
    pub fn of(track: &Track) -> TrackShapes {
        let n = track.samples.len();
        let barriers = track
            .barriers
            .iter()
            .map(|b| {
                let (pts, inward) = (b.points(), b.inward());
                let m = pts.len();
                // The heights a segment's box spans, at vertex i: on a layered track the road's
                // under the barrier; else both the road's and the terrain's (which may rise
                // beside the road, as on the circuit's banks), so that no car on either passes
                // over it.
                let height = |i: usize| -> (f64, f64) {
                    match b.heights() {
                        Some(h) => (h[i], h[i]),
                        None => {
                            let road = track.samples[i % n].height;
                            let p = pts[i];
                            let t = track
                                .ground
                                .terrain
                                .sample(p.x, p.z)
                                .map_or(road, |g| g.height);
                            (road.min(t), road.max(t))
                        }
                    }
                };
                let parts: Vec<(Pose, SharedShape)> = (0..m)
                    .filter_map(|i| {
                        let j = (i + 1) % m;
                        let (a, c) = (pts[i], pts[j]);
                        let d = c.minus(a);
                        let len = d.length();
                        if len < 1e-6 {
                            return None;
                        }
                        let along = d.scale(1.0 / len);
                        // The segment's normal toward the track; the box lies behind it.
                        let mut into = along.left();
                        if into.dot(inward[i].plus(inward[j])) < 0.0 {
                            into = into.scale(-1.0);
                        }
                        let (ha, hc) = (height(i), height(j));
                        let lo = ha.0.min(hc.0) - WALL_BELOW;
                        let hi = ha.1.max(hc.1) + WALL_ABOVE;
                        let mid = a.plus(d.scale(0.5)).minus(into.scale(0.5 * WALL_THICKNESS));
                        // Local x along the segment, local z toward the track.
                        let yaw = libm::atan2(into.x, into.z);
                        let pose = Pose::from_parts(
                            Vector::new(mid.x, 0.5 * (lo + hi), mid.z),
                            Rotation::from_axis_angle(Vector::Y, yaw),
                        );
                        let shape = SharedShape::cuboid(
                            0.5 * len + WALL_OVERLAP,
                            0.5 * (hi - lo),
                            0.5 * WALL_THICKNESS,
                        );
                        Some((pose, shape))
                    })
                    .collect();
                SharedShape::compound(parts)
            })
            .collect();
        // The props rest on the plane of the road's level stretches (y = 0, where the
        // figure-8 stands its cones), and on the road's triangles that rise above it (ramps and
        // deck) as one triangle mesh: a cone lying on the level road then touches one plane
        // (cheap) instead of the triangles under it.
        let mut prop_ground = Vec::new();
        if !track.props.is_empty() {
            prop_ground.push(SharedShape::halfspace(Vector::Y));
            if let Some(road) = &track.ground.road {
                let raised: Vec<[u32; 3]> = road
                    .triangles()
                    .iter()
                    .filter(|t| {
                        t.iter()
                            .any(|&i| road.vertices()[i as usize].y > LEVEL_ROAD)
                    })
                    .copied()
                    .collect();
                if !raised.is_empty() {
                    prop_ground.push(triangle_mesh(road.vertices(), raised));
                }
            }
        }
        TrackShapes {
            barriers,
            prop_ground,
        }
    }
}

/// What a step's contacts were, per car.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CarContacts {
    /// Touching a barrier after the step.
    pub barrier: bool,
    /// Deepest penetration into a barrier after the step (m, ≥ 0).
    pub barrier_depth: f64,
    /// Other cars touched (counted once per pair, on the lower-indexed car).
    pub cars: u32,
    /// Props touched.
    pub props: u32,
}

/// The Rapier world of one race.
pub struct World {
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    /// Per car, its chassis body and collider.
    chassis: Vec<(RigidBodyHandle, ColliderHandle)>,
    barriers: Vec<ColliderHandle>,
    /// Per track prop (in [`Track::props`] order), its body.
    pub props: Vec<RigidBodyHandle>,
}

impl Clone for World {
    /// Every set and the contacts' warm-start state are copied; the pipeline holds only
    /// workspace, so a copy gets a new one (and steps on with the same bits: tested).
    fn clone(&self) -> World {
        World {
            params: self.params,
            pipeline: PhysicsPipeline::new(),
            islands: self.islands.clone(),
            broad_phase: self.broad_phase.clone(),
            narrow_phase: self.narrow_phase.clone(),
            bodies: self.bodies.clone(),
            colliders: self.colliders.clone(),
            impulse_joints: self.impulse_joints.clone(),
            multibody_joints: self.multibody_joints.clone(),
            soft_bodies: self.soft_bodies.clone(),
            ccd: self.ccd.clone(),
            chassis: self.chassis.clone(),
            barriers: self.barriers.clone(),
            props: self.props.clone(),
        }
    }
}

impl core::fmt::Debug for World {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "World({} cars, {} barriers, {} props)",
            self.chassis.len(),
            self.barriers.len(),
            self.props.len()
        )
    }
}

impl World {
    /// The world of a race on `track` with these cars: a chassis body per car (at the car's
    /// pose), the track's barriers, and its props at rest where the track puts them.
    pub fn new(track: &Track, cars: &[&Vehicle], dt: f64) -> World {
        let params = IntegrationParameters {
            dt,
            num_solver_iterations: SOLVER_SUBSTEPS,
            // No continuous collision detection (Rapier's automatic CCD of fast bodies sweeps
            // every flying cone through the ground's triangles): see the module's docs.
            max_ccd_substeps: 0,
            ..IntegrationParameters::default()
        };
        let mut w = World {
            params,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::default(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            chassis: Vec::new(),
            barriers: Vec::new(),
            props: Vec::new(),
        };
        for car in cars {
            w.add_car(car);
        }
        let fixed = w.bodies.insert(RigidBodyBuilder::fixed());
        for shape in &track.shapes().barriers {
            let c = ColliderBuilder::new(shape.clone())
                .mass_properties(MassProperties::default())
                .friction(BARRIER_FRICTION)
                .restitution(BARRIER_RESTITUTION)
                .collision_groups(InteractionGroups::new(
                    BARRIERS,
                    CARS | PROPS,
                    InteractionTestMode::And,
                ));
            let h = w.colliders.insert_with_parent(c, fixed, &mut w.bodies);
            w.barriers.push(h);
        }
        for shape in &track.shapes().prop_ground {
            let ground = ColliderBuilder::new(shape.clone())
                .mass_properties(MassProperties::default())
                .friction(0.8)
                .collision_groups(InteractionGroups::new(
                    PROP_GROUND,
                    PROPS,
                    InteractionTestMode::And,
                ));
            w.colliders.insert_with_parent(ground, fixed, &mut w.bodies);
        }
        for p in &track.props {
            let PropKind::Cone = p.kind;
            // Rapier's cone is centred half way up its axis (+Y, the apex up).
            let body = RigidBodyBuilder::dynamic()
                .translation(Vector::new(
                    p.position_ws.x,
                    p.position_ws.y + 0.5 * CONE_HEIGHT,
                    p.position_ws.z,
                ))
                .sleeping(true);
            let volume = core::f64::consts::PI * CONE_RADIUS * CONE_RADIUS * CONE_HEIGHT / 3.0;
            let collider = ColliderBuilder::cone(0.5 * CONE_HEIGHT, CONE_RADIUS)
                .density(CONE_MASS / volume)
                .friction(0.6)
                .restitution(0.3)
                .collision_groups(InteractionGroups::new(
                    PROPS,
                    CARS | BARRIERS | PROPS | PROP_GROUND,
                    InteractionTestMode::And,
                ));
            let b = w.bodies.insert(body);
            w.bodies[b].activation_mut().time_until_sleep = PROP_TIME_UNTIL_SLEEP;
            w.colliders.insert_with_parent(collider, b, &mut w.bodies);
            w.props.push(b);
        }
        w
    }

    fn add_car(&mut self, car: &Vehicle) {
        let s = car.settings();
        let body = self.bodies.insert(wallwheel_rapier::chassis_body(s));
        let collider = wallwheel_rapier::chassis_collider(s)
            .friction(CAR_FRICTION)
            .restitution(CAR_RESTITUTION)
            .collision_groups(InteractionGroups::new(
                CARS,
                CARS | BARRIERS | PROPS,
                InteractionTestMode::And,
            ));
        let c = self
            .colliders
            .insert_with_parent(collider, body, &mut self.bodies);
        // The mass properties now, not at the first step: until then the body's centre of
        // mass would be its collider's (the chassis box sits above the car's centre of mass).
        let rb = &mut self.bodies[body];
        rb.recompute_mass_properties_from_colliders(&self.colliders);
        wallwheel_rapier::put_body(car.body(), rb);
        self.chassis.push((body, c));
    }

    /// Car `k`'s chassis after its body settings changed (mass, inertia, chassis box): the
    /// body's mass properties and the collider's box and offset become what a car with these
    /// settings gets from [`World::new`]; pose and velocities stay.
    pub fn retune_car(&mut self, k: usize, car: &Vehicle) {
        let Some(&(body, collider)) = self.chassis.get(k) else {
            return;
        };
        let s = car.settings();
        let fresh = wallwheel_rapier::chassis_collider(s);
        if let Some(co) = self.colliders.get_mut(collider) {
            co.set_shape(fresh.shape);
            co.set_position_wrt_parent(fresh.position);
        }
        let rb = &mut self.bodies[body];
        rb.set_additional_mass_properties(wallwheel_rapier::chassis_mass_properties(s), true);
        rb.recompute_mass_properties_from_colliders(&self.colliders);
        wallwheel_rapier::put_body(car.body(), rb);
    }

    /// The mass (kg) and the collider's half extents (m, chassis frame) Rapier has for car `k`.
    pub fn chassis_of(&self, k: usize) -> Option<(f64, [f64; 3])> {
        let &(body, collider) = self.chassis.get(k)?;
        let half = self
            .colliders
            .get(collider)?
            .shape()
            .as_cuboid()?
            .half_extents;
        Some((self.bodies.get(body)?.mass(), [half.x, half.y, half.z]))
    }

    /// Forget car `i` (its body and collider leave the world); the later cars move down one.
    pub fn remove_car(&mut self, i: usize) {
        if i < self.chassis.len() {
            let (b, _) = self.chassis.remove(i);
            self.bodies.remove(
                b,
                &mut self.islands,
                &mut self.colliders,
                &mut self.impulse_joints,
                &mut self.multibody_joints,
                &mut self.soft_bodies,
                true,
            );
        }
    }

    /// Cars in the world.
    pub fn cars(&self) -> usize {
        self.chassis.len()
    }

    /// One step of `dt` for every car: the car's own step on `ground` with its controls (NaN
    /// controls are driven as none; [`wallwheel_rapier::step_on_ground`]), then Rapier's step,
    /// which integrates the cars' new velocities from their poses before the step along with
    /// every contact, then each car takes its body's pose and velocities back. `refused[k]` says whether car `k` refused the pose (a state beyond
    /// wallwheel's bounds: the caller resets it); `contacts[k]` gets its contacts after the
    /// step.
    pub fn step(
        &mut self,
        ground: &crate::track::TrackGround,
        cars: &mut [Car],
        contacts: &mut [CarContacts],
        refused: &mut [bool],
    ) {
        let dt = self.params.dt;
        for (k, car) in cars.iter_mut().enumerate() {
            let rb = &mut self.bodies[self.chassis[k].0];
            let v = &mut car.vehicle;
            if wallwheel_rapier::step_on_ground(v, rb, ground, &car.controls, dt).is_err() {
                // Only NaN controls are refused; drive on with none this step.
                let none = Controls::default();
                let _ = wallwheel_rapier::step_on_ground(v, rb, ground, &none, dt);
            }
        }
        if self.untouched(cars) {
            // Rapier's step would only integrate the cars' new velocities, which their own
            // steps have already done: the bodies take the cars' new poses instead.
            for (k, car) in cars.iter().enumerate() {
                wallwheel_rapier::put_body(car.vehicle.body(), &mut self.bodies[self.chassis[k].0]);
                refused[k] = false;
                contacts[k] = CarContacts::default();
            }
            return;
        }
        self.pipeline.step(
            Vector::new(0.0, -ground.gravity(), 0.0),
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        for (k, car) in cars.iter_mut().enumerate() {
            let rb = &self.bodies[self.chassis[k].0];
            refused[k] = wallwheel_rapier::take_body(&mut car.vehicle, rb).is_err();
            contacts[k] = self.contacts_of(k);
        }
    }

    /// Whether nothing in the world can touch anything else this step, so that Rapier need not
    /// step: every prop asleep, and no car's chassis box, swept from its pose before the step
    /// (its body's, still) to the car's after it and grown by [`FREE_MARGIN`], reaching a
    /// barrier's box, a prop or another car's swept box (bounding boxes, world axes: a
    /// conservative test).
    fn untouched(&self, cars: &[Car]) -> bool {
        if self.props.iter().any(|&h| !self.bodies[h].is_sleeping()) {
            return false;
        }
        // The ball around a cone's body origin (its centre, half way up its axis) that holds it.
        let reach = f64::sqrt(CONE_RADIUS * CONE_RADIUS + 0.25 * CONE_HEIGHT * CONE_HEIGHT);
        let mut swept: Vec<Aabb> = Vec::with_capacity(cars.len());
        for (k, car) in cars.iter().enumerate() {
            let (body, collider) = self.chassis[k];
            let (Some(rb), Some(co)) = (self.bodies.get(body), self.colliders.get(collider)) else {
                return false;
            };
            let b = car.vehicle.body();
            let q = b.orientation;
            let rotation = Rotation::from_xyzw(q.x, q.y, q.z, q.w);
            let p = b.position_ws;
            let after = Pose::from_parts(
                Vector::new(p.x, p.y, p.z) - rotation * rb.local_center_of_mass(),
                rotation,
            );
            // The collider's own pose is Rapier's from its last step: take the body's.
            let (shape, offset) = (co.shape(), co.position_wrt_parent().copied());
            let offset = offset.unwrap_or(Pose::IDENTITY);
            let (from, to) = (
                shape.compute_aabb(&(*rb.position() * offset)),
                shape.compute_aabb(&(after * offset)),
            );
            let grow = Vector::splat(FREE_MARGIN);
            let aabb = Aabb::new(from.mins.min(to.mins) - grow, from.maxs.max(to.maxs) + grow);
            if !aabb.mins.is_finite() || !aabb.maxs.is_finite() {
                return false;
            }
            for &h in &self.barriers {
                let Some(barrier) = self.colliders.get(h) else {
                    continue;
                };
                let Some(compound) = barrier.shape().as_compound() else {
                    return false;
                };
                // The barriers' compounds are placed at the world's origin, unrotated.
                let local = aabb.transform_by(&barrier.position().inverse());
                if compound.bvh().intersect_aabb(&local).next().is_some() {
                    return false;
                }
            }
            // A prop (asleep, so where its last step left it) within the ball around its
            // body's origin that holds it.
            for &h in &self.props {
                let c = self.bodies[h].translation();
                // How far inside the box the centre is (< 0 outside it); NaN counts as near.
                let d = (c - aabb.mins).min(aabb.maxs - c).min_element();
                if d.is_nan() || d >= -reach {
                    return false;
                }
            }
            if swept.iter().any(|other| other.intersects(&aabb)) {
                return false;
            }
            swept.push(aabb);
        }
        true
    }

    /// Car `k`'s contacts as the last step left them.
    fn contacts_of(&self, k: usize) -> CarContacts {
        let mut out = CarContacts::default();
        let own = self.chassis[k].1;
        for pair in self.narrow_phase.contact_pairs_with(own) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let other = if pair.collider1 == own {
                pair.collider2
            } else {
                pair.collider1
            };
            if self.barriers.contains(&other) {
                out.barrier = true;
                if let Some(r) = pair.rigid() {
                    for m in &r.manifolds {
                        for p in &m.points {
                            out.barrier_depth = out.barrier_depth.max(-p.dist);
                        }
                    }
                }
            } else if let Some(j) = self.chassis.iter().position(|c| c.1 == other) {
                if j > k {
                    out.cars += 1;
                }
            } else {
                out.props += 1;
            }
        }
        out
    }

    /// Prop `i`'s pose: its base's centre (m, world) and its up axis (unit).
    pub fn prop_pose(&self, i: usize) -> Option<(wallwheel::Vec3, wallwheel::Quat)> {
        let b = self.bodies.get(*self.props.get(i)?)?;
        let q = b.rotation();
        let up = q * Vector::Y;
        let c = b.translation() - up * (0.5 * CONE_HEIGHT);
        Some((
            wallwheel::Vec3::new(c.x, c.y, c.z),
            wallwheel::Quat {
                x: q.x,
                y: q.y,
                z: q.z,
                w: q.w,
            },
        ))
    }

    /// Feed every prop's pose and velocities, bit for bit, to `f` (for the race's hash).
    pub fn visit_props(&self, mut f: impl FnMut(f64)) {
        for h in &self.props {
            let b = &self.bodies[*h];
            let (t, q, v, w) = (b.translation(), b.rotation(), b.linvel(), b.angvel());
            for x in [
                t.x, t.y, t.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z,
            ] {
                f(x);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::{Prop, PropKind};
    use wallwheel::Vec3;

    /// A new world on the figure-8 leaves its 24 cones asleep where the track put them while
    /// nothing comes near them: its steps need no Rapier step at all. Woken (as a car's touch
    /// wakes them), they sleep again, upright within 0.01 rad and within a millimetre of where
    /// the track put them, once still for [`PROP_TIME_UNTIL_SLEEP`]: by the 20th step (Rapier's
    /// default of 0.5 s kept them awake for 60).
    #[test]
    fn cones_settle_and_sleep_within_twenty_steps() {
        let track = Track::figure8().unwrap();
        let mut world = World::new(&track, &[], crate::race::DT);
        let awake = |w: &World| {
            w.props
                .iter()
                .filter(|h| !w.bodies[**h].is_sleeping())
                .count()
        };
        assert_eq!(track.props.len(), 24);
        let placed: Vec<_> = (0..24).map(|i| world.prop_pose(i).unwrap()).collect();
        for _ in 0..60 {
            world.step(&track.ground, &mut [], &mut [], &mut []);
        }
        assert_eq!(awake(&world), 0, "nothing came near the cones");
        for (i, pose) in placed.iter().enumerate() {
            assert_eq!(world.prop_pose(i).unwrap(), *pose, "cone {i} moved");
        }
        for &h in &world.props {
            world.bodies[h].wake_up(true);
        }
        world.step(&track.ground, &mut [], &mut [], &mut []);
        assert_eq!(
            awake(&world),
            24,
            "a woken cone stays awake for a step at least"
        );
        let mut asleep_at = None;
        for k in 2..=60 {
            world.step(&track.ground, &mut [], &mut [], &mut []);
            if asleep_at.is_none() && awake(&world) == 0 {
                asleep_at = Some(k);
            }
        }
        let k = asleep_at.expect("the cones never slept");
        assert!(k <= 20, "the cones slept after {k} steps");
        for (i, p) in track.props.iter().enumerate() {
            let (base, q) = world.prop_pose(i).unwrap();
            let up = q.rotate(Vec3::Y);
            assert!(up.y > libm::cos(0.01), "cone {i} tilted: up {up:?}");
            assert!(
                (base - p.position_ws).length() < 1e-3,
                "cone {i} at {base:?}, placed at {:?}",
                p.position_ws
            );
        }
    }

    /// Cones dropped from half a metre onto the figure-8's road where it is not level — on the
    /// bridge deck 7 m up, half way up a ramp, and on the road under the deck — come to rest on
    /// that road: their base within 5 cm of the surface the wheels drive on there (a ground
    /// plane at y = 0 would have let them fall through the deck and the ramp).
    #[test]
    fn cones_rest_on_the_road_they_fall_on() {
        let mut track = Track::figure8().unwrap();
        let bridge = track.bridge.as_ref().unwrap();
        let (upper, lower) = (bridge.upper, bridge.lower);
        let ramp = track
            .samples
            .iter()
            .position(|t| t.height > 3.0 && t.height < 4.0)
            .map(|k| k as f64 * track.length / track.samples.len() as f64)
            .unwrap();
        let first = track.props.len();
        let mut surface = Vec::new();
        for s in [upper, ramp, lower] {
            let (c, _) = track.point_at(s);
            let level = track.sample(track.index_at(s)).height;
            let y = track.ground.height_under(c.x, level, c.z).unwrap();
            surface.push(y);
            track.props.push(Prop {
                kind: PropKind::Cone,
                position_ws: Vec3::new(c.x, y + 0.5, c.z),
            });
        }
        assert!(
            surface[0] > 6.0 && surface[1] > 2.5 && surface[2] < 0.5,
            "{surface:?}"
        );
        let mut world = World::new(&track, &[], crate::race::DT);
        for &h in &world.props[first..] {
            world.bodies[h].wake_up(true);
        }
        for _ in 0..(2.0 / crate::race::DT) as usize {
            world.step(&track.ground, &mut [], &mut [], &mut []);
        }
        for (k, &y) in surface.iter().enumerate() {
            let (base, q) = world.prop_pose(first + k).unwrap();
            let up = q.rotate(Vec3::Y);
            assert!(up.y > 0.99, "cone {k} fell over: up {up:?}");
            assert!(
                (base.y - y).abs() < 0.05,
                "cone {k}: base at {}, road at {y}",
                base.y
            );
        }
    }
}
