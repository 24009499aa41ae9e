//! The circuit: a closed centre line (a Catmull-Rom loop through control points, resampled at
//! even spacing), the terrain it sits on (a [`Heightfield`] of gentle hills with asphalt on the
//! track, concrete kerbs at its edges and grass beyond), and two barriers (inner and outer
//! polylines) that keep the cars on the circuit.
//!
//! Frames: world XZ is the ground plane, +Y up. A track "left" normal is `up × tangent`, which
//! matches the vehicle frame's +X left. Distances along the track (`s`) are metres from the start
//! line, increasing in the racing direction, in `[0, length)`.

use wallwheel::{Heightfield, Surface, SurfaceKind};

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

/// A barrier: a closed polyline with, per vertex, the unit normal that points toward the track.
#[derive(Clone, Debug)]
pub struct Barrier {
    pub points: Vec<P2>,
    pub inward: Vec<P2>,
}

/// A built circuit.
#[derive(Clone, Debug)]
pub struct Track {
    pub samples: Vec<TrackSample>,
    /// Length of the closed centre line (m).
    pub length: f64,
    /// Half the asphalt width (m).
    pub half_width: f64,
    /// Width of the kerb strip beyond each edge (m).
    pub kerb_width: f64,
    /// Distance of each barrier from the centre line (m).
    pub barrier_offset: f64,
    /// [0]: left barrier, [1]: right barrier.
    pub barriers: [Barrier; 2],
    pub ground: Heightfield,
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

impl Track {
    /// The game's circuit.
    pub fn circuit() -> Track {
        let pts: Vec<P2> = CIRCUIT.iter().map(|&(x, z)| P2::new(x, z)).collect();
        Track::from_control_points(&pts, 6.0, 1.5, 13.0)
    }

    /// A closed track through `points` (≥ 4, in racing order), `half_width` m of asphalt either
    /// side of the centre, kerbs `kerb_width` m wide, barriers `barrier_offset` m from the centre.
    /// The start line (s = 0) is at the middle of the first span.
    pub fn from_control_points(
        points: &[P2],
        half_width: f64,
        kerb_width: f64,
        barrier_offset: f64,
    ) -> Track {
        assert!(points.len() >= 4, "a track needs at least 4 control points");
        let n = points.len();
        // Dense polyline along the spline, starting mid-first-span.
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
                }
            })
            .collect();
        let barrier = |side: f64| {
            let points: Vec<P2> = samples
                .iter()
                .map(|t| t.pos.plus(t.tangent.left().scale(side * barrier_offset)))
                .collect();
            let inward = samples
                .iter()
                .map(|t| t.tangent.left().scale(-side))
                .collect();
            Barrier { points, inward }
        };
        let barriers = [barrier(1.0), barrier(-1.0)];
        let ground = build_ground(&samples, half_width, kerb_width, barrier_offset);
        Track {
            samples,
            length: total,
            half_width,
            kerb_width,
            barrier_offset,
            barriers,
            ground,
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
        let k = libm::floor(s.rem_euclid(self.length) / spacing + 0.5) as usize;
        k % n
    }

    /// Centre-line point and unit tangent at distance `s` (m, wrapped), linearly interpolated.
    pub fn point_at(&self, s: f64) -> (P2, P2) {
        let n = self.samples.len();
        let spacing = self.length / n as f64;
        let s = s.rem_euclid(self.length);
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

    /// Signed difference `b − a` of two track distances, wrapped into `(−length/2, length/2]`.
    pub fn delta_s(&self, a: f64, b: f64) -> f64 {
        let mut d = (b - a).rem_euclid(self.length);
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
        let mut best = (f64::INFINITY, 0usize, 0.0f64);
        for k in 0..count {
            let i = (start + k) % n;
            let a = self.samples[i].pos;
            let b = self.samples[(i + 1) % n].pos;
            let ab = b.minus(a);
            let t = (p.minus(a).dot(ab) / ab.dot(ab).max(1e-12)).clamp(0.0, 1.0);
            let d = p.minus(a.plus(ab.scale(t)));
            let d2 = d.dot(d);
            if d2 < best.0 {
                best = (d2, i, t);
            }
        }
        let (_, i, t) = best;
        let a = self.samples[i];
        let b = self.samples[(i + 1) % n];
        let spacing = self.length / n as f64;
        let foot = a.pos.plus(b.pos.minus(a.pos).scale(t));
        let tangent = b.pos.minus(a.pos).normalize_or_zero();
        Projection {
            index: i,
            s: (a.s + t * spacing).rem_euclid(self.length),
            lateral: p.minus(foot).dot(tangent.left()),
        }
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

/// What the terrain is at lateral distance `d` (m, unsigned) from the centre line.
fn surface_at(d: f64, half_width: f64, kerb_width: f64) -> Surface {
    if d <= half_width {
        SurfaceKind::Asphalt.surface()
    } else if d <= half_width + kerb_width {
        SurfaceKind::Concrete.surface()
    } else {
        SurfaceKind::Grass.surface()
    }
}

/// The terrain: hills everywhere, with asphalt, kerbs and grass by distance to the centre line.
fn build_ground(
    samples: &[TrackSample],
    half_width: f64,
    kerb_width: f64,
    barrier_offset: f64,
) -> Heightfield {
    let margin = barrier_offset + 25.0;
    let (mut x0, mut z0, mut x1, mut z1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for t in samples {
        x0 = x0.min(t.pos.x);
        z0 = z0.min(t.pos.z);
        x1 = x1.max(t.pos.x);
        z1 = z1.max(t.pos.z);
    }
    let (x0, z0) = (
        libm::floor(x0 - margin) as i64 as f64,
        libm::floor(z0 - margin) as i64 as f64,
    );
    let nx = ((x1 + margin - x0) / CELL) as usize + 2;
    let nz = ((z1 + margin - z0) / CELL) as usize + 2;
    // Distance from each cell centre to the centre line, by rasterising each segment's
    // neighbourhood (cheap compared with projecting every cell).
    let (cx, cz) = (nx - 1, nz - 1);
    let mut dist = vec![f64::INFINITY; cx * cz];
    let reach = half_width + kerb_width + 2.0;
    let n = samples.len();
    for i in 0..n {
        let a = samples[i].pos;
        let b = samples[(i + 1) % n].pos;
        let ab = b.minus(a);
        let lo_x = ((a.x.min(b.x) - reach - x0) / CELL).max(0.0).floor() as usize;
        let hi_x = (((a.x.max(b.x) + reach - x0) / CELL).ceil() as usize).min(cx);
        let lo_z = ((a.z.min(b.z) - reach - z0) / CELL).max(0.0).floor() as usize;
        let hi_z = (((a.z.max(b.z) + reach - z0) / CELL).ceil() as usize).min(cz);
        for j in lo_z..hi_z {
            for k in lo_x..hi_x {
                let p = P2::new(x0 + (k as f64 + 0.5) * CELL, z0 + (j as f64 + 0.5) * CELL);
                let t = (p.minus(a).dot(ab) / ab.dot(ab).max(1e-12)).clamp(0.0, 1.0);
                let d = p.minus(a.plus(ab.scale(t))).length();
                let cell = &mut dist[j * cx + k];
                if d < *cell {
                    *cell = d;
                }
            }
        }
    }
    let surface = |x: f64, z: f64| {
        let k = (((x - x0) / CELL) as usize).min(cx - 1);
        let j = (((z - z0) / CELL) as usize).min(cz - 1);
        surface_at(dist[j * cx + k], half_width, kerb_width)
    };
    Heightfield::from_fn(nx, nz, CELL, (x0, z0), hills, surface)
        .expect("the circuit's heightfield is within the library's limits")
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
        let clearance = 2.0 * t.barrier_offset + 4.0;
        for i in 0..n {
            for j in i + 1..n {
                let along = t.delta_s(t.samples[i].s, t.samples[j].s).abs();
                if along > 3.0 * clearance {
                    let d = t.samples[i].pos.minus(t.samples[j].pos).length();
                    assert!(
                        d > clearance,
                        "samples {i} and {j} are {d:.1} m apart (need {clearance} m)"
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
            let on = s.pos.plus(s.tangent.left().scale(2.0));
            let kerb = s
                .pos
                .plus(s.tangent.left().scale(-(t.half_width + 0.5 * t.kerb_width)));
            let off = s.pos.plus(s.tangent.left().scale(t.half_width + 5.0));
            let kind = |p: P2| t.ground.sample(p.x, p.z).unwrap().surface.kind;
            assert_eq!(kind(on), SurfaceKind::Asphalt, "sample {i}");
            assert_eq!(kind(kerb), SurfaceKind::Concrete, "sample {i}");
            assert_eq!(kind(off), SurfaceKind::Grass, "sample {i}");
        }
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
