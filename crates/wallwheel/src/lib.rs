//! # wallwheel
//!
//! Vehicle physics for racing games after Young-Min Kang, "Simple but Effective Vehicle Wheel
//! Simulation based on Imaginary Wall and Impulse Model for Racing Game". A car is one rigid
//! body with four wheels; each wheel that touches the ground makes impulses: one from the ground
//! (a suspension, or the paper's rigid non-penetration impulse), and one from an *imaginary
//! wall* along the wheel's rolling direction that stops sideways sliding, softened at speed by
//! the drift parameter μ(v) so that the car drifts.
//!
//! Goals, in order: correct (the paper's equations exactly in [`Model::Paper`], a robust
//! [`Model::Default`] that is friction-limited, step-size-invariant and still at rest);
//! deterministic (fixed step, no fast-math, `libm` for transcendental functions, the same bits
//! natively and on wasm); simple to read; fast.
//!
//! ## Conventions
//! | what | convention |
//! |---|---|
//! | axes | right-handed, world +Y up; vehicle frame +Z forward, +Y up, +X left |
//! | units | SI: m, kg, s, N, N·s, rad |
//! | heading / yaw | rotation about +Y; 0 faces +Z, π/2 faces +X; + turns left |
//! | steering | rad at the front wheels, + turns left |
//! | wheels | 0 front-left, 1 front-right, 2 rear-left, 3 rear-right |
//! | frames in names | `_ws` world space, `_vs` vehicle space |
//!
//! ```
//! use wallwheel::{Controls, Model, Placement, Plane, Vehicle, VehicleSettings};
//! let ground = Plane::flat();
//! let mut car = Vehicle::new(VehicleSettings::bmw320i(), Model::Default).unwrap();
//! car.place(&ground, Placement::at(0.0, 0.0)).unwrap();
//! let full_throttle = Controls { throttle: 1.0, ..Default::default() };
//! for _ in 0..120 {
//!     car.step(&ground, &full_throttle, 1.0 / 60.0).unwrap();
//! }
//! assert!(car.body().velocity_ws.z > 5.0); // two seconds of throttle along +Z
//! ```

pub mod body;
pub mod files;
pub mod fleet;
pub mod ground;
mod kinematic;
pub mod math;
#[cfg(feature = "scenario")]
pub mod scenario;
pub mod settings;
pub mod snapshot;
pub mod solver;
pub mod text;
pub mod vehicle;
pub mod wall;

pub use body::RigidBody;
pub use fleet::{Fleet, FleetStepError};
pub use ground::{
    surface_below, BodyId, Cast, Ground, GroundSample, Heightfield, Hit, Plane, Surface,
    SurfaceKind, Terrain, World, STANDARD_GRAVITY,
};
#[cfg(feature = "mesh")]
pub use ground::{Mesh, MeshError};
pub use math::{Mat3, Quat, Vec3};
#[cfg(feature = "keys")]
pub use settings::KeyError;
pub use settings::{
    AssistSettings, BodySettings, BrakeSettings, Contact, Controls, Differential, Drive,
    DrivetrainSettings, Model, SettingsError, SolverSettings, SteeringSettings, SuspensionSettings,
    Transmission, TyreSettings, VehicleSettings, WallKind, WallSettings, PRESETS,
};
pub use vehicle::{
    euler_angles, hash_bytes, DrivetrainState, GroundError, Impulse, PlaceError, Placement,
    StateError, StepError, Vehicle, VehicleState, VehicleTelemetry, WheelState, WheelTelemetry,
    HASH_SEED, MAX_GRAVITY, MAX_STATE_POSITION, MAX_STATE_SPEED, PLACE_ABOVE, RPM,
};

/// The README's Rust example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
