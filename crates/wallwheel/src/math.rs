//! Small, concrete f64 linear algebra: [`Vec3`], [`Mat3`], [`Quat`].
//!
//! Written here rather than taken from a SIMD crate so that every operation has one scalar
//! evaluation order on every target: the same inputs give bit-identical results natively and on
//! wasm32. Transcendental functions come from `libm` for the same reason. Square roots are the
//! IEEE 754 operation (`f64::sqrt`: correctly rounded by the standard, so the same bits from
//! x86's `sqrtsd`, ARM's `fsqrt` and wasm's `f64.sqrt`; libm's on wasm32 is a software one,
//! a quarter of a step's time there). No fast-math anywhere.

use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};
use serde::{Deserialize, Serialize};

/// A 3-vector of f64. Frames are named by the variable: `_ws` world space, `_vs` vehicle space.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec3 {
    pub const ZERO: Vec3 = Vec3::new(0.0, 0.0, 0.0);
    pub const X: Vec3 = Vec3::new(1.0, 0.0, 0.0);
    pub const Y: Vec3 = Vec3::new(0.0, 1.0, 0.0);
    pub const Z: Vec3 = Vec3::new(0.0, 0.0, 1.0);

    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Vec3 { x, y, z }
    }
    pub fn from_array(a: [f64; 3]) -> Self {
        Vec3::new(a[0], a[1], a[2])
    }
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    pub fn length_squared(self) -> f64 {
        self.dot(self)
    }
    pub fn length(self) -> f64 {
        f64::sqrt(self.length_squared())
    }
    /// Unit vector along `self`, or zero when `self` is (nearly) zero.
    pub fn normalize_or_zero(self) -> Vec3 {
        let l = self.length();
        if l > 1e-12 {
            self * (1.0 / l)
        } else {
            Vec3::ZERO
        }
    }
    /// Unit vector along `self`; `None` when `self` is (nearly) zero or not finite.
    pub fn try_normalize(self) -> Option<Vec3> {
        let l = self.length();
        if l > 1e-12 && l.is_finite() {
            Some(self * (1.0 / l))
        } else {
            None
        }
    }
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    /// Componentwise minimum.
    pub fn min(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x.min(o.x), self.y.min(o.y), self.z.min(o.z))
    }
    /// Componentwise maximum.
    pub fn max(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x.max(o.x), self.y.max(o.y), self.z.max(o.z))
    }
    /// The component of `self` perpendicular to the unit vector `n`.
    pub fn reject(self, n: Vec3) -> Vec3 {
        self - n * self.dot(n)
    }
    pub fn lerp(self, o: Vec3, t: f64) -> Vec3 {
        self + (o - self) * t
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl Sub for Vec3 {
    type Output = Vec3;
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Neg for Vec3 {
    type Output = Vec3;
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}
impl Mul<f64> for Vec3 {
    type Output = Vec3;
    fn mul(self, s: f64) -> Vec3 {
        Vec3::new(self.x * s, self.y * s, self.z * s)
    }
}
impl Mul<Vec3> for f64 {
    type Output = Vec3;
    fn mul(self, v: Vec3) -> Vec3 {
        v * self
    }
}
impl Div<f64> for Vec3 {
    type Output = Vec3;
    fn div(self, s: f64) -> Vec3 {
        Vec3::new(self.x / s, self.y / s, self.z / s)
    }
}
impl AddAssign for Vec3 {
    fn add_assign(&mut self, o: Vec3) {
        *self = *self + o;
    }
}
impl SubAssign for Vec3 {
    fn sub_assign(&mut self, o: Vec3) {
        *self = *self - o;
    }
}

/// A 3×3 matrix stored as three columns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat3 {
    pub cols: [Vec3; 3],
}

impl Mat3 {
    pub const IDENTITY: Mat3 = Mat3 {
        cols: [Vec3::X, Vec3::Y, Vec3::Z],
    };
    pub const ZERO: Mat3 = Mat3 {
        cols: [Vec3::ZERO, Vec3::ZERO, Vec3::ZERO],
    };

    pub fn from_cols(a: Vec3, b: Vec3, c: Vec3) -> Self {
        Mat3 { cols: [a, b, c] }
    }
    pub fn diagonal(d: Vec3) -> Self {
        Mat3::from_cols(
            Vec3::new(d.x, 0.0, 0.0),
            Vec3::new(0.0, d.y, 0.0),
            Vec3::new(0.0, 0.0, d.z),
        )
    }
    /// The cross-product matrix `[r]×`, with `[r]× a = r × a`.
    pub fn cross(r: Vec3) -> Self {
        Mat3::from_cols(
            Vec3::new(0.0, r.z, -r.y),
            Vec3::new(-r.z, 0.0, r.x),
            Vec3::new(r.y, -r.x, 0.0),
        )
    }
    pub fn row(&self, i: usize) -> Vec3 {
        let c = &self.cols;
        match i {
            0 => Vec3::new(c[0].x, c[1].x, c[2].x),
            1 => Vec3::new(c[0].y, c[1].y, c[2].y),
            _ => Vec3::new(c[0].z, c[1].z, c[2].z),
        }
    }
    pub fn transpose(&self) -> Mat3 {
        Mat3::from_cols(self.row(0), self.row(1), self.row(2))
    }
    pub fn mul_vec(&self, v: Vec3) -> Vec3 {
        self.cols[0] * v.x + self.cols[1] * v.y + self.cols[2] * v.z
    }
    pub fn mul_mat(&self, o: &Mat3) -> Mat3 {
        Mat3::from_cols(
            self.mul_vec(o.cols[0]),
            self.mul_vec(o.cols[1]),
            self.mul_vec(o.cols[2]),
        )
    }
    pub fn scale(&self, s: f64) -> Mat3 {
        Mat3::from_cols(self.cols[0] * s, self.cols[1] * s, self.cols[2] * s)
    }
    pub fn add(&self, o: &Mat3) -> Mat3 {
        Mat3::from_cols(
            self.cols[0] + o.cols[0],
            self.cols[1] + o.cols[1],
            self.cols[2] + o.cols[2],
        )
    }
    pub fn sub(&self, o: &Mat3) -> Mat3 {
        Mat3::from_cols(
            self.cols[0] - o.cols[0],
            self.cols[1] - o.cols[1],
            self.cols[2] - o.cols[2],
        )
    }
}

/// A unit quaternion `w + xi + yj + zk` for orientations (vehicle space → world space).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quat {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Quat::IDENTITY
    }
}

impl Quat {
    pub const IDENTITY: Quat = Quat {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    /// Rotation by `angle` (rad, right-handed) about the unit vector `axis`.
    pub fn from_axis_angle(axis: Vec3, angle: f64) -> Quat {
        let (s, c) = (libm::sin(0.5 * angle), libm::cos(0.5 * angle));
        Quat {
            x: axis.x * s,
            y: axis.y * s,
            z: axis.z * s,
            w: c,
        }
    }
    /// Rotation about world +Y by `yaw` rad: 0 leaves +Z, π/2 turns +Z into +X.
    pub fn from_yaw(yaw: f64) -> Quat {
        Quat::from_axis_angle(Vec3::Y, yaw)
    }
    /// The shortest rotation taking unit vector `from` onto unit vector `to`.
    pub fn from_rotation_arc(from: Vec3, to: Vec3) -> Quat {
        let d = from.dot(to);
        if d < -0.999_999_999 {
            // Opposite: half a turn about any axis perpendicular to `from`.
            let axis = if libm::fabs(from.x) < 0.9 {
                Vec3::X.cross(from)
            } else {
                Vec3::Y.cross(from)
            };
            return Quat::from_axis_angle(axis.normalize_or_zero(), core::f64::consts::PI);
        }
        let c = from.cross(to);
        Quat {
            x: c.x,
            y: c.y,
            z: c.z,
            w: 1.0 + d,
        }
        .normalize()
    }
    /// The rotation whose matrix has columns `x`, `y`, `z` (an orthonormal right-handed basis).
    pub fn from_basis(x: Vec3, y: Vec3, z: Vec3) -> Quat {
        let (m00, m11, m22) = (x.x, y.y, z.z);
        let trace = m00 + m11 + m22;
        let q = if trace > 0.0 {
            let s = 0.5 / f64::sqrt(trace + 1.0);
            Quat {
                w: 0.25 / s,
                x: (y.z - z.y) * s,
                y: (z.x - x.z) * s,
                z: (x.y - y.x) * s,
            }
        } else if m00 > m11 && m00 > m22 {
            let s = 2.0 * f64::sqrt(1.0 + m00 - m11 - m22);
            Quat {
                w: (y.z - z.y) / s,
                x: 0.25 * s,
                y: (y.x + x.y) / s,
                z: (z.x + x.z) / s,
            }
        } else if m11 > m22 {
            let s = 2.0 * f64::sqrt(1.0 + m11 - m00 - m22);
            Quat {
                w: (z.x - x.z) / s,
                x: (y.x + x.y) / s,
                y: 0.25 * s,
                z: (z.y + y.z) / s,
            }
        } else {
            let s = 2.0 * f64::sqrt(1.0 + m22 - m00 - m11);
            Quat {
                w: (x.y - y.x) / s,
                x: (z.x + x.z) / s,
                y: (z.y + y.z) / s,
                z: 0.25 * s,
            }
        };
        q.normalize()
    }
    pub fn length(self) -> f64 {
        f64::sqrt(self.x * self.x + self.y * self.y + self.z * self.z + self.w * self.w)
    }
    pub fn normalize(self) -> Quat {
        let l = self.length();
        if !(l > 1e-12 && l.is_finite()) {
            return Quat::IDENTITY;
        }
        let s = 1.0 / l;
        Quat {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
            w: self.w * s,
        }
    }
    pub fn conjugate(self) -> Quat {
        Quat {
            x: -self.x,
            y: -self.y,
            z: -self.z,
            w: self.w,
        }
    }
    pub fn mul_quat(self, o: Quat) -> Quat {
        Quat {
            w: self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
            x: self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            y: self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            z: self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
        }
    }
    /// Rotate `v` by this (unit) quaternion.
    pub fn rotate(self, v: Vec3) -> Vec3 {
        let u = Vec3::new(self.x, self.y, self.z);
        let t = u.cross(v) * 2.0;
        v + t * self.w + u.cross(t)
    }
    /// The rotation matrix of this (unit) quaternion.
    pub fn to_mat3(self) -> Mat3 {
        Mat3::from_cols(
            self.rotate(Vec3::X),
            self.rotate(Vec3::Y),
            self.rotate(Vec3::Z),
        )
    }
    /// Advance by angular velocity `omega_ws` (rad/s, world frame) over `dt` s, renormalised.
    pub fn integrate(self, omega_ws: Vec3, dt: f64) -> Quat {
        let h = 0.5 * dt;
        let dq = Quat {
            x: omega_ws.x * h,
            y: omega_ws.y * h,
            z: omega_ws.z * h,
            w: 0.0,
        }
        .mul_quat(self);
        Quat {
            x: self.x + dq.x,
            y: self.y + dq.y,
            z: self.z + dq.z,
            w: self.w + dq.w,
        }
        .normalize()
    }
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite() && self.w.is_finite()
    }
}

/// An angle `x` (rad) wrapped into [0, 2π] (2π itself only where `x + 2π` rounds up to it for a
/// tiny negative `x`, as with `rem_euclid`): exactly `x.rem_euclid(2π)`, bit for bit, without
/// its `fmod` for an angle that left [0, 2π) by less than a turn, as a wheel's drawing angle
/// does each step. On [2π, 4π) `x − 2π` is exact (Sterbenz), which is `fmod`'s exact
/// remainder; on (−2π, 0) `fmod` returns `x` and `rem_euclid` adds 2π, as here.
pub fn wrap_turn(x: f64) -> f64 {
    const TURN: f64 = core::f64::consts::TAU;
    if (0.0..TURN).contains(&x) {
        x
    } else if (TURN..2.0 * TURN).contains(&x) {
        x - TURN
    } else if x > -TURN && x < 0.0 {
        x + TURN
    } else {
        x.rem_euclid(TURN)
    }
}

/// Clamp `x` to `[lo, hi]`; NaN stays NaN (callers validate first).
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_rotation_matches_matrix_and_yaw_convention() {
        let q = Quat::from_yaw(core::f64::consts::FRAC_PI_2);
        let f = q.rotate(Vec3::Z);
        assert!(
            (f - Vec3::X).length() < 1e-12,
            "yaw 90° must face +X, got {f:?}"
        );
        let q = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize_or_zero(), 0.7);
        let v = Vec3::new(0.3, -1.2, 2.5);
        assert!((q.rotate(v) - q.to_mat3().mul_vec(v)).length() < 1e-12);
        assert!((q.conjugate().rotate(q.rotate(v)) - v).length() < 1e-12);
    }

    #[test]
    fn from_basis_inverts_to_mat3() {
        for (axis, angle) in [
            (Vec3::X, 0.3),
            (Vec3::Y, 3.1),
            (Vec3::new(1.0, -1.0, 2.0), -2.5),
            (Vec3::Z, std::f64::consts::PI - 1e-3),
        ] {
            let q = Quat::from_axis_angle(axis.normalize_or_zero(), angle);
            let m = q.to_mat3();
            let p = Quat::from_basis(m.cols[0], m.cols[1], m.cols[2]);
            let v = Vec3::new(0.2, 0.7, -1.3);
            assert!(
                (p.rotate(v) - q.rotate(v)).length() < 1e-9,
                "{axis:?} {angle}"
            );
        }
    }

    #[test]
    fn cross_matrix_is_the_cross_product() {
        let r = Vec3::new(0.4, -2.0, 1.5);
        let a = Vec3::new(-1.0, 0.5, 3.0);
        assert!((Mat3::cross(r).mul_vec(a) - r.cross(a)).length() < 1e-12);
    }

    #[test]
    fn rotation_arc_maps_from_onto_to() {
        for (a, b) in [
            (Vec3::Y, Vec3::new(0.3, 0.9, 0.1).normalize_or_zero()),
            (Vec3::Y, -Vec3::Y),
            (Vec3::X, Vec3::Z),
        ] {
            let q = Quat::from_rotation_arc(a, b);
            assert!((q.rotate(a) - b).length() < 1e-9, "{a:?} -> {b:?}");
        }
    }

    #[test]
    fn wrap_turn_is_rem_euclid_bit_for_bit() {
        let turn = core::f64::consts::TAU;
        let mut x = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut cases = vec![
            0.0,
            -0.0,
            turn,
            -turn,
            2.0 * turn,
            -2.0 * turn,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e300,
            -1e300,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
        ];
        // The 64 numbers on either side of each end of the fast paths.
        for edge in [0.0, turn, 2.0 * turn, -turn] {
            let (mut up, mut down) = (edge, edge);
            for _ in 0..64 {
                (up, down) = (up.next_up(), down.next_down());
                cases.extend([up, down]);
            }
        }
        for _ in 0..200_000 {
            // Mostly near the turn's range, some anywhere.
            let r = next();
            let u = (r >> 11) as f64 / (1u64 << 53) as f64;
            cases.push(if r & 7 == 0 {
                f64::from_bits(next())
            } else {
                (u * 6.0 - 2.5) * turn
            });
        }
        for c in cases {
            assert_eq!(
                wrap_turn(c).to_bits(),
                c.rem_euclid(turn).to_bits(),
                "x = {c:e}"
            );
        }
    }
}
