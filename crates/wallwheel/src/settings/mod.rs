//! Vehicle settings (kept apart from state), presets, the wheel models, and validation.
//!
//! [`VehicleSettings`] is grouped by what each part of the car does: [`BodySettings`],
//! [`SuspensionSettings`], [`SteeringSettings`], [`DrivetrainSettings`], [`BrakeSettings`],
//! [`AssistSettings`], [`WallSettings`], [`TyreSettings`] and [`SolverSettings`]. Serde sees
//! one flat map of keys (`mass`, `mu_max`, `gear_ratios`, …: [`KEYS`]), so a scenario file's
//! `[vehicle]` table and the bindings' settings dictionaries keep one flat list; missing keys
//! keep the bmw320i's values. Every field
//! documents its unit and valid range; [`VehicleSettings::validate`] checks all of them, then the
//! rules that tie fields together, and names the first field that breaks one.

mod controls;
mod presets;
mod rules;

pub use controls::{ControlError, Controls};
pub use presets::PRESETS;
pub(crate) use rules::check_inertia;
pub use rules::{
    INERTIA_FACTOR, MAX_BRAKE_WEIGHTS, MAX_CLUTCH_WEIGHTS, MAX_DAMPING_RATIO,
    MAX_DOWNFORCE_WEIGHTS, MAX_DRIVE_WEIGHTS, SUSPENSION_HZ,
};

use crate::math::Vec3;
use serde::{Deserialize, Serialize};

/// Which wheel model makes the car's impulses. All share one vehicle API.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Model {
    /// The imaginary wall with this project's additions (docs/model.md §3), each switchable,
    /// on the whole car: wheel spin, drivetrain, brakes as torques, assists.
    #[default]
    Default,
    /// Eq. 5–8 exactly: per-step drift parameter, walls at the wheel centres, no friction
    /// limit, nothing added. The wheels roll without slip: the drivetrain's torque at the
    /// rolling wheels pushes the car.
    Paper,
    /// The kinematic baseline of eq. 1–2: the body turns at `ω = |v| sin δ / l`.
    AngularVelocity,
    /// The kinematic baseline that accelerates only along the front wheels' heading.
    FrontWheel,
    /// The default model with a Magic Formula lateral tyre force in place of the wall.
    Pacejka,
}

impl Model {
    /// All models, in the order the game cycles them.
    pub const ALL: [Model; 5] = [
        Model::Default,
        Model::Paper,
        Model::AngularVelocity,
        Model::FrontWheel,
        Model::Pacejka,
    ];

    /// The name used in scenario files and on screen.
    pub fn name(self) -> &'static str {
        match self {
            Model::Default => "default",
            Model::Paper => "paper",
            Model::AngularVelocity => "angular-velocity",
            Model::FrontWheel => "front-wheel",
            Model::Pacejka => "pacejka",
        }
    }

    /// Parse a scenario-file name.
    pub fn from_name(s: &str) -> Option<Model> {
        Model::ALL.into_iter().find(|m| m.name() == s)
    }

    /// Whether the model is one of the two kinematic baselines (wheels never leave the ground).
    pub fn is_kinematic(self) -> bool {
        matches!(self, Model::AngularVelocity | Model::FrontWheel)
    }

    /// Whether the wheels spin on their own (slip against the ground), rather than roll
    /// kinematically with the car.
    pub fn has_wheel_spin(self) -> bool {
        matches!(self, Model::Default | Model::Pacejka)
    }
}

/// How a wheel meets the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Contact {
    /// A spring-damper suspension along the ground normal, solved implicitly (the default).
    #[default]
    Suspension,
    /// The paper's rigid wheel: a non-penetration impulse (eq. 3, ε = 0) against static ground.
    Rigid,
}

/// Which wheels the engine drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Drive {
    Front,
    #[default]
    Rear,
    All,
}

/// How a differential shares torque between its two outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Differential {
    /// Equal torque to both outputs (the centre differential: `centre_split`): one output on
    /// ice spins, the other gets no more than it does.
    #[default]
    Open,
    /// Both outputs turn together, whatever the torque.
    Locked,
    /// Torque-sensing limited slip: the outputs turn together until one carries `bias` times
    /// the torque of the other, then slip at that ratio (the torque bias ratio, ≥ 1).
    LimitedSlip,
}

/// Who chooses the gear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Transmission {
    /// Shifts up at `shift_up_rpm` and down at `shift_down_rpm`; the shift buttons also work.
    #[default]
    Automatic,
    /// Only the shift buttons (`Controls::shift_up`, `shift_down`) change gear.
    Manual,
}

/// What makes the lateral tyre force in the default model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum WallKind {
    /// The imaginary wall softened by its cornering stiffness: a linear tyre up to the friction
    /// limit, `τ = m_eff |v_x| / (c_α F_z)` (docs/model.md eq. 17). `mu_max`, `v_theta` and
    /// `mu_min` are not used.
    #[default]
    Compliant,
    /// The paper's drift parameter μ(v) of eq. 8 as a step-size-invariant soft wall (eq. 10–13).
    Soft,
}

/// The settings of one car. Vehicle frame: +Z forward, +Y up, +X left, origin at the centre of
/// mass. Wheels: 0 front-left, 1 front-right, 2 rear-left, 3 rear-right; the front pair steers,
/// all four brake, the rear pair takes the handbrake.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleSettings {
    pub body: BodySettings,
    pub suspension: SuspensionSettings,
    pub steering: SteeringSettings,
    pub drivetrain: DrivetrainSettings,
    pub brakes: BrakeSettings,
    pub assists: AssistSettings,
    pub wall: WallSettings,
    pub tyre: TyreSettings,
    pub solver: SolverSettings,
}

/// The body, its aerodynamics, and the wheels' places and sizes.
#[derive(Clone, Debug, PartialEq)]
pub struct BodySettings {
    /// Mass (kg), [1, 1e6].
    pub mass: f64,
    /// Principal inertia about the vehicle X (pitch), Y (yaw), Z (roll) axes (kg·m²), each in
    /// [0.01, 1e8]; `[0, 0, 0]` computes it from `chassis_size` and `mass` as a solid box.
    pub inertia: [f64; 3],
    /// Chassis box full size along X (width), Y (height), Z (length) (m), each in [0.01, 50].
    /// Used for chassis-ground contact and, with `inertia = [0, 0, 0]`, for the inertia.
    pub chassis_size: [f64; 3],
    /// Centre of the chassis box relative to the centre of mass, vehicle frame (m), each in
    /// [−10, 10].
    pub chassis_offset: [f64; 3],
    /// Distance from the centre of mass forward to the front axle (m), [0.01, 10].
    pub cg_to_front: f64,
    /// Distance from the centre of mass back to the rear axle (m), [0.01, 10].
    pub cg_to_rear: f64,
    /// Front track, between the front wheels' centres (m), [0.01, 10].
    pub track_front: f64,
    /// Rear track (m), [0.01, 10].
    pub track_rear: f64,
    /// Wheel radius (m), [0.01, 2].
    pub wheel_radius: f64,
    /// Rotational inertia of one wheel with its tyre, brake disc and half shaft about its axle
    /// (kg·m²), [0.01, 100].
    pub wheel_inertia: f64,
    /// Aerodynamic drag: force = drag × |v|² against v (N·s²/m²), [0, 100].
    pub drag: f64,
    /// Aerodynamic downforce: force = downforce × v_fwd² along the body's −Y (N·s²/m²),
    /// [0, 100]; v_fwd is the speed along the body's forward axis.
    pub downforce: f64,
    /// Share of the downforce at the front axle, [0, 1]; the rest acts at the rear axle.
    pub downforce_front: f64,
}

/// How the wheels hang from the body.
#[derive(Clone, Debug, PartialEq)]
pub struct SuspensionSettings {
    /// Suspension or rigid wheels.
    pub contact: Contact,
    /// Height of the suspension mounts above the centre of mass, vehicle +Y (m), [−2, 2].
    pub mount_height: f64,
    /// Suspension length at zero spring force, mount to wheel centre (m), [0.01, 2]. With rigid
    /// wheels, the fixed mount-to-centre distance.
    pub suspension_rest_length: f64,
    /// Spring stiffness per wheel (N/m), [1, 1e7].
    pub suspension_stiffness: f64,
    /// Damping per wheel (N·s/m), [0, 1e6].
    pub suspension_damping: f64,
    /// Front anti-roll bar: the force pushing the more compressed front wheel's side up, and
    /// the other down, per metre of difference between the two suspension lengths (N/m),
    /// [0, 1e7]. 0 = no bar.
    pub anti_roll_front: f64,
    /// Rear anti-roll bar (N/m), [0, 1e7].
    pub anti_roll_rear: f64,
}

/// The front wheels' steering.
#[derive(Clone, Debug, PartialEq)]
pub struct SteeringSettings {
    /// Largest front-wheel steering angle (rad), (0, 1.2].
    pub max_steer: f64,
    /// Steering rate limit (rad/s), (0, 100].
    pub steer_rate: f64,
    /// Steer the inner front wheel more, so both front wheels roll about one centre.
    pub ackermann: bool,
}

/// Engine, clutch, gearbox and differentials.
///
/// Engine speed relates to the driven wheels' speed through the total ratio
/// `gear_ratios[gear − 1] × final_drive`; torque at the wheels is engine torque × total ratio ×
/// `driveline_efficiency`.
#[derive(Clone, Debug, PartialEq)]
pub struct DrivetrainSettings {
    /// Which axles the engine drives.
    pub drive: Drive,
    /// Full-throttle engine torque over engine speed: `[rpm, N·m]` points, rpm strictly
    /// increasing in [0, 30000], torque in [0, 1e5]; 2 to 64 points. Linear between points,
    /// constant beyond the ends. Part throttle scales it.
    pub torque_curve: Vec<[f64; 2]>,
    /// Idle speed (rpm), [100, 10000]: the engine idles here with the clutch open and never runs
    /// slower.
    pub idle_rpm: f64,
    /// Rev limiter (rpm), (idle_rpm, 30000]: above it the engine gives no torque.
    pub redline_rpm: f64,
    /// Rotational inertia of the engine and flywheel (kg·m²), [0.001, 100].
    pub engine_inertia: f64,
    /// Engine braking: the drag torque of a closed throttle at the redline (N·m), [0, 1e5];
    /// proportional to engine speed below it.
    pub engine_braking: f64,
    /// Engine power cap (W), [0, 1e8]: engine torque × engine speed never exceeds it; 0 = no
    /// cap beyond the torque curve.
    pub engine_power: f64,
    /// Largest torque the fully engaged clutch transmits (N·m), (0, 1e6].
    pub clutch_torque: f64,
    /// Forward gear ratios, first gear first: engine turns per gearbox output turn, each in
    /// (0, 100]; 1 to 12 gears.
    pub gear_ratios: Vec<f64>,
    /// Reverse gear ratio (magnitude), (0, 100].
    pub reverse_ratio: f64,
    /// Final drive ratio, (0, 100].
    pub final_drive: f64,
    /// Share of the engine torque that reaches the wheels, (0, 1].
    pub driveline_efficiency: f64,
    /// Automatic or manual gear choice.
    pub transmission: Transmission,
    /// Automatic: shift up when the engine passes this speed (rpm), (shift_down_rpm, 30000].
    pub shift_up_rpm: f64,
    /// Automatic: shift down when the engine falls below this speed (rpm), (0, shift_up_rpm).
    /// After an upshift the engine must stay above it (hysteresis): every
    /// `shift_up_rpm × ratio[k+1] / ratio[k]` must exceed it.
    pub shift_down_rpm: f64,
    /// Time a shift takes, clutch open (s), [0, 2].
    pub shift_time: f64,
    /// Front axle differential (front- and all-wheel drive).
    pub front_diff: Differential,
    /// Front limited-slip torque bias ratio, [1, 100].
    pub front_diff_bias: f64,
    /// Rear axle differential (rear- and all-wheel drive).
    pub rear_diff: Differential,
    /// Rear limited-slip torque bias ratio, [1, 100].
    pub rear_diff_bias: f64,
    /// Centre differential between the axles (all-wheel drive).
    pub centre_diff: Differential,
    /// Centre limited-slip torque bias ratio, [1, 100].
    pub centre_diff_bias: f64,
    /// All-wheel drive: the open centre differential's share of torque to the front axle,
    /// (0, 1).
    pub centre_split: f64,
    /// Speed limiter: the throttle fades to nothing over the last 1 m/s below this forward
    /// speed (m/s), (0, 300].
    pub top_speed: f64,
    /// The same in reverse (m/s), (0, 100].
    pub reverse_top_speed: f64,
}

/// The brakes, as torques on the wheels. Forces are given at the tyre radius: a wheel's brake
/// torque is its share of the force × `wheel_radius`.
#[derive(Clone, Debug, PartialEq)]
pub struct BrakeSettings {
    /// Total brake force at full pedal over all four wheels, at the tyre radius (N), [0, 1e6].
    /// Never reverses a wheel.
    pub brake_force: f64,
    /// Share of the service brake on the front axle, [0, 1]; split equally left and right.
    pub brake_bias: f64,
    /// Total handbrake force over the rear wheels, at the tyre radius (N), [0, 1e6].
    pub handbrake_force: f64,
}

/// Driver assists, each switchable here (the car has it) and per step in [`Controls`].
#[derive(Clone, Debug, PartialEq)]
pub struct AssistSettings {
    /// Anti-lock brakes: a braked wheel never turns slower than `(1 − abs_slip)` times the
    /// speed of its contact point.
    pub abs: bool,
    /// Slip ratio the anti-lock brakes hold a braked wheel at (dimensionless), (0, 1).
    pub abs_slip: f64,
    /// Traction control: cuts engine torque while a driven wheel turns faster than
    /// `(1 + tcs_slip)` times its contact point's speed.
    pub tcs: bool,
    /// Slip ratio above which traction control cuts torque (dimensionless), (0, 5].
    pub tcs_slip: f64,
    /// Stability control: brakes single wheels against a yaw rate that departs from what the
    /// steering asks for, and cuts engine torque.
    pub esc: bool,
    /// Yaw-rate error above which stability control acts (rad/s), (0, 10].
    pub esc_threshold: f64,
    /// Stability control's brake force per rad/s of yaw-rate error beyond the threshold, as a
    /// share of `brake_force` on the wheel it brakes (s/rad), [0, 100].
    pub esc_gain: f64,
}

/// The imaginary wall (eq. 6–8) and the default mode's additions to it (docs/model.md §3).
#[derive(Clone, Debug, PartialEq)]
pub struct WallSettings {
    /// The lateral tyre of the default model: the compliant wall or the soft (μ(v)) wall.
    pub wall: WallKind,
    /// Drift parameter at standstill, eq. 8 (dimensionless), [0, 1]. 1 = rigid wall.
    pub mu_max: f64,
    /// Speed at which eq. 8's drift parameter reaches zero (m/s), (0, 1000].
    pub v_theta: f64,
    /// Default mode: floor of the drift parameter (dimensionless), [0, mu_max]. Paper mode
    /// ignores it.
    pub mu_min: f64,
    /// Read μ as an implicit lateral damper with time constant τ = (1−μ)·dt_ref/μ, so handling
    /// does not depend on the step size.
    pub step_invariant: bool,
    /// Reference step of the paper's per-step μ (s), (0, 0.1].
    pub dt_ref: f64,
    /// Below `rest_speed`, blend the wall to rigid so that a parked car does not creep.
    pub rest_hold: bool,
    /// Speed below which `rest_hold` stiffens the wall (m/s), (0, 10].
    pub rest_speed: f64,
}

/// The tyres' grip.
#[derive(Clone, Debug, PartialEq)]
pub struct TyreSettings {
    /// Cap each wheel's combined impulse by the friction circle |J| ≤ μ_s N.
    pub friction_limit: bool,
    /// Tyre grip: multiplies the surface's friction coefficient, (0, 5].
    pub tyre_grip: f64,
    /// Lateral slip speed above which a wheel counts as sliding (skid marks) (m/s), (0, 100].
    pub skid_speed: f64,
    /// Share of the friction limit left to a fully sliding tyre (locked, spinning or sliding
    /// sideways), (0, 1]: the friction falls from its peak toward this share as the tyre's slip
    /// (slip speed over road speed) rises from 0.15 to 1 (locked). 1 = Coulomb friction, no fall.
    pub sliding_friction: f64,
    /// Rolling resistance coefficient: torque = coefficient × wheel load × radius against the
    /// wheel's turning, [0, 1].
    pub rolling_resistance: f64,
    /// Cornering stiffness per unit load, c_α: lateral force per radian of slip angle per newton
    /// of load (1/rad), (0, 100]. The compliant wall's softness.
    pub cornering_stiffness: f64,
    /// Longitudinal stiffness per unit load, c_κ: force per unit slip ratio per newton of load,
    /// [0.1, 100]. The longitudinal wall's softness (default and pacejka models). (Road tyres
    /// have 10 to 30; the floor keeps the softness 1/(c Δt) of a tyre row finite.)
    pub longitudinal_stiffness: f64,
    /// Magic Formula lateral shape factor C, (0, 3].
    pub pacejka_c: f64,
    /// Magic Formula lateral peak friction μ (× surface friction), (0, 5].
    pub pacejka_mu: f64,
    /// Magic Formula lateral curvature factor E, [−10, 1].
    pub pacejka_e: f64,
    /// Magic Formula cornering stiffness per unit load K/F_z (1/rad), (0, 100].
    pub pacejka_k: f64,
}

/// The sequential-impulse solve.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    /// Sequential-impulse iterations of the four-wheel solve, [1, 64]. 1 = no iteration.
    pub solver_iterations: u32,
    /// Carry last step's impulses into this step's solve (warm start).
    pub warm_start: bool,
}

/// The types of the settings' fields: one way to read and write each (a key's value goes through
/// the code of its type, not a copy of it per key).
macro_rules! field_types {
    ($($name:ident($ty:ty)),* $(,)?) => {
        /// A setting's field, by the type of its value.
        enum FieldRef<'a> { $($name(&'a $ty)),* }
        /// A setting's field to write, by the type of its value.
        enum FieldMut<'a> { $($name(&'a mut $ty)),* }
        $(
            impl<'a> From<&'a $ty> for FieldRef<'a> {
                fn from(v: &'a $ty) -> Self {
                    FieldRef::$name(v)
                }
            }
            impl<'a> From<&'a mut $ty> for FieldMut<'a> {
                fn from(v: &'a mut $ty) -> Self {
                    FieldMut::$name(v)
                }
            }
        )*
        impl Serialize for FieldRef<'_> {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                match self { $(FieldRef::$name(v) => v.serialize(s)),* }
            }
        }
        impl FieldMut<'_> {
            /// The map's next value into the field.
            fn read<'de, A: serde::de::MapAccess<'de>>(self, map: &mut A) -> Result<(), A::Error> {
                match self { $(FieldMut::$name(v) => *v = map.next_value()?),* }
                Ok(())
            }
        }
    };
}
field_types!(
    F64(f64),
    Bool(bool),
    U32(u32),
    Triple([f64; 3]),
    Points(Vec<[f64; 2]>),
    List(Vec<f64>),
    Contact(Contact),
    Drive(Drive),
    Differential(Differential),
    Transmission(Transmission),
    WallKind(WallKind),
);

/// The flat keys: each group's fields, in order, written once. From this list come [`KEYS`] and
/// serde's view of [`VehicleSettings`], a flat map (no `#[serde(flatten)]`, which buffers every
/// value through serde's `Content` and made a tenth of the JS package's wasm): serialised key
/// by key; deserialised onto the bmw320i's settings, each key read into its field, other keys
/// ignored ([`VehicleSettings::with_keys`] refuses them by name).
macro_rules! flat_keys {
    ($($group:ident: $ty:ident { $($field:ident),* $(,)? })*) => {
        /// Every settings key, in the order of the groups' fields (`mass` … `warm_start`).
        pub const KEYS: &[&str] = &[$($(stringify!($field)),*),*];

        /// Every field is in the list: destructured without `..`, a missing one does not compile.
        #[allow(dead_code)]
        fn every_field_has_a_key(s: &VehicleSettings) {
            $(let $ty { $($field: _),* } = &s.$group;)*
        }

        impl VehicleSettings {
            fn field(&self, key: &str) -> Option<FieldRef<'_>> {
                match key {
                    $($(stringify!($field) => Some((&self.$group.$field).into()),)*)*
                    _ => None,
                }
            }

            fn field_mut(&mut self, key: &str) -> Option<FieldMut<'_>> {
                match key {
                    $($(stringify!($field) => Some((&mut self.$group.$field).into()),)*)*
                    _ => None,
                }
            }
        }
    };
}

impl Serialize for VehicleSettings {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(KEYS.len()))?;
        for key in KEYS {
            map.serialize_entry(key, &self.field(key).expect("every key names a field"))?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for VehicleSettings {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Flat;
        impl<'de> serde::de::Visitor<'de> for Flat {
            type Value = VehicleSettings;
            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str("struct VehicleSettings")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<VehicleSettings, A::Error> {
                let mut s = VehicleSettings::bmw320i();
                while let Some(key) = map.next_key::<String>()? {
                    match s.field_mut(&key) {
                        Some(field) => field.read(&mut map)?,
                        None => {
                            map.next_value::<serde::de::IgnoredAny>()?;
                        }
                    }
                }
                Ok(s)
            }
        }
        d.deserialize_map(Flat)
    }
}

flat_keys! {
    body: BodySettings {
        mass, inertia, chassis_size, chassis_offset, cg_to_front, cg_to_rear, track_front,
        track_rear, wheel_radius, wheel_inertia, drag, downforce, downforce_front,
    }
    suspension: SuspensionSettings {
        contact, mount_height, suspension_rest_length, suspension_stiffness, suspension_damping,
        anti_roll_front, anti_roll_rear,
    }
    steering: SteeringSettings { max_steer, steer_rate, ackermann }
    drivetrain: DrivetrainSettings {
        drive, torque_curve, idle_rpm, redline_rpm, engine_inertia, engine_braking, engine_power,
        clutch_torque, gear_ratios, reverse_ratio, final_drive, driveline_efficiency,
        transmission, shift_up_rpm, shift_down_rpm, shift_time, front_diff, front_diff_bias,
        rear_diff, rear_diff_bias, centre_diff, centre_diff_bias, centre_split, top_speed,
        reverse_top_speed,
    }
    brakes: BrakeSettings { brake_force, brake_bias, handbrake_force }
    assists: AssistSettings { abs, abs_slip, tcs, tcs_slip, esc, esc_threshold, esc_gain }
    wall: WallSettings { wall, mu_max, v_theta, mu_min, step_invariant, dt_ref, rest_hold, rest_speed }
    tyre: TyreSettings {
        friction_limit, tyre_grip, skid_speed, sliding_friction, rolling_resistance,
        cornering_stiffness, longitudinal_stiffness, pacejka_c, pacejka_mu, pacejka_e, pacejka_k,
    }
    solver: SolverSettings { solver_iterations, warm_start }
}

/// The default of each group is the bmw320i's.
macro_rules! default_from_bmw {
    ($($group:ident: $ty:ty),*) => {$(
        impl Default for $ty {
            fn default() -> Self {
                VehicleSettings::bmw320i().$group
            }
        }
    )*};
}
default_from_bmw!(
    body: BodySettings,
    suspension: SuspensionSettings,
    steering: SteeringSettings,
    drivetrain: DrivetrainSettings,
    brakes: BrakeSettings,
    assists: AssistSettings,
    wall: WallSettings,
    tyre: TyreSettings,
    solver: SolverSettings
);

impl Default for VehicleSettings {
    fn default() -> Self {
        VehicleSettings::bmw320i()
    }
}

/// A setting out of its valid range, or settings that cannot go together: names the field, its
/// value and what it must be.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingsError {
    pub field: &'static str,
    pub value: String,
    pub expected: String,
}

impl core::fmt::Display for SettingsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "`{}` = {}: must be {}",
            self.field, self.value, self.expected
        )
    }
}
impl std::error::Error for SettingsError {}

impl VehicleSettings {
    /// A preset by name (see [`PRESETS`]).
    pub fn preset(name: &str) -> Option<Self> {
        presets::by_name(name)
    }

    /// Wheelbase l = cg_to_front + cg_to_rear (m).
    pub fn wheelbase(&self) -> f64 {
        self.body.cg_to_front + self.body.cg_to_rear
    }

    /// The effective principal inertia (kg·m²): `inertia`, or the chassis box's.
    pub fn inertia_vs(&self) -> Vec3 {
        let b = &self.body;
        if b.inertia == [0.0, 0.0, 0.0] {
            crate::body::RigidBody::box_inertia(b.mass, Vec3::from_array(b.chassis_size))
        } else {
            Vec3::from_array(b.inertia)
        }
    }

    /// Suspension mount of wheel `i` (0 FL, 1 FR, 2 RL, 3 RR), vehicle frame (m).
    pub fn mount_vs(&self, i: usize) -> Vec3 {
        let b = &self.body;
        let front = i < 2;
        let left = i.is_multiple_of(2);
        let half_track = 0.5 * if front { b.track_front } else { b.track_rear };
        Vec3::new(
            if left { half_track } else { -half_track },
            self.suspension.mount_height,
            if front { b.cg_to_front } else { -b.cg_to_rear },
        )
    }

    /// Check every field, then the rules between fields (docs/scenario.md, "Settings that fit
    /// together"); the error names the first one broken, with the numbers.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.body.validate()?;
        self.suspension.validate()?;
        self.steering.validate()?;
        self.drivetrain.validate()?;
        self.brakes.validate()?;
        self.assists.validate()?;
        self.wall.validate()?;
        self.tyre.validate()?;
        self.solver.validate()?;
        rules::check(self)
    }
}

/// A settings key that could not be applied (see [`VehicleSettings::with_keys`]).
#[cfg(feature = "keys")]
#[derive(Clone, Debug, PartialEq)]
pub enum KeyError {
    /// The key is not a setting.
    Unknown(String),
    /// The key's value has the wrong type: serde's message ("invalid type: string \"x\",
    /// expected f64", "unknown variant `both`, expected one of …").
    Type { key: String, message: String },
    /// The keys were each right alone but not together (serde's message).
    Together(String),
}

#[cfg(feature = "keys")]
impl core::fmt::Display for KeyError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            KeyError::Unknown(key) => write!(f, "`{key}`: unknown vehicle setting"),
            KeyError::Type { key, message } => write!(f, "`{key}`: {message}"),
            KeyError::Together(message) => write!(f, "{message}"),
        }
    }
}
#[cfg(feature = "keys")]
impl std::error::Error for KeyError {}

/// Settings by their flat keys, as TOML values: what a scenario file's `[vehicle]` table and the
/// bindings' settings objects hold. One implementation of the keys' rules for all of them.
#[cfg(feature = "keys")]
impl VehicleSettings {
    /// The settings as a table of their flat keys (`mass`, `mu_max`, `gear_ratios`, …).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("settings serialise to TOML")
    }

    /// These settings with the values of `keys` (flat keys) in their place. The first key that
    /// is not a setting, or whose value has the wrong type (checked alone, so the error names
    /// it), is the error. The result is not validated: call [`VehicleSettings::validate`].
    pub fn with_keys(&self, keys: &[(&str, &toml::Value)]) -> Result<VehicleSettings, KeyError> {
        let base = self.to_table();
        let mut merged = base.clone();
        for &(key, value) in keys {
            if !base.contains_key(key) {
                return Err(KeyError::Unknown(key.to_string()));
            }
            let mut one = base.clone();
            one.insert(key.to_string(), value.clone());
            if let Err(e) = VehicleSettings::deserialize(toml::Value::Table(one)) {
                return Err(KeyError::Type {
                    key: key.to_string(),
                    message: e.message().to_string(),
                });
            }
            merged.insert(key.to_string(), value.clone());
        }
        VehicleSettings::deserialize(toml::Value::Table(merged))
            .map_err(|e| KeyError::Together(e.message().to_string()))
    }
}

/// `Ok` when `ok` holds and `v` is finite; else the error naming `field`. Not inlined: each of
/// the checks is a call, not a copy of the error's formatting (20 KB of the JS package's wasm).
#[inline(never)]
fn check(
    field: &'static str,
    v: f64,
    ok: bool,
    expected: impl Into<String>,
) -> Result<(), SettingsError> {
    if ok && v.is_finite() {
        Ok(())
    } else {
        Err(SettingsError {
            field,
            value: format!("{v}"),
            expected: expected.into(),
        })
    }
}

/// `range!(self, field, closed|open lo, hi, "(unit)")`: check `self.field` in [lo, hi] or
/// (lo, hi].
macro_rules! range {
    ($s:ident, $f:ident, open $lo:expr, $hi:expr, $unit:literal) => {
        check(
            stringify!($f),
            $s.$f,
            $s.$f > $lo && $s.$f <= $hi,
            concat!("in (", stringify!($lo), ", ", stringify!($hi), "] ", $unit),
        )?
    };
    ($s:ident, $f:ident, closed $lo:expr, $hi:expr, $unit:literal) => {
        check(
            stringify!($f),
            $s.$f,
            $s.$f >= $lo && $s.$f <= $hi,
            concat!("in [", stringify!($lo), ", ", stringify!($hi), "] ", $unit),
        )?
    };
}

impl BodySettings {
    fn validate(&self) -> Result<(), SettingsError> {
        range!(self, mass, closed 1.0, 1e6, "(kg)");
        let zero_inertia = self.inertia == [0.0, 0.0, 0.0];
        for (k, &v) in self.inertia.iter().enumerate() {
            const F: [&str; 3] = ["inertia[0]", "inertia[1]", "inertia[2]"];
            check(
                F[k],
                v,
                zero_inertia || (0.01..=1e8).contains(&v),
                "in [0.01, 1e8] (kg·m²), or all three 0 to derive from the chassis box",
            )?;
        }
        for (k, &v) in self.chassis_size.iter().enumerate() {
            const F: [&str; 3] = ["chassis_size[0]", "chassis_size[1]", "chassis_size[2]"];
            check(F[k], v, (0.01..=50.0).contains(&v), "in [0.01, 50] (m)")?;
        }
        for (k, &v) in self.chassis_offset.iter().enumerate() {
            const F: [&str; 3] = [
                "chassis_offset[0]",
                "chassis_offset[1]",
                "chassis_offset[2]",
            ];
            check(F[k], v, (-10.0..=10.0).contains(&v), "in [-10, 10] (m)")?;
        }
        range!(self, cg_to_front, closed 0.01, 10.0, "(m)");
        range!(self, cg_to_rear, closed 0.01, 10.0, "(m)");
        range!(self, track_front, closed 0.01, 10.0, "(m)");
        range!(self, track_rear, closed 0.01, 10.0, "(m)");
        range!(self, wheel_radius, closed 0.01, 2.0, "(m)");
        range!(self, wheel_inertia, closed 0.01, 100.0, "(kg·m²)");
        range!(self, drag, closed 0.0, 100.0, "(N·s²/m²)");
        range!(self, downforce, closed 0.0, 100.0, "(N·s²/m²)");
        range!(self, downforce_front, closed 0.0, 1.0, "");
        Ok(())
    }
}

impl SuspensionSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        range!(self, mount_height, closed - 2.0, 2.0, "(m)");
        range!(self, suspension_rest_length, closed 0.01, 2.0, "(m)");
        range!(self, suspension_stiffness, closed 1.0, 1e7, "(N/m)");
        range!(self, suspension_damping, closed 0.0, 1e6, "(N·s/m)");
        range!(self, anti_roll_front, closed 0.0, 1e7, "(N/m)");
        range!(self, anti_roll_rear, closed 0.0, 1e7, "(N/m)");
        Ok(())
    }
}

impl SteeringSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        range!(self, max_steer, open 0.0, 1.2, "(rad)");
        range!(self, steer_rate, open 0.0, 100.0, "(rad/s)");
        Ok(())
    }
}

impl DrivetrainSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        let n = self.torque_curve.len();
        if !(2..=64).contains(&n) {
            return Err(SettingsError {
                field: "torque_curve",
                value: format!("{n} points"),
                expected: "2 to 64 [rpm, N·m] points".into(),
            });
        }
        let mut last = f64::NEG_INFINITY;
        for &[rpm, torque] in &self.torque_curve {
            check(
                "torque_curve",
                rpm,
                (0.0..=30_000.0).contains(&rpm) && rpm > last,
                format!("strictly increasing rpm in [0, 30000] (after {last} rpm comes {rpm} rpm)"),
            )?;
            check(
                "torque_curve",
                torque,
                (0.0..=1e5).contains(&torque),
                "torque in [0, 1e5] (N·m) at every point",
            )?;
            last = rpm;
        }
        range!(self, idle_rpm, closed 100.0, 10_000.0, "(rpm)");
        check(
            "redline_rpm",
            self.redline_rpm,
            self.redline_rpm > self.idle_rpm && self.redline_rpm <= 30_000.0,
            format!("in (idle_rpm = {}, 30000] (rpm)", self.idle_rpm),
        )?;
        range!(self, engine_inertia, closed 0.001, 100.0, "(kg·m²)");
        range!(self, engine_braking, closed 0.0, 1e5, "(N·m)");
        range!(self, engine_power, closed 0.0, 1e8, "(W)");
        range!(self, clutch_torque, open 0.0, 1e6, "(N·m)");
        let gears = self.gear_ratios.len();
        if !(1..=12).contains(&gears) {
            return Err(SettingsError {
                field: "gear_ratios",
                value: format!("{gears} gears"),
                expected: "1 to 12 forward gear ratios".into(),
            });
        }
        for &r in &self.gear_ratios {
            check("gear_ratios", r, r > 0.0 && r <= 100.0, "each in (0, 100]")?;
        }
        range!(self, reverse_ratio, open 0.0, 100.0, "");
        range!(self, final_drive, open 0.0, 100.0, "");
        range!(self, driveline_efficiency, open 0.0, 1.0, "");
        range!(self, shift_up_rpm, open 0.0, 30_000.0, "(rpm)");
        check(
            "shift_down_rpm",
            self.shift_down_rpm,
            self.shift_down_rpm > 0.0 && self.shift_down_rpm < self.shift_up_rpm,
            format!("in (0, shift_up_rpm = {}) (rpm)", self.shift_up_rpm),
        )?;
        for k in 1..gears {
            let after = self.shift_up_rpm * self.gear_ratios[k] / self.gear_ratios[k - 1];
            check(
                "shift_down_rpm",
                self.shift_down_rpm,
                self.transmission == Transmission::Manual || after > self.shift_down_rpm,
                format!(
                    "below {after:.0} rpm, the engine speed just after the shift up to gear {} \
                     (shift_up_rpm × ratio {} / ratio {}), or the gearbox would shift straight \
                     back down",
                    k + 1,
                    k + 1,
                    k
                ),
            )?;
        }
        range!(self, shift_time, closed 0.0, 2.0, "(s)");
        range!(self, front_diff_bias, closed 1.0, 100.0, "(torque bias ratio)");
        range!(self, rear_diff_bias, closed 1.0, 100.0, "(torque bias ratio)");
        range!(self, centre_diff_bias, closed 1.0, 100.0, "(torque bias ratio)");
        check(
            "centre_split",
            self.centre_split,
            self.centre_split > 0.0 && self.centre_split < 1.0,
            "in (0, 1)",
        )?;
        range!(self, top_speed, open 0.0, 300.0, "(m/s)");
        range!(self, reverse_top_speed, open 0.0, 100.0, "(m/s)");
        Ok(())
    }

    /// Full-throttle torque at engine speed `rpm` (N·m): the curve, linear between points and
    /// constant beyond its ends.
    pub fn full_torque(&self, rpm: f64) -> f64 {
        let c = &self.torque_curve;
        let Some(first) = c.first() else { return 0.0 };
        if rpm <= first[0] {
            return first[1];
        }
        for w in c.windows(2) {
            let ([r0, t0], [r1, t1]) = (w[0], w[1]);
            if rpm <= r1 {
                return t0 + (t1 - t0) * (rpm - r0) / (r1 - r0);
            }
        }
        c[c.len() - 1][1]
    }
}

impl BrakeSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        range!(self, brake_force, closed 0.0, 1e6, "(N)");
        range!(self, brake_bias, closed 0.0, 1.0, "");
        range!(self, handbrake_force, closed 0.0, 1e6, "(N)");
        Ok(())
    }
}

impl AssistSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        check(
            "abs_slip",
            self.abs_slip,
            self.abs_slip > 0.0 && self.abs_slip < 1.0,
            "in (0, 1)",
        )?;
        range!(self, tcs_slip, open 0.0, 5.0, "");
        range!(self, esc_threshold, open 0.0, 10.0, "(rad/s)");
        range!(self, esc_gain, closed 0.0, 100.0, "(s/rad)");
        Ok(())
    }
}

impl WallSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        range!(self, mu_max, closed 0.0, 1.0, "");
        range!(self, v_theta, open 0.0, 1000.0, "(m/s)");
        check(
            "mu_min",
            self.mu_min,
            self.mu_min >= 0.0 && self.mu_min <= self.mu_max,
            "in [0, mu_max]",
        )?;
        range!(self, dt_ref, open 0.0, 0.1, "(s)");
        range!(self, rest_speed, open 0.0, 10.0, "(m/s)");
        Ok(())
    }
}

impl TyreSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        range!(self, tyre_grip, open 0.0, 5.0, "");
        range!(self, skid_speed, open 0.0, 100.0, "(m/s)");
        range!(self, sliding_friction, open 0.0, 1.0, "");
        range!(self, rolling_resistance, closed 0.0, 1.0, "");
        range!(self, cornering_stiffness, open 0.0, 100.0, "(1/rad)");
        range!(self, longitudinal_stiffness, closed 0.1, 100.0, "");
        range!(self, pacejka_c, open 0.0, 3.0, "");
        range!(self, pacejka_mu, open 0.0, 5.0, "");
        range!(self, pacejka_e, closed - 10.0, 1.0, "");
        range!(self, pacejka_k, open 0.0, 100.0, "(1/rad)");
        Ok(())
    }
}

impl SolverSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        let it = self.solver_iterations;
        if !(1..=64).contains(&it) {
            return Err(SettingsError {
                field: "solver_iterations",
                value: it.to_string(),
                expected: "in [1, 64]".into(),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid() {
        for name in PRESETS {
            VehicleSettings::preset(name).unwrap().validate().unwrap();
        }
    }

    /// Each invalid field gives an error that names it, its value and the valid range.
    #[test]
    fn each_invalid_field_gives_its_named_error() {
        type Edit = fn(&mut VehicleSettings);
        let cases: [(&str, Edit); 21] = [
            ("mass", |s| s.body.mass = -1.0),
            ("mass", |s| s.body.mass = f64::NAN),
            ("inertia[1]", |s| s.body.inertia = [1.0, -2.0, 3.0]),
            ("chassis_size[2]", |s| s.body.chassis_size[2] = 0.0),
            ("wheel_radius", |s| s.body.wheel_radius = f64::INFINITY),
            ("suspension_stiffness", |s| {
                s.suspension.suspension_stiffness = 0.0
            }),
            ("mu_max", |s| s.wall.mu_max = 1.5),
            ("v_theta", |s| s.wall.v_theta = 0.0),
            ("mu_min", |s| s.wall.mu_min = 2.0),
            ("solver_iterations", |s| s.solver.solver_iterations = 0),
            ("max_steer", |s| s.steering.max_steer = 2.0),
            ("tyre_grip", |s| s.tyre.tyre_grip = -0.1),
            ("dt_ref", |s| s.wall.dt_ref = 0.5),
            // The impossible combinations.
            ("gear_ratios", |s| s.drivetrain.gear_ratios[1] = 0.0),
            ("gear_ratios", |s| s.drivetrain.gear_ratios.clear()),
            ("torque_curve", |s| s.drivetrain.torque_curve.clear()),
            ("torque_curve", |s| s.drivetrain.torque_curve[2][0] = 1.0),
            ("rear_diff_bias", |s| s.drivetrain.rear_diff_bias = 0.5),
            ("redline_rpm", |s| s.drivetrain.redline_rpm = 500.0),
            ("shift_down_rpm", |s| s.drivetrain.shift_down_rpm = 6000.0),
            ("abs_slip", |s| s.assists.abs_slip = 1.0),
        ];
        for (field, edit) in cases {
            let mut s = VehicleSettings::bmw320i();
            edit(&mut s);
            let e = s.validate().expect_err(field);
            assert_eq!(e.field, field);
            let msg = e.to_string();
            assert!(msg.contains(field) && msg.contains("must be"), "{msg}");
        }
    }

    /// Serde sees one flat map of exactly [`KEYS`]; every preset comes back from it unchanged,
    /// a key left out keeps the bmw320i's value, and a wrong type names serde's expectation.
    #[cfg(feature = "keys")]
    #[test]
    fn settings_are_one_flat_map_of_their_keys() {
        for name in PRESETS {
            let s = VehicleSettings::preset(name).unwrap();
            let t = s.to_table();
            assert_eq!(t.len(), KEYS.len(), "{name}");
            assert!(KEYS.iter().all(|k| t.contains_key(*k)), "{name}");
            let back = VehicleSettings::deserialize(toml::Value::Table(t)).unwrap();
            assert_eq!(back, s, "{name}");
        }
        let mut one = toml::Table::new();
        one.insert("mass".into(), toml::Value::Integer(900));
        let s = VehicleSettings::deserialize(toml::Value::Table(one)).unwrap();
        let mut want = VehicleSettings::bmw320i();
        want.body.mass = 900.0;
        assert_eq!(s, want);
        let sport = VehicleSettings::preset("sport").unwrap();
        let bad = toml::Value::String("heavy".into());
        match sport.with_keys(&[("mass", &bad)]) {
            Err(KeyError::Type { key, message }) => {
                assert_eq!(key, "mass");
                assert_eq!(message, "invalid type: string \"heavy\", expected f64");
            }
            other => panic!("{other:?}"),
        }
        let both = toml::Value::String("both".into());
        match sport.with_keys(&[("drive", &both)]) {
            Err(KeyError::Type { message, .. }) => {
                assert!(message.starts_with("unknown variant `both`"), "{message}")
            }
            other => panic!("{other:?}"),
        }
        let two = toml::Value::Float(2.0);
        assert_eq!(
            sport.with_keys(&[("mas", &two)]),
            Err(KeyError::Unknown("mas".into()))
        );
        let grip = toml::Value::Float(1.1);
        let s = sport.with_keys(&[("tyre_grip", &grip)]).unwrap();
        assert_eq!(s.tyre.tyre_grip, 1.1);
        assert_eq!(s.body, sport.body);
    }

    /// A shift-down speed so high that the engine would fall below it right after shifting up
    /// is refused with the gear and the rpm it would reach.
    #[test]
    fn shift_points_without_hysteresis_are_refused() {
        let mut s = VehicleSettings::bmw320i();
        s.drivetrain.shift_down_rpm = 0.9 * s.drivetrain.shift_up_rpm;
        let e = s.validate().unwrap_err();
        assert_eq!(e.field, "shift_down_rpm");
        assert!(e.expected.contains("gear 2"), "{e}");
        s.drivetrain.transmission = Transmission::Manual;
        s.validate().unwrap();
    }

    /// The torque curve is linear between its points and flat beyond its ends.
    #[test]
    fn torque_curve_interpolates_and_holds_its_ends() {
        let mut d = VehicleSettings::bmw320i().drivetrain;
        d.torque_curve = vec![[1000.0, 100.0], [3000.0, 200.0], [5000.0, 150.0]];
        assert_eq!(d.full_torque(0.0), 100.0);
        assert_eq!(d.full_torque(2000.0), 150.0);
        assert_eq!(d.full_torque(4000.0), 175.0);
        assert_eq!(d.full_torque(9000.0), 150.0);
    }
}
