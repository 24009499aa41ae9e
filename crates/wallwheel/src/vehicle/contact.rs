//! Stage 3, contact queries: where each wheel and each chassis corner meets the ground.

use crate::body::RigidBody;
use crate::ground::{BodyId, Cast, Ground, SurfaceKind};
use crate::math::Vec3;
use crate::settings::{Contact, VehicleSettings};

/// A suspension axis (or a chassis corner's normal) counts only against ground whose normal is
/// within acos(0.2) ≈ 78° of it; nearer to parallel, the ground is a wall, not a floor.
pub(crate) const MIN_NORMAL_COS: f64 = 0.2;
/// A rigid wheel reaches this far (m) below its fixed length: a speculative contact.
pub(crate) const SPECULATIVE: f64 = 0.05;
/// A chassis corner makes a contact row when it could reach the ground within the step, give
/// or take this much (m): its approach speed × dt plus this slop for the ground's curvature
/// and the step's rotation. (It was the 5 cm of [`SPECULATIVE`]: the bench box's floor hovers
/// 3 cm above the ground, and its four lower corners were live rows of zero impulse every
/// step.)
const CORNER_SLOP: f64 = 0.01;
/// A chassis corner's ray reaches past the corner's end point by [`CORNER_SLOP`] divided by
/// this (5 cm): as far as a surface can lie past the end point and still be within the slop of
/// it, for a surface the ray meets at asin(0.2) ≈ 11.5° or steeper; a shallower one is seen
/// only closer. (The ray's end point already counts the corner's own motion; a ground that
/// moves toward the corner — an engine's body — is seen when it is that close to the end
/// point, a step later than a margin for its speed would see it. The margin was 25 cm, and
/// every step the rays of a car riding on its wheels reached into the ground under it and
/// could not be skipped.)
const CORNER_GRAZE: f64 = 0.2;
/// Friction of the chassis scraping the ground, as a fraction of the surface's.
const CHASSIS_FRICTION: f64 = 0.5;

/// One wheel's contact with the ground this step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WheelContact {
    pub point_ws: Vec3,
    pub normal_ws: Vec3,
    pub center_ws: Vec3,
    /// Suspension length at contact (m), in [0, rest length] (a rigid wheel's speculative
    /// contact reaches [`SPECULATIVE`] farther).
    pub length: f64,
    /// Coulomb limit μ_s (surface × tyre).
    pub friction: f64,
    pub surface: SurfaceKind,
    /// The engine body the wheel stands on, if any.
    pub body: Option<BodyId>,
    /// Velocity of the ground at the contact point (world, m/s).
    pub ground_velocity_ws: Vec3,
}

/// One chassis corner touching the ground, or close enough to touch it within the step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CornerContact {
    pub point_ws: Vec3,
    pub normal_ws: Vec3,
    /// Distance from the ground along the normal (m), negative when penetrating.
    pub separation: f64,
    /// Coulomb coefficient of the chassis on this surface.
    pub friction: f64,
    /// Velocity of the ground at the contact point (world, m/s).
    pub ground_velocity_ws: Vec3,
}

/// Each wheel's contact: one cast of a sphere of the wheel's radius from its mount along the
/// suspension axis (the body's −Y), as far as the suspension reaches, meeting only surfaces
/// within acos([`MIN_NORMAL_COS`]) of the axis. The hit's distance is the suspension length.
pub(crate) fn query_wheels<G: Ground + ?Sized>(
    s: &VehicleSettings,
    mounts_vs: &[Vec3; 4],
    b: &RigidBody,
    ground: &G,
) -> [Option<WheelContact>; 4] {
    let (_, up, _) = b.axes_ws();
    let down = -up;
    let r = s.body.wheel_radius;
    let reach = match s.suspension.contact {
        Contact::Suspension => s.suspension.suspension_rest_length,
        Contact::Rigid => s.suspension.suspension_rest_length + SPECULATIVE,
    };
    let mut out = [None; 4];
    for (slot, m) in out.iter_mut().zip(mounts_vs) {
        let mount = b.point_ws(*m);
        let cast = Cast::sphere(mount, down, reach, r).facing(MIN_NORMAL_COS);
        let Some(hit) = ground.cast(&cast) else {
            continue;
        };
        *slot = Some(WheelContact {
            point_ws: hit.point_ws,
            normal_ws: hit.normal_ws,
            center_ws: mount + down * hit.distance,
            length: hit.distance,
            friction: hit.surface.friction * s.tyre.tyre_grip,
            surface: hit.surface.kind,
            body: hit.body,
            ground_velocity_ws: hit.velocity_ws,
        });
    }
    out
}

/// Chassis box corners touching the world, or close enough to touch it within this step
/// (speculative: closer than [`CORNER_SLOP`] plus the corner's approach speed × dt; a corner
/// hovering farther above the ground than it can close in the step makes no row).
///
/// Each corner casts a ray from the chassis box's centre to where the corner will be at the end
/// of the step, and a little past it ([`CORNER_SLOP`] divided by [`CORNER_GRAZE`]). The rays
/// are skipped together where the ground cannot reach the part of their box above the lowest
/// point they reach along the car's up axis ([`Ground::may_touch_above`]): a car riding on its
/// wheels, on a slope too, casts no corner.
/// A surface between the car and there is one the corner is inside of or would pass through:
/// floors, walls and ceilings alike, and a corner that is already inside the world is seen from
/// inside the car. The contact is the surface's plane at the hit, at the corner's distance from
/// it. (The plane under the corner alone would miss a wall the corner drives into; a ray on past
/// the corner's end point would take the plane of a curb's flank for a wall the corner passes
/// over.)
pub(crate) fn query_corners<G: Ground + ?Sized>(
    centre_vs: Vec3,
    half_vs: Vec3,
    b: &RigidBody,
    ground: &G,
    dt: f64,
) -> [Option<CornerContact>; 8] {
    let centre = b.point_ws(centre_vs);
    let (x, up, z) = b.axes_ws();
    let w = b.angular_velocity_ws;
    // The box's half-axes e (world, m), and each moved by ω × e over the step (to first order,
    // as a corner's velocity moves it): a corner is the centre plus ± each half-axis, so it
    // and its motion are sums of these.
    let half = [x * half_vs.x, up * half_vs.y, z * half_vs.z];
    let moved = half.map(|e| e + w.cross(e) * dt);
    let vc = b.velocity_at(centre);
    let travel = vc * dt;
    let mut out = [None; 8];
    // Where each ray ends, and the box around every ray and the lowest any ray goes along the
    // car's up axis, first: where the ground cannot pass through the part of that box above
    // that level (a car riding on its wheels, on a slope too), no corner casts at all.
    let mut rays = [(Vec3::ZERO, 0.0, Vec3::ZERO); 8];
    let (mut lo, mut hi) = (centre, centre);
    let centre_level = up.dot(centre);
    let mut level = centre_level;
    for (k, ray) in rays.iter_mut().enumerate() {
        let s = corner_signs(k);
        // From the centre to where the corner is at the end of the step.
        let to = travel + moved[0] * s.x + moved[1] * s.y + moved[2] * s.z;
        let reach = to.length() + CORNER_SLOP / CORNER_GRAZE;
        let dir = to.try_normalize().unwrap_or(Vec3::ZERO);
        let end = centre + dir * reach;
        lo = lo.min(end);
        hi = hi.max(end);
        level = level.min(up.dot(end));
        *ray = (dir, reach, end);
    }
    if !ground.may_touch_above(lo, hi, up, level) {
        return out;
    }
    for (k, (slot, &(dir, reach, end))) in out.iter_mut().zip(&rays).enumerate() {
        if dir == Vec3::ZERO {
            continue;
        }
        // A ray toward an upper corner, tested alone as well (its box above the centre): on
        // open ground nothing reaches it (bench heightfield: 31,783 -> 31,296 instructions a
        // vehicle-step; a mesh's test costs what it saves, so the lower rays are not tested).
        if up.dot(dir) > 0.0
            && !ground.may_touch_above(
                centre.min(end),
                centre.max(end),
                up,
                centre_level.min(up.dot(end)),
            )
        {
            continue;
        }
        let Some(hit) = ground.cast(&Cast::ray(centre, dir, reach)) else {
            continue;
        };
        let s = corner_signs(k);
        let d = half[0] * s.x + half[1] * s.y + half[2] * s.z;
        let p = centre + d;
        let vp = vc + w.cross(d);
        let n = hit.normal_ws;
        let sep = (p - hit.point_ws).dot(n);
        let approach = -(vp - hit.velocity_ws).dot(n);
        if sep > CORNER_SLOP + approach.max(0.0) * dt {
            continue;
        }
        *slot = Some(CornerContact {
            point_ws: p,
            normal_ws: n,
            separation: sep,
            friction: hit.surface.friction * CHASSIS_FRICTION,
            ground_velocity_ws: hit.velocity_ws,
        });
    }
    out
}

/// Chassis corner `k` (vehicle space, m) of the box at `centre` with half-size `half`.
pub(crate) fn corner_vs(k: usize, centre: Vec3, half: Vec3) -> Vec3 {
    let s = corner_signs(k);
    centre + Vec3::new(s.x * half.x, s.y * half.y, s.z * half.z)
}

/// The signs (±1) of chassis corner `k`'s half-axes along the body's x, y and z: bit 0 clear
/// +x, bit 1 clear −y (the lower corners first), bit 2 clear +z.
pub(crate) fn corner_signs(k: usize) -> Vec3 {
    let sign = |bit: usize, clear: f64| if k & bit == 0 { clear } else { -clear };
    Vec3::new(sign(1, 1.0), sign(2, -1.0), sign(4, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::{Heightfield, Plane, Surface};

    fn body_at(y: f64) -> RigidBody {
        let mut b = RigidBody::new(1000.0, Vec3::new(1000.0, 1000.0, 1000.0));
        b.position_ws = Vec3::new(0.0, y, 0.0);
        b
    }

    /// On flat ground a wheel's sphere touches at its lowest point: suspension length =
    /// mount height above ground − radius, contact point straight below the centre.
    #[test]
    fn wheel_on_flat_ground_touches_below_its_centre() {
        let s = VehicleSettings::bmw320i();
        let mounts = [0, 1, 2, 3].map(|i| s.mount_vs(i));
        let b = body_at(0.6);
        let c = query_wheels(&s, &mounts, &b, &Plane::flat());
        for k in c {
            let k = k.expect("in reach");
            assert!((k.length - (0.6 - 0.344)).abs() < 1e-12);
            assert!((k.point_ws.y).abs() < 1e-12);
            assert!((k.point_ws - (k.center_ws - Vec3::Y * 0.344)).length() < 1e-12);
        }
        // Lifted beyond the rest length, no wheel reaches the ground.
        let high = body_at(0.344 + 0.33);
        let c = query_wheels(&s, &mounts, &high, &Plane::flat());
        assert!(c.iter().all(Option::is_none));
    }

    /// A 10 cm step under the front of a tyre: the wheel's sphere meets the step's edge before
    /// its lowest point reaches the ground, so the suspension shortens and the normal tilts
    /// back toward the wheel centre.
    #[test]
    fn the_sphere_meets_a_step_ahead_of_the_tyre() {
        let s = VehicleSettings::bmw320i();
        let mounts = [0, 1, 2, 3].map(|i| s.mount_vs(i));
        let step_z = s.body.cg_to_front + 0.1;
        let g = Heightfield::from_fn(
            201,
            201,
            0.01,
            (-1.0, 0.0),
            |_, z| if z >= step_z { 0.1 } else { 0.0 },
            |_, _| Surface::ASPHALT,
        )
        .unwrap();
        let b = body_at(0.6);
        let c = query_wheels(&s, &mounts, &b, &g);
        let front = c[0].expect("front wheel touches");
        assert!(front.length < 0.6 - 0.344, "shortened: {}", front.length);
        assert!(
            front.normal_ws.z < 0.0,
            "pushes back: {:?}",
            front.normal_ws
        );
    }

    /// Beside a cliff that rises above the car, the corners on its side touch it, the upper ones
    /// too (their rays, which point up from the centre, are tested and cast on their own).
    #[test]
    fn upper_corners_touch_a_cliff_beside_the_car() {
        let half = Vec3::new(0.5, 0.5, 0.5);
        let cliff = Heightfield::from_fn(
            201,
            201,
            0.01,
            (-1.0, -1.0),
            |x, _| if x >= 0.51 { 3.0 } else { 0.0 },
            |_, _| Surface::ASPHALT,
        )
        .unwrap();
        let k = query_corners(Vec3::ZERO, half, &body_at(1.0), &cliff, 1.0 / 60.0);
        for (i, k) in k.iter().enumerate() {
            let c = corner_signs(i) * 0.5;
            assert_eq!(k.is_some(), c.x > 0.0, "corner {c:?}: {k:?}");
            if let Some(k) = k {
                assert!(k.separation < 0.02 && k.normal_ws.x < -0.9, "{k:?}");
            }
        }
    }

    /// A box sunk into flat ground, tilted and turning: each lower corner's contact is the
    /// corner where `point_ws` puts it, at its depth below the plane; the corners are built
    /// from the box's half-axes, so this checks that sum against the body's own transform.
    #[test]
    fn corner_contacts_are_at_the_corners_of_the_turned_box() {
        let (centre, half) = (Vec3::new(0.1, 0.2, -0.3), Vec3::new(0.9, 0.4, 2.2));
        let mut b = body_at(0.45);
        b.orientation =
            crate::math::Quat::from_axis_angle(Vec3::new(0.3, 1.0, -0.2).normalize_or_zero(), 0.7);
        b.velocity_ws = Vec3::new(3.0, -0.5, 12.0);
        b.angular_velocity_ws = Vec3::new(0.4, -1.1, 0.2);
        let k = query_corners(centre, half, &b, &Plane::flat(), 1.0 / 60.0);
        let mut touching = 0;
        for (i, k) in k.iter().enumerate() {
            let p = b.point_ws(corner_vs(i, centre, half));
            if p.y > 0.0 {
                continue;
            }
            let k = k.unwrap_or_else(|| panic!("corner {i} at {p:?} is under the ground"));
            assert!(
                (k.point_ws - p).length() < 1e-12,
                "{:?} against {p:?}",
                k.point_ws
            );
            assert!((k.separation - p.y).abs() < 1e-12);
            touching += 1;
        }
        assert!(
            touching >= 2,
            "the box should be sunk: {touching} corners under"
        );
    }

    /// A box hovering 3 cm above the ground and pitching: the corners its turning swings down
    /// faster than the gap closes in the step (the front ones at 3.3 m/s, 5.5 cm in 1/60 s) are
    /// contacts and the ones it lifts are not; pitching the other way swaps them, and without
    /// turning none touches. Only the turning moves the corners here, so this checks each
    /// half-axis's motion over the step.
    #[test]
    fn a_pitching_box_touches_with_the_corners_it_swings_down() {
        let half = Vec3::new(0.9, 0.4, 2.2);
        let dt = 1.0 / 60.0;
        let lower_front = |k: usize| {
            let s = corner_signs(k);
            (s.y < 0.0, s.z > 0.0)
        };
        for (pitch, front_down) in [(1.5, true), (-1.5, false)] {
            let mut b = body_at(0.43);
            b.angular_velocity_ws = Vec3::new(pitch, 0.0, 0.0);
            let k = query_corners(Vec3::ZERO, half, &b, &Plane::flat(), dt);
            for (i, k) in k.iter().enumerate() {
                let (lower, front) = lower_front(i);
                assert_eq!(
                    k.is_some(),
                    lower && front == front_down,
                    "corner {i}: {k:?}"
                );
                if let Some(k) = k {
                    assert!((k.separation - 0.03).abs() < 1e-12, "{k:?}");
                }
            }
        }
        let still = query_corners(Vec3::ZERO, half, &body_at(0.43), &Plane::flat(), dt);
        assert!(still.iter().all(Option::is_none));
    }

    /// A corner 5 mm above the ground is a speculative contact; one hovering 3 cm above it
    /// (the bench box's floor) is none while it does not move, but is one when it falls at
    /// 2 m/s (it would close the gap within the 1/60 s step).
    #[test]
    fn corners_within_the_speculative_margin_are_contacts() {
        // A box of no width or length: its lower corners 0.5 m under the centre.
        let half = Vec3::new(0.0, 0.5, 0.0);
        let dt = 1.0 / 60.0;
        let near = query_corners(Vec3::ZERO, half, &body_at(0.505), &Plane::flat(), dt);
        let k = near[0].expect("speculative contact");
        assert!((k.separation - 0.005).abs() < 1e-12);
        let hover = query_corners(Vec3::ZERO, half, &body_at(0.53), &Plane::flat(), dt);
        assert!(hover.iter().all(Option::is_none));
        let mut falling = body_at(0.53);
        falling.velocity_ws = Vec3::new(0.0, -2.0, 0.0);
        let fall = query_corners(Vec3::ZERO, half, &falling, &Plane::flat(), dt);
        assert!(fall[0].is_some());
        let far = query_corners(Vec3::ZERO, half, &body_at(0.7), &Plane::flat(), 1.0 / 60.0);
        assert!(far.iter().all(Option::is_none));
    }
}
