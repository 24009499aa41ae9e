//! The lateral tyre: the imaginary wall (eq. 5–8), its step-size-invariant soft form, and the
//! Magic Formula, behind one seam, [`LateralTyre`].
//!
//! # The wall
//! A wall moves with each wheel, aligned with its rolling direction. With `t̂` the wheel's
//! lateral axis in the ground's tangent plane and `v` the wheel's velocity, the lateral part is
//! `v_t = (v·t̂) t̂` and the wall's normal `n̂ = −v_t/|v_t|`. With restitution `ε = μ − 1` (eq. 6):
//!
//! ```text
//! J = (−μ v·n̂ / ((K_w n̂)·n̂)) n̂  =  −μ (v·t̂) / (t̂·K_w t̂) · t̂        (6)
//! μ = max(μ_max (1 − |v|/v_θ), 0)                                     (8)
//! ```
//!
//! `μ = 1` removes the lateral velocity in one step (the rigid wall of eq. 5); `μ = 0` lets the
//! wheel slide freely. The sign of `n̂` cancels, so the code works with `t̂` directly.
//!
//! # Step-size invariance (default mode)
//! Eq. 6 removes the fraction μ of `v_t` *per step*, so a steady turn settles at a sliding speed
//! `v_t* = (1−μ) a_y Δt / μ` that grows with Δt. Read instead as an implicit lateral damper with
//! time constant `τ = (1−μ) Δt_ref/μ`, the per-step fraction becomes `μ_step = Δt/(τ + Δt)`
//! (equal to μ at Δt = Δt_ref) and the steady sliding speed `a_y τ` no longer depends on Δt.
//! An exponential rescaling `1 − (1−μ)^(Δt/Δt_ref)` was considered and dropped: it still changes
//! the sliding speed by about 1.6× between 60 and 240 Hz at μ ≈ 0.67.
//!
//! # The soft constraint (default mode)
//! Solved iteratively with accumulated impulse λ, the damper is a soft constraint (Catto, "Soft
//! Constraints", GDC 2011): `Δλ = −μ_step m_eff v_t − (1 − μ_step) λ`. For one wheel alone the
//! first iteration gives eq. 6's impulse exactly and later iterations leave it unchanged, so the
//! iteration count does not change the softness.

use crate::settings::{Model, VehicleSettings, WallKind, WallSettings};

/// The lateral tyre law of one step: every equation that makes a wheel's lateral impulse lives
/// here, chosen once per step by the vehicle and applied per wheel by the solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LateralTyre {
    /// Eq. 6: the paper's wall removes the fraction `mu` of the lateral velocity in one pass
    /// (paper mode; the solve applies it once per wheel, not iterated).
    Paper { mu: f64 },
    /// The soft wall of the default mode: a soft constraint that removes the per-step fraction
    /// `fraction` ∈ [0, 1] of the lateral velocity (eq. 6 read as an implicit damper).
    SoftWall { fraction: f64 },
    /// The compliant wall (eq. 17): a linear tyre of cornering stiffness `c_alpha` per unit load
    /// (1/rad) read as a soft wall, `τ = m_eff |v_x| / (c_α F_z)`; rigid at rest, softer with
    /// speed.
    Compliant { c_alpha: f64 },
    /// The Magic Formula (Pacejka) lateral force on the slip angle: shape `c`, peak friction
    /// `mu` (× the wheel's surface friction), curvature `e`, cornering stiffness per unit load
    /// `k_per_load` (1/rad).
    MagicFormula {
        c: f64,
        mu: f64,
        e: f64,
        k_per_load: f64,
    },
}

/// One iteration of the soft constraint (eq. 11): `λ − f m_eff v − (1 − f) λ`.
#[inline]
fn soft(fraction: f64, w: &LateralInput) -> f64 {
    w.accumulated - fraction * w.mass * w.v_lat - (1.0 - fraction) * w.accumulated
}

/// What one wheel's lateral row knows when the law is applied.
#[derive(Clone, Copy, Debug)]
pub struct LateralInput {
    /// The lateral impulse accumulated so far this step (N·s, + toward the wheel's left).
    pub accumulated: f64,
    /// The contact point's velocity along the wheel's lateral axis (m/s, + left).
    pub v_lat: f64,
    /// Its velocity along the rolling direction (m/s, + forward).
    pub v_long: f64,
    /// The row's effective mass `1/(t̂·K t̂)` (kg) and its inverse (1/kg).
    pub mass: f64,
    pub inv_mass: f64,
    /// The wheel's load this step (N), ≥ 0.
    pub load: f64,
    /// The wheel's Coulomb coefficient μ_s (surface × tyre), ≥ 0.
    pub friction: f64,
    /// Step (s).
    pub dt: f64,
}

impl LateralTyre {
    /// The share `f` ∈ [0, 1] of the lateral velocity that a soft wall (the default mode's
    /// wall, the compliant wall) removes this iteration: its impulse is
    /// `λ − f m_eff v − (1 − f) λ`, at rest `v + γ λ = 0` with `γ = (1 − f)/(f m_eff)`.
    /// `None` for the laws that are not soft constraints (paper, Magic Formula).
    #[inline]
    pub fn fraction(&self, w: &LateralInput) -> Option<f64> {
        match *self {
            LateralTyre::SoftWall { fraction } => Some(fraction),
            LateralTyre::Compliant { c_alpha } => {
                // f = Δt/(τ + Δt) = c_α F_z Δt / (m_eff |v_x| + c_α F_z Δt).
                let stiff = c_alpha * w.load * w.dt;
                let room = w.mass * libm::fabs(w.v_long) + stiff;
                Some(if room > 0.0 { stiff / room } else { 0.0 })
            }
            LateralTyre::Paper { .. } | LateralTyre::MagicFormula { .. } => None,
        }
    }

    /// The new accumulated lateral impulse (N·s), before the friction limit.
    #[inline]
    pub fn impulse(&self, w: &LateralInput) -> f64 {
        match *self {
            LateralTyre::Paper { mu } => paper_impulse(mu, w.v_lat, w.inv_mass),
            LateralTyre::SoftWall { .. } | LateralTyre::Compliant { .. } => {
                soft(self.fraction(w).unwrap_or(0.0), w)
            }
            LateralTyre::MagicFormula {
                c,
                mu,
                e,
                k_per_load,
            } => {
                // The slip angle without this step's tyre impulse, so that iterating does not
                // change the force; the force opposes the slip and never overshoots it.
                let v_free = w.v_lat - w.accumulated * w.inv_mass;
                let v_long = libm::fabs(w.v_long).max(1.0);
                let alpha = libm::atan(v_free / v_long);
                let fy = magic_formula(alpha, w.load, c, mu * w.friction, e, k_per_load);
                let cap = w.mass * libm::fabs(v_free);
                -crate::math::clamp(fy * w.dt, -cap, cap)
            }
        }
    }
}

/// The lateral tyre law of a step for `model` at car speed `speed` (m/s, the speed at the start
/// of the step) and step `dt` (s). Kinematic models have no lateral tyre; for them this is the
/// default mode's wall.
pub fn lateral_tyre(s: &VehicleSettings, model: Model, speed: f64, dt: f64) -> LateralTyre {
    let t = &s.tyre;
    match model {
        Model::Paper => LateralTyre::Paper {
            mu: drift_parameter_of(&s.wall, model, speed),
        },
        Model::Pacejka => LateralTyre::MagicFormula {
            c: t.pacejka_c,
            mu: t.pacejka_mu,
            e: t.pacejka_e,
            k_per_load: t.pacejka_k,
        },
        _ if s.wall.wall == WallKind::Compliant => LateralTyre::Compliant {
            c_alpha: s.tyre.cornering_stiffness,
        },
        _ => {
            let mu = drift_parameter_of(&s.wall, model, speed);
            LateralTyre::SoftWall {
                fraction: if s.wall.step_invariant {
                    step_invariant_fraction(mu, dt, s.wall.dt_ref)
                } else {
                    mu
                },
            }
        }
    }
}

/// The drift parameter μ (dimensionless, [0, 1]) that the walls of `model` use at car speed
/// `speed` (m/s): eq. 8 in paper mode; otherwise with `mu_min` and the rest hold (before the
/// step-size-invariant conversion).
pub fn drift_parameter_of(w: &WallSettings, model: Model, speed: f64) -> f64 {
    if model == Model::Paper {
        return drift_parameter(w.mu_max, w.v_theta, 0.0, speed);
    }
    let mut mu = drift_parameter(w.mu_max, w.v_theta, w.mu_min, speed);
    if w.rest_hold && speed < w.rest_speed {
        mu += (1.0 - mu) * (1.0 - speed / w.rest_speed);
    }
    mu
}

/// The drift parameter of eq. 8 at car speed `speed` (m/s), with the floor `mu_min` (0 in paper
/// mode): `max(μ_max (1 − speed/v_θ), μ_min)`, in [0, 1].
pub fn drift_parameter(mu_max: f64, v_theta: f64, mu_min: f64, speed: f64) -> f64 {
    let mu = mu_max * (1.0 - speed / v_theta);
    if mu > mu_min {
        mu
    } else {
        mu_min
    }
}

/// The per-step fraction of lateral velocity that the soft wall removes at step `dt` (s), given
/// the paper's per-step μ at `dt_ref`: `dt / (τ + dt)` with `τ = (1−μ) dt_ref / μ`.
pub fn step_invariant_fraction(mu: f64, dt: f64, dt_ref: f64) -> f64 {
    if mu >= 1.0 {
        1.0
    } else if mu <= 0.0 {
        0.0
    } else {
        let tau = (1.0 - mu) * dt_ref / mu;
        dt / (tau + dt)
    }
}

/// The wall impulse of eq. 6 along the wheel's lateral axis (N·s): `−μ v_t / (t̂·K t̂)`, for
/// lateral velocity `v_lat` (m/s) and `inv_mass = t̂·K t̂` (1/kg).
pub fn paper_impulse(mu: f64, v_lat: f64, inv_mass: f64) -> f64 {
    -mu * v_lat / inv_mass
}

/// Magic Formula `F = D sin(C atan(Bα − E(Bα − atan Bα)))` with `D = μ F_z`, `B = K/(C D)`,
/// for slip angle `alpha` (rad) and load `fz` (N); returns the force magnitude's signed value
/// (N), with the sign of `alpha`.
pub fn magic_formula(alpha: f64, fz: f64, c: f64, mu: f64, e: f64, k_per_fz: f64) -> f64 {
    if fz <= 0.0 {
        return 0.0;
    }
    let d = mu * fz;
    let b = k_per_fz * fz / (c * d);
    let ba = b * alpha;
    d * libm::sin(c * libm::atan(ba - e * (ba - libm::atan(ba))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drift_parameter_follows_eq8() {
        assert_eq!(drift_parameter(1.0, 60.0, 0.0, 0.0), 1.0);
        assert!((drift_parameter(0.8, 60.0, 0.0, 30.0) - 0.4).abs() < 1e-15);
        assert_eq!(drift_parameter(0.8, 60.0, 0.0, 90.0), 0.0);
        assert_eq!(drift_parameter(0.8, 60.0, 0.1, 90.0), 0.1);
    }

    /// The soft wall equals the paper's μ at the reference step and keeps the steady sliding
    /// speed a_y·τ at every step: the fraction f settles v_t at a_y Δt (1−f)/f.
    #[test]
    fn step_invariant_fraction_keeps_the_sliding_speed() {
        let (mu, dt_ref, a_y) = (0.67, 1.0 / 60.0, 8.0);
        assert!((step_invariant_fraction(mu, dt_ref, dt_ref) - mu).abs() < 1e-15);
        let slide = |dt: f64| {
            let f = step_invariant_fraction(mu, dt, dt_ref);
            a_y * dt * (1.0 - f) / f
        };
        let tau = (1.0 - mu) * dt_ref / mu;
        for hz in [30.0, 60.0, 120.0, 240.0, 1000.0] {
            assert!((slide(1.0 / hz) - a_y * tau).abs() < 1e-12, "{hz} Hz");
        }
    }

    /// Hand-computed: μ = 0.5, v_t = 2 m/s, t̂·K t̂ = 1/1000 + 0.0005 → J = −0.5·2/0.0015.
    #[test]
    fn paper_impulse_hand_computed() {
        let j = paper_impulse(0.5, 2.0, 0.0015);
        assert!((j - (-666.666_666_666_666_6)).abs() < 1e-9);
    }

    #[test]
    fn magic_formula_peaks_near_eight_degrees_at_mu_fz() {
        let (c, mu, e, k) = (1.3507, 1.0489, -0.0074722, 21.92);
        let fz = 3000.0;
        let mut best = (0.0, 0.0);
        for i in 1..400 {
            let a = i as f64 * 0.001;
            let f = magic_formula(a, fz, c, mu, e, k);
            if f > best.1 {
                best = (a, f);
            }
        }
        assert!((best.1 / (mu * fz) - 1.0).abs() < 1e-3, "peak {}", best.1);
        let deg = best.0.to_degrees();
        assert!((7.0..11.0).contains(&deg), "peak at {deg}°");
        // Linear region: slope K at zero slip.
        let slope = magic_formula(1e-6, fz, c, mu, e, k) / 1e-6;
        assert!((slope / (k * fz) - 1.0).abs() < 1e-3);
    }
}
