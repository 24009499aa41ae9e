//! Drawing the world with macroquad: static meshes for the terrain, the track ribbon and the
//! barriers (built once), and per-frame box meshes for the cars. Colours are shaded once on the
//! CPU with a fixed sun (macroquad's default material has no lighting).
//!
//! The library works in f64; macroquad (glam 0.27) in f32: [`v3`] converts at this boundary.

use macroquad::prelude::*;
use race::skids::SkidMarks;
use race::track::{Track, P2};
use race::{Car, Pose};
use wallwheel::{Controls, Ground, Quat as Q, SurfaceKind, Vec3 as V3, Vehicle, VehicleSettings};

/// A world point or direction from the library's f64 to macroquad's f32.
pub fn v3(p: V3) -> Vec3 {
    vec3(p.x as f32, p.y as f32, p.z as f32)
}

/// Unit direction toward the sun (world).
const SUN: Vec3 = Vec3::new(0.35, 0.85, 0.40);

fn shade(rgb: [u8; 3], n: Vec3) -> [u8; 4] {
    shade_a(rgb, n, 255)
}

fn shade_a(rgb: [u8; 3], n: Vec3, alpha: u8) -> [u8; 4] {
    let k = 0.55 + 0.45 * n.normalize_or_zero().dot(SUN.normalize()).max(0.0);
    let f = |c: u8| ((c as f32) * k).min(255.0) as u8;
    [f(rgb[0]), f(rgb[1]), f(rgb[2]), alpha]
}

/// Collects quads into meshes small enough for one macroquad draw call (its default batch
/// holds 10 000 vertices and 5 000 indices).
pub struct MeshBuilder {
    pub meshes: Vec<Mesh>,
    vertices: Vec<Vertex>,
    indices: Vec<u16>,
    /// Opacity of what [`MeshBuilder::quad`] adds (0–255).
    pub alpha: u8,
}

impl Default for MeshBuilder {
    fn default() -> Self {
        MeshBuilder {
            meshes: Vec::new(),
            vertices: Vec::new(),
            indices: Vec::new(),
            alpha: 255,
        }
    }
}

impl MeshBuilder {
    /// A quad `a b c d` (in order around it), flat-shaded with normal `n`.
    pub fn quad(&mut self, p: [Vec3; 4], n: Vec3, rgb: [u8; 3]) {
        let col = shade_a(rgb, n, self.alpha);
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

    /// A triangle `a b c`, flat-shaded with normal `n`.
    pub fn tri(&mut self, p: [Vec3; 3], n: Vec3, rgb: [u8; 3]) {
        if self.indices.len() + 3 >= 4_998 {
            self.flush();
        }
        let col = shade_a(rgb, n, self.alpha);
        let base = self.vertices.len() as u16;
        for q in p {
            self.vertices.push(Vertex {
                position: q,
                uv: Vec2::ZERO,
                color: col,
                normal: Vec4::ZERO,
            });
        }
        self.indices.extend_from_slice(&[base, base + 1, base + 2]);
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
}

impl MeshBuilder {
    /// A closed six-faced solid from its 8 corners: 0–3 the bottom and 4–7 the top, each in the
    /// same order around; flat-shaded, normals pointing out.
    pub fn hexahedron(&mut self, c: [Vec3; 8], rgb: [u8; 3]) {
        let centre = c.iter().fold(Vec3::ZERO, |a, p| a + *p) / 8.0;
        let faces = [
            [0, 1, 2, 3],
            [4, 7, 6, 5],
            [0, 4, 5, 1],
            [1, 5, 6, 2],
            [2, 6, 7, 3],
            [3, 7, 4, 0],
        ];
        for f in faces {
            let q = f.map(|k| c[k]);
            let mid = (q[0] + q[1] + q[2] + q[3]) * 0.25;
            let mut n = (q[1] - q[0]).cross(q[3] - q[0]).normalize_or_zero();
            if n.dot(mid - centre) < 0.0 {
                n = -n;
            }
            self.quad(q, n, rgb);
        }
    }

    /// A wheel: a `sides`-sided prism about the body X axis at `center_vs`, steered by `steer`
    /// (rad about the body's up axis) and turned by `spin` (rad, + rolling forward). Alternate
    /// tread faces are lighter so that the spin reads on screen.
    pub fn wheel(&mut self, pose: &Pose, center_vs: V3, radius: f64, steer: f64, spin: f64) {
        const SIDES: usize = 10;
        let turn = Q::from_yaw(steer);
        let to_ws =
            |p: V3| v3(pose.position_ws + pose.orientation.rotate(center_vs + turn.rotate(p)));
        let dir_ws = |d: V3| v3(pose.orientation.rotate(turn.rotate(d)));
        let hw = 0.13;
        let ring = |k: usize, x: f64| {
            let a = spin + core::f64::consts::TAU * k as f64 / SIDES as f64;
            V3::new(x, radius * libm::cos(a), radius * libm::sin(a))
        };
        for k in 0..SIDES {
            let (a0, a1) = (ring(k, hw), ring(k + 1, hw));
            let (b0, b1) = (ring(k, -hw), ring(k + 1, -hw));
            let mid = (a0 + a1) * 0.5;
            let n = dir_ws(V3::new(0.0, mid.y, mid.z));
            let rgb = if k % 2 == 0 {
                [30, 30, 32]
            } else {
                [70, 70, 74]
            };
            self.quad([to_ws(a0), to_ws(a1), to_ws(b1), to_ws(b0)], n, rgb);
            // Caps: the rim, five bright spokes between dark gaps, and one marked red so that
            // the turning reads at any speed.
            let c = if k == 0 {
                [200, 40, 40]
            } else if k % 2 == 0 {
                [215, 215, 220]
            } else {
                [70, 70, 76]
            };
            let (ca, cb) = (V3::new(hw, 0.0, 0.0), V3::new(-hw, 0.0, 0.0));
            self.quad(
                [to_ws(ca), to_ws(a0), to_ws(a1), to_ws(ca)],
                dir_ws(V3::X),
                c,
            );
            self.quad(
                [to_ws(cb), to_ws(b1), to_ws(b0), to_ws(cb)],
                dir_ws(-V3::X),
                c,
            );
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
        let g = &track.ground.terrain;
        // Terrain, coarser than the physics grid (the hills are smooth).
        let step = 2.5;
        let (x0, z0, x1, z1) = g.bounds();
        let nx = ((x1 - x0) / step) as usize;
        let nz = ((z1 - z0) / step) as usize;
        // Under the road and the kerbs the terrain sinks out of sight: its coarse cells would
        // otherwise poke through the ribbon on the bumps.
        let point = |i: usize, j: usize| {
            let (x, z) = (x0 + i as f64 * step, z0 + j as f64 * step);
            let s = g.sample(x.min(x1), z.min(z1));
            let (h, n) = s.map_or((0.0, V3::Y), |s| (s.height, s.normal_ws));
            let paved = s.is_some_and(|s| {
                matches!(s.surface.kind, SurfaceKind::Asphalt | SurfaceKind::Concrete)
            });
            let h = if paved { h - 0.3 } else { h };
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
                // Road and kerbs are drawn by the ribbon above; the coarse terrain under them
                // stays grass so that its cells never poke out jagged at the road's edge.
                let kind = g.sample(cx, cz).map(|s| s.surface.kind);
                let rgb = match kind {
                    Some(SurfaceKind::Sand | SurfaceKind::Gravel) => [190, 170, 120],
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
        // The track ribbon, a little above the road surface: kerb | asphalt | kerb. On the
        // bumps it is cut finer (along and across) so that it follows them. A layered track's
        // road is drawn from its own mesh, the triangles the cars drive on.
        let kw = track.kerb_width;
        let n = if track.layered() { 0 } else { track.len() };
        let spacing = track.length / track.len() as f64;
        road_mesh(&mut mb, track);
        for i in 0..n {
            let (a, b) = (track.sample(i), track.sample(i + 1));
            let bumpy = a.bumps > 0.0 || b.bumps > 0.0;
            let (along, across) = if bumpy { (6, 12) } else { (1, 4) };
            // Lateral offset of edge `k` at fraction `t` of the span: the left kerb, `across`
            // asphalt strips, the right kerb.
            let lat = |t: f64, k: usize| {
                let l = a.width[0] + t * (b.width[0] - a.width[0]);
                let r = a.width[1] + t * (b.width[1] - a.width[1]);
                if k == 0 {
                    l + kw
                } else if k == across + 2 {
                    -(r + kw)
                } else {
                    l - (l + r) * (k - 1) as f64 / across as f64
                }
            };
            let at = |t: f64, k: usize| {
                let (c, tan) = track.point_at(a.s + t * spacing);
                let p = c.plus(tan.left().scale(lat(t, k)));
                let h = g.sample(p.x, p.z).map_or(0.0, |s| s.height);
                vec3(p.x as f32, (h + 0.04) as f32, p.z as f32)
            };
            for u in 0..along {
                let (t0, t1) = (u as f64 / along as f64, (u + 1) as f64 / along as f64);
                for k in 0..across + 2 {
                    let (p0, p1) = (at(t0, k), at(t0, k + 1));
                    let (p2, p3) = (at(t1, k + 1), at(t1, k));
                    let normal = (p2 - p0).cross(p1 - p0).normalize_or_zero();
                    let normal = if normal.y < 0.0 { -normal } else { normal };
                    let kerb = k == 0 || k == across + 1;
                    let rgb = if kerb {
                        if (i / 2) % 2 == 0 {
                            [200, 30, 30]
                        } else {
                            [235, 235, 235]
                        }
                    } else if i == 0 {
                        // Start line: a chequered band.
                        if (k * 4 / across) % 2 == 0 {
                            [240, 240, 240]
                        } else {
                            [20, 20, 20]
                        }
                    } else if (i / 3) % 2 == 0 {
                        ASPHALT
                    } else {
                        ASPHALT2
                    };
                    mb.quad([p0, p1, p2, p3], normal, rgb);
                }
            }
        }
        // Barriers: 0.8 m walls, red and white every three segments.
        for barrier in &track.barriers {
            let m = barrier.points().len();
            for i in 0..m {
                let (p, q) = (barrier.points()[i], barrier.points()[(i + 1) % m]);
                // On a layered track each barrier stands on its own road's level.
                let (hp, hq) = match barrier.heights() {
                    Some(h) => (h[i] as f32, h[(i + 1) % m] as f32),
                    None => (
                        g.sample(p.x, p.z).map_or(0.0, |s| s.height) as f32,
                        g.sample(q.x, q.z).map_or(0.0, |s| s.height) as f32,
                    ),
                };
                let (px, pz, qx, qz) = (p.x as f32, p.z as f32, q.x as f32, q.z as f32);
                let inward = barrier.inward()[i];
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
        decorations(&mut mb, track);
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

/// A layered track's road from its triangle mesh (asphalt in bands, red and white kerbs, grey
/// shoulders), the start line on it, and under the raised road its deck's sides, underside and
/// piers (none where the lower road runs under the bridge).
fn road_mesh(mb: &mut MeshBuilder, track: &Track) {
    let (Some(road), Some(bridge)) = (&track.ground.road, &track.bridge) else {
        return;
    };
    let vs = road.vertices();
    let mut hint = 0;
    for (k, tri) in road.triangles().iter().enumerate() {
        let [a, b, c] = tri.map(|i| vs[i as usize]);
        let mid = (a + b + c) * (1.0 / 3.0);
        let pr = track.project(P2::new(mid.x, mid.z), Some(hint));
        hint = pr.index;
        let i = pr.index;
        let sm = track.sample(i);
        let w = sm.width[if pr.lateral >= 0.0 { 0 } else { 1 }];
        let rgb = match road.surface(k).kind {
            SurfaceKind::Asphalt if (i / 3).is_multiple_of(2) => ASPHALT,
            SurfaceKind::Asphalt => ASPHALT2,
            _ if pr.lateral.abs() > w + track.kerb_width - 0.05 => [150, 150, 146],
            _ if (i / 2).is_multiple_of(2) => [200, 30, 30],
            _ => [235, 235, 235],
        };
        let lift = V3::Y * 0.02;
        let n = (b - a).cross(c - a);
        let n = if n.y < 0.0 { -n } else { n };
        mb.tri([v3(a + lift), v3(b + lift), v3(c + lift)], v3(n), rgb);
    }
    // The start line: a chequered band across the asphalt.
    let s0 = track.sample(0);
    let l = s0.tangent.left();
    let across = 8;
    for k in 0..across {
        let lat = |j: usize| s0.width[0] - (s0.width[0] + s0.width[1]) * j as f64 / across as f64;
        let y = s0.height as f32 + 0.04;
        let at = |lat: f64, ds: f64| {
            let p = s0.pos.plus(l.scale(lat)).plus(s0.tangent.scale(ds));
            vec3(p.x as f32, y, p.z as f32)
        };
        for (row, ds) in [(0, 0.0), (1, 1.0)] {
            let rgb = if (k + row) % 2 == 0 {
                [240, 240, 240]
            } else {
                [20, 20, 20]
            };
            mb.quad(
                [
                    at(lat(k), ds),
                    at(lat(k + 1), ds),
                    at(lat(k + 1), ds + 1.0),
                    at(lat(k), ds + 1.0),
                ],
                Vec3::Y,
                rgb,
            );
        }
    }
    // The deck: 0.9 m of concrete under the raised road, with piers every 16 m.
    const SLAB: f64 = 0.9;
    const DECK: [u8; 3] = [178, 176, 168];
    const PIER: [u8; 3] = [150, 148, 142];
    let n = track.len();
    let edge = |i: usize| bridge.edge[i % n];
    let corner = |i: usize, side: f64, down: f64| {
        let t = track.sample(i);
        let p = t.pos.plus(t.tangent.left().scale(side * edge(i)));
        vec3(p.x as f32, (t.height - down) as f32, p.z as f32)
    };
    for i in 0..n {
        let (a, b) = (track.sample(i), track.sample(i + 1));
        if a.height < 0.15 && b.height < 0.15 {
            continue;
        }
        for side in [1.0, -1.0] {
            let q = [
                corner(i, side, 0.0),
                corner(i + 1, side, 0.0),
                corner(i + 1, side, SLAB),
                corner(i, side, SLAB),
            ];
            let l = a.tangent.left().scale(side);
            mb.quad(q, vec3(l.x as f32, 0.0, l.z as f32), DECK);
        }
        mb.quad(
            [
                corner(i, 1.0, SLAB),
                corner(i + 1, 1.0, SLAB),
                corner(i + 1, -1.0, SLAB),
                corner(i, -1.0, SLAB),
            ],
            -Vec3::Y,
            [120, 118, 112],
        );
        if i % 8 != 0 || a.height < 1.2 {
            continue;
        }
        for side in [1.0, -1.0] {
            let c = a.pos.plus(a.tangent.left().scale(side * (edge(i) - 1.2)));
            // No pier on the other road: it runs under the bridge here.
            let other = track.project(c, None);
            let road = track.sample(other.index);
            if track.delta_s(a.s, other.s).abs() > 60.0
                && other.lateral.abs() < road.barrier[0].max(road.barrier[1]) + 2.0
            {
                continue;
            }
            let foot = track
                .ground
                .terrain
                .sample(c.x, c.z)
                .map_or(0.0, |g| g.height);
            let (t, l) = (a.tangent.scale(0.6), a.tangent.left().scale(0.6));
            let ring = [
                c.plus(t).plus(l),
                c.plus(t).minus(l),
                c.minus(t).minus(l),
                c.minus(t).plus(l),
            ];
            let at = |p: P2, y: f64| vec3(p.x as f32, y as f32, p.z as f32);
            let top = a.height - SLAB;
            mb.hexahedron(
                [
                    at(ring[0], foot - 0.3),
                    at(ring[1], foot - 0.3),
                    at(ring[2], foot - 0.3),
                    at(ring[3], foot - 0.3),
                    at(ring[0], top),
                    at(ring[1], top),
                    at(ring[2], top),
                    at(ring[3], top),
                ],
                PIER,
            );
        }
    }
}

/// The shape of a car's body, from its chassis box (vehicle frame, m, relative to the centre
/// of mass): a lower body up to the bonnet, a cabin with sloped windscreen and rear window.
#[derive(Clone, Copy, Debug)]
pub struct CarShape {
    pub bottom: f64,
    pub hood_top: f64,
    pub roof: f64,
    /// The body's front and back (z).
    pub front: f64,
    pub back: f64,
    /// The cabin's base, front and back (z).
    pub cabin_front: f64,
    pub cabin_back: f64,
    pub half_width: f64,
}

impl CarShape {
    pub fn of(s: &VehicleSettings) -> CarShape {
        let size = V3::from_array(s.body.chassis_size);
        let off = V3::from_array(s.body.chassis_offset);
        let bottom = off.y - 0.5 * size.y + 0.04;
        CarShape {
            bottom,
            hood_top: bottom + 0.5 * size.y,
            roof: bottom + 0.93 * size.y,
            front: off.z + 0.5 * size.z,
            back: off.z - 0.5 * size.z,
            cabin_front: off.z + 0.16 * size.z,
            cabin_back: off.z - 0.3 * size.z,
            half_width: 0.5 * size.x,
        }
    }
}

const GLASS: [u8; 3] = [38, 48, 64];

/// Add a car at `pose` to `mb`: body with a sloped nose, cabin with windows, lights (the
/// brake lights lit by the brake, reversing lights in reverse), four wheels steered, turning
/// and at their suspension travel, and a shadow on the ground.
pub fn car<G: Ground + ?Sized>(
    mb: &mut MeshBuilder,
    vehicle: &Vehicle,
    controls: &Controls,
    color: [u8; 3],
    pose: &Pose,
    ground: &G,
) {
    let s = vehicle.settings();
    let c = CarShape::of(s);
    let to_ws = |p: V3| v3(pose.position_ws + pose.orientation.rotate(p));
    let hw = c.half_width;
    // Lower body: the nose drops to 75 % of the bonnet height.
    let nose = c.bottom + 0.75 * (c.hood_top - c.bottom);
    let p = |x: f64, y: f64, z: f64| to_ws(V3::new(x, y, z));
    let lower = [
        p(hw, c.bottom, c.back),
        p(-hw, c.bottom, c.back),
        p(-hw, c.bottom, c.front),
        p(hw, c.bottom, c.front),
        p(hw, c.hood_top, c.back),
        p(-hw, c.hood_top, c.back),
        p(-hw, nose, c.front),
        p(hw, nose, c.front),
    ];
    mb.hexahedron(lower, color);
    // Cabin: narrower at the roof, the windscreen and the rear window sloped.
    let (cw, rw) = (0.92 * hw, 0.76 * hw);
    let ws = 0.42 * (c.cabin_front - c.cabin_back);
    let cabin = [
        p(cw, c.hood_top, c.cabin_back),
        p(-cw, c.hood_top, c.cabin_back),
        p(-cw, c.hood_top, c.cabin_front),
        p(cw, c.hood_top, c.cabin_front),
        p(rw, c.roof, c.cabin_back + 0.25 * ws),
        p(-rw, c.roof, c.cabin_back + 0.25 * ws),
        p(-rw, c.roof, c.cabin_front - ws),
        p(rw, c.roof, c.cabin_front - ws),
    ];
    let darker = color.map(|v| (f32::from(v) * 0.8) as u8);
    mb.hexahedron(cabin, darker);
    // Windows: each cabin face but the roof and floor, inset to leave pillars, a little proud.
    let faces = [[3, 2, 6, 7], [1, 0, 4, 5], [0, 3, 7, 4], [2, 1, 5, 6]];
    for f in faces {
        let q = f.map(|k| cabin[k]);
        let centre = (q[0] + q[1] + q[2] + q[3]) * 0.25;
        let n = (q[1] - q[0]).cross(q[3] - q[0]).normalize_or_zero();
        let n = if n.dot(
            centre
                - to_ws(V3::new(
                    0.0,
                    c.hood_top,
                    0.5 * (c.cabin_front + c.cabin_back),
                )),
        ) < 0.0
        {
            -n
        } else {
            n
        };
        let inset = q.map(|v| centre + (v - centre) * 0.84 + n * 0.015);
        mb.quad(inset, n, GLASS);
    }
    // Lights on the nose and the tail.
    let braking = controls.brake > 0.05 || controls.handbrake;
    let tail = if braking {
        [255, 40, 30]
    } else {
        [110, 12, 12]
    };
    let lh = 0.07;
    for x in [-0.68 * hw, 0.68 * hw] {
        let y = 0.5 * (c.bottom + nose) + 0.05;
        let front = [
            p(x - 0.16, y - lh, c.front + 0.01),
            p(x + 0.16, y - lh, c.front + 0.01),
            p(x + 0.16, y + lh, c.front + 0.01),
            p(x - 0.16, y + lh, c.front + 0.01),
        ];
        mb.quad_colored(front, [[255, 250, 215, 255]; 4]);
        let y = c.bottom + 0.72 * (c.hood_top - c.bottom);
        let back = [
            p(x + 0.18, y - lh, c.back - 0.01),
            p(x - 0.18, y - lh, c.back - 0.01),
            p(x - 0.18, y + lh, c.back - 0.01),
            p(x + 0.18, y + lh, c.back - 0.01),
        ];
        let col = [tail[0], tail[1], tail[2], 255];
        mb.quad_colored(back, [col; 4]);
        if controls.reverse {
            let xr = x * 0.55;
            let rev = [
                p(xr + 0.06, y - lh, c.back - 0.012),
                p(xr - 0.06, y - lh, c.back - 0.012),
                p(xr - 0.06, y + lh, c.back - 0.012),
                p(xr + 0.06, y + lh, c.back - 0.012),
            ];
            mb.quad_colored(rev, [[250, 250, 250, 255]; 4]);
        }
    }
    // Wheels where the last step put them, carried along the drawn pose.
    let body = vehicle.body();
    let inv = body.orientation.conjugate();
    for (i, w) in vehicle.telemetry().iter().enumerate() {
        let c_vs = if w.center_ws == V3::ZERO {
            s.mount_vs(i) - V3::Y * s.suspension.suspension_rest_length
        } else {
            inv.rotate(w.center_ws - body.position_ws)
        };
        let spin = vehicle.state().wheels[i].spin;
        mb.wheel(pose, c_vs, s.body.wheel_radius, w.steer, spin);
    }
    // A soft shadow under the body.
    if mb.alpha == 255 {
        let corners = [(hw, c.back), (-hw, c.back), (-hw, c.front), (hw, c.front)];
        let q = corners.map(|(x, z)| {
            let w = to_ws(V3::new(x * 1.05, 0.0, z * 1.02));
            // The surface under the car (the road under a bridge, not the deck above it).
            let h = wallwheel::surface_below(
                ground,
                f64::from(w.x),
                f64::from(w.y) + 1.5,
                f64::from(w.z),
            )
            .map_or(w.y - 0.4, |g| g.point_ws.y as f32);
            vec3(w.x, h + 0.04, w.z)
        });
        mb.quad_colored(q, [[0, 0, 0, 90]; 4]);
    }
}

/// Draw all cars, and the ghost (translucent) if there is one.
pub fn cars<G: Ground + ?Sized>(
    cars: &[Car],
    poses: &[Pose],
    ghost: Option<(&Vehicle, Pose)>,
    ground: &G,
) {
    let mut mb = MeshBuilder::default();
    for (c, p) in cars.iter().zip(poses) {
        car(&mut mb, &c.vehicle, &c.controls, c.color, p, ground);
    }
    if let Some((v, pose)) = ghost {
        mb.alpha = 90;
        car(
            &mut mb,
            v,
            &Controls::default(),
            [230, 235, 255],
            &pose,
            ground,
        );
    }
    for m in mb.finish() {
        draw_mesh(&m);
    }
}

/// The track's props where the race's Rapier world has them: each cone a six-sided orange
/// pyramid on a square dark base, with a white band.
pub fn props(race: &race::Race) {
    let mut mb = MeshBuilder::default();
    let (h, r) = (
        race::world::CONE_HEIGHT as f32,
        race::world::CONE_RADIUS as f32,
    );
    for i in 0..race.track.props.len() {
        let Some((base, q)) = race.world.prop_pose(i) else {
            continue;
        };
        let at = |x: f32, y: f32, z: f32| {
            v3(base + q.rotate(V3::new(f64::from(x), f64::from(y), f64::from(z))))
        };
        let up = v3(q.rotate(V3::Y));
        let (b, t) = (1.25 * r, 0.03);
        mb.hexahedron(
            [
                at(-b, 0.0, -b),
                at(b, 0.0, -b),
                at(b, 0.0, b),
                at(-b, 0.0, b),
                at(-b, t, -b),
                at(b, t, -b),
                at(b, t, b),
                at(-b, t, b),
            ],
            [40, 40, 40],
        );
        const SIDES: usize = 6;
        let ring = |k: usize, y: f32| {
            let a = k as f32 / SIDES as f32 * std::f32::consts::TAU;
            let rr = r * (1.0 - y / h);
            at(rr * a.cos(), y, rr * a.sin())
        };
        let tip = at(0.0, h, 0.0);
        let centre = at(0.0, 0.0, 0.0);
        for k in 0..SIDES {
            let bands = [
                (t, 0.4 * h, [255, 110, 20]),
                (0.4 * h, 0.6 * h, [245, 245, 245]),
            ];
            for (y0, y1, rgb) in bands {
                let q4 = [ring(k, y0), ring(k + 1, y0), ring(k + 1, y1), ring(k, y1)];
                let mid = (q4[0] + q4[1]) * 0.5 - centre;
                mb.quad(q4, mid + up * 0.3 * mid.length(), rgb);
            }
            let (a, c) = (ring(k, 0.6 * h), ring(k + 1, 0.6 * h));
            let mid = (a + c) * 0.5 - centre;
            mb.tri([a, c, tip], mid + up * 0.3 * mid.length(), [255, 110, 20]);
        }
    }
    for m in mb.finish() {
        draw_mesh(&m);
    }
}

/// Skid marks as dark strips on the road, fading with age.
pub fn skids(skids: &SkidMarks, now: f64) {
    let mut mb = MeshBuilder::default();
    for m in &skids.marks {
        let a = m.opacity(now);
        if a <= 0.0 {
            continue;
        }
        let n = m.normal_ws;
        let along = m.to_ws - m.from_ws;
        let side = n.cross(along).normalize_or_zero() * 0.11;
        let lift = n * 0.07;
        let (p, q) = (m.from_ws + lift, m.to_ws + lift);
        let col = [20, 20, 20, (200.0 * a) as u8];
        mb.quad_colored(
            [v3(p - side), v3(p + side), v3(q + side), v3(q - side)],
            [col; 4],
        );
    }
    for m in mb.finish() {
        draw_mesh(&m);
    }
}

/// A deterministic pseudo-random number in [0, 1) from an integer.
fn hash01(k: u64) -> f64 {
    let mut x = k.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    x ^= x >> 29;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 32;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

/// Trees, a grandstand along the main straight and a ring of distant hills under the sky.
pub fn decorations(mb: &mut MeshBuilder, track: &Track) {
    let g = &track.ground.terrain;
    let (x0, z0, x1, z1) = g.bounds();
    let clear = |p: P2| {
        let pr = track.project(p, None);
        let road = track.sample(pr.index);
        let side = if pr.lateral >= 0.0 { 0 } else { 1 };
        pr.lateral.abs() > road.barrier[side] + 4.0
    };
    // Lines of sight of the TV cameras to the road they watch (every 4 m of it).
    let sights: Vec<(P2, P2, f32, f32)> = crate::camera::tv_spots(track)
        .iter()
        .flat_map(|t| {
            let cam = P2::new(f64::from(t.pos.x), f64::from(t.pos.z));
            let n = ((t.s1 - t.s0) / 4.0) as usize;
            (0..=n).map(move |j| (cam, t.s0 + 4.0 * j as f64, t.pos.y))
        })
        .map(|(cam, s, y)| {
            let (c, _) = track.point_at(s);
            let h = if track.layered() {
                track.sample(track.index_at(s)).height
            } else {
                g.sample(c.x, c.z).map_or(0.0, |s| s.height)
            } as f32;
            (cam, c, y, h + 0.8)
        })
        .collect();
    // Whether a tree at `p` (radius `r`, height `h` above `base`) cuts one of those lines.
    let blocks = |p: P2, r: f64, base: f32, h: f32| {
        sights.iter().any(|&(cam, road, y_cam, y_road)| {
            let ab = road.minus(cam);
            let t = (p.minus(cam).dot(ab) / ab.dot(ab).max(1e-9)).clamp(0.0, 1.0);
            let d = p.minus(cam.plus(ab.scale(t))).length();
            let y = y_cam + (y_road - y_cam) * t as f32;
            d < r + 0.5 && y < base + h
        })
    };
    let mut placed = 0;
    for k in 0..4000u64 {
        if placed >= 260 {
            break;
        }
        let p = P2::new(
            x0 + 4.0 + hash01(2 * k) * (x1 - x0 - 8.0),
            z0 + 4.0 + hash01(2 * k + 1) * (z1 - z0 - 8.0),
        );
        if !clear(p) {
            continue;
        }
        let Some(gs) = g.sample(p.x, p.z) else {
            continue;
        };
        let base = vec3(p.x as f32, gs.height as f32, p.z as f32);
        let h = 5.0 + 4.0 * hash01(9000 + k) as f32;
        let r = 1.4 + 0.8 * hash01(7000 + k) as f32;
        if blocks(p, f64::from(r), base.y, h) {
            continue;
        }
        placed += 1;
        tree(mb, base, h, r);
    }
    // Grandstand on the outside of the main straight (right of the start line).
    let s0 = track.samples[0];
    for step in 0..5 {
        for seg in -12..12 {
            let (c, t) = track.point_at(seg as f64 * 3.0);
            let l = t.left();
            let d = s0.barrier[1] + 3.0 + step as f64 * 1.2;
            let a = c.plus(l.scale(-d));
            let b = track.point_at(seg as f64 * 3.0 + 3.0).0.plus(l.scale(-d));
            let h = g.sample(a.x, a.z).map_or(0.0, |s| s.height) as f32;
            let y = h + 0.6 * (step + 1) as f32;
            let out = l.scale(-1.2);
            let rgb = if (seg + step) % 2 == 0 {
                [90, 100, 140]
            } else {
                [110, 120, 160]
            };
            let (ax, az, bx, bz) = (a.x as f32, a.z as f32, b.x as f32, b.z as f32);
            let (ox, oz) = (out.x as f32, out.z as f32);
            mb.quad(
                [
                    vec3(ax, y, az),
                    vec3(bx, y, bz),
                    vec3(bx + ox, y, bz + oz),
                    vec3(ax + ox, y, az + oz),
                ],
                Vec3::Y,
                rgb,
            );
            mb.quad(
                [
                    vec3(ax, h - 0.5, az),
                    vec3(bx, h - 0.5, bz),
                    vec3(bx, y, bz),
                    vec3(ax, y, az),
                ],
                vec3(l.x as f32, 0.0, l.z as f32),
                [150, 150, 150],
            );
        }
    }
    // Distant hills: a ring of slopes beyond the terrain, under a hazy sky.
    let cx = (0.5 * (x0 + x1)) as f32;
    let cz = (0.5 * (z0 + z1)) as f32;
    let r0 = 0.5 * ((x1 - x0).max(z1 - z0)) as f32 * 1.35;
    let n = 64;
    for k in 0..n {
        let a0 = k as f32 / n as f32 * std::f32::consts::TAU;
        let a1 = (k + 1) as f32 / n as f32 * std::f32::consts::TAU;
        let h0 = 25.0 + 35.0 * hash01(500 + k as u64) as f32;
        let h1 = 25.0 + 35.0 * hash01(500 + ((k + 1) % n) as u64) as f32;
        let p = |a: f32, r: f32, y: f32| vec3(cx + r * a.cos(), y, cz + r * a.sin());
        let base = [88, 120, 80];
        let top = [120, 150, 120];
        let c = |rgb: [u8; 3]| [rgb[0], rgb[1], rgb[2], 255];
        mb.quad_colored(
            [
                p(a0, r0 * 0.7, -8.0),
                p(a1, r0 * 0.7, -8.0),
                p(a1, r0, h1),
                p(a0, r0, h0),
            ],
            [c(base), c(base), c(top), c(top)],
        );
    }
}

fn tree(mb: &mut MeshBuilder, base: Vec3, height: f32, radius: f32) {
    let trunk = 0.25;
    let sides = 6;
    let ring = |k: usize, r: f32, y: f32| {
        let a = k as f32 / sides as f32 * std::f32::consts::TAU;
        base + vec3(r * a.cos(), y, r * a.sin())
    };
    for k in 0..sides {
        let (a, b) = (ring(k, trunk, 0.0), ring(k + 1, trunk, 0.0));
        let (c, d) = (
            ring(k + 1, trunk, 0.35 * height),
            ring(k, trunk, 0.35 * height),
        );
        let n = (a + b) * 0.5 - base;
        mb.quad([a, b, c, d], vec3(n.x, 0.0, n.z), [100, 70, 40]);
        // Two stacked cones of foliage.
        for (y0, y1, r) in [(0.3, 0.75, radius), (0.6, 1.0, 0.7 * radius)] {
            let (a, b) = (ring(k, r, y0 * height), ring(k + 1, r, y0 * height));
            let tip = base + vec3(0.0, y1 * height, 0.0);
            let n = (a + b) * 0.5 - base;
            mb.quad([a, b, tip, tip], vec3(n.x, r * 0.6, n.z), [40, 105, 45]);
        }
    }
}

/// One puff of tyre smoke.
#[derive(Clone, Copy, Debug)]
struct Puff {
    pos: Vec3,
    vel: Vec3,
    age: f32,
    life: f32,
}

/// Smoke from sliding wheels: puffs laid at the contact points of wheels that slide fast,
/// rising, spreading and fading over a second or two. Only looks: nothing here touches the
/// race.
#[derive(Clone, Debug, Default)]
pub struct Smoke {
    puffs: Vec<Puff>,
    /// Puffs owed per wheel (fractions carry over between frames).
    owed: Vec<[f32; 4]>,
    count: u64,
}

/// Most puffs alive at once.
const MAX_PUFFS: usize = 600;

impl Smoke {
    pub fn update(&mut self, race: &race::Race, dt: f64) {
        let dt = dt.clamp(0.0, 0.1) as f32;
        for p in &mut self.puffs {
            p.age += dt;
            p.pos += p.vel * dt;
            p.vel *= 1.0 - 1.5 * dt;
            p.vel.y += 0.6 * dt;
        }
        self.puffs.retain(|p| p.age < p.life);
        self.owed.resize(race.cars.len(), [0.0; 4]);
        for (car, owed) in race.cars.iter().zip(&mut self.owed) {
            let v = car.vehicle.body().velocity_ws;
            for (w, o) in car.vehicle.telemetry().iter().zip(owed.iter_mut()) {
                // How fast the tyre scrubs over the ground: sideways slip of a sliding wheel.
                let slip = if w.in_contact && w.sliding {
                    (v.length() * libm::fabs(libm::sin(w.slip_angle))) as f32
                } else {
                    0.0
                };
                if slip < 2.0 {
                    *o = 0.0;
                    continue;
                }
                *o += dt * (slip * 2.0).min(25.0);
                while *o >= 1.0 && self.puffs.len() < MAX_PUFFS {
                    *o -= 1.0;
                    self.count += 1;
                    let j = |k: u64| hash01(self.count * 7 + k) as f32 - 0.5;
                    self.puffs.push(Puff {
                        pos: v3(w.contact_point_ws) + vec3(j(1), 0.15, j(2)) * 0.4,
                        vel: v3(v) * 0.25 + vec3(j(3), 0.8 + j(4), j(5)),
                        age: 0.0,
                        life: 1.2 + 0.8 * hash01(self.count * 7 + 6) as f32,
                    });
                }
            }
        }
    }

    /// Draw the puffs as soft squares facing the camera at `eye`.
    pub fn draw(&self, eye: Vec3) {
        let mut mb = MeshBuilder::default();
        for p in &self.puffs {
            let t = p.age / p.life;
            let size = 0.3 + 1.1 * t;
            let alpha = (70.0 * (1.0 - t) * (t * 8.0).min(1.0)) as u8;
            let to_eye = (eye - p.pos).normalize_or_zero();
            let right = to_eye.cross(Vec3::Y).normalize_or_zero() * size;
            let up = right.cross(to_eye).normalize_or_zero() * size;
            let c = [215, 215, 215, alpha];
            mb.quad_colored(
                [
                    p.pos - right - up,
                    p.pos + right - up,
                    p.pos + right + up,
                    p.pos - right + up,
                ],
                [c; 4],
            );
        }
        for m in mb.finish() {
            draw_mesh(&m);
        }
    }

    pub fn len(&self) -> usize {
        self.puffs.len()
    }
}
