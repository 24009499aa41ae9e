//! Velocity constraints on the car body: one row per direction, solved by sequential impulses.
//!
//! A row at world offset `r` from the centre of mass along unit `n` has relative velocity
//! `Ċ = v·n + ω·(r × n) − v_g·n` and effective mass `m_eff = 1/(n·K n)` (eq. 4, corrected
//! sign). The body is the only dynamic body of the solve: the ground's K is taken as zero and
//! its velocity `v_g` at the contact (zero for static ground, a moving platform's otherwise) as
//! given for the step, so a row stores just what applying an impulse needs: `n`, `r × n`,
//! `I_w⁻¹ (r × n)` and `v_g·n`.

use crate::body::RigidBody;
use crate::math::{Mat3, Vec3};

#[derive(Clone, Copy, Debug, Default)]
pub struct Row {
    pub n: Vec3,
    pub rn: Vec3,
    pub angular: Vec3,
    /// `1 / (n·K n)` (kg).
    pub mass: f64,
    /// `n·K n` (1/kg).
    pub inv_mass: f64,
    /// The ground's velocity along the row, `v_g·n` (m/s); 0 for static ground.
    pub ground: f64,
}

impl Row {
    pub fn new(body: &RigidBody, inv_inertia_ws: &Mat3, point_ws: Vec3, n: Vec3) -> Row {
        let rn = (point_ws - body.position_ws).cross(n);
        let angular = inv_inertia_ws.mul_vec(rn);
        let inv_mass = 1.0 / body.mass + rn.dot(angular);
        Row {
            n,
            rn,
            angular,
            mass: 1.0 / inv_mass,
            inv_mass,
            ground: 0.0,
        }
    }

    /// The same row against ground moving at `v_ground_ws` (m/s) at the contact point.
    pub fn relative_to(self, v_ground_ws: Vec3) -> Row {
        Row {
            ground: v_ground_ws.dot(self.n),
            ..self
        }
    }

    /// The point's velocity along the row relative to the ground (m/s).
    #[inline]
    pub fn velocity(&self, body: &RigidBody) -> f64 {
        body.velocity_ws.dot(self.n) + body.angular_velocity_ws.dot(self.rn) - self.ground
    }

    /// Apply impulse `lambda` (N·s) along the row.
    #[inline]
    pub fn apply(&self, body: &mut RigidBody, lambda: f64) {
        body.velocity_ws += self.n * (lambda / body.mass);
        body.angular_velocity_ws += self.angular * lambda;
    }
}

/// Softness of a contact that corrects penetration (Box2D v3's `b2Softness`): a stiff, heavily
/// damped spring of `hertz` and damping ratio `zeta`, expressed relative to the row's mass so
/// that it behaves the same for any mass.
#[derive(Clone, Copy, Debug)]
pub struct Softness {
    pub bias_rate: f64,
    pub mass_scale: f64,
    pub impulse_scale: f64,
}

impl Softness {
    pub fn new(hertz: f64, zeta: f64, dt: f64) -> Softness {
        let omega = 2.0 * core::f64::consts::PI * hertz;
        let a1 = 2.0 * zeta + dt * omega;
        let a2 = dt * omega * a1;
        let a3 = 1.0 / (1.0 + a2);
        Softness {
            bias_rate: omega / a1,
            mass_scale: a2 * a3,
            impulse_scale: a3,
        }
    }
}

/// Largest speed (m/s) at which contacts push a penetrating body out.
pub const MAX_PUSHOUT: f64 = 3.0;

/// One iteration of a non-penetration row (eq. 3 with ε = 0 against static ground), with
/// separation `sep` (m, negative when penetrating) and accumulated impulse `acc` (N·s, ≥ 0).
/// A positive separation is speculative: the row only stops the body closing the gap in this
/// step. Returns the new accumulated impulse.
#[inline]
pub fn solve_contact(
    row: &Row,
    body: &mut RigidBody,
    sep: f64,
    soft: &Softness,
    dt: f64,
    acc: f64,
) -> f64 {
    let vn = row.velocity(body);
    let (bias, mass_scale, impulse_scale) = if sep > 0.0 {
        (sep / dt, 1.0, 0.0)
    } else {
        let b = soft.bias_rate * sep;
        (
            if b > -MAX_PUSHOUT { b } else { -MAX_PUSHOUT },
            soft.mass_scale,
            soft.impulse_scale,
        )
    };
    let delta = -row.mass * mass_scale * (vn + bias) - impulse_scale * acc;
    let new = (acc + delta).max(0.0);
    row.apply(body, new - acc);
    new
}

/// An implicit spring-damper along a row (stiffness `k` N/m, damping `c` N·s/m), pushing only:
/// with position error `C = s − L0` (m, negative when compressed) the converged impulse is
/// `λ = −dt (k (C + dt Ċ₂) + c Ċ₂)` with `Ċ₂` the velocity after the impulse (implicit Euler,
/// stable at any step). Per iteration this is Catto's soft constraint with physical k and c,
/// `Δλ = −(Ċ + bias + γ λ) / (n·Kn + γ)` with `γ = 1/h`, `h = dt (dt k + c)`,
/// `bias = k C / (dt k + c)`, written multiplied through by `h`:
/// `Δλ = −(h Ċ + dt k C + λ) / (h n·Kn + 1)`, which stays finite for any dt > 0 (γ overflows
/// for dt near 1e-160: the fuzzer found that with zero damping).
///
/// The force is capped at `max_force` (N), as a real damper's blow-off valve caps it at high
/// shaft speed: without a wheel mass to absorb it, a curb hit at speed would otherwise throw the
/// body upward (a 0.1 m curb at 100 m/s launched the car at 18 m/s before the cap).
#[derive(Clone, Copy, Debug)]
pub struct Spring {
    /// `dt (dt k + c)` (s²·N/m).
    pub h: f64,
    /// `dt k C` (N·s).
    pub position_impulse: f64,
    /// Largest impulse in one step (N·s).
    pub max_impulse: f64,
}

impl Spring {
    pub fn new(k: f64, c: f64, c_err: f64, max_force: f64, dt: f64) -> Spring {
        Spring {
            h: dt * (dt * k + c),
            position_impulse: dt * k * c_err,
            max_impulse: max_force * dt,
        }
    }

    #[inline]
    pub fn solve(&self, row: &Row, body: &mut RigidBody, acc: f64) -> f64 {
        let vn = row.velocity(body);
        let delta = -(self.h * vn + self.position_impulse + acc) / (self.h * row.inv_mass + 1.0);
        let new = (acc + delta).clamp(0.0, self.max_impulse);
        row.apply(body, new - acc);
        new
    }
}

/// Most rows a [`Block`] holds: four tyres, four brakes, the clutch, three differential locks
/// and the engine at its rev limiter.
pub const BLOCK_ROWS: usize = 13;

/// Free rows up to which a block's factorisation uses storage of this size.
const SMALL_FREE: usize = 6;

/// Where a block row's impulse sits: free, or held at its lower or upper bound.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Bound {
    #[default]
    Free,
    Lower,
    Upper,
}

/// A small set of coupled rows solved together, exactly: the wheels' longitudinal rows and the
/// drivetrain's, whose light wheels sit between heavy things (engine, body) and so converge
/// badly one row at a time (docs/model.md §6).
///
/// With `A` the rows' coupling matrix (`A_rs` = the change of row r's velocity per unit impulse
/// on row s), row velocities `v`, biases `b`, softness `γ`, accumulated impulses `λ` and bounds
/// `[lo, hi]`, [`Block::solve`] finds the new impulses `λ'` in the bounds with residual velocity
/// `w = v + A (λ' − λ) + b + γ λ'` zero on free rows, ≥ 0 on rows at `lo` and ≤ 0 on rows at
/// `hi`: a box-bounded linear complementarity problem. With `M = A + Γ` symmetric positive
/// definite it is the convex quadratic programme `min ½ λ'ᵀ M λ' + qᵀ λ'` over the box,
/// `q = v + b − A λ`, which the primal active-set method solves exactly in finitely many steps:
/// from a feasible start, solve the free rows with the held ones fixed (Cholesky); if that
/// leaves the box, step toward it as far as the box allows and hold the row that stops the step;
/// otherwise free the held row whose residual pulls hardest back inside, until none does. It
/// starts from the last solve's bounds, so a step usually needs one or two solves.
#[derive(Clone, Debug)]
pub struct Block {
    pub n: usize,
    /// Row-major `n × n` coupling matrix (only the first `n × n` entries are used).
    pub a: [f64; BLOCK_ROWS * BLOCK_ROWS],
    pub velocity: [f64; BLOCK_ROWS],
    pub bias: [f64; BLOCK_ROWS],
    pub gamma: [f64; BLOCK_ROWS],
    pub lo: [f64; BLOCK_ROWS],
    pub hi: [f64; BLOCK_ROWS],
    pub acc: [f64; BLOCK_ROWS],
    pub bound: [Bound; BLOCK_ROWS],
}

/// Every row of a block is this much compliant, as a share of its own diagonal. Rows can be
/// redundant — two brakes holding their wheels and a limited-slip differential between them
/// ask the same thing three ways — and exactly redundant rows make `M` singular: with 1e-12 the
/// solve amplified rounding enough that a symmetric launch of the sport car still flipped its
/// drive torque between the rear wheels twice in 6 s. 1e-8 leaves a residual velocity of 1e-8
/// of the row's velocity change per impulse (6e-7 rad/s for a brake holding 100 N·m·s on a
/// 1.7 kg·m² wheel) and no flip.
pub const BLOCK_REGULARISATION: f64 = 1e-8;

/// A block row's diagonal `M_rr` from its coupling `A_rr` and softness `γ_r`: `A_rr + γ_r`, with
/// [`BLOCK_REGULARISATION`] of `|A_rr|` and the smallest positive number added.
#[inline]
pub(crate) fn regularised(a: f64, gamma: f64) -> f64 {
    a + (gamma + BLOCK_REGULARISATION * a.abs() + f64::MIN_POSITIVE)
}

impl Block {
    /// No rows; every coupling, velocity and impulse 0, every bound infinite and free.
    pub const EMPTY: Block = Block {
        n: 0,
        a: [0.0; BLOCK_ROWS * BLOCK_ROWS],
        velocity: [0.0; BLOCK_ROWS],
        bias: [0.0; BLOCK_ROWS],
        gamma: [0.0; BLOCK_ROWS],
        lo: [f64::NEG_INFINITY; BLOCK_ROWS],
        hi: [f64::INFINITY; BLOCK_ROWS],
        acc: [0.0; BLOCK_ROWS],
        bound: [Bound::Free; BLOCK_ROWS],
    };
}

impl Default for Block {
    fn default() -> Self {
        Block::EMPTY
    }
}

// Rows index several parallel arrays (bounds, impulses, the matrix) as the math writes them.
#[allow(clippy::needless_range_loop)]
impl Block {
    /// Solve for the change of every row's accumulated impulse; returns `Δλ` (N·s) and leaves
    /// the new impulses in `acc` and the final bounds in `bound`.
    pub fn solve(&mut self) -> [f64; BLOCK_ROWS] {
        // The usual sizes (a car's block usually has two to eight rows) each get a copy, with
        // `n` known when compiled: its loops unrolled, the same arithmetic in the same order.
        match self.n.min(BLOCK_ROWS) {
            1 => self.solve_sized::<1>(),
            2 => self.solve_sized::<2>(),
            3 => self.solve_sized::<3>(),
            4 => self.solve_sized::<4>(),
            5 => self.solve_sized::<5>(),
            6 => self.solve_sized::<6>(),
            7 => self.solve_sized::<7>(),
            8 => self.solve_sized::<8>(),
            _ => self.solve_sized::<BLOCK_ROWS>(),
        }
    }

    /// [`Block::solve`] for `n = N` rows, or for any `n` where `N` is [`BLOCK_ROWS`].
    #[inline(always)]
    fn solve_sized<const N: usize>(&mut self) -> [f64; BLOCK_ROWS] {
        let n = sized::<N>(self.n);
        // M = A + Γ (+ the regularisation): A off the diagonal, `diag` on it; q = v + b − A λ.
        let mut diag = [0.0; BLOCK_ROWS];
        let mut q = [0.0; BLOCK_ROWS];
        for r in 0..n {
            let row = &self.a[r * BLOCK_ROWS..r * BLOCK_ROWS + n];
            let mut qr = self.velocity[r] + self.bias[r];
            for (a, acc) in row.iter().zip(&self.acc[..n]) {
                qr -= a * acc;
            }
            let d = row[r];
            diag[r] = regularised(d, self.gamma[r]);
            q[r] = qr;
        }
        let m = Coupling::<N> {
            a: &self.a,
            diag: &diag,
            rows: self.n,
        };
        // A feasible start: last step's impulses in this step's bounds, the held rows at theirs.
        let mut y = [0.0; BLOCK_ROWS];
        for r in 0..n {
            y[r] = match self.bound[r] {
                Bound::Lower if self.lo[r].is_finite() => self.lo[r],
                Bound::Upper if self.hi[r].is_finite() => self.hi[r],
                _ => {
                    self.bound[r] = Bound::Free;
                    crate::math::clamp(self.acc[r], self.lo[r], self.hi[r])
                }
            };
        }
        // Each pass either holds one more row or frees one; 4n passes are far more than the
        // search needs (it cannot return to a set it left, as the objective falls strictly).
        for _ in 0..4 * n + 4 {
            let target = m.solve_free(&q, &y, &self.bound);
            // Step from y toward the free rows' target as far as the box allows.
            let mut step = 1.0;
            let mut stop = None;
            for r in 0..n {
                if self.bound[r] != Bound::Free {
                    continue;
                }
                let d = target[r] - y[r];
                if d < 0.0 && target[r] < self.lo[r] {
                    let t = (self.lo[r] - y[r]) / d;
                    if t < step {
                        (step, stop) = (t.max(0.0), Some((r, Bound::Lower)));
                    }
                } else if d > 0.0 && target[r] > self.hi[r] {
                    let t = (self.hi[r] - y[r]) / d;
                    if t < step {
                        (step, stop) = (t.max(0.0), Some((r, Bound::Upper)));
                    }
                }
            }
            for r in 0..n {
                if self.bound[r] == Bound::Free {
                    y[r] += step * (target[r] - y[r]);
                }
            }
            if let Some((r, b)) = stop {
                y[r] = if b == Bound::Lower {
                    self.lo[r]
                } else {
                    self.hi[r]
                };
                self.bound[r] = b;
                continue;
            }
            // At the free rows' optimum: free the held row whose residual pulls hardest inside.
            let mut worst = (0.0, None);
            for r in 0..n {
                let pull = match self.bound[r] {
                    Bound::Free => continue,
                    // w < 0 at the lower bound: more impulse would lower the objective.
                    Bound::Lower => -m.residual(&q, &y, r),
                    Bound::Upper => m.residual(&q, &y, r),
                };
                if pull > worst.0 {
                    worst = (pull, Some(r));
                }
            }
            match worst.1 {
                Some(r) => self.bound[r] = Bound::Free,
                None => break,
            }
        }
        let mut delta = [0.0; BLOCK_ROWS];
        for r in 0..n {
            let y = crate::math::clamp(y[r], self.lo[r], self.hi[r]);
            delta[r] = y - self.acc[r];
            self.acc[r] = y;
        }
        delta
    }
}

/// The number of rows of a solve compiled for `N` of a block of `n`: `N` itself (known when
/// compiled) below [`BLOCK_ROWS`], `n` (at most [`BLOCK_ROWS`]) in the general copy.
#[inline(always)]
fn sized<const N: usize>(n: usize) -> usize {
    if N < BLOCK_ROWS {
        N
    } else {
        n.min(BLOCK_ROWS)
    }
}

/// `M = A + Γ` of a block without a copy: `A` off the diagonal, `diag` on it; its size is
/// [`sized`]`::<N>(rows)`.
struct Coupling<'a, const N: usize> {
    a: &'a [f64; BLOCK_ROWS * BLOCK_ROWS],
    diag: &'a [f64; BLOCK_ROWS],
    rows: usize,
}

// Rows index the matrix, the bounds and the impulses together, as the math writes them.
#[allow(clippy::needless_range_loop)]
impl<const N: usize> Coupling<'_, N> {
    /// The number of rows.
    #[inline(always)]
    fn n(&self) -> usize {
        sized::<N>(self.rows)
    }

    /// Row r of `A` (its first n entries).
    #[inline]
    fn row(&self, r: usize) -> &[f64] {
        &self.a[r * BLOCK_ROWS..r * BLOCK_ROWS + self.n()]
    }

    /// `(M y + q)_r`: row r's residual velocity at impulses `y`.
    fn residual(&self, q: &[f64; BLOCK_ROWS], y: &[f64; BLOCK_ROWS], r: usize) -> f64 {
        let (row, d) = (self.row(r), self.diag[r]);
        let mut w = q[r];
        for c in 0..row.len() {
            // M_rc: A's entry off the diagonal, `diag` on it.
            let m = if c == r { d } else { row[c] };
            w += m * y[c];
        }
        w
    }

    /// The free rows' impulses that zero their residuals with the held rows at `y`:
    /// `M_FF y_F = −(q_F + M_FH y_H)`, by Cholesky (`L Lᵀ = M_FF`, with the forward
    /// substitution done row by row as `L` grows); held rows keep `y`.
    fn solve_free(
        &self,
        q: &[f64; BLOCK_ROWS],
        y: &[f64; BLOCK_ROWS],
        bound: &[Bound; BLOCK_ROWS],
    ) -> [f64; BLOCK_ROWS] {
        let mut free = [0usize; BLOCK_ROWS];
        let mut k = 0;
        for r in 0..self.n() {
            if bound[r] == Bound::Free {
                free[k] = r;
                k += 1;
            }
        }
        // The factor's storage sized for the usual few free rows (a rear-driven car's block
        // has four to six), so that a solve does not clear room for thirteen.
        if N <= SMALL_FREE {
            self.solve_free_in::<N>(q, y, bound, &free[..k])
        } else if k <= SMALL_FREE {
            self.solve_free_in::<SMALL_FREE>(q, y, bound, &free[..k])
        } else {
            self.solve_free_in::<BLOCK_ROWS>(q, y, bound, &free[..k])
        }
    }

    /// [`Coupling::solve_free`] for the free rows `free` (at most `K`).
    fn solve_free_in<const K: usize>(
        &self,
        q: &[f64; BLOCK_ROWS],
        y: &[f64; BLOCK_ROWS],
        bound: &[Bound; BLOCK_ROWS],
        free: &[usize],
    ) -> [f64; BLOCK_ROWS] {
        let (n, k) = (self.n(), free.len());
        let mut out = *y;
        let mut l = [[0.0; K]; K];
        let mut z = [0.0; K];
        for i in 0..k {
            let r = free[i];
            let row = self.row(r);
            let mut b = -q[r];
            for c in 0..n {
                if bound[c] != Bound::Free {
                    b -= row[c] * y[c];
                }
            }
            for j in 0..i {
                let mut sum = row[free[j]];
                for p in 0..j {
                    sum -= l[i][p] * l[j][p];
                }
                let v = sum / l[j][j];
                l[i][j] = v;
                b -= v * z[j];
            }
            let mut d = self.diag[r];
            for p in 0..i {
                d -= l[i][p] * l[i][p];
            }
            l[i][i] = f64::sqrt(d.max(f64::MIN_POSITIVE));
            z[i] = b / l[i][i];
        }
        // Backward substitution: Lᵀ x = z.
        for i in (0..k).rev() {
            let mut sum = z[i];
            for p in i + 1..k {
                sum -= l[p][i] * z[p];
            }
            z[i] = sum / l[i][i];
        }
        for i in 0..k {
            out[free[i]] = z[i];
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::clamp;

    fn block(a: &[&[f64]]) -> Block {
        let mut b = Block {
            n: a.len(),
            ..Default::default()
        };
        for (r, row) in a.iter().enumerate() {
            for (s, v) in row.iter().enumerate() {
                b.a[r * BLOCK_ROWS + s] = *v;
            }
        }
        b
    }

    /// Unbounded, the block is a linear solve: A Δλ = −v (to the regularisation's 1e-8).
    #[test]
    fn unbounded_block_is_a_linear_solve() {
        let mut b = block(&[&[2.0, 1.0], &[1.0, 3.0]]);
        b.velocity[..2].copy_from_slice(&[1.0, -2.0]);
        let d = b.solve();
        // [2 1; 1 3] x = [-1, 2] → x = [-1, 1]
        assert!(
            (d[0] + 1.0).abs() < 1e-7 && (d[1] - 1.0).abs() < 1e-7,
            "{d:?}"
        );
    }

    /// A light row between two coupled rows: the exact solve gets it in one call, where one row
    /// at a time converges by a few per cent per sweep.
    #[test]
    fn nearly_parallel_rows_are_solved_exactly() {
        let mut b = block(&[&[1.0, -0.95], &[-0.95, 1.0]]);
        b.velocity[..2].copy_from_slice(&[0.3, 0.7]);
        let d = b.solve();
        let w0 = 0.3 + d[0] - 0.95 * d[1];
        let w1 = 0.7 - 0.95 * d[0] + d[1];
        // The residual is the regularisation's: 1e-8 × diagonal × impulse (≈ 10 here).
        assert!(w0.abs() < 1e-6 && w1.abs() < 1e-6, "{w0} {w1}");
    }

    /// Bounds: a row that would need more than its bound holds at it, its residual pointing out
    /// of the bounds, and the free row solves given it (complementarity).
    #[test]
    fn bounded_rows_satisfy_complementarity() {
        let mut b = block(&[&[1.0, 0.5], &[0.5, 1.0]]);
        b.velocity[..2].copy_from_slice(&[4.0, 1.0]);
        b.lo[0] = -1.0;
        b.hi[0] = 1.0;
        let d = b.solve();
        assert_eq!(b.acc[0], -1.0);
        assert_eq!(b.bound[0], Bound::Lower);
        let w0 = 4.0 + d[0] + 0.5 * d[1];
        let w1 = 1.0 + 0.5 * d[0] + d[1];
        assert!(w1.abs() < 1e-7, "free row solved: {w1}");
        assert!(w0 > 0.0, "held row wants to go on past its bound: {w0}");
        // The same problem started with the row wrongly held at its upper bound ends the same.
        let mut c = block(&[&[1.0, 0.5], &[0.5, 1.0]]);
        c.velocity[..2].copy_from_slice(&[4.0, 1.0]);
        c.lo[0] = -1.0;
        c.hi[0] = 1.0;
        c.bound[0] = Bound::Upper;
        let e = c.solve();
        assert_eq!(c.acc[0], -1.0);
        assert!((e[1] - d[1]).abs() < 1e-12);
    }

    /// A soft row settles at v + A Δλ + γ λ = 0: a damper, not a rigid constraint.
    #[test]
    fn soft_rows_keep_their_compliance() {
        let mut b = block(&[&[2.0]]);
        b.velocity[0] = 1.0;
        b.gamma[0] = 3.0;
        let d = b.solve();
        assert!((d[0] + 0.2).abs() < 1e-9, "{}", d[0]);
    }

    /// Random box LCPs of every size, with random SPD couplings (some nearly singular), random
    /// bounds (some one-sided, some infinite) and random start sets: every solution lies in the
    /// box and satisfies complementarity to 1e-6 of its scale — free rows' residual zero, rows
    /// at their lower bound pushing up, at their upper bound pushing down. The copies for the
    /// usual sizes give the general solve's bits (its result, impulses and bounds).
    #[test]
    #[allow(clippy::needless_range_loop)]
    fn random_box_lcps_are_solved_exactly() {
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64)
        };
        for case in 0..3000 {
            let n = 1 + case % BLOCK_ROWS;
            // A = Jᵀ J + (sometimes tiny) diagonal: J random n × (n/2 + 1) makes it nearly singular.
            let cols = if case % 3 == 0 { n / 2 + 1 } else { n };
            let j: Vec<f64> = (0..n * cols).map(|_| rnd() * 2.0 - 1.0).collect();
            let mut b = Block {
                n,
                ..Default::default()
            };
            for r in 0..n {
                for c in 0..n {
                    let mut a = 0.0;
                    for k in 0..cols {
                        a += j[r * cols + k] * j[c * cols + k];
                    }
                    b.a[r * BLOCK_ROWS + c] = a;
                }
                b.a[r * BLOCK_ROWS + r] += 1e-3 * rnd();
                b.velocity[r] = (rnd() - 0.5) * 10.0;
                b.gamma[r] = if rnd() < 0.3 { rnd() } else { 0.0 };
                b.acc[r] = (rnd() - 0.5) * 2.0;
                let (lo, hi) = match (rnd() * 4.0) as u32 {
                    0 => (f64::NEG_INFINITY, f64::INFINITY),
                    1 => (-rnd(), 0.0),
                    2 => (0.0, rnd()),
                    _ => (-rnd(), rnd()),
                };
                (b.lo[r], b.hi[r]) = (lo, hi);
                b.bound[r] = [Bound::Free, Bound::Lower, Bound::Upper][(rnd() * 3.0) as usize];
            }
            let before = b.acc;
            let mut general = b.clone();
            let d = b.solve();
            let d_general = general.solve_sized::<BLOCK_ROWS>();
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&d), bits(&d_general), "case {case}: n = {n}");
            assert_eq!(bits(&b.acc), bits(&general.acc), "case {case}: n = {n}");
            assert_eq!(b.bound, general.bound, "case {case}: n = {n}");
            for r in 0..n {
                let y = b.acc[r];
                assert!(
                    y >= b.lo[r] && y <= b.hi[r],
                    "case {case} row {r} out of the box"
                );
                assert!((before[r] + d[r] - y).abs() < 1e-12);
                let mut w = b.velocity[r] + b.gamma[r] * y;
                for c in 0..n {
                    w += b.a[r * BLOCK_ROWS + c] * d[c];
                }
                let scale = 1e-6 * (1.0 + b.velocity[r].abs() + y.abs());
                if y > b.lo[r] && y < b.hi[r] {
                    assert!(w.abs() < scale, "case {case} row {r} free, w = {w}");
                } else if y == b.lo[r] && y < b.hi[r] {
                    assert!(w > -scale, "case {case} row {r} at lo, w = {w}");
                } else if y == b.hi[r] && y > b.lo[r] {
                    assert!(w < scale, "case {case} row {r} at hi, w = {w}");
                }
            }
        }
    }

    /// The block's objective at impulse change `delta`, whose gradient is the residual:
    /// `½ Δλᵀ A Δλ + Δλᵀ (v + b) + ½ Σ γ λ'²`.
    fn objective(b: &Block, delta: &[f64; BLOCK_ROWS]) -> f64 {
        let mut f = 0.0;
        for r in 0..b.n {
            let next = b.acc[r] + delta[r];
            let ad: f64 = (0..b.n).map(|s| b.a[r * BLOCK_ROWS + s] * delta[s]).sum();
            f += delta[r] * (0.5 * ad + b.velocity[r] + b.bias[r]) + 0.5 * b.gamma[r] * next * next;
        }
        f
    }

    /// `w_r = v_r + (A Δλ)_r + b_r + γ_r λ'_r`.
    fn residual(b: &Block, r: usize, delta: &[f64; BLOCK_ROWS], next: f64) -> f64 {
        let ad: f64 = (0..b.n).map(|s| b.a[r * BLOCK_ROWS + s] * delta[s]).sum();
        b.velocity[r] + ad + b.bias[r] + b.gamma[r] * next
    }

    /// Regression: a block of the bmw320i with 0.01 kg·m² wheels launching at 30 Hz (four tyres,
    /// four brakes, the clutch), where the earlier search, which changed every wrong row at once,
    /// cycled. Cut off after its passes and clamped, it left the rear tyres at opposite bounds
    /// (+97, −76 N·s) and spun the rear wheels to +2500 and −2500 rad/s: an objective of 1.0e6
    /// against 0.9 at the start. Solved exactly: every row in its bounds, complementary, lower
    /// than the start, both rear tyres pushing forward.
    #[test]
    #[allow(clippy::needless_range_loop)]
    fn a_block_the_old_search_cycled_on_is_solved_exactly() {
        let a: [[f64; 9]; 9] = [
            [
                11.834945831904909,
                0.0008096590524206574,
                0.001341576564651956,
                0.0008139143923606876,
                -34.4,
                0.0,
                0.0,
                0.0,
                0.0,
            ],
            [
                0.0008096590524206574,
                11.834945831897716,
                0.0008139143926217895,
                0.0013415765578346354,
                0.0,
                -34.4,
                0.0,
                0.0,
                0.0,
            ],
            [
                0.001341576564651956,
                0.0008139143926217895,
                11.834937388769479,
                0.0008181021874813341,
                0.0,
                0.0,
                -34.4,
                0.0,
                284.47596,
            ],
            [
                0.0008139143923606876,
                0.0013415765578346354,
                0.0008181021874813341,
                11.834937388763025,
                0.0,
                0.0,
                0.0,
                -34.4,
                284.47596,
            ],
            [-34.4, 0.0, 0.0, 0.0, 100.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, -34.4, 0.0, 0.0, 0.0, 100.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, -34.4, 0.0, 0.0, 0.0, 100.0, 0.0, -826.965],
            [0.0, 0.0, 0.0, -34.4, 0.0, 0.0, 0.0, 100.0, -826.965],
            [
                0.0,
                0.0,
                284.47596,
                284.47596,
                0.0,
                0.0,
                -826.965,
                -826.965,
                13684.088891166666,
            ],
        ];
        let rows: Vec<&[f64]> = a.iter().map(|r| &r[..]).collect();
        let mut b = block(&rows);
        b.velocity[..9].copy_from_slice(&[
            -14.500689580332079,
            -14.500654603689508,
            900.8283869614327,
            888.346614490603,
            55.323528198206375,
            55.32337950159535,
            -2605.516810959171,
            -2569.2326349342175,
            43341.300905632306,
        ]);
        b.gamma[..4].copy_from_slice(&[
            0.002830616073893059,
            0.0028306025633754303,
            0.0023837424917718666,
            0.002383749763303706,
        ]);
        let hi = [
            81.69990503128919,
            81.70001035116026,
            97.01595655613137,
            76.0795805824827,
            0.42157150996145215,
            0.4215720534119869,
            0.5006023358296379,
            0.5005990924049327,
            12.666666666666666,
        ];
        b.hi[..9].copy_from_slice(&hi);
        for r in 0..9 {
            b.lo[r] = -hi[r];
        }
        b.acc[..4].copy_from_slice(&[
            -1.237216582654313,
            -1.2372135527270294,
            76.1279385559181,
            76.0941168894578,
        ]);
        let start = {
            let mut d = [0.0; BLOCK_ROWS];
            for r in 0..9 {
                d[r] = clamp(b.acc[r], b.lo[r], b.hi[r]) - b.acc[r];
            }
            objective(&b, &d)
        };
        let before = b.clone();
        let d = b.solve();
        let f = objective(&before, &d);
        assert!(f < start, "objective {f}, start {start}");
        for r in 0..9 {
            assert!(b.acc[r] >= b.lo[r] && b.acc[r] <= b.hi[r]);
            let w = residual(&before, r, &d, b.acc[r]);
            let tol = 1e-6 * (1.0 + before.velocity[r].abs());
            match b.bound[r] {
                Bound::Free => assert!(w.abs() < tol, "row {r}: residual {w}"),
                Bound::Lower => assert!(w > -tol, "row {r} at its lower bound: {w}"),
                Bound::Upper => assert!(w < tol, "row {r} at its upper bound: {w}"),
            }
        }
        assert!(b.acc[2] > 0.0 && b.acc[3] > 0.0, "{:?}", &b.acc[..4]);
    }

    /// Two identical rows (a redundant constraint) do not break the solve.
    #[test]
    fn redundant_rows_are_solvable() {
        let mut b = block(&[&[1.0, 1.0], &[1.0, 1.0]]);
        b.velocity[..2].copy_from_slice(&[2.0, 2.0]);
        let d = b.solve();
        assert!((2.0 + d[0] + d[1]).abs() < 1e-6, "{d:?}");
        assert!(d.iter().all(|x| x.is_finite()));
    }
}
