//! Triangle-mesh ground: any geometry (bridges, tunnels, overpasses, walls), queried through
//! parry's bounding-volume hierarchy with the same exact sphere–triangle test the heightfield
//! uses.

use super::cast::{self, Cast, Hit, TriHit};
use super::{Ground, GroundSample, Heightfield, Surface};
use crate::math::Vec3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhNode, TraversalAction};
use std::sync::Arc;

/// Why a mesh could not be built or loaded. Every variant names what was wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    /// No triangles at all (an empty file, or only points and lines).
    NoTriangles,
    /// Vertex `index` has a coordinate that is NaN or infinite.
    NotFinite { index: usize, value: [f64; 3] },
    /// Every one of the `count` triangles has zero area.
    OnlyDegenerate { count: usize },
    /// More than [`Mesh::MAX_TRIANGLES`] triangles.
    TooManyTriangles { count: usize },
    /// Triangle `triangle` names vertex `vertex`, but there are only `vertices`.
    BadIndex {
        triangle: usize,
        vertex: u64,
        vertices: usize,
    },
    /// More than 256 surfaces.
    TooManySurfaces,
    /// The file could not be read (missing, unreadable, too large).
    Read(String),
    /// The file is not valid in its format (the parser's message).
    Format(String),
    /// A file extension the loaders do not know.
    Unsupported(String),
}

impl core::fmt::Display for MeshError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            MeshError::NoTriangles => write!(f, "the mesh has no triangles"),
            MeshError::NotFinite { index, value } => write!(
                f,
                "vertex {index} is ({}, {}, {}): every coordinate must be finite",
                value[0], value[1], value[2]
            ),
            MeshError::OnlyDegenerate { count } => write!(
                f,
                "all {count} triangles are degenerate (zero area): no surface to drive on"
            ),
            MeshError::TooManyTriangles { count } => write!(
                f,
                "{count} triangles: at most {} (5 M)",
                Mesh::MAX_TRIANGLES
            ),
            MeshError::BadIndex {
                triangle,
                vertex,
                vertices,
            } => write!(
                f,
                "triangle {triangle} uses vertex {vertex}, but there are {vertices} vertices"
            ),
            MeshError::TooManySurfaces => write!(f, "more than 256 surfaces"),
            MeshError::Read(m) => write!(f, "{m}"),
            MeshError::Format(m) => write!(f, "not a valid mesh file: {m}"),
            MeshError::Unsupported(ext) => write!(
                f,
                "unsupported mesh format \"{ext}\": expected .obj, .gltf or .glb"
            ),
        }
    }
}
impl std::error::Error for MeshError {}

/// A static ground of triangles, two-sided, each with a surface, in world coordinates (m).
///
/// Cloning is cheap: the triangles and their hierarchy are shared.
///
/// ```
/// use wallwheel::{Cast, Ground, Mesh, Surface, Vec3};
/// // One 20 m square at y = 1, as two triangles.
/// let v = [(-10.0, -10.0), (10.0, -10.0), (10.0, 10.0), (-10.0, 10.0)]
///     .map(|(x, z)| Vec3::new(x, 1.0, z));
/// let mesh = Mesh::new(v.to_vec(), vec![[0, 1, 2], [0, 2, 3]], vec![0, 0], vec![Surface::ASPHALT])
///     .unwrap();
/// let hit = mesh.cast(&Cast::ray(Vec3::new(2.0, 5.0, 3.0), -Vec3::Y, 10.0)).unwrap();
/// assert_eq!(hit.distance, 4.0);
/// assert_eq!(mesh.sample(2.0, 3.0).unwrap().height, 1.0);
/// ```
#[derive(Clone)]
pub struct Mesh {
    data: Arc<MeshData>,
}

struct MeshData {
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// Index into `surfaces`, one per triangle.
    surface_of: Vec<u8>,
    surfaces: Vec<Surface>,
    bvh: Bvh,
    mins: Vec3,
    maxs: Vec3,
}

impl core::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Mesh")
            .field("vertices", &self.data.vertices.len())
            .field("triangles", &self.data.triangles.len())
            .field("surfaces", &self.data.surfaces)
            .field("mins", &self.data.mins)
            .field("maxs", &self.data.maxs)
            .finish()
    }
}

impl PartialEq for Mesh {
    fn eq(&self, o: &Mesh) -> bool {
        Arc::ptr_eq(&self.data, &o.data)
            || (self.data.vertices == o.data.vertices
                && self.data.triangles == o.data.triangles
                && self.data.surface_of == o.data.surface_of
                && self.data.surfaces == o.data.surfaces)
    }
}

impl Mesh {
    /// The most triangles a mesh may have: 5 000 000.
    pub const MAX_TRIANGLES: usize = 5_000_000;

    /// A mesh of `triangles` (indices into `vertices`, world m), triangle `k` of surface
    /// `surfaces[surface_of[k]]` (a `surface_of` shorter than the triangles gives the rest
    /// `surfaces[0]`, or asphalt when there are none). Triangles of zero area are dropped.
    /// Errors: no triangles, more than [`Mesh::MAX_TRIANGLES`], an index past the vertices, a
    /// vertex that is not finite, only degenerate triangles, more than 256 surfaces.
    pub fn new(
        vertices: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        surface_of: Vec<u8>,
        surfaces: Vec<Surface>,
    ) -> Result<Mesh, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::NoTriangles);
        }
        if triangles.len() > Self::MAX_TRIANGLES {
            return Err(MeshError::TooManyTriangles {
                count: triangles.len(),
            });
        }
        if surfaces.len() > 256 {
            return Err(MeshError::TooManySurfaces);
        }
        let surfaces = if surfaces.is_empty() {
            vec![Surface::ASPHALT]
        } else {
            surfaces
        };
        for (k, t) in triangles.iter().enumerate() {
            for &i in t {
                if i as usize >= vertices.len() {
                    return Err(MeshError::BadIndex {
                        triangle: k,
                        vertex: i as u64,
                        vertices: vertices.len(),
                    });
                }
            }
        }
        // Only the vertices a triangle uses must be finite.
        let mut used = vec![false; vertices.len()];
        for t in &triangles {
            for &i in t {
                used[i as usize] = true;
            }
        }
        if let Some(index) = (0..vertices.len()).find(|&i| used[i] && !vertices[i].is_finite()) {
            return Err(MeshError::NotFinite {
                index,
                value: vertices[index].to_array(),
            });
        }
        let count = triangles.len();
        let mut kept = Vec::with_capacity(count);
        let mut kept_surface = Vec::with_capacity(count);
        for (k, t) in triangles.into_iter().enumerate() {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let n = (b - a).cross(c - a);
            if n.length_squared() > 0.0 {
                kept.push(t);
                let s = surface_of.get(k).copied().unwrap_or(0);
                kept_surface.push(if (s as usize) < surfaces.len() { s } else { 0 });
            }
        }
        if kept.is_empty() {
            return Err(MeshError::OnlyDegenerate { count });
        }
        let aabbs: Vec<Aabb> = kept
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                Aabb::new(
                    PVec::new(
                        a.x.min(b.x).min(c.x),
                        a.y.min(b.y).min(c.y),
                        a.z.min(b.z).min(c.z),
                    ),
                    PVec::new(
                        a.x.max(b.x).max(c.x),
                        a.y.max(b.y).max(c.y),
                        a.z.max(b.z).max(c.z),
                    ),
                )
            })
            .collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
        let root = bvh.root_aabb();
        let v = |p: PVec| Vec3::new(p.x, p.y, p.z);
        Ok(Mesh {
            data: Arc::new(MeshData {
                vertices,
                triangles: kept,
                surface_of: kept_surface,
                surfaces,
                bvh,
                mins: v(root.mins),
                maxs: v(root.maxs),
            }),
        })
    }

    /// The same triangles as a heightfield (two a cell, the same diagonal, the same vertex
    /// positions and surfaces): a mesh that must answer every cast as the heightfield does.
    pub fn from_heightfield(h: &Heightfield) -> Result<Mesh, MeshError> {
        h.validate().map_err(|e| MeshError::Format(e.0))?;
        let (nx, nz) = (h.nx, h.nz);
        let mut vertices = Vec::with_capacity(nx * nz);
        for j in 0..nz {
            for i in 0..nx {
                vertices.push(Vec3::new(
                    h.origin_x + i as f64 * h.cell,
                    h.heights[j * nx + i],
                    h.origin_z + j as f64 * h.cell,
                ));
            }
        }
        let mut triangles = Vec::with_capacity(2 * (nx - 1) * (nz - 1));
        let mut surface_of = Vec::with_capacity(triangles.capacity());
        for j in 0..nz - 1 {
            for i in 0..nx - 1 {
                let k = |i: usize, j: usize| (j * nx + i) as u32;
                let (v00, v10, v01, v11) = (k(i, j), k(i + 1, j), k(i, j + 1), k(i + 1, j + 1));
                triangles.push([v00, v10, v11]);
                triangles.push([v00, v11, v01]);
                let s = h.surface_map[j * (nx - 1) + i];
                surface_of.push(s);
                surface_of.push(s);
            }
        }
        Mesh::new(vertices, triangles, surface_of, h.surfaces.clone())
    }

    /// Triangles after degenerate ones were dropped.
    pub fn triangle_count(&self) -> usize {
        self.data.triangles.len()
    }

    /// Vertex positions (world, m).
    pub fn vertices(&self) -> &[Vec3] {
        &self.data.vertices
    }

    /// Triangles as vertex indices.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.data.triangles
    }

    /// The surface of triangle `k`.
    pub fn surface(&self, k: usize) -> Surface {
        self.data.surfaces[self.data.surface_of[k] as usize]
    }

    /// Each triangle's index into [`Mesh::surfaces`] (one per triangle of [`Mesh::triangles`]):
    /// with the vertices and triangles, what [`Mesh::new`] takes to build this mesh again.
    pub fn surface_indices(&self) -> &[u8] {
        &self.data.surface_of
    }

    /// The surfaces the triangles index (at least one).
    pub fn surfaces(&self) -> &[Surface] {
        &self.data.surfaces
    }

    /// The box around every triangle: (min corner, max corner) (world, m).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        (self.data.mins, self.data.maxs)
    }

    /// Whether triangle `k`'s part inside the box `[lo, hi]` rises to `level` along `up`:
    /// not where its corners are all below; at once where a corner above is inside the box;
    /// else its part in the box ([`clipped_highest`]).
    #[inline]
    fn rises_in_box(&self, k: u32, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        let t = self.corners(k);
        let above = t.map(|p| up.dot(p) >= level);
        let inside = |p: Vec3| {
            p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z
        };
        (above[0] || above[1] || above[2])
            && ((0..3).any(|i| above[i] && inside(t[i])) || clipped_highest(t, lo, hi, up) >= level)
    }

    #[inline]
    fn corners(&self, k: u32) -> [Vec3; 3] {
        self.data.triangles[k as usize].map(|i| self.data.vertices[i as usize])
    }
}

/// How far (m) [`Mesh::may_touch_above`] grows its box and lowers its plane, so that rounding
/// in the clipping never hides a triangle.
const ABOVE_SLACK: f64 = 1e-6;

/// The highest `up·p` over the part of triangle `t` inside the box `[lo, hi]` (−∞ where none
/// of it is inside): the triangle clipped by the box's six planes (Sutherland–Hodgman; a
/// triangle cut by six planes keeps at most nine corners), then its highest corner. A plane
/// that every corner is inside of leaves the polygon as it is and is skipped.
fn clipped_highest(t: [Vec3; 3], lo: Vec3, hi: Vec3, up: Vec3) -> f64 {
    let mut bufs = [[Vec3::ZERO; 9]; 2];
    bufs[0][..3].copy_from_slice(&t);
    let (mut cur, mut n) = (0, 3);
    // Each plane as (axis, bound, keep the side ≥ bound?).
    let axis = |p: Vec3, k: usize| match k {
        0 => p.x,
        1 => p.y,
        _ => p.z,
    };
    for (k, bound, above) in [
        (0, lo.x, true),
        (0, hi.x, false),
        (1, lo.y, true),
        (1, hi.y, false),
        (2, lo.z, true),
        (2, hi.z, false),
    ] {
        let inside = |p: Vec3| {
            if above {
                axis(p, k) >= bound
            } else {
                axis(p, k) <= bound
            }
        };
        if bufs[cur][..n].iter().all(|&p| inside(p)) {
            continue;
        }
        let [a, b] = &mut bufs;
        let (poly, out) = if cur == 0 { (&*a, b) } else { (&*b, a) };
        let mut m = 0;
        for i in 0..n {
            let (p, q) = (poly[i], poly[(i + 1) % n]);
            let (pin, qin) = (inside(p), inside(q));
            if pin {
                out[m] = p;
                m += 1;
            }
            if pin != qin && m < out.len() {
                let (dp, dq) = (axis(p, k) - bound, axis(q, k) - bound);
                out[m] = p + (q - p) * (dp / (dp - dq));
                m += 1;
            }
        }
        if m == 0 {
            return f64::NEG_INFINITY;
        }
        (cur, n) = (1 - cur, m);
    }
    bufs[cur][..n]
        .iter()
        .map(|p| up.dot(*p))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The query of [`Mesh::may_touch_above`]: the box `[lo, hi]` above `level` along `up`.
#[derive(Clone, Copy)]
struct Above {
    lo: Vec3,
    hi: Vec3,
    up: Vec3,
    level: f64,
    /// Whether each component of `up` is ≥ 0.
    pos: [bool; 3],
}

impl Above {
    fn new(lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> Above {
        Above {
            lo,
            hi,
            up,
            level,
            pos: [up.x >= 0.0, up.y >= 0.0, up.z >= 0.0],
        }
    }

    /// Whether a node's box cut to the query box reaches `level`: the highest `up·p` over it
    /// is at the corner on the side each component of `up` points to; none where the boxes
    /// miss (both have min ≤ max, so they miss where one's min passes the other's max). No
    /// bound is NaN: the plain comparisons are `f64::max`/`min`.
    #[inline(always)]
    fn rises(&self, node: &BvhNode) -> bool {
        let (a, b) = (node.mins(), node.maxs());
        let (lo, hi) = (self.lo, self.hi);
        if a.x > hi.x || a.y > hi.y || a.z > hi.z || lo.x > b.x || lo.y > b.y || lo.z > b.z {
            return false;
        }
        let pick = |u: f64, pos: bool, a: f64, b: f64, lo: f64, hi: f64| {
            u * if pos {
                if hi < b {
                    hi
                } else {
                    b
                }
            } else if lo > a {
                lo
            } else {
                a
            }
        };
        let (up, [px, py, pz]) = (self.up, self.pos);
        pick(up.x, px, a.x, b.x, lo.x, hi.x)
            + pick(up.y, py, a.y, b.y, lo.y, hi.y)
            + pick(up.z, pz, a.z, b.z, lo.z, hi.z)
            >= self.level
    }
}

/// The ray `o + t d` of a cast's centre against the hierarchy's boxes grown by the cast's
/// radius `r`: [`Slabs::enter`] is the entry distance into a box.
struct Slabs {
    o: Vec3,
    d: Vec3,
    /// 1/d per axis.
    inv: Vec3,
    r: f64,
    /// Whether no component of `d` is 0 and every one of `inv` is finite: the slab test then
    /// needs no test of `d` per axis and meets no NaN (see [`Slabs::enter`]).
    plain: bool,
}

impl Slabs {
    fn new(o: Vec3, d: Vec3, r: f64) -> Slabs {
        let inv = Vec3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let plain = d.x != 0.0 && d.y != 0.0 && d.z != 0.0 && inv.is_finite();
        Slabs {
            o,
            d,
            inv,
            r,
            plain,
        }
    }

    /// Entry distance of the ray into the box `[lo, hi]` grown by `r`, if it enters before
    /// `best`; `f64::MAX` otherwise (the hierarchy's "no").
    ///
    /// Each axis gives the distances `(lo − r − o)/d` and `(hi + r − o)/d`, the smaller one the
    /// entry; where `d` is 0 the ray is inside the slab or never. When the ray is `plain` no
    /// distance is NaN (finite `inv`, finite node bounds, a radius that is not NaN), so the
    /// axes need no test of `d`, `f64::max`/`min` need no NaN handling and one overlap test at
    /// the end does for one per axis (the entry only grows, the exit only shrinks): the same
    /// entry, to the bit, in a branch-free form (the general one is kept for the rays along an
    /// axis).
    #[inline(always)]
    fn enter(&self, node: &BvhNode, best: f64) -> f64 {
        let (lo, hi) = (node.mins(), node.maxs());
        let (o, inv, r) = (self.o, self.inv, self.r);
        if self.plain {
            // `f64::max`/`min` without their NaN handling (no NaN here): the same numbers, and
            // only compared (a zero's sign cannot matter).
            let max = |a: f64, b: f64| if a > b { a } else { b };
            let min = |a: f64, b: f64| if a < b { a } else { b };
            // One axis's slab: its entry and exit distances, the smaller one the entry.
            let slab = |lo: f64, hi: f64, o: f64, inv: f64| {
                let (a, b) = ((lo - r - o) * inv, (hi + r - o) * inv);
                (min(a, b), max(a, b))
            };
            let (ax, bx) = slab(lo.x, hi.x, o.x, inv.x);
            let (ay, by) = slab(lo.y, hi.y, o.y, inv.y);
            let (az, bz) = slab(lo.z, hi.z, o.z, inv.z);
            let t0 = max(max(max(ax, 0.0), ay), az);
            let t1 = min(min(min(bx, best), by), bz);
            return if t0 > t1 { f64::MAX } else { t0 };
        }
        let d = self.d;
        let mut t0 = 0.0f64;
        let mut t1 = best;
        for (o, d, inv, lo, hi) in [
            (o.x, d.x, inv.x, lo.x - r, hi.x + r),
            (o.y, d.y, inv.y, lo.y - r, hi.y + r),
            (o.z, d.z, inv.z, lo.z - r, hi.z + r),
        ] {
            if d == 0.0 {
                if o < lo || o > hi {
                    return f64::MAX;
                }
            } else {
                let (a, b) = ((lo - o) * inv, (hi - o) * inv);
                let (a, b) = if a < b { (a, b) } else { (b, a) };
                t0 = t0.max(a);
                t1 = t1.min(b);
                if t0 > t1 {
                    return f64::MAX;
                }
            }
        }
        t0
    }
}

impl Ground for Mesh {
    /// Whether the box overlaps the bounding box of any triangle (through the hierarchy).
    fn may_touch(&self, lo: Vec3, hi: Vec3) -> bool {
        if !(lo.is_finite() && hi.is_finite()) {
            return true;
        }
        let aabb = Aabb::new(PVec::new(lo.x, lo.y, lo.z), PVec::new(hi.x, hi.y, hi.z));
        let touching = self.data.bvh.intersect_aabb(&aabb).next().is_some();
        touching
    }

    /// Through the hierarchy: a node whose box, cut to the query box, lies wholly below the
    /// plane is skipped; a triangle counts when its part inside the query box rises above the
    /// plane (exact, give or take [`ABOVE_SLACK`]: that part is the triangle clipped by the box,
    /// a convex polygon, and `up·p` is highest at one of its corners). A triangle with a corner
    /// inside the box above the plane counts without clipping.
    fn may_touch_above(&self, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        if !(lo.is_finite() && hi.is_finite() && up.is_finite() && level.is_finite()) {
            return true;
        }
        let grow = Vec3::new(ABOVE_SLACK, ABOVE_SLACK, ABOVE_SLACK);
        let (lo, hi) = (lo - grow, hi + grow);
        let level = level - ABOVE_SLACK;
        let q = Above::new(lo, hi, up, level);
        let mut found = false;
        self.data.bvh.traverse(|node: &BvhNode| {
            if !q.rises(node) {
                return TraversalAction::Prune;
            }
            let Some(k) = node.leaf_data() else {
                return TraversalAction::Continue;
            };
            found = self.rises_in_box(k, lo, hi, up, level);
            if found {
                TraversalAction::EarlyExit
            } else {
                TraversalAction::Continue
            }
        });
        found
    }

    /// Exact against every triangle the cast's swept box reaches, nearest first through the
    /// hierarchy; on a tie, the triangle found first.
    fn cast(&self, c: &Cast) -> Option<Hit> {
        if !(c.max >= 0.0 && c.radius >= 0.0 && c.origin.is_finite() && c.dir.is_finite()) {
            return None;
        }
        let slabs = Slabs::new(c.origin, c.dir, c.radius);
        // The hierarchy keeps strictly better costs: a contact exactly at `max` still counts.
        let limit = c.max.next_up();
        let (k, (_, h)) = self.data.bvh.find_best(
            limit,
            |node: &BvhNode, best: f64| slabs.enter(node, best),
            |leaf: u32, best: f64| {
                let [a, b, e] = self.corners(leaf);
                cast::triangle(c, a, b, e, best).map(|h: TriHit| (h.t, h))
            },
        )?;
        Some(Hit::fixed(h.t, h.point, h.normal, self.surface(k as usize)))
    }

    /// The highest triangle under (x, z): a ray down from above the mesh.
    fn sample(&self, x: f64, z: f64) -> Option<GroundSample> {
        let (lo, hi) = (self.data.mins, self.data.maxs);
        if !(x >= lo.x && x <= hi.x && z >= lo.z && z <= hi.z) {
            return None;
        }
        let top = hi.y + 1.0;
        let h = self.cast(&Cast::ray(Vec3::new(x, top, z), -Vec3::Y, top - lo.y + 1.0))?;
        Some(GroundSample {
            height: h.point_ws.y,
            normal_ws: if h.normal_ws.y < 0.0 {
                -h.normal_ws
            } else {
                h.normal_ws
            },
            surface: h.surface,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::SurfaceKind;

    /// A tiny deterministic generator so the tests need no dependency.
    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*s >> 11) as f64) / ((1u64 << 53) as f64)
    }

    /// A mesh made of a heightfield's triangles answers every cast, sphere or ray, as the
    /// heightfield does: the same distance, point, normal and surface, to the bit except where
    /// two triangles tie (then both are right).
    #[test]
    fn a_mesh_of_a_heightfield_casts_as_the_heightfield() {
        let h = Heightfield::from_fn(
            33,
            29,
            0.7,
            (-9.0, -8.0),
            |x, z| 0.4 * libm::sin(0.9 * x) * libm::cos(1.3 * z) + 0.03 * z,
            |x, _| {
                if x < 2.0 {
                    Surface::ASPHALT
                } else {
                    SurfaceKind::Gravel.surface()
                }
            },
        )
        .unwrap();
        let m = Mesh::from_heightfield(&h).unwrap();
        assert_eq!(m.triangle_count(), 2 * 32 * 28);
        let mut seed = 3;
        let mut same_bits = 0;
        for k in 0..2000 {
            let o = Vec3::new(
                -10.0 + 25.0 * lcg(&mut seed),
                0.6 + 2.0 * lcg(&mut seed),
                -9.0 + 22.0 * lcg(&mut seed),
            );
            let d = if k % 2 == 0 {
                -Vec3::Y
            } else {
                Vec3::new(lcg(&mut seed) - 0.5, -lcg(&mut seed), lcg(&mut seed) - 0.5)
                    .normalize_or_zero()
            };
            let r = [0.0, 0.33, 0.6][k % 3];
            let c = Cast::sphere(o, d, 6.0, r).facing(if k % 5 == 0 { 0.2 } else { -1.0 });
            match (h.cast(&c), m.cast(&c)) {
                (Some(a), Some(b)) => {
                    assert!((a.distance - b.distance).abs() < 1e-12, "{c:?}");
                    // A sphere that starts overlapping the ground meets every triangle it
                    // overlaps at distance 0: a tie, where either contact is right.
                    if a.distance > 0.0 {
                        assert!((a.point_ws - b.point_ws).length() < 1e-9, "{c:?}");
                        assert_eq!(a.surface, b.surface);
                    }
                    same_bits += (a == b) as usize;
                }
                (None, None) => {}
                other => panic!("{other:?} for {c:?}"),
            }
        }
        assert!(same_bits > 1000, "{same_bits}");
        for (x, z) in [(0.3, 0.2), (-8.9, 11.5), (12.0, -7.9)] {
            let (a, b) = (h.sample(x, z).unwrap(), m.sample(x, z).unwrap());
            assert!((a.height - b.height).abs() < 1e-12);
        }
        assert!(m.sample(30.0, 0.0).is_none());
    }

    /// A mesh's vertices, triangles, surface indices and surfaces build the same mesh again
    /// (what the JS package's `meshFile` hands to `Ground.mesh`): degenerate triangles were
    /// dropped once, the surfaces stay with their triangles, and every cast answers the same.
    #[test]
    fn a_mesh_rebuilt_from_its_parts_is_the_same_mesh() {
        let v = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0), (8.0, 0.0)]
            .map(|(x, z)| Vec3::new(x, 0.1 * x, z))
            .to_vec();
        // Triangle 1 is degenerate (a repeated corner): dropped, and the surface index of the
        // triangle after it moves with it.
        let t = vec![[0, 1, 2], [1, 1, 2], [0, 2, 3], [1, 4, 2]];
        let grass = SurfaceKind::Grass.surface();
        let m = Mesh::new(
            v,
            t,
            vec![0, 1, 1, 2],
            vec![Surface::ASPHALT, grass, SurfaceKind::Ice.surface()],
        )
        .unwrap();
        assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3], [1, 4, 2]]);
        assert_eq!(m.surface_indices(), &[0, 1, 2]);
        assert_eq!(m.surface(1), grass);
        let again = Mesh::new(
            m.vertices().to_vec(),
            m.triangles().to_vec(),
            m.surface_indices().to_vec(),
            m.surfaces().to_vec(),
        )
        .unwrap();
        assert!(!Arc::ptr_eq(&m.data, &again.data));
        assert_eq!(again, m);
        let mut seed = 5;
        for _ in 0..200 {
            let o = Vec3::new(9.0 * lcg(&mut seed) - 0.5, 2.0, 5.0 * lcg(&mut seed) - 0.5);
            let c = Cast::sphere(o, -Vec3::Y, 4.0, 0.3);
            assert_eq!(m.cast(&c), again.cast(&c), "{c:?}");
        }
    }

    /// The slab test's branch-free form for rays with no zero component gives the entry of the
    /// general form to the bit, on boxes the ray enters, misses, starts in, or enters late.
    #[test]
    fn the_plain_slab_test_is_the_general_one() {
        let mut seed = 11;
        let mut entered = 0;
        for k in 0..20_000 {
            let mut p = || 4.0 * lcg(&mut seed) - 2.0;
            let (a, b) = (Vec3::new(p(), p(), p()), Vec3::new(p(), p(), p()));
            let node = BvhNode::leaf(
                Aabb::new(
                    PVec::new(a.x.min(b.x), a.y.min(b.y), a.z.min(b.z)),
                    PVec::new(a.x.max(b.x), a.y.max(b.y), a.z.max(b.z)),
                ),
                0,
            );
            let o = Vec3::new(p(), p(), p());
            let d = Vec3::new(p(), p(), p()).normalize_or_zero();
            let r = [0.0, 0.3, 1.0][k % 3];
            let best = [f64::INFINITY, 1.0, 0.2][k % 3];
            let plain = Slabs::new(o, d, r);
            assert!(plain.plain);
            let general = Slabs {
                plain: false,
                ..Slabs::new(o, d, r)
            };
            let (x, y) = (plain.enter(&node, best), general.enter(&node, best));
            assert!(x == y, "{x} != {y} for {o:?} {d:?} {r} {best}");
            entered += (x != f64::MAX) as usize;
        }
        assert!(entered > 2000 && entered < 18_000, "{entered}");
        // A ray along an axis takes the general form.
        assert!(!Slabs::new(Vec3::ZERO, -Vec3::Y, 0.3).plain);
    }

    /// Bad meshes are named errors: none, an index past the end, NaN, only slivers, too many.
    #[test]
    fn bad_meshes_are_named_errors() {
        let v = vec![Vec3::ZERO, Vec3::X, Vec3::Z];
        let s = vec![Surface::ASPHALT];
        assert_eq!(
            Mesh::new(v.clone(), vec![], vec![], s.clone()).unwrap_err(),
            MeshError::NoTriangles
        );
        assert!(matches!(
            Mesh::new(v.clone(), vec![[0, 1, 3]], vec![], s.clone()),
            Err(MeshError::BadIndex { vertex: 3, .. })
        ));
        let mut nan = v.clone();
        nan[1].y = f64::NAN;
        assert!(matches!(
            Mesh::new(nan, vec![[0, 1, 2]], vec![], s.clone()),
            Err(MeshError::NotFinite { index: 1, .. })
        ));
        let line = vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        let e = Mesh::new(line, vec![[0, 1, 2], [0, 0, 1]], vec![], s.clone()).unwrap_err();
        assert_eq!(e, MeshError::OnlyDegenerate { count: 2 });
        assert!(e.to_string().contains("degenerate"));
        let many = vec![[0, 1, 2]; Mesh::MAX_TRIANGLES + 1];
        let e = Mesh::new(v, many, vec![], s).unwrap_err();
        assert!(e.to_string().contains("5000001 triangles"), "{e}");
    }
}
