//! The vehicle: settings + state + [`Vehicle::step`], which reads as its list of stages.
//!
//! ```text
//! step:  1 steering (rate limit, Ackermann)                    steering.rs
//!        1b drivetrain control (gear, clutch, throttle,
//!           brakes, assists)                                    drivetrain.rs
//!        then, in substeps of at most 0.5 m travel:
//!        2 external forces (gravity, drag, downforce)
//!        3 contact queries (wheels, chassis corners)            contact.rs
//!        4 rows (normal, longitudinal, lateral per wheel; anti-roll
//!                bars; the longitudinal block of tyres, brakes,
//!                clutch and differentials; chassis corners)      rows.rs
//!        5 solve (default, pacejka: warm start + iterated sequential
//!                 impulses, the longitudinal block exact each
//!                 iteration; paper: eq. 5–8 once per wheel)     solve.rs, wall.rs
//!        6 integrate (semi-implicit Euler; wheel and engine spin)
//!        7 telemetry (summed over substeps)                     state.rs
//! ```
//! Each stage is a function over explicit inputs (settings, derived numbers, body, contacts,
//! rows). The kinematic baselines replace the substeps with [`crate::kinematic`].

mod checked;
mod contact;
pub(crate) mod drivetrain;
pub(crate) use rows::is_bound_number;
mod rows;
mod solve;
mod state;
mod steering;
use steering::Steer;

pub use checked::{GroundError, StateError, MAX_GRAVITY, MAX_STATE_POSITION, MAX_STATE_SPEED};
pub use drivetrain::RPM;
pub use state::{
    hash_bytes, DrivetrainState, Impulse, VehicleState, VehicleTelemetry, WheelState,
    WheelTelemetry, HASH_SEED,
};

use crate::body::RigidBody;
use crate::ground::{surface_below, BodyId, Ground};
use crate::math::{clamp, Mat3, Quat, Vec3};
use crate::settings::{Contact, ControlError, Controls, Model, SettingsError, VehicleSettings};
use crate::solver::BLOCK_ROWS;
use crate::wall;

/// Largest distance (m) a chassis point may travel in one substep; longer steps are split.
const MAX_TRAVEL: f64 = 0.5;
/// At most this many substeps in one step.
const MAX_SUBSTEPS: u32 = 64;
/// Largest step [`Vehicle::step`] takes (s).
pub const MAX_DT: f64 = 0.1;

/// Why a step was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// `dt` not finite or outside (0, 0.1] s.
    Dt(f64),
    /// A control that is NaN or infinite.
    Control(ControlError),
    /// [`Vehicle::step_wheels`] with a kinematic model, which moves the body itself.
    Kinematic(Model),
    /// The ground's gravity, or one of its answers to the step's casts, that the car cannot
    /// use; the car is left as it was before the step.
    Ground(GroundError),
}

impl core::fmt::Display for StepError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StepError::Dt(v) => write!(f, "`dt` = {v}: must be finite and in (0, 0.1] (s)"),
            StepError::Control(c) => {
                write!(f, "control `{}` = {}: must be finite", c.field, c.value)
            }
            StepError::Kinematic(m) => write!(
                f,
                "model \"{}\" is kinematic (it moves the body itself): an engine's body needs an impulse model",
                m.name()
            ),
            StepError::Ground(e) => write!(f, "{e}"),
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
    /// A placement number beyond what a car's state may hold ([`Placement`]'s ranges): field,
    /// value, and the largest magnitude it may have (m/s for `speed`, m for the others).
    OutOfRange(&'static str, f64, f64),
    /// The placed car's state is beyond what a state may hold (as [`Vehicle::restore`] checks)
    /// although each placement number is in range: a position whose length passes 1e15 m, or
    /// a ground that puts the car that high.
    State(StateError),
    /// The ground's gravity, or one of its answers, that the car cannot use; the car is left
    /// as it was.
    Ground(GroundError),
}

impl core::fmt::Display for PlaceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PlaceError::NoGround { x, z } => write!(f, "no ground under x = {x}, z = {z}"),
            PlaceError::NotFinite(field, v) => write!(f, "`{field}` = {v}: must be finite"),
            PlaceError::OutOfRange(field, v, limit) if *field == "speed" => write!(
                f,
                "`speed` = {v} m/s: must be within ±{limit:e} m/s (at most {MAX_STATE_SPEED:e} \
                 m/s, with the wheels rolling at speed / radius at most {MAX_STATE_SPEED:e} rad/s)"
            ),
            PlaceError::OutOfRange(field, v, limit) => {
                write!(f, "`{field}` = {v} m: must be within ±{limit:e} m")
            }
            PlaceError::State(e) => write!(f, "the placed car: {e}"),
            PlaceError::Ground(e) => write!(f, "{e}"),
        }
    }
}
impl std::error::Error for PlaceError {}

/// How far above a placement's `y` (m) the search for the surface starts: the car goes on the
/// highest surface at or below `y + PLACE_ABOVE`.
pub const PLACE_ABOVE: f64 = 2.0;

/// Where and how [`Vehicle::place`] puts a car down.
///
/// ```
/// use wallwheel::Placement;
/// let p = Placement::at(3.0, -2.0).facing(core::f64::consts::FRAC_PI_2).moving(10.0);
/// assert_eq!((p.x, p.z, p.speed, p.y), (3.0, -2.0, 10.0, None));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Placement {
    /// World X (m) of the centre of mass, |x| ≤ [`MAX_STATE_POSITION`].
    pub x: f64,
    /// World Z (m) of the centre of mass, |z| ≤ [`MAX_STATE_POSITION`].
    pub z: f64,
    /// Heading (rad about +Y): 0 faces +Z, π/2 faces +X.
    pub heading: f64,
    /// Speed (m/s) forward along the ground, + forward: at most [`MAX_STATE_SPEED`] m/s, and
    /// no more than turns the wheels (rolling, `speed / wheel_radius`) at [`MAX_STATE_SPEED`]
    /// rad/s.
    pub speed: f64,
    /// World Y (m) to look down from, |y| ≤ [`MAX_STATE_POSITION`]: the car goes on the highest
    /// surface at or below `y + PLACE_ABOVE` under (x, z) (on a bridge or under it). `None`:
    /// the highest surface of all ([`Ground::sample`]).
    pub y: Option<f64>,
}

impl Placement {
    /// At rest at `(x, z)` (m), facing +Z, on the highest surface there.
    pub fn at(x: f64, z: f64) -> Placement {
        Placement {
            x,
            z,
            ..Default::default()
        }
    }
    /// The same placement facing `heading` (rad about +Y, 0 = +Z, π/2 = +X).
    pub fn facing(self, heading: f64) -> Placement {
        Placement { heading, ..self }
    }
    /// The same placement moving forward at `speed` (m/s).
    pub fn moving(self, speed: f64) -> Placement {
        Placement { speed, ..self }
    }
    /// The same placement on the highest surface at or below `y + PLACE_ABOVE` (m).
    pub fn below(self, y: f64) -> Placement {
        Placement { y: Some(y), ..self }
    }
}

/// Numbers derived once from the settings.
#[derive(Clone, Debug)]
struct Derived {
    mounts_vs: [Vec3; 4],
    corners_vs: [Vec3; 8],
    /// Centre of the chassis box (vehicle space, m): where the corners' rays start.
    centre_vs: Vec3,
    /// Half the chassis box's size along the car's x, y, z (m).
    half_vs: Vec3,
    /// Largest distance of a chassis corner from the centre of mass (m).
    reach: f64,
    /// The engine's peak torque at the gearbox, × `driveline_efficiency` (N·m).
    peak_torque: f64,
}

impl Derived {
    fn new(s: &VehicleSettings) -> Derived {
        let mounts_vs = [0, 1, 2, 3].map(|i| s.mount_vs(i));
        let half = Vec3::from_array(s.body.chassis_size) * 0.5;
        let o = Vec3::from_array(s.body.chassis_offset);
        let corners_vs: [Vec3; 8] = core::array::from_fn(|k| contact::corner_vs(k, o, half));
        Derived {
            mounts_vs,
            corners_vs,
            centre_vs: o,
            half_vs: half,
            reach: corners_vs.iter().map(|c| c.length()).fold(0.0, f64::max),
            peak_torque: s
                .drivetrain
                .torque_curve
                .iter()
                .map(|p| p[1])
                .fold(0.0, f64::max)
                * s.drivetrain.driveline_efficiency,
        }
    }
}

/// The static ride on flat ground under gravity `g` (m/s²): the centre of mass's height above
/// the ground (m) and the pitch (rad, + nose down), from the static axle loads by the lever
/// rule and each axle's spring compression.
pub(crate) fn static_ride(s: &VehicleSettings, g: f64) -> (f64, f64) {
    let sp = &s.suspension;
    let l = s.wheelbase();
    let w = s.body.mass * g;
    let (load_f, load_r) = (
        0.5 * w * s.body.cg_to_rear / l,
        0.5 * w * s.body.cg_to_front / l,
    );
    // A spring too soft to carry its share bottoms out: at most the whole rest length (found
    // by the `step` fuzzer: k = 7e-312 N/m put the car at −∞).
    let comp = |load: f64| match sp.contact {
        Contact::Suspension => (load / sp.suspension_stiffness).min(sp.suspension_rest_length),
        Contact::Rigid => 0.0,
    };
    let h =
        |load: f64| sp.suspension_rest_length - comp(load) + s.body.wheel_radius - sp.mount_height;
    let (h_f, h_r) = (h(load_f), h(load_r));
    (
        h_f + (h_r - h_f) * s.body.cg_to_front / l,
        libm::atan((h_r - h_f) / l),
    )
}

/// A car: settings, model, state and last step's telemetry.
#[derive(Clone, Debug)]
pub struct Vehicle {
    settings: VehicleSettings,
    model: Model,
    state: VehicleState,
    telemetry: [WheelTelemetry; 4],
    car: VehicleTelemetry,
    ground_impulses: [Option<GroundImpulse>; 4],
    derived: Derived,
}

/// What a step changes: state, wheel telemetry, car telemetry, ground impulses.
type Saved = (
    VehicleState,
    [WheelTelemetry; 4],
    VehicleTelemetry,
    [Option<GroundImpulse>; 4],
);

/// Which body a pass steps: the car's own, or an engine's (wheels only, not moved).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Pass {
    Owned,
    Engine,
}

/// What one wheel's ground contact did to the car in the last step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundImpulse {
    /// The contact point (world, m), of the last substep.
    pub point_ws: Vec3,
    /// The impulse on the car there (world, N·s): normal, longitudinal and lateral together.
    /// The ground's body receives `−impulse_ws` at `point_ws`.
    pub impulse_ws: Vec3,
    /// The engine body the wheel stood on; `None` on static ground.
    pub body: Option<BodyId>,
}

impl Vehicle {
    /// A car at rest at the origin; call [`Vehicle::place`] to put it on the ground.
    pub fn new(settings: VehicleSettings, model: Model) -> Result<Vehicle, SettingsError> {
        settings.validate()?;
        let body = RigidBody::new(settings.body.mass, settings.inertia_vs());
        let derived = Derived::new(&settings);
        let wheel = WheelState {
            suspension_length: settings.suspension.suspension_rest_length,
            ..Default::default()
        };
        let drivetrain = starting_drivetrain(&settings, 0.0);
        Ok(Vehicle {
            state: VehicleState {
                body,
                steer: 0.0,
                time: 0.0,
                wheels: [wheel; 4],
                drivetrain,
                block_bounds: [0.0; BLOCK_ROWS],
            },
            settings,
            model,
            telemetry: [WheelTelemetry::default(); 4],
            car: VehicleTelemetry::default(),
            ground_impulses: [None; 4],
            derived,
        })
    }

    pub fn settings(&self) -> &VehicleSettings {
        &self.settings
    }

    /// Replace the settings (validated); the state is kept.
    pub fn set_settings(&mut self, settings: VehicleSettings) -> Result<(), SettingsError> {
        settings.validate()?;
        self.state.body.mass = settings.body.mass;
        self.state.body.inertia_vs = settings.inertia_vs();
        self.derived = Derived::new(&settings);
        self.settings = settings;
        Ok(())
    }

    pub fn model(&self) -> Model {
        self.model
    }

    /// Switch the wheel model; the state is kept, warm-start impulses and the block's bounds
    /// are dropped.
    pub fn set_model(&mut self, model: Model) {
        self.model = model;
        for w in &mut self.state.wheels {
            w.impulse = Impulse::default();
        }
        self.state.block_bounds = [0.0; BLOCK_ROWS];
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
    /// Last step's telemetry of the whole car: engine speed, gear, clutch, assists.
    pub fn vehicle_telemetry(&self) -> &VehicleTelemetry {
        &self.car
    }

    /// A copy of the whole dynamic state.
    pub fn snapshot(&self) -> VehicleState {
        self.state
    }
    /// Continue from a snapshot: the run goes on bit-identically to the one it was taken from.
    /// A state the car cannot hold is a named error and the car keeps its own: a number NaN,
    /// infinite or beyond [`MAX_STATE_SPEED`] / [`MAX_STATE_POSITION`], an orientation that is not
    /// a unit quaternion, a mass or inertia the settings' rules refuse for this car's chassis box,
    /// a suspension longer than its rest length, a gear the gearbox does not have.
    pub fn restore(&mut self, state: &VehicleState) -> Result<(), StateError> {
        checked::check_state(&self.settings, state)?;
        self.state = *state;
        Ok(())
    }

    /// Put the car at rest on the ground under `(p.x, p.z)` (the highest surface there, or
    /// with `p.y` the highest at or below `p.y +` [`PLACE_ABOVE`]) facing `p.heading`, aligned
    /// with the ground under its wheels, its suspension at static equilibrium, moving forward
    /// at `p.speed` along the ground. A placement number that is not finite or beyond
    /// [`Placement`]'s ranges, a placed state beyond a state's limits, no ground under the
    /// point or a ground whose answers the car cannot use is a named error, and the car is
    /// left as it was.
    pub fn place<G: Ground + ?Sized>(
        &mut self,
        ground: &G,
        p: Placement,
    ) -> Result<(), PlaceError> {
        checked::gravity(ground).map_err(PlaceError::Ground)?;
        let saved = self.saved();
        let checked = checked::Checked::new(ground);
        let placed = self.place_on(&checked, p);
        if let Some(e) = checked.error() {
            self.put_back(saved);
            return Err(PlaceError::Ground(e));
        }
        // The placed state must be one the car may hold, as `restore` checks: numbers that
        // each pass the placement's checks may still end beyond a state's limits (a position's
        // length, the ground's height under it).
        let placed = placed.and_then(|()| {
            checked::check_state(&self.settings, &self.state).map_err(PlaceError::State)
        });
        if placed.is_err() {
            self.put_back(saved);
        }
        placed
    }

    fn place_on<G: Ground + ?Sized>(&mut self, ground: &G, p: Placement) -> Result<(), PlaceError> {
        let Placement {
            x,
            z,
            heading,
            speed,
            y,
        } = p;
        for (name, v) in [
            ("x", x),
            ("z", z),
            ("heading", heading),
            ("speed", speed),
            ("y", y.unwrap_or(0.0)),
        ] {
            if !v.is_finite() {
                return Err(PlaceError::NotFinite(name, v));
            }
        }
        // The state the car is put in must be one that it may hold (as `restore` checks): its
        // position, its speed, and its wheels' spin rolling at that speed.
        for (name, v) in [("x", x), ("z", z), ("y", y.unwrap_or(0.0))] {
            if libm::fabs(v) > MAX_STATE_POSITION {
                return Err(PlaceError::OutOfRange(name, v, MAX_STATE_POSITION));
            }
        }
        let r = self.settings.body.wheel_radius;
        if libm::fabs(speed) > MAX_STATE_SPEED || libm::fabs(speed / r) > MAX_STATE_SPEED {
            return Err(PlaceError::OutOfRange(
                "speed",
                speed,
                MAX_STATE_SPEED * r.min(1.0),
            ));
        }
        // The ground under a point: the highest surface (no `y`), or the highest at or below
        // the search height (on a bridge, or under it).
        let below = |px: f64, pz: f64, top: f64| -> Option<(f64, Vec3)> {
            match y {
                None => ground.sample(px, pz).map(|g| (g.height, g.normal_ws)),
                Some(_) => surface_below(ground, px, top, pz).map(|h| {
                    let n = if h.normal_ws.y < 0.0 {
                        -h.normal_ws
                    } else {
                        h.normal_ws
                    };
                    (h.point_ws.y, n)
                }),
            }
        };
        let (height, g_normal) =
            below(x, z, y.unwrap_or(0.0) + PLACE_ABOVE).ok_or(PlaceError::NoGround { x, z })?;
        // Wheels and corners look for their ground from this high.
        let top = height + PLACE_ABOVE;
        let d = &self.derived;
        let (ride_height, ride_pitch) = static_ride(&self.settings, ground.gravity());
        let yaw = Quat::from_yaw(heading);
        // Fit the ground under the four wheels (on curved terrain the normal under the centre
        // of mass alone would tilt the car into a hill), falling back to that normal.
        let feet = d.mounts_vs.map(|m| {
            let p = Vec3::new(x, height, z) + yaw.rotate(Vec3::new(m.x, 0.0, m.z));
            below(p.x, p.z, top).map(|(h, _)| Vec3::new(p.x, h, p.z))
        });
        let (mut normal, mut foot) = (g_normal, Vec3::new(x, height, z));
        if let [Some(fl), Some(fr), Some(rl), Some(rr)] = feet {
            let n = (fl - rr).cross(fr - rl);
            let n = if n.y < 0.0 { -n } else { n };
            if let Some(n) = n.try_normalize().filter(|n| n.y > contact::MIN_NORMAL_COS) {
                normal = n;
                // The fitted plane's height under (x, z).
                let c = (fl + fr + rl + rr) * 0.25;
                foot = Vec3::new(x, c.y - (n.x * (x - c.x) + n.z * (z - c.z)) / n.y, z);
            }
        }
        let orientation = Quat::from_rotation_arc(Vec3::Y, normal)
            .mul_quat(yaw)
            .mul_quat(Quat::from_axis_angle(Vec3::X, ride_pitch));
        let b = &mut self.state.body;
        b.orientation = orientation;
        b.position_ws = foot + normal * ride_height;
        // Lift the car clear where the chassis box would start inside the terrain.
        let dig = d
            .corners_vs
            .iter()
            .filter_map(|c| {
                let p = b.point_ws(*c);
                below(p.x, p.z, top).map(|(h, _)| h - p.y)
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
        let s = &self.settings;
        for w in &mut self.state.wheels {
            *w = WheelState {
                suspension_length: s.suspension.suspension_rest_length,
                angular_velocity: speed / s.body.wheel_radius,
                ..Default::default()
            };
        }
        self.state.drivetrain = starting_drivetrain(s, speed);
        self.state.block_bounds = [0.0; BLOCK_ROWS];
        self.telemetry = [WheelTelemetry::default(); 4];
        self.car = VehicleTelemetry::default();
        self.ground_impulses = [None; 4];
        Ok(())
    }

    /// Advance by `dt` s (finite, in (0, 0.1]) with the driver's `controls`. A bad `dt`, a NaN
    /// control, a ground whose gravity or answers the car cannot use are named errors, and the
    /// car is left as it was.
    pub fn step<G: Ground + ?Sized>(
        &mut self,
        ground: &G,
        controls: &Controls,
        dt: f64,
    ) -> Result<(), StepError> {
        checked::gravity(ground).map_err(StepError::Ground)?;
        let saved = self.saved();
        let checked = checked::Checked::new(ground);
        let stepped = self.step_on(&checked, controls, dt);
        if let Some(e) = checked.error() {
            self.put_back(saved);
            return Err(StepError::Ground(e));
        }
        stepped
    }

    /// What the step can change, to put back when it is refused.
    fn saved(&self) -> Saved {
        (self.state, self.telemetry, self.car, self.ground_impulses)
    }

    fn put_back(&mut self, saved: Saved) {
        (self.state, self.telemetry, self.car, self.ground_impulses) = saved;
    }

    fn step_on<G: Ground + ?Sized>(
        &mut self,
        ground: &G,
        controls: &Controls,
        dt: f64,
    ) -> Result<(), StepError> {
        let (cmd, steer) = self.begin(controls, dt)?;
        let mut assists = Assists::default();
        if self.model.is_kinematic() {
            crate::kinematic::step(self, ground, &cmd, &steer.angle, dt);
        } else {
            let n = self.substeps(&cmd, ground.gravity(), dt);
            let h = dt / n as f64;
            assists = self.pass(ground, &cmd, &steer, h, Pass::Owned);
            if n > 1 {
                let mut sum = self.telemetry;
                let mut impulses = self.ground_impulses;
                for _ in 1..n {
                    assists = assists.or(self.pass(ground, &cmd, &steer, h, Pass::Owned));
                    state::accumulate(&mut sum, &self.telemetry, dt, n);
                    for (acc, g) in impulses.iter_mut().zip(self.ground_impulses) {
                        *acc = match (*acc, g) {
                            (Some(a), Some(g)) => Some(GroundImpulse {
                                impulse_ws: a.impulse_ws + g.impulse_ws,
                                ..g
                            }),
                            (a, g) => g.or(a),
                        };
                    }
                }
                self.telemetry = sum;
                self.ground_impulses = impulses;
            }
        }
        self.finish(&cmd, assists, dt);
        Ok(())
    }

    /// Stage 1 of every step: check `dt` and the controls, move the steering (stage 1) and
    /// decide the drivetrain's command (stage 1b).
    fn begin(
        &mut self,
        controls: &Controls,
        dt: f64,
    ) -> Result<(drivetrain::Command, Steer), StepError> {
        if !(dt > 0.0 && dt <= MAX_DT) {
            return Err(StepError::Dt(dt));
        }
        let s = &self.settings;
        let c = controls
            .sanitized(s.steering.max_steer)
            .map_err(StepError::Control)?;
        let steer = Steer::new(steering::update(
            &s.steering,
            s.wheelbase(),
            s.body.track_front,
            &mut self.state.steer,
            c.steer,
            dt,
        ));
        let cmd = drivetrain::control(s, &mut self.state, &c, &steer, dt);
        Ok((cmd, steer))
    }

    /// The car's telemetry after a step, and its clock.
    fn finish(&mut self, cmd: &drivetrain::Command, assists: Assists, dt: f64) {
        let d = &self.state.drivetrain;
        self.car = VehicleTelemetry {
            engine_rpm: d.engine_speed / RPM,
            gear: d.gear(),
            clutch: cmd.engagement,
            throttle: cmd.throttle,
            abs: assists.abs,
            tcs: cmd.tcs_active || assists.tcs,
            esc: cmd.esc_active,
        };
        self.state.time += dt;
    }

    /// How many equal substeps this step needs so that no point of the chassis travels more
    /// than [`MAX_TRAVEL`] in one: a fast car's contacts then see the terrain it crosses.
    /// Default mode's wall is step-size invariant, so splitting a step changes no handling. The
    /// speed counted is the one the step may end with: today's, and what gravity `g` (m/s²)
    /// and the car's own forces this step (the engine through its gear, the brakes, downforce)
    /// can add to it, so that a car pushed hard from rest is split as well.
    fn substeps(&self, cmd: &drivetrain::Command, g: f64, dt: f64) -> u32 {
        let (s, b) = (&self.settings, &self.state.body);
        let speed = b.velocity_ws.length();
        let r = s.body.wheel_radius;
        let drive = (cmd.throttle * self.derived.peak_torque).min(cmd.clutch_torque);
        let brakes: f64 = cmd.brake.iter().chain(&cmd.handbrake).sum();
        let force = (drive * libm::fabs(cmd.ratio) + brakes) / r + s.body.downforce * speed * speed;
        let most = speed + b.angular_velocity_ws.length() * self.derived.reach;
        let travel = (most + (g + force / b.mass) * dt) * dt;
        let n = libm::ceil(travel / MAX_TRAVEL);
        if n > 1.0 {
            (n as u32).min(MAX_SUBSTEPS)
        } else {
            1
        }
    }

    /// Stages 2–7 of one (sub)step of the impulse models (default, paper, pacejka).
    /// `Pass::Owned`: the car's own body, with its chassis corners and its integration.
    /// `Pass::Engine`: an engine's body, wheels only, not moved (the engine adds gravity and moves
    /// it in its own step; see [`Vehicle::step_wheels`]).
    fn pass<G: Ground + ?Sized>(
        &mut self,
        ground: &G,
        cmd: &drivetrain::Command,
        steer: &Steer,
        dt: f64,
        pass: Pass,
    ) -> Assists {
        let (s, d, model) = (&self.settings, &self.derived, self.model);
        let st = &mut self.state;
        // The car's speed for eq. 8 and the tyres' softness is its speed at the start of the
        // step: read after gravity, a car at rest would seem to move at g·dt (0.16 m/s at
        // 60 Hz) and the rest hold would not fully stiffen the wall (a parked car with
        // mu_max = 0.8 crept 1 mm/s on 15°).
        let v0 = st.body.velocity_ws;
        external_forces(s, ground.gravity(), &mut st.body, dt);
        let contacts = contact::query_wheels(s, &d.mounts_vs, &st.body, ground);
        let wheel_spin = model.has_wheel_spin();
        let drive_force = if wheel_spin {
            0.0
        } else {
            let (_, _, fwd) = st.body.axes_ws();
            drivetrain::rolling_drive(s, st, cmd, v0.dot(fwd))
        };
        let lateral = wall::lateral_tyre(s, model, v0.length(), dt);
        let spins = st.wheels.map(|w| w.angular_velocity);
        let mut wheels = rows::wheel_rows(
            s,
            model,
            &st.body,
            &contacts,
            cmd,
            drive_force,
            v0,
            &spins,
            steer,
            dt,
        );
        let mut corners = [None; 8];
        if let Pass::Owned = pass {
            let k = contact::query_corners(d.centre_vs, d.half_vs, &st.body, ground, dt);
            rows::corner_rows(&st.body, &k, &mut corners);
        }
        let mut torques = [(0.0, 0.0); 4];
        let mut assists = Assists::default();
        if wheel_spin {
            let lengths =
                contacts.map(|k| k.map_or(s.suspension.suspension_rest_length, |k| k.length));
            let mut bars = rows::anti_roll_rows(s, &st.body, &wheels, &lengths, dt);
            let torque = drivetrain::engine_torque(s, cmd, st.drivetrain.engine_speed);
            let (engine, limiter) = drivetrain::engine_push(s, cmd, st.drivetrain.engine_speed, dt);
            let mut lb = rows::LongBlock::EMPTY;
            rows::long_block(&mut lb, s, cmd, torque, limiter, &wheels, &st.body, dt);
            rows::start_bounds(&mut lb, &st.block_bounds);
            let mut spin = [engine, spins[0], spins[1], spins[2], spins[3]];
            // Rolling resistance on the wheels without a brake row: a torque of c_rr N r (N last
            // step's load) against the wheel's turning, never reversing it.
            for i in 0..4 {
                if wheels[i].is_some() && lb.brake[i].is_none() {
                    let stop = s.tyre.rolling_resistance
                        * st.wheels[i].impulse.normal
                        * s.body.wheel_radius
                        * lb.inv_inertia[1 + i];
                    let w = &mut spin[1 + i];
                    *w -= clamp(*w, -stop, stop);
                }
            }
            solve::iterated(
                s,
                &lateral,
                &mut st.body,
                &mut st.wheels,
                &mut spin,
                &mut wheels,
                &mut bars,
                &mut lb,
                &mut corners,
                dt,
            );
            rows::store_bounds(&lb, &mut st.block_bounds);
            st.drivetrain.engine_speed = spin[rows::ENGINE].max(0.0);
            for (w, &omega) in st.wheels.iter_mut().zip(&spin[1..]) {
                w.angular_velocity = omega;
            }
            (torques, assists) = solve::wheel_torques(&lb, cmd, dt);
        } else {
            solve::paper(
                s,
                &lateral,
                &mut st.body,
                &mut st.wheels,
                &mut wheels,
                &mut corners,
                dt,
            );
        }
        let slip = rows::contact_velocities(&st.body, &contacts, &wheels);
        match pass {
            Pass::Owned => st.body.integrate_position(dt),
            // Gravity goes back to the engine, which applies it in its own step.
            Pass::Engine => st.body.velocity_ws.y += ground.gravity() * dt,
        }
        for i in 0..4 {
            self.ground_impulses[i] = match (contacts[i], wheels[i]) {
                (Some(k), Some(w)) => Some(GroundImpulse {
                    point_ws: k.point_ws,
                    impulse_ws: w.normal.n * w.load_impulse()
                        + w.long.n * w.acc.longitudinal
                        + w.lat.n * w.acc.lateral,
                    body: k.body,
                }),
                _ => None,
            };
        }
        state::write_wheels(
            s,
            &d.mounts_vs,
            &st.body,
            &mut st.wheels,
            &mut self.telemetry,
            &contacts,
            &wheels,
            &slip,
            &torques,
            steer,
            wheel_spin,
            dt,
        );
        assists
    }

    /// The impulse each wheel's ground contact gave the car in the last step (0 FL, 1 FR,
    /// 2 RL, 3 RR; `None` for a wheel off the ground), summed over its substeps: an engine
    /// applies the opposite impulse to the body the wheel stands on.
    pub fn ground_impulses(&self) -> &[Option<GroundImpulse>; 4] {
        &self.ground_impulses
    }

    /// The wheel part of a step, on a body that an engine owns and moves (`wallwheel-rapier`).
    ///
    /// Before the call, write the engine body's state into the car ([`Vehicle::set_body`]);
    /// after it, the car's body holds the velocity the wheels gave it, with gravity taken out
    /// again, and [`Vehicle::ground_impulses`] what each wheel's contact did, so that the
    /// engine sets its body's velocity, applies the opposite impulses to the bodies under the
    /// wheels, and then steps its world (which adds gravity, handles every other contact of
    /// the chassis and moves it). What it does: steering; gravity and drag; each wheel's cast,
    /// rows and the solve (gravity is in the solve, so that a car parked on a slope does not
    /// creep by the slope's pull of one step); telemetry. What it does not: chassis corners,
    /// substeps, integration. The kinematic models move the body themselves: they are refused.
    pub fn step_wheels<G: Ground + ?Sized>(
        &mut self,
        ground: &G,
        controls: &Controls,
        dt: f64,
    ) -> Result<(), StepError> {
        if !(dt > 0.0 && dt <= MAX_DT) {
            return Err(StepError::Dt(dt));
        }
        if self.model.is_kinematic() {
            return Err(StepError::Kinematic(self.model));
        }
        checked::gravity(ground).map_err(StepError::Ground)?;
        let saved = self.saved();
        let (cmd, steer) = self.begin(controls, dt)?;
        let checked = checked::Checked::new(ground);
        let assists = self.pass(&checked, &cmd, &steer, dt, Pass::Engine);
        if let Some(e) = checked.error() {
            self.put_back(saved);
            return Err(StepError::Ground(e));
        }
        self.finish(&cmd, assists, dt);
        Ok(())
    }

    /// Replace the car's body (pose, velocities, mass and inertia) with an engine's, before
    /// [`Vehicle::step_wheels`]. The body's frame is the car's: origin at the centre of mass,
    /// +Z forward, +Y up, its principal axes of inertia along the car's. A body the car cannot
    /// take (as for [`Vehicle::restore`]) is a named error, and the car keeps its own.
    pub fn set_body(&mut self, body: RigidBody) -> Result<(), StateError> {
        checked::check_body(&self.settings, &body)?;
        self.state.body = body;
        Ok(())
    }

    /// The drift parameter μ (dimensionless, [0, 1]) that the next step's imaginary walls use
    /// at the car's present speed: eq. 8 in paper mode; in default mode with `mu_min` and the
    /// rest hold (before the step-size-invariant conversion). For the models without a wall
    /// (kinematic, pacejka), the value eq. 8 would give in default mode.
    pub fn drift_parameter(&self) -> f64 {
        wall::drift_parameter_of(
            &self.settings.wall,
            self.model,
            self.state.body.velocity_ws.length(),
        )
    }

    /// World inverse inertia (convenience for callers applying their own impulses).
    pub fn inv_inertia_ws(&self) -> Mat3 {
        self.state.body.inv_inertia_ws()
    }

    /// Apply an external impulse `j_ws` (N·s) at world point `p_ws` (m) (collisions, barriers).
    /// An impulse or point that is NaN or infinite, or an impulse that would leave the car
    /// faster than [`MAX_STATE_SPEED`], is a named error and changes nothing.
    pub fn apply_impulse(&mut self, j_ws: Vec3, p_ws: Vec3) -> Result<(), StateError> {
        self.state.body = checked::check_impulse(&self.state.body, j_ws, p_ws)?;
        Ok(())
    }

    /// Chassis corners in world space (m), for drawing and collisions.
    pub fn chassis_corners_ws(&self) -> [Vec3; 8] {
        self.derived.corners_vs.map(|c| self.state.body.point_ws(c))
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

    pub(crate) fn mounts_vs(&self) -> [Vec3; 4] {
        self.derived.mounts_vs
    }
}

/// Which assists acted in a substep.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Assists {
    pub abs: bool,
    pub tcs: bool,
}

impl Assists {
    fn or(self, o: Assists) -> Assists {
        Assists {
            abs: self.abs || o.abs,
            tcs: self.tcs || o.tcs,
        }
    }
}

/// The drivetrain of a car just placed at forward speed `speed` (m/s): the lowest gear that
/// keeps the engine below `shift_up_rpm` (reverse when rolling back, first at rest), the engine
/// at the speed the wheels give it, at least idle.
fn starting_drivetrain(s: &VehicleSettings, speed: f64) -> DrivetrainState {
    let d = &s.drivetrain;
    let wheel = speed / s.body.wheel_radius;
    let gears = d.gear_ratios.len() as i32;
    let gear = if speed < 0.0 {
        -1
    } else {
        (1..=gears)
            .find(|&g| drivetrain::gear_ratio(s, g) * wheel / RPM < d.shift_up_rpm)
            .unwrap_or(gears)
    };
    let engine =
        (drivetrain::gear_ratio(s, gear) * wheel).clamp(d.idle_rpm * RPM, d.redline_rpm * RPM);
    DrivetrainState {
        engine_speed: engine,
        gear: gear as f64,
        shift_timer: 0.0,
        buttons: 0.0,
        tcs_factor: 1.0,
    }
}

/// Stage 2, external forces: gravity `g` (m/s² along −Y), then aerodynamic drag (implicit in
/// |v|: never reverses the velocity at any dt).
fn external_forces(s: &VehicleSettings, g: f64, b: &mut RigidBody, dt: f64) {
    b.velocity_ws.y -= g * dt;
    let v = b.velocity_ws;
    let speed = v.length();
    if s.body.drag > 0.0 && speed > 0.0 {
        let k = s.body.drag * speed * dt / s.body.mass;
        b.velocity_ws = v * (1.0 / (1.0 + k));
    }
    // Downforce along the body's −Y at the two axles.
    if s.body.downforce > 0.0 {
        let (_, up, fwd) = b.axes_ws();
        let v_fwd = b.velocity_ws.dot(fwd);
        let total = s.body.downforce * v_fwd * v_fwd * dt;
        let inv_i = b.inv_inertia_ws();
        let front = b.point_ws(Vec3::new(0.0, 0.0, s.body.cg_to_front));
        let rear = b.point_ws(Vec3::new(0.0, 0.0, -s.body.cg_to_rear));
        let share = s.body.downforce_front;
        b.apply_impulse(-up * (total * share), front, &inv_i);
        b.apply_impulse(-up * (total * (1.0 - share)), rear, &inv_i);
    }
}

/// Yaw, pitch, roll (rad) of an orientation: yaw about +Y (0 facing +Z, + turning left),
/// pitch = asin of the forward axis' Y (+ nose up), roll = atan2(left.y, up.y) (+ right side
/// down).
pub fn euler_angles(q: Quat) -> (f64, f64, f64) {
    let (left, up, fwd) = (q.rotate(Vec3::X), q.rotate(Vec3::Y), q.rotate(Vec3::Z));
    (
        libm::atan2(fwd.x, fwd.z),
        libm::asin(clamp(fwd.y, -1.0, 1.0)),
        libm::atan2(left.y, up.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::Plane;

    /// The substeps count the speed a step may end with: a car at rest under 100 m/s² at the
    /// largest step, 0.1 s, ends it at 10 m/s, 1 m from where it started: two substeps where
    /// today's speed alone gave one; with the bmw320i's full brakes on as well (12.8 m/s²),
    /// three. At rest under standard gravity at 60 Hz, one.
    #[test]
    fn substeps_count_the_speed_that_gravity_and_the_cars_forces_add() {
        let mut v = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
        v.place(&Plane::flat(), Placement::at(0.0, 0.0)).unwrap();
        let mut cmd = drivetrain::Command::default();
        assert_eq!(v.substeps(&cmd, 100.0, 0.1), 2);
        assert_eq!(v.substeps(&cmd, 9.81, 1.0 / 60.0), 1);
        let brake = 0.25 * v.settings.brakes.brake_force * v.settings.body.wheel_radius;
        cmd.brake = [brake; 4];
        assert_eq!(v.substeps(&cmd, 100.0, 0.1), 3);
        // Full throttle in first gear with the clutch closed pushes with 7.5 m/s²: 107.5 m/s²
        // over 0.1 s, 1.075 m, three.
        let s = &v.settings;
        cmd = drivetrain::Command {
            throttle: 1.0,
            ratio: drivetrain::gear_ratio(s, 1),
            clutch_torque: s.drivetrain.clutch_torque,
            ..Default::default()
        };
        assert_eq!(v.substeps(&cmd, 100.0, 0.1), 3);
    }
}
