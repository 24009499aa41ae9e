//! Ground: the query trait (casts), surfaces, a plane at any slope, a heightfield, terrain
//! builders, and grounds made of several.
//!
//! The vehicle asks the ground one kind of question, a [`Cast`]: a sphere (a wheel) or a ray (a
//! chassis corner) swept along a line, answered with the first [`Hit`]: distance, point,
//! normal, surface, and for an engine's world the body hit and its velocity there. Every ground
//! here is static and answers exactly: the plane analytically, the heightfield (two triangles a
//! cell) with the same triangle test the triangle mesh uses. Outside a heightfield there is no
//! ground at all: a car driven off its edge falls.

mod cast;
#[cfg(feature = "mesh-files")]
pub mod load;
#[cfg(feature = "mesh")]
mod mesh;

pub use cast::{BodyId, Cast, Hit};
#[cfg(feature = "mesh")]
pub use mesh::{Mesh, MeshError};

use crate::math::Vec3;
use serde::{Deserialize, Serialize};

/// What a wheel rolls on. `friction` is the surface's Coulomb coefficient μ_s (dimensionless,
/// ≥ 0), multiplied by the tyre's `tyre_grip` to give the friction limit of a wheel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Surface {
    pub kind: SurfaceKind,
    /// Coulomb friction coefficient, ≥ 0 (typical: asphalt 1.0, grass 0.55, ice 0.1).
    pub friction: f64,
}

/// The named kinds of surface, for drawing and telemetry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SurfaceKind {
    Asphalt,
    Concrete,
    Gravel,
    Grass,
    Sand,
    Ice,
}

impl SurfaceKind {
    /// Every kind, in the order of their names in scenario files.
    pub const ALL: [SurfaceKind; 6] = [
        SurfaceKind::Asphalt,
        SurfaceKind::Concrete,
        SurfaceKind::Gravel,
        SurfaceKind::Grass,
        SurfaceKind::Sand,
        SurfaceKind::Ice,
    ];

    /// The surface of this kind with its typical friction coefficient.
    pub fn surface(self) -> Surface {
        let friction = match self {
            SurfaceKind::Asphalt => 1.0,
            SurfaceKind::Concrete => 0.9,
            SurfaceKind::Gravel => 0.65,
            SurfaceKind::Grass => 0.55,
            SurfaceKind::Sand => 0.45,
            SurfaceKind::Ice => 0.1,
        };
        Surface {
            kind: self,
            friction,
        }
    }

    /// The name used in scenario files (`asphalt`, `grass`, …).
    pub fn name(self) -> &'static str {
        match self {
            SurfaceKind::Asphalt => "asphalt",
            SurfaceKind::Concrete => "concrete",
            SurfaceKind::Gravel => "gravel",
            SurfaceKind::Grass => "grass",
            SurfaceKind::Sand => "sand",
            SurfaceKind::Ice => "ice",
        }
    }

    /// The kind of a scenario-file name.
    pub fn from_name(name: &str) -> Option<SurfaceKind> {
        SurfaceKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl Surface {
    pub const ASPHALT: Surface = Surface {
        kind: SurfaceKind::Asphalt,
        friction: 1.0,
    };
}

impl Default for Surface {
    fn default() -> Self {
        Surface::ASPHALT
    }
}

/// The terrain at one point, seen from above.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundSample {
    /// Terrain height at the queried (x, z), world Y (m).
    pub height: f64,
    /// Unit upward surface normal, world frame.
    pub normal_ws: Vec3,
    pub surface: Surface,
}

/// Standard gravity (m/s²): what every ground pulls with unless it says otherwise.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Where [`Ground::sample`]'s default ray starts (world Y, m): "from above everything".
pub const SAMPLE_TOP: f64 = 1e6;

/// The world a car drives in: what a cast meets, and gravity.
///
/// [`Ground::cast`] is the one query the vehicle's step makes: each wheel casts a sphere of its
/// radius along its suspension axis, each chassis corner a ray from the chassis box's centre
/// through the corner. [`Ground::sample`] (the highest surface under a point) serves placing a
/// car from above, drawing and driver models.
pub trait Ground {
    /// The first surface `cast` meets within its `max` travel that faces it at least
    /// `cast.facing`, or `None`.
    fn cast(&self, cast: &Cast) -> Option<Hit>;

    /// The highest surface under world point `(x, z)` (m), or `None` where there is none.
    /// By default a ray cast straight down from [`SAMPLE_TOP`].
    fn sample(&self, x: f64, z: f64) -> Option<GroundSample> {
        let h = self.cast(&Cast::ray(
            Vec3::new(x, SAMPLE_TOP, z),
            -Vec3::Y,
            2.0 * SAMPLE_TOP,
        ))?;
        let normal_ws = if h.normal_ws.y < 0.0 {
            -h.normal_ws
        } else {
            h.normal_ws
        };
        Some(GroundSample {
            height: h.point_ws.y,
            normal_ws,
            surface: h.surface,
        })
    }

    /// Gravitational acceleration along world −Y (m/s², ≥ 0, finite).
    fn gravity(&self) -> f64 {
        STANDARD_GRAVITY
    }

    /// Whether any surface may pass through the world box `[lo, hi]` (m, `lo ≤ hi` on each
    /// axis). `false` promises that no cast inside the box meets anything, so a caller may skip
    /// them all (the chassis corners' casts of a car riding on its wheels); `true` promises
    /// nothing. By default `true`: a ground that does not know answers every cast.
    fn may_touch(&self, lo: Vec3, hi: Vec3) -> bool {
        let _ = (lo, hi);
        true
    }

    /// Whether any surface may pass through the part of the world box `[lo, hi]` (m) on the
    /// `up` side of the plane `up·p = level` (`up` a unit vector; `level` in m): the points `p`
    /// of the box with `up·p ≥ level`. `false` promises that no cast whose path lies in that
    /// region meets anything (a tilted car's corner rays, which never go below its floor);
    /// `true` promises nothing. By default [`Ground::may_touch`] of the whole box.
    fn may_touch_above(&self, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        let _ = (up, level);
        self.may_touch(lo, hi)
    }
}

impl<G: Ground + ?Sized> Ground for &G {
    fn cast(&self, cast: &Cast) -> Option<Hit> {
        (**self).cast(cast)
    }
    fn may_touch(&self, lo: Vec3, hi: Vec3) -> bool {
        (**self).may_touch(lo, hi)
    }
    fn may_touch_above(&self, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        (**self).may_touch_above(lo, hi, up, level)
    }
    fn sample(&self, x: f64, z: f64) -> Option<GroundSample> {
        (**self).sample(x, z)
    }
    fn gravity(&self) -> f64 {
        (**self).gravity()
    }
}

/// The highest surface at or below world point `(x, y, z)` (m): a ray cast straight down
/// from there (at most [`SAMPLE_TOP`] m). Under a bridge from below its deck, this is the road
/// under the bridge; from above the deck, the deck.
pub fn surface_below<G: Ground + ?Sized>(ground: &G, x: f64, y: f64, z: f64) -> Option<Hit> {
    ground.cast(&Cast::ray(Vec3::new(x, y, z), -Vec3::Y, SAMPLE_TOP))
}

/// A ground with its own gravity (the Moon's 1.62 m/s², a low-gravity game mode).
///
/// ```
/// use wallwheel::{Ground, Plane, World};
/// let moon = World { ground: Plane::flat(), gravity: 1.62 };
/// assert_eq!(moon.gravity(), 1.62);
/// assert_eq!(moon.sample(3.0, 4.0), Plane::flat().sample(3.0, 4.0));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct World<G> {
    pub ground: G,
    /// Gravitational acceleration along world −Y (m/s²), [0, 100].
    pub gravity: f64,
}

impl<G: Ground> Ground for World<G> {
    fn cast(&self, cast: &Cast) -> Option<Hit> {
        self.ground.cast(cast)
    }
    fn may_touch(&self, lo: Vec3, hi: Vec3) -> bool {
        self.ground.may_touch(lo, hi)
    }
    fn may_touch_above(&self, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        self.ground.may_touch_above(lo, hi, up, level)
    }
    fn sample(&self, x: f64, z: f64) -> Option<GroundSample> {
        self.ground.sample(x, z)
    }
    fn gravity(&self) -> f64 {
        self.gravity
    }
}

/// An infinite plane through the world origin tilted by `slope` about the Z axis so that
/// downhill points along world +X: height `y = −x·tan(slope)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Tilt (rad), in [0, π/2).
    pub slope: f64,
    /// Height of the plane at x = 0 (m).
    pub height: f64,
    pub surface: Surface,
    tan: f64,
    normal_ws: Vec3,
}

impl Plane {
    /// A plane tilted by `slope` rad (downhill along +X) with the given surface.
    pub fn new(slope: f64, surface: Surface) -> Self {
        Plane {
            slope,
            height: 0.0,
            surface,
            tan: libm::tan(slope),
            normal_ws: Vec3::new(libm::sin(slope), libm::cos(slope), 0.0),
        }
    }
    /// Flat asphalt at height 0.
    pub fn flat() -> Self {
        Plane::new(0.0, Surface::ASPHALT)
    }
}

impl Ground for Plane {
    /// Exact: whether the box has corners on both sides of the plane (or on it). The signed
    /// distance `(p − (0, height, 0))·n` is linear, so its extremes are at the corners that lie
    /// farthest along ±n.
    fn may_touch(&self, lo: Vec3, hi: Vec3) -> bool {
        let n = self.normal_ws;
        let pick = |a: f64, lo: f64, hi: f64| if a >= 0.0 { (lo, hi) } else { (hi, lo) };
        let (x0, x1) = pick(n.x, lo.x, hi.x);
        let (y0, y1) = pick(n.y, lo.y, hi.y);
        let low = x0 * n.x + (y0 - self.height) * n.y;
        let high = x1 * n.x + (y1 - self.height) * n.y;
        // `!(…)` keeps a NaN box touching: its casts decide.
        !(low > 0.0 || high < 0.0)
    }

    /// Exact: the sphere meets the plane where its centre is one radius from it, from the side
    /// the centre starts on.
    fn cast(&self, c: &Cast) -> Option<Hit> {
        let mut n = self.normal_ws;
        // Signed distance of the centre from the plane: (o − (0, height, 0))·n.
        let mut d0 = c.origin.x * n.x + (c.origin.y - self.height) * n.y;
        if d0 < 0.0 {
            n = -n;
            d0 = -d0;
        }
        let dn = c.dir.dot(n);
        if dn.is_nan() || dn >= 0.0 || -dn < c.facing {
            return None;
        }
        let t = (d0 - c.radius) / -dn;
        if t.is_nan() || t > c.max {
            return None;
        }
        let t = if t > 0.0 { t } else { 0.0 };
        let centre = c.origin + c.dir * t;
        let gap = d0 + dn * t;
        Some(Hit::fixed(t, centre - n * gap, n, self.surface))
    }

    fn sample(&self, x: f64, _z: f64) -> Option<GroundSample> {
        Some(GroundSample {
            height: self.height - x * self.tan,
            normal_ws: self.normal_ws,
            surface: self.surface,
        })
    }
}

/// A regular grid of heights, two triangles a cell, with a surface per cell.
///
/// Vertex `(i, j)` sits at world `(origin_x + i·cell, origin_z + j·cell)`; `heights[j·nx + i]`
/// is its Y (m). Cell `(i, j)` spans vertices `i..=i+1`, `j..=j+1`, split into two triangles
/// along its diagonal from vertex `(i, j)` to `(i + 1, j + 1)`; `surface_map[j·(nx−1) + i]`
/// indexes `surfaces`. Outside the grid there is no ground.
#[derive(Clone, Debug, PartialEq)]
pub struct Heightfield {
    pub nx: usize,
    pub nz: usize,
    /// Grid spacing (m), > 0.
    pub cell: f64,
    pub origin_x: f64,
    pub origin_z: f64,
    pub heights: Vec<f64>,
    pub surfaces: Vec<Surface>,
    pub surface_map: Vec<u8>,
}

/// Why a heightfield could not be built.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightfieldError(pub String);

impl core::fmt::Display for HeightfieldError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for HeightfieldError {}

impl Heightfield {
    /// The most vertices a heightfield may have: 2^24 = 16 777 216 (4096 × 4096), 128 MiB of
    /// heights.
    pub const MAX_VERTICES: usize = 1 << 24;
    /// The most vertices along one side: 4096.
    pub const MAX_SIDE: usize = 4096;

    /// The checks every constructor makes before allocating anything: at least 2 and at most
    /// [`Heightfield::MAX_SIDE`] vertices a side, at most [`Heightfield::MAX_VERTICES`] in all,
    /// a finite `cell` > 0 and a finite origin. Returns nx·nz.
    fn check_grid(
        nx: usize,
        nz: usize,
        cell: f64,
        origin: (f64, f64),
    ) -> Result<usize, HeightfieldError> {
        let n = nx.checked_mul(nz).filter(|n| *n <= Self::MAX_VERTICES);
        let n = match n {
            Some(n) if (2..=Self::MAX_SIDE).contains(&nx) && (2..=Self::MAX_SIDE).contains(&nz) => {
                n
            }
            _ => {
                return Err(HeightfieldError(format!(
                    "grid {nx} x {nz}: needs 2 to {} vertices a side and at most {} in all",
                    Self::MAX_SIDE,
                    Self::MAX_VERTICES
                )))
            }
        };
        if !(cell.is_finite() && cell > 0.0) {
            return Err(HeightfieldError(format!(
                "cell = {cell}: must be finite and > 0 (m)"
            )));
        }
        if !(origin.0.is_finite() && origin.1.is_finite()) {
            return Err(HeightfieldError(format!(
                "origin = ({}, {}): must be finite (m)",
                origin.0, origin.1
            )));
        }
        Ok(n)
    }

    /// A grid of `nx × nz` vertices spaced `cell` m from `(origin_x, origin_z)`, with heights
    /// from `height(x, z)` and surfaces from `surface(x, z)` at each cell's centre. The sizes
    /// are checked (see [`Heightfield::MAX_VERTICES`]) before anything is allocated.
    pub fn from_fn(
        nx: usize,
        nz: usize,
        cell: f64,
        origin: (f64, f64),
        height: impl Fn(f64, f64) -> f64,
        surface: impl Fn(f64, f64) -> Surface,
    ) -> Result<Self, HeightfieldError> {
        let n = Self::check_grid(nx, nz, cell, origin)?;
        let mut heights = Vec::with_capacity(n);
        for j in 0..nz {
            for i in 0..nx {
                let h = height(origin.0 + i as f64 * cell, origin.1 + j as f64 * cell);
                if !h.is_finite() {
                    return Err(HeightfieldError(format!(
                        "height at vertex ({i}, {j}) is {h}: must be finite"
                    )));
                }
                heights.push(h);
            }
        }
        let mut surfaces: Vec<Surface> = Vec::new();
        let mut surface_map = Vec::with_capacity((nx - 1) * (nz - 1));
        for j in 0..nz - 1 {
            for i in 0..nx - 1 {
                let s = surface(
                    origin.0 + (i as f64 + 0.5) * cell,
                    origin.1 + (j as f64 + 0.5) * cell,
                );
                let k = match surfaces.iter().position(|t| *t == s) {
                    Some(k) => k,
                    None => {
                        if surfaces.len() == 256 {
                            return Err(HeightfieldError("more than 256 surfaces".into()));
                        }
                        surfaces.push(s);
                        surfaces.len() - 1
                    }
                };
                surface_map.push(k as u8);
            }
        }
        Ok(Heightfield {
            nx,
            nz,
            cell,
            origin_x: origin.0,
            origin_z: origin.1,
            heights,
            surfaces,
            surface_map,
        })
    }

    /// A grid of `nx × nz` vertices with the given heights (row by row along x:
    /// `heights[j·nx + i]` is vertex `(i, j)`) and one surface. Each vertex takes its height
    /// by index, never by position, so a far-away origin or a tiny cell cannot pick the wrong
    /// one.
    pub fn from_heights(
        nx: usize,
        nz: usize,
        cell: f64,
        origin: (f64, f64),
        heights: Vec<f64>,
        surface: Surface,
    ) -> Result<Self, HeightfieldError> {
        let n = Self::check_grid(nx, nz, cell, origin)?;
        if heights.len() != n {
            return Err(HeightfieldError(format!(
                "{} heights for a {nx} x {nz} grid: needs nx * nz = {n}",
                heights.len()
            )));
        }
        if let Some(k) = heights.iter().position(|h| !h.is_finite()) {
            return Err(HeightfieldError(format!(
                "height at vertex ({}, {}) is {}: must be finite",
                k % nx,
                k / nx,
                heights[k]
            )));
        }
        Ok(Heightfield {
            nx,
            nz,
            cell,
            origin_x: origin.0,
            origin_z: origin.1,
            heights,
            surfaces: vec![surface],
            surface_map: vec![0; (nx - 1) * (nz - 1)],
        })
    }

    /// Whether this heightfield (its fields are public, so it may have been built by hand) is
    /// consistent: the sizes of [`Heightfield::from_fn`], `nx·nz` heights, all finite,
    /// `(nx−1)·(nz−1)` surface indices, each naming one of `surfaces`. An inconsistent one is
    /// never a panic: [`Ground::sample`] finds no ground where its data is missing.
    pub fn validate(&self) -> Result<(), HeightfieldError> {
        let n = Self::check_grid(self.nx, self.nz, self.cell, (self.origin_x, self.origin_z))?;
        let cells = (self.nx - 1) * (self.nz - 1);
        if self.heights.len() != n || self.surface_map.len() != cells {
            return Err(HeightfieldError(format!(
                "{} heights and {} surface indices for a {} x {} grid: needs {n} and {cells}",
                self.heights.len(),
                self.surface_map.len(),
                self.nx,
                self.nz
            )));
        }
        if let Some(k) = self.heights.iter().position(|h| !h.is_finite()) {
            return Err(HeightfieldError(format!(
                "height at vertex ({}, {}) is {}: must be finite",
                k % self.nx,
                k / self.nx,
                self.heights[k]
            )));
        }
        if let Some(k) = self
            .surface_map
            .iter()
            .position(|s| *s as usize >= self.surfaces.len())
        {
            return Err(HeightfieldError(format!(
                "surface index {} of cell {k}: there are {} surfaces",
                self.surface_map[k],
                self.surfaces.len()
            )));
        }
        Ok(())
    }

    /// World-space extent: (min x, min z, max x, max z) (m). A hand-built heightfield with
    /// fewer than 2 vertices a side has an empty extent at its origin.
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        (
            self.origin_x,
            self.origin_z,
            self.origin_x + self.nx.saturating_sub(1) as f64 * self.cell,
            self.origin_z + self.nz.saturating_sub(1) as f64 * self.cell,
        )
    }

    /// Height of vertex `(i, j)` (m); `None` outside the grid or where a hand-built
    /// heightfield has no height stored.
    pub fn height_at_vertex(&self, i: usize, j: usize) -> Option<f64> {
        if i >= self.nx || j >= self.nz {
            return None;
        }
        self.heights
            .get(j.checked_mul(self.nx)?.checked_add(i)?)
            .copied()
    }

    /// A square slope of side `size` m centred on the origin, tilted `slope` rad downhill along
    /// +X, sampled every `cell` m.
    pub fn slope(
        size: f64,
        cell: f64,
        slope: f64,
        surface: Surface,
    ) -> Result<Self, HeightfieldError> {
        let n = grid_count(size, cell)?;
        let t = libm::tan(slope);
        Heightfield::from_fn(
            n,
            n,
            cell,
            (-0.5 * size, -0.5 * size),
            |x, _| -x * t,
            |_, _| surface,
        )
    }

    /// A circular road of centre-line radius `radius` m around the origin, `width` m wide, banked
    /// `bank` rad (its outer edge higher), on ground sloping `slope` rad downhill along +X.
    /// Asphalt on the road, grass off it; the grass continues the road's edge heights.
    pub fn banked_curve(
        radius: f64,
        width: f64,
        bank: f64,
        slope: f64,
        cell: f64,
    ) -> Result<Self, HeightfieldError> {
        let size = 2.0 * (radius + width + 10.0);
        let n = grid_count(size, cell)?;
        let (tb, ts) = (libm::tan(bank), libm::tan(slope));
        let half = 0.5 * width;
        let across = move |x: f64, z: f64| f64::sqrt(x * x + z * z) - radius;
        Heightfield::from_fn(
            n,
            n,
            cell,
            (-0.5 * size, -0.5 * size),
            move |x, z| crate::math::clamp(across(x, z), -half, half) * tb - x * ts,
            move |x, z| {
                if libm::fabs(across(x, z)) <= half {
                    Surface::ASPHALT
                } else {
                    SurfaceKind::Grass.surface()
                }
            },
        )
    }

    /// A straight road along +Z from z = −10 m to `length` m, `width` m wide between 10 m of
    /// grass on either side, with smooth bumps
    /// of height `bump_height` m and length `bump_length` m along the road every `spacing` m,
    /// alternating between the left and right wheel tracks (1.5 m wide each, centred at
    /// x = ±0.7 m) so that the wheels touch down independently. Pure function of its arguments.
    pub fn bumpy_road(
        length: f64,
        width: f64,
        bump_height: f64,
        bump_length: f64,
        spacing: f64,
        cell: f64,
    ) -> Result<Self, HeightfieldError> {
        if !(spacing > 0.0 && bump_length > 0.0) {
            return Err(HeightfieldError(format!(
                "spacing = {spacing}, bump_length = {bump_length}: both must be > 0 (m)"
            )));
        }
        let total = width + 20.0;
        let nx = grid_count(total, cell)?;
        let nz = grid_count(length + 10.0, cell)?;
        let height = move |x: f64, z: f64| {
            if z < 5.0 {
                return 0.0;
            }
            let k = libm::floor((z - 5.0) / spacing);
            let local = z - 5.0 - k * spacing;
            if local > bump_length {
                return 0.0;
            }
            // Even bumps under the left track (+X), odd ones under the right; every third spans both.
            let side = if (k as i64) % 3 == 2 {
                0.0
            } else if (k as i64) % 2 == 0 {
                0.7
            } else {
                -0.7
            };
            let lateral = if side == 0.0 {
                1.0
            } else {
                let d = libm::fabs(x - side) / 0.75;
                if d >= 1.0 {
                    0.0
                } else {
                    0.5 * (1.0 + libm::cos(core::f64::consts::PI * d))
                }
            };
            let along = 0.5 * (1.0 - libm::cos(2.0 * core::f64::consts::PI * local / bump_length));
            bump_height * along * lateral
        };
        Heightfield::from_fn(nx, nz, cell, (-0.5 * total, -10.0), height, move |x, _| {
            if libm::fabs(x) <= 0.5 * width {
                Surface::ASPHALT
            } else {
                SurfaceKind::Grass.surface()
            }
        })
    }

    /// Flat ground with a curb: a raised strip `height` m high and `depth` m deep (along Z)
    /// starting at `z0` m, across a `width` × `length` m area starting at z = −10 m.
    pub fn curb(
        width: f64,
        length: f64,
        z0: f64,
        depth: f64,
        height: f64,
        cell: f64,
    ) -> Result<Self, HeightfieldError> {
        let nx = grid_count(width, cell)?;
        let nz = grid_count(length, cell)?;
        Heightfield::from_fn(
            nx,
            nz,
            cell,
            (-0.5 * width, -10.0),
            move |_, z| {
                if z >= z0 && z <= z0 + depth {
                    height
                } else {
                    0.0
                }
            },
            |_, _| Surface::ASPHALT,
        )
    }
}

/// Vertices along a side of `size` m at `cell` m: ⌈size / cell⌉ + 1, at most
/// [`Heightfield::MAX_SIDE`].
fn grid_count(size: f64, cell: f64) -> Result<usize, HeightfieldError> {
    if !(size.is_finite() && size > 0.0 && cell.is_finite() && cell > 0.0) {
        return Err(HeightfieldError(format!(
            "size = {size}, cell = {cell}: both must be finite and > 0 (m)"
        )));
    }
    let n = libm::ceil(size / cell) + 1.0;
    if n > Heightfield::MAX_SIDE as f64 {
        return Err(HeightfieldError(format!(
            "size / cell = {}: at most {} cells a side",
            size / cell,
            Heightfield::MAX_SIDE - 1
        )));
    }
    Ok((n as usize).max(2))
}

impl Heightfield {
    /// Whether the vectors hold what `nx`, `nz` promise; a hand-built inconsistent heightfield
    /// has no ground rather than panicking.
    fn consistent(&self) -> bool {
        self.nx >= 2
            && self.nz >= 2
            && self
                .nx
                .checked_mul(self.nz)
                .is_some_and(|n| self.heights.len() >= n)
            && (self.nx - 1)
                .checked_mul(self.nz - 1)
                .is_some_and(|n| self.surface_map.len() >= n)
    }

    /// World position of vertex `(i, j)` (m); `i < nx`, `j < nz`.
    #[inline]
    fn vertex(&self, i: usize, j: usize) -> Vec3 {
        Vec3::new(
            self.origin_x + i as f64 * self.cell,
            self.heights[j * self.nx + i],
            self.origin_z + j as f64 * self.cell,
        )
    }

    /// The surface of cell `(i, j)`.
    #[inline]
    fn cell_surface(&self, i: usize, j: usize) -> Option<Surface> {
        let k = *self.surface_map.get(j * (self.nx - 1) + i)?;
        self.surfaces.get(k as usize).copied()
    }

    /// The two triangles of cell `(i, j)`: (v00, v10, v11) where tx ≥ tz and (v00, v11, v01)
    /// where tx ≤ tz, the diagonal from vertex (i, j) to (i + 1, j + 1).
    #[inline]
    fn cell_corners(&self, i: usize, j: usize) -> [Vec3; 4] {
        [
            self.vertex(i, j),
            self.vertex(i + 1, j),
            self.vertex(i, j + 1),
            self.vertex(i + 1, j + 1),
        ]
    }

    /// The cast against cell `(i, j)`'s two triangles, improving `best`. `swept` is the cast's
    /// swept box in (x, z) (m: x0, x1, z0, z1): a triangle whose half of the cell lies outside
    /// it cannot be met and is not tested (an infinite box tests both).
    #[inline]
    fn cast_cell(
        &self,
        c: &Cast,
        i: usize,
        j: usize,
        swept: (f64, f64, f64, f64),
        best: &mut Nearest,
    ) {
        let [v00, v10, v01, v11] = self.cell_corners(i, j);
        let key = j * (self.nx - 1) + i;
        // The box in the cell's own coordinates (tx, tz ∈ [0, 1]). Triangle (v00, v10, v11) is
        // the half tx ≥ tz: the box reaches it where its largest tx is at least its smallest tz
        // (within the cell); the other half likewise. The slack keeps a contact exactly on the
        // diagonal from slipping through rounding.
        const SLACK: f64 = 1e-9;
        let (x0, x1, z0, z1) = swept;
        let local = |p: f64, origin: f64| (p - origin) / self.cell;
        let (tx0, tx1) = (local(x0, v00.x).max(0.0), local(x1, v00.x).min(1.0));
        let (tz0, tz1) = (local(z0, v00.z).max(0.0), local(z1, v00.z).min(1.0));
        let mut test = |a: Vec3, b: Vec3, d: Vec3| {
            let limit = best.hit.map_or(f64::INFINITY, |(h, _)| h.t);
            if let Some(h) = cast::triangle(c, a, b, d, limit) {
                if best.hit.is_none_or(|(b, _)| h.t < b.t) {
                    best.improve(c, h, key);
                }
            }
        };
        // The two triangles in turn (spelled out: a loop over an array of them copied it).
        if tx1 - tz0 >= -SLACK {
            test(v00, v10, v11);
        }
        if tz1 - tx0 >= -SLACK {
            test(v00, v11, v01);
        }
    }

    /// The heights of cell `(i, j)`'s corners (m): (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1).
    #[inline]
    fn cell_heights(&self, i: usize, j: usize) -> [f64; 4] {
        let k = j * self.nx + i;
        [
            self.heights[k],
            self.heights[k + 1],
            self.heights[k + self.nx],
            self.heights[k + self.nx + 1],
        ]
    }

    /// Whether cell `(i, j)`'s height range (its lowest and highest vertex, [`Self::cell_range`])
    /// overlaps `[y_lo, y_hi]`: some vertex is at least `y_lo` and some vertex at most `y_hi`.
    /// The same answer as comparing the range (a NaN vertex counts in neither; `f64::min`/`max`
    /// skip it), without building it.
    #[inline]
    fn cell_overlaps(&self, i: usize, j: usize, y_lo: f64, y_hi: f64) -> bool {
        let h = self.cell_heights(i, j);
        (h[0] >= y_lo || h[1] >= y_lo || h[2] >= y_lo || h[3] >= y_lo)
            && (h[0] <= y_hi || h[1] <= y_hi || h[2] <= y_hi || h[3] <= y_hi)
    }

    /// Whether all of cell `(i, j)` lies under the sphere of a downward cast (`dir.y < 0`) as
    /// it sweeps to `best`'s hit, by more than [`CELL_SLACK`]: then nothing in the cell is met
    /// before that hit, and the exact test (rounding included) would find nothing nearer. Until
    /// then the centre stays within `best.drift` (m) across of its place at the hit,
    /// `best.centre`, and no lower; a sphere of radius r + [`CELL_SLACK`] there reaches down to
    /// `centre.y − √((r + CELL_SLACK)² − ρ²)` at ρ across from its centre, so the cell lies under
    /// every sphere of the sweep where its highest vertex is below that with ρ the cell's
    /// distance across from the centre's path.
    #[inline]
    fn under_sweep(&self, c: &Cast, i: usize, j: usize, best: &Nearest) -> bool {
        if best.hit.is_none() || c.dir.y >= 0.0 || c.dir.y.is_nan() {
            return false;
        }
        let x0 = self.origin_x + i as f64 * self.cell;
        let z0 = self.origin_z + j as f64 * self.cell;
        let (px, pz) = (best.centre.x, best.centre.z);
        let dx = (x0 - px).max(px - (x0 + self.cell)).max(0.0);
        let dz = (z0 - pz).max(pz - (z0 + self.cell)).max(0.0);
        let across = (f64::sqrt(dx * dx + dz * dz) - best.drift).max(0.0);
        let reach = c.radius + CELL_SLACK;
        let bottom = best.centre.y - f64::sqrt((reach * reach - across * across).max(0.0));
        let h = self.cell_heights(i, j);
        h[0].max(h[1]).max(h[2].max(h[3])) < bottom - CELL_SLACK
    }

    /// Lowest and highest vertex of cell `(i, j)` (m).
    #[inline]
    fn cell_range(&self, i: usize, j: usize) -> (f64, f64) {
        let h = self.cell_heights(i, j);
        (
            h[0].min(h[1]).min(h[2].min(h[3])),
            h[0].max(h[1]).max(h[2].max(h[3])),
        )
    }

    /// The lowest and highest height (m) of a ray's points over cell `(i, j)`'s square (grown
    /// by [`CELL_SLACK`] on every side, so that rounding never loses a hit on its edge), within
    /// the ray's length; an empty range (lowest > highest) where the ray does not pass over it.
    fn ray_over_cell(&self, c: &Cast, i: usize, j: usize) -> (f64, f64) {
        let x0 = self.origin_x + i as f64 * self.cell - CELL_SLACK;
        let z0 = self.origin_z + j as f64 * self.cell - CELL_SLACK;
        let side = self.cell + 2.0 * CELL_SLACK;
        let (mut t0, mut t1) = (0.0f64, c.max);
        for (p, v, lo) in [(c.origin.x, c.dir.x, x0), (c.origin.z, c.dir.z, z0)] {
            if v == 0.0 {
                if !(p >= lo && p <= lo + side) {
                    return (f64::INFINITY, f64::NEG_INFINITY);
                }
            } else {
                let (a, b) = ((lo - p) / v, (lo + side - p) / v);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        if t0 > t1 {
            return (f64::INFINITY, f64::NEG_INFINITY);
        }
        let (ya, yb) = (c.origin.y + c.dir.y * t0, c.origin.y + c.dir.y * t1);
        (ya.min(yb) - CELL_SLACK, ya.max(yb) + CELL_SLACK)
    }

    /// [`Ground::may_touch`] with a further test per cell: whether a cell whose height range
    /// overlaps the box's, and that `keep(i, j)` keeps, lies under the box. Outside the grid
    /// there is no ground; a box over more than [`TOUCH_CELLS`] cells is taken to touch.
    fn cells_may_touch(&self, lo: Vec3, hi: Vec3, keep: impl Fn(usize, usize) -> bool) -> bool {
        if !self.consistent() {
            return false;
        }
        let (mx, mz) = ((self.nx - 1) as f64, (self.nz - 1) as f64);
        let (fx0, fx1) = (
            (lo.x - self.origin_x) / self.cell,
            (hi.x - self.origin_x) / self.cell,
        );
        let (fz0, fz1) = (
            (lo.z - self.origin_z) / self.cell,
            (hi.z - self.origin_z) / self.cell,
        );
        if !(fx1 >= 0.0 && fx0 <= mx && fz1 >= 0.0 && fz0 <= mz) {
            // Off the grid, or NaN: a NaN box is left to its casts.
            return fx0.is_nan() || fx1.is_nan() || fz0.is_nan() || fz1.is_nan();
        }
        // `math::clamp` is `f64::clamp` without its check that 0 ≤ m (m ≥ 1 here).
        let cell = |f: f64, m: f64, top: usize| (crate::math::clamp(f, 0.0, m) as usize).min(top);
        let (i0, i1) = (cell(fx0, mx, self.nx - 2), cell(fx1, mx, self.nx - 2));
        let (j0, j1) = (cell(fz0, mz, self.nz - 2), cell(fz1, mz, self.nz - 2));
        if (i1 - i0 + 1) * (j1 - j0 + 1) > TOUCH_CELLS {
            return true;
        }
        for j in j0..=j1 {
            for i in i0..=i1 {
                if self.cell_overlaps(i, j, lo.y, hi.y) && keep(i, j) {
                    return true;
                }
            }
        }
        false
    }

    /// A ray through many cells: walk the cells its (x, z) path crosses, nearest first, and stop
    /// at the first cell it meets (Amanatides–Woo).
    fn cast_ray_walk(&self, c: &Cast) -> Option<(cast::TriHit, usize)> {
        let (o, d) = (c.origin, c.dir);
        let (x0, z0, x1, z1) = self.bounds();
        let (mut t0, mut t1) = (0.0f64, c.max);
        for (p, v, lo, hi) in [(o.x, d.x, x0, x1), (o.z, d.z, z0, z1)] {
            if v == 0.0 {
                if !(p >= lo && p <= hi) {
                    return None;
                }
            } else {
                let (ta, tb) = ((lo - p) / v, (hi - p) / v);
                let (ta, tb) = if ta < tb { (ta, tb) } else { (tb, ta) };
                t0 = t0.max(ta);
                t1 = t1.min(tb);
            }
        }
        if t0.is_nan() || t1.is_nan() || t0 > t1 {
            return None;
        }
        let (mx, mz) = (self.nx - 2, self.nz - 2);
        let start = o + d * t0;
        let fx = ((start.x - self.origin_x) / self.cell).max(0.0);
        let fz = ((start.z - self.origin_z) / self.cell).max(0.0);
        let (mut i, mut j) = ((fx as usize).min(mx), (fz as usize).min(mz));
        let next = |k: usize, v: f64, origin: f64, p: f64| -> (f64, f64) {
            if v > 0.0 {
                ((origin + (k + 1) as f64 * self.cell - p) / v, self.cell / v)
            } else if v < 0.0 {
                ((origin + k as f64 * self.cell - p) / v, -self.cell / v)
            } else {
                (f64::INFINITY, f64::INFINITY)
            }
        };
        let (mut tx, dtx) = next(i, d.x, self.origin_x, o.x);
        let (mut tz, dtz) = next(j, d.z, self.origin_z, o.z);
        let mut t = t0;
        loop {
            let exit = tx.min(tz).min(t1);
            let (ya, yb) = (o.y + d.y * t, o.y + d.y * exit);
            let (lo, hi) = self.cell_range(i, j);
            if !(ya.min(yb) > hi || ya.max(yb) < lo) {
                let mut best = Nearest::NONE;
                // The ray's stretch over this cell bounds which of its triangles it can meet.
                let (pa, pb) = (o + d * t, o + d * exit);
                let stretch = (
                    pa.x.min(pb.x),
                    pa.x.max(pb.x),
                    pa.z.min(pb.z),
                    pa.z.max(pb.z),
                );
                self.cast_cell(c, i, j, stretch, &mut best);
                if best.hit.is_some() {
                    return best.hit;
                }
            }
            if exit >= t1 {
                return None;
            }
            if tx <= tz {
                if d.x > 0.0 {
                    i += 1;
                    if i > mx {
                        return None;
                    }
                } else {
                    if i == 0 {
                        return None;
                    }
                    i -= 1;
                }
                t = tx;
                tx += dtx;
            } else {
                if d.z > 0.0 {
                    j += 1;
                    if j > mz {
                        return None;
                    }
                } else {
                    if j == 0 {
                        return None;
                    }
                    j -= 1;
                }
                t = tz;
                tz += dtz;
            }
        }
    }
}

/// How far (m) a ray's bounds over a cell reach past the cell, so that rounding never loses a
/// hit on its edge.
const CELL_SLACK: f64 = 1e-6;

/// A heightfield cast's nearest contact so far (its triangle's cell index `j·(nx−1) + i`), and
/// the band of heights `[lo, hi]` (m) the sphere sweeps before reaching it: every point of the
/// sphere at travel t ≤ the hit's lies within its radius of the centre's height there, between
/// the start's and the hit's, and the band reaches [`CELL_SLACK`] past that. A cell whose
/// corners all lie below `lo` or all above `hi` holds no point the sphere could touch before
/// the hit, nor one that the exact test (rounding included) would find first, and is not
/// tested. (−∞, ∞) until the first hit. A sphere cast's cells only (a ray's are bounded by its
/// own heights over each cell).
struct Nearest {
    hit: Option<(cast::TriHit, usize)>,
    lo: f64,
    hi: f64,
    /// The sphere's centre at the hit (m), and how far across (in x, z) it moves on the way
    /// there (m): [`Heightfield::under_sweep`]'s bound.
    centre: Vec3,
    drift: f64,
}

impl Nearest {
    const NONE: Nearest = Nearest {
        hit: None,
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        centre: Vec3::ZERO,
        drift: 0.0,
    };

    /// `h` (of the triangle in cell `key`) is the new nearest contact of `c`.
    #[inline]
    fn improve(&mut self, c: &Cast, h: cast::TriHit, key: usize) {
        self.centre = c.origin + c.dir * h.t;
        let y = self.centre.y;
        self.lo = c.origin.y.min(y) - c.radius - CELL_SLACK;
        self.hi = c.origin.y.max(y) + c.radius + CELL_SLACK;
        self.drift = f64::sqrt(c.dir.x * c.dir.x + c.dir.z * c.dir.z) * h.t;
        self.hit = Some((h, key));
    }
}

/// A ray whose (x, z) path crosses more than this many cells walks them instead of scanning
/// the rectangle around it.
const RECT_CELLS: usize = 16;

/// A box over more cells than this is taken to touch the heightfield without looking.
const TOUCH_CELLS: usize = 256;

impl Ground for Heightfield {
    /// From the cells under the box: it may touch where a cell's height range (its lowest and
    /// highest vertex) overlaps the box's. Outside the grid there is no ground; a box over more
    /// than [`TOUCH_CELLS`] cells is taken to touch.
    fn may_touch(&self, lo: Vec3, hi: Vec3) -> bool {
        self.cells_may_touch(lo, hi, |_, _| true)
    }

    /// From the cells under the box as [`Ground::may_touch`], and of those only the cells that
    /// rise above the plane within the box (exact, give or take [`CELL_SLACK`]).
    fn may_touch_above(&self, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        let level = level - CELL_SLACK;
        self.cells_may_touch(lo, hi, |i, j| {
            let (x0, z0) = (
                self.origin_x + i as f64 * self.cell,
                self.origin_z + j as f64 * self.cell,
            );
            let h = self.cell_heights(i, j);
            let [h00, h10, h01, h11] = h;
            // First the whole cell: its highest point along `up` is a vertex (each triangle is
            // flat). Below the plane by more than rounding could explain, no part of it rises
            // above, and the test below would say so too: the margin grows with the size of the
            // terms (a coordinate of 1e10 m rounds by 1e-6 m), and heights so large that their
            // differences overflow (or infinite) leave no cell rejected here. A NaN vertex drops
            // out of the max, as its triangles do from the test below.
            let (ux, uz) = (up.x * self.cell, up.z * self.cell);
            let top = (up.y * h00)
                .max(up.y * h10 + ux)
                .max(up.y * h01 + uz)
                .max(up.y * h11 + (ux + uz))
                + (up.x * x0 + up.z * z0);
            let size = libm::fabs(up.x * x0)
                + libm::fabs(up.z * z0)
                + libm::fabs(ux)
                + libm::fabs(uz)
                + h.map(libm::fabs).into_iter().fold(0.0, f64::max);
            if top < level - (CELL_SLACK + 1e-12 * size) {
                return false;
            }
            // The part of the cell under the box, a little larger (rounding), in cell units.
            let local = |p: f64, origin: f64| (p - origin) / self.cell;
            let grow = CELL_SLACK / self.cell;
            let (tx0, tx1) = (
                (local(lo.x, x0) - grow).max(0.0),
                (local(hi.x, x0) + grow).min(1.0),
            );
            let (tz0, tz1) = (
                (local(lo.z, z0) - grow).max(0.0),
                (local(hi.z, z0) + grow).min(1.0),
            );
            // The surface over that part is linear on either side of the diagonal tx = tz, so
            // its highest point along `up` is at a corner of the part or where the diagonal
            // crosses the part's edge.
            let above = |tx: f64, tz: f64| {
                let (sx, sz) = if tx >= tz {
                    (h10 - h00, h11 - h10)
                } else {
                    (h11 - h01, h01 - h00)
                };
                let (x, z) = (x0 + tx * self.cell, z0 + tz * self.cell);
                up.x * x + up.y * (h00 + sx * tx + sz * tz) + up.z * z >= level
            };
            let (d0, d1) = (tx0.max(tz0), tx1.min(tz1));
            above(tx0, tz0)
                || above(tx1, tz0)
                || above(tx0, tz1)
                || above(tx1, tz1)
                || (d0 <= d1 && (above(d0, d0) || above(d1, d1)))
        })
    }

    /// Exact against the two triangles of every cell the cast can reach: a ray walks the cells
    /// along its path, a sphere scans the cells under its swept box.
    fn cast(&self, c: &Cast) -> Option<Hit> {
        if !(self.consistent() && c.max >= 0.0 && c.radius >= 0.0 && c.origin.is_finite()) {
            return None;
        }
        let end = c.origin + c.dir * c.max;
        let r = c.radius;
        let (mx, mz) = ((self.nx - 1) as f64, (self.nz - 1) as f64);
        // `math::clamp` is `f64::clamp` without its check that 0 ≤ m (m ≥ 1 here).
        let cell_of =
            |p: f64, origin: f64, m: f64| crate::math::clamp((p - origin) / self.cell, 0.0, m);
        let (ax, bx) = (c.origin.x.min(end.x) - r, c.origin.x.max(end.x) + r);
        let (az, bz) = (c.origin.z.min(end.z) - r, c.origin.z.max(end.z) + r);
        let (fx0, fx1) = (
            (ax - self.origin_x) / self.cell,
            (bx - self.origin_x) / self.cell,
        );
        let (fz0, fz1) = (
            (az - self.origin_z) / self.cell,
            (bz - self.origin_z) / self.cell,
        );
        // `!(a <= b)` is also true for NaN: a NaN cast meets nothing.
        if !(fx1 >= 0.0 && fx0 <= mx && fz1 >= 0.0 && fz0 <= mz) {
            return None;
        }
        let i0 = (cell_of(ax, self.origin_x, mx) as usize).min(self.nx - 2);
        let i1 = (cell_of(bx, self.origin_x, mx) as usize).min(self.nx - 2);
        let j0 = (cell_of(az, self.origin_z, mz) as usize).min(self.nz - 2);
        let j1 = (cell_of(bz, self.origin_z, mz) as usize).min(self.nz - 2);
        let best = if r == 0.0 && (i1 - i0 + 1) * (j1 - j0 + 1) > RECT_CELLS {
            self.cast_ray_walk(c)
        } else {
            let (y_lo, y_hi) = (c.origin.y.min(end.y) - r, c.origin.y.max(end.y) + r);
            let mut best = Nearest::NONE;
            // The cell under the start first: its hit bounds the others' early.
            let first = (
                (cell_of(c.origin.x, self.origin_x, mx) as usize)
                    .max(i0)
                    .min(i1),
                (cell_of(c.origin.z, self.origin_z, mz) as usize)
                    .max(j0)
                    .min(j1),
            );
            let visit = |i: usize, j: usize, best: &mut Nearest| {
                // A ray's heights over this cell alone; a sphere's whole sweep, within the band
                // of heights it passes through before the best hit so far, and not under it.
                let reached = if r == 0.0 {
                    let (y_lo, y_hi) = self.ray_over_cell(c, i, j);
                    self.cell_overlaps(i, j, y_lo, y_hi)
                } else {
                    self.cell_overlaps(i, j, y_lo.max(best.lo), y_hi.min(best.hi))
                        && !self.under_sweep(c, i, j, best)
                };
                if reached {
                    self.cast_cell(c, i, j, (ax, bx, az, bz), best);
                }
            };
            visit(first.0, first.1, &mut best);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    if (i, j) != first {
                        visit(i, j, &mut best);
                    }
                }
            }
            best.hit
        };
        let (h, key) = best?;
        let (i, j) = (key % (self.nx - 1), key / (self.nx - 1));
        Some(Hit::fixed(h.t, h.point, h.normal, self.cell_surface(i, j)?))
    }

    /// Exact: the height of the cell's triangle under (x, z).
    fn sample(&self, x: f64, z: f64) -> Option<GroundSample> {
        if !self.consistent() {
            return None;
        }
        let fx = (x - self.origin_x) / self.cell;
        let fz = (z - self.origin_z) / self.cell;
        let (mx, mz) = ((self.nx - 1) as f64, (self.nz - 1) as f64);
        // `!(a >= b)` is also true for NaN: no ground at a NaN point.
        if !(fx >= 0.0 && fz >= 0.0 && fx <= mx && fz <= mz) {
            return None;
        }
        // fx, fz ≥ 0 here, where truncation is floor: no libm call in the hottest query.
        let i = (fx as usize).min(self.nx - 2);
        let j = (fz as usize).min(self.nz - 2);
        let (tx, tz) = (fx - i as f64, fz - j as f64);
        let k = j * self.nx + i;
        let (h00, h10, h01, h11) = (
            self.heights[k],
            self.heights[k + 1],
            self.heights[k + self.nx],
            self.heights[k + self.nx + 1],
        );
        // Two triangles a cell, split along the diagonal from (i, j) to (i + 1, j + 1).
        let (sx, sz) = if tx >= tz {
            (h10 - h00, h11 - h10)
        } else {
            (h11 - h01, h01 - h00)
        };
        let height = h00 + sx * tx + sz * tz;
        let normal_ws = Vec3::new(-sx / self.cell, 1.0, -sz / self.cell).normalize_or_zero();
        Some(GroundSample {
            height,
            normal_ws,
            surface: self.cell_surface(i, j)?,
        })
    }
}

/// Any of the built-in grounds, so callers can hold one without generics.
#[derive(Clone, Debug, PartialEq)]
pub enum Terrain {
    Plane(Plane),
    Heightfield(Heightfield),
    /// A triangle mesh (feature `mesh`).
    #[cfg(feature = "mesh")]
    Mesh(Mesh),
    /// Several grounds at once (a mesh over a heightfield): a cast meets the nearest of them,
    /// the earlier one on a tie; [`Ground::sample`] gives the highest.
    Compound(Vec<Terrain>),
}

impl Ground for Terrain {
    fn cast(&self, c: &Cast) -> Option<Hit> {
        match self {
            Terrain::Plane(p) => p.cast(c),
            Terrain::Heightfield(h) => h.cast(c),
            #[cfg(feature = "mesh")]
            Terrain::Mesh(m) => m.cast(c),
            Terrain::Compound(parts) => nearest(parts.iter().map(|p| p.cast(c))),
        }
    }

    fn may_touch(&self, lo: Vec3, hi: Vec3) -> bool {
        match self {
            Terrain::Plane(p) => p.may_touch(lo, hi),
            Terrain::Heightfield(h) => h.may_touch(lo, hi),
            #[cfg(feature = "mesh")]
            Terrain::Mesh(m) => m.may_touch(lo, hi),
            Terrain::Compound(parts) => parts.iter().any(|p| p.may_touch(lo, hi)),
        }
    }

    fn may_touch_above(&self, lo: Vec3, hi: Vec3, up: Vec3, level: f64) -> bool {
        match self {
            Terrain::Plane(p) => p.may_touch_above(lo, hi, up, level),
            Terrain::Heightfield(h) => h.may_touch_above(lo, hi, up, level),
            #[cfg(feature = "mesh")]
            Terrain::Mesh(m) => m.may_touch_above(lo, hi, up, level),
            Terrain::Compound(parts) => parts.iter().any(|p| p.may_touch_above(lo, hi, up, level)),
        }
    }

    fn sample(&self, x: f64, z: f64) -> Option<GroundSample> {
        match self {
            Terrain::Plane(p) => p.sample(x, z),
            Terrain::Heightfield(h) => h.sample(x, z),
            #[cfg(feature = "mesh")]
            Terrain::Mesh(m) => m.sample(x, z),
            Terrain::Compound(parts) => parts.iter().filter_map(|p| p.sample(x, z)).fold(
                None,
                |best: Option<GroundSample>, s| match best {
                    Some(b) if b.height >= s.height => Some(b),
                    _ => Some(s),
                },
            ),
        }
    }
}

/// The nearest of several hits; the first on a tie.
pub fn nearest(hits: impl Iterator<Item = Option<Hit>>) -> Option<Hit> {
    hits.flatten()
        .fold(None, |best: Option<Hit>, h| match best {
            Some(b) if b.distance <= h.distance => Some(b),
            _ => Some(h),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_slopes_downhill_along_plus_x() {
        let p = Plane::new(0.3, Surface::ASPHALT);
        let a = p.sample(0.0, 0.0).unwrap();
        let b = p.sample(1.0, 5.0).unwrap();
        assert!(b.height < a.height);
        assert!((a.height - b.height - libm::tan(0.3)).abs() < 1e-12);
        // The normal is perpendicular to the downhill direction (1, −tan θ, 0).
        let downhill = Vec3::new(1.0, -libm::tan(0.3), 0.0);
        assert!(a.normal_ws.dot(downhill).abs() < 1e-12);
    }

    #[test]
    fn heightfield_slope_matches_plane_and_ends_at_its_edge() {
        let h = Heightfield::slope(40.0, 1.0, 0.2, Surface::ASPHALT).unwrap();
        let p = Plane::new(0.2, Surface::ASPHALT);
        for (x, z) in [(0.3, -4.2), (-7.7, 12.1), (19.9, 0.0)] {
            let a = h.sample(x, z).unwrap();
            let b = p.sample(x, z).unwrap();
            assert!((a.height - b.height).abs() < 1e-9);
            assert!((a.normal_ws - b.normal_ws).length() < 1e-9);
        }
        assert!(h.sample(20.5, 0.0).is_none());
        assert!(h.sample(f64::NAN, 0.0).is_none());
        // A hand-built, inconsistent heightfield has no ground rather than panicking.
        let mut broken = h.clone();
        broken.heights.truncate(10);
        assert!(broken.sample(0.0, 0.0).is_none());
        broken.nx = 0;
        assert!(broken.sample(0.0, 0.0).is_none());
    }

    /// Each cell is two triangles split along the diagonal from vertex (i, j) to
    /// (i + 1, j + 1): exact at the vertices, linear within each triangle.
    #[test]
    fn heightfield_is_two_triangles_a_cell() {
        let h = Heightfield::from_fn(3, 3, 2.0, (0.0, 0.0), |x, z| x * z, |_, _| Surface::ASPHALT)
            .unwrap();
        // Cell (0, 1) spans x 0..2, z 2..4 with corner heights 0, 4, 0, 8. At (1.5, 3.0)
        // (tx 0.75 ≥ tz 0.5) the lower triangle (0,2)-(2,2)-(2,4): 0 + 4·0.75 + 4·0.5.
        let s = h.sample(1.5, 3.0).unwrap();
        assert!((s.height - 5.0).abs() < 1e-12);
        assert!((h.sample(2.0, 4.0).unwrap().height - 8.0).abs() < 1e-12);
        // Above the diagonal (tx < tz) the other triangle (0,2)-(2,4)-(0,4): 0 + 8·0.25 + 0.
        assert!((h.sample(0.5, 3.5).unwrap().height - 2.0).abs() < 1e-12);
    }

    /// A tiny deterministic generator so the tests need no dependency.
    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*s >> 11) as f64) / ((1u64 << 53) as f64)
    }

    /// The rough test heightfield of the `may_touch` tests: 20 × 16 cells of 0.5 m from
    /// (−3, −2), hills of ±0.3 m on a 5 % slope, asphalt.
    fn rough() -> Heightfield {
        Heightfield::from_fn(
            21,
            17,
            0.5,
            (-3.0, -2.0),
            |x, z| 0.3 * libm::sin(1.7 * x) * libm::cos(2.3 * z) + 0.05 * x,
            |_, _| Surface::ASPHALT,
        )
        .unwrap()
    }

    /// A random start over the rough test heightfield's area (x in [−3, 7], z in [−2, 6], y
    /// within `height` of 0) and a random unit direction.
    fn random_ray(seed: &mut u64, height: f64) -> (Vec3, Vec3) {
        let o = Vec3::new(
            -3.0 + 10.0 * lcg(seed),
            height * (2.0 * lcg(seed) - 1.0),
            -2.0 + 8.0 * lcg(seed),
        );
        let d = Vec3::new(lcg(seed) - 0.5, lcg(seed) - 0.5, lcg(seed) - 0.5).normalize_or_zero();
        (o, d)
    }

    /// `may_touch` may skip casts only where none could hit: for random short rays and spheres
    /// over a plane, a tilted plane and a rough heightfield, every cast that hits lies in a box
    /// that `may_touch` says may be touched (the box around the cast's sweep). A box well clear
    /// of the ground is not touched, and one through it is; the plane's answer is exact.
    #[test]
    fn may_touch_never_hides_a_hit() {
        let rough = rough();
        let grounds = [
            Terrain::Plane(Plane::flat()),
            Terrain::Plane(Plane::new(0.3, Surface::ASPHALT)),
            Terrain::Heightfield(rough),
        ];
        let mut seed = 11;
        let (mut hits, mut skipped) = (0, 0);
        for g in &grounds {
            for _ in 0..2000 {
                let (o, d) = random_ray(&mut seed, 1.0);
                let r = if lcg(&mut seed) < 0.5 { 0.0 } else { 0.3 };
                let c = Cast::sphere(o, d, 1.5 * lcg(&mut seed), r);
                let end = o + d * c.max;
                let grow = Vec3::new(r, r, r);
                let (lo, hi) = (o.min(end) - grow, o.max(end) + grow);
                let touch = g.may_touch(lo, hi);
                if g.cast(&c).is_some() {
                    hits += 1;
                    assert!(touch, "a hit in a box said untouched: {o:?} {d:?} r {r}");
                } else if !touch {
                    skipped += 1;
                }
            }
        }
        assert!(
            hits > 500 && skipped > 500,
            "{hits} hits, {skipped} skipped"
        );
        let flat = Plane::flat();
        assert!(!flat.may_touch(Vec3::new(-1.0, 0.01, -1.0), Vec3::new(1.0, 2.0, 1.0)));
        assert!(flat.may_touch(Vec3::new(-1.0, -0.01, -1.0), Vec3::new(1.0, 2.0, 1.0)));
        assert!(!flat.may_touch(Vec3::new(-1.0, -2.0, -1.0), Vec3::new(1.0, -0.01, 1.0)));
        let hills = &grounds[2];
        assert!(!hills.may_touch(Vec3::new(0.0, 1.0, 0.0), Vec3::new(1.0, 2.0, 1.0)));
        assert!(hills.may_touch(Vec3::new(0.0, -1.0, 0.0), Vec3::new(1.0, 2.0, 1.0)));
        // Off the grid there is no ground.
        assert!(!hills.may_touch(Vec3::new(50.0, -1.0, 0.0), Vec3::new(51.0, 1.0, 1.0)));
    }

    /// The whole-cell pre-test of `may_touch_above` leaves the answer to the exact test where
    /// rounding or overflow could mislead it: a cell 1e10 m out whose highest corner lies a
    /// rounding error above the plane, and heights near `f64::MAX` whose differences overflow
    /// in the exact test (which then takes the cell as rising above). Both cases came from a
    /// review; with a fixed margin of 1e-6 m the pre-test rejected them.
    #[test]
    fn may_touch_above_pretest_defers_to_the_exact_test() {
        let one_cell = |origin: (f64, f64), cell: f64, heights: [f64; 4]| Heightfield {
            nx: 2,
            nz: 2,
            cell,
            origin_x: origin.0,
            origin_z: origin.1,
            heights: heights.to_vec(),
            surfaces: vec![Surface::ASPHALT],
            surface_map: vec![0],
        };
        let far = one_cell(
            (1795280681.936327, 8591616167.81147),
            0.1,
            [
                -32.90963836996572,
                -22.584357443761604,
                -17.700612565633648,
                -40.82752514304969,
            ],
        );
        let up = Vec3::new(0.4145475111604357, 0.4295107199415791, 0.80229103350714);
        let (lo, hi) = (
            Vec3::new(far.origin_x - 1.0, -100.0, far.origin_z - 1.0),
            Vec3::new(far.origin_x + 1.0, 100.0, far.origin_z + 1.0),
        );
        assert!(far.may_touch_above(lo, hi, up, 7637205745.77886));
        let huge = one_cell((0.0, 0.0), 1.0, [-1.7e308, 1.7e308, 0.0, 1.7e308]);
        let up = Vec3::new(1.0, 1e-300, 0.0);
        let (lo, hi) = (
            Vec3::new(-1.0, -f64::MAX, -1.0),
            Vec3::new(2.0, f64::MAX, 2.0),
        );
        assert!(huge.may_touch_above(lo, hi, up, 2e8));
    }

    /// `may_touch_above` may skip casts only where none could hit: random rays, each with a
    /// random tilted `up` and the lowest level its path reaches along it, over the rough
    /// heightfield, a plane and the heightfield's triangles as a mesh; every ray that hits was
    /// said to maybe touch. Rays that clear a
    /// tilted ground (the corner rays of a car on a slope) are skipped where the box test alone
    /// could not skip them.
    #[test]
    fn may_touch_above_never_hides_a_hit() {
        let rough = rough();
        #[allow(unused_mut)]
        let mut grounds = vec![
            Terrain::Heightfield(rough.clone()),
            Terrain::Plane(Plane::new(0.3, Surface::ASPHALT)),
        ];
        #[cfg(feature = "mesh")]
        grounds.push(Terrain::Mesh(Mesh::from_heightfield(&rough).unwrap()));
        let mut seed = 7;
        let (mut hits, mut skipped, mut only_above) = (0, 0, 0);
        for g in &grounds {
            for _ in 0..4000 {
                let (o, d) = random_ray(&mut seed, 0.6);
                let up = Vec3::new(
                    0.6 * (lcg(&mut seed) - 0.5),
                    1.0,
                    0.6 * (lcg(&mut seed) - 0.5),
                )
                .normalize_or_zero();
                let c = Cast::ray(o, d, 2.5 * lcg(&mut seed));
                let end = o + d * c.max;
                let (lo, hi) = (o.min(end), o.max(end));
                let level = up.dot(o).min(up.dot(end));
                let above = g.may_touch_above(lo, hi, up, level);
                if g.cast(&c).is_some() {
                    hits += 1;
                    assert!(above, "a hit said untouched: {o:?} {d:?} up {up:?}");
                } else if !above {
                    skipped += 1;
                    only_above += g.may_touch(lo, hi) as usize;
                }
            }
        }
        assert!(
            hits > 500 && skipped > 500 && only_above > 100,
            "{hits} hits, {skipped} skipped, {only_above} of them only by the level"
        );
    }

    /// A ray cast straight down meets what `sample` says is there, on a rough heightfield: the
    /// same triangles, so the same height (to rounding) and normal. Long slanted rays (the walk
    /// along the cells) agree with a brute-force test of every triangle.
    #[test]
    fn heightfield_cast_agrees_with_sample_and_with_every_triangle() {
        let h = Heightfield::from_fn(
            21,
            17,
            0.5,
            (-3.0, -2.0),
            |x, z| 0.3 * libm::sin(1.7 * x) * libm::cos(2.3 * z) + 0.05 * x,
            |x, _| {
                if x < 0.0 {
                    Surface::ASPHALT
                } else {
                    SurfaceKind::Grass.surface()
                }
            },
        )
        .unwrap();
        let mut seed = 7;
        for _ in 0..500 {
            let (x, z) = (-3.0 + 10.0 * lcg(&mut seed), -2.0 + 8.0 * lcg(&mut seed));
            let s = h.sample(x, z).unwrap();
            let hit = h
                .cast(&Cast::ray(Vec3::new(x, 5.0, z), -Vec3::Y, 10.0))
                .unwrap();
            assert!((hit.point_ws.y - s.height).abs() < 1e-12, "{x} {z}");
            assert!((hit.normal_ws - s.normal_ws).length() < 1e-9);
            assert_eq!(hit.surface, s.surface);
            assert!((hit.distance - (5.0 - s.height)).abs() < 1e-12);
        }
        for _ in 0..300 {
            let o = Vec3::new(
                -4.0 + 12.0 * lcg(&mut seed),
                0.5 + 2.0 * lcg(&mut seed),
                -3.0 + 10.0 * lcg(&mut seed),
            );
            let d = Vec3::new(
                lcg(&mut seed) - 0.5,
                -0.6 * lcg(&mut seed),
                lcg(&mut seed) - 0.5,
            )
            .normalize_or_zero();
            let r = if lcg(&mut seed) < 0.5 { 0.0 } else { 0.3 };
            let c = Cast::sphere(o, d, 8.0, r);
            let mut brute: Option<f64> = None;
            for j in 0..h.nz - 1 {
                for i in 0..h.nx - 1 {
                    let [a, b, e, f] = h.cell_corners(i, j);
                    for (p, q, w) in [(a, b, f), (a, f, e)] {
                        if let Some(t) = cast::triangle(&c, p, q, w, f64::INFINITY) {
                            brute = Some(brute.map_or(t.t, |b: f64| b.min(t.t)));
                        }
                    }
                }
            }
            let got = h.cast(&c).map(|h| h.distance);
            match (got, brute) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-12, "{a} vs {b}"),
                (None, None) => {}
                other => panic!("{other:?} for {c:?}"),
            }
        }
    }

    /// A heightfield's sphere cast as it was before the band of heights and the sweep's
    /// underside culled cells (and before the triangle test skipped edges out of reach), for
    /// spheres (radius > 0): every cell under the swept box whose height range meets the
    /// sweep's, the cell under the start first, each cell's triangles that the box reaches, the
    /// first of equally near hits kept. The reference of the bit-identity test below.
    fn sphere_cast_before(h: &Heightfield, c: &Cast) -> Option<Hit> {
        assert!(c.radius > 0.0);
        let end = c.origin + c.dir * c.max;
        let r = c.radius;
        let (mx, mz) = ((h.nx - 1) as f64, (h.nz - 1) as f64);
        let cell_of =
            |p: f64, origin: f64, m: f64| crate::math::clamp((p - origin) / h.cell, 0.0, m);
        let (ax, bx) = (c.origin.x.min(end.x) - r, c.origin.x.max(end.x) + r);
        let (az, bz) = (c.origin.z.min(end.z) - r, c.origin.z.max(end.z) + r);
        let (fx0, fx1) = ((ax - h.origin_x) / h.cell, (bx - h.origin_x) / h.cell);
        let (fz0, fz1) = ((az - h.origin_z) / h.cell, (bz - h.origin_z) / h.cell);
        if !(fx1 >= 0.0 && fx0 <= mx && fz1 >= 0.0 && fz0 <= mz) {
            return None;
        }
        let i0 = (cell_of(ax, h.origin_x, mx) as usize).min(h.nx - 2);
        let i1 = (cell_of(bx, h.origin_x, mx) as usize).min(h.nx - 2);
        let j0 = (cell_of(az, h.origin_z, mz) as usize).min(h.nz - 2);
        let j1 = (cell_of(bz, h.origin_z, mz) as usize).min(h.nz - 2);
        let (y_lo, y_hi) = (c.origin.y.min(end.y) - r, c.origin.y.max(end.y) + r);
        let mut best: Option<(cast::TriHit, usize)> = None;
        let first = (
            (cell_of(c.origin.x, h.origin_x, mx) as usize)
                .max(i0)
                .min(i1),
            (cell_of(c.origin.z, h.origin_z, mz) as usize)
                .max(j0)
                .min(j1),
        );
        let mut visit = |i: usize, j: usize| {
            if !h.cell_overlaps(i, j, y_lo, y_hi) {
                return;
            }
            let [v00, v10, v01, v11] = h.cell_corners(i, j);
            let key = j * (h.nx - 1) + i;
            let local = |p: f64, origin: f64| (p - origin) / h.cell;
            let (tx0, tx1) = (local(ax, v00.x).max(0.0), local(bx, v00.x).min(1.0));
            let (tz0, tz1) = (local(az, v00.z).max(0.0), local(bz, v00.z).min(1.0));
            let halves = [
                (tx1 - tz0 >= -1e-9, (v00, v10, v11)),
                (tz1 - tx0 >= -1e-9, (v00, v11, v01)),
            ];
            for (reached, (a, b, d)) in halves {
                if !reached {
                    continue;
                }
                let limit = best.map_or(f64::INFINITY, |(h, _)| h.t);
                if let (Some(t), _) = cast::tests::triangle_before(c, a, b, d, limit) {
                    if best.is_none_or(|(b, _)| t.t < b.t) {
                        best = Some((t, key));
                    }
                }
            }
        };
        visit(first.0, first.1);
        for j in j0..=j1 {
            for i in i0..=i1 {
                if (i, j) != first {
                    visit(i, j);
                }
            }
        }
        let (t, key) = best?;
        let (i, j) = (key % (h.nx - 1), key / (h.nx - 1));
        Some(Hit::fixed(t.t, t.point, t.normal, h.cell_surface(i, j)?))
    }

    /// The cells and triangles that a sphere cast no longer tests change no answer: 200,000
    /// random sphere casts (wheel-like ones near straight down with radius 0.33 m, and others
    /// in any direction, radius to 0.6 m) over rough and flat heightfields of cells of 0.5 and
    /// 1 m (one with its origin 2 km away) hit bit for bit what they hit before, the same
    /// triangle on a tie (the cells' surfaces vary, so a tie taken from another cell shows).
    #[test]
    fn sphere_casts_hit_what_they_hit_before() {
        let rough = |cell: f64, amp: f64, origin: (f64, f64)| {
            Heightfield::from_fn(
                41,
                33,
                cell,
                origin,
                |x, z| amp * libm::sin(1.7 * x) * libm::cos(2.3 * z) + 0.05 * x,
                |x, z| {
                    let kind = SurfaceKind::ALL[((x * 3.0 + z * 7.0).abs() as usize) % 6];
                    kind.surface()
                },
            )
            .unwrap()
        };
        let grounds = [
            rough(0.5, 0.3, (-3.0, -2.0)),
            rough(1.0, 0.05, (-3.0, -2.0)),
            rough(1.0, 0.0, (-3.0, -2.0)),
            rough(0.5, 0.0, (2000.0, -1500.0)),
            // Large cells and steep slopes: the face test's tolerance grows with the triangle.
            rough(100.0, 150.0, (-2000.0, -1500.0)),
            rough(0.5, 20.0, (-3.0, -2.0)),
        ];
        let mut seed = 5;
        let (mut hits, mut casts) = (0, 0);
        for (g, h) in grounds.iter().enumerate() {
            let (x0, z0, x1, z1) = h.bounds();
            for k in 0..50_000 {
                let s = &mut seed;
                let (x, z) = (x0 + (x1 - x0) * lcg(s), z0 + (z1 - z0) * lcg(s));
                let y = h.sample(x, z).unwrap().height + 1.2 * lcg(s) - 0.1;
                let (dir, r) = if k % 2 == 0 {
                    let tilt = 0.5 * lcg(s);
                    let d = Vec3::new(tilt * (lcg(s) - 0.5), -1.0, tilt * (lcg(s) - 0.5));
                    (d.normalize_or_zero(), 0.33)
                } else {
                    let d = Vec3::new(lcg(s) - 0.5, lcg(s) - 0.5, lcg(s) - 0.5);
                    (d.normalize_or_zero(), 0.01 + 0.6 * lcg(s))
                };
                let facing = if lcg(s) < 0.5 { 0.2 } else { -1.0 };
                let c = Cast::sphere(Vec3::new(x, y, z), dir, 1.5 * lcg(s), r).facing(facing);
                let (now, before) = (h.cast(&c), sphere_cast_before(h, &c));
                let key = |h: Option<Hit>| {
                    h.map(|h| {
                        let v = [h.point_ws, h.normal_ws];
                        (
                            h.distance.to_bits(),
                            v.map(|v| v.to_array().map(f64::to_bits)),
                            h.surface,
                        )
                    })
                };
                assert_eq!(key(now), key(before), "ground {g}: {c:?}");
                hits += now.is_some() as usize;
                casts += 1;
            }
        }
        assert!(hits > casts / 3, "{hits} hits of {casts}");
    }

    /// The plane's cast is the sphere one radius off the plane, on any slope; a cast that
    /// moves away from it, or stops short, meets nothing.
    #[test]
    fn plane_cast_is_exact() {
        let p = Plane::new(0.3, Surface::ASPHALT);
        let o = Vec3::new(1.0, 2.0, -4.0);
        let h = p.cast(&Cast::sphere(o, -Vec3::Y, 10.0, 0.4)).unwrap();
        let centre = o - Vec3::Y * h.distance;
        let gap = (centre - h.point_ws).dot(h.normal_ws);
        assert!((gap - 0.4).abs() < 1e-12);
        assert!((h.point_ws.y - p.sample(h.point_ws.x, 0.0).unwrap().height).abs() < 1e-12);
        assert!(p.cast(&Cast::sphere(o, Vec3::Y, 10.0, 0.4)).is_none());
        assert!(p.cast(&Cast::sphere(o, -Vec3::Y, 0.5, 0.4)).is_none());
        // The plane's normal is 0.3 rad off a vertical cast: a facing of 0.96 (16°) drops it.
        assert!(p.cast(&Cast::ray(o, -Vec3::Y, 10.0).facing(0.96)).is_none());
        assert!(p.cast(&Cast::ray(o, -Vec3::Y, 10.0).facing(0.95)).is_some());
    }

    #[test]
    fn banked_curve_has_grass_off_the_road() {
        let h = Heightfield::banked_curve(30.0, 10.0, 0.2, 0.0, 1.0).unwrap();
        assert_eq!(
            h.sample(30.0, 0.0).unwrap().surface.kind,
            SurfaceKind::Asphalt
        );
        assert_eq!(h.sample(0.0, 0.0).unwrap().surface.kind, SurfaceKind::Grass);
        // The outer edge is higher than the inner edge.
        assert!(h.sample(34.0, 0.0).unwrap().height > h.sample(26.0, 0.0).unwrap().height);
    }
    /// A hand-built heightfield with absurd sizes is an error from `validate` and has no
    /// ground, never an overflow or an index panic (`nx * nz`, `nx - 1`, `j * nx + i`).
    #[test]
    fn a_hand_built_heightfield_with_absurd_sizes_is_an_error_not_a_panic() {
        let good = Heightfield::from_fn(3, 3, 1.0, (0.0, 0.0), |_, _| 0.0, |_, _| Surface::ASPHALT)
            .unwrap();
        assert_eq!(good.validate(), Ok(()));
        let mut cases = Vec::new();
        for (nx, nz) in [
            (usize::MAX, usize::MAX),
            (usize::MAX, 3),
            (3, usize::MAX),
            (usize::MAX / 2, 3),
            (0, 0),
            (1, 3),
            (3, 0),
        ] {
            cases.push(Heightfield {
                nx,
                nz,
                ..good.clone()
            });
        }
        cases.push(Heightfield {
            cell: -1.0,
            ..good.clone()
        });
        cases.push(Heightfield {
            origin_x: f64::NAN,
            ..good.clone()
        });
        cases.push(Heightfield {
            surface_map: vec![7; 4],
            ..good.clone()
        });
        cases.push(Heightfield {
            heights: vec![f64::INFINITY; 9],
            ..good.clone()
        });
        for h in &cases {
            assert!(h.validate().is_err(), "{} x {}", h.nx, h.nz);
            let (x0, z0, x1, z1) = h.bounds();
            assert!(!x0.is_nan() || h.origin_x.is_nan());
            for (x, z) in [
                (0.5, 0.5),
                (1.5, 1.9),
                (2.0, 2.0),
                (1e300, 1e300),
                (x1, z1),
                (x0, z0),
            ] {
                if let Some(g) = h.sample(x, z) {
                    // Only the consistent parts of the grid answer.
                    assert!(g.height == 0.0 || g.height.is_infinite() || g.height.is_nan());
                }
            }
            for (i, j) in [(0, 0), (2, 2), (usize::MAX, usize::MAX), (usize::MAX, 1)] {
                let _ = h.height_at_vertex(i, j);
            }
        }
        assert!(Heightfield::from_fn(
            usize::MAX,
            2,
            1.0,
            (0.0, 0.0),
            |_, _| 0.0,
            |_, _| { Surface::ASPHALT }
        )
        .is_err());
        assert!(Heightfield::from_heights(
            4097,
            2,
            1.0,
            (0.0, 0.0),
            vec![0.0; 8194],
            Surface::ASPHALT
        )
        .is_err());
        assert!(
            Heightfield::from_heights(2, 2, 1.0, (0.0, 0.0), vec![0.0; 3], Surface::ASPHALT)
                .is_err()
        );
        assert!(Heightfield::from_heights(
            2,
            2,
            1.0,
            (f64::INFINITY, 0.0),
            vec![0.0; 4],
            Surface::ASPHALT
        )
        .is_err());
        // The largest grid is accepted by the checks (not built here: 128 MiB).
        assert_eq!(
            Heightfield::check_grid(4096, 4096, 1.0, (0.0, 0.0)),
            Ok(Heightfield::MAX_VERTICES)
        );
    }
}
