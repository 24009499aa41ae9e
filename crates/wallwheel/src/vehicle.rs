//! The vehicle: settings + state + [`Vehicle::step`], which reads as its list of stages.
//!
//! ```text
//! step:  steering → in substeps of at most 0.5 m travel:
//!          external forces (gravity, drag) → ground query (wheels, chassis corners)
//!          → rows (normal, longitudinal, lateral per wheel; chassis corners)
//!          → solve (default, pacejka: warm start + iterated sequential impulses;
//!                   paper: eq. 5–8 once per wheel from the current velocity)
//!          → integrate → telemetry
//! ```
//! The kinematic baselines replace the substeps with [`crate::kinematic`].

use crate::body::RigidBody;
use crate::ground::{Ground, SurfaceKind};
use crate::math::{clamp, Mat3, Quat, Vec3};
use crate::settings::{
    Contact, ControlError, Controls, Drive, Model, SettingsError, VehicleSettings,
};
use crate::solver::{solve_contact, Row, Softness, Spring};
use crate::wall;
use serde::{Deserialize, Serialize};

/// Per-wheel state carried from step to step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WheelState {
    /// Suspension length, mount to wheel centre along the body's −Y axis (m), [0, rest length].
    pub suspension_length: f64,
    /// Wheel rotation angle about its axle, for drawing (rad, + rolling forward), in [0, 2π).
    pub spin: f64,
    /// Last step's impulses (N·s): normal, longitudinal (+ forward), lateral (+ left); the
    /// default solve starts from them (warm start).
    pub impulse: [f64; 3],
}

/// The whole dynamic state of a car: restoring it reproduces the run bit for bit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct VehicleState {
    pub body: RigidBody,
    /// Current front steering angle (rad, + left), after the rate limit.
    pub steer: f64,
    /// Simulated time (s).
    pub time: f64,
    pub wheels: [WheelState; 4],
}

impl VehicleState {
    /// Visit every number of the state in a fixed order (used by hashing and snapshots).
    pub fn visit(&mut self, f: &mut dyn FnMut(&mut f64)) {
        let b = &mut self.body;
        for v in [
            &mut b.mass,
            &mut b.inertia_vs.x,
            &mut b.inertia_vs.y,
            &mut b.inertia_vs.z,
        ] {
            f(v);
        }
        for v in [
            &mut b.position_ws,
            &mut b.velocity_ws,
            &mut b.angular_velocity_ws,
        ] {
            f(&mut v.x);
            f(&mut v.y);
            f(&mut v.z);
        }
        let q = &mut b.orientation;
        for v in [&mut q.x, &mut q.y, &mut q.z, &mut q.w] {
            f(v);
        }
        f(&mut self.steer);
        f(&mut self.time);
        for w in &mut self.wheels {
            f(&mut w.suspension_length);
            f(&mut w.spin);
            for v in &mut w.impulse {
                f(v);
            }
        }
    }

    /// Fold the bit patterns of the whole state into an FNV-1a 64-bit hash.
    pub fn hash_into(&self, hash: &mut u64) {
        let mut s = *self;
        s.visit(&mut |v| {
            for byte in v.to_bits().to_le_bytes() {
                *hash ^= byte as u64;
                *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
            }
        });
    }
}

/// The FNV-1a offset basis: start value for [`VehicleState::hash_into`].
pub const HASH_SEED: u64 = 0xcbf2_9ce4_8422_2325;

/// What one wheel did in the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelTelemetry {
    pub in_contact: bool,
    /// Wheel centre (world, m).
    pub center_ws: Vec3,
    /// Contact point on the ground (world, m); meaningful when `in_contact`.
    pub contact_point_ws: Vec3,
    /// Ground normal at the contact (world, unit).
    pub normal_ws: Vec3,
    /// Normal impulse this step (N·s), ≥ 0.
    pub normal_impulse: f64,
    /// Wheel load, normal impulse / dt (N), ≥ 0.
    pub load: f64,
    /// Lateral impulse this step (N·s, + toward the wheel's left).
    pub lateral_impulse: f64,
    /// Longitudinal impulse this step (N·s, + along the wheel's heading).
    pub longitudinal_impulse: f64,
    /// Slip angle after the step: atan2(lateral, |longitudinal|) velocity of the contact point
    /// (rad, + when the wheel moves toward its left), in [−π/2, π/2].
    pub slip_angle: f64,
    /// Grip use |J| / (μ_s N), ≥ 0; 1 means the friction limit is reached (paper mode can exceed it).
    pub grip_use: f64,
    /// Sliding: at the friction limit, or sliding sideways faster than `skid_speed`.
    pub sliding: bool,
    /// This wheel's steering angle (rad, + left).
    pub steer: f64,
    /// Suspension length (m).
    pub suspension_length: f64,
    /// Surface under the wheel.
    pub surface: Option<SurfaceKind>,
}

/// Why a step was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// `dt` not finite or outside (0, 0.1] s.
    Dt(f64),
    /// A control that is NaN or infinite.
    Control(ControlError),
}

impl core::fmt::Display for StepError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StepError::Dt(v) => write!(f, "`dt` = {v}: must be finite and in (0, 0.1] (s)"),
            StepError::Control(c) => {
                write!(f, "control `{}` = {}: must be finite", c.field, c.value)
            }
        }
    }
}
impl std::error::Error for StepError {}

/// Why a car could not be placed.
#[derive(Clone, Debug, PartialEq)]
pub enum PlaceError {
    /// No ground under (x, z).
    NoGround { x: f64, z: f64 },
    /// A placement number that is NaN or infinite.
    NotFinite(&'static str, f64),
}

impl core::fmt::Display for PlaceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PlaceError::NoGround { x, z } => write!(f, "no ground under x = {x}, z = {z}"),
            PlaceError::NotFinite(field, v) => write!(f, "`{field}` = {v}: must be finite"),
        }
    }
}
impl std::error::Error for PlaceError {}

/// Numbers derived once from the settings.
#[derive(Clone, Debug)]
struct Derived {
    mounts_vs: [Vec3; 4],
    corners_vs: [Vec3; 8],
    driven: [bool; 4],
    n_driven: f64,
    /// Centre-of-mass height above flat ground at static equilibrium (m).
    ride_height: f64,
    /// Static pitch angle on flat ground (rad, + nose down).
    ride_pitch: f64,
}

impl Derived {
    fn new(s: &VehicleSettings) -> Derived {
        let mounts_vs = [0, 1, 2, 3].map(|i| s.mount_vs(i));
        let half = Vec3::from_array(s.chassis_size) * 0.5;
        let o = Vec3::from_array(s.chassis_offset);
        let mut corners_vs = [Vec3::ZERO; 8];
        for (k, c) in corners_vs.iter_mut().enumerate() {
            let sx = if k & 1 == 0 { 1.0 } else { -1.0 };
            let sy = if k & 2 == 0 { -1.0 } else { 1.0 };
            let sz = if k & 4 == 0 { 1.0 } else { -1.0 };
            *c = o + Vec3::new(sx * half.x, sy * half.y, sz * half.z);
        }
        let driven = match s.drive {
            Drive::Front => [true, true, false, false],
            Drive::Rear => [false, false, true, true],
            Drive::All => [true; 4],
        };
        // Static loads by the lever rule; each axle's compression gives its ride height.
        let l = s.wheelbase();
        let w = s.mass * s.gravity;
        let (load_f, load_r) = (0.5 * w * s.cg_to_rear / l, 0.5 * w * s.cg_to_front / l);
        // A spring too soft to carry its share bottoms out: at most the whole rest length
        // (found by the `step` fuzzer: k = 7e-312 N/m put the car at −∞).
        let comp = |load: f64| match s.contact {
            Contact::Suspension => (load / s.suspension_stiffness).min(s.suspension_rest_length),
            Contact::Rigid => 0.0,
        };
        let h = |load: f64| s.suspension_rest_length - comp(load) + s.wheel_radius - s.mount_height;
        let (h_f, h_r) = (h(load_f), h(load_r));
        Derived {
            mounts_vs,
            corners_vs,
            driven,
            n_driven: driven.iter().filter(|d| **d).count() as f64,
            ride_height: h_f + (h_r - h_f) * s.cg_to_front / l,
            ride_pitch: libm::atan((h_r - h_f) / l),
        }
    }
}

/// One wheel's contact with the ground this step.
#[derive(Clone, Copy, Debug)]
struct WheelContact {
    point_ws: Vec3,
    normal_ws: Vec3,
    center_ws: Vec3,
    /// Suspension length at contact (m); may exceed the rest length for a speculative rigid contact.
    length: f64,
    friction: f64,
    surface: SurfaceKind,
}

/// The rows and accumulated impulses of one wheel in contact.
#[derive(Clone, Copy, Debug)]
struct WheelRows {
    normal: Row,
    long: Row,
    lat: Row,
    /// Suspension spring (suspension contact) or separation (rigid contact, m).
    spring: Spring,
    separation: f64,
    /// Coulomb limit μ_s (surface × tyre).
    friction: f64,
    /// Engine impulse this step (N·s, + forward).
    drive: f64,
    /// Brake + handbrake impulse bound (N·s), ≥ 0.
    brake: f64,
    /// Per-step fraction of lateral velocity the wall removes (default mode), [0, 1].
    wall: f64,
    acc: [f64; 3],
}

/// One chassis corner touching (or about to touch) the ground.
#[derive(Clone, Copy, Debug)]
struct CornerRows {
    normal: Row,
    t1: Row,
    t2: Row,
    separation: f64,
    friction: f64,
    acc: [f64; 3],
}

/// Friction of the chassis scraping the ground, as a fraction of the surface's.
const CHASSIS_FRICTION: f64 = 0.5;
/// Shaft speed (m/s) above which the damper force stops growing: the suspension force is capped
/// at `k·L0 + c·DAMPER_BLOWOFF` (for the bmw320i 15.2 kN a wheel, 5× its static load).
const DAMPER_BLOWOFF: f64 = 2.0;
/// Largest distance (m) a chassis point may travel in one substep; longer steps are split.
const MAX_TRAVEL: f64 = 0.5;
/// At most this many substeps in one step.
const MAX_SUBSTEPS: u32 = 64;
/// At most this many ground samples along a wheel's path in one step (sweep).
const MAX_SWEEP_SAMPLES: f64 = 32.0;
/// A rigid wheel this close to the ground (m) counts as touching it.
const RIGID_TOUCH: f64 = 0.005;
/// A chassis corner moving farther than this in one step also looks at the terrain where it
/// will be (m).
const LOOKAHEAD: f64 = 0.1;
/// A chassis corner within this distance of the ground gets a speculative contact (m).
const SPECULATIVE: f64 = 0.05;

/// A car: settings, model, state and last step's telemetry.
#[derive(Clone, Debug)]
pub struct Vehicle {
    settings: VehicleSettings,
    model: Model,
    state: VehicleState,
    telemetry: [WheelTelemetry; 4],
    derived: Derived,
}

impl Vehicle {
    /// A car at rest at the origin; call [`Vehicle::place`] to put it on the ground.
    pub fn new(settings: VehicleSettings, model: Model) -> Result<Vehicle, SettingsError> {
        settings.validate()?;
        let body = RigidBody::new(settings.mass, settings.inertia_vs());
        let derived = Derived::new(&settings);
        let wheel = WheelState {
            suspension_length: settings.suspension_rest_length,
            ..Default::default()
        };
        Ok(Vehicle {
            state: VehicleState {
                body,
                steer: 0.0,
                time: 0.0,
                wheels: [wheel; 4],
            },
            settings,
            model,
            telemetry: [WheelTelemetry::default(); 4],
            derived,
        })
    }

    pub fn settings(&self) -> &VehicleSettings {
        &self.settings
    }

    /// Replace the settings (validated); the state is kept.
    pub fn set_settings(&mut self, settings: VehicleSettings) -> Result<(), SettingsError> {
        settings.validate()?;
        self.state.body.mass = settings.mass;
        self.state.body.inertia_vs = settings.inertia_vs();
        self.derived = Derived::new(&settings);
        self.settings = settings;
        Ok(())
    }

    pub fn model(&self) -> Model {
        self.model
    }

    /// Switch the wheel model; the state is kept, warm-start impulses are dropped.
    pub fn set_model(&mut self, model: Model) {
        self.model = model;
        for w in &mut self.state.wheels {
            w.impulse = [0.0; 3];
        }
    }

    pub fn state(&self) -> &VehicleState {
        &self.state
    }
    pub fn body(&self) -> &RigidBody {
        &self.state.body
    }
    /// Last step's per-wheel telemetry (0 FL, 1 FR, 2 RL, 3 RR).
    pub fn telemetry(&self) -> &[WheelTelemetry; 4] {
        &self.telemetry
    }

    /// A copy of the whole dynamic state.
    pub fn snapshot(&self) -> VehicleState {
        self.state
    }
    /// Continue from a snapshot: the run goes on bit-identically to the one it was taken from.
    pub fn restore(&mut self, state: &VehicleState) {
        self.state = *state;
    }

    /// Place the car at rest on the ground under `(x, z)` (m), facing `heading` (rad about +Y,
    /// 0 = +Z, π/2 = +X), aligned with the ground normal, its suspension at static equilibrium,
    /// moving forward at `speed` (m/s) along the ground.
    pub fn place<G: Ground + ?Sized>(
        &mut self,
        ground: &G,
        x: f64,
        z: f64,
        heading: f64,
        speed: f64,
    ) -> Result<(), PlaceError> {
        for (name, v) in [("x", x), ("z", z), ("heading", heading), ("speed", speed)] {
            if !v.is_finite() {
                return Err(PlaceError::NotFinite(name, v));
            }
        }
        let g = ground.sample(x, z).ok_or(PlaceError::NoGround { x, z })?;
        let d = &self.derived;
        let yaw = Quat::from_yaw(heading);
        // Fit the ground under the four wheels (on curved terrain the normal under the centre
        // of mass alone would tilt the car into a hill), falling back to that normal.
        let feet = d.mounts_vs.map(|m| {
            let p = Vec3::new(x, g.height, z) + yaw.rotate(Vec3::new(m.x, 0.0, m.z));
            ground
                .sample(p.x, p.z)
                .map(|s| Vec3::new(p.x, s.height, p.z))
        });
        let (mut normal, mut foot) = (g.normal_ws, Vec3::new(x, g.height, z));
        if let [Some(fl), Some(fr), Some(rl), Some(rr)] = feet {
            let n = (fl - rr).cross(fr - rl);
            let n = if n.y < 0.0 { -n } else { n };
            if let Some(n) = n.try_normalize().filter(|n| n.y > 0.2) {
                normal = n;
                // The fitted plane's height under (x, z).
                let c = (fl + fr + rl + rr) * 0.25;
                foot = Vec3::new(x, c.y - (n.x * (x - c.x) + n.z * (z - c.z)) / n.y, z);
            }
        }
        let orientation = Quat::from_rotation_arc(Vec3::Y, normal)
            .mul_quat(yaw)
            .mul_quat(Quat::from_axis_angle(Vec3::X, d.ride_pitch));
        let b = &mut self.state.body;
        b.orientation = orientation;
        b.position_ws = foot + normal * d.ride_height;
        // Lift the car clear where the chassis box would start inside the terrain.
        let dig = d
            .corners_vs
            .iter()
            .filter_map(|c| {
                let p = b.point_ws(*c);
                ground.sample(p.x, p.z).map(|s| s.height - p.y)
            })
            .fold(0.0, f64::max);
        b.position_ws.y += dig;
        let forward = orientation
            .rotate(Vec3::Z)
            .reject(normal)
            .normalize_or_zero();
        b.velocity_ws = forward * speed;
        b.angular_velocity_ws = Vec3::ZERO;
        self.state.steer = 0.0;
        for w in &mut self.state.wheels {
            *w = WheelState {
                suspension_length: self.settings.suspension_rest_length,
                ..Default::default()
            };
        }
        self.telemetry = [WheelTelemetry::default(); 4];
        Ok(())
    }

    /// Advance by `dt` s (finite, in (0, 0.1]) with the driver's `controls`.
    pub fn step<G: Ground + ?Sized>(
        &mut self,
        ground: &G,
        controls: &Controls,
        dt: f64,
    ) -> Result<(), StepError> {
        if !(dt > 0.0 && dt <= 0.1) {
            return Err(StepError::Dt(dt));
        }
        let c = controls
            .sanitized(self.settings.max_steer)
            .map_err(StepError::Control)?;
        let steer = self.steering(&c, dt);
        if self.model.is_kinematic() {
            crate::kinematic::step(self, ground, &c, &steer, dt);
        } else {
            let n = self.substeps(dt);
            let h = dt / n as f64;
            self.impulse_step(ground, &c, &steer, h);
            if n > 1 {
                // Telemetry covers the whole step: impulses add up, a wheel touched or slid if it
                // did in any substep, the rest is the last substep's.
                let mut sum = self.telemetry;
                for _ in 1..n {
                    self.impulse_step(ground, &c, &steer, h);
                    for (acc, t) in sum.iter_mut().zip(&self.telemetry) {
                        let total = [
                            acc.normal_impulse + t.normal_impulse,
                            acc.lateral_impulse + t.lateral_impulse,
                            acc.longitudinal_impulse + t.longitudinal_impulse,
                        ];
                        let (touched, slid, grip) = (
                            acc.in_contact || t.in_contact,
                            acc.sliding || t.sliding,
                            acc.grip_use.max(t.grip_use),
                        );
                        *acc = *t;
                        [
                            acc.normal_impulse,
                            acc.lateral_impulse,
                            acc.longitudinal_impulse,
                        ] = total;
                        (acc.in_contact, acc.sliding, acc.grip_use) = (touched, slid, grip);
                        acc.load = acc.normal_impulse / dt;
                    }
                }
                self.telemetry = sum;
            }
        }
        self.state.time += dt;
        Ok(())
    }

    /// How many equal substeps this step needs so that no point of the chassis travels more
    /// than [`MAX_TRAVEL`] in one: a fast car's contacts then see the terrain it crosses.
    /// Default mode's wall is step-size invariant, so splitting a step changes no handling.
    fn substeps(&self, dt: f64) -> u32 {
        let b = &self.state.body;
        let reach = self
            .derived
            .corners_vs
            .iter()
            .map(|c| c.length())
            .fold(0.0, f64::max);
        let travel = (b.velocity_ws.length() + b.angular_velocity_ws.length() * reach) * dt;
        let n = libm::ceil(travel / MAX_TRAVEL);
        if n > 1.0 {
            (n as u32).min(MAX_SUBSTEPS)
        } else {
            1
        }
    }

    /// One step of the impulse models (default, paper, pacejka): the stages in order.
    fn impulse_step<G: Ground + ?Sized>(
        &mut self,
        ground: &G,
        c: &Controls,
        steer: &[f64; 4],
        dt: f64,
    ) {
        // The car's speed for eq. 8 and the engine is its speed at the start of the step:
        // read after gravity, a car at rest would seem to move at g·dt (0.16 m/s at 60 Hz) and
        // the rest hold would not fully stiffen the wall (a parked car with mu_max = 0.8 crept
        // 1 mm/s on 15°).
        let v0 = self.state.body.velocity_ws;
        self.external_forces(dt);
        let contacts = self.query_wheels(ground, steer, dt);
        let mut wheels = self.wheel_rows(&contacts, c, steer, v0, dt);
        let mut corners = self.corner_rows(ground, dt);
        match self.model {
            Model::Paper => self.solve_paper(&mut wheels, &mut corners, dt),
            _ => self.solve_iterated(&mut wheels, &mut corners, dt),
        }
        let slip = self.contact_velocities(&contacts, &wheels);
        self.state.body.integrate_position(dt);
        self.write_telemetry(&contacts, &wheels, &slip, steer, dt);
    }

    // ---- stage 1: steering ----

    /// Move the steering toward the target at the rate limit; per-wheel angles (Ackermann).
    fn steering(&mut self, c: &Controls, dt: f64) -> [f64; 4] {
        let s = &self.settings;
        let max_step = s.steer_rate * dt;
        let delta = clamp(c.steer - self.state.steer, -max_step, max_step);
        self.state.steer = clamp(self.state.steer + delta, -s.max_steer, s.max_steer);
        let d = self.state.steer;
        if d == 0.0 || !s.ackermann {
            return [d, d, 0.0, 0.0];
        }
        // Both front wheels roll about the centre at signed radius R = l / tan δ, to the left
        // for δ > 0; wheel i at lateral offset x_i steers atan(l / (R − x_i)).
        let l = s.wheelbase();
        let r = l / libm::tan(d);
        let x = 0.5 * s.track_front;
        [libm::atan(l / (r - x)), libm::atan(l / (r + x)), 0.0, 0.0]
    }

    // ---- stage 2: external forces ----

    fn external_forces(&mut self, dt: f64) {
        let s = &self.settings;
        let b = &mut self.state.body;
        b.velocity_ws.y -= s.gravity * dt;
        let v = b.velocity_ws;
        let speed = v.length();
        if s.drag > 0.0 && speed > 0.0 {
            // Implicit in |v|: never reverses the velocity at any dt.
            let k = s.drag * speed * dt / s.mass;
            b.velocity_ws = v * (1.0 / (1.0 + k));
        }
    }

    // ---- stage 3: ground query ----

    /// Each wheel's contact: a sphere of the wheel radius moving along the suspension axis,
    /// against the local plane under the wheel and two probes ahead and behind on its rim.
    fn query_wheels<G: Ground + ?Sized>(
        &self,
        ground: &G,
        steer: &[f64; 4],
        dt: f64,
    ) -> [Option<WheelContact>; 4] {
        let s = &self.settings;
        let b = &self.state.body;
        let (_, up, fwd) = b.axes_ws();
        let down = -up;
        let r = s.wheel_radius;
        let l0 = s.suspension_rest_length;
        let reach = match s.contact {
            Contact::Suspension => l0,
            Contact::Rigid => l0 + SPECULATIVE,
        };
        let mut out = [None; 4];
        for (i, slot) in out.iter_mut().enumerate() {
            let mount = b.point_ws(self.derived.mounts_vs[i]);
            let rest_center = mount + down * l0;
            let Some(g) = ground.sample(rest_center.x, rest_center.z) else {
                continue;
            };
            let dn = down.dot(g.normal_ws);
            if dn > -0.2 {
                continue; // suspension axis nearly along the ground or pointing away from it
            }
            let q = Vec3::new(rest_center.x, g.height, rest_center.z);
            let mut length = (r - (mount - q).dot(g.normal_ws)) / dn;
            let mut normal = g.normal_ws;
            let mut point = None;
            // Rim probes at ±0.7 r along the wheel's horizontal heading catch curbs and bumps
            // that rise under the front or back of the tyre before its lowest point.
            let heading = Quat::from_axis_angle(up, steer[i]).rotate(fwd);
            let horiz = Vec3::new(heading.x, 0.0, heading.z).normalize_or_zero();
            if down.y < -0.2 {
                let a = 0.7 * r;
                let rise = libm::sqrt(r * r - a * a);
                for sign in [1.0, -1.0] {
                    let p = rest_center + horiz * (sign * a);
                    if let Some(gp) = ground.sample(p.x, p.z) {
                        let lp = (gp.height + rise - mount.y) / down.y;
                        if lp < length {
                            length = lp;
                            let ground_pt = Vec3::new(p.x, gp.height, p.z);
                            let center = mount + down * lp;
                            normal = (center - ground_pt).normalize_or_zero();
                            point = Some(ground_pt);
                        }
                    }
                }
            }
            // Sweep: at speed a wheel moves more than its footprint in one step, so a curb
            // between two steps' queries would pass unseen. Sample the ground every half radius
            // along the path the wheel came along this step; a rise above the chord between the
            // path's two ends (so a steady slope adds nothing) counts as under the wheel now,
            // pushing along that sample's normal.
            let v = b.velocity_at(rest_center);
            let travel = libm::sqrt(v.x * v.x + v.z * v.z) * dt;
            let spacing = 0.5 * r;
            if travel > spacing {
                let back = Vec3::new(-v.x, 0.0, -v.z).normalize_or_zero();
                let start = rest_center + back * travel;
                if let Some(g0) = ground.sample(start.x, start.z) {
                    let base = (r - (mount - q).dot(g.normal_ws)) / dn;
                    let samples = libm::floor(travel / spacing).min(MAX_SWEEP_SAMPLES);
                    let mut k = 1.0;
                    while k <= samples {
                        let d = k * spacing;
                        let p = rest_center + back * d;
                        if let Some(gp) = ground.sample(p.x, p.z) {
                            let chord = g.height + (g0.height - g.height) * (d / travel);
                            let excess = gp.height - chord;
                            let lp = base - excess * g.normal_ws.y / -dn;
                            if excess > 0.0 && lp < length && gp.normal_ws.y > 0.2 {
                                length = lp;
                                normal = gp.normal_ws;
                                point = None;
                            }
                        }
                        k += 1.0;
                    }
                }
            }
            if length > reach {
                continue;
            }
            let center = mount + down * length;
            *slot = Some(WheelContact {
                point_ws: point.unwrap_or(center - normal * r),
                normal_ws: normal,
                center_ws: center,
                length,
                friction: g.surface.friction * s.tyre_grip,
                surface: g.surface.kind,
            });
        }
        out
    }

    // ---- stage 4: rows ----

    fn wheel_rows(
        &self,
        contacts: &[Option<WheelContact>; 4],
        c: &Controls,
        steer: &[f64; 4],
        v0: Vec3,
        dt: f64,
    ) -> [Option<WheelRows>; 4] {
        let s = &self.settings;
        let b = &self.state.body;
        let inv_i = b.inv_inertia_ws();
        let (_, up, fwd) = b.axes_ws();
        let speed = v0.length();
        let v_fwd = v0.dot(fwd);
        let engine = engine_force(s, c, v_fwd);
        let brake_per_wheel = c.brake * s.brake_force * 0.25 * dt;
        let handbrake = if c.handbrake {
            0.5 * s.handbrake_force * dt
        } else {
            0.0
        };
        let wall = self.wall_fraction(speed, dt);
        let paper = self.model == Model::Paper;
        let mut out = [None; 4];
        for i in 0..4 {
            let Some(k) = contacts[i] else { continue };
            let n = k.normal_ws;
            let heading = Quat::from_axis_angle(up, steer[i]).rotate(fwd);
            let f = heading.reject(n).normalize_or_zero();
            let t = n.cross(f);
            // Paper mode: the wall acts at the wheel centre with K_w there (eq. 5).
            let wall_point = if paper { k.center_ws } else { k.point_ws };
            let spring = Spring::new(
                s.suspension_stiffness,
                s.suspension_damping,
                k.length - s.suspension_rest_length,
                s.suspension_stiffness * s.suspension_rest_length
                    + s.suspension_damping * DAMPER_BLOWOFF,
                dt,
            );
            out[i] = Some(WheelRows {
                normal: Row::new(b, &inv_i, k.point_ws, n),
                long: Row::new(b, &inv_i, k.point_ws, f),
                lat: Row::new(b, &inv_i, wall_point, t),
                spring,
                separation: k.length - s.suspension_rest_length,
                friction: k.friction,
                drive: if self.derived.driven[i] {
                    engine / self.derived.n_driven * dt
                } else {
                    0.0
                },
                brake: brake_per_wheel + if i >= 2 { handbrake } else { 0.0 },
                wall,
                acc: [0.0; 3],
            });
        }
        out
    }

    /// The fraction of lateral velocity the wall removes this step, from eq. 8 and the
    /// default-mode additions.
    fn wall_fraction(&self, speed: f64, dt: f64) -> f64 {
        let s = &self.settings;
        let mu = self.drift_parameter_at(speed);
        if self.model != Model::Paper && s.step_invariant {
            wall::step_invariant_fraction(mu, dt, s.dt_ref)
        } else {
            mu
        }
    }

    /// The drift parameter at car speed `speed` (m/s): eq. 8 in paper mode; with `mu_min` and
    /// the rest hold otherwise.
    fn drift_parameter_at(&self, speed: f64) -> f64 {
        let s = &self.settings;
        if self.model == Model::Paper {
            return wall::drift_parameter(s.mu_max, s.v_theta, 0.0, speed);
        }
        let mut mu = wall::drift_parameter(s.mu_max, s.v_theta, s.mu_min, speed);
        if s.rest_hold && speed < s.rest_speed {
            mu += (1.0 - mu) * (1.0 - speed / s.rest_speed);
        }
        mu
    }

    /// The drift parameter μ (dimensionless, [0, 1]) that the next step's imaginary walls use
    /// at the car's present speed: eq. 8 in paper mode; in default mode with `mu_min` and the
    /// rest hold (before the step-size-invariant conversion). For the models without a wall
    /// (kinematic, pacejka), the value eq. 8 would give in default mode.
    pub fn drift_parameter(&self) -> f64 {
        self.drift_parameter_at(self.state.body.velocity_ws.length())
    }

    /// Chassis box corners touching the ground, or close enough to touch it within this step
    /// (speculative: closer than [`SPECULATIVE`] plus the corner's approach speed × dt).
    fn corner_rows<G: Ground + ?Sized>(&self, ground: &G, dt: f64) -> [Option<CornerRows>; 8] {
        let b = &self.state.body;
        let inv_i = b.inv_inertia_ws();
        let mut out = [None; 8];
        for (slot, c) in out.iter_mut().zip(&self.derived.corners_vs) {
            let p = b.point_ws(*c);
            let Some(g) = ground.sample(p.x, p.z) else {
                continue;
            };
            let mut n = g.normal_ws;
            let mut sep = (p.y - g.height) * n.y;
            let mut surface = g.surface;
            let vp = b.velocity_at(p);
            // Look ahead: where the corner will be at the end of the step, the terrain may rise
            // above the plane under it now (a crest). The plane there, extrapolated back to the
            // corner, gives the tighter separation.
            let ahead = p + vp * dt;
            if (ahead - p).length_squared() > LOOKAHEAD * LOOKAHEAD {
                if let Some(ga) = ground.sample(ahead.x, ahead.z) {
                    let qa = Vec3::new(ahead.x, ga.height, ahead.z);
                    let sep_a = (p - qa).dot(ga.normal_ws);
                    if sep_a < sep {
                        (n, sep, surface) = (ga.normal_ws, sep_a, ga.surface);
                    }
                }
            }
            let approach = -vp.dot(n);
            if sep > SPECULATIVE + approach.max(0.0) * dt {
                continue;
            }
            let t1 = if libm::fabs(n.x) < 0.9 {
                Vec3::X
            } else {
                Vec3::Z
            }
            .reject(n)
            .normalize_or_zero();
            let t2 = n.cross(t1);
            *slot = Some(CornerRows {
                normal: Row::new(b, &inv_i, p, n),
                t1: Row::new(b, &inv_i, p, t1),
                t2: Row::new(b, &inv_i, p, t2),
                separation: sep,
                friction: surface.friction * CHASSIS_FRICTION,
                acc: [0.0; 3],
            });
        }
        out
    }

    // ---- stage 5: solve ----

    /// The ground rows of one wheel: suspension spring or rigid non-penetration.
    fn solve_normal(&mut self, w: &mut WheelRows, soft: &Softness, dt: f64) {
        let body = &mut self.state.body;
        w.acc[0] = match self.settings.contact {
            Contact::Suspension => w.spring.solve(&w.normal, body, w.acc[0]),
            Contact::Rigid => solve_contact(&w.normal, body, w.separation, soft, dt, w.acc[0]),
        };
    }

    fn solve_corners(&mut self, corners: &mut [Option<CornerRows>; 8], soft: &Softness, dt: f64) {
        let body = &mut self.state.body;
        for k in corners.iter_mut().flatten() {
            k.acc[0] = solve_contact(&k.normal, body, k.separation, soft, dt, k.acc[0]);
            // Coulomb friction, clamped to the disk |λ_t| ≤ μ λ_n.
            let limit = k.friction * k.acc[0];
            let d1 = -k.t1.mass * k.t1.velocity(body);
            let d2 = -k.t2.mass * k.t2.velocity(body);
            let (mut a1, mut a2) = (k.acc[1] + d1, k.acc[2] + d2);
            let m = libm::sqrt(a1 * a1 + a2 * a2);
            if m > limit {
                let sc = if m > 0.0 { limit / m } else { 0.0 };
                a1 *= sc;
                a2 *= sc;
            }
            k.t1.apply(body, a1 - k.acc[1]);
            k.t2.apply(body, a2 - k.acc[2]);
            k.acc[1] = a1;
            k.acc[2] = a2;
        }
    }

    /// Default and Pacejka: warm start, then sequential impulses with accumulated clamping.
    fn solve_iterated(
        &mut self,
        wheels: &mut [Option<WheelRows>; 4],
        corners: &mut [Option<CornerRows>; 8],
        dt: f64,
    ) {
        let soft = contact_softness(dt);
        let s = self.settings.clone();
        if s.warm_start {
            for (w, st) in wheels.iter_mut().zip(&self.state.wheels) {
                let Some(w) = w else { continue };
                let body = &mut self.state.body;
                w.acc = st.impulse;
                w.normal.apply(body, w.acc[0]);
                w.long.apply(body, w.acc[1]);
                w.lat.apply(body, w.acc[2]);
            }
        }
        let pacejka = self.model == Model::Pacejka;
        for _ in 0..s.solver_iterations {
            self.solve_corners(corners, &soft, dt);
            for w in wheels.iter_mut().flatten() {
                self.solve_normal(w, &soft, dt);
                let body = &mut self.state.body;
                let limit = if s.friction_limit {
                    w.friction * w.acc[0]
                } else {
                    f64::INFINITY
                };
                // Longitudinal: the engine's impulse, plus brake and rolling resistance as a
                // bounded constraint toward zero rolling-direction speed (never reverses).
                let bound = w.brake + s.rolling_resistance * w.acc[0];
                let target = w.acc[1] - w.long.mass * w.long.velocity(body);
                let long = clamp(
                    clamp(target, w.drive - bound, w.drive + bound),
                    -limit,
                    limit,
                );
                w.long.apply(body, long - w.acc[1]);
                w.acc[1] = long;
                // Lateral: the soft imaginary wall, or the Magic Formula tyre.
                let v_lat = w.lat.velocity(body);
                let mut lat = if pacejka {
                    let v_free = v_lat - w.acc[2] * w.lat.inv_mass;
                    let v_long = libm::fabs(w.long.velocity(body)).max(1.0);
                    let alpha = libm::atan(v_free / v_long);
                    let load = w.acc[0] / dt;
                    let fy = wall::magic_formula(
                        alpha,
                        load,
                        s.pacejka_c,
                        s.pacejka_mu * w.friction,
                        s.pacejka_e,
                        s.pacejka_k,
                    );
                    // Opposes the slip and never overshoots it within one step.
                    let cap = w.lat.mass * libm::fabs(v_free);
                    -clamp(fy * dt, -cap, cap)
                } else {
                    w.acc[2] - w.wall * w.lat.mass * v_lat - (1.0 - w.wall) * w.acc[2]
                };
                let room = limit * limit - long * long;
                let lat_limit = if room > 0.0 { libm::sqrt(room) } else { 0.0 };
                lat = clamp(lat, -lat_limit, lat_limit);
                w.lat.apply(body, lat - w.acc[2]);
                w.acc[2] = lat;
            }
        }
        for (w, st) in wheels.iter().zip(self.state.wheels.iter_mut()) {
            st.impulse = w.map_or([0.0; 3], |w| w.acc);
        }
    }

    /// Paper mode: ground rows iterated, then each wheel's longitudinal and wall impulse
    /// (eq. 5–8, nothing added: no friction limit, per-step μ, wall at the wheel centre), one
    /// pass, each computed from the body's current velocity.
    ///
    /// Computing all four from one velocity snapshot and applying them together was tried and
    /// dropped: at μ = 1 the two walls of an axle are nearly the same constraint, that update
    /// has an eigenvalue near −1, and a car parked on a 15° slope gained energy and climbed.
    /// Applied one after another, each impulse changes the kinetic energy by
    /// `−μ(1 − μ/2)(v·n̂)²/(n̂·K n̂) ≤ 0`. One pass depends on its order (left before right
    /// turned a mirrored 80 m run 0.6 m apart), so the pass runs left-first and right-first from
    /// the same velocity and the two results are averaged: mirror-symmetric, and since kinetic
    /// energy is convex the average never has more energy than the passes.
    fn solve_paper(
        &mut self,
        wheels: &mut [Option<WheelRows>; 4],
        corners: &mut [Option<CornerRows>; 8],
        dt: f64,
    ) {
        let soft = contact_softness(dt);
        // The ground rows are not part of eq. 5–8: warm-start them like the default solve, so
        // four rigid wheels (a statically indeterminate support) keep a steady load split
        // instead of jumping between diagonal pairs.
        if self.settings.warm_start {
            for (w, st) in wheels.iter_mut().zip(&self.state.wheels) {
                let Some(w) = w else { continue };
                w.acc[0] = st.impulse[0];
                w.normal.apply(&mut self.state.body, w.acc[0]);
            }
        }
        for _ in 0..self.settings.solver_iterations {
            self.solve_corners(corners, &soft, dt);
            for w in wheels.iter_mut().flatten() {
                self.solve_normal(w, &soft, dt);
            }
        }
        let rr = self.settings.rolling_resistance;
        let start = self.state.body;
        let pass = |order: [usize; 4], wheels: &[Option<WheelRows>; 4]| {
            let mut body = start;
            let mut imp = [[0.0; 2]; 4];
            // Longitudinal first (engine along the heading, brake and rolling friction that
            // never reverse), so that the walls of a symmetric car see symmetric velocities.
            for &i in &order {
                let Some(w) = &wheels[i] else { continue };
                let bound = w.brake + rr * w.acc[0];
                let stop = -w.long.mass * w.long.velocity(&body);
                imp[i][0] = w.drive + clamp(stop, -bound, bound);
                w.long.apply(&mut body, imp[i][0]);
            }
            for &i in &order {
                let Some(w) = &wheels[i] else { continue };
                imp[i][1] = wall::paper_impulse(w.wall, w.lat.velocity(&body), w.lat.inv_mass);
                w.lat.apply(&mut body, imp[i][1]);
            }
            imp
        };
        let a = pass([0, 1, 2, 3], wheels);
        let b = pass([1, 0, 3, 2], wheels);
        let body = &mut self.state.body;
        for (i, w) in wheels.iter_mut().enumerate() {
            let Some(w) = w else { continue };
            w.acc[1] = 0.5 * (a[i][0] + b[i][0]);
            w.acc[2] = 0.5 * (a[i][1] + b[i][1]);
            w.long.apply(body, w.acc[1]);
            w.lat.apply(body, w.acc[2]);
        }
        // The unbounded walls can spin a rolling car into the ground after the contacts were
        // solved: solve the chassis contacts once more so the step ends non-penetrating.
        for _ in 0..self.settings.solver_iterations {
            self.solve_corners(corners, &soft, dt);
        }
        for (w, st) in wheels.iter().zip(self.state.wheels.iter_mut()) {
            st.impulse = [w.map_or(0.0, |w| w.acc[0]), 0.0, 0.0];
        }
    }

    // ---- stage 7: telemetry ----

    /// Each contact point's (longitudinal, lateral) velocity after the solve, before the body
    /// moves (measured after the move, the point would be displaced by v·dt and read an extra
    /// a_y·dt of lateral speed).
    fn contact_velocities(
        &self,
        contacts: &[Option<WheelContact>; 4],
        wheels: &[Option<WheelRows>; 4],
    ) -> [(f64, f64); 4] {
        let b = &self.state.body;
        let mut out = [(0.0, 0.0); 4];
        for i in 0..4 {
            if let (Some(k), Some(w)) = (contacts[i], wheels[i]) {
                let v = b.velocity_at(k.point_ws);
                out[i] = (v.dot(w.long.n), v.dot(w.lat.n));
            }
        }
        out
    }

    fn write_telemetry(
        &mut self,
        contacts: &[Option<WheelContact>; 4],
        wheels: &[Option<WheelRows>; 4],
        slip: &[(f64, f64); 4],
        steer: &[f64; 4],
        dt: f64,
    ) {
        let s = &self.settings;
        let b = &self.state.body;
        let (_, up, fwd) = b.axes_ws();
        for i in 0..4 {
            let st = &mut self.state.wheels[i];
            let mount = b.point_ws(self.derived.mounts_vs[i]);
            let t = &mut self.telemetry[i];
            *t = WheelTelemetry {
                steer: steer[i],
                ..Default::default()
            };
            let length = contacts[i].map_or(s.suspension_rest_length, |k| {
                clamp(k.length, 0.0, s.suspension_rest_length)
            });
            st.suspension_length = length;
            t.suspension_length = length;
            t.center_ws = mount - up * length;
            let heading = Quat::from_axis_angle(up, steer[i]).rotate(fwd);
            st.spin = (st.spin + b.velocity_at(t.center_ws).dot(heading) / s.wheel_radius * dt)
                .rem_euclid(core::f64::consts::TAU);
            let (Some(k), Some(w)) = (contacts[i], wheels[i]) else {
                continue;
            };
            let (v_long, v_lat) = slip[i];
            let limit = w.friction * w.acc[0];
            let grip = if limit > 0.0 {
                libm::sqrt(w.acc[1] * w.acc[1] + w.acc[2] * w.acc[2]) / limit
            } else {
                0.0
            };
            // A sprung (massless) wheel touches while the ground pushes on it: at zero load
            // its tyre would hop. A rigid wheel touches when it is within 5 mm of the ground,
            // loaded or not: four rigid wheels are a statically indeterminate support, and one
            // can touch and carry nothing while the others hold the car.
            t.in_contact = match s.contact {
                Contact::Suspension => w.acc[0] > 0.0,
                Contact::Rigid => k.length - s.suspension_rest_length <= RIGID_TOUCH,
            };
            t.contact_point_ws = k.point_ws;
            t.normal_ws = k.normal_ws;
            t.normal_impulse = w.acc[0];
            t.load = w.acc[0] / dt;
            t.longitudinal_impulse = w.acc[1];
            t.lateral_impulse = w.acc[2];
            t.slip_angle = libm::atan2(v_lat, libm::fabs(v_long));
            t.grip_use = grip;
            t.sliding = t.in_contact && (grip >= 0.99 || libm::fabs(v_lat) > s.skid_speed);
            t.surface = Some(k.surface);
        }
    }

    // ---- shared with the kinematic models ----

    pub(crate) fn parts_mut(
        &mut self,
    ) -> (
        &VehicleSettings,
        &mut VehicleState,
        &mut [WheelTelemetry; 4],
    ) {
        (&self.settings, &mut self.state, &mut self.telemetry)
    }

    pub(crate) fn ride(&self) -> (f64, f64, [Vec3; 4]) {
        (
            self.derived.ride_height,
            self.derived.ride_pitch,
            self.derived.mounts_vs,
        )
    }
}

/// Total engine force (N, + forward) for the controls at forward speed `v_fwd` (m/s): throttle
/// times the force limit, the power limit `P/|v|`, fading to zero over the last 1 m/s below top
/// speed; in reverse, backward up to `reverse_top_speed`.
pub fn engine_force(s: &VehicleSettings, c: &Controls, v_fwd: f64) -> f64 {
    if c.throttle <= 0.0 {
        return 0.0;
    }
    if c.reverse {
        let fade = clamp(s.reverse_top_speed + v_fwd, 0.0, 1.0);
        return -c.throttle * s.reverse_force * fade;
    }
    let mut f = s.engine_force;
    if s.engine_power > 0.0 {
        f = f.min(s.engine_power / libm::fabs(v_fwd).max(1.0));
    }
    c.throttle * f * clamp(s.top_speed - v_fwd, 0.0, 1.0)
}

/// Yaw, pitch, roll (rad) of an orientation: yaw about +Y (0 facing +Z, + turning left),
/// pitch = asin of the forward axis' Y (+ nose up), roll = atan2(left.y, up.y) (+ right side down).
pub fn euler_angles(q: Quat) -> (f64, f64, f64) {
    let (left, up, fwd) = (q.rotate(Vec3::X), q.rotate(Vec3::Y), q.rotate(Vec3::Z));
    (
        libm::atan2(fwd.x, fwd.z),
        libm::asin(clamp(fwd.y, -1.0, 1.0)),
        libm::atan2(left.y, up.y),
    )
}

impl Vehicle {
    /// World inverse inertia (convenience for callers applying their own impulses).
    pub fn inv_inertia_ws(&self) -> Mat3 {
        self.state.body.inv_inertia_ws()
    }

    /// Apply an external impulse `j_ws` (N·s) at world point `p_ws` (collisions, barriers).
    pub fn apply_impulse(&mut self, j_ws: Vec3, p_ws: Vec3) {
        let inv = self.state.body.inv_inertia_ws();
        self.state.body.apply_impulse(j_ws, p_ws, &inv);
    }

    /// Chassis corners in world space (m), for drawing and collisions.
    pub fn chassis_corners_ws(&self) -> [Vec3; 8] {
        self.derived.corners_vs.map(|c| self.state.body.point_ws(c))
    }
}

/// Softness of the chassis-corner and rigid-wheel contacts: a stiff spring (at most 60 Hz,
/// at most half the step rate), critically damped. One body against static ground needs none
/// of the heavy damping that stacking does, and a stiffer contact lets a bottoming car dig in
/// less.
fn contact_softness(dt: f64) -> Softness {
    Softness::new((0.5 / dt).min(60.0), 1.0, dt)
}
