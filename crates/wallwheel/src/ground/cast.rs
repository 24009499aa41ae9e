//! Casts: a sphere (a ray when its radius is 0) swept along a line through the world, and the
//! exact test of one against a triangle, which the heightfield and the triangle mesh share.
//!
//! A triangle is two-sided: it is met from whichever side the sphere's centre starts on. A
//! sphere that already overlaps a triangle at the start and moves toward it meets it at
//! distance 0; one that moves away from it does not meet it (so a wheel under a bridge deck that
//! touches it from below is not pulled up onto it).

use super::Surface;
use crate::math::Vec3;

/// An opaque id of the body a cast hit, given by the world that owns it (in
/// `wallwheel-rapier`, the rigid body's handle); the library only passes it back.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(pub u64);

/// A sphere of `radius` whose centre moves from `origin` along `dir` for at most `max`.
///
/// ```
/// use wallwheel::{Cast, Ground, Plane, Vec3};
/// // A wheel of radius 0.3 m hanging 1 m above flat ground, cast straight down.
/// let hit = Plane::flat()
///     .cast(&Cast::sphere(Vec3::new(0.0, 1.0, 0.0), -Vec3::Y, 2.0, 0.3))
///     .unwrap();
/// assert!((hit.distance - 0.7).abs() < 1e-12);
/// assert_eq!(hit.normal_ws, Vec3::Y);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cast {
    /// Where the sphere's centre starts (world, m).
    pub origin: Vec3,
    /// Direction of travel (world, unit).
    pub dir: Vec3,
    /// Farthest travel of the centre (m), ≥ 0.
    pub max: f64,
    /// Sphere radius (m), ≥ 0; 0 casts a ray.
    pub radius: f64,
    /// Only surfaces that face the cast count: contact normal · (−dir) ≥ `facing`, in [−1, 1]
    /// (−1: any surface). A wheel sets it so that a wall is not taken for a floor.
    pub facing: f64,
}

impl Cast {
    /// A sphere cast that meets any surface.
    pub fn sphere(origin: Vec3, dir: Vec3, max: f64, radius: f64) -> Cast {
        Cast {
            origin,
            dir,
            max,
            radius,
            facing: -1.0,
        }
    }
    /// A ray (radius 0) that meets any surface.
    pub fn ray(origin: Vec3, dir: Vec3, max: f64) -> Cast {
        Cast::sphere(origin, dir, max, 0.0)
    }
    /// The same cast, meeting only surfaces whose normal faces it at least this much.
    pub fn facing(self, facing: f64) -> Cast {
        Cast { facing, ..self }
    }
    /// Whether the cast is usable: finite, unit direction (within 1e-6), max and radius ≥ 0.
    pub fn is_valid(&self) -> bool {
        self.origin.is_finite()
            && self.dir.is_finite()
            && libm::fabs(self.dir.length_squared() - 1.0) <= 1e-6
            && self.max.is_finite()
            && self.max >= 0.0
            && self.radius.is_finite()
            && self.radius >= 0.0
            && self.facing.is_finite()
    }

    /// The cast's first contact with the two-sided triangle `(a, b, c)`, exactly (the face,
    /// then, for a sphere, its edges and corners), if it comes no later than `before` (m) nor
    /// `max`: (distance (m), contact point, unit normal from the surface toward the centre), in
    /// the frame of the cast and the triangle. Only contacts that face the cast enough count
    /// (see `facing`); a degenerate triangle is never met. The heightfield and the mesh use
    /// this test; it is here for the grounds of other worlds (`wallwheel-rapier` runs it on
    /// Rapier's triangle meshes).
    pub fn triangle(&self, a: Vec3, b: Vec3, c: Vec3, before: f64) -> Option<(f64, Vec3, Vec3)> {
        triangle(self, a, b, c, before).map(|h| (h.t, h.point, h.normal))
    }
}

/// Where a cast first met the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Travel of the sphere's centre to the first contact (m), in [0, max].
    pub distance: f64,
    /// The contact point on the surface (world, m).
    pub point_ws: Vec3,
    /// Unit contact normal, from the surface toward the sphere's centre (world). On a face it
    /// is the face's normal; on an edge or a corner it points from there to the centre.
    pub normal_ws: Vec3,
    pub surface: Surface,
    /// The body hit, when the world is an engine's; `None` for the library's static grounds.
    pub body: Option<BodyId>,
    /// Velocity of the surface at the contact point (world, m/s); zero for static grounds.
    pub velocity_ws: Vec3,
}

impl Hit {
    /// A hit on static ground.
    pub fn fixed(distance: f64, point_ws: Vec3, normal_ws: Vec3, surface: Surface) -> Hit {
        Hit {
            distance,
            point_ws,
            normal_ws,
            surface,
            body: None,
            velocity_ws: Vec3::ZERO,
        }
    }
}

/// The first contact of a cast with one triangle: (distance, point, normal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TriHit {
    pub t: f64,
    pub point: Vec3,
    pub normal: Vec3,
}

/// The cast's first contact with triangle `(a, b, c)` if it comes before `best` (and within
/// `cast.max`), exactly: the face, then (spheres only) the three edges and three corners,
/// unless the centre's foot on the plane is too far outside the triangle for any of them to be
/// met by then ([`boundary_reach`]). Degenerate triangles (zero area) are never met.
pub(crate) fn triangle(cast: &Cast, a: Vec3, b: Vec3, c: Vec3, best: f64) -> Option<TriHit> {
    let limit = if cast.max < best { cast.max } else { best };
    let o = cast.origin;
    let d = cast.dir;
    let r = cast.radius;
    let n0 = (b - a).cross(c - a);
    let len = n0.length();
    if len.is_nan() || len <= 0.0 {
        return None;
    }
    // The plane's normal, toward the side the centre starts on.
    let mut n = n0 * (1.0 / len);
    let mut d0 = (o - a).dot(n);
    if d0 < 0.0 {
        n = -n;
        d0 = -d0;
    }
    let dn = d.dot(n);
    // No point of the triangle is met before the sphere meets its plane.
    if dn < 0.0 {
        let face_t = (d0 - r) / -dn;
        if face_t > limit {
            return None;
        }
        let tc = if face_t > 0.0 { face_t } else { 0.0 };
        let centre = o + d * tc;
        let p = centre - n * (centre - a).dot(n);
        // Where `p` lies against each edge's line: (edge × (p − its start))·n0, the distance
        // from the line times |n0|·|edge|, ≥ 0 on the triangle's side.
        let (ab, bc, ca) = (b - a, c - b, a - c);
        let sides = [
            ab.cross(p - a).dot(n0),
            bc.cross(p - b).dot(n0),
            ca.cross(p - c).dot(n0),
        ];
        let nn = len * len;
        let tol = -BARY_EPS * nn;
        if sides[0] >= tol && sides[1] >= tol && sides[2] >= tol {
            if -dn >= cast.facing {
                return Some(TriHit {
                    t: tc,
                    point: p,
                    normal: n,
                });
            }
            // The face is met but does not face the cast enough; an edge cannot do better
            // before it.
            return None;
        }
        if r == 0.0 {
            return None;
        }
        if face_t > 0.0 && -dn >= MIN_SKIP_DN {
            let reach = boundary_reach(cast, dn, face_t, limit);
            let far = |e: f64, edge: Vec3| e < 0.0 && e * e > reach * reach * nn * edge.dot(edge);
            if far(sides[0], ab) || far(sides[1], bc) || far(sides[2], ca) {
                return None;
            }
        }
    } else if d0 > r {
        // Moving along or away from the plane, and not touching it: never met.
        return None;
    }
    if r == 0.0 {
        return None;
    }
    // The edges a–b, b–c, c–a, then the corners a, b, c: each one met no later than the
    // best so far replaces it. (Spelled out: a loop over arrays of the points copied them.)
    let mut out: Option<TriHit> = None;
    let mut lim = limit;
    let mut take = |h: Option<TriHit>, lim: &mut f64| {
        if let Some(h) = h {
            *lim = h.t;
            out = Some(h);
        }
    };
    take(edge(cast, a, b, lim), &mut lim);
    take(edge(cast, b, c, lim), &mut lim);
    take(edge(cast, c, a, lim), &mut lim);
    take(corner(cast, a, lim), &mut lim);
    take(corner(cast, b, lim), &mut lim);
    take(corner(cast, c, lim), &mut lim);
    out
}

/// The farthest (m) from `p`, the centre's foot on the triangle's plane when the sphere
/// reaches the plane at `face_t` > 0, that the sphere can touch the plane no later than `limit`
/// (give or take [`BOUNDARY_SLACK`]). At `face_t + δ` the centre is `r − |dn|·δ` from the plane
/// and its foot `|d_t|·δ` from `p` (`d_t` the direction's part along the plane), so the sphere
/// meets the plane within `√(r² − (r − |dn|·δ)²) ≤ √(2·r·|dn|·δ)` of its foot: within
/// `|d_t|·δ + √(2·r·|dn|·δ)` of `p`, which grows with δ. A triangle farther than that from `p`
/// (beyond one of its edges' lines by more) has no edge or corner met by `limit`: the edge and
/// corner tests would find none, and are not run.
#[inline]
fn boundary_reach(cast: &Cast, dn: f64, face_t: f64, limit: f64) -> f64 {
    let o = cast.origin;
    let slack = BOUNDARY_SLACK
        * (cast.radius + limit + 1e-3 * (libm::fabs(o.x) + libm::fabs(o.y) + libm::fabs(o.z)));
    let delta = limit - face_t + slack;
    let along = (cast.dir.dot(cast.dir) - dn * dn).max(0.0);
    f64::sqrt(along) * delta + f64::sqrt(2.0 * cast.radius * -dn * delta)
}

/// How far past `limit` (relative to the radius, the limit and a thousandth of the origin's
/// coordinates) [`boundary_reach`] looks: the rounding of the edge and corner tests (about
/// 1e-15 of those lengths; where the plane is crossed at [`MIN_SKIP_DN`] or steeper, an edge's
/// quadratic is never worse conditioned than 1/[`MIN_SKIP_DN`]²) stays far inside it, so a
/// boundary contact they would find by `limit` is never skipped.
const BOUNDARY_SLACK: f64 = 1e-6;

/// [`boundary_reach`]'s skip is used only where the cast meets the plane at least this steeply
/// (−dir·n; 0.1: at 5.7° or more). An edge's direction lies in the plane, so its quadratic's
/// leading coefficient, |e|² − (dir·e)², is at least |e|²·dn²: well conditioned here.
const MIN_SKIP_DN: f64 = 0.1;

/// Barycentric tolerance of the inside test: a point this little outside a triangle (relative
/// to its size) counts as inside, so that a ray exactly along an edge two triangles share, or
/// a grid line of a heightfield, never slips between them through rounding.
const BARY_EPS: f64 = 1e-9;

/// First contact (before `limit`) of the sphere with the segment `p0`–`p1`'s side (the
/// cylinder of the sphere's radius around it, between its ends).
fn edge(cast: &Cast, p0: Vec3, p1: Vec3, limit: f64) -> Option<TriHit> {
    let (o, d, r) = (cast.origin, cast.dir, cast.radius);
    let e = p1 - p0;
    let ee = e.dot(e);
    let m = o - p0;
    let md = m.dot(e);
    let nd = d.dot(e);
    let qa = ee - nd * nd;
    let qb = ee * m.dot(d) - md * nd;
    let qc = ee * (m.dot(m) - r * r) - md * md;
    let t = if qc <= 0.0 {
        // Already within the radius of the line at the start: met at once if moving closer.
        if qb >= 0.0 {
            return None;
        }
        0.0
    } else {
        if qa.is_nan() || qa <= 1e-12 * ee || qb >= 0.0 {
            return None;
        }
        let disc = qb * qb - qa * qc;
        if disc < 0.0 {
            return None;
        }
        (-qb - f64::sqrt(disc)) / qa
    };
    if t.is_nan() || t > limit {
        return None;
    }
    let s = (md + t * nd) / ee;
    if !(0.0..=1.0).contains(&s) {
        return None;
    }
    contact(cast, t, p0 + e * s)
}

/// First contact (before `limit`) of the sphere with the point `v`.
fn corner(cast: &Cast, v: Vec3, limit: f64) -> Option<TriHit> {
    let (o, d, r) = (cast.origin, cast.dir, cast.radius);
    let m = o - v;
    let b = m.dot(d);
    let c = m.dot(m) - r * r;
    let t = if c <= 0.0 {
        if b >= 0.0 {
            return None;
        }
        0.0
    } else {
        if b >= 0.0 {
            return None;
        }
        let disc = b * b - c;
        if disc < 0.0 {
            return None;
        }
        -b - f64::sqrt(disc)
    };
    if t.is_nan() || t > limit {
        return None;
    }
    contact(cast, t, v)
}

/// The contact at travel `t` with surface point `q`: normal from `q` to the centre, if it faces
/// the cast enough.
#[inline]
fn contact(cast: &Cast, t: f64, q: Vec3) -> Option<TriHit> {
    let centre = cast.origin + cast.dir * t;
    let normal = (centre - q).try_normalize()?;
    if -normal.dot(cast.dir) < cast.facing {
        return None;
    }
    Some(TriHit {
        t,
        point: q,
        normal,
    })
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// The triangle test as it was before its edges and corners were skipped where
    /// [`boundary_reach`] shows that none is met in time: the reference that the bit-identity
    /// tests compare with (here and in the heightfield's). Also says whether it tried the edges
    /// and corners.
    pub(in crate::ground) fn triangle_before(
        cast: &Cast,
        a: Vec3,
        b: Vec3,
        c: Vec3,
        best: f64,
    ) -> (Option<TriHit>, bool) {
        let limit = if cast.max < best { cast.max } else { best };
        let o = cast.origin;
        let d = cast.dir;
        let r = cast.radius;
        let n0 = (b - a).cross(c - a);
        let len = n0.length();
        if len.is_nan() || len <= 0.0 {
            return (None, false);
        }
        let mut n = n0 * (1.0 / len);
        let mut d0 = (o - a).dot(n);
        if d0 < 0.0 {
            n = -n;
            d0 = -d0;
        }
        let dn = d.dot(n);
        if dn < 0.0 {
            let face_t = (d0 - r) / -dn;
            if face_t > limit {
                return (None, false);
            }
            let tc = if face_t > 0.0 { face_t } else { 0.0 };
            let centre = o + d * tc;
            let p = centre - n * (centre - a).dot(n);
            let tol = -BARY_EPS * len * len;
            if (b - a).cross(p - a).dot(n0) >= tol
                && (c - b).cross(p - b).dot(n0) >= tol
                && (a - c).cross(p - c).dot(n0) >= tol
            {
                let face = TriHit {
                    t: tc,
                    point: p,
                    normal: n,
                };
                return ((-dn >= cast.facing).then_some(face), false);
            }
        } else if d0 > r {
            return (None, false);
        }
        if r == 0.0 {
            return (None, false);
        }
        let mut out: Option<TriHit> = None;
        let mut lim = limit;
        let mut take = |h: Option<TriHit>, lim: &mut f64| {
            if let Some(h) = h {
                *lim = h.t;
                out = Some(h);
            }
        };
        take(edge(cast, a, b, lim), &mut lim);
        take(edge(cast, b, c, lim), &mut lim);
        take(edge(cast, c, a, lim), &mut lim);
        take(corner(cast, a, lim), &mut lim);
        take(corner(cast, b, lim), &mut lim);
        take(corner(cast, c, lim), &mut lim);
        (out, true)
    }

    /// The bits of a triangle test's answer, so that equal means bit-identical.
    pub(in crate::ground) fn bits(h: Option<TriHit>) -> Option<[u64; 7]> {
        h.map(|h| {
            [
                h.t, h.point.x, h.point.y, h.point.z, h.normal.x, h.normal.y, h.normal.z,
            ]
            .map(f64::to_bits)
        })
    }

    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*s >> 11) as f64) / ((1u64 << 53) as f64)
    }

    /// The skipped edge and corner tests change no answer: 200,000 random casts (wheel-like
    /// spheres near straight down, spheres and rays in any direction, radius 0 to 0.6 m) over
    /// random patches of 4 × 4 cells (flat, tilted or rough; cells of 0.3 to 2.5 m; up to 10 km
    /// from the origin), each against the patch's 32 triangles in turn with the nearest hit so
    /// far as the bound (as a heightfield cast runs them), give bit for bit what the test gave
    /// before; many of them are ones where it went on to the edges and corners and found none.
    #[test]
    fn skipping_edges_out_of_reach_changes_no_answer() {
        let mut seed = 99;
        let (mut tests, mut boundary_none) = (0usize, 0usize);
        for k in 0..200_000 {
            let s = &mut seed;
            let cell = 0.3 + 2.2 * lcg(s);
            let far = [0.0, 500.0, 10_000.0][k % 3];
            let (x0, z0) = (far * (lcg(s) - 0.5), far * (lcg(s) - 0.5));
            let (gx, gz) = (0.3 * (lcg(s) - 0.5), 0.3 * (lcg(s) - 0.5));
            let rough = [0.0, 0.0, 0.02, 0.3][k % 4] * cell * lcg(s);
            let base = 10.0 * (lcg(s) - 0.5);
            let mut hs = [[0.0; 5]; 5];
            for (j, row) in hs.iter_mut().enumerate() {
                for (i, h) in row.iter_mut().enumerate() {
                    let (x, z) = (i as f64 * cell, j as f64 * cell);
                    *h = base + gx * x + gz * z + rough * (lcg(s) - 0.5);
                }
            }
            let v = |i: usize, j: usize| {
                Vec3::new(x0 + i as f64 * cell, hs[j][i], z0 + j as f64 * cell)
            };
            let (px, pz) = (cell * (1.0 + 2.0 * lcg(s)), cell * (1.0 + 2.0 * lcg(s)));
            let o = Vec3::new(
                x0 + px,
                base + gx * px + gz * pz + 1.2 * lcg(s) - 0.1,
                z0 + pz,
            );
            let (dir, r) = match k % 4 {
                0 | 1 => {
                    let tilt = 0.5 * lcg(s);
                    let d = Vec3::new(tilt * (lcg(s) - 0.5), -1.0, tilt * (lcg(s) - 0.5));
                    (
                        d.normalize_or_zero(),
                        if k % 4 == 0 { 0.33 } else { 0.6 * lcg(s) },
                    )
                }
                2 => (
                    Vec3::new(lcg(s) - 0.5, lcg(s) - 0.5, lcg(s) - 0.5).normalize_or_zero(),
                    0.6 * lcg(s),
                ),
                _ => (
                    Vec3::new(lcg(s) - 0.5, -0.5, lcg(s) - 0.5).normalize_or_zero(),
                    0.0,
                ),
            };
            let facing = if lcg(s) < 0.5 { 0.2 } else { -1.0 };
            let cast = Cast::sphere(o, dir, 2.0 * lcg(s), r).facing(facing);
            let mut best = f64::INFINITY;
            for j in 0..4 {
                for i in 0..4 {
                    let (v00, v10, v01, v11) = (v(i, j), v(i + 1, j), v(i, j + 1), v(i + 1, j + 1));
                    for (a, b, c) in [(v00, v10, v11), (v00, v11, v01)] {
                        let (before, boundary) = triangle_before(&cast, a, b, c, best);
                        let now = triangle(&cast, a, b, c, best);
                        assert_eq!(bits(now), bits(before), "{cast:?} {a:?} {b:?} {c:?} {best}");
                        tests += 1;
                        boundary_none += (boundary && before.is_none()) as usize;
                        if let Some(h) = now {
                            best = best.min(h.t);
                        }
                    }
                }
            }
        }
        assert!(boundary_none > 1_000_000, "{boundary_none} of {tests}");
    }

    fn tri() -> (Vec3, Vec3, Vec3) {
        (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 2.0),
        )
    }

    /// A sphere falling onto the face touches it when its centre is one radius above it.
    #[test]
    fn sphere_meets_the_face_one_radius_above_it() {
        let (a, b, c) = tri();
        let cast = Cast::sphere(Vec3::new(0.5, 3.0, 0.5), -Vec3::Y, 10.0, 0.5);
        let h = triangle(&cast, a, b, c, f64::INFINITY).unwrap();
        assert_eq!(h.t, 2.5);
        assert_eq!(h.normal, Vec3::Y);
        assert_eq!(h.point, Vec3::new(0.5, 0.0, 0.5));
        // From below, the same triangle is met from its other side.
        let up = Cast::sphere(Vec3::new(0.5, -3.0, 0.5), Vec3::Y, 10.0, 0.5);
        let h = triangle(&up, a, b, c, f64::INFINITY).unwrap();
        assert_eq!((h.t, h.normal), (2.5, -Vec3::Y));
        // Moving away, or not far enough: no contact.
        let away = Cast::sphere(Vec3::new(0.5, 3.0, 0.5), Vec3::Y, 10.0, 0.5);
        assert!(triangle(&away, a, b, c, f64::INFINITY).is_none());
        let short = Cast::sphere(Vec3::new(0.5, 3.0, 0.5), -Vec3::Y, 2.0, 0.5);
        assert!(triangle(&short, a, b, c, f64::INFINITY).is_none());
    }

    /// Beside the triangle, the sphere meets its edge: the normal points from the edge to the
    /// centre, and the distance solves |centre − edge point| = r.
    #[test]
    fn sphere_beside_the_face_meets_the_edge() {
        let (a, b, c) = tri();
        // Centre 0.3 m outside the edge a–b (z = 0), radius 0.5: touches at height 0.4.
        let cast = Cast::sphere(Vec3::new(1.0, 2.0, -0.3), -Vec3::Y, 10.0, 0.5);
        let h = triangle(&cast, a, b, c, f64::INFINITY).unwrap();
        assert!((h.t - 1.6).abs() < 1e-12, "{}", h.t);
        assert!((h.point - Vec3::new(1.0, 0.0, 0.0)).length() < 1e-12);
        assert!((h.normal - Vec3::new(0.0, 0.8, -0.6)).length() < 1e-12);
        // Near a corner, the corner.
        let cast = Cast::sphere(Vec3::new(-0.3, 2.0, -0.3), -Vec3::Y, 10.0, 0.5);
        let h = triangle(&cast, a, b, c, f64::INFINITY).unwrap();
        assert!((h.point - a).length() < 1e-12);
        let expected = 2.0 - f64::sqrt(0.25 - 0.18);
        assert!((h.t - expected).abs() < 1e-12);
        // A ray beside the face misses it.
        let ray = Cast::ray(Vec3::new(1.0, 2.0, -0.3), -Vec3::Y, 10.0);
        assert!(triangle(&ray, a, b, c, f64::INFINITY).is_none());
    }

    /// A sphere that starts overlapping the face and moves into it meets it at once; the
    /// facing filter drops a face that is a wall to the cast.
    #[test]
    fn overlap_at_the_start_and_the_facing_filter() {
        let (a, b, c) = tri();
        let cast = Cast::sphere(Vec3::new(0.5, 0.2, 0.5), -Vec3::Y, 1.0, 0.5);
        let h = triangle(&cast, a, b, c, f64::INFINITY).unwrap();
        assert_eq!(h.t, 0.0);
        let dir = Vec3::new(0.0, -0.1, 1.0).normalize_or_zero();
        let wall = Cast::ray(Vec3::new(0.5, 0.1, 0.2), dir, 100.0).facing(0.2);
        assert!(triangle(&wall, a, b, c, f64::INFINITY).is_none());
        assert!(triangle(
            &Cast {
                facing: -1.0,
                ..wall
            },
            a,
            b,
            c,
            f64::INFINITY
        )
        .is_some());
        // A degenerate triangle is never met.
        assert!(triangle(&cast, a, a, b, f64::INFINITY).is_none());
    }
}
