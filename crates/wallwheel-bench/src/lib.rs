//! The benchmark scene of issue 5, shared by every engine: wallwheel (each model), rapier3d's
//! `DynamicRayCastVehicleController` (feature `rapier`) and Bullet's `btRaycastVehicle` (the C++
//! harness in `bullet/`, which reproduces the numbers below).
//!
//! - ground: flat (the plane y = 0) or a heightfield of gentle hills,
//!   `y = A sin(2πx/λ) cos(2πz/λ)` with A = [`HILL_HEIGHT`], λ = [`HILL_WAVELENGTH`], sampled every
//!   [`CELL`] m over the cars' area plus [`MARGIN`];
//! - N cars on a square grid [`SPACING`] m apart, all facing +Z and at rest; all drive the same
//!   manoeuvre (2 s straight, then a circle), so neighbours never touch;
//! - the car: [`wallwheel::VehicleSettings::bench_box`], a 1500 kg box 4.5 × 1.8 × 1.4 m on four
//!   wheels of radius 0.33 m;
//! - controls: throttle [`THROTTLE`] all the time, steering 0 then [`STEER`] rad from t = 2 s;
//! - dt = 1/60 s, [`WARMUP`] steps, then the measured steps (600 unless a budget says fewer).

#[cfg(feature = "rapier")]
pub mod rapier_peer;

use wallwheel::Placement;
use wallwheel::{
    Controls, Fleet, Heightfield, Mesh, Model, Plane, Surface, Terrain, Vehicle, VehicleSettings,
};

/// Step (s).
pub const DT: f64 = 1.0 / 60.0;
/// Warm-up steps before the measured ones.
pub const WARMUP: usize = 60;
/// Measured steps.
pub const STEPS: usize = 600;
/// Throttle, [0, 1]; with the bench box's 5 kN engine force this is 2.5 kN at the rear wheels.
pub const THROTTLE: f64 = 0.5;
/// Steering angle from [`STEER_TIME`] on (rad, + left).
pub const STEER: f64 = 0.3;
/// When the steering starts (s after the first warm-up step).
pub const STEER_TIME: f64 = 2.0;
/// Distance between neighbouring cars' start points (m). Every car drives the same manoeuvre
/// (within 20 m of its start), so neighbours stay about this far apart: 20 m keeps the 4.5 m
/// boxes clear of each other and the N = 65,536 heightfield within 4000 cells a side.
pub const SPACING: f64 = 20.0;
/// Heightfield: hill amplitude (m), wavelength (m), grid cell (m), margin around the cars (m).
pub const HILL_HEIGHT: f64 = 0.25;
pub const HILL_WAVELENGTH: f64 = 40.0;
pub const CELL: f64 = 2.0;
pub const MARGIN: f64 = 60.0;

/// The two grounds of the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneKind {
    Flat,
    Heightfield,
    /// The heightfield's hills as a triangle mesh (`ground::Mesh`, parry's BVH), the same
    /// triangles: what a mesh track costs against the same heightfield.
    Mesh,
    /// The same hills as a mesh of at least [`MESH_1M_TRIANGLES`] triangles (finer cells over
    /// the same square): what a wheel query on a large mesh costs.
    Mesh1M,
    /// The same hills as a heightfield on the cells of [`SceneKind::Mesh1M`], the same
    /// triangles: the heightfield that a 1 M-triangle mesh is measured against like for like.
    Heightfield1M,
}

/// The least triangle count of [`SceneKind::Mesh1M`].
pub const MESH_1M_TRIANGLES: usize = 1_000_000;

impl SceneKind {
    pub fn name(self) -> &'static str {
        match self {
            SceneKind::Flat => "flat",
            SceneKind::Heightfield => "heightfield",
            SceneKind::Mesh => "mesh",
            SceneKind::Mesh1M => "mesh-1m",
            SceneKind::Heightfield1M => "heightfield-1m",
        }
    }
    pub fn from_name(s: &str) -> Option<SceneKind> {
        match s {
            "flat" => Some(SceneKind::Flat),
            "heightfield" | "hf" => Some(SceneKind::Heightfield),
            "mesh" => Some(SceneKind::Mesh),
            "mesh-1m" => Some(SceneKind::Mesh1M),
            "heightfield-1m" | "hf-1m" => Some(SceneKind::Heightfield1M),
            _ => None,
        }
    }
}

/// Cars per row of the start grid for N cars.
pub fn columns(n: usize) -> usize {
    let mut c = 1;
    while c * c < n {
        c += 1;
    }
    c
}

/// Start point (x, z) of car `i` of `n` (m); the grid is centred on the origin.
pub fn start(i: usize, n: usize) -> (f64, f64) {
    let c = columns(n);
    let half = 0.5 * (c - 1) as f64 * SPACING;
    (
        (i % c) as f64 * SPACING - half,
        (i / c) as f64 * SPACING - half,
    )
}

/// Height of the hills (m) at (x, z).
pub fn hill(x: f64, z: f64) -> f64 {
    let k = 2.0 * core::f64::consts::PI / HILL_WAVELENGTH;
    HILL_HEIGHT * libm::sin(k * x) * libm::cos(k * z)
}

/// The heightfield grid for N cars: (vertices per side, origin) with square cells of [`CELL`].
pub fn grid(n: usize) -> (usize, f64) {
    let c = columns(n);
    let size = (c - 1) as f64 * SPACING + 2.0 * MARGIN;
    let cells = libm::ceil(size / CELL) as usize;
    (cells + 1, -0.5 * cells as f64 * CELL)
}

/// The hills for N cars on cells of `cell` m over the square of [`grid`].
fn hills(n: usize, cells: usize) -> Heightfield {
    let (v, o) = grid(n);
    let cell = (v - 1) as f64 * CELL / cells as f64;
    Heightfield::from_fn(cells + 1, cells + 1, cell, (o, o), hill, |_, _| {
        Surface::ASPHALT
    })
    .expect("benchmark grid within limits")
}

/// Cells a side of the 1 M-triangle scenes: two triangles a cell, the least that give a million.
fn fine_cells() -> usize {
    libm::ceil(libm::sqrt(MESH_1M_TRIANGLES as f64 / 2.0)) as usize
}

/// The ground for N cars.
pub fn ground(kind: SceneKind, n: usize) -> Terrain {
    let cells = grid(n).0 - 1;
    let mesh = |h: &Heightfield| Mesh::from_heightfield(h).expect("benchmark mesh is valid");
    // The hills on the 1 M-triangle scenes' cells (at least as fine as the heightfield's).
    let fine = || hills(n, cells.max(fine_cells()));
    match kind {
        SceneKind::Flat => Terrain::Plane(Plane::flat()),
        SceneKind::Heightfield => Terrain::Heightfield(hills(n, cells)),
        SceneKind::Mesh => Terrain::Mesh(mesh(&hills(n, cells))),
        SceneKind::Mesh1M => Terrain::Mesh(mesh(&fine())),
        SceneKind::Heightfield1M => Terrain::Heightfield(fine()),
    }
}

/// The controls at step `k` (counted from the first warm-up step).
pub fn controls(k: usize) -> Controls {
    Controls {
        throttle: THROTTLE,
        steer: if k as f64 * DT >= STEER_TIME - 1e-9 {
            STEER
        } else {
            0.0
        },
        ..Default::default()
    }
}

/// The wallwheel fleet of the scene: N bench boxes of `model`, placed at rest.
pub fn fleet(model: Model, ground: &Terrain, n: usize) -> Fleet {
    let mut f = Fleet::new();
    for i in 0..n {
        let mut car = Vehicle::new(VehicleSettings::bench_box(), model).expect("valid preset");
        let (x, z) = start(i, n);
        car.place(ground, Placement::at(x, z))
            .expect("ground under every car");
        f.push(car);
    }
    f
}

#[inline(always)]
fn run_steps(fleet: &mut Fleet, ground: &Terrain, first: usize, steps: usize) {
    for k in first..first + steps {
        fleet
            .step_uniform(ground, &controls(k), DT)
            .expect("valid benchmark inputs");
    }
}

#[inline(always)]
fn run_steps_serial(fleet: &mut Fleet, ground: &Terrain, first: usize, steps: usize) {
    let mut c = vec![controls(0); fleet.len()];
    for k in first..first + steps {
        c.iter_mut().for_each(|x| *x = controls(k));
        fleet
            .step_serial(ground, &c, DT)
            .expect("valid benchmark inputs");
    }
}

/// The warm-up: the steps before the measured ones, kept out of callgrind's count.
#[inline(never)]
pub fn warm_up(fleet: &mut Fleet, ground: &Terrain) {
    run_steps(fleet, ground, 0, WARMUP);
}

/// Step the fleet `steps` times from step index `first` on the current rayon pool: the measured
/// loop. Not inlined, so that callgrind counts exactly this (`--toggle-collect=*measured_steps*`).
#[inline(never)]
pub fn measured_steps(fleet: &mut Fleet, ground: &Terrain, first: usize, steps: usize) {
    run_steps(fleet, ground, first, steps);
}

/// [`warm_up`] with the fleet's serial step.
#[inline(never)]
pub fn warm_up_serial(fleet: &mut Fleet, ground: &Terrain) {
    run_steps_serial(fleet, ground, 0, WARMUP);
}

/// [`measured_steps`] on the calling thread only (the fleet's serial step, no thread pool).
#[inline(never)]
pub fn measured_steps_serial(fleet: &mut Fleet, ground: &Terrain, first: usize, steps: usize) {
    run_steps_serial(fleet, ground, first, steps);
}

/// Whether every car is still on the ground's area and upright, and how far the farthest one
/// went from its start (m): the check that the run was the scene and not a crash.
pub fn sanity(fleet: &Fleet, n: usize) -> (bool, f64) {
    let mut ok = true;
    let mut far: f64 = 0.0;
    for (i, car) in fleet.vehicles().iter().enumerate() {
        let b = car.body();
        let (x, z) = start(i, n);
        let d = libm::sqrt((b.position_ws.x - x).powi(2) + (b.position_ws.z - z).powi(2));
        far = far.max(d);
        let up = b.orientation.rotate(wallwheel::Vec3::Y);
        ok &= up.y > 0.5 && b.position_ws.y.is_finite();
    }
    (ok, far)
}

/// The models benchmarked: the dynamic ones and the kinematic baselines.
pub const MODELS: [Model; 5] = Model::ALL;

#[cfg(test)]
mod tests {
    use super::*;

    /// The scene's promise: 16 cars driving the whole run (every model) stay on the ground,
    /// upright, and never touch each other, so a peer engine with car-car collisions
    /// simulates the same thing.
    #[test]
    fn cars_stay_apart_upright_and_on_the_heightfield() {
        let n = 16;
        let g = ground(SceneKind::Heightfield, n);
        for model in MODELS {
            let mut f = fleet(model, &g, n);
            let mut closest = f64::INFINITY;
            for k in 0..WARMUP + STEPS {
                f.step_uniform(&g, &controls(k), DT).unwrap();
                if k % 60 == 0 {
                    let cars = f.vehicles();
                    for a in 0..n {
                        for b in a + 1..n {
                            let d = cars[a].body().position_ws - cars[b].body().position_ws;
                            closest = closest.min(libm::sqrt(d.x * d.x + d.z * d.z));
                        }
                    }
                }
            }
            let (ok, far) = sanity(&f, n);
            assert!(ok, "{model:?}: a car left the ground or turned over");
            assert!(far > 5.0, "{model:?}: the cars did not drive ({far} m)");
            // Two 4.5 × 1.8 m boxes can touch only with centres closer than ~4.9 m.
            assert!(closest > 6.0, "{model:?}: two cars came within {closest} m");
        }
    }

    /// The mesh scenes are the heightfield's hills: the `mesh` scene's triangles are the
    /// heightfield's own, so the cars drive the same (both grounds answer with the same exact
    /// sphere–triangle test), and `mesh-1m` has its million triangles, those of the
    /// `heightfield-1m` scene.
    #[test]
    fn the_mesh_scenes_are_the_heightfields_hills() {
        let n = 4;
        let Terrain::Heightfield(h) = ground(SceneKind::Heightfield, n) else {
            panic!("the heightfield scene is a heightfield")
        };
        let Terrain::Mesh(m) = ground(SceneKind::Mesh, n) else {
            panic!("the mesh scene is a mesh")
        };
        assert_eq!(m.triangle_count(), 2 * (h.nx - 1) * (h.nz - 1));
        let Terrain::Mesh(big) = ground(SceneKind::Mesh1M, n) else {
            panic!("the mesh-1m scene is a mesh")
        };
        assert!(big.triangle_count() >= MESH_1M_TRIANGLES);
        let Terrain::Heightfield(fine) = ground(SceneKind::Heightfield1M, n) else {
            panic!("the heightfield-1m scene is a heightfield")
        };
        assert_eq!(big.triangle_count(), 2 * (fine.nx - 1) * (fine.nz - 1));
        for (h, m) in [
            (Terrain::Heightfield(h), Terrain::Mesh(m)),
            (Terrain::Heightfield(fine), Terrain::Mesh(big)),
        ] {
            let (mut fh, mut fm) = (fleet(Model::Default, &h, n), fleet(Model::Default, &m, n));
            for k in 0..WARMUP + 120 {
                fh.step_uniform(&h, &controls(k), DT).unwrap();
                fm.step_uniform(&m, &controls(k), DT).unwrap();
            }
            for (a, b) in fh.vehicles().iter().zip(fm.vehicles()) {
                let d = (a.body().position_ws - b.body().position_ws).length();
                assert!(d < 1e-6, "the mesh's car is {d} m from the heightfield's");
            }
            let (ok, far) = sanity(&fm, n);
            assert!(
                ok && far > 2.0,
                "on the mesh: upright and on the ground {ok}, drove {far} m"
            );
        }
    }

    #[test]
    fn steering_starts_at_two_seconds_and_the_grid_is_centred() {
        assert_eq!(controls(119).steer, 0.0);
        assert_eq!(controls(120).steer, STEER);
        assert_eq!(columns(256), 16);
        assert_eq!(columns(257), 17);
        let (x0, z0) = start(0, 256);
        let (x1, z1) = start(255, 256);
        assert_eq!((x0 + x1, z0 + z1), (0.0, 0.0));
    }
}
