//! The drivetrain stage: engine, clutch, gearbox, differentials, brakes, and the assists that
//! act on them (docs/model.md §7; the block of §6).
//!
//! Once per step, [`control`] decides what the driver's controls and the assists ask of the
//! drivetrain: the gear (shift logic with hysteresis, shift buttons), the clutch's capacity,
//! the throttle the engine gets, each wheel's brake torque. The solve then couples engine and
//! wheels through velocity rows (clutch, differential locks, brakes, tyres) in one exact block
//! (`rows.rs`, `solve.rs`); [`engine_torque`] gives the engine's torque at its present speed in
//! every substep.

use super::state::{DrivetrainState, VehicleState};
use super::steering::Steer;
use crate::math::clamp;
use crate::settings::{Controls, Differential, Drive, Transmission, VehicleSettings};

/// rad/s per rpm.
pub const RPM: f64 = core::f64::consts::PI / 30.0;
/// Below this forward speed (m/s) the gearbox may change between forward and reverse.
const REVERSE_SPEED: f64 = 1.0;
/// The automatic clutch closes over this many rpm above idle: at idle it is open (the car does
/// not creep and the engine does not stall), fully closed this far above.
const LAUNCH_BAND_RPM: f64 = 1200.0;
/// The idle governor adds throttle over this many rpm below idle.
const IDLE_BAND_RPM: f64 = 150.0;
/// Below this contact-point speed (m/s) neither the anti-lock brakes nor traction control act:
/// a slip ratio means nothing at standstill.
pub(crate) const ASSIST_MIN_SPEED: f64 = 1.5;
/// Traction control allows this much slip speed (m/s) on top of its slip ratio, so that a car
/// can start from rest.
pub(crate) const TCS_SLIP_FLOOR: f64 = 0.3;
/// Traction control cuts the engine's torque share at this rate per second while a wheel
/// spins, and gives it back at [`TCS_RECOVER`].
const TCS_CUT: f64 = 6.0;
const TCS_RECOVER: f64 = 2.0;

/// Which wheels the engine drives (0 FL, 1 FR, 2 RL, 3 RR).
pub(crate) fn driven(drive: Drive) -> [bool; 4] {
    match drive {
        Drive::Front => [true, true, false, false],
        Drive::Rear => [false, false, true, true],
        Drive::All => [true; 4],
    }
}

/// How the differentials tie the gearbox output's speed to the wheels:
/// `ω_out = Σ wᵢ ωᵢ`, and the torque through the gearbox reaches wheel i times wᵢ. An open
/// axle differential splits equally; the centre differential splits `centre_split` to the
/// front.
pub(crate) fn diff_weights(s: &VehicleSettings) -> [f64; 4] {
    match s.drivetrain.drive {
        Drive::Front => [0.5, 0.5, 0.0, 0.0],
        Drive::Rear => [0.0, 0.0, 0.5, 0.5],
        Drive::All => {
            let a = s.drivetrain.centre_split;
            [0.5 * a, 0.5 * a, 0.5 * (1.0 - a), 0.5 * (1.0 - a)]
        }
    }
}

/// A differential that ties two outputs together: the wheels (0..4) on each side with their
/// weights, and how much torque difference it may carry per unit of its input torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Lock {
    /// `ω_a − ω_b` in wheel speeds: +weights on one side, − on the other.
    pub jacobian: [f64; 4],
    /// Largest lock impulse per unit of the gearbox-output impulse, or infinite (locked).
    pub per_input: f64,
}

/// The locking differentials of the car: each axle diff on a driven axle and the centre diff of
/// an all-wheel drive, when locked or limited-slip. A limited-slip differential with torque
/// bias ratio TBR carries `|T_a − T_b| ≤ (TBR − 1)/(TBR + 1) |T_a + T_b|`.
pub(crate) fn locks(s: &VehicleSettings) -> ([Lock; 3], usize) {
    let d = &s.drivetrain;
    let w = diff_weights(s);
    let mut out = [Lock {
        jacobian: [0.0; 4],
        per_input: 0.0,
    }; 3];
    let mut n = 0;
    let mut add = |kind: Differential, bias: f64, jacobian: [f64; 4], share: f64| {
        let per_input = match kind {
            Differential::Open => return,
            Differential::Locked => f64::INFINITY,
            // The lock impulse λ adds +λ to one side and −λ to the other: the difference is 2λ.
            Differential::LimitedSlip => 0.5 * (bias - 1.0) / (bias + 1.0) * share,
        };
        out[n] = Lock {
            jacobian,
            per_input,
        };
        n += 1;
    };
    let driven = driven(d.drive);
    if driven[0] {
        add(
            d.front_diff,
            d.front_diff_bias,
            [1.0, -1.0, 0.0, 0.0],
            2.0 * w[0],
        );
    }
    if driven[2] {
        add(
            d.rear_diff,
            d.rear_diff_bias,
            [0.0, 0.0, 1.0, -1.0],
            2.0 * w[2],
        );
    }
    if d.drive == Drive::All {
        add(
            d.centre_diff,
            d.centre_diff_bias,
            [0.5, 0.5, -0.5, -0.5],
            1.0,
        );
    }
    (out, n)
}

/// What the drivetrain is asked for this step, decided once per step by [`control`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Command {
    /// The throttle the engine gets, after the speed limiter and the assists, [0, 1].
    pub throttle: f64,
    /// Total ratio engine speed / gearbox output speed, signed (negative in reverse; 0 in
    /// neutral).
    pub ratio: f64,
    /// Clutch engagement, [0, 1], and the torque it can carry (N·m).
    pub engagement: f64,
    pub clutch_torque: f64,
    /// Service brake torque per wheel, the stability control's included (N·m, ≥ 0): the
    /// anti-lock brakes may hold it back.
    pub brake: [f64; 4],
    /// Handbrake torque per wheel (N·m, ≥ 0): never held back.
    pub handbrake: [f64; 4],
    /// The anti-lock brakes and traction control are on this step.
    pub abs: bool,
    pub tcs: bool,
    /// Traction control is cutting torque, and stability control is braking a wheel.
    pub tcs_active: bool,
    pub esc_active: bool,
}

/// The contact-point speed of each wheel along its heading, at the wheel centres' height
/// (m/s): what the assists compare the wheels' speeds with.
pub(crate) fn wheel_ground_speeds(
    s: &VehicleSettings,
    state: &VehicleState,
    steer: &Steer,
) -> [f64; 4] {
    let b = &state.body;
    let (_, up, fwd) = b.axes_ws();
    let mut out = [0.0; 4];
    for (i, v) in out.iter_mut().enumerate() {
        let p = b.point_ws(s.mount_vs(i)) - up * state.wheels[i].suspension_length;
        let heading = steer.heading(i, up, fwd);
        *v = b.velocity_at(p).dot(heading);
    }
    out
}

/// Stage 1b, drivetrain control: the gear, the clutch, the throttle and the brakes of this step.
/// Updates the gearbox state (gear, shift timer, button latch) and traction control's torque
/// share.
pub(crate) fn control(
    s: &VehicleSettings,
    state: &mut VehicleState,
    c: &Controls,
    steer: &Steer,
    dt: f64,
) -> Command {
    let d = &s.drivetrain;
    let (_, up, fwd) = state.body.axes_ws();
    let v_fwd = state.body.velocity_ws.dot(fwd);
    let w = diff_weights(s);
    // The gearbox output's speed from the wheels, and the engine speed it would give.
    let out_speed: f64 = (0..4)
        .map(|i| w[i] * state.wheels[i].angular_velocity)
        .sum();
    shift(s, &mut state.drivetrain, c, v_fwd, out_speed, dt);
    let dts = &state.drivetrain;
    let gear = dts.gear();
    let ratio = gear_ratio(s, gear);

    // Clutch: the pedal, the automatic launch clutch (closing with engine speed above idle),
    // and open while a shift is under way.
    let rpm = dts.engine_speed / RPM;
    let launch = smoothstep((rpm - d.idle_rpm) / LAUNCH_BAND_RPM);
    let engagement = if dts.shift_timer > 0.0 || ratio == 0.0 {
        0.0
    } else {
        (1.0 - c.clutch) * launch
    };

    // Throttle: the speed limiter fades it over the last 1 m/s; traction and stability control
    // cut it.
    let limiter = if gear < 0 {
        clamp(d.reverse_top_speed + v_fwd, 0.0, 1.0)
    } else {
        clamp(d.top_speed - v_fwd, 0.0, 1.0)
    };
    let tcs = s.assists.tcs && !c.tcs_off;
    let abs = s.assists.abs && !c.abs_off;
    let mut throttle = c.throttle * limiter;

    // Traction control: cut the engine's share while a driven wheel spins beyond the target
    // slip; give it back otherwise.
    let driven = driven(d.drive);
    let sense = if gear < 0 { -1.0 } else { 1.0 };
    let mut spinning = false;
    if tcs && c.throttle > 0.0 {
        let ground = wheel_ground_speeds(s, state, steer);
        for i in 0..4 {
            let v = ground[i];
            let slip = state.wheels[i].angular_velocity * s.body.wheel_radius - v;
            let allowed = s.assists.tcs_slip * libm::fabs(v) + TCS_SLIP_FLOOR;
            spinning |= driven[i] && sense * slip > allowed;
        }
    }
    let factor = &mut state.drivetrain.tcs_factor;
    *factor = if !tcs {
        1.0
    } else if spinning {
        (*factor - TCS_CUT * dt).max(0.0)
    } else {
        (*factor + TCS_RECOVER * dt).min(1.0)
    };
    throttle *= *factor;
    let tcs_active = tcs && *factor < 1.0;

    // Brakes: the service brake split front/rear by the bias, the handbrake on the rear pair.
    let r = s.body.wheel_radius;
    let b = &s.brakes;
    let front = c.brake * b.brake_force * r * b.brake_bias * 0.5;
    let rear = c.brake * b.brake_force * r * (1.0 - b.brake_bias) * 0.5;
    let mut brake = [front, front, rear, rear];
    let hb = if c.handbrake {
        0.5 * b.handbrake_force * r
    } else {
        0.0
    };
    let handbrake = [0.0, 0.0, hb, hb];

    // Stability control: a yaw rate beyond what the steering asks for brakes the outer front
    // wheel (oversteer); one short of it brakes the inner rear wheel (understeer).
    let mut esc_active = false;
    if s.assists.esc && !c.esc_off && libm::fabs(v_fwd) > ASSIST_MIN_SPEED {
        let yaw_rate = state.body.angular_velocity_ws.dot(up);
        let wanted = esc_reference(s, state.steer, v_fwd);
        let error = yaw_rate - wanted;
        let excess = libm::fabs(error) - s.assists.esc_threshold;
        if excess > 0.0 {
            let torque = (s.assists.esc_gain * excess).min(1.0) * b.brake_force * r * 0.25;
            let turning_left = wanted > 0.0 || (wanted == 0.0 && yaw_rate > 0.0);
            let oversteer = libm::fabs(yaw_rate) > libm::fabs(wanted) && error * yaw_rate > 0.0;
            // Left is + yaw. Oversteer turning left: brake the outer (right) front, 1.
            let wheel = match (oversteer, turning_left) {
                (true, true) => 1,
                (true, false) => 0,
                (false, true) => 2,
                (false, false) => 3,
            };
            brake[wheel] += torque;
            throttle *= 0.5;
            esc_active = true;
        }
    }

    Command {
        throttle,
        ratio,
        engagement,
        clutch_torque: engagement * d.clutch_torque,
        brake,
        handbrake,
        abs,
        tcs,
        tcs_active,
        esc_active,
    }
}

/// The yaw rate stability control aims at for steering `steer` (rad) at forward speed `v`
/// (m/s): the kinematic bicycle's `v tan δ / l`, capped at what the tyres can hold,
/// `μ g / |v|` with μ = `tyre_grip` on asphalt.
fn esc_reference(s: &VehicleSettings, steer: f64, v: f64) -> f64 {
    let kinematic = v * libm::tan(steer) / s.wheelbase();
    let cap = s.tyre.tyre_grip * crate::ground::STANDARD_GRAVITY / libm::fabs(v).max(1.0);
    clamp(kinematic, -cap, cap)
}

/// `3x² − 2x³` of x clamped to [0, 1].
fn smoothstep(x: f64) -> f64 {
    let x = clamp(x, 0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The total ratio of `gear` (−1 reverse, 0 neutral, 1… forward): gear × final drive, negative
/// in reverse.
pub(crate) fn gear_ratio(s: &VehicleSettings, gear: i32) -> f64 {
    let d = &s.drivetrain;
    match gear {
        0 => 0.0,
        g if g < 0 => -d.reverse_ratio * d.final_drive,
        g => d.gear_ratios[(g as usize - 1).min(d.gear_ratios.len() - 1)] * d.final_drive,
    }
}

/// The gearbox: shift buttons (one gear per press), reverse when asked and (nearly) stopped,
/// automatic shifting on the gearbox output's speed with hysteresis (`shift_up_rpm`,
/// `shift_down_rpm`), and the shift timer.
fn shift(
    s: &VehicleSettings,
    d: &mut DrivetrainState,
    c: &Controls,
    v_fwd: f64,
    out_speed: f64,
    dt: f64,
) {
    let ds = &s.drivetrain;
    let n = ds.gear_ratios.len() as i32;
    let held = d.buttons as u32;
    let up = c.shift_up && held & 1 == 0;
    let down = c.shift_down && held & 2 == 0;
    d.buttons = (c.shift_up as u32 + 2 * c.shift_down as u32) as f64;
    d.shift_timer = (d.shift_timer - dt).max(0.0);
    let gear = d.gear();
    let mut next = gear;
    if c.reverse {
        if gear >= 0 && v_fwd < REVERSE_SPEED {
            next = -1;
        }
    } else if gear <= 0 {
        if v_fwd > -REVERSE_SPEED {
            next = 1;
        }
    } else if up || down {
        next = clamp_gear(gear + up as i32 - down as i32, n);
    } else if ds.transmission == Transmission::Automatic && d.shift_timer == 0.0 {
        // The engine speed the wheels would give in this gear (a slipping clutch at launch
        // must not shift up).
        let rpm = out_speed * gear_ratio(s, gear) / RPM;
        if rpm > ds.shift_up_rpm && gear < n {
            next = gear + 1;
        } else if rpm < ds.shift_down_rpm && gear > 1 {
            next = gear - 1;
        }
    }
    if next != gear {
        d.gear = next as f64;
        d.shift_timer = ds.shift_time;
    }
}

fn clamp_gear(g: i32, n: i32) -> i32 {
    g.clamp(1, n)
}

/// Engine torque (N·m, + accelerating the engine) at engine speed `omega` (rad/s) for the
/// command's throttle, delivered to the gearbox (× `driveline_efficiency`): the torque curve
/// scaled by the throttle, the idle governor (never below idle), the power cap, the rev
/// limiter (no drive above the redline), and engine braking (drag ∝ speed) with the throttle
/// closed.
pub(crate) fn engine_torque(s: &VehicleSettings, cmd: &Command, omega: f64) -> f64 {
    let (drive, throttle, _) = engine_drive(s, cmd, omega);
    let d = &s.drivetrain;
    let drag = (1.0 - throttle) * d.engine_braking * clamp(omega / RPM / d.redline_rpm, 0.0, 1.0);
    drive - drag
}

/// The drive part of [`engine_torque`] at engine speed `omega` (rad/s): its torque (N·m, ≥ 0,
/// × `driveline_efficiency`), the throttle it runs at (the driver's or the idle governor's,
/// 0 at and above the redline), and the speed at which that throttle stops (rad/s): the
/// redline for the driver's, idle for the governor's.
fn engine_drive(s: &VehicleSettings, cmd: &Command, omega: f64) -> (f64, f64, f64) {
    let d = &s.drivetrain;
    let rpm = omega / RPM;
    let governor = clamp((d.idle_rpm - rpm) / IDLE_BAND_RPM, 0.0, 1.0);
    // Above the redline, nothing; at it the drive may hold the engine there ([`rev_limit`]).
    let throttle = if rpm > d.redline_rpm {
        0.0
    } else {
        cmd.throttle.max(governor)
    };
    let stop = if cmd.throttle >= governor {
        d.redline_rpm
    } else {
        d.idle_rpm
    } * RPM;
    let mut drive = throttle * d.full_torque(rpm);
    if d.engine_power > 0.0 {
        drive = drive.min(d.engine_power / omega.max(RPM));
    }
    (drive * d.driveline_efficiency, throttle, stop)
}

/// The block row that takes the engine's drive in a substep where it reaches its stop speed
/// ([`engine_push`]): it pushes the engine toward `target` (rad/s) with at most `impulse`
/// (N·m·s, ≥ 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct EngineRow {
    pub target: f64,
    pub impulse: f64,
}

/// The engine's own torque in a substep of `dt` s from engine speed `omega` (rad/s): the
/// engine's speed after the torque acts on it alone, before the clutch couples it to the wheels,
/// and, where its drive would carry the engine past the speed its throttle stops at (the
/// redline; idle under the idle governor alone), the block row that takes the drive's place:
/// the rev limiter, implicit. The row pushes the engine toward that speed with at most the
/// drive's impulse, so that the engine and whatever the clutch holds to it stop there together.
/// (Given to the engine alone, the drive of a light drivetrain overshot in one step: 0.001
/// kg·m² on a 1e5 N·m curve reached 2.9e7 rpm, and the wheels held to it 1e4 rad/s.) Engine
/// braking never reverses the engine.
pub(crate) fn engine_push(
    s: &VehicleSettings,
    cmd: &Command,
    omega: f64,
    dt: f64,
) -> (f64, Option<EngineRow>) {
    let inv = 1.0 / s.drivetrain.engine_inertia;
    let torque = engine_torque(s, cmd, omega);
    let (drive, _, stop) = engine_drive(s, cmd, omega);
    if drive > 0.0 && omega + drive * dt * inv > stop {
        let drag = drive - torque;
        let row = EngineRow {
            target: stop,
            impulse: drive * dt,
        };
        ((omega - drag * dt * inv).max(0.0), Some(row))
    } else {
        ((omega + torque * dt * inv).max(0.0), None)
    }
}

/// For the models without wheel spin (paper, kinematic): the wheels roll with the car at
/// forward speed `v_fwd` (m/s); below the speed where the clutch closes it slips, the engine
/// running at the launch speed its throttle gives it (idle + throttle × the launch band), where
/// the automatic clutch is as engaged as the throttle asks. Returns the total drive force at the
/// driven wheels' contacts (N, + forward) and sets the engine and wheel speeds of the state to
/// match.
pub(crate) fn rolling_drive(
    s: &VehicleSettings,
    state: &mut VehicleState,
    cmd: &Command,
    v_fwd: f64,
) -> f64 {
    let r = s.body.wheel_radius;
    let wheel = v_fwd / r;
    for w in &mut state.wheels {
        w.angular_velocity = wheel;
    }
    let launch = (s.drivetrain.idle_rpm + cmd.throttle * LAUNCH_BAND_RPM) * RPM;
    let omega = (cmd.ratio * wheel).max(launch);
    state.drivetrain.engine_speed = omega;
    if cmd.ratio == 0.0 || cmd.engagement == 0.0 {
        return 0.0;
    }
    let torque = engine_torque(s, cmd, omega);
    let most = cmd.clutch_torque * libm::fabs(cmd.ratio) / r;
    (torque * cmd.ratio / r).clamp(-most, most)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::RigidBody;
    use crate::math::Vec3;

    fn state(s: &VehicleSettings) -> VehicleState {
        VehicleState {
            body: RigidBody::new(s.body.mass, s.inertia_vs()),
            steer: 0.0,
            time: 0.0,
            wheels: Default::default(),
            drivetrain: DrivetrainState {
                engine_speed: s.drivetrain.idle_rpm * RPM,
                gear: 1.0,
                tcs_factor: 1.0,
                ..Default::default()
            },
            block_bounds: Default::default(),
        }
    }

    /// Rolling at `v` m/s: body and wheels move together.
    fn rolling(s: &VehicleSettings, v: f64) -> VehicleState {
        let mut st = state(s);
        st.body.velocity_ws = Vec3::new(0.0, 0.0, v);
        for w in &mut st.wheels {
            w.angular_velocity = v / s.body.wheel_radius;
        }
        st
    }

    /// The automatic gearbox shifts up above shift_up_rpm and down below shift_down_rpm, with
    /// the shift time between, and not back straight after a shift.
    #[test]
    fn automatic_gearbox_shifts_with_hysteresis() {
        let s = VehicleSettings::bmw320i();
        let d = &s.drivetrain;
        let r = s.body.wheel_radius;
        let c = Controls::default();
        // First gear 50 rpm above the shift point: shift up to second.
        let v = (d.shift_up_rpm + 50.0) * RPM / gear_ratio(&s, 1) * r;
        let mut st = rolling(&s, v);
        control(&s, &mut st, &c, &Steer::new([0.0; 4]), 0.01);
        assert_eq!(st.drivetrain.gear(), 2);
        assert_eq!(st.drivetrain.shift_timer, d.shift_time);
        // Second gear at that speed runs at 6400 × 2.00/3.68 ≈ 3480 rpm: no shift back.
        st.drivetrain.shift_timer = 0.0;
        control(&s, &mut st, &c, &Steer::new([0.0; 4]), 0.01);
        assert_eq!(st.drivetrain.gear(), 2);
        // Slow to 2000 rpm in second: shift down.
        let v = 2000.0 * RPM / gear_ratio(&s, 2) * r;
        let mut st2 = rolling(&s, v);
        st2.drivetrain.gear = 2.0;
        control(&s, &mut st2, &c, &Steer::new([0.0; 4]), 0.01);
        assert_eq!(st2.drivetrain.gear(), 1);
    }

    /// Manual: one gear per press of a button, held buttons do nothing more; reverse only when
    /// nearly stopped.
    #[test]
    fn manual_gearbox_shifts_once_per_press_and_reverses_only_when_stopped() {
        let mut s = VehicleSettings::bmw320i();
        s.drivetrain.transmission = Transmission::Manual;
        let mut st = rolling(&s, 10.0);
        let up = Controls {
            shift_up: true,
            ..Default::default()
        };
        for _ in 0..5 {
            control(&s, &mut st, &up, &Steer::new([0.0; 4]), 0.01);
        }
        assert_eq!(st.drivetrain.gear(), 2, "held for five steps: one shift");
        control(
            &s,
            &mut st,
            &Controls::default(),
            &Steer::new([0.0; 4]),
            0.01,
        );
        control(&s, &mut st, &up, &Steer::new([0.0; 4]), 0.01);
        assert_eq!(st.drivetrain.gear(), 3);
        let back = Controls {
            reverse: true,
            ..Default::default()
        };
        control(&s, &mut st, &back, &Steer::new([0.0; 4]), 0.01);
        assert_eq!(st.drivetrain.gear(), 3, "no reverse at 10 m/s");
        let mut stopped = rolling(&s, 0.0);
        control(&s, &mut stopped, &back, &Steer::new([0.0; 4]), 0.01);
        assert_eq!(stopped.drivetrain.gear(), -1);
        assert!(gear_ratio(&s, -1) < 0.0);
    }

    /// Engine torque: the curve at full throttle times the driveline efficiency; drag with the
    /// throttle closed; nothing but drag above the redline; the governor holds idle.
    #[test]
    fn engine_torque_follows_curve_limiter_and_governor() {
        let s = VehicleSettings::bmw320i();
        let d = &s.drivetrain;
        let full = Command {
            throttle: 1.0,
            ..Default::default()
        };
        let closed = Command::default();
        let [rpm, torque] = d.torque_curve[4];
        let t = engine_torque(&s, &full, rpm * RPM);
        assert!((t - torque * d.driveline_efficiency).abs() < 1e-9);
        let drag = engine_torque(&s, &closed, 0.5 * d.redline_rpm * RPM);
        assert!((drag + 0.5 * d.engine_braking).abs() < 1e-9, "{drag}");
        assert!(engine_torque(&s, &full, 6600.0 * RPM) < 0.0, "rev limiter");
        assert!(
            engine_torque(&s, &closed, 500.0 * RPM) > 0.0,
            "idle governor"
        );
    }

    /// The brakes split front/rear by the bias; the handbrake acts on the rear pair only.
    #[test]
    fn brakes_split_by_bias_and_handbrake_is_rear() {
        let s = VehicleSettings::bmw320i();
        let mut st = rolling(&s, 0.0);
        let c = Controls {
            brake: 1.0,
            handbrake: true,
            ..Default::default()
        };
        let cmd = control(&s, &mut st, &c, &Steer::new([0.0; 4]), 0.01);
        let total: f64 = cmd.brake.iter().sum();
        let r = s.body.wheel_radius;
        assert!((total - s.brakes.brake_force * r).abs() < 1e-9);
        assert!(((cmd.brake[0] + cmd.brake[1]) / total - s.brakes.brake_bias).abs() < 1e-12);
        assert_eq!(cmd.handbrake[0], 0.0);
        assert!((cmd.handbrake[2] - 0.5 * s.brakes.handbrake_force * r).abs() < 1e-9);
    }

    /// Open differentials do not lock; a limited-slip rear of bias ratio 3 may carry half the
    /// input torque as difference per side: (3 − 1)/(3 + 1) = 0.5 of the sum, so a lock impulse
    /// of 0.25 of the axle's input.
    #[test]
    fn differential_locks_follow_the_bias_ratio() {
        let mut s = VehicleSettings::bmw320i();
        assert_eq!(locks(&s).1, 0);
        s.drivetrain.rear_diff = Differential::LimitedSlip;
        s.drivetrain.rear_diff_bias = 3.0;
        let (l, n) = locks(&s);
        assert_eq!(n, 1);
        assert_eq!(l[0].jacobian, [0.0, 0.0, 1.0, -1.0]);
        assert!((l[0].per_input - 0.25).abs() < 1e-12);
        s.drivetrain.drive = Drive::All;
        s.drivetrain.centre_diff = Differential::Locked;
        let (l, n) = locks(&s);
        assert_eq!(n, 2);
        assert!(l[1].per_input.is_infinite());
        let w = diff_weights(&s);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}
