//! Stage 4, rows: the velocity constraints of this step, built from the contacts and the
//! drivetrain's command.
//!
//! Per wheel in contact: a normal row (suspension spring or rigid non-penetration), a
//! longitudinal row along the rolling direction and a lateral row across it (the imaginary
//! wall). Per axle with an anti-roll bar and both wheels down: a two-point spring row. Per
//! chassis corner in contact: a normal row and two friction rows. For the models with wheel
//! spin, the longitudinal rows join the drivetrain's rows (brakes, clutch, differential locks)
//! in one [`LongBlock`], solved exactly (docs/model.md §6).

use super::contact::{CornerContact, WheelContact};
use super::drivetrain::{self, Command, EngineRow, ASSIST_MIN_SPEED, TCS_SLIP_FLOOR};
use super::state::Impulse;
use super::steering::Steer;
use crate::body::RigidBody;
use crate::math::Vec3;
use crate::settings::{Contact, Model, VehicleSettings};
use crate::solver::{Block, Bound, Row, Spring, BLOCK_ROWS};

/// Shaft speed (m/s) above which the damper force stops growing: the suspension force is capped
/// at `k·L0 + c·DAMPER_BLOWOFF` (for the bmw320i 15.2 kN a wheel, 5× its static load).
const DAMPER_BLOWOFF: f64 = 2.0;

/// The rows and accumulated impulses of one wheel in contact.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WheelRows {
    pub normal: Row,
    pub long: Row,
    pub lat: Row,
    /// Suspension spring (suspension contact).
    pub spring: Spring,
    /// Suspension length − rest length (m): the rigid wheel's separation from the ground.
    pub separation: f64,
    /// Friction coefficient (surface × tyre × the sliding fall of this step's slip, eq. 19).
    pub friction: f64,
    /// The contact point's speed along the rolling direction at the start of the step, before
    /// gravity (m/s): the speed the tyres' softness is taken at. Read after gravity, a parked
    /// car would seem to roll at g sin θ Δt and its compliant tyres would let it creep (1.2 mm/s
    /// on 15° at 30 Hz).
    pub v_long: f64,
    /// Paper mode: the engine's impulse (N·s, + forward) and the brake impulse bound (N·s).
    pub drive: f64,
    pub brake: f64,
    /// This wheel's share of its axle's anti-roll bar impulse (N·s, + pushing the body up).
    pub anti_roll: f64,
    /// Share of the friction limit the longitudinal row may take: 1, or the longitudinal part
    /// of the sliding direction once the tyre slides (Coulomb).
    pub long_share: f64,
    /// Accumulated impulses of this step; `normal` is the spring's (or the rigid contact's).
    pub acc: Impulse,
}

impl WheelRows {
    /// The whole normal impulse on this wheel, spring and anti-roll bar (N·s), ≥ 0.
    pub fn load_impulse(&self) -> f64 {
        self.acc.normal + self.anti_roll
    }
}

/// One chassis corner touching (or about to touch) the ground.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CornerRows {
    pub normal: Row,
    pub t1: Row,
    pub t2: Row,
    pub separation: f64,
    pub friction: f64,
    /// Accumulated impulses (N·s): normal, and along `t1`, `t2`.
    pub acc_normal: f64,
    pub acc_tangent: [f64; 2],
}

/// An anti-roll bar between the two wheels of an axle, both on the ground: a torsion spring of
/// stiffness k on the difference of their suspension lengths `C = s_a − s_b`, solved implicitly
/// like the suspension (eq. 15 with c = 0). Its impulse λ pushes wheel a's contact along its
/// normal and wheel b's against: `+λ` at a, `−λ` at b.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AntiRoll {
    pub a: usize,
    pub b: usize,
    /// `n·K n` of the two-point row (1/kg).
    pub inv_mass: f64,
    pub spring: Spring,
    pub acc: f64,
}

/// The wheel rows for the contacts. `paper` carries the rolling drivetrain's drive force and
/// brake torques for paper mode (none for the other models).
#[allow(clippy::too_many_arguments)]
pub(crate) fn wheel_rows(
    s: &VehicleSettings,
    model: Model,
    b: &RigidBody,
    contacts: &[Option<WheelContact>; 4],
    cmd: &Command,
    drive_force: f64,
    v0: Vec3,
    spin: &[f64; 4],
    steer: &Steer,
    dt: f64,
) -> [Option<WheelRows>; 4] {
    let inv_i = b.inv_inertia_ws();
    let (_, up, fwd) = b.axes_ws();
    let sp = &s.suspension;
    let driven = drivetrain::driven(s.drivetrain.drive);
    let n_driven = driven.iter().filter(|d| **d).count() as f64;
    let r = s.body.wheel_radius;
    let mut out = [None; 4];
    for i in 0..4 {
        let Some(k) = contacts[i] else { continue };
        let n = k.normal_ws;
        let heading = steer.heading(i, up, fwd);
        let f = heading.reject(n).normalize_or_zero();
        let t = n.cross(f);
        // Paper mode: the wall acts at the wheel centre with K_w there (eq. 5).
        let wall_point = if model == Model::Paper {
            k.center_ws
        } else {
            k.point_ws
        };
        let spring = Spring::new(
            sp.suspension_stiffness,
            sp.suspension_damping,
            k.length - sp.suspension_rest_length,
            sp.suspension_stiffness * sp.suspension_rest_length
                + sp.suspension_damping * DAMPER_BLOWOFF,
            dt,
        );
        let g = k.ground_velocity_ws;
        let long = Row::new(b, &inv_i, k.point_ws, f).relative_to(g);
        // Relative to the ground under the wheel (a moving platform's velocity).
        let v_start = v0 + b.angular_velocity_ws.cross(k.point_ws - b.position_ws) - g;
        let v_long = v_start.dot(f);
        let slide = sliding_fall(
            s.tyre.sliding_friction,
            v_long - spin[i] * r,
            v_start.dot(t),
            v_long,
            spin[i] * r,
        );
        out[i] = Some(WheelRows {
            normal: Row::new(b, &inv_i, k.point_ws, n).relative_to(g),
            long,
            lat: Row::new(b, &inv_i, wall_point, t).relative_to(g),
            spring,
            separation: k.length - sp.suspension_rest_length,
            friction: k.friction * slide,
            v_long,
            drive: if driven[i] {
                drive_force / n_driven * dt
            } else {
                0.0
            },
            brake: (cmd.brake[i] + cmd.handbrake[i]) / r * dt,
            anti_roll: 0.0,
            long_share: 1.0,
            acc: Impulse::default(),
        });
    }
    out
}

/// Slip at which a tyre's friction starts to fall from its peak, and at which it has fallen to
/// its sliding share (slip speed over road speed).
const SLIP_PEAK: f64 = 0.15;
const SLIP_SLIDING: f64 = 1.0;

/// The share of its peak friction a tyre keeps at this step's slip (eq. 19): 1 up to
/// [`SLIP_PEAK`], falling smoothly to `sliding` at [`SLIP_SLIDING`] and beyond, with slip
/// `|(s_long, s_lat)| / max(|v_long|, |ω r|, 1 m/s)` from the contact's slip velocity at the start
/// of the step (so that it does not change within the solve).
pub(crate) fn sliding_fall(sliding: f64, s_long: f64, s_lat: f64, v_long: f64, rim: f64) -> f64 {
    let slip = f64::sqrt(s_long * s_long + s_lat * s_lat)
        / libm::fabs(v_long).max(libm::fabs(rim)).max(1.0);
    let x = ((slip - SLIP_PEAK) / (SLIP_SLIDING - SLIP_PEAK)).clamp(0.0, 1.0);
    1.0 - (1.0 - sliding) * x * x * (3.0 - 2.0 * x)
}

/// The anti-roll bars of the axles whose two wheels are both down on suspension contacts.
pub(crate) fn anti_roll_rows(
    s: &VehicleSettings,
    body: &RigidBody,
    wheels: &[Option<WheelRows>; 4],
    lengths: &[f64; 4],
    dt: f64,
) -> [Option<AntiRoll>; 2] {
    let mut out = [None; 2];
    if s.suspension.contact != Contact::Suspension {
        return out;
    }
    let bars = [s.suspension.anti_roll_front, s.suspension.anti_roll_rear];
    for (axle, slot) in out.iter_mut().enumerate() {
        let (a, b) = (2 * axle, 2 * axle + 1);
        let (Some(wa), Some(wb)) = (&wheels[a], &wheels[b]) else {
            continue;
        };
        let k = bars[axle];
        if k <= 0.0 {
            continue;
        }
        let (ra, rb) = (&wa.normal, &wb.normal);
        let dn = ra.n - rb.n;
        let inv_mass = dn.dot(dn) / body.mass + (ra.rn - rb.rn).dot(ra.angular - rb.angular);
        *slot = Some(AntiRoll {
            a,
            b,
            inv_mass,
            spring: Spring::new(k, 0.0, lengths[a] - lengths[b], f64::INFINITY, dt),
            acc: 0.0,
        });
    }
    out
}

/// The rows of the chassis corners in contact: a normal and two tangents each, written to the
/// corners' slots of `out` (the others are left as they are).
pub(crate) fn corner_rows(
    b: &RigidBody,
    corners: &[Option<CornerContact>; 8],
    out: &mut [Option<CornerRows>; 8],
) {
    if corners.iter().all(Option::is_none) {
        return;
    }
    let inv_i = b.inv_inertia_ws();
    for (slot, c) in out.iter_mut().zip(corners) {
        let Some(c) = c else { continue };
        let n = c.normal_ws;
        let t1 = if libm::fabs(n.x) < 0.9 {
            Vec3::X
        } else {
            Vec3::Z
        }
        .reject(n)
        .normalize_or_zero();
        let t2 = n.cross(t1);
        let v = c.ground_velocity_ws;
        *slot = Some(CornerRows {
            normal: Row::new(b, &inv_i, c.point_ws, n).relative_to(v),
            t1: Row::new(b, &inv_i, c.point_ws, t1).relative_to(v),
            t2: Row::new(b, &inv_i, c.point_ws, t2).relative_to(v),
            separation: c.separation,
            friction: c.friction,
            acc_normal: 0.0,
            acc_tangent: [0.0; 2],
        });
    }
}

/// What a row of the longitudinal block stands for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum LongKind {
    /// Wheel i's tyre along its rolling direction: `v_c·f̂ − r ωᵢ`, soft with the longitudinal
    /// stiffness, bounded by the friction circle.
    Tyre(usize),
    /// Wheel i's brake (and rolling resistance, and the anti-lock or traction-control targets):
    /// drives `ωᵢ` toward a target speed with a bounded torque.
    Brake(usize),
    /// The clutch: `ω_e − ratio Σ wᵢ ωᵢ`, bounded by the clutch's torque.
    #[default]
    Clutch,
    /// A locking or limited-slip differential: the k-th of those the drivetrain has
    /// ([`drivetrain::locks`]).
    Lock(usize),
    /// The engine's drive where it reaches the rev limiter (or idle, under the governor):
    /// drives `ω_e` toward its target with at most the drive's impulse, never slowing it.
    Engine,
}

impl LongKind {
    /// This kind's slot in [`VehicleState::block_bounds`](super::VehicleState::block_bounds):
    /// tyres 0–3, brakes 4–7, the clutch 8, the locks 9–11, the engine 12.
    pub fn slot(self) -> usize {
        match self {
            LongKind::Tyre(i) => i,
            LongKind::Brake(i) => 4 + i,
            LongKind::Clutch => 8,
            LongKind::Lock(k) => 9 + k,
            LongKind::Engine => 12,
        }
    }
}

/// A bound as [`VehicleState::block_bounds`](super::VehicleState::block_bounds) keeps it: −1
/// lower, 0 free, +1 upper.
fn bound_number(b: Bound) -> f64 {
    match b {
        Bound::Free => 0.0,
        Bound::Lower => -1.0,
        Bound::Upper => 1.0,
    }
}

/// Whether `x` is a kept bound: −1 (lower), 0 (free) or 1 (upper).
pub(crate) fn is_bound_number(x: f64) -> bool {
    x == -1.0 || x == 0.0 || x == 1.0
}

/// The bound a kept number stands for (anything but ±1 is free).
fn number_bound(x: f64) -> Bound {
    if x == -1.0 {
        Bound::Lower
    } else if x == 1.0 {
        Bound::Upper
    } else {
        Bound::Free
    }
}

/// Start each row's active-set search at the bound its kind ended the last (sub)step with
/// (`bounds`: [`VehicleState::block_bounds`](super::VehicleState::block_bounds)).
pub(crate) fn start_bounds(lb: &mut LongBlock, bounds: &[f64; BLOCK_ROWS]) {
    for p in 0..lb.solver.n {
        lb.solver.bound[p] = number_bound(bounds[lb.kind[p].slot()]);
    }
}

/// Keep the block's final bounds by kind for the next (sub)step; the kinds without a row this
/// step are free.
pub(crate) fn store_bounds(lb: &LongBlock, out: &mut [f64; BLOCK_ROWS]) {
    *out = [0.0; BLOCK_ROWS];
    for p in 0..lb.solver.n {
        out[lb.kind[p].slot()] = bound_number(lb.solver.bound[p]);
    }
}

/// Indices of the rotating parts in the block: the engine, then the four wheels.
pub(crate) const ENGINE: usize = 0;

/// The longitudinal block of one substep: its rows, their Jacobians on the rotating parts, and
/// the direct solver that holds the coupling matrix. [`long_block`] fills an empty one
/// ([`LongBlock::EMPTY`]).
#[derive(Clone, Debug)]
pub(crate) struct LongBlock {
    pub kind: [LongKind; BLOCK_ROWS],
    /// Each row's Jacobian on (ω_e, ω_0 … ω_3); the tyre rows also act on the body through
    /// their wheel's `long` row.
    pub rot: [[f64; 5]; BLOCK_ROWS],
    /// Target speed of the brake rows and the engine row (rad/s); the row drives `ω − target`
    /// to 0.
    pub target: [f64; BLOCK_ROWS],
    /// 1 / (I_e, I_w × 4) (1/(kg·m²)).
    pub inv_inertia: [f64; 5],
    /// Brake rows' torque bound apart from rolling resistance, the engine row's drive (N·m·s),
    /// and whether a brake row
    /// only slows the wheel (anti-lock, traction control) rather than holding it at rest.
    pub brake_cap: [f64; BLOCK_ROWS],
    pub one_sided: [bool; BLOCK_ROWS],
    /// Lock rows: the largest impulse (N·m·s; ∞: locked): the limited-slip share of the
    /// torque the engine puts through the clutch this substep.
    pub lock_bound: [f64; BLOCK_ROWS],
    /// The clutch's torque bound this substep (N·m·s).
    pub clutch_cap: f64,
    /// The rows of the clutch, each wheel's tyre and brake, where present.
    pub clutch: Option<usize>,
    pub tyre: [Option<usize>; 4],
    pub brake: [Option<usize>; 4],
    /// Wheels on the ground that no other row turns (undriven, no brake row): their tyre row is
    /// solved on its own, outside the block (`solve::single_tyres`).
    pub single: [bool; 4],
    pub solver: Block,
}

impl LongBlock {
    /// No rows: every Jacobian, target and coupling 0, the solver's bounds infinite and free.
    pub const EMPTY: LongBlock = LongBlock {
        kind: [LongKind::Clutch; BLOCK_ROWS],
        rot: [[0.0; 5]; BLOCK_ROWS],
        target: [0.0; BLOCK_ROWS],
        inv_inertia: [0.0; 5],
        brake_cap: [0.0; BLOCK_ROWS],
        one_sided: [false; BLOCK_ROWS],
        lock_bound: [0.0; BLOCK_ROWS],
        clutch_cap: 0.0,
        clutch: None,
        tyre: [None; 4],
        brake: [None; 4],
        single: [false; 4],
        solver: Block::EMPTY,
    };
}

/// Fills the empty `lb` with the longitudinal block of this substep (models with wheel spin): a
/// tyre row per wheel on the ground that another row turns (the others are marked `single`,
/// solved alone), a brake row per braked wheel (service brake, handbrake, or the anti-lock
/// brakes' and traction control's targets; with the rolling resistance), the clutch when a gear
/// is in and it is engaged, the locking differentials, and the engine's drive where it reaches
/// its rev limiter (`limiter`, from [`drivetrain::engine_push`]). Every row starts free;
/// [`start_bounds`] puts them where their kinds ended the last (sub)step.
// Rows index the Jacobians, targets and bounds together, as the math writes them.
#[allow(clippy::needless_range_loop)]
// One caller (`Vehicle::pass`): inlined, and written into the caller's block (3.3 kB) rather
// than returned, which copied it (bench flat 21,543 -> 21,297 instructions a vehicle-step
// inlined; 20,075 -> 19,854 written in place).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn long_block(
    lb: &mut LongBlock,
    s: &VehicleSettings,
    cmd: &Command,
    engine_torque: f64,
    limiter: Option<EngineRow>,
    wheels: &[Option<WheelRows>; 4],
    b: &RigidBody,
    dt: f64,
) {
    let r = s.body.wheel_radius;
    let inv_w = 1.0 / s.body.wheel_inertia;
    lb.inv_inertia = [
        1.0 / s.drivetrain.engine_inertia,
        inv_w,
        inv_w,
        inv_w,
        inv_w,
    ];
    lb.clutch_cap = cmd.clutch_torque * dt;
    let mut n = 0;
    for i in 0..4 {
        if wheels[i].is_some() {
            lb.kind[n] = LongKind::Tyre(i);
            lb.rot[n][1 + i] = -r;
            lb.tyre[i] = Some(n);
            n += 1;
        }
    }
    // Brakes, with the anti-lock brakes' floor and traction control's ceiling on the wheel
    // speed where they act.
    let driven = drivetrain::driven(s.drivetrain.drive);
    // Traction control brakes a spinning wheel with up to a whole axle's share of the brake
    // force (the stability pump's full pressure on one caliper).
    let tcs_brake = s.brakes.brake_force * r * 0.5;
    for i in 0..4 {
        let v = wheels[i].map_or(0.0, |w| w.v_long);
        let on_ground = wheels[i].is_some() && libm::fabs(v) > ASSIST_MIN_SPEED;
        let service = cmd.brake[i];
        let (mut cap, mut target, mut one_sided) = (service + cmd.handbrake[i], 0.0, false);
        if cmd.abs && on_ground && service > 0.0 && cmd.handbrake[i] == 0.0 {
            target = (1.0 - s.assists.abs_slip) * v / r;
            one_sided = true;
        } else if cmd.tcs
            && on_ground
            && driven[i]
            && cmd.throttle > 0.0
            && cap == 0.0
            && v * cmd.ratio >= 0.0
        {
            let sense = v.signum();
            target = (v + sense * (s.assists.tcs_slip * libm::fabs(v) + TCS_SLIP_FLOOR)) / r;
            cap = tcs_brake;
            one_sided = true;
        }
        if cap > 0.0 {
            lb.kind[n] = LongKind::Brake(i);
            lb.rot[n][1 + i] = 1.0;
            lb.target[n] = target;
            lb.brake_cap[n] = cap * dt;
            lb.one_sided[n] = one_sided;
            lb.brake[i] = Some(n);
            n += 1;
        }
    }
    let weights = drivetrain::diff_weights(s);
    // What the engine puts through the clutch this substep (N·m·s): the limited-slip
    // differentials' bounds are shares of it, known before the solve.
    let input = libm::fabs(engine_torque).min(cmd.clutch_torque) * dt;
    if cmd.ratio != 0.0 && cmd.clutch_torque > 0.0 {
        lb.kind[n] = LongKind::Clutch;
        lb.rot[n][ENGINE] = 1.0;
        for i in 0..4 {
            lb.rot[n][1 + i] = -cmd.ratio * weights[i];
        }
        lb.clutch = Some(n);
        n += 1;
        let (locks, count) = drivetrain::locks(s);
        for (k, lock) in locks[..count].iter().enumerate() {
            lb.kind[n] = LongKind::Lock(k);
            lb.rot[n][1..].copy_from_slice(&lock.jacobian);
            lb.lock_bound[n] = lock.per_input * libm::fabs(cmd.ratio) * input;
            n += 1;
        }
    } else {
        // Clutch open: a locked differential still ties its wheels; a limited-slip one carries
        // nothing without input torque.
        let (locks, count) = drivetrain::locks(s);
        for (k, lock) in locks[..count].iter().enumerate() {
            if lock.per_input.is_infinite() {
                lb.kind[n] = LongKind::Lock(k);
                lb.rot[n][1..].copy_from_slice(&lock.jacobian);
                lb.lock_bound[n] = f64::INFINITY;
                n += 1;
            }
        }
    }
    if let Some(e) = limiter {
        lb.kind[n] = LongKind::Engine;
        lb.rot[n][ENGINE] = 1.0;
        lb.target[n] = e.target;
        lb.brake_cap[n] = e.impulse;
        n += 1;
    }
    // A tyre row whose wheel no other row turns couples with the block only through the body,
    // which is heavy: it is one row on one light wheel, exact on its own, so it leaves the block
    // (the block's factorisation grows with the cube of its rows).
    let mut turned = [false; 4];
    for p in 0..n {
        if !matches!(lb.kind[p], LongKind::Tyre(_)) {
            for i in 0..4 {
                turned[i] |= lb.rot[p][1 + i] != 0.0;
            }
        }
    }
    let mut m = 0;
    for p in 0..n {
        if let LongKind::Tyre(i) = lb.kind[p] {
            if !turned[i] {
                lb.tyre[i] = None;
                lb.single[i] = true;
                continue;
            }
        }
        if m != p {
            lb.kind[m] = lb.kind[p];
            lb.rot[m] = lb.rot[p];
            lb.target[m] = lb.target[p];
            lb.brake_cap[m] = lb.brake_cap[p];
            lb.one_sided[m] = lb.one_sided[p];
            lb.lock_bound[m] = lb.lock_bound[p];
            for slot in lb
                .tyre
                .iter_mut()
                .chain(&mut lb.brake)
                .chain([&mut lb.clutch])
            {
                if *slot == Some(p) {
                    *slot = Some(m);
                }
            }
        }
        m += 1;
    }
    let n = m;
    lb.solver.n = n;
    // The coupling matrix: body part through the tyre rows, rotating parts through the rest.
    for p in 0..n {
        for q in 0..=p {
            let mut a = 0.0;
            if let (LongKind::Tyre(i), LongKind::Tyre(j)) = (lb.kind[p], lb.kind[q]) {
                let (ri, rj) = (&wheels[i].unwrap().long, &wheels[j].unwrap().long);
                a += ri.n.dot(rj.n) / b.mass + ri.rn.dot(rj.angular);
            }
            for k in 0..5 {
                a += lb.rot[p][k] * lb.rot[q][k] * lb.inv_inertia[k];
            }
            lb.solver.a[p * BLOCK_ROWS + q] = a;
            lb.solver.a[q * BLOCK_ROWS + p] = a;
        }
    }
}

/// Each contact point's (longitudinal, lateral) velocity after the solve, before the body
/// moves (measured after the move, the point would be displaced by v·dt and read an extra
/// a_y·dt of lateral speed).
pub(crate) fn contact_velocities(
    b: &RigidBody,
    contacts: &[Option<WheelContact>; 4],
    wheels: &[Option<WheelRows>; 4],
) -> [(f64, f64); 4] {
    let mut out = [(0.0, 0.0); 4];
    for i in 0..4 {
        if let (Some(k), Some(w)) = (contacts[i], wheels[i]) {
            let v = b.velocity_at(k.point_ws) - k.ground_velocity_ws;
            out[i] = (v.dot(w.long.n), v.dot(w.lat.n));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::SurfaceKind;

    /// A rear-driven car in gear: the undriven front wheels, which no brake turns, leave the
    /// block and are solved on their own; the driven rear wheels' tyre rows stay with the
    /// clutch. Braked, every wheel's tyre row is in the block with its brake.
    #[test]
    fn undriven_unbraked_wheels_leave_the_block() {
        let s = VehicleSettings::bmw320i();
        assert_eq!(s.drivetrain.drive, crate::settings::Drive::Rear);
        let b = RigidBody::new(1500.0, Vec3::new(2000.0, 2500.0, 600.0));
        let contacts = [0, 1, 2, 3].map(|i| {
            Some(WheelContact {
                point_ws: s.mount_vs(i) - Vec3::Y * 0.5,
                normal_ws: Vec3::Y,
                center_ws: s.mount_vs(i) - Vec3::Y * 0.2,
                length: 0.2,
                friction: 1.0,
                surface: SurfaceKind::Asphalt,
                body: None,
                ground_velocity_ws: Vec3::ZERO,
            })
        });
        let mut cmd = Command {
            throttle: 1.0,
            ratio: 12.0,
            engagement: 1.0,
            clutch_torque: 400.0,
            ..Command::default()
        };
        let dt = 1.0 / 60.0;
        let steer = Steer::new([0.0; 4]);
        let rows = |cmd: &Command| {
            let w = wheel_rows(
                &s,
                Model::Default,
                &b,
                &contacts,
                cmd,
                0.0,
                Vec3::ZERO,
                &[0.0; 4],
                &steer,
                dt,
            );
            let mut lb = LongBlock::EMPTY;
            long_block(&mut lb, &s, cmd, 200.0, None, &w, &b, dt);
            lb
        };
        let lb = rows(&cmd);
        assert_eq!(lb.single, [true, true, false, false]);
        assert_eq!(lb.tyre.map(|t| t.is_some()), [false, false, true, true]);
        let in_block = &lb.kind[..lb.solver.n];
        assert!(in_block.contains(&LongKind::Clutch));
        assert!(!in_block.contains(&LongKind::Tyre(0)) && !in_block.contains(&LongKind::Tyre(1)));
        // The handbrake on the rear wheels only: the front tyre rows leave, and every row
        // after them moves up; each index still names its own row, with its own Jacobian.
        let mut rear = cmd;
        rear.handbrake = [0.0, 0.0, 800.0, 800.0];
        let moved = rows(&rear);
        assert_eq!(moved.single, [true, true, false, false]);
        let clutch = moved.clutch.expect("clutch row");
        assert_eq!(moved.kind[clutch], LongKind::Clutch);
        assert_eq!(moved.rot[clutch][ENGINE], 1.0);
        for i in 2..4 {
            let (t, k) = (moved.tyre[i].unwrap(), moved.brake[i].unwrap());
            assert_eq!(moved.kind[t], LongKind::Tyre(i));
            assert_eq!(moved.rot[t][1 + i], -s.body.wheel_radius);
            assert_eq!(moved.kind[k], LongKind::Brake(i));
            assert_eq!(moved.rot[k][1 + i], 1.0);
            assert_eq!(moved.brake_cap[k], 800.0 * dt);
        }
        assert!(moved.brake[0].is_none() && moved.brake[1].is_none());
        assert!(moved.kind[..moved.solver.n]
            .iter()
            .all(|k| !matches!(k, LongKind::Tyre(0) | LongKind::Tyre(1))));
        cmd.brake = [500.0; 4];
        let braked = rows(&cmd);
        assert_eq!(braked.single, [false; 4]);
        for i in 0..4 {
            let (t, k) = (braked.tyre[i].unwrap(), braked.brake[i].unwrap());
            assert_eq!(braked.kind[t], LongKind::Tyre(i));
            assert_eq!(braked.kind[k], LongKind::Brake(i));
        }
    }

    /// The rows of a wheel on flat ground point along the ground normal, the rolling direction
    /// (steered) and across it.
    #[test]
    fn wheel_rows_follow_the_steered_wheel() {
        let s = VehicleSettings::bmw320i();
        let b = RigidBody::new(1000.0, Vec3::new(1000.0, 1000.0, 1000.0));
        let k = WheelContact {
            point_ws: Vec3::new(0.7, -0.5, 1.2),
            normal_ws: Vec3::Y,
            center_ws: Vec3::new(0.7, -0.156, 1.2),
            length: 0.2,
            friction: 1.0,
            surface: SurfaceKind::Asphalt,
            body: None,
            ground_velocity_ws: Vec3::ZERO,
        };
        let steer = Steer::new([0.3, 0.0, 0.0, 0.0]);
        let rows = wheel_rows(
            &s,
            Model::Default,
            &b,
            &[Some(k), None, None, None],
            &Command::default(),
            0.0,
            Vec3::ZERO,
            &[0.0; 4],
            &steer,
            1.0 / 60.0,
        );
        let w = rows[0].expect("row for the wheel in contact");
        assert!(rows[1].is_none());
        assert!((w.long.n - Vec3::new(libm::sin(0.3), 0.0, libm::cos(0.3))).length() < 1e-12);
        assert!(w.lat.n.dot(w.long.n).abs() < 1e-12 && w.lat.n.dot(Vec3::Y).abs() < 1e-12);
        assert!(w.lat.n.x > 0.0, "lateral axis points to the wheel's left");
        assert!((w.separation - (0.2 - 0.32)).abs() < 1e-15);
        // n·K n ≥ 1/m for every row (eq. 4, corrected sign).
        for r in [w.normal, w.long, w.lat] {
            assert!(r.inv_mass >= 1.0 / 1000.0);
        }
    }
}
