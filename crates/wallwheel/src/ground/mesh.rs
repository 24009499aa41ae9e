//! Triangle-mesh ground: any geometry (bridges, tunnels, overpasses, walls), queried through
//! parry's bounding-volume hierarchy with the same exact sphere–triangle test the heightfield
//! uses.

use super::cast::{self, Cast, Hit, TriHit};
use super::{Ground, GroundSample, Heightfield, Surface};
use crate::math::Vec3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhNode};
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

    /// The box around every triangle: (min corner, max corner) (world, m).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        (self.data.mins, self.data.maxs)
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
/// triangle cut by six planes keeps at most nine corners), then its highest corner.
fn clipped_highest(t: [Vec3; 3], lo: Vec3, hi: Vec3, up: Vec3) -> f64 {
    let mut poly = [Vec3::ZERO; 9];
    poly[..3].copy_from_slice(&t);
    let mut n = 3;
    // Each plane as (axis, bound, keep the side ≥ bound?).
    let axis = |p: Vec3, k: usize| [p.x, p.y, p.z][k];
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
        let mut out = [Vec3::ZERO; 9];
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
        (poly, n) = (out, m);
    }
    poly[..n]
        .iter()
        .map(|p| up.dot(*p))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Entry distance of the ray `o + t d` (`inv` = 1/d per axis) into the box `[lo, hi]` grown by
/// `r`, if it enters before `best`; `f64::MAX` otherwise (the hierarchy's "no").
#[inline]
fn enter(node: &BvhNode, o: Vec3, d: Vec3, inv: Vec3, r: f64, best: f64) -> f64 {
    let (lo, hi) = (node.mins(), node.maxs());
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
    /// a convex polygon, and `up·p` is highest at one of its corners).
    fn may_touch_above(&self, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        if !(lo.is_finite() && hi.is_finite() && up.is_finite() && level.is_finite()) {
            return true;
        }
        let grow = Vec3::new(ABOVE_SLACK, ABOVE_SLACK, ABOVE_SLACK);
        let (lo, hi) = (lo - grow, hi + grow);
        let level = level - ABOVE_SLACK;
        // The highest `up·p` over a node's box cut to the query box (−∞ where they miss).
        let highest = |node: &BvhNode| {
            let (a, b) = (node.mins(), node.maxs());
            let (a, b) = (
                Vec3::new(a.x, a.y, a.z).max(lo),
                Vec3::new(b.x, b.y, b.z).min(hi),
            );
            if a.x > b.x || a.y > b.y || a.z > b.z {
                return f64::NEG_INFINITY;
            }
            let pick = |u: f64, a: f64, b: f64| u * if u >= 0.0 { b } else { a };
            pick(up.x, a.x, b.x) + pick(up.y, a.y, b.y) + pick(up.z, a.z, b.z)
        };
        let mut leaves = self.data.bvh.leaves(|node| highest(node) >= level);
        leaves.any(|k| {
            let t = self.corners(k);
            // Wholly below the plane (its corners are), or else its part in the box.
            t.iter().any(|p| up.dot(*p) >= level) && clipped_highest(t, lo, hi, up) >= level
        })
    }

    /// Exact against every triangle the cast's swept box reaches, nearest first through the
    /// hierarchy; on a tie, the triangle found first.
    fn cast(&self, c: &Cast) -> Option<Hit> {
        if !(c.max >= 0.0 && c.radius >= 0.0 && c.origin.is_finite() && c.dir.is_finite()) {
            return None;
        }
        let (o, d, r) = (c.origin, c.dir, c.radius);
        let inv = Vec3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        // The hierarchy keeps strictly better costs: a contact exactly at `max` still counts.
        let limit = c.max.next_up();
        let (k, (_, h)) = self.data.bvh.find_best(
            limit,
            |node: &BvhNode, best: f64| enter(node, o, d, inv, r, best),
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
