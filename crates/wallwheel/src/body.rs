//! The car body: one rigid body, its point velocities, impulses and the K matrix (eq. 3–4).

use crate::math::{Mat3, Quat, Vec3};
use serde::{Deserialize, Serialize};

/// The hot, `Copy` state of a rigid body. World frame is right-handed, +Y up, SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigidBody {
    /// Mass (kg), > 0.
    pub mass: f64,
    /// Principal moments of inertia about the body's own X (left), Y (up), Z (forward) axes
    /// through the centre of mass (kg·m²), each > 0.
    pub inertia_vs: Vec3,
    /// Centre of mass in world space (m).
    pub position_ws: Vec3,
    /// Orientation: rotates vehicle space into world space (unit quaternion).
    pub orientation: Quat,
    /// Velocity of the centre of mass in world space (m/s).
    pub velocity_ws: Vec3,
    /// Angular velocity in world space (rad/s, right-handed).
    pub angular_velocity_ws: Vec3,
}

impl RigidBody {
    /// A body at rest at the origin with identity orientation.
    pub fn new(mass: f64, inertia_vs: Vec3) -> Self {
        RigidBody {
            mass,
            inertia_vs,
            position_ws: Vec3::ZERO,
            orientation: Quat::IDENTITY,
            velocity_ws: Vec3::ZERO,
            angular_velocity_ws: Vec3::ZERO,
        }
    }

    /// Principal inertia of a solid box of full size `size` (m) and mass `mass` (kg).
    pub fn box_inertia(mass: f64, size: Vec3) -> Vec3 {
        let k = mass / 12.0;
        let (x2, y2, z2) = (size.x * size.x, size.y * size.y, size.z * size.z);
        Vec3::new(k * (y2 + z2), k * (x2 + z2), k * (x2 + y2))
    }

    /// World-space inverse inertia `I_w⁻¹ = R I⁻¹ Rᵀ` (1/(kg·m²)).
    pub fn inv_inertia_ws(&self) -> Mat3 {
        let r = self.orientation.to_mat3();
        let inv = Mat3::diagonal(Vec3::new(
            1.0 / self.inertia_vs.x,
            1.0 / self.inertia_vs.y,
            1.0 / self.inertia_vs.z,
        ));
        r.mul_mat(&inv).mul_mat(&r.transpose())
    }

    /// World-space point of a vehicle-space point (m).
    pub fn point_ws(&self, p_vs: Vec3) -> Vec3 {
        self.position_ws + self.orientation.rotate(p_vs)
    }

    /// Velocity (m/s) of the body at world point `p_ws`: `v + ω × r`.
    pub fn velocity_at(&self, p_ws: Vec3) -> Vec3 {
        self.velocity_ws + self.angular_velocity_ws.cross(p_ws - self.position_ws)
    }

    /// Apply impulse `j_ws` (N·s, world) at world point `p_ws`.
    pub fn apply_impulse(&mut self, j_ws: Vec3, p_ws: Vec3, inv_inertia_ws: &Mat3) {
        self.velocity_ws += j_ws * (1.0 / self.mass);
        let r = p_ws - self.position_ws;
        self.angular_velocity_ws += inv_inertia_ws.mul_vec(r.cross(j_ws));
    }

    /// The K matrix of eq. 4 at offset `r` (m) from the centre of mass:
    /// `K = E/m − [r]× I_w⁻¹ [r]×`, so that an impulse `J` at that point changes the point's
    /// velocity by `K J`.
    ///
    /// The paper prints `+ r* I⁻¹ r*`; with `[r]×ᵀ = −[r]×` the physically right sign is minus,
    /// which makes `n·K n = 1/m + (r × n)·I_w⁻¹ (r × n) ≥ 1/m` for every unit `n`.
    pub fn k_matrix(&self, r: Vec3, inv_inertia_ws: &Mat3) -> Mat3 {
        let rx = Mat3::cross(r);
        Mat3::IDENTITY
            .scale(1.0 / self.mass)
            .sub(&rx.mul_mat(inv_inertia_ws).mul_mat(&rx))
    }

    /// `n·K n` at offset `r` along unit `n`, without forming K (1/kg).
    pub fn inv_effective_mass(&self, r: Vec3, n: Vec3, inv_inertia_ws: &Mat3) -> f64 {
        let rn = r.cross(n);
        1.0 / self.mass + rn.dot(inv_inertia_ws.mul_vec(rn))
    }

    /// Kinetic energy `½ m v² + ½ ωᵀ I_w ω` (J).
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.velocity_ws.length_squared() + self.rotational_energy()
    }

    /// Kinetic energy of the rotation alone, `½ ωᵀ I_w ω` (J).
    pub fn rotational_energy(&self) -> f64 {
        let w_vs = self
            .orientation
            .conjugate()
            .rotate(self.angular_velocity_ws);
        let rot = w_vs.x * w_vs.x * self.inertia_vs.x
            + w_vs.y * w_vs.y * self.inertia_vs.y
            + w_vs.z * w_vs.z * self.inertia_vs.z;
        0.5 * rot
    }

    /// Semi-implicit Euler: move with the (already updated) velocities over `dt` s.
    pub fn integrate_position(&mut self, dt: f64) {
        self.position_ws += self.velocity_ws * dt;
        self.orientation = self.orientation.integrate(self.angular_velocity_ws, dt);
    }

    /// Body axes in world space: (left = +X, up = +Y, forward = +Z).
    pub fn axes_ws(&self) -> (Vec3, Vec3, Vec3) {
        let q = self.orientation;
        (q.rotate(Vec3::X), q.rotate(Vec3::Y), q.rotate(Vec3::Z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tiny deterministic generator so the test needs no dependency.
    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// eq. 4 with the corrected sign: n·Kn = 1/m + (r×n)·I⁻¹(r×n) ≥ 1/m, on random bodies,
    /// orientations, offsets and directions. With the paper's printed `+` sign it would be
    /// `1/m − …`, which goes negative for long lever arms.
    #[test]
    fn n_dot_k_n_identity_on_random_inputs() {
        let mut s = 42u64;
        for _ in 0..2000 {
            let mass = 100.0 + 2000.0 * (lcg(&mut s) + 1.0);
            let inertia = Vec3::new(
                50.0 + 3000.0 * (lcg(&mut s) + 1.0),
                50.0 + 3000.0 * (lcg(&mut s) + 1.0),
                50.0 + 3000.0 * (lcg(&mut s) + 1.0),
            );
            let mut b = RigidBody::new(mass, inertia);
            let axis = Vec3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)).normalize_or_zero();
            b.orientation = Quat::from_axis_angle(axis, 3.0 * lcg(&mut s));
            let r = Vec3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)) * 3.0;
            let n = Vec3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)).normalize_or_zero();
            let inv_i = b.inv_inertia_ws();
            let k = b.k_matrix(r, &inv_i);
            let nkn = n.dot(k.mul_vec(n));
            let rn = r.cross(n);
            let expected = 1.0 / mass + rn.dot(inv_i.mul_vec(rn));
            assert!(
                (nkn - expected).abs() <= 1e-12 * expected,
                "{nkn} vs {expected}"
            );
            assert!(nkn >= 1.0 / mass * (1.0 - 1e-12));
            assert!((b.inv_effective_mass(r, n, &inv_i) - expected).abs() <= 1e-12 * expected);
            // K predicts the velocity change of the point under an impulse there.
            let j = Vec3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)) * 100.0;
            let p = b.position_ws + r;
            let before = b.velocity_at(p);
            b.apply_impulse(j, p, &inv_i);
            let dv = b.velocity_at(p) - before;
            assert!((dv - k.mul_vec(j)).length() <= 1e-9 * (1.0 + dv.length()));
        }
    }
}
