//! The figure-8 track: a closed loop that crosses itself once, one branch on a bridge over
//! the other. Its centre line is a lemniscate of Gerono, `x = A sin t`, `z = (C/2) sin 2t`,
//! which crosses itself at the origin at 58°. The road climbs to [`BRIDGE_HEIGHT`] over
//! [`RAMP`] m on each side of the upper pass, stays up for ±[`PLATEAU`] m around it, and is
//! flat at y = 0 everywhere else, the lower pass included.
//!
//! The road's surface (asphalt, concrete kerbs, and on the raised part concrete shoulders out
//! to the rails) is a triangle mesh that [`glb`] writes as a binary glTF 2.0 file: the game
//! embeds `assets/tracks/figure8.glb` ([`GLB`]) and reads it back through the library's mesh
//! loader (`scripts/gen-tracks.sh` regenerates it; a test checks the bytes are the same).

use crate::track::{resample, TrackSample, P2};

/// Half width of the asphalt (m).
pub const HALF_WIDTH: f64 = 6.0;
/// Width of the kerbs (m).
pub const KERB: f64 = 1.5;
/// Distance of the barriers from the centre line where the road is on the ground (m).
pub const BARRIER: f64 = 13.0;
/// Distance of the rails from the centre line on the raised road (m).
pub const RAIL: f64 = 8.5;
/// Half width of the raised road's deck (m): the shoulders reach past the rails.
pub const DECK: f64 = 9.0;
/// Height of the upper pass above the lower (m): the deck's clearance.
pub const BRIDGE_HEIGHT: f64 = 7.0;
/// Half length of the level top around the upper pass (m along the track).
pub const PLATEAU: f64 = 35.0;
/// Length of each ramp (m along the track): a cosine, steepest 8.5 %.
pub const RAMP: f64 = 130.0;
/// Length over which the barriers move in to the rails before the ramps (m).
const RAIL_BLEND: f64 = 30.0;
/// Half extent of the lemniscate along x (m).
const A: f64 = 200.0;
/// Its extent along z is ±C/2 (m); the loop ends turn at radius C²/A = 60.5 m.
const C: f64 = 110.0;
/// Parameter of the start line: about 100 m after the lower pass (t = π).
const T_START: f64 = core::f64::consts::PI + 0.44;

/// Distances along the track of the rows of cones (m from the start line): on the level
/// stretch before the climb to the bridge.
pub const CONE_ROWS: [f64; 4] = [40.0, 55.0, 70.0, 85.0];
/// Where the cones of a row stand across the road (m left of the centre line): 1.5 m apart,
/// so that a car (1.9 m wide) driving through a row always meets one.
pub const CONE_LATERALS: [f64; 6] = [-3.75, -2.25, -0.75, 0.75, 2.25, 3.75];

/// The embedded mesh file (written by [`glb`], `scripts/gen-tracks.sh`).
pub const GLB: &[u8] = include_bytes!("../assets/tracks/figure8.glb");

/// The figure-8's centre line and where it crosses itself.
#[derive(Clone, Debug)]
pub struct Layout {
    pub samples: Vec<TrackSample>,
    /// Length of the loop (m).
    pub length: f64,
    /// Distance along the track of the upper pass over the crossing, and of the lower (m).
    pub upper: f64,
    pub lower: f64,
    /// Per sample, the half width of the road's mesh (m): kerb edge on the ground, [`DECK`]
    /// on the raised road.
    pub edge: Vec<f64>,
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// How far up the road is at distance `d` (m) from the upper pass: 1 on the level top, a
/// cosine down to 0 at the foot of the ramps.
pub fn rise(d: f64) -> f64 {
    let d = d.abs();
    if d <= PLATEAU {
        1.0
    } else if d >= PLATEAU + RAMP {
        0.0
    } else {
        0.5 * (1.0 + libm::cos(core::f64::consts::PI * (d - PLATEAU) / RAMP))
    }
}

/// The centre line, its heights, widths and barriers.
pub fn layout() -> Layout {
    const N: usize = 8192;
    let mut dense: Vec<P2> = (0..N)
        .map(|k| {
            let t = T_START + core::f64::consts::TAU * k as f64 / N as f64;
            P2::new(A * libm::sin(t), 0.5 * C * libm::sin(2.0 * t))
        })
        .collect();
    dense.push(dense[0]);
    let (mut samples, length) = resample(&dense, HALF_WIDTH, BARRIER);
    let n = samples.len();
    let wrap = |d: f64| {
        let d = d.rem_euclid(length);
        if d > 0.5 * length {
            d - length
        } else {
            d
        }
    };
    // The two passes over the origin: the nearest sample, then the nearest half a lap away.
    let r = |i: usize| samples[i].pos.length();
    let first = (0..n).min_by(|&a, &b| r(a).total_cmp(&r(b))).unwrap_or(0);
    let second = (0..n)
        .filter(|&i| wrap(samples[i].s - samples[first].s).abs() > 0.25 * length)
        .min_by(|&a, &b| r(a).total_cmp(&r(b)))
        .unwrap_or(0);
    // The lower pass is the one the start line follows (the grid stays on the ground).
    let (lower, upper) = if samples[first].s > samples[second].s {
        (first, second)
    } else {
        (second, first)
    };
    let (lower, upper) = (samples[lower].s, samples[upper].s);
    let mut edge = Vec::with_capacity(n);
    for t in &mut samples {
        let d = wrap(t.s - upper).abs();
        t.height = BRIDGE_HEIGHT * rise(d);
        let near = smoothstep((PLATEAU + RAMP + RAIL_BLEND - d) / RAIL_BLEND);
        let b = BARRIER + (RAIL - BARRIER) * near;
        t.barrier = [b; 2];
        edge.push(HALF_WIDTH + KERB + (DECK - HALF_WIDTH - KERB) * near);
    }
    Layout {
        samples,
        length,
        upper,
        lower,
        edge,
    }
}

/// The road's mesh as a binary glTF 2.0 file: one vertex grid (nine points across each
/// centre-line sample), a primitive of asphalt and one of concrete (kerbs and shoulders).
pub fn glb(layout: &Layout) -> Vec<u8> {
    let n = layout.samples.len();
    let (w, k) = (HALF_WIDTH, KERB);
    let mut positions: Vec<[f32; 3]> = Vec::with_capacity(9 * n);
    for (t, &e) in layout.samples.iter().zip(&layout.edge) {
        let left = t.tangent.left();
        for lat in [e, w + k, w, 0.5 * w, 0.0, -0.5 * w, -w, -(w + k), -e] {
            let p = t.pos.plus(left.scale(lat));
            positions.push([p.x as f32, t.height as f32, p.z as f32]);
        }
    }
    // Strip j runs from cross-section point j to j + 1: 0 and 7 shoulders, 1 and 6 kerbs.
    let (mut asphalt, mut concrete) = (Vec::new(), Vec::new());
    for i in 0..n {
        let next = (i + 1) % n;
        for j in 0..8 {
            let shoulder = j == 0 || j == 7;
            if shoulder && layout.edge[i] - (w + k) < 1e-6 && layout.edge[next] - (w + k) < 1e-6 {
                continue;
            }
            let (a, b) = ((9 * i + j) as u32, (9 * i + j + 1) as u32);
            let (c, d) = ((9 * next + j + 1) as u32, (9 * next + j) as u32);
            let out = if (2..=5).contains(&j) {
                &mut asphalt
            } else {
                &mut concrete
            };
            out.extend_from_slice(&[a, b, c, a, c, d]);
        }
    }
    write_glb(
        &positions,
        &[("asphalt", &asphalt), ("concrete", &concrete)],
    )
}

/// A binary glTF 2.0 file: one node and mesh holding one triangle primitive per named
/// material, all over one vertex buffer.
fn write_glb(positions: &[[f32; 3]], parts: &[(&str, &[u32])]) -> Vec<u8> {
    let mut bin: Vec<u8> = Vec::new();
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for p in positions {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
            bin.extend_from_slice(&p[a].to_le_bytes());
        }
    }
    let pos_len = bin.len();
    let mut views = vec![format!(
        "{{\"buffer\":0,\"byteOffset\":0,\"byteLength\":{pos_len},\"target\":34962}}"
    )];
    let mut accessors = vec![format!(
        "{{\"bufferView\":0,\"componentType\":5126,\"count\":{},\"type\":\"VEC3\",\
         \"min\":[{},{},{}],\"max\":[{},{},{}]}}",
        positions.len(),
        lo[0],
        lo[1],
        lo[2],
        hi[0],
        hi[1],
        hi[2]
    )];
    let (mut materials, mut primitives) = (Vec::new(), Vec::new());
    for (m, (name, idx)) in parts.iter().enumerate() {
        let offset = bin.len();
        for i in idx.iter() {
            bin.extend_from_slice(&i.to_le_bytes());
        }
        views.push(format!(
            "{{\"buffer\":0,\"byteOffset\":{offset},\"byteLength\":{},\"target\":34963}}",
            4 * idx.len()
        ));
        accessors.push(format!(
            "{{\"bufferView\":{},\"componentType\":5125,\"count\":{},\"type\":\"SCALAR\"}}",
            m + 1,
            idx.len()
        ));
        materials.push(format!("{{\"name\":\"{name}\"}}"));
        primitives.push(format!(
            "{{\"attributes\":{{\"POSITION\":0}},\"indices\":{},\"material\":{m},\"mode\":4}}",
            m + 1
        ));
    }
    let json = format!(
        "{{\"asset\":{{\"version\":\"2.0\",\"generator\":\"wallwheel race gen-tracks\"}},\
         \"scene\":0,\"scenes\":[{{\"nodes\":[0]}}],\"nodes\":[{{\"mesh\":0,\"name\":\"road\"}}],\
         \"meshes\":[{{\"name\":\"road\",\"primitives\":[{}]}}],\"materials\":[{}],\
         \"accessors\":[{}],\"bufferViews\":[{}],\"buffers\":[{{\"byteLength\":{}}}]}}",
        primitives.join(","),
        materials.join(","),
        accessors.join(","),
        views.join(","),
        bin.len()
    );
    let mut json = json.into_bytes();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}
