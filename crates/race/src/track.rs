//! The circuit: a closed centre line (a Catmull-Rom loop through control points, resampled at
//! even spacing), the terrain it sits on (a [`Heightfield`] of gentle hills with asphalt on the
//! track, concrete kerbs at its edges and grass beyond), and two barriers (inner and outer
//! polylines) that keep the cars on the circuit.
//!
//! A track can also be layered ([`Track::figure8`]): its road is a triangle mesh, read from an
//! embedded glTF file, over a grass heightfield, and one branch crosses the other on a bridge.
//! Then the barriers carry the height of the road they stand on, and a car meets only those
//! at its own level; projections onto the centre line follow the car from its last sample, so
//! they never jump to the other branch at the crossing.
//!
//! Frames: world XZ is the ground plane, +Y up. A track "left" normal is `up × tangent`, which
//! matches the vehicle frame's +X left. Distances along the track (`s`) are metres from the start
//! line, increasing in the racing direction, in `[0, length)`.

use wallwheel::ground::load::{mesh_from_bytes, MeshFormat, MeshOptions};
use wallwheel::{
    surface_below, Cast, Ground, GroundSample, Heightfield, Hit, Mesh, MeshError, Placement,
    Surface, SurfaceKind, Vec3,
};

/// A horizontal point or direction in the world XZ plane (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct P2 {
    pub x: f64,
    pub z: f64,
}

impl P2 {
    pub const fn new(x: f64, z: f64) -> P2 {
        P2 { x, z }
    }
    pub fn plus(self, o: P2) -> P2 {
        P2::new(self.x + o.x, self.z + o.z)
    }
    pub fn minus(self, o: P2) -> P2 {
        P2::new(self.x - o.x, self.z - o.z)
    }
    pub fn scale(self, s: f64) -> P2 {
        P2::new(self.x * s, self.z * s)
    }
    pub fn dot(self, o: P2) -> f64 {
        self.x * o.x + self.z * o.z
    }
    /// The 2D cross product `self.x·o.z − self.z·o.x` (positive when `o` is to the right of
    /// `self` seen from above with +X left… sign conventions: see [`P2::left`]).
    pub fn cross(self, o: P2) -> f64 {
        self.x * o.z - self.z * o.x
    }
    pub fn length(self) -> f64 {
        libm::sqrt(self.dot(self))
    }
    pub fn normalize_or_zero(self) -> P2 {
        let l = self.length();
        if l > 1e-12 {
            self.scale(1.0 / l)
        } else {
            P2::new(0.0, 0.0)
        }
    }
    /// The direction 90° to the left of a forward direction: `up × fwd` = `(fwd.z, −fwd.x)`.
    pub fn left(self) -> P2 {
        P2::new(self.z, -self.x)
    }
}

/// One sample of the centre line.
#[derive(Clone, Copy, Debug)]
pub struct TrackSample {
    pub pos: P2,
    /// Unit tangent in the racing direction.
    pub tangent: P2,
    /// Distance from the start line (m), in `[0, length)`.
    pub s: f64,
    /// Signed curvature (1/m): + for a left turn.
    pub curvature: f64,
    /// Asphalt half widths (m): [left, right] of the centre line.
    pub width: [f64; 2],
    /// Distances of the barriers from the centre line (m): [left, right].
    pub barrier: [f64; 2],
    /// Height of the centre line (m, world Y).
    pub height: f64,
    /// Cross slope dh/d(lateral) (dimensionless): + when the left side is higher.
    pub bank: f64,
    /// Amplitude of the bumps here (m), 0 on smooth road.
    pub bumps: f64,
}

/// What a [`Section`] of the circuit does to the road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Feature {
    /// Cross slope in degrees; + raises the outside of the turn (banked), − the inside
    /// (off-camber).
    Bank(f64),
    /// A cosine hump of this height (m) along the section: fast cars take off.
    Crest(f64),
    /// Bumps of this amplitude (m), about 4.5 m apart and staggered left to right.
    Bumps(f64),
    /// A flat paved area this wide (m) on one side (0 left, 1 right) to drift in.
    DriftPad(f64, usize),
}

/// A stretch of the circuit with a feature, from `s0` to `s1` (m along the track), blended in
/// and out over [`RAMP`] m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    pub name: &'static str,
    pub s0: f64,
    pub s1: f64,
    pub feature: Feature,
}

/// Length over which a section's feature fades in and out (m).
pub const RAMP: f64 = 12.0;

/// The circuit's sections (paper, Fig. 5–6: slopes and banks where wheels leave and retouch the
/// ground, bumps that jolt the car, a wide flat area to drift in).
pub const SECTIONS: [Section; 7] = [
    Section {
        name: "start crest",
        s0: 28.0,
        s1: 62.0,
        feature: Feature::Crest(1.3),
    },
    Section {
        name: "banked turn 1",
        s0: 95.0,
        s1: 215.0,
        feature: Feature::Bank(9.0),
    },
    Section {
        name: "banked hairpin",
        s0: 292.0,
        s1: 348.0,
        feature: Feature::Bank(14.0),
    },
    Section {
        name: "off-camber crest",
        s0: 402.0,
        s1: 458.0,
        feature: Feature::Crest(1.6),
    },
    Section {
        name: "off-camber crest",
        s0: 402.0,
        s1: 458.0,
        feature: Feature::Bank(-6.0),
    },
    Section {
        name: "bumps",
        s0: 528.0,
        s1: 626.0,
        feature: Feature::Bumps(0.07),
    },
    Section {
        name: "drift pad",
        s0: 664.0,
        s1: 762.0,
        feature: Feature::DriftPad(26.0, 0),
    },
];

impl Section {
    /// How much of the feature applies at `s` (m): 0 outside, 1 inside, smooth at the ends.
    pub fn weight(&self, s: f64) -> f64 {
        if s <= self.s0 || s >= self.s1 {
            return 0.0;
        }
        let d = (s - self.s0).min(self.s1 - s) / RAMP;
        let x = d.min(1.0);
        x * x * (3.0 - 2.0 * x)
    }
}

/// Where a point is relative to the centre line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Index of the centre-line segment (sample `index` to `index + 1`).
    pub index: usize,
    /// Distance along the track (m), in `[0, length)`.
    pub s: f64,
    /// Signed distance from the centre line (m): + to the left.
    pub lateral: f64,
}

/// A barrier: a closed polyline with, per vertex, the unit normal that points toward the track,
/// and a grid of its segments for the queries near a point and along a ray. Segment `i` runs
/// from vertex `i` to vertex `i + 1` (the last back to vertex 0).
#[derive(Clone, Debug)]
pub struct Barrier {
    points: Vec<P2>,
    inward: Vec<P2>,
    /// Per vertex, the height of the road the barrier stands on (m, world Y); `None`: a wall
    /// of any height (a track on one level).
    heights: Option<Vec<f64>>,
    grid: SegmentGrid,
}

/// A barrier standing on a road at height `h` stops a car whose centre of mass is between
/// `h − BARRIER_BELOW` and `h + BARRIER_ABOVE` (m): a car on a bridge 7 m above passes over it,
/// one on the road under a bridge passes under the bridge's rails.
pub const BARRIER_BELOW: f64 = 2.0;
/// See [`BARRIER_BELOW`].
pub const BARRIER_ABOVE: f64 = 2.5;

/// Most candidates a near query collects on the stack; a query that finds more falls back to
/// visiting every segment (same answer, slower).
pub const NEAR_MAX: usize = 128;

impl Barrier {
    /// A barrier through `points` (closed: the last joins the first) with one inward normal per
    /// point. Panics if the lengths differ or there are fewer than 2 points (a programming error:
    /// barriers are built from a track's samples).
    pub fn new(points: Vec<P2>, inward: Vec<P2>) -> Barrier {
        assert!(points.len() >= 2 && points.len() == inward.len());
        let n = points.len();
        let grid = SegmentGrid::new((0..n).map(|i| (points[i], points[(i + 1) % n])), NEAR_CELL);
        Barrier {
            points,
            inward,
            heights: None,
            grid,
        }
    }

    /// The same barrier standing at `heights` (m, one per vertex): it stops only cars at that
    /// level (see [`BARRIER_BELOW`]). Panics if the count differs from the vertices'.
    pub fn at_heights(mut self, heights: Vec<f64>) -> Barrier {
        assert_eq!(heights.len(), self.points.len());
        self.heights = Some(heights);
        self
    }

    /// Per vertex, the height of the road under it (m), if the barrier has one.
    pub fn heights(&self) -> Option<&[f64]> {
        self.heights.as_deref()
    }

    /// Whether segment `i` (vertex `i` to `i + 1`) stops a car whose centre of mass is at
    /// height `y` (m): always on a barrier of any height.
    pub fn reaches(&self, i: usize, y: f64) -> bool {
        match &self.heights {
            None => true,
            Some(h) => {
                let n = h.len();
                let (a, b) = (h[i % n], h[(i + 1) % n]);
                y > a.min(b) - BARRIER_BELOW && y < a.max(b) + BARRIER_ABOVE
            }
        }
    }

    /// The vertices (m, world XZ), in order along the track.
    pub fn points(&self) -> &[P2] {
        &self.points
    }

    /// Per vertex, the unit normal pointing toward the track.
    pub fn inward(&self) -> &[P2] {
        &self.inward
    }

    /// The indices, ascending, of the vertices within `r` m of `p` (`|v − p|² ≤ r²`, evaluated
    /// as `(v − p)·(v − p)`), found through the grid into `buf`; `None` when `p` is not finite or
    /// there are more than fit: then the caller visits every vertex and gets the same answer.
    pub fn vertices_near<'a>(
        &self,
        p: P2,
        r: f64,
        buf: &'a mut [u32; NEAR_MAX],
    ) -> Option<&'a [u32]> {
        let r2 = r * r;
        let mut n = 0;
        let mut full = false;
        self.grid.for_each_near(p, r, |seg| {
            // Every vertex starts one segment, registered in the vertex's own cell.
            let v = self.points[seg];
            let d = v.minus(p);
            if d.dot(d) <= r2 {
                if n == NEAR_MAX {
                    full = true;
                } else {
                    buf[n] = seg as u32;
                    n += 1;
                }
            }
        })?;
        if full {
            return None;
        }
        let found = &mut buf[..n];
        found.sort_unstable();
        let mut k = 0;
        for i in 0..found.len() {
            if k == 0 || found[i] != found[k - 1] {
                found[k] = found[i];
                k += 1;
            }
        }
        Some(&buf[..k])
    }

    /// The indices, ascending, of the segments with at least one end within `r` m of `p` (as in
    /// [`Barrier::vertices_near`]), into `buf`; `None` means: visit every segment.
    pub fn segments_near<'a>(
        &self,
        p: P2,
        r: f64,
        buf: &'a mut [u32; NEAR_MAX],
    ) -> Option<&'a [u32]> {
        let mut verts = [0u32; NEAR_MAX];
        let near = self.vertices_near(p, r, &mut verts)?;
        if 2 * near.len() > NEAR_MAX {
            return None;
        }
        let n = self.points.len() as u32;
        let mut k = 0;
        for &v in near {
            // Segment v − 1 ends at v, segment v starts there.
            buf[k] = (v + n - 1) % n;
            buf[k + 1] = v;
            k += 2;
        }
        let found = &mut buf[..k];
        found.sort_unstable();
        let mut m = 0;
        for i in 0..found.len() {
            if m == 0 || found[i] != found[m - 1] {
                found[m] = found[i];
                m += 1;
            }
        }
        Some(&buf[..m])
    }
}

/// Side of a barrier's [`SegmentGrid`] cell for the near queries (m).
const NEAR_CELL: f64 = 8.0;
/// Side of the ray grid's cells (m): smaller, so that a ray tests few segments per cell.
const RAY_CELL: f64 = 4.0;

/// A uniform grid over segments: each cell lists, ascending, the segments whose bounding box
/// overlaps it (so the cell of a segment's start lists it).
#[derive(Clone, Debug)]
struct SegmentGrid {
    /// Side of a cell (m).
    cell: f64,
    x0: f64,
    z0: f64,
    nx: usize,
    nz: usize,
    /// The far corner of the box: `(x0 + nx·cell, z0 + nz·cell)` (m).
    hi: P2,
    /// Cell `c` lists `items[cells[c][0]..cells[c][1]]`.
    cells: Vec<[u32; 2]>,
    items: Vec<u32>,
}

impl SegmentGrid {
    fn new(segments: impl Iterator<Item = (P2, P2)> + Clone, cell: f64) -> SegmentGrid {
        let (mut x0, mut z0, mut x1, mut z1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for (a, b) in segments.clone() {
            for p in [a, b] {
                x0 = x0.min(p.x);
                z0 = z0.min(p.z);
                x1 = x1.max(p.x);
                z1 = z1.max(p.z);
            }
        }
        let mut g = SegmentGrid {
            x0,
            z0,
            cell,
            nx: (((x1 - x0) / cell) as usize + 1).max(1),
            nz: (((z1 - z0) / cell) as usize + 1).max(1),
            hi: P2::new(0.0, 0.0),
            cells: Vec::new(),
            items: Vec::new(),
        };
        g.hi = P2::new(g.x0 + g.nx as f64 * g.cell, g.z0 + g.nz as f64 * g.cell);
        let mut cells: Vec<Vec<u32>> = vec![Vec::new(); g.nx * g.nz];
        for (i, (a, b)) in segments.enumerate() {
            let (i0, i1) = (g.col(a.x.min(b.x)), g.col(a.x.max(b.x)));
            let (j0, j1) = (g.row(a.z.min(b.z)), g.row(a.z.max(b.z)));
            for j in j0..=j1 {
                for k in i0..=i1 {
                    cells[j * g.nx + k].push(i as u32);
                }
            }
        }
        for c in cells {
            let s0 = g.items.len() as u32;
            g.items.extend(c);
            g.cells.push([s0, g.items.len() as u32]);
        }
        g
    }

    /// Column of world `x`, clamped into the grid.
    fn col(&self, x: f64) -> usize {
        (((x - self.x0) / self.cell).max(0.0) as usize).min(self.nx - 1)
    }

    fn row(&self, z: f64) -> usize {
        (((z - self.z0) / self.cell).max(0.0) as usize).min(self.nz - 1)
    }

    fn cell(&self, k: usize, j: usize) -> &[u32] {
        let c = j * self.nx + k;
        let [s0, s1] = self.cells[c];
        &self.items[s0 as usize..s1 as usize]
    }

    /// Call `f` for every segment listed in a cell that overlaps the square of half side `r`
    /// (plus a millimetre against rounding) around `p`: a superset of the segments with an end
    /// within `r` of `p`, possibly with repeats. `None` (and no calls) when `p` or `r` is not
    /// finite.
    fn for_each_near(&self, p: P2, r: f64, mut f: impl FnMut(usize)) -> Option<()> {
        if !(p.x.is_finite() && p.z.is_finite() && r.is_finite()) {
            return None;
        }
        let m = r.abs() + 1e-3;
        let (x1, z1) = (
            self.x0 + self.nx as f64 * self.cell,
            self.z0 + self.nz as f64 * self.cell,
        );
        if p.x + m < self.x0 || p.z + m < self.z0 || p.x - m > x1 || p.z - m > z1 {
            return Some(());
        }
        for j in self.row(p.z - m)..=self.row(p.z + m) {
            for k in self.col(p.x - m)..=self.col(p.x + m) {
                for &s in self.cell(k, j) {
                    f(s as usize);
                }
            }
        }
        Some(())
    }

    /// Cell (k, j)'s edges (m): [x low, x high, z low, z high].
    fn edges(&self, k: usize, j: usize) -> [f64; 4] {
        [
            self.x0 + k as f64 * self.cell,
            self.x0 + (k + 1) as f64 * self.cell,
            self.z0 + j as f64 * self.cell,
            self.z0 + (j + 1) as f64 * self.cell,
        ]
    }

    /// What every ray from `p` shares in [`SegmentGrid::walk_ray`].
    fn ray_origin(&self, p: P2) -> RayOrigin {
        // Finite: a product by zero is zero only for a finite number.
        let finite = p.x * 0.0 + p.z * 0.0 == 0.0;
        let hi = self.hi;
        let inside = finite && p.x >= self.x0 && p.x <= hi.x && p.z >= self.z0 && p.z <= hi.z;
        RayOrigin {
            p,
            finite,
            cell: inside.then(|| {
                let (k, j) = (self.col(p.x), self.row(p.z));
                (k, j, self.edges(k, j))
            }),
        }
    }

    /// Walk the cells that the ray `origin + t·dir`, `t ∈ [0, max]`, passes through, nearest
    /// first (Amanatides–Woo), calling `f(where in `items` the segments listed there are)` for
    /// each cell that lists any;
    /// `f` returns a bound `t_stop` (the nearest hit so far), and the walk stops at the first
    /// cell, empty or not, that the ray leaves at or past it. An empty cell costs its step alone.
    fn walk_ray(
        &self,
        o: &RayOrigin,
        dir: P2,
        max: f64,
        mut f: impl FnMut(core::ops::Range<usize>) -> f64,
    ) {
        let origin = o.p;
        // All five finite (the origin's two checked once for every ray from it).
        let zero = dir.x * 0.0 + dir.z * 0.0 + max * 0.0;
        if !o.finite || zero != 0.0 || max <= 0.0 {
            return;
        }
        // From here on nothing is NaN (finite over finite non-zero is finite or infinite, and
        // the sums below add infinities of one sign only), so the minima and maxima are plain
        // comparisons.
        let min = |a: f64, b: f64| if a < b { a } else { b };
        let max_of = |a: f64, b: f64| if a > b { a } else { b };
        // Clip the ray to the grid's box.
        let (lo, hi) = (P2::new(self.x0, self.z0), self.hi);
        let (mut t0, mut t1) = (0.0f64, max);
        for (o, d, l, h) in [(origin.x, dir.x, lo.x, hi.x), (origin.z, dir.z, lo.z, hi.z)] {
            if d == 0.0 {
                if o < l || o > h {
                    return;
                }
            } else {
                let (a, b) = ((l - o) / d, (h - o) / d);
                t0 = max_of(t0, min(a, b));
                t1 = min(t1, max_of(a, b));
            }
        }
        if t0 > t1 {
            return;
        }
        // An origin in the box is where the ray enters it (t0 is ±0 then: `origin + dir·t0`
        // is the origin, or a zero of the other sign, in the same cell), so its cell is the
        // one found once for every ray from it.
        let (k, j, e) = match o.cell {
            Some(c) => c,
            None => {
                let entry = origin.plus(dir.scale(t0));
                let (k, j) = (self.col(entry.x), self.row(entry.z));
                (k, j, self.edges(k, j))
            }
        };
        // Per axis: the step, the t of the next cell boundary, and t per cell.
        let axis = |o: f64, d: f64, low: f64, high: f64| -> (isize, f64, f64) {
            if d > 0.0 {
                (1, (high - o) / d, self.cell / d)
            } else if d < 0.0 {
                (-1, (low - o) / d, -self.cell / d)
            } else {
                (0, f64::INFINITY, f64::INFINITY)
            }
        };
        let (sx, mut tx, dx) = axis(origin.x, dir.x, e[0], e[1]);
        let (sz, mut tz, dz) = axis(origin.z, dir.z, e[2], e[3]);
        // The steps each axis can still take before the grid's edge (none on an axis the ray
        // does not cross: its step is never taken, its boundary's t being infinite).
        let left = |s: isize, i: usize, n: usize| match s {
            1 => n - 1 - i,
            -1 => i,
            _ => usize::MAX,
        };
        let (mut kx, mut jz) = (left(sx, k, self.nx), left(sz, j, self.nz));
        // The cell's index in `cells`, and how a step on each axis moves it.
        let mut c = j * self.nx + k;
        let (cx, cz) = (sx, sz * self.nx as isize);
        // The walk stops in the cell the ray leaves (at min(tx, tz), or at t1, the grid's edge)
        // at or past the nearest hit: past `stop`, the smaller of the two.
        let mut stop = t1;
        loop {
            let [s0, s1] = self.cells[c];
            if s0 != s1 {
                stop = min(f(s0 as usize..s1 as usize), t1);
            }
            if min(tx, tz) >= stop {
                return;
            }
            if tx < tz {
                if kx == 0 {
                    return;
                }
                kx -= 1;
                c = c.wrapping_add_signed(cx);
                tx += dx;
            } else {
                if jz == 0 {
                    return;
                }
                jz -= 1;
                c = c.wrapping_add_signed(cz);
                tz += dz;
            }
        }
    }
}

/// A built circuit.
#[derive(Clone, Debug)]
pub struct Track {
    pub samples: Vec<TrackSample>,
    /// Length of the closed centre line (m).
    pub length: f64,
    /// Nominal half asphalt width (m); per-sample widths are in [`TrackSample::width`].
    pub half_width: f64,
    /// Width of the kerb strip beyond each edge (m).
    pub kerb_width: f64,
    /// Nominal distance of the barriers from the centre line (m); per sample in
    /// [`TrackSample::barrier`].
    pub barrier_offset: f64,
    /// [0]: left barrier, [1]: right barrier.
    pub barriers: [Barrier; 2],
    pub ground: TrackGround,
    /// Where the track crosses itself on a bridge (a layered track), or `None`.
    pub bridge: Option<Bridge>,
    /// Both barriers' segments in one grid, for rays.
    rays: RayGrid,
    /// The longest centre-line segment (m, > 0), for [`Track::project`]'s skipping.
    longest_segment: f64,
    /// Loose objects on the track that the cars knock about (Rapier bodies in a race).
    pub props: Vec<Prop>,
    /// The barriers' Rapier shapes, built on first use and shared by every race on the track.
    shapes: std::sync::OnceLock<crate::world::TrackShapes>,
}

/// What a prop is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PropKind {
    /// A traffic cone, [`crate::world::CONE_HEIGHT`] m tall, [`crate::world::CONE_RADIUS`] m
    /// across its base's radius, [`crate::world::CONE_MASS`] kg.
    Cone,
}

/// A prop where a race begins: standing upright with its base's centre at `position_ws` (m,
/// world).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prop {
    pub kind: PropKind,
    pub position_ws: Vec3,
}

/// A layered track's crossing: one pass over the other on a bridge.
#[derive(Clone, Debug, PartialEq)]
pub struct Bridge {
    /// Distance along the track of the pass over the bridge, and of the one under it (m).
    pub upper: f64,
    pub lower: f64,
    /// Per centre-line sample, the half width of the road's mesh (m): wider than the kerbs
    /// where the road is raised (the deck's shoulders, out past the rails).
    pub edge: Vec<f64>,
}

/// What the cars drive on: the terrain heightfield, and on a layered track the road's triangle
/// mesh over it (a cast meets the nearer of the two, the mesh on a tie).
#[derive(Clone, Debug)]
pub struct TrackGround {
    pub terrain: Heightfield,
    pub road: Option<Mesh>,
}

impl Ground for TrackGround {
    fn cast(&self, c: &Cast) -> Option<Hit> {
        match &self.road {
            None => self.terrain.cast(c),
            Some(m) => wallwheel::ground::nearest([m.cast(c), self.terrain.cast(c)].into_iter()),
        }
    }

    fn may_touch(&self, lo: Vec3, hi: Vec3) -> bool {
        self.terrain.may_touch(lo, hi) || self.road.as_ref().is_some_and(|m| m.may_touch(lo, hi))
    }

    fn may_touch_above(&self, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        self.terrain.may_touch_above(lo, hi, up, level)
            || self
                .road
                .as_ref()
                .is_some_and(|m| m.may_touch_above(lo, hi, up, level))
    }

    fn sample(&self, x: f64, z: f64) -> Option<GroundSample> {
        let t = self.terrain.sample(x, z);
        match (&self.road, t) {
            (None, t) => t,
            (Some(m), t) => match (m.sample(x, z), t) {
                (Some(r), Some(t)) if t.height > r.height => Some(t),
                (Some(r), _) => Some(r),
                (None, t) => t,
            },
        }
    }
}

impl TrackGround {
    /// The height of the surface a car at `(x, y, z)` stands on (m): the highest at or below
    /// `y + 2` m (the road under a bridge, or the bridge's deck). On a one-level track, the
    /// heightfield's height under (x, z). `None` where there is none.
    pub fn height_under(&self, x: f64, y: f64, z: f64) -> Option<f64> {
        match &self.road {
            None => self.terrain.sample(x, z).map(|g| g.height),
            Some(_) => surface_below(self, x, y + 2.0, z).map(|h| h.point_ws.y),
        }
    }

    /// Every distinct surface, the terrain's first.
    pub fn surfaces(&self) -> Vec<Surface> {
        let mut all = self.terrain.surfaces.clone();
        if let Some(m) = &self.road {
            for k in 0..m.triangle_count() {
                let s = m.surface(k);
                if !all.contains(&s) {
                    all.push(s);
                }
            }
        }
        all
    }

    /// Set the friction coefficient of every surface of `kind` to `friction` (the road mesh is
    /// rebuilt with it).
    pub fn set_friction(&mut self, kind: SurfaceKind, friction: f64) {
        for s in &mut self.terrain.surfaces {
            if s.kind == kind {
                s.friction = friction;
            }
        }
        let Some(m) = &self.road else {
            return;
        };
        let mut surfaces: Vec<Surface> = Vec::new();
        let mut of = Vec::with_capacity(m.triangle_count());
        for k in 0..m.triangle_count() {
            let mut s = m.surface(k);
            if s.kind == kind {
                s.friction = friction;
            }
            let i = surfaces.iter().position(|t| *t == s).unwrap_or_else(|| {
                surfaces.push(s);
                surfaces.len() - 1
            });
            of.push(i as u8);
        }
        // The same valid triangles with other surfaces: rebuilding cannot fail.
        if let Ok(new) = Mesh::new(m.vertices().to_vec(), m.triangles().to_vec(), of, surfaces) {
            self.road = Some(new);
        }
    }
}

/// What the rays from one origin share in [`SegmentGrid::walk_ray`]: the origin, whether it is
/// finite, and, when it lies in the grid's (closed) box, its cell (column, row) and that cell's
/// edges ([`SegmentGrid::edges`]).
#[derive(Clone, Copy, Debug)]
struct RayOrigin {
    p: P2,
    finite: bool,
    cell: Option<(usize, usize, [f64; 4])>,
}

/// Rays from one point at one height: [`Track::barrier_fan_at`].
#[derive(Clone, Copy, Debug)]
pub struct BarrierFan<'a> {
    rays: &'a RayGrid,
    origin: RayOrigin,
    /// The barriers' heights at the segments' ends, when only those at the height count.
    heights: Option<&'a [(f64, f64)]>,
    y: f64,
}

impl BarrierFan<'_> {
    /// [`Track::barrier_distance_at`] from the fan's origin and height along the unit
    /// direction `dir` (world XZ), `max` m at most: the same bits.
    pub fn distance(&self, dir: P2, max: f64) -> f64 {
        let (y, listed) = (self.y, &self.rays.listed[..]);
        let mut best = max;
        self.rays.grid.walk_ray(&self.origin, dir, max, |cell| {
            for (i, &(a, e)) in listed[cell.clone()].iter().enumerate() {
                if let Some(h) = self.heights {
                    let (ha, hb) = h[cell.start + i];
                    if !(y > ha.min(hb) - BARRIER_BELOW && y < ha.max(hb) + BARRIER_ABOVE) {
                        continue;
                    }
                }
                // origin + t·dir = a + u·e: t = (a − o)×e / dir×e, u = (a − o)×dir / dir×e,
                // tested without dividing (a hit needs t ∈ [0, best), u ∈ [0, 1]), with the
                // signs flipped when dir×e < 0 (exact), u's test first (most segments fail it).
                let denom = dir.cross(e);
                let ao = a.minus(self.origin.p);
                let flip = if denom < 0.0 { -1.0 } else { 1.0 };
                let (un, dn) = (flip * ao.cross(dir), flip * denom);
                if !(dn > 0.0 && un >= 0.0 && un <= dn) {
                    continue;
                }
                let tn = flip * ao.cross(e);
                if tn >= 0.0 && tn < best * dn {
                    best = tn / dn;
                }
            }
            // A crossing lies in a cell that lists its segment: once the nearest so far is
            // inside the cells walked, no later cell has a nearer one (the walk stops there).
            best
        });
        best
    }
}

/// The segments of both barriers (start, start-to-end) and a grid over them, so that a ray
/// walks one grid and stops at the first barrier it meets.
#[derive(Clone, Debug)]
struct RayGrid {
    /// Per entry of the grid's `items`, its segment (start, start-to-end), so that a walk
    /// reads a cell's segments in a row.
    listed: Vec<(P2, P2)>,
    /// Per entry of `items`, the heights of the road at its segment's ends (a layered track's
    /// barriers).
    heights: Option<Vec<(f64, f64)>>,
    grid: SegmentGrid,
}

impl RayGrid {
    fn new(barriers: &[Barrier; 2]) -> RayGrid {
        let mut ends = Vec::new();
        let mut heights = Vec::new();
        for b in barriers {
            let (p, n) = (b.points(), b.points().len());
            ends.extend((0..n).map(|i| (p[i], p[(i + 1) % n])));
            if let Some(h) = b.heights() {
                heights.extend((0..n).map(|i| (h[i], h[(i + 1) % n])));
            }
        }
        let layered = barriers.iter().all(|b| b.heights().is_some());
        let grid = SegmentGrid::new(ends.iter().copied(), RAY_CELL);
        RayGrid {
            heights: layered.then(|| grid.items.iter().map(|&k| heights[k as usize]).collect()),
            listed: grid
                .items
                .iter()
                .map(|&k| {
                    let (p, q) = ends[k as usize];
                    (p, q.minus(p))
                })
                .collect(),
            grid,
        }
    }

    /// See [`Track::barrier_fan_at`].
    fn fan(&self, origin: P2, y: f64) -> BarrierFan<'_> {
        BarrierFan {
            rays: self,
            origin: self.grid.ray_origin(origin),
            // A NaN height: every level counts.
            heights: if y.is_nan() {
                None
            } else {
                self.heights.as_deref()
            },
            y,
        }
    }
}

/// Control points of the circuit (m), in racing order; the start line lies between the first
/// two, on the main straight.
pub const CIRCUIT: [(f64, f64); 14] = [
    (0.0, -40.0),
    (0.0, 60.0),
    (-10.0, 130.0),
    (-60.0, 170.0),
    (-130.0, 160.0),
    (-160.0, 110.0),
    (-135.0, 60.0),
    (-150.0, 10.0),
    (-215.0, -10.0),
    (-240.0, -70.0),
    (-200.0, -130.0),
    (-130.0, -140.0),
    (-70.0, -150.0),
    (-15.0, -120.0),
];

/// Spacing of the centre-line samples (m).
pub const SAMPLE_SPACING: f64 = 2.0;
/// Terrain grid spacing (m).
pub const CELL: f64 = 1.0;

/// Height of the rolling hills (m) at world `(x, z)`: a few long sine waves, slopes under ~8°.
pub fn hills(x: f64, z: f64) -> f64 {
    3.0 * libm::sin(x / 60.0) * libm::cos(z / 75.0)
        + 1.5 * libm::sin((x + 0.6 * z) / 41.0)
        + 0.8 * libm::cos((z - 0.4 * x) / 29.0)
}

fn catmull_rom(p0: P2, p1: P2, p2: P2, p3: P2, t: f64) -> P2 {
    let t2 = t * t;
    let t3 = t2 * t;
    let f = |a: f64, b: f64, c: f64, d: f64| {
        0.5 * (2.0 * b
            + (-a + c) * t
            + (2.0 * a - 5.0 * b + 4.0 * c - d) * t2
            + (-a + 3.0 * b - 3.0 * c + d) * t3)
    };
    P2::new(f(p0.x, p1.x, p2.x, p3.x), f(p0.z, p1.z, p2.z, p3.z))
}

/// The longest segment between consecutive samples of a closed centre line (m), at least 1 mm.
fn longest_segment(samples: &[TrackSample]) -> f64 {
    let n = samples.len();
    (0..n)
        .map(|i| samples[(i + 1) % n].pos.minus(samples[i].pos).length())
        .fold(1e-3, f64::max)
}

/// The two barriers along a centre line, [0] left and [1] right, each at its samples'
/// [`TrackSample::barrier`] distance, facing the road.
fn barriers_along(samples: &[TrackSample]) -> [Barrier; 2] {
    [0, 1].map(|side| {
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let points: Vec<P2> = samples
            .iter()
            .map(|t| t.pos.plus(t.tangent.left().scale(sign * t.barrier[side])))
            .collect();
        let inward = samples
            .iter()
            .map(|t| t.tangent.left().scale(-sign))
            .collect();
        Barrier::new(points, inward)
    })
}

/// The names of the game's tracks, for menus and `--track` (see [`Track::by_name`]).
pub const TRACKS: [&str; 2] = ["circuit", "figure8"];

impl Track {
    /// A track by its name in [`TRACKS`]; `None` for any other name.
    pub fn by_name(name: &str) -> Option<Track> {
        match name {
            "circuit" => Some(Track::circuit()),
            "figure8" => Track::figure8().ok(),
            _ => None,
        }
    }

    /// The figure-8 ([`crate::figure8`]): its road is the mesh in the embedded glTF file, over
    /// a grass heightfield; the upper pass crosses the lower on a bridge 7 m up. An error only
    /// if the embedded file does not load (a test loads it).
    pub fn figure8() -> Result<Track, MeshError> {
        use crate::figure8 as f8;
        let lay = f8::layout();
        let road = mesh_from_bytes(f8::GLB, MeshFormat::Gltf, None, &MeshOptions::default())?;
        let samples = lay.samples;
        let barriers = barriers_along(&samples)
            .map(|b| b.at_heights(samples.iter().map(|t| t.height).collect()));
        let rays = RayGrid::new(&barriers);
        let terrain = build_open_ground(&samples);
        Ok(Track {
            length: lay.length,
            half_width: f8::HALF_WIDTH,
            kerb_width: f8::KERB,
            barrier_offset: f8::BARRIER,
            barriers,
            ground: TrackGround {
                terrain,
                road: Some(road),
            },
            bridge: Some(Bridge {
                upper: lay.upper,
                lower: lay.lower,
                edge: lay.edge,
            }),
            rays,
            longest_segment: longest_segment(&samples),
            props: Vec::new(),
            shapes: Default::default(),
            samples,
        }
        .with_cones())
    }

    /// The figure-8's cones ([`figure8::CONE_ROWS`]): rows across the road on the level
    /// stretch after the start line.
    fn with_cones(mut self) -> Track {
        use crate::figure8 as f8;
        for &s in &f8::CONE_ROWS {
            let (c, t) = self.point_at(s);
            let level = self.sample(self.index_at(s)).height;
            for &lateral in &f8::CONE_LATERALS {
                let p = c.plus(t.left().scale(lateral));
                // On the road's surface at this stretch's level (not a deck above it).
                let y = self.ground.height_under(p.x, level, p.z).unwrap_or(level);
                self.props.push(Prop {
                    kind: PropKind::Cone,
                    position_ws: Vec3::new(p.x, y, p.z),
                });
            }
        }
        self
    }

    /// The barriers' Rapier shapes (built on the first call).
    pub fn shapes(&self) -> &crate::world::TrackShapes {
        self.shapes
            .get_or_init(|| crate::world::TrackShapes::of(self))
    }

    /// Whether the track has more than one level (a bridge).
    pub fn layered(&self) -> bool {
        self.bridge.is_some()
    }

    /// Where to put a car at `p` on the road at distance `s` (m): on a layered track, on the
    /// surface at the road's own level there (under the bridge or on it), else the highest.
    pub fn placement(&self, p: P2, s: f64) -> Placement {
        let at = Placement::at(p.x, p.z);
        if self.layered() {
            at.below(self.sample(self.index_at(s)).height + 1.0)
        } else {
            at
        }
    }

    /// [`Track::project`] for a car at height `y` (m) with no hint: on a layered track, only
    /// the stretches of road within a few metres of `y` count (the branch the car is on at the
    /// crossing), unless none is.
    pub fn project_at_height(&self, p: P2, y: f64) -> Projection {
        if !self.layered() {
            return self.project(p, None);
        }
        let n = self.samples.len();
        let mut best = (f64::INFINITY, usize::MAX);
        for i in 0..n {
            let (a, b) = (self.samples[i], self.samples[(i + 1) % n]);
            if (y - 0.5 * (a.height + b.height)).abs() > 3.5 {
                continue;
            }
            let ab = b.pos.minus(a.pos);
            let t = (p.minus(a.pos).dot(ab) / ab.dot(ab).max(1e-12)).clamp(0.0, 1.0);
            let d = p.minus(a.pos.plus(ab.scale(t)));
            if d.dot(d) < best.0 {
                best = (d.dot(d), i);
            }
        }
        if best.1 == usize::MAX {
            return self.project(p, None);
        }
        // The hinted search around that segment gives the same answer with its parameter.
        self.project(p, Some(best.1))
    }

    /// The game's circuit.
    pub fn circuit() -> Track {
        let pts: Vec<P2> = CIRCUIT.iter().map(|&(x, z)| P2::new(x, z)).collect();
        Track::from_control_points(&pts, 6.0, 1.5, 13.0, &SECTIONS)
    }

    /// A closed track through `points` (≥ 4, in racing order), `half_width` m of asphalt either
    /// side of the centre, kerbs `kerb_width` m wide, barriers `barrier_offset` m from the centre.
    /// The start line (s = 0) is at the middle of the first span. `sections` shape the road.
    pub fn from_control_points(
        points: &[P2],
        half_width: f64,
        kerb_width: f64,
        barrier_offset: f64,
        sections: &[Section],
    ) -> Track {
        assert!(points.len() >= 4, "a track needs at least 4 control points");
        let dense = catmull_rom_loop(points);
        let (mut samples, total) = resample(&dense, half_width, barrier_offset);
        shape_road(&mut samples, sections, half_width, barrier_offset);
        let barriers = barriers_along(&samples);
        let rays = RayGrid::new(&barriers);
        let ground = TrackGround {
            terrain: build_ground(&samples, kerb_width),
            road: None,
        };
        Track {
            longest_segment: longest_segment(&samples),
            samples,
            length: total,
            half_width,
            kerb_width,
            barrier_offset,
            barriers,
            ground,
            bridge: None,
            rays,
            props: Vec::new(),
            shapes: Default::default(),
        }
    }

    /// Number of centre-line samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Always false: a track has at least 8 samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The sample at `index` modulo the sample count.
    pub fn sample(&self, index: usize) -> &TrackSample {
        &self.samples[index % self.samples.len()]
    }

    /// Sample index nearest distance `s` (m, any value: wrapped onto the loop).
    pub fn index_at(&self, s: f64) -> usize {
        let n = self.samples.len();
        let spacing = self.length / n as f64;
        let k = libm::floor(self.wrap(s) / spacing + 0.5) as usize;
        k % n
    }

    /// Centre-line point and unit tangent at distance `s` (m, wrapped), linearly interpolated.
    pub fn point_at(&self, s: f64) -> (P2, P2) {
        let n = self.samples.len();
        let spacing = self.length / n as f64;
        let s = self.wrap(s);
        let k = (libm::floor(s / spacing) as usize).min(n - 1);
        let t = (s - k as f64 * spacing) / spacing;
        let (a, b) = (self.samples[k], self.samples[(k + 1) % n]);
        (
            a.pos.plus(b.pos.minus(a.pos).scale(t)),
            a.tangent
                .plus(b.tangent.minus(a.tangent).scale(t))
                .normalize_or_zero(),
        )
    }

    /// `s.rem_euclid(length)` (m), the same bits, without its `fmod` for `s` in
    /// `(−length, 2·length)`: there it is `s` itself on `[0, length)` (`fmod` returns an `s`
    /// smaller than the divisor unchanged, -0 included), `s − length` on `[length, 2·length)`
    /// (the exact remainder; exact by Sterbenz's lemma) and `s + length` below 0 (the
    /// expression `rem_euclid` evaluates, with `s` for `fmod`'s result).
    fn wrap(&self, s: f64) -> f64 {
        let l = self.length;
        if s >= 0.0 && s < l {
            s
        } else if s >= l && s < 2.0 * l {
            s - l
        } else if s < 0.0 && s > -l {
            s + l
        } else {
            s.rem_euclid(l)
        }
    }

    /// Signed difference `b − a` of two track distances, wrapped into `(−length/2, length/2]`.
    pub fn delta_s(&self, a: f64, b: f64) -> f64 {
        let mut d = self.wrap(b - a);
        if d > 0.5 * self.length {
            d -= self.length;
        }
        d
    }

    /// Project a point onto the centre line. With `hint` (a previous [`Projection::index`]) only
    /// segments within 40 samples of it are searched; otherwise all of them.
    pub fn project(&self, p: P2, hint: Option<usize>) -> Projection {
        let n = self.samples.len();
        let (start, count) = match hint {
            Some(h) => ((h % n + n - 40.min(n / 2)) % n, (81).min(n)),
            None => (0, n),
        };
        // Segment i's squared distance from p and the parameter of its foot.
        let foot = |i: usize| -> (f64, f64) {
            let a = self.samples[i].pos;
            let b = self.samples[if i + 1 == n { 0 } else { i + 1 }].pos;
            let ab = b.minus(a);
            let t = (p.minus(a).dot(ab) / ab.dot(ab).max(1e-12)).clamp(0.0, 1.0);
            let d = p.minus(a.plus(ab.scale(t)));
            (d.dot(d), t)
        };
        // Segment i lies no nearer than |p − a_i| − L (L: the longest segment), and each start
        // j segments on no nearer than |p − a_i| − j·L. So where the start is farther than the
        // hinted segment's distance (the search visits it) by more than 2·L plus 1 µm (far more
        // than the rounding of these sums), that segment and the next few cannot be the
        // nearest, and are skipped before their feet are found: the answer is the full
        // search's, bit for bit.
        let reach = hint.map_or(f64::INFINITY, |h| libm::sqrt(foot(h % n).0));
        let mut best = (f64::INFINITY, 0usize, 0.0f64);
        let (mut i, mut k) = (start, 0);
        while k < count {
            let far =
                (p.minus(self.samples[i].pos).length() - reach - 1e-6) / self.longest_segment - 1.0;
            let step = if far >= 1.0 {
                (far as usize).min(count - k)
            } else {
                let (d2, t) = foot(i);
                if d2 < best.0 {
                    best = (d2, i, t);
                }
                1
            };
            k += step;
            i = (i + step) % n;
        }
        let (_, i, t) = best;
        let a = self.samples[i];
        let b = self.samples[(i + 1) % n];
        let spacing = self.length / n as f64;
        let foot = a.pos.plus(b.pos.minus(a.pos).scale(t));
        let tangent = b.pos.minus(a.pos).normalize_or_zero();
        Projection {
            index: i,
            s: self.wrap(a.s + t * spacing),
            lateral: p.minus(foot).dot(tangent.left()),
        }
    }

    /// Distance (m) from `origin` along the unit direction `dir` (world XZ) to the first
    /// crossing of either barrier, at any level, or `max` (m) when there is none within `max`
    /// (also for a non-finite ray).
    pub fn barrier_distance(&self, origin: P2, dir: P2, max: f64) -> f64 {
        self.barrier_distance_at(origin, f64::NAN, dir, max)
    }

    /// [`Track::barrier_distance`] for a car whose centre of mass is at height `y` (m): on a
    /// layered track only the barriers at its level count (see [`BARRIER_BELOW`]), so a car
    /// under the bridge does not see the bridge's rails, nor one on it the barriers below.
    /// On a one-level track the same as [`Track::barrier_distance`].
    pub fn barrier_distance_at(&self, origin: P2, y: f64, dir: P2, max: f64) -> f64 {
        self.barrier_fan_at(origin, y).distance(dir, max)
    }

    /// The rays from `origin` for a car at height `y` (m; NaN: every level counts), for many
    /// [`Track::barrier_distance_at`] from one point: [`BarrierFan::distance`] gives the same
    /// bits, the work that depends on the origin alone (its grid cell) done once.
    pub fn barrier_fan_at(&self, origin: P2, y: f64) -> BarrierFan<'_> {
        self.rays.fan(origin, y)
    }

    /// The grid position for `slot` (0 = pole): two columns, 8 m between rows, behind the start
    /// line. Returns (x, z, heading) with heading in rad about +Y (0 = +Z).
    pub fn grid_slot(&self, slot: usize) -> (f64, f64, f64) {
        let s = -12.0 - 7.0 * slot as f64;
        let (p, t) = self.point_at(s);
        let side = if slot.is_multiple_of(2) { 2.5 } else { -2.5 };
        let q = p.plus(t.left().scale(side));
        (q.x, q.z, libm::atan2(t.x, t.z))
    }

    /// A speed profile (m/s per sample): the fastest speed at which a car with lateral
    /// acceleration `a_lat` and braking deceleration `a_brake` (m/s², > 0) can follow the
    /// centre line, capped at `v_max` (m/s). Curvature is averaged over ±6 m.
    pub fn speed_profile(&self, a_lat: f64, a_brake: f64, v_max: f64) -> Vec<f64> {
        let n = self.samples.len();
        let mut v: Vec<f64> = (0..n)
            .map(|i| {
                let k: f64 = (0..7)
                    .map(|d| libm::fabs(self.samples[(i + n + d - 3) % n].curvature))
                    .sum::<f64>()
                    / 7.0;
                if k > 1e-6 {
                    libm::sqrt(a_lat / k).min(v_max)
                } else {
                    v_max
                }
            })
            .collect();
        let spacing = self.length / n as f64;
        // Backward pass (twice round the loop): arrive at each corner slow enough.
        for k in (0..2 * n).rev() {
            let i = k % n;
            let next = v[(i + 1) % n];
            let reach = libm::sqrt(next * next + 2.0 * a_brake * spacing);
            if v[i] > reach {
                v[i] = reach;
            }
        }
        v
    }
}

/// A dense closed polyline along the Catmull-Rom loop through `points` (≥ 4), starting at the
/// middle of the first span; its last point repeats the first.
fn catmull_rom_loop(points: &[P2]) -> Vec<P2> {
    let n = points.len();
    let mut dense = Vec::new();
    const SUB: usize = 64;
    for k in 0..n {
        let i = k % n;
        let (p0, p1, p2, p3) = (
            points[(i + n - 1) % n],
            points[i],
            points[(i + 1) % n],
            points[(i + 2) % n],
        );
        for j in 0..SUB {
            dense.push(catmull_rom(p0, p1, p2, p3, j as f64 / SUB as f64));
        }
    }
    dense.rotate_left(SUB / 2);
    dense.push(dense[0]);
    dense
}

/// Centre-line samples every ~[`SAMPLE_SPACING`] m along a dense closed polyline (its last
/// point repeats the first; s = 0 at its first point), flat, `half_width` m of asphalt and
/// barriers `barrier_offset` m out; and the loop's length (m).
pub(crate) fn resample(
    dense: &[P2],
    half_width: f64,
    barrier_offset: f64,
) -> (Vec<TrackSample>, f64) {
    // Arc length of the dense loop, then even resampling.
    let mut acc = vec![0.0];
    for w in dense.windows(2) {
        let l = acc[acc.len() - 1] + w[1].minus(w[0]).length();
        acc.push(l);
    }
    let total = acc[acc.len() - 1];
    let count = (total / SAMPLE_SPACING).round().max(8.0) as usize;
    let spacing = total / count as f64;
    let mut pos = Vec::with_capacity(count);
    let mut j = 0;
    for k in 0..count {
        let s = k as f64 * spacing;
        while acc[j + 1] < s {
            j += 1;
        }
        let t = (s - acc[j]) / (acc[j + 1] - acc[j]).max(1e-12);
        pos.push(dense[j].plus(dense[j + 1].minus(dense[j]).scale(t)));
    }
    let samples: Vec<TrackSample> = (0..count)
        .map(|k| {
            let prev = pos[(k + count - 1) % count];
            let next = pos[(k + 1) % count];
            let tangent = next.minus(prev).normalize_or_zero();
            // Curvature from the turn of the tangent over two spacings; + = left.
            let t_in = pos[k].minus(prev).normalize_or_zero();
            let t_out = next.minus(pos[k]).normalize_or_zero();
            let turn = libm::atan2(t_out.dot(t_in.left()), t_out.dot(t_in));
            TrackSample {
                pos: pos[k],
                tangent,
                s: k as f64 * spacing,
                curvature: turn / spacing,
                width: [half_width; 2],
                barrier: [barrier_offset; 2],
                height: 0.0,
                bank: 0.0,
                bumps: 0.0,
            }
        })
        .collect();
    (samples, total)
}

/// Heights, banks, bumps and widths of the road from the sections.
fn shape_road(
    samples: &mut [TrackSample],
    sections: &[Section],
    half_width: f64,
    barrier_offset: f64,
) {
    let n = samples.len();
    // The road follows the hills along its length, smoothed over ±20 m.
    let base: Vec<f64> = (0..n)
        .map(|i| {
            let k = 10;
            (0..=2 * k)
                .map(|d| {
                    let p = samples[(i + n + d - k) % n].pos;
                    hills(p.x, p.z)
                })
                .sum::<f64>()
                / (2 * k + 1) as f64
        })
        .collect();
    let runoff = barrier_offset - half_width;
    let turn: Vec<f64> = sections
        .iter()
        .map(|sec| {
            samples
                .iter()
                .filter(|t| t.s > sec.s0 && t.s < sec.s1)
                .map(|t| t.curvature)
                .sum()
        })
        .collect();
    for i in 0..n {
        let t = &mut samples[i];
        t.height = base[i];
        for (k, sec) in sections.iter().enumerate() {
            let w = sec.weight(t.s);
            if w == 0.0 {
                continue;
            }
            match sec.feature {
                Feature::Bank(deg) => {
                    // Banked raises the outside of the section's turn (its mean curvature).
                    let outside = if turn[k] < 0.0 { 1.0 } else { -1.0 };
                    t.bank += w * outside * libm::tan(deg.to_radians());
                }
                Feature::Crest(h) => {
                    let x = (t.s - sec.s0) / (sec.s1 - sec.s0);
                    t.height += h * 0.5 * (1.0 - libm::cos(2.0 * core::f64::consts::PI * x));
                }
                Feature::Bumps(a) => t.bumps = t.bumps.max(w * a),
                Feature::DriftPad(width, side) => {
                    let side = side.min(1);
                    t.width[side] = half_width + w * (width - half_width);
                    t.barrier[side] = t.width[side] + runoff;
                }
            }
        }
    }
    // The drift pad is flat: blend its heights to the one at its middle, and no bank.
    for sec in sections {
        if let Feature::DriftPad(..) = sec.feature {
            let mid = ((sec.s0 + sec.s1) * 0.5 / (samples[1].s - samples[0].s)) as usize % n;
            let h = samples[mid].height;
            for t in samples.iter_mut() {
                let w = sec.weight(t.s);
                t.height += w * (h - t.height);
                t.bank *= 1.0 - w;
            }
        }
    }
    // Bank angles take the sign of each sample's own turn; smooth it along the track so that a
    // wobble of the curvature never flips the bank.
    let bank: Vec<f64> = (0..n)
        .map(|i| {
            (0..=8)
                .map(|d| samples[(i + n + d - 4) % n].bank)
                .sum::<f64>()
                / 9.0
        })
        .collect();
    for (t, b) in samples.iter_mut().zip(bank) {
        t.bank = b;
    }
}

/// The nearest centre-line point of each grid point within `reach` of the track:
/// (squared distance, segment index, parameter along the segment), by rasterising each
/// segment's neighbourhood.
fn nearest_segments(
    samples: &[TrackSample],
    grid: (f64, f64, usize, usize),
    offset: f64,
    reach: impl Fn(usize) -> f64,
) -> Vec<(f64, usize, f64)> {
    let (x0, z0, nx, nz) = grid;
    let mut best = vec![(f64::INFINITY, 0usize, 0.0f64); nx * nz];
    let n = samples.len();
    for i in 0..n {
        let a = samples[i].pos;
        let b = samples[(i + 1) % n].pos;
        let ab = b.minus(a);
        let r = reach(i);
        let lo = |v: f64, o: f64| ((v - r - o) / CELL - offset).max(0.0).floor() as usize;
        let hi = |v: f64, o: f64, m: usize| {
            (((v + r - o) / CELL - offset).ceil().max(0.0) as usize + 1).min(m)
        };
        for j in lo(a.z.min(b.z), z0)..hi(a.z.max(b.z), z0, nz) {
            for k in lo(a.x.min(b.x), x0)..hi(a.x.max(b.x), x0, nx) {
                let p = P2::new(
                    x0 + (k as f64 + offset) * CELL,
                    z0 + (j as f64 + offset) * CELL,
                );
                let t = (p.minus(a).dot(ab) / ab.dot(ab).max(1e-12)).clamp(0.0, 1.0);
                let d = p.minus(a.plus(ab.scale(t)));
                let d2 = d.dot(d);
                let cell = &mut best[j * nx + k];
                if d2 < cell.0 {
                    *cell = (d2, i, t);
                }
            }
        }
    }
    best
}

/// Road properties at segment `i`, parameter `t`, and the signed lateral distance of `p`.
fn road_at(samples: &[TrackSample], i: usize, t: f64, p: P2) -> (TrackSample, f64) {
    let n = samples.len();
    let (a, b) = (samples[i], samples[(i + 1) % n]);
    let lerp = |x: f64, y: f64| x + (y - x) * t;
    let foot = a.pos.plus(b.pos.minus(a.pos).scale(t));
    let left = b.pos.minus(a.pos).normalize_or_zero().left();
    let spacing = b.s - a.s;
    let s = a.s + t * if spacing > 0.0 { spacing } else { samples[1].s };
    let r = TrackSample {
        pos: foot,
        tangent: left,
        s,
        curvature: lerp(a.curvature, b.curvature),
        width: [lerp(a.width[0], b.width[0]), lerp(a.width[1], b.width[1])],
        barrier: [
            lerp(a.barrier[0], b.barrier[0]),
            lerp(a.barrier[1], b.barrier[1]),
        ],
        height: lerp(a.height, b.height),
        bank: lerp(a.bank, b.bank),
        bumps: lerp(a.bumps, b.bumps),
    };
    (r, p.minus(foot).dot(left))
}

/// Height of the road surface at lateral distance `lat` (m) from the centre.
fn road_height(r: &TrackSample, lat: f64, kerb_width: f64) -> f64 {
    let side = if lat >= 0.0 { 0 } else { 1 };
    let lat_c = lat.clamp(-(r.barrier[1] + 2.0), r.barrier[0] + 2.0);
    let mut y = r.height + r.bank * lat_c;
    if r.bumps > 0.0 && lat.abs() < r.width[side] + kerb_width {
        use core::f64::consts::PI;
        y += r.bumps * libm::sin(2.0 * PI * r.s / 4.5) * libm::cos(2.0 * PI * lat / 3.6);
    }
    y
}

/// Width of the blend from the road's cross-section to the open hills (m).
const BLEND: f64 = 20.0;

/// The terrain grid around a centre line with `margin` m beyond it on every side: its origin
/// (whole metres) and vertex counts of [`CELL`] spacing, `(x0, z0, nx, nz)`.
fn grid_around(samples: &[TrackSample], margin: f64) -> (f64, f64, usize, usize) {
    let (mut x0, mut z0, mut x1, mut z1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for t in samples {
        x0 = x0.min(t.pos.x);
        z0 = z0.min(t.pos.z);
        x1 = x1.max(t.pos.x);
        z1 = z1.max(t.pos.z);
    }
    let (x0, z0) = (libm::floor(x0 - margin), libm::floor(z0 - margin));
    let nx = ((x1 + margin - x0) / CELL) as usize + 2;
    let nz = ((z1 + margin - z0) / CELL) as usize + 2;
    (x0, z0, nx, nz)
}

/// The terrain: the road's own shape out to the barriers, blended into rolling hills beyond;
/// asphalt, kerbs and grass by lateral distance.
fn build_ground(samples: &[TrackSample], kerb_width: f64) -> Heightfield {
    let max_barrier = samples
        .iter()
        .map(|t| t.barrier[0].max(t.barrier[1]))
        .fold(0.0, f64::max);
    let margin = max_barrier + BLEND + 8.0;
    let (x0, z0, nx, nz) = grid_around(samples, margin);
    let reach_h = |i: usize| samples[i].barrier[0].max(samples[i].barrier[1]) + BLEND + 2.0;
    let reach_s = |i: usize| samples[i].width[0].max(samples[i].width[1]) + kerb_width + 2.0;
    let verts = nearest_segments(samples, (x0, z0, nx, nz), 0.0, reach_h);
    let (cx, cz) = (nx - 1, nz - 1);
    let cells = nearest_segments(samples, (x0, z0, cx, cz), 0.5, reach_s);
    let height = |x: f64, z: f64| {
        let k = (libm::round((x - x0) / CELL) as usize).min(nx - 1);
        let j = (libm::round((z - z0) / CELL) as usize).min(nz - 1);
        let (d2, i, t) = verts[j * nx + k];
        let open = hills(x, z);
        if !d2.is_finite() {
            return open;
        }
        let p = P2::new(x, z);
        let (r, lat) = road_at(samples, i, t, p);
        let side = if lat >= 0.0 { 0 } else { 1 };
        let edge = r.barrier[side] + 2.0;
        let road = road_height(&r, lat, kerb_width);
        if lat.abs() <= edge {
            road
        } else {
            let u = ((lat.abs() - edge) / BLEND).min(1.0);
            let w = u * u * (3.0 - 2.0 * u);
            road + (open - road) * w
        }
    };
    let surface = |x: f64, z: f64| {
        let k = (((x - x0) / CELL) as usize).min(cx - 1);
        let j = (((z - z0) / CELL) as usize).min(cz - 1);
        let (d2, i, t) = cells[j * cx + k];
        if !d2.is_finite() {
            return SurfaceKind::Grass.surface();
        }
        let (r, lat) = road_at(samples, i, t, P2::new(x, z));
        let w = r.width[if lat >= 0.0 { 0 } else { 1 }];
        if lat.abs() <= w {
            SurfaceKind::Asphalt.surface()
        } else if lat.abs() <= w + kerb_width {
            SurfaceKind::Concrete.surface()
        } else {
            SurfaceKind::Grass.surface()
        }
    };
    Heightfield::from_fn(nx, nz, CELL, (x0, z0), height, surface)
        .expect("the circuit's heightfield is within the library's limits")
}

/// The grass around a layered track: flat just below the road (y = −0.05 m) within 20 m of
/// the centre line, rising into the hills beyond over 40 m.
fn build_open_ground(samples: &[TrackSample]) -> Heightfield {
    let margin = 70.0;
    let (x0, z0, nx, nz) = grid_around(samples, margin);
    let near = nearest_segments(samples, (x0, z0, nx, nz), 0.0, |_| 62.0);
    let height = |x: f64, z: f64| {
        let k = (libm::round((x - x0) / CELL) as usize).min(nx - 1);
        let j = (libm::round((z - z0) / CELL) as usize).min(nz - 1);
        let d = libm::sqrt(near[j * nx + k].0);
        let u = ((d - 20.0) / 40.0).clamp(0.0, 1.0);
        let w = u * u * (3.0 - 2.0 * u);
        -0.05 + w * 0.6 * (hills(x, z) + 5.3)
    };
    Heightfield::from_fn(nx, nz, CELL, (x0, z0), height, |_, _| {
        SurfaceKind::Grass.surface()
    })
    .expect("the figure-8's heightfield is within the library's limits")
}

#[cfg(test)]
mod tests {
    use super::*;
    use wallwheel::Ground;

    /// Two parts of the track that are far apart along it must be far apart on the ground too,
    /// or the barriers of one would cut through the other.
    #[test]
    fn circuit_never_comes_near_itself() {
        let t = Track::circuit();
        let n = t.len();
        for i in 0..n {
            let a = t.samples[i];
            let walls = [
                a.pos.plus(a.tangent.left().scale(a.barrier[0])),
                a.pos.plus(a.tangent.left().scale(-a.barrier[1])),
            ];
            for j in 0..n {
                let b = t.samples[j];
                let along = t.delta_s(a.s, b.s).abs();
                if along < 120.0 {
                    continue;
                }
                // Neither this sample's road nor its barriers may reach another part's road.
                let room = b.width[0].max(b.width[1]) + t.kerb_width + 3.0;
                let d = a.pos.minus(b.pos).length();
                assert!(
                    d > 2.0 * t.barrier_offset + 4.0,
                    "samples {i}, {j}: {d:.1} m apart"
                );
                for w in walls {
                    let d = w.minus(b.pos).length();
                    assert!(
                        d > room,
                        "barrier of {i} is {d:.1} m from the centre of {j}"
                    );
                }
            }
        }
    }

    /// The barrier offset curves must not fold over: every turn's radius exceeds the barrier
    /// offset with room to spare.
    #[test]
    fn corners_are_wider_than_the_barrier_offset() {
        let t = Track::circuit();
        let k_max = t
            .samples
            .iter()
            .map(|s| s.curvature.abs())
            .fold(0.0, f64::max);
        assert!(
            1.0 / k_max > t.barrier_offset * 1.3,
            "tightest radius {:.1} m",
            1.0 / k_max
        );
        assert!(t.length > 800.0 && t.length < 2000.0, "length {}", t.length);
    }

    #[test]
    fn surfaces_follow_the_centre_line() {
        let t = Track::circuit();
        for i in (0..t.len()).step_by(17) {
            let s = t.samples[i];
            let [wl, wr] = s.width;
            let on = s.pos.plus(s.tangent.left().scale(2.0));
            let kerb = s
                .pos
                .plus(s.tangent.left().scale(-(wr + 0.5 * t.kerb_width)));
            let off = s.pos.plus(s.tangent.left().scale(wl + t.kerb_width + 3.0));
            let kind = |p: P2| t.ground.sample(p.x, p.z).unwrap().surface.kind;
            assert_eq!(kind(on), SurfaceKind::Asphalt, "sample {i}");
            assert_eq!(kind(kerb), SurfaceKind::Concrete, "sample {i}");
            assert_eq!(kind(off), SurfaceKind::Grass, "sample {i}");
        }
    }

    fn height(t: &Track, s: f64, lat: f64) -> f64 {
        let (p, tan) = t.point_at(s);
        let q = p.plus(tan.left().scale(lat));
        t.ground.sample(q.x, q.z).unwrap().height
    }

    fn section(name: &str) -> Section {
        *SECTIONS.iter().find(|s| s.name == name).unwrap()
    }

    /// In the banked turns the outside of the road is higher; off-camber, the inside.
    #[test]
    fn banked_turns_raise_the_outside() {
        let t = Track::circuit();
        for (name, deg) in [("banked turn 1", 9.0), ("banked hairpin", 14.0)] {
            let sec = section(name);
            let mid = 0.5 * (sec.s0 + sec.s1);
            let k = t.sample(t.index_at(mid)).curvature;
            // Outside is the right (−lat) in a left turn (k > 0).
            let outside = if k > 0.0 { -1.0 } else { 1.0 };
            let rise = height(&t, mid, 5.0 * outside) - height(&t, mid, -5.0 * outside);
            let want = 10.0 * libm::tan(f64::to_radians(deg));
            assert!(
                (rise - want).abs() < 0.3 * want,
                "{name}: rise {rise:.2} m, want {want:.2}"
            );
        }
        let sec = section("off-camber crest");
        let mid = 0.5 * (sec.s0 + sec.s1);
        let k = t.sample(t.index_at(mid)).curvature;
        let outside = if k > 0.0 { -1.0 } else { 1.0 };
        assert!(height(&t, mid, 5.0 * outside) < height(&t, mid, -5.0 * outside));
    }

    /// The crests stand above the road just before and after them.
    #[test]
    fn crests_rise_above_the_road() {
        let t = Track::circuit();
        for sec in SECTIONS
            .iter()
            .filter(|s| matches!(s.feature, Feature::Crest(_)))
        {
            let Feature::Crest(h) = sec.feature else {
                unreachable!()
            };
            let mid = 0.5 * (sec.s0 + sec.s1);
            let around = 0.5 * (height(&t, sec.s0, 0.0) + height(&t, sec.s1, 0.0));
            let top = height(&t, mid, 0.0);
            assert!(
                (top - around - h).abs() < 0.5,
                "{}: {:.2} m",
                sec.name,
                top - around
            );
        }
    }

    /// The bumps section is rough (height changes by several cm within a metre or two), the
    /// road elsewhere is smooth.
    #[test]
    fn bumps_only_in_the_bumpy_section() {
        let t = Track::circuit();
        let roughness = |s0: f64| {
            (0..40)
                .map(|k| {
                    let s = s0 + 0.5 * k as f64;
                    let d2 = height(&t, s + 1.1, 0.0) - 2.0 * height(&t, s, 0.0)
                        + height(&t, s - 1.1, 0.0);
                    d2.abs()
                })
                .fold(0.0, f64::max)
        };
        let b = section("bumps");
        assert!(roughness(0.5 * (b.s0 + b.s1)) > 0.05);
        assert!(roughness(250.0) < 0.01);
    }

    /// The drift pad is paved and flat far out on its side, and its barrier stands beyond it.
    #[test]
    fn drift_pad_is_wide_flat_asphalt() {
        let t = Track::circuit();
        let sec = section("drift pad");
        let Feature::DriftPad(width, side) = sec.feature else {
            unreachable!()
        };
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let mid = 0.5 * (sec.s0 + sec.s1);
        let (p, tan) = t.point_at(mid);
        let mut hs = Vec::new();
        for k in 0..=10 {
            let lat = sign * (width - 2.0) * k as f64 / 10.0;
            let q = p.plus(tan.left().scale(lat));
            let g = t.ground.sample(q.x, q.z).unwrap();
            assert_eq!(g.surface.kind, SurfaceKind::Asphalt, "lat {lat}");
            hs.push(g.height);
        }
        let spread = hs.iter().cloned().fold(f64::MIN, f64::max)
            - hs.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread < 0.15, "pad height spread {spread:.2} m");
        assert!(t.sample(t.index_at(mid)).barrier[side] > width);
    }

    /// A small deterministic generator for test points (SplitMix64 to [0, 1)).
    fn uniform(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        (z ^ (z >> 31)) as f64 / 18_446_744_073_709_551_616.0
    }

    /// The grid's near queries list exactly the vertices and segments that a walk over all of
    /// them selects, in index order, anywhere on and around the circuit and for any radius.
    #[test]
    fn near_queries_equal_a_walk_over_every_vertex() {
        let t = Track::circuit();
        let (x0, z0, x1, z1) = t.ground.terrain.bounds();
        let mut rng = 7;
        for _ in 0..4000 {
            let p = P2::new(
                x0 - 20.0 + (x1 - x0 + 40.0) * uniform(&mut rng),
                z0 - 20.0 + (z1 - z0 + 40.0) * uniform(&mut rng),
            );
            let r = 0.5 + 15.0 * uniform(&mut rng);
            for b in &t.barriers {
                let n = b.points().len();
                let within = |k: usize| {
                    let d = b.points()[k].minus(p);
                    d.dot(d) <= r * r
                };
                let verts: Vec<u32> = (0..n).filter(|&k| within(k)).map(|k| k as u32).collect();
                let segs: Vec<u32> = (0..n)
                    .filter(|&k| within(k) || within((k + 1) % n))
                    .map(|k| k as u32)
                    .collect();
                let mut buf = [0; NEAR_MAX];
                assert_eq!(b.vertices_near(p, r, &mut buf).unwrap(), &verts[..]);
                assert_eq!(b.segments_near(p, r, &mut buf).unwrap(), &segs[..]);
            }
        }
        let mut buf = [0; NEAR_MAX];
        let b = &t.barriers[0];
        assert!(b
            .vertices_near(P2::new(f64::NAN, 0.0), 3.0, &mut buf)
            .is_none());
        // So many vertices that they do not fit: the caller is told to walk them all.
        assert!(b.vertices_near(t.samples[0].pos, 500.0, &mut buf).is_none());
    }

    /// The previous ray cast (each ray found its cell and read its segments through their
    /// indices), kept here as the reference: the cast a fan shares the origin's cell for.
    fn reference_cast(t: &Track, origin: P2, y: f64, dir: P2, max: f64) -> f64 {
        let g = &t.rays.grid;
        let mut ends = Vec::new();
        let mut heights = Vec::new();
        for b in &t.barriers {
            let (p, n) = (b.points(), b.points().len());
            ends.extend((0..n).map(|i| (p[i], p[(i + 1) % n].minus(p[i]))));
            if let Some(h) = b.heights() {
                heights.extend((0..n).map(|i| (h[i], h[(i + 1) % n])));
            }
        }
        let heights = t.layered().then_some(heights);
        let mut best = max;
        let mut f = |cell: &[u32]| {
            for &k in cell {
                if let (Some(h), false) = (&heights, y.is_nan()) {
                    let (ha, hb) = h[k as usize];
                    if !(y > ha.min(hb) - BARRIER_BELOW && y < ha.max(hb) + BARRIER_ABOVE) {
                        continue;
                    }
                }
                let (a, e) = ends[k as usize];
                let denom = dir.cross(e);
                let ao = a.minus(origin);
                let flip = if denom < 0.0 { -1.0 } else { 1.0 };
                let (un, dn) = (flip * ao.cross(dir), flip * denom);
                if !(dn > 0.0 && un >= 0.0 && un <= dn) {
                    continue;
                }
                let tn = flip * ao.cross(e);
                if tn >= 0.0 && tn < best * dn {
                    best = tn / dn;
                }
            }
            best
        };
        let zero = origin.x * 0.0 + origin.z * 0.0 + dir.x * 0.0 + dir.z * 0.0 + max * 0.0;
        if zero != 0.0 || max <= 0.0 {
            return max;
        }
        let min = |a: f64, b: f64| if a < b { a } else { b };
        let max_of = |a: f64, b: f64| if a > b { a } else { b };
        let (lo, hi) = (
            P2::new(g.x0, g.z0),
            P2::new(g.x0 + g.nx as f64 * g.cell, g.z0 + g.nz as f64 * g.cell),
        );
        let (mut t0, mut t1) = (0.0f64, max);
        for (o, d, l, h) in [(origin.x, dir.x, lo.x, hi.x), (origin.z, dir.z, lo.z, hi.z)] {
            if d == 0.0 {
                if o < l || o > h {
                    return max;
                }
            } else {
                let (a, b) = ((l - o) / d, (h - o) / d);
                t0 = max_of(t0, min(a, b));
                t1 = min(t1, max_of(a, b));
            }
        }
        if t0 > t1 {
            return max;
        }
        let entry = origin.plus(dir.scale(t0));
        let (mut k, mut j) = (g.col(entry.x), g.row(entry.z));
        let axis = |o: f64, d: f64, i: usize, base: f64| -> (isize, f64, f64) {
            if d > 0.0 {
                let edge = base + (i + 1) as f64 * g.cell;
                (1, (edge - o) / d, g.cell / d)
            } else if d < 0.0 {
                let edge = base + i as f64 * g.cell;
                (-1, (edge - o) / d, -g.cell / d)
            } else {
                (0, f64::INFINITY, f64::INFINITY)
            }
        };
        let (sx, mut tx, dx) = axis(origin.x, dir.x, k, g.x0);
        let (sz, mut tz, dz) = axis(origin.z, dir.z, j, g.z0);
        let last = |s: isize, n: usize| match s {
            1 => n - 1,
            -1 => 0,
            _ => usize::MAX,
        };
        let (kx, jz) = (last(sx, g.nx), last(sz, g.nz));
        let mut stop = t1;
        loop {
            let [s0, s1] = g.cells[j * g.nx + k];
            if s0 != s1 {
                stop = min(f(&g.items[s0 as usize..s1 as usize]), t1);
            }
            if min(tx, tz) >= stop {
                return best;
            }
            if tx < tz {
                if k == kx {
                    return best;
                }
                k = k.wrapping_add_signed(sx);
                tx += dx;
            } else {
                if j == jz {
                    return best;
                }
                j = j.wrapping_add_signed(sz);
                tz += dz;
            }
        }
    }

    /// A fan's rays give the previous cast's bits: on both tracks, from points on, around and
    /// far off the road (outside the grid too, and not finite), at the road's height, above and
    /// below it and at no height, along random directions (the axes and zero too) and ranges.
    #[test]
    fn fan_rays_equal_the_previous_cast() {
        let mut rng = 3;
        for t in [Track::circuit(), Track::figure8().unwrap()] {
            let mut hits = 0;
            for k in 0..6000 {
                let s = t.length * uniform(&mut rng);
                let (c, tan) = t.point_at(s);
                let off = match k % 10 {
                    0 => 2000.0,
                    1 | 2 => 200.0,
                    _ => 40.0,
                };
                let mut o = c.plus(tan.left().scale(off * (uniform(&mut rng) - 0.5)));
                if k % 97 == 0 {
                    o = P2::new(f64::NAN, o.z);
                }
                let level = t.sample(t.index_at(s)).height;
                let y = match k % 4 {
                    0 => f64::NAN,
                    1 => level + 0.5,
                    2 => level + 20.0 * (uniform(&mut rng) - 0.5),
                    _ => level - 1.0,
                };
                let fan = t.barrier_fan_at(o, y);
                for r in 0..9 {
                    let a = 2.0 * core::f64::consts::PI * uniform(&mut rng);
                    let mut d = P2::new(libm::sin(a), libm::cos(a));
                    match r {
                        0 => d = P2::new(d.x.signum(), 0.0),
                        1 => d = P2::new(0.0, d.z.signum()),
                        2 if k % 13 == 0 => d = P2::new(0.0, 0.0),
                        _ => {}
                    }
                    let max = if k % 50 == 0 {
                        f64::INFINITY
                    } else {
                        0.5 + 150.0 * uniform(&mut rng)
                    };
                    let want = reference_cast(&t, o, y, d, max);
                    let got = fan.distance(d, max);
                    assert_eq!(got.to_bits(), want.to_bits(), "{o:?} {y} {d:?} {max}");
                    assert_eq!(
                        t.barrier_distance_at(o, y, d, max).to_bits(),
                        want.to_bits()
                    );
                    hits += (got < max) as usize;
                }
            }
            assert!(hits > 15000, "{hits} hits");
        }
    }

    /// `wrap` is `rem_euclid(length)`, bit for bit, near and far from the loop.
    #[test]
    fn wrap_equals_rem_euclid() {
        let t = Track::circuit();
        let l = t.length;
        let mut rng = 9;
        let mut cases = vec![0.0, -0.0, l, -l, 2.0 * l, -2.0 * l, f64::NAN, f64::INFINITY];
        for k in [l, 2.0 * l, -l] {
            cases.extend([k.next_up(), k.next_down()]);
        }
        for _ in 0..20000 {
            cases.push(8.0 * l * (uniform(&mut rng) - 0.5));
        }
        for s in cases {
            assert_eq!(t.wrap(s).to_bits(), s.rem_euclid(l).to_bits(), "{s}");
        }
    }

    /// A barrier ray finds the nearest crossing among all segments of both barriers; from the
    /// centre line, square to the track, it meets each barrier at the barrier's distance.
    #[test]
    fn rays_find_the_nearest_barrier_crossing() {
        let t = Track::circuit();
        let brute = |o: P2, d: P2, max: f64| {
            let mut best = max;
            for b in &t.barriers {
                let n = b.points().len();
                for seg in 0..n {
                    let a = b.points()[seg];
                    let e = b.points()[(seg + 1) % n].minus(a);
                    let denom = d.cross(e);
                    if denom != 0.0 {
                        let ao = a.minus(o);
                        let (tt, u) = (ao.cross(e) / denom, ao.cross(d) / denom);
                        if tt >= 0.0 && tt < best && (0.0..=1.0).contains(&u) {
                            best = tt;
                        }
                    }
                }
            }
            best
        };
        let mut rng = 11;
        let mut hits = 0;
        for _ in 0..3000 {
            let s = t.length * uniform(&mut rng);
            let (c, tan) = t.point_at(s);
            let o = c.plus(tan.left().scale(30.0 * (uniform(&mut rng) - 0.5)));
            let a = 2.0 * core::f64::consts::PI * uniform(&mut rng);
            let d = P2::new(libm::sin(a), libm::cos(a));
            let max = 5.0 + 100.0 * uniform(&mut rng);
            let got = t.barrier_distance(o, d, max);
            let want = brute(o, d, max);
            assert!((got - want).abs() < 1e-9, "{o:?} {d:?}: {got} vs {want}");
            hits += (got < max) as usize;
        }
        assert!(hits > 1500, "{hits} hits");
        for i in (0..t.len()).step_by(23) {
            let sm = t.samples[i];
            let left = sm.tangent.left();
            let l = t.barrier_distance(sm.pos, left, 100.0);
            let r = t.barrier_distance(sm.pos, left.scale(-1.0), 100.0);
            assert!((l - sm.barrier[0]).abs() < 0.2, "sample {i}: left {l:.2}");
            assert!((r - sm.barrier[1]).abs() < 0.2, "sample {i}: right {r:.2}");
        }
        assert_eq!(
            t.barrier_distance(P2::new(f64::NAN, 0.0), P2::new(1.0, 0.0), 50.0),
            50.0
        );
        // Far outside, pointing away: nothing within range.
        let far = P2::new(1e4, 1e4);
        assert_eq!(t.barrier_distance(far, P2::new(1.0, 0.0), 50.0), 50.0);
    }

    #[test]
    fn projection_recovers_distance_and_side() {
        let t = Track::circuit();
        for s in [0.0, 13.0, 250.5, t.length - 1.0] {
            let (p, tan) = t.point_at(s);
            let q = p.plus(tan.left().scale(-3.0));
            for hint in [None, Some(t.index_at(s) + 5)] {
                let pr = t.project(q, hint);
                assert!(t.delta_s(pr.s, s).abs() < 0.3, "s {s}: got {}", pr.s);
                assert!((pr.lateral + 3.0).abs() < 0.1, "lateral {}", pr.lateral);
            }
        }
    }

    /// The projection's skipping of far segments changes nothing: on both tracks, for points
    /// on and around the road (and far off it, and NaN), hinted near and far from the answer
    /// or not at all, it gives the bits of the plain search over every segment of the window.
    #[test]
    fn projection_equals_the_plain_search() {
        for t in [Track::circuit(), Track::figure8().unwrap()] {
            let n = t.len();
            let plain = |p: P2, hint: Option<usize>| {
                let (start, count) = match hint {
                    Some(h) => ((h % n + n - 40.min(n / 2)) % n, (81).min(n)),
                    None => (0, n),
                };
                let mut best = (f64::INFINITY, 0usize, 0.0f64);
                for k in 0..count {
                    let i = (start + k) % n;
                    let a = t.samples[i].pos;
                    let ab = t.samples[(i + 1) % n].pos.minus(a);
                    let u = (p.minus(a).dot(ab) / ab.dot(ab).max(1e-12)).clamp(0.0, 1.0);
                    let d = p.minus(a.plus(ab.scale(u)));
                    if d.dot(d) < best.0 {
                        best = (d.dot(d), i, u);
                    }
                }
                let (_, i, u) = best;
                let (a, b) = (t.samples[i], t.samples[(i + 1) % n]);
                let foot = a.pos.plus(b.pos.minus(a.pos).scale(u));
                Projection {
                    index: i,
                    s: (a.s + u * (t.length / n as f64)).rem_euclid(t.length),
                    lateral: p
                        .minus(foot)
                        .dot(b.pos.minus(a.pos).normalize_or_zero().left()),
                }
            };
            let bits = |p: Projection| (p.index, p.s.to_bits(), p.lateral.to_bits());
            let mut rng = 5;
            for k in 0..4000 {
                let s = t.length * uniform(&mut rng);
                let (c, tan) = t.point_at(s);
                let off = if k % 10 == 0 { 400.0 } else { 40.0 };
                let p = c.plus(tan.left().scale(off * (uniform(&mut rng) - 0.5)));
                let near = t.index_at(s);
                for hint in [
                    None,
                    Some(near),
                    Some(near + 30),
                    Some(near + n / 2),
                    Some(7 * n),
                ] {
                    assert_eq!(
                        bits(t.project(p, hint)),
                        bits(plain(p, hint)),
                        "{p:?} {hint:?}"
                    );
                }
            }
            let nan = P2::new(f64::NAN, 1.0);
            assert_eq!(bits(t.project(nan, Some(3))), bits(plain(nan, Some(3))));
        }
    }

    #[test]
    fn grid_is_behind_the_line_and_on_asphalt() {
        let t = Track::circuit();
        for slot in 0..6 {
            let (x, z, _) = t.grid_slot(slot);
            let pr = t.project(P2::new(x, z), None);
            assert!(t.delta_s(0.0, pr.s) < -5.0, "slot {slot} at s {}", pr.s);
            let kind = t.ground.sample(x, z).unwrap().surface.kind;
            assert_eq!(kind, SurfaceKind::Asphalt);
        }
    }

    #[test]
    fn speed_profile_brakes_before_corners() {
        let t = Track::circuit();
        let v = t.speed_profile(8.0, 8.0, 60.0);
        let n = v.len();
        let spacing = t.length / n as f64;
        for i in 0..n {
            let (a, b) = (v[i], v[(i + 1) % n]);
            // No sample asks for more deceleration than a_brake to reach the next.
            assert!(a * a - b * b <= 2.0 * 8.0 * spacing + 1e-9, "sample {i}");
        }
        let slowest = v.iter().cloned().fold(f64::MAX, f64::min);
        assert!(slowest > 8.0 && slowest < 35.0, "slowest {slowest}");
    }
}
