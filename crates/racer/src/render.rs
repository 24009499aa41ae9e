//! Drawing the world with macroquad: static meshes for the terrain, the track ribbon and the
//! barriers (built once), and per-frame box meshes for the cars. Colours are shaded once on the
//! CPU with a fixed sun (macroquad's default material has no lighting).
//!
//! The library works in f64; macroquad (glam 0.27) in f32: [`v3`] converts at this boundary.

use macroquad::prelude::*;
use racer::race::{Car, Pose};
use racer::track::Track;
use wallwheel::{Ground, Quat as Q, SurfaceKind, Vec3 as V3};

/// A world point or direction from the library's f64 to macroquad's f32.
pub fn v3(p: V3) -> Vec3 {
    vec3(p.x as f32, p.y as f32, p.z as f32)
}

/// Unit direction toward the sun (world).
const SUN: Vec3 = Vec3::new(0.35, 0.85, 0.40);

fn shade(rgb: [u8; 3], n: Vec3) -> [u8; 4] {
    let k = 0.55 + 0.45 * n.normalize_or_zero().dot(SUN.normalize()).max(0.0);
    let f = |c: u8| ((c as f32) * k).min(255.0) as u8;
    [f(rgb[0]), f(rgb[1]), f(rgb[2]), 255]
}

/// Collects quads into meshes small enough for one macroquad draw call (its default batch
/// holds 10 000 vertices and 5 000 indices).
#[derive(Default)]
pub struct MeshBuilder {
    pub meshes: Vec<Mesh>,
    vertices: Vec<Vertex>,
    indices: Vec<u16>,
}

impl MeshBuilder {
    /// A quad `a b c d` (in order around it), flat-shaded with normal `n`.
    pub fn quad(&mut self, p: [Vec3; 4], n: Vec3, rgb: [u8; 3]) {
        let col = shade(rgb, n);
        self.quad_colored(p, [col; 4]);
    }

    pub fn quad_colored(&mut self, p: [Vec3; 4], col: [[u8; 4]; 4]) {
        if self.indices.len() + 6 >= 4_998 {
            self.flush();
        }
        let base = self.vertices.len() as u16;
        for (q, c) in p.iter().zip(col) {
            self.vertices.push(Vertex {
                position: *q,
                uv: Vec2::ZERO,
                color: c,
                normal: Vec4::ZERO,
            });
        }
        self.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }

    fn flush(&mut self) {
        if !self.vertices.is_empty() {
            self.meshes.push(Mesh {
                vertices: std::mem::take(&mut self.vertices),
                indices: std::mem::take(&mut self.indices),
                texture: None,
            });
        }
    }

    pub fn finish(mut self) -> Vec<Mesh> {
        self.flush();
        self.meshes
    }

    /// An oriented box: centre and half extents in the body frame of `pose`, turned by `yaw`
    /// (rad about the body's up axis) around its own centre.
    pub fn cuboid(&mut self, pose: &Pose, center_vs: V3, half: V3, yaw: f64, rgb: [u8; 3]) {
        let turn = Q::from_yaw(yaw);
        let to_ws =
            |p: V3| v3(pose.position_ws + pose.orientation.rotate(center_vs + turn.rotate(p)));
        let dir_ws = |d: V3| v3(pose.orientation.rotate(turn.rotate(d)));
        let (x, y, z) = (half.x, half.y, half.z);
        let c = |sx: f64, sy: f64, sz: f64| to_ws(V3::new(sx * x, sy * y, sz * z));
        let faces: [([Vec3; 4], V3); 6] = [
            (
                [
                    c(1., -1., -1.),
                    c(1., -1., 1.),
                    c(1., 1., 1.),
                    c(1., 1., -1.),
                ],
                V3::X,
            ),
            (
                [
                    c(-1., -1., 1.),
                    c(-1., -1., -1.),
                    c(-1., 1., -1.),
                    c(-1., 1., 1.),
                ],
                -V3::X,
            ),
            (
                [
                    c(-1., 1., -1.),
                    c(1., 1., -1.),
                    c(1., 1., 1.),
                    c(-1., 1., 1.),
                ],
                V3::Y,
            ),
            (
                [
                    c(-1., -1., 1.),
                    c(1., -1., 1.),
                    c(1., -1., -1.),
                    c(-1., -1., -1.),
                ],
                -V3::Y,
            ),
            (
                [
                    c(1., -1., 1.),
                    c(-1., -1., 1.),
                    c(-1., 1., 1.),
                    c(1., 1., 1.),
                ],
                V3::Z,
            ),
            (
                [
                    c(-1., -1., -1.),
                    c(1., -1., -1.),
                    c(1., 1., -1.),
                    c(-1., 1., -1.),
                ],
                -V3::Z,
            ),
        ];
        for (p, n) in faces {
            self.quad(p, dir_ws(n), rgb);
        }
    }
}

/// The static scenery.
pub struct Scenery {
    pub meshes: Vec<Mesh>,
}

const GRASS: [u8; 3] = [78, 140, 58];
const GRASS2: [u8; 3] = [70, 128, 52];
const ASPHALT: [u8; 3] = [68, 68, 74];
const ASPHALT2: [u8; 3] = [74, 74, 80];

impl Scenery {
    pub fn build(track: &Track) -> Scenery {
        let mut mb = MeshBuilder::default();
        let g = &track.ground;
        // Terrain, coarser than the physics grid (the hills are smooth).
        let step = 2.5;
        let (x0, z0, x1, z1) = g.bounds();
        let nx = ((x1 - x0) / step) as usize;
        let nz = ((z1 - z0) / step) as usize;
        let point = |i: usize, j: usize| {
            let (x, z) = (x0 + i as f64 * step, z0 + j as f64 * step);
            let s = g.sample(x.min(x1), z.min(z1));
            let (h, n) = s.map_or((0.0, V3::Y), |s| (s.height, s.normal_ws));
            (vec3(x as f32, h as f32, z as f32), v3(n))
        };
        for j in 0..nz {
            for i in 0..nx {
                let (a, na) = point(i, j);
                let (b, nb) = point(i + 1, j);
                let (c, nc) = point(i + 1, j + 1);
                let (d, nd) = point(i, j + 1);
                let cx = x0 + (i as f64 + 0.5) * step;
                let cz = z0 + (j as f64 + 0.5) * step;
                let kind = g.sample(cx, cz).map(|s| s.surface.kind);
                let rgb = match kind {
                    Some(SurfaceKind::Asphalt) => ASPHALT,
                    Some(SurfaceKind::Concrete) => [170, 170, 160],
                    _ if (i / 4 + j / 4) % 2 == 0 => GRASS,
                    _ => GRASS2,
                };
                mb.quad_colored(
                    [a, b, c, d],
                    [
                        shade(rgb, na),
                        shade(rgb, nb),
                        shade(rgb, nc),
                        shade(rgb, nd),
                    ],
                );
            }
        }
        // The track ribbon, a little above the terrain: kerb | asphalt (4 strips) | kerb.
        let kw = track.kerb_width;
        let n = track.len();
        // Lateral offsets of the ribbon's edges at sample i: kerb | asphalt (4 strips) | kerb.
        let offsets = |i: usize| {
            let [l, r] = track.sample(i).width;
            [l + kw, l, 0.5 * l, 0.0, -0.5 * r, -r, -(r + kw)]
        };
        let at = |i: usize, k: usize| {
            let s = track.sample(i);
            let p = s.pos.plus(s.tangent.left().scale(offsets(i)[k]));
            let h = g.sample(p.x, p.z).map_or(0.0, |s| s.height);
            vec3(p.x as f32, (h + 0.05) as f32, p.z as f32)
        };
        for i in 0..n {
            for k in 0..6 {
                let (a, b) = (at(i, k), at(i, k + 1));
                let (c, d) = (at(i + 1, k + 1), at(i + 1, k));
                let normal = (c - a).cross(b - a).normalize_or_zero();
                let normal = if normal.y < 0.0 { -normal } else { normal };
                let kerb = k == 0 || k == 5;
                let rgb = if kerb {
                    if (i / 2) % 2 == 0 {
                        [200, 30, 30]
                    } else {
                        [235, 235, 235]
                    }
                } else if i == 0 {
                    // Start line: a chequered band.
                    if k % 2 == 0 {
                        [240, 240, 240]
                    } else {
                        [20, 20, 20]
                    }
                } else if (i / 3) % 2 == 0 {
                    ASPHALT
                } else {
                    ASPHALT2
                };
                mb.quad([a, b, c, d], normal, rgb);
            }
        }
        // Barriers: 0.8 m walls, red and white every three segments.
        for barrier in &track.barriers {
            let m = barrier.points.len();
            for i in 0..m {
                let (p, q) = (barrier.points[i], barrier.points[(i + 1) % m]);
                let hp = g.sample(p.x, p.z).map_or(0.0, |s| s.height) as f32;
                let hq = g.sample(q.x, q.z).map_or(0.0, |s| s.height) as f32;
                let (px, pz, qx, qz) = (p.x as f32, p.z as f32, q.x as f32, q.z as f32);
                let inward = barrier.inward[i];
                let n = vec3(inward.x as f32, 0.3, inward.z as f32);
                let rgb = if (i / 3) % 2 == 0 {
                    [210, 40, 40]
                } else {
                    [240, 240, 240]
                };
                mb.quad(
                    [
                        vec3(px, hp - 0.3, pz),
                        vec3(qx, hq - 0.3, qz),
                        vec3(qx, hq + 0.8, qz),
                        vec3(px, hp + 0.8, pz),
                    ],
                    n,
                    rgb,
                );
                mb.quad(
                    [
                        vec3(px, hp + 0.8, pz),
                        vec3(qx, hq + 0.8, qz),
                        vec3(
                            qx - 0.3 * inward.x as f32,
                            hq + 0.8,
                            qz - 0.3 * inward.z as f32,
                        ),
                        vec3(
                            px - 0.3 * inward.x as f32,
                            hp + 0.8,
                            pz - 0.3 * inward.z as f32,
                        ),
                    ],
                    Vec3::Y,
                    [120, 120, 120],
                );
            }
        }
        Scenery {
            meshes: mb.finish(),
        }
    }

    pub fn draw(&self) {
        for m in &self.meshes {
            draw_mesh(m);
        }
    }
}

/// Add a car at `pose` to `mb`: body, cabin, four wheels (steered, at their suspension travel).
pub fn car(mb: &mut MeshBuilder, car: &Car, pose: &Pose) {
    let s = car.vehicle.settings();
    let size = V3::from_array(s.chassis_size);
    let off = V3::from_array(s.chassis_offset);
    let lower = V3::new(0.5 * size.x, 0.28 * size.y, 0.5 * size.z);
    let body_c = off + V3::new(0.0, -0.5 * size.y + lower.y + 0.05, 0.0);
    mb.cuboid(pose, body_c, lower, 0.0, car.color);
    let cabin = V3::new(0.42 * size.x, 0.2 * size.y, 0.24 * size.z);
    let cabin_c = body_c + V3::new(0.0, lower.y + cabin.y, -0.08 * size.z);
    mb.cuboid(pose, cabin_c, cabin, 0.0, [40, 50, 70]);
    // Spoiler.
    let wing_c = body_c + V3::new(0.0, lower.y + 0.12, -0.47 * size.z);
    mb.cuboid(
        pose,
        wing_c,
        V3::new(0.45 * size.x, 0.03, 0.12),
        0.0,
        [30, 30, 30],
    );
    // Wheels where the last step put them, carried along the drawn pose.
    let body = car.vehicle.body();
    let inv = body.orientation.conjugate();
    for (i, w) in car.vehicle.telemetry().iter().enumerate() {
        let c_vs = if w.center_ws == V3::ZERO {
            s.mount_vs(i) - V3::Y * s.suspension_rest_length
        } else {
            inv.rotate(w.center_ws - body.position_ws)
        };
        let r = s.wheel_radius;
        mb.cuboid(pose, c_vs, V3::new(0.13, r, r), w.steer, [25, 25, 25]);
    }
}

/// Draw all cars (one mesh per frame).
pub fn cars(cars: &[Car], poses: &[Pose]) {
    let mut mb = MeshBuilder::default();
    for (c, p) in cars.iter().zip(poses) {
        car(&mut mb, c, p);
    }
    for m in mb.finish() {
        draw_mesh(&m);
    }
}
