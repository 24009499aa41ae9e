//! The ghost: the player's best flying lap, replayed from its recording.
//!
//! A lap is recorded as the car's state when it began and, for each fixed step, the controls
//! and the car's pose and velocities after the step ([`Motion`]: where Rapier's contacts and
//! integration left the chassis, 13 numbers). Replaying a step runs the car's step on the same
//! state with the same controls (so the wheels' spin, suspension and drivetrain are rebuilt,
//! bit for bit) and then puts the chassis where the recording says; the replay's whole state is
//! then the recorded car's, bit for bit, without a Rapier world or the other cars. A lap in
//! which the car was reset, or its model or settings changed, is not recorded.

use crate::race::Pose;
use wallwheel::{Controls, Ground, Model, Quat, Vec3, Vehicle, VehicleSettings, VehicleState};

/// A chassis' pose and velocities (world frame): centre of mass (m), orientation, linear
/// (m/s) and angular (rad/s) velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    pub position_ws: Vec3,
    pub orientation: Quat,
    pub velocity_ws: Vec3,
    pub angular_velocity_ws: Vec3,
}

impl Motion {
    /// The motion of `car`'s body.
    pub fn of(car: &Vehicle) -> Motion {
        let b = car.body();
        Motion {
            position_ws: b.position_ws,
            orientation: b.orientation,
            velocity_ws: b.velocity_ws,
            angular_velocity_ws: b.angular_velocity_ws,
        }
    }
}

/// One fixed step of a recorded lap.
#[derive(Clone, Debug, PartialEq)]
pub struct GhostStep {
    pub controls: Controls,
    /// The chassis after the step.
    pub motion: Motion,
}

/// A recorded lap.
#[derive(Clone, Debug)]
pub struct Recording {
    pub start: VehicleState,
    pub model: Model,
    pub settings: VehicleSettings,
    pub steps: Vec<GhostStep>,
    /// The car's state when the lap ended (for checks).
    pub end: Option<VehicleState>,
    /// Lap time (s).
    pub lap_time: f64,
    /// False once the lap was disturbed (reset, model or settings change): not replayable.
    pub clean: bool,
}

impl Recording {
    /// Start recording from `car`'s current state.
    pub fn start(car: &Vehicle) -> Recording {
        Recording {
            start: car.snapshot(),
            model: car.model(),
            settings: car.settings().clone(),
            steps: Vec::new(),
            end: None,
            lap_time: 0.0,
            clean: true,
        }
    }

    /// A car at the lap's start, ready to replay it.
    pub fn vehicle(&self) -> Option<Vehicle> {
        let mut v = Vehicle::new(self.settings.clone(), self.model).ok()?;
        v.restore(&self.start).ok()?;
        Some(v)
    }

    /// Replay step `k` on `car`: its step on `ground` with the step's controls, as the race ran
    /// it, then the chassis where Rapier left it. `dt` is
    /// the race's fixed step (s).
    pub fn apply<G: Ground + ?Sized>(&self, k: usize, car: &mut Vehicle, ground: &G, dt: f64) {
        if let Some(step) = self.steps.get(k) {
            if car.step(ground, &step.controls, dt).is_err() {
                let _ = car.step(ground, &Controls::default(), dt);
            }
            let m = step.motion;
            let mut b = *car.body();
            b.position_ws = m.position_ws;
            b.orientation = m.orientation;
            b.velocity_ws = m.velocity_ws;
            b.angular_velocity_ws = m.angular_velocity_ws;
            // The race's car took this very body after the step, so it takes it again.
            let _ = car.set_body(b);
        }
    }
}

/// The ghost car: a recording and its replay in progress.
#[derive(Clone, Debug)]
pub struct Ghost {
    pub recording: Recording,
    pub vehicle: Vehicle,
    /// Next step to replay.
    pub cursor: usize,
    pub prev_pose: Pose,
}

impl Ghost {
    pub fn new(recording: Recording) -> Option<Ghost> {
        let vehicle = recording.vehicle()?;
        Some(Ghost {
            prev_pose: Pose::of(&vehicle),
            recording,
            vehicle,
            cursor: 0,
        })
    }

    /// Back to the start of the lap.
    pub fn restart(&mut self) {
        // The start restored when the ghost was made (`Recording::vehicle`), into a car of the
        // same settings: it restores again.
        self.vehicle
            .restore(&self.recording.start)
            .expect("the recording's start restores into its own car");
        self.cursor = 0;
        self.prev_pose = Pose::of(&self.vehicle);
    }

    /// Still replaying (false once the recorded lap is over).
    pub fn running(&self) -> bool {
        self.cursor < self.recording.steps.len()
    }

    /// Replay one step.
    pub fn advance<G: Ground + ?Sized>(&mut self, ground: &G, dt: f64) {
        self.prev_pose = Pose::of(&self.vehicle);
        if self.running() {
            self.recording
                .apply(self.cursor, &mut self.vehicle, ground, dt);
            self.cursor += 1;
        }
    }
}
