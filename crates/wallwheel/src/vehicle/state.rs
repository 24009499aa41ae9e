//! Stage data that outlives a step: the car's state ([`VehicleState`], [`WheelState`]), what
//! the last step did ([`WheelTelemetry`]), and how telemetry adds up over substeps.

use super::contact::WheelContact;
use super::rows::WheelRows;
use super::steering::Steer;
use crate::body::RigidBody;
use crate::ground::SurfaceKind;
use crate::math::{clamp, Vec3};
use crate::settings::{Contact, VehicleSettings};
use crate::solver::BLOCK_ROWS;
use serde::{Deserialize, Serialize};

/// One wheel's impulses in a step (N·s), in the contact frame: along the ground normal, along
/// the wheel's rolling direction (+ forward) and across it (+ toward the wheel's left).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Impulse {
    pub normal: f64,
    pub longitudinal: f64,
    pub lateral: f64,
}

/// Per-wheel state carried from step to step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WheelState {
    /// Suspension length, mount to wheel centre along the body's −Y axis (m), [0, rest length].
    pub suspension_length: f64,
    /// Wheel rotation angle about its axle, for drawing (rad, + rolling forward), in [0, 2π).
    pub spin: f64,
    /// Wheel angular velocity about its axle relative to the body (rad/s, + rolling forward).
    /// In the models without wheel spin (paper, kinematic) it follows the car: v / r.
    pub angular_velocity: f64,
    /// Last step's impulses; the default solve starts from them (warm start).
    pub impulse: Impulse,
}

/// The drivetrain's state. The gear and the button latch are whole numbers kept as f64 so that
/// every number of the state is hashed and snapshotted the same way.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DrivetrainState {
    /// Engine speed (rad/s), ≥ 0.
    pub engine_speed: f64,
    /// Gear: −1 reverse, 0 neutral, 1 … number of gears forward.
    pub gear: f64,
    /// Time left in the shift under way (s), ≥ 0; the clutch is open meanwhile.
    pub shift_timer: f64,
    /// The shift buttons as they were last step: 1 up held, 2 down held, 3 both, 0 none.
    pub buttons: f64,
    /// Traction control's share of the engine torque it lets through, [0, 1].
    pub tcs_factor: f64,
}

impl DrivetrainState {
    /// The gear as a number: −1 reverse, 0 neutral, 1 … forward.
    pub fn gear(&self) -> i32 {
        self.gear as i32
    }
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
    pub drivetrain: DrivetrainState,
    /// Where each row of the drivetrain's block (docs/model.md §6) ended the last (sub)step:
    /// −1 held at its lower bound, 0 free, +1 held at its upper bound (whole numbers kept as
    /// f64, like the gear). One slot per kind of row: 0–3 the tyres (FL, FR, RL, RR), 4–7 the
    /// brakes, 8 the clutch, 9–11 the differential locks (the first, second and third the
    /// drivetrain has, in the order front, rear, centre), 12 the engine at its rev limiter.
    /// The next step's row of each kind starts its active-set search there; a row absent last
    /// step starts free. The block is solved exactly from any start, so these decide how many
    /// passes the search takes and, through rounding, the last bits of the result: they are
    /// state so that a restored snapshot steps exactly as the original.
    #[serde(default)]
    pub block_bounds: [f64; BLOCK_ROWS],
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
            f(&mut w.angular_velocity);
            let j = &mut w.impulse;
            for v in [&mut j.normal, &mut j.longitudinal, &mut j.lateral] {
                f(v);
            }
        }
        let d = &mut self.drivetrain;
        for v in [
            &mut d.engine_speed,
            &mut d.gear,
            &mut d.shift_timer,
            &mut d.buttons,
            &mut d.tcs_factor,
        ] {
            f(v);
        }
        // Last, so that a version-2 snapshot (without them) is this order's prefix.
        for v in &mut self.block_bounds {
            f(v);
        }
    }

    /// Fold the bit patterns of the whole state (each number's eight bytes, little-endian)
    /// into an FNV-1a 64-bit hash.
    pub fn hash_into(&self, hash: &mut u64) {
        let mut s = *self;
        s.visit(&mut |v| hash_bytes(hash, &v.to_bits().to_le_bytes()));
    }
}

/// The FNV-1a offset basis: start value for [`VehicleState::hash_into`] and [`hash_bytes`].
pub const HASH_SEED: u64 = 0xcbf2_9ce4_8422_2325;

/// Fold `bytes` into the FNV-1a 64-bit hash `hash` (start from [`HASH_SEED`]): the one hash of
/// every determinism check (states, fleets, races, snapshots).
pub fn hash_bytes(hash: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *hash = (*hash ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
}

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
    /// Grip use |J| / (μ_s N), ≥ 0; 1 means the friction limit is reached (paper mode can
    /// exceed it).
    pub grip_use: f64,
    /// Sliding: at the friction limit, or sliding sideways faster than `skid_speed`.
    pub sliding: bool,
    /// This wheel's steering angle (rad, + left).
    pub steer: f64,
    /// Suspension length (m).
    pub suspension_length: f64,
    /// Surface under the wheel.
    pub surface: Option<SurfaceKind>,
    /// Wheel angular velocity about its axle (rad/s, + rolling forward).
    pub angular_velocity: f64,
    /// Slip ratio `(ω r − v_x) / max(|v_x|, 1 m/s)` with v_x the contact point's speed along the
    /// wheel's heading (dimensionless; + spinning, −1 locked while moving forward); 0 off the
    /// ground.
    pub slip_ratio: f64,
    /// Torque the drivetrain put on the wheel (N·m, + driving it forward), mean over the step.
    pub drive_torque: f64,
    /// Torque the brake (and rolling resistance) put on it (N·m, ≥ 0), mean over the step.
    pub brake_torque: f64,
}

/// What the whole car did in the last step: engine, gearbox and assists.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VehicleTelemetry {
    /// Engine speed (rpm), ≥ 0.
    pub engine_rpm: f64,
    /// Gear: −1 reverse, 0 neutral, 1 … forward.
    pub gear: i32,
    /// Clutch engagement, [0, 1]: 1 transmits its full torque.
    pub clutch: f64,
    /// The throttle the engine got after the speed limiter and the assists, [0, 1].
    pub throttle: f64,
    /// The anti-lock brakes held a wheel back from locking this step.
    pub abs: bool,
    /// Traction control cut torque or braked a spinning wheel this step.
    pub tcs: bool,
    /// Stability control braked a wheel this step.
    pub esc: bool,
}

/// Telemetry over a step split into `n` substeps: impulses add up, a wheel touched or slid if
/// it did in any substep, grip use is the largest, torques are the mean; the rest is the last
/// substep's.
pub(crate) fn accumulate(
    sum: &mut [WheelTelemetry; 4],
    last: &[WheelTelemetry; 4],
    dt: f64,
    n: u32,
) {
    for (acc, t) in sum.iter_mut().zip(last) {
        let torques = (
            acc.drive_torque + (t.drive_torque - acc.drive_torque) / n as f64,
            acc.brake_torque + (t.brake_torque - acc.brake_torque) / n as f64,
        );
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
        (acc.drive_torque, acc.brake_torque) = torques;
    }
}

/// A wheel whose grip use reaches this fraction of the friction limit counts as sliding.
const SLIDING_GRIP_USE: f64 = 0.99;
/// A rigid wheel this close to the ground (m) counts as touching it.
const RIGID_TOUCH: f64 = 0.005;
/// The slip ratio's denominator is at least this speed (m/s), so it stays finite at rest.
const SLIP_RATIO_FLOOR: f64 = 1.0;

/// Stage 7, telemetry: each wheel's contact, impulses, slip and suspension after the solve;
/// also advances the wheels' drawing angle (`spin`) and stores the suspension lengths.
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_wheels(
    s: &VehicleSettings,
    mounts_vs: &[Vec3; 4],
    b: &RigidBody,
    states: &mut [WheelState; 4],
    out: &mut [WheelTelemetry; 4],
    contacts: &[Option<WheelContact>; 4],
    wheels: &[Option<WheelRows>; 4],
    slip: &[(f64, f64); 4],
    torques: &[(f64, f64); 4],
    steer: &Steer,
    wheel_spin: bool,
    dt: f64,
) {
    let rest = s.suspension.suspension_rest_length;
    let (_, up, fwd) = b.axes_ws();
    for i in 0..4 {
        let st = &mut states[i];
        let mount = b.point_ws(mounts_vs[i]);
        let t = &mut out[i];
        *t = WheelTelemetry {
            steer: steer.angle[i],
            ..Default::default()
        };
        let length = contacts[i].map_or(rest, |k| clamp(k.length, 0.0, rest));
        st.suspension_length = length;
        t.suspension_length = length;
        t.center_ws = mount - up * length;
        if !wheel_spin {
            // The wheel rolls with the ground under it.
            let heading = steer.heading(i, up, fwd);
            st.angular_velocity = b.velocity_at(t.center_ws).dot(heading) / s.body.wheel_radius;
        }
        st.spin = crate::math::wrap_turn(st.spin + st.angular_velocity * dt);
        t.angular_velocity = st.angular_velocity;
        (t.drive_torque, t.brake_torque) = torques[i];
        let (Some(k), Some(w)) = (contacts[i], wheels[i]) else {
            continue;
        };
        let (v_long, v_lat) = slip[i];
        let load = w.load_impulse();
        let limit = w.friction * load;
        let grip = if limit > 0.0 {
            f64::sqrt(w.acc.longitudinal * w.acc.longitudinal + w.acc.lateral * w.acc.lateral)
                / limit
        } else {
            0.0
        };
        // A sprung (massless) wheel touches while the ground pushes on it: at zero load its
        // tyre would hop. A rigid wheel touches when it is within RIGID_TOUCH of the ground,
        // loaded or not: four rigid wheels are a statically indeterminate support, and one can
        // touch and carry nothing while the others hold the car.
        t.in_contact = match s.suspension.contact {
            Contact::Suspension => load > 0.0,
            Contact::Rigid => k.length - rest <= RIGID_TOUCH,
        };
        t.contact_point_ws = k.point_ws;
        t.normal_ws = k.normal_ws;
        t.normal_impulse = load;
        t.load = load / dt;
        t.longitudinal_impulse = w.acc.longitudinal;
        t.lateral_impulse = w.acc.lateral;
        t.slip_angle = libm::atan2(v_lat, libm::fabs(v_long));
        t.slip_ratio = (st.angular_velocity * s.body.wheel_radius - v_long)
            / libm::fabs(v_long).max(SLIP_RATIO_FLOOR);
        t.grip_use = grip;
        t.sliding =
            t.in_contact && (grip >= SLIDING_GRIP_USE || libm::fabs(v_lat) > s.tyre.skid_speed);
        t.surface = Some(k.surface);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wheel(normal: f64, lateral: f64, contact: bool, grip: f64) -> WheelTelemetry {
        WheelTelemetry {
            in_contact: contact,
            normal_impulse: normal,
            lateral_impulse: lateral,
            grip_use: grip,
            ..Default::default()
        }
    }

    /// Two substeps of 1/120 s make one step of 1/60 s: impulses add, the load is the sum over
    /// the whole step, a wheel that touched in either substep touched.
    #[test]
    fn substep_telemetry_sums_impulses_and_ors_contacts() {
        let mut sum = [wheel(10.0, 1.0, true, 0.3); 4];
        let last = [wheel(20.0, -3.0, false, 0.5); 4];
        accumulate(&mut sum, &last, 1.0 / 60.0, 2);
        for t in sum {
            assert_eq!(t.normal_impulse, 30.0);
            assert_eq!(t.lateral_impulse, -2.0);
            assert!((t.load - 1800.0).abs() < 1e-9);
            assert!(t.in_contact);
            assert_eq!(t.grip_use, 0.5);
        }
    }

    /// Every number of the state is visited once, so a hash sees any change.
    #[test]
    fn visit_covers_every_number_of_the_state() {
        let mut s = VehicleState {
            body: RigidBody::new(1.0, Vec3::new(1.0, 1.0, 1.0)),
            steer: 0.0,
            time: 0.0,
            wheels: Default::default(),
            drivetrain: Default::default(),
            block_bounds: [0.0; BLOCK_ROWS],
        };
        let mut n = 0;
        s.visit(&mut |_| n += 1);
        // body: mass + inertia 4, position/velocity/angular 9, orientation 4; steer, time 2;
        // wheels 4 × (length, spin, angular velocity, 3 impulses); drivetrain 5; the block's
        // bounds 13.
        assert_eq!(n, 4 + 9 + 4 + 2 + 4 * 6 + 5 + 13);
        let (mut a, mut b, mut c) = (HASH_SEED, HASH_SEED, HASH_SEED);
        s.hash_into(&mut a);
        s.wheels[3].impulse.lateral = 1e-300;
        s.hash_into(&mut b);
        assert_ne!(a, b);
        s.block_bounds[12] = 1.0;
        s.hash_into(&mut c);
        assert_ne!(b, c);
    }
}
