//! Stage 5, solve: warm start, iterate the rows (default, pacejka) or apply eq. 5–8 once per
//! wheel (paper), and store the impulses for the next step's warm start.

use super::drivetrain::Command;
use super::rows::{AntiRoll, CornerRows, LongBlock, LongKind, WheelRows};
use super::state::{Impulse, WheelState};
use super::Assists;
use crate::body::RigidBody;
use crate::math::clamp;
use crate::settings::{Contact, VehicleSettings};
use crate::solver::{regularised, solve_contact, Softness};
use crate::wall::{LateralInput, LateralTyre};

/// Chassis corners and rigid wheels are stiff springs of at most this frequency (Hz).
const CONTACT_HERTZ: f64 = 60.0;

/// Softness of the chassis-corner and rigid-wheel contacts: a stiff spring (at most
/// [`CONTACT_HERTZ`], at most half the step rate), critically damped. One body against static
/// ground needs none of the heavy damping that stacking does, and a stiffer contact lets a
/// bottoming car dig in less.
fn contact_softness(dt: f64) -> Softness {
    Softness::new((0.5 / dt).min(CONTACT_HERTZ), 1.0, dt)
}

/// The ground rows of one wheel: suspension spring or rigid non-penetration.
fn solve_normal(
    contact: Contact,
    w: &mut WheelRows,
    body: &mut RigidBody,
    soft: &Softness,
    dt: f64,
) {
    w.acc.normal = match contact {
        Contact::Suspension => w.spring.solve(&w.normal, body, w.acc.normal),
        Contact::Rigid => solve_contact(&w.normal, body, w.separation, soft, dt, w.acc.normal),
    };
}

/// The chassis corners: non-penetration, and Coulomb friction clamped to the disk
/// |λ_t| ≤ μ λ_n.
fn solve_corners(
    corners: &mut [Option<CornerRows>; 8],
    body: &mut RigidBody,
    soft: &Softness,
    dt: f64,
) -> f64 {
    let mut most: f64 = 0.0;
    for k in corners.iter_mut().flatten() {
        let before = k.acc_normal;
        k.acc_normal = solve_contact(&k.normal, body, k.separation, soft, dt, k.acc_normal);
        most = most.max(libm::fabs(k.acc_normal - before));
        let limit = k.friction * k.acc_normal;
        let [t1, t2] = k.acc_tangent;
        let d1 = -k.t1.mass * k.t1.velocity(body);
        let d2 = -k.t2.mass * k.t2.velocity(body);
        let (mut a1, mut a2) = (t1 + d1, t2 + d2);
        let m = f64::sqrt(a1 * a1 + a2 * a2);
        if m > limit {
            let sc = if m > 0.0 { limit / m } else { 0.0 };
            a1 *= sc;
            a2 *= sc;
        }
        k.t1.apply(body, a1 - t1);
        k.t2.apply(body, a2 - t2);
        k.acc_tangent = [a1, a2];
        most = most.max(libm::fabs(a1 - t1)).max(libm::fabs(a2 - t2));
    }
    most
}

/// The anti-roll bars: each a two-point implicit spring, bounded so that it never pulls a
/// wheel's contact off the ground (its share never exceeds the spring's push there).
fn solve_anti_roll(
    bars: &mut [Option<AntiRoll>; 2],
    wheels: &mut [Option<WheelRows>; 4],
    body: &mut RigidBody,
) -> f64 {
    let mut most: f64 = 0.0;
    for bar in bars.iter_mut().flatten() {
        let (Some(wa), Some(wb)) = (&wheels[bar.a], &wheels[bar.b]) else {
            continue;
        };
        let v = wa.normal.velocity(body) - wb.normal.velocity(body);
        let sp = &bar.spring;
        let delta = -(sp.h * v + sp.position_impulse + bar.acc) / (sp.h * bar.inv_mass + 1.0);
        most = most.max(move_bar(bar, bar.acc + delta, wheels, body));
    }
    most
}

/// Move `bar`'s impulse to `target` (N·s), within `[−N_a, N_b]` (the wheels' ground impulses,
/// so that it never pulls a contact off the ground), applying the change to the body and
/// writing each wheel's share; returns the size of the change.
#[inline(always)]
fn move_bar(
    bar: &mut AntiRoll,
    target: f64,
    wheels: &mut [Option<WheelRows>; 4],
    body: &mut RigidBody,
) -> f64 {
    let (Some(wa), Some(wb)) = (&wheels[bar.a], &wheels[bar.b]) else {
        return 0.0;
    };
    let new = clamp(target, -wa.acc.normal, wb.acc.normal);
    let d = new - bar.acc;
    wa.normal.apply(body, d);
    wb.normal.apply(body, -d);
    bar.acc = new;
    for (i, share) in [(bar.a, new), (bar.b, -new)] {
        if let Some(w) = &mut wheels[i] {
            w.anti_roll = share;
        }
    }
    libm::fabs(d)
}

/// The friction limit μ_s N of a wheel this iteration (N·s), or infinite without one.
fn friction_limit(s: &VehicleSettings, w: &WheelRows) -> f64 {
    if s.tyre.friction_limit {
        w.friction * w.load_impulse()
    } else {
        f64::INFINITY
    }
}

/// Apply row `p`'s impulse change `d` to the body (tyre rows) and the rotating parts.
// The rotating parts index the Jacobian and the inverse inertia together.
#[allow(clippy::needless_range_loop)]
fn apply_long(
    lb: &LongBlock,
    p: usize,
    d: f64,
    wheels: &[Option<WheelRows>; 4],
    body: &mut RigidBody,
    spin: &mut [f64; 5],
) {
    if let LongKind::Tyre(i) = lb.kind[p] {
        if let Some(w) = &wheels[i] {
            w.long.apply(body, d);
        }
    }
    for k in 0..5 {
        spin[k] += lb.rot[p][k] * lb.inv_inertia[k] * d;
    }
}

/// One exact solve of the longitudinal block with this iteration's bounds: friction circle and
/// the tyres' softness from the present loads, rolling resistance.
#[allow(clippy::needless_range_loop)]
fn solve_long(
    s: &VehicleSettings,
    lb: &mut LongBlock,
    wheels: &mut [Option<WheelRows>; 4],
    body: &mut RigidBody,
    spin: &mut [f64; 5],
    order: &[usize; 4],
) -> f64 {
    let r = s.body.wheel_radius;
    for p in 0..lb.solver.n {
        let mut v = 0.0;
        for k in 0..5 {
            v += lb.rot[p][k] * spin[k];
        }
        let (mut lo, mut hi, mut gamma, mut bias) = (f64::NEG_INFINITY, f64::INFINITY, 0.0, 0.0);
        match lb.kind[p] {
            LongKind::Tyre(i) => {
                let w = wheels[i].as_ref().expect("tyre row of a wheel in contact");
                v += w.long.velocity(body);
                let bound;
                (gamma, bound) = tyre_row(s, w);
                (lo, hi) = (-bound, bound);
            }
            LongKind::Brake(i) => {
                let load = wheels[i].map_or(0.0, |w| w.load_impulse());
                let cap = lb.brake_cap[p] + s.tyre.rolling_resistance * load * r;
                bias = -lb.target[p];
                (lo, hi) = if !lb.one_sided[p] {
                    (-cap, cap)
                } else if lb.target[p] >= 0.0 {
                    (-cap, 0.0)
                } else {
                    (0.0, cap)
                };
            }
            LongKind::Clutch => (lo, hi) = (-lb.clutch_cap, lb.clutch_cap),
            LongKind::Engine => {
                bias = -lb.target[p];
                (lo, hi) = (0.0, lb.brake_cap[p]);
            }
            LongKind::Lock(_) => {
                let m = lb.lock_bound[p];
                if m.is_finite() {
                    (lo, hi) = (-m, m);
                }
            }
        }
        let sv = &mut lb.solver;
        sv.velocity[p] = v;
        sv.bias[p] = bias;
        sv.gamma[p] = gamma;
        sv.lo[p] = lo;
        sv.hi[p] = hi;
    }
    let delta = lb.solver.solve();
    let mut most: f64 = 0.0;
    for (p, &d) in delta.iter().enumerate().take(lb.solver.n) {
        apply_long(lb, p, d, wheels, body, spin);
        most = most.max(libm::fabs(d));
    }
    for (i, w) in wheels.iter_mut().enumerate() {
        if let (Some(w), Some(p)) = (w, lb.tyre[i]) {
            w.acc.longitudinal = lb.solver.acc[p];
        }
    }
    most.max(single_tyres(s, lb, wheels, body, spin, order))
}

/// The tyre rows outside the block (wheels that no other row turns), each solved exactly on
/// its own as the block would a row of its own: the new impulse `(A λ − v)/(A + γ)` in the
/// friction bounds, with `A = n·K n + r²/I_w` and the tyre's softness γ (eq. 18). Returns the
/// largest change.
fn single_tyres(
    s: &VehicleSettings,
    lb: &LongBlock,
    wheels: &mut [Option<WheelRows>; 4],
    body: &mut RigidBody,
    spin: &mut [f64; 5],
    order: &[usize; 4],
) -> f64 {
    let r = s.body.wheel_radius;
    let mut most: f64 = 0.0;
    for &i in order {
        let (Some(w), true) = (&mut wheels[i], lb.single[i]) else {
            continue;
        };
        let inv_inertia = lb.inv_inertia[1 + i];
        let v = w.long.velocity(body) - r * spin[1 + i];
        let (gamma, bound) = tyre_row(s, w);
        let a = w.long.inv_mass + r * r * inv_inertia;
        let acc = w.acc.longitudinal;
        let new = single_row(v, a, gamma, acc, bound);
        let d = new - acc;
        w.long.apply(body, d);
        spin[1 + i] -= r * inv_inertia * d;
        w.acc.longitudinal = new;
        most = most.max(libm::fabs(d));
    }
    most
}

/// Default and Pacejka: warm start (last step's wheel impulses; the anti-roll bars from their
/// spring's static impulse), then sequential impulses with accumulated clamping. Per
/// iteration: chassis corners; each wheel's ground row; the anti-roll bars; the longitudinal
/// block (tyres, brakes, clutch, differentials, solved together exactly); each wheel's lateral
/// tyre within what the friction circle |J| ≤ μ_s N leaves, an axle's two soft walls solved
/// together exactly ([`lateral_pair`]; the Magic Formula's rows one after the other). Once a
/// tyre slides, its friction is shared between the two directions as its sliding velocity is
/// (Coulomb).
#[allow(clippy::too_many_arguments)]
pub(crate) fn iterated(
    s: &VehicleSettings,
    lateral: &LateralTyre,
    body: &mut RigidBody,
    states: &mut [WheelState; 4],
    spin: &mut [f64; 5],
    wheels: &mut [Option<WheelRows>; 4],
    bars: &mut [Option<AntiRoll>; 2],
    lb: &mut LongBlock,
    corners: &mut [Option<CornerRows>; 8],
    dt: f64,
) {
    let soft = contact_softness(dt);
    let r = s.body.wheel_radius;
    let converged = CONVERGED * body.mass * crate::ground::STANDARD_GRAVITY * dt;
    if s.solver.warm_start {
        for (i, (w, st)) in wheels.iter_mut().zip(states.iter()).enumerate() {
            let Some(w) = w else { continue };
            w.acc = st.impulse;
            w.normal.apply(body, w.acc.normal);
            w.lat.apply(body, w.acc.lateral);
            // Every wheel on the ground has a tyre row, in the block or single.
            if let Some(p) = lb.tyre[i] {
                lb.solver.acc[p] = w.acc.longitudinal;
            }
            w.long.apply(body, w.acc.longitudinal);
            spin[1 + i] -= r * lb.inv_inertia[1 + i] * w.acc.longitudinal;
        }
        // The bars start from their spring's static impulse `−Δt k C` (they keep no impulse
        // between steps): started at 0, the wheels' ground rows had to take up the roll
        // moment again in the second iteration.
        for bar in bars.iter_mut().flatten() {
            move_bar(bar, -bar.spring.position_impulse, wheels, body);
        }
    }
    // Each axle's two lateral rows act on the body through nearly the same Jacobian; their
    // coupling A₁₂ = n₁·n₂/m + (r₁×n₁)·I⁻¹(r₂×n₂) (1/kg) is fixed for the step.
    let pairs = [0, 2].map(|a| match (&wheels[a], &wheels[a + 1]) {
        (Some(l), Some(r)) => Some(l.lat.n.dot(r.lat.n) / body.mass + l.lat.rn.dot(r.lat.angular)),
        _ => None,
    });
    for it in 0..s.solver.solver_iterations {
        // Left before right on even iterations, right before left on odd ones, so that the
        // sequential solve of a symmetric car stays symmetric.
        let order = if it % 2 == 0 {
            [0, 1, 2, 3]
        } else {
            [1, 0, 3, 2]
        };
        let mut most = solve_corners(corners, body, &soft, dt);
        for &i in &order {
            if let Some(w) = &mut wheels[i] {
                let before = w.acc.normal;
                solve_normal(s.suspension.contact, w, body, &soft, dt);
                most = most.max(libm::fabs(w.acc.normal - before));
            }
        }
        most = most.max(solve_anti_roll(bars, wheels, body));
        most = most.max(solve_long(s, lb, wheels, body, spin, &order));
        for (axle, coupling) in pairs.iter().enumerate() {
            let ids = [order[2 * axle], order[2 * axle + 1]];
            let pair = coupling.and_then(|a12| {
                let (mut g, mut c, mut acc, mut bound) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
                for k in 0..2 {
                    let w = wheels[2 * axle + k].as_ref()?;
                    let f = lateral.fraction(&lateral_input(w, body, dt))?;
                    let m = w.lat.mass;
                    let v = w.lat.velocity(body);
                    acc[k] = w.acc.lateral;
                    g[k] = -f * m * v - (1.0 - f) * acc[k];
                    c[k] = f * m * a12;
                    bound[k] = lateral_limit(s, w);
                }
                lateral_pair(g, c, acc, bound)
            });
            if let Some(x) = pair {
                for &i in &ids {
                    let k = i - 2 * axle;
                    let w = wheels[i].as_mut().expect("a pair's wheels touch");
                    w.lat.apply(body, x[k] - w.acc.lateral);
                    most = most.max(libm::fabs(x[k] - w.acc.lateral));
                    w.acc.lateral = x[k];
                }
                for k in 0..2 {
                    let w = wheels[2 * axle + k]
                        .as_mut()
                        .expect("a pair's wheels touch");
                    coulomb_share(s, w, body, spin[1 + 2 * axle + k]);
                }
                continue;
            }
            for &i in &ids {
                let Some(w) = &mut wheels[i] else { continue };
                let limit = lateral_limit(s, w);
                let lat = clamp(lateral.impulse(&lateral_input(w, body, dt)), -limit, limit);
                w.lat.apply(body, lat - w.acc.lateral);
                most = most.max(libm::fabs(lat - w.acc.lateral));
                w.acc.lateral = lat;
                coulomb_share(s, w, body, spin[1 + i]);
            }
        }
        // Converged: no row's impulse moved by more than CONVERGED of the car's weight over
        // the step (a deterministic test: the same inputs stop at the same iteration).
        if it >= 1 && most < converged {
            break;
        }
    }
    for (w, st) in wheels.iter().zip(states.iter_mut()) {
        st.impulse = w.map_or(Impulse::default(), |w| w.acc);
    }
}

/// What wheel `w`'s lateral law reads this iteration.
fn lateral_input(w: &WheelRows, body: &RigidBody, dt: f64) -> LateralInput {
    LateralInput {
        accumulated: w.acc.lateral,
        v_lat: w.lat.velocity(body),
        v_long: w.v_long,
        mass: w.lat.mass,
        inv_mass: w.lat.inv_mass,
        load: w.load_impulse() / dt,
        friction: w.friction,
        dt,
    }
}

/// The most lateral impulse (N·s) that the friction circle |J| ≤ μ_s N leaves wheel `w` beside
/// its longitudinal impulse this iteration.
fn lateral_limit(s: &VehicleSettings, w: &WheelRows) -> f64 {
    let limit = friction_limit(s, w);
    let long = w.acc.longitudinal;
    let room = limit * limit - long * long;
    if room > 0.0 {
        f64::sqrt(room)
    } else {
        0.0
    }
}

/// Coulomb: once wheel `w` slides (its impulse at the friction circle), its force opposes its
/// sliding velocity, so the share of the limit its longitudinal row may use is the share of
/// the sliding speed along the rolling direction. `spin`: the wheel's angular velocity (rad/s).
fn coulomb_share(s: &VehicleSettings, w: &mut WheelRows, body: &RigidBody, spin: f64) {
    let limit = friction_limit(s, w);
    let (long, lat) = (w.acc.longitudinal, w.acc.lateral);
    w.long_share = 1.0;
    if limit.is_finite() && long * long + lat * lat >= SLIDING_SHARE * limit * limit {
        let sx = w.long.velocity(body) - s.body.wheel_radius * spin;
        let sy = w.lat.velocity(body);
        let slide = f64::sqrt(sx * sx + sy * sy);
        if slide > 1e-9 {
            w.long_share = libm::fabs(sx) / slide;
        }
    }
}

/// One axle's two soft lateral walls solved together, exactly. Side by side, the two rows move
/// the body almost alike (the same lateral direction, the same yaw arm), so solved one after
/// the other they converge by only a factor `c₁c₂` per iteration, near 1 for stiff walls.
/// Each row alone would change its impulse by `g_k`; together the changes Δ solve
/// `Δ₁ + c₁ Δ₂ = g₁`, `c₂ Δ₁ + Δ₂ = g₂` (`c_k = f_k m_k A₁₂`; the rows' equations scaled by
/// `f_k m_k` > 0 of the symmetric positive definite `A + Γ`) with the new impulses
/// `acc + Δ` in `[−bound, bound]`: a two-row box LCP, solved by trying the free solution, then
/// each row held at either bound with the other at its best (and clamped), keeping the first that
/// satisfies the complementarity conditions. `None` where the pair is nearly one constraint
/// twice (`1 − c₁c₂` ≤ 1e-6: rigid walls on an axle whose rows coincide), for the rows to be
/// solved one after the other.
fn lateral_pair(g: [f64; 2], c: [f64; 2], acc: [f64; 2], bound: [f64; 2]) -> Option<[f64; 2]> {
    let det = 1.0 - c[0] * c[1];
    if det.is_nan() || det <= PAIR_MIN_DET {
        return None;
    }
    let d = [(g[0] - c[0] * g[1]) / det, (g[1] - c[1] * g[0]) / det];
    let x = [acc[0] + d[0], acc[1] + d[1]];
    if libm::fabs(x[0]) <= bound[0] && libm::fabs(x[1]) <= bound[1] {
        return Some(x);
    }
    for i in 0..2 {
        let j = 1 - i;
        if !bound[i].is_finite() {
            continue;
        }
        for side in [1.0, -1.0] {
            let xi = side * bound[i];
            let di = xi - acc[i];
            let free = acc[j] + g[j] - c[j] * di;
            let xj = clamp(free, -bound[j], bound[j]);
            // Complementarity: the held row's residual is ≤ 0 at its upper bound and ≥ 0 at
            // its lower one (the other row's holds by its clamp: its residual is xj − free).
            if side * (di + c[i] * (xj - acc[j]) - g[i]) > 0.0 {
                continue;
            }
            let mut out = [0.0; 2];
            out[i] = xi;
            out[j] = xj;
            return Some(out);
        }
    }
    None
}

/// A tyre row's softness γ this iteration (eq. 18: `1/(c Δt)` with `c = c_κ F_z / |v_x|`; 0
/// without load) and its friction bound (N·s): the friction limit, or once the tyre slides the
/// share of it along the sliding direction.
fn tyre_row(s: &VehicleSettings, w: &WheelRows) -> (f64, f64) {
    let n = w.load_impulse();
    let gamma = if n > 0.0 {
        libm::fabs(w.v_long) / (s.tyre.longitudinal_stiffness * n + SOFT_TYRE_FLOOR)
    } else {
        0.0
    };
    (gamma, friction_limit(s, w) * w.long_share)
}

/// One row alone, as [`crate::solver::Block`] solves a block of one row: velocity `v` (m/s),
/// `A = n·K n` (1/kg, with the block's regularisation), softness `gamma`, accumulated impulse
/// `acc` (N·s); the new impulse zeroes `v + A (λ' − λ) + γ λ'` within `[−bound, bound]`.
fn single_row(v: f64, a: f64, gamma: f64, acc: f64, bound: f64) -> f64 {
    clamp((a * acc - v) / regularised(a, gamma), -bound, bound)
}

/// Added to a tyre row's `c_κ N` (N·s) where the softness divides by it: far below the rounding
/// of any load that holds an impulse (the sum is `c_κ N` itself, bit for bit, above about
/// 1e-274), it keeps `|v_x| / (c_κ N)` a number where the product underflows to 0 (0/0, found
/// by the `step` fuzz target) and for any speed a state may hold; `γ λ` stays at most
/// `μ |v_x| / c_κ`.
const SOFT_TYRE_FLOOR: f64 = 1e-290;

/// Below this `1 − c₁c₂` an axle's lateral rows are solved one after the other.
const PAIR_MIN_DET: f64 = 1e-6;

/// Each wheel's mean drive torque (from the clutch and the differential locks) and brake
/// torque over the substep (N·m), and which assists held a wheel: the anti-lock brakes when a
/// braked wheel's row stopped short of its full torque, traction control when its brake row
/// braked a driven wheel.
pub(crate) fn wheel_torques(lb: &LongBlock, cmd: &Command, dt: f64) -> ([(f64, f64); 4], Assists) {
    let mut out = [(0.0, 0.0); 4];
    let mut assists = Assists::default();
    for p in 0..lb.solver.n {
        let acc = lb.solver.acc[p];
        match lb.kind[p] {
            LongKind::Clutch | LongKind::Lock(_) => {
                for (i, t) in out.iter_mut().enumerate() {
                    t.0 += lb.rot[p][1 + i] * acc / dt;
                }
            }
            LongKind::Brake(i) => {
                out[i].1 = libm::fabs(acc) / dt;
                if lb.one_sided[p] {
                    let held_back = libm::fabs(acc) < 0.999 * lb.brake_cap[p];
                    if cmd.brake[i] > 0.0 {
                        assists.abs |= held_back;
                    } else {
                        assists.tcs |= acc != 0.0;
                    }
                }
            }
            LongKind::Tyre(_) | LongKind::Engine => {}
        }
    }
    (out, assists)
}

/// The iterations stop once no row's impulse changed by more than this share of the car's
/// weight over the step (m g Δt) in one iteration, after at least two.
pub(crate) const CONVERGED: f64 = 1e-5;

/// A tyre whose combined impulse reaches this share of the friction limit squared slides.
const SLIDING_SHARE: f64 = 0.998;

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
pub(crate) fn paper(
    s: &VehicleSettings,
    lateral: &LateralTyre,
    body: &mut RigidBody,
    states: &mut [WheelState; 4],
    wheels: &mut [Option<WheelRows>; 4],
    corners: &mut [Option<CornerRows>; 8],
    dt: f64,
) {
    let soft = contact_softness(dt);
    // The ground rows are not part of eq. 5–8: warm-start them like the default solve, so
    // four rigid wheels (a statically indeterminate support) keep a steady load split
    // instead of jumping between diagonal pairs.
    if s.solver.warm_start {
        for (w, st) in wheels.iter_mut().zip(states.iter()) {
            let Some(w) = w else { continue };
            w.acc.normal = st.impulse.normal;
            w.normal.apply(body, w.acc.normal);
        }
    }
    for _ in 0..s.solver.solver_iterations {
        solve_corners(corners, body, &soft, dt);
        for w in wheels.iter_mut().flatten() {
            solve_normal(s.suspension.contact, w, body, &soft, dt);
        }
    }
    let rr = s.tyre.rolling_resistance;
    let start = *body;
    let pass = |order: [usize; 4], wheels: &[Option<WheelRows>; 4]| {
        let mut body = start;
        let mut imp = [[0.0; 2]; 4];
        // Longitudinal first (engine along the heading, brake and rolling friction that
        // never reverse), so that the walls of a symmetric car see symmetric velocities.
        for &i in &order {
            let Some(w) = &wheels[i] else { continue };
            let bound = w.brake + rr * w.acc.normal;
            let stop = -w.long.mass * w.long.velocity(&body);
            imp[i][0] = w.drive + clamp(stop, -bound, bound);
            w.long.apply(&mut body, imp[i][0]);
        }
        for &i in &order {
            let Some(w) = &wheels[i] else { continue };
            imp[i][1] = lateral.impulse(&LateralInput {
                accumulated: 0.0,
                v_lat: w.lat.velocity(&body),
                v_long: 0.0,
                mass: w.lat.mass,
                inv_mass: w.lat.inv_mass,
                load: 0.0,
                friction: w.friction,
                dt,
            });
            w.lat.apply(&mut body, imp[i][1]);
        }
        imp
    };
    let a = pass([0, 1, 2, 3], wheels);
    let b = pass([1, 0, 3, 2], wheels);
    for (i, w) in wheels.iter_mut().enumerate() {
        let Some(w) = w else { continue };
        w.acc.longitudinal = 0.5 * (a[i][0] + b[i][0]);
        w.acc.lateral = 0.5 * (a[i][1] + b[i][1]);
        w.long.apply(body, w.acc.longitudinal);
        w.lat.apply(body, w.acc.lateral);
    }
    // The unbounded walls can spin a rolling car into the ground after the contacts were
    // solved: solve the chassis contacts once more so the step ends non-penetrating.
    for _ in 0..s.solver.solver_iterations {
        solve_corners(corners, body, &soft, dt);
    }
    for (w, st) in wheels.iter().zip(states.iter_mut()) {
        st.impulse = Impulse {
            normal: w.map_or(0.0, |w| w.acc.normal),
            ..Impulse::default()
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wheel whose load impulse is four of the smallest `f64`s, on the softest tyre allowed
    /// (c_κ = 0.1): `c_κ N` underflows to 0, and the softness `|v_x| / (c_κ N)` was 0/0 at rest
    /// and infinite rolling (found by the `step` fuzz target). With 1e-290 added to the product
    /// it is a number, and so is γ times the row's bound.
    #[test]
    fn a_tyre_row_whose_c_k_n_underflows_has_a_softness() {
        let mut s = VehicleSettings::bmw320i();
        s.tyre.longitudinal_stiffness = 0.1;
        let n = 4.0 * f64::from_bits(1);
        assert_eq!(s.tyre.longitudinal_stiffness * n, 0.0);
        for v_long in [0.0, 20.0, -1e8] {
            let w = WheelRows {
                normal: crate::solver::Row::default(),
                long: crate::solver::Row::default(),
                lat: crate::solver::Row::default(),
                spring: crate::solver::Spring {
                    h: 0.0,
                    position_impulse: 0.0,
                    max_impulse: 0.0,
                },
                separation: 0.0,
                friction: 1.0,
                v_long,
                drive: 0.0,
                brake: 0.0,
                anti_roll: 0.0,
                long_share: 1.0,
                acc: Impulse {
                    normal: n,
                    ..Default::default()
                },
            };
            let (gamma, bound) = tyre_row(&s, &w);
            assert!(
                gamma.is_finite() && gamma >= 0.0,
                "{v_long} m/s: γ = {gamma}"
            );
            assert!(
                (gamma * bound).is_finite(),
                "{v_long} m/s: γ {gamma}, bound {bound}"
            );
        }
    }

    /// The same two-row box LCP solved by projected Gauss–Seidel, one row after the other, for
    /// as many sweeps as it takes: it converges by `c₁c₂` a sweep to the unique solution.
    fn gauss_seidel(g: [f64; 2], c: [f64; 2], acc: [f64; 2], bound: [f64; 2]) -> [f64; 2] {
        let mut x = acc;
        for _ in 0..5_000 {
            for i in 0..2 {
                let j = 1 - i;
                x[i] = clamp(acc[i] + g[i] - c[i] * (x[j] - acc[j]), -bound[i], bound[i]);
            }
        }
        x
    }

    /// An axle's pair, solved in closed form, lands where row-by-row iteration ends after
    /// thousands of sweeps: free, one row at its friction limit, both at theirs, a wheel
    /// without load (bound 0) and one without a friction limit (bound ∞), for 2,000 random
    /// pairs with `c₁c₂` up to 0.99 (two stiff walls side by side).
    #[test]
    fn lateral_pair_is_the_box_lcp_that_row_by_row_iteration_converges_to() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = |lo: f64, hi: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            lo + (hi - lo) * (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut held = 0;
        for case in 0..2_000 {
            let sign = if case % 2 == 0 { 1.0 } else { -1.0 };
            let c1 = uniform(0.0, 0.995);
            let c = [sign * c1, sign * uniform(0.0, 0.99 / c1.max(0.99))];
            let g = [uniform(-2.0, 2.0), uniform(-2.0, 2.0)];
            let acc = [uniform(-1.0, 1.0), uniform(-1.0, 1.0)];
            let bound = [0, 1].map(|k| match (case + k) % 7 {
                0 => 0.0,
                1 => f64::INFINITY,
                _ => uniform(0.0, 1.5),
            });
            let x = lateral_pair(g, c, acc, bound).expect("well-posed pair");
            let reference = gauss_seidel(g, c, acc, bound);
            for k in 0..2 {
                assert!(
                    libm::fabs(x[k] - reference[k]) < 1e-9,
                    "case {case}: {x:?} against {reference:?} (g {g:?}, c {c:?}, acc {acc:?}, bound {bound:?})"
                );
                assert!(libm::fabs(x[k]) <= bound[k]);
                if libm::fabs(x[k]) == bound[k] {
                    held += 1;
                }
            }
        }
        // The cases reach the bounds often enough to test the held-row branches.
        assert!(held > 1_000, "{held} rows at a bound");
    }

    /// A tyre row solved on its own lands where the block puts a block of that one row, free
    /// or at either friction bound.
    #[test]
    fn a_single_tyre_row_is_a_block_of_one() {
        for (v, gamma, acc, bound) in [
            (0.8, 0.0, 0.0, 50.0),
            (-0.3, 2e-3, 1.5, 50.0),
            (4.0, 1e-3, 0.2, 2.0),
            (-4.0, 1e-3, -0.2, 2.0),
            (0.5, 0.0, 0.0, 0.0),
        ] {
            let a = 0.06;
            let mut b = crate::solver::Block {
                n: 1,
                ..Default::default()
            };
            b.a[0] = a;
            b.velocity[0] = v;
            b.gamma[0] = gamma;
            b.acc[0] = acc;
            (b.lo[0], b.hi[0]) = (-bound, bound);
            b.solve();
            let single = single_row(v, a, gamma, acc, bound);
            assert!(
                libm::fabs(single - b.acc[0]) <= 1e-12 * (1.0 + libm::fabs(single)),
                "v {v}: {single} against the block's {}",
                b.acc[0]
            );
        }
    }

    /// Two rows that coincide with rigid walls (`c₁c₂` = 1) have no unique split: the pair
    /// declines and the rows are solved one after the other.
    #[test]
    fn coinciding_stiff_walls_are_left_to_the_row_by_row_solve() {
        assert!(lateral_pair([1.0, 1.0], [1.0, 1.0], [0.0; 2], [10.0; 2]).is_none());
        assert!(lateral_pair([1.0, 1.0], [0.999, 0.999], [0.0; 2], [10.0; 2]).is_some());
    }
}
