//! The imaginary wall (eq. 5–8), its step-size-invariant soft form, and the Magic Formula.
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
