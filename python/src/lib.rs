//! `wallwheel._wallwheel`: the Python extension module. A thin layer over the library's public
//! API (and the `race` crate's environment): argument checking with errors that name the
//! argument, NumPy conversion, and releasing the GIL around parallel work. No physics here.
//!
//! Errors: a wrong type or dtype is a `TypeError`; a wrong shape, a NaN, an out-of-range or
//! unknown value is a `ValueError`; both name the argument. A missing file is
//! `FileNotFoundError`.

use numpy::ndarray::{Array1, Array2};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyReadonlyArray2,
    PyReadwriteArray1, PyReadwriteArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyFileNotFoundError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use race::env::{Action, EnvConfig, StepOut, VecEnv};
use wallwheel::scenario::{csv_header, Sample, Scenario};
use wallwheel::{
    Controls, Fleet as RsFleet, Ground as RsGround, Heightfield as RsHeightfield, Model, Placement,
    Plane, Surface, SurfaceKind, Terrain, Vehicle as RsVehicle, VehicleSettings, VehicleState,
    WheelTelemetry, World, HASH_SEED, STANDARD_GRAVITY,
};

fn value_error(name: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("`{name}`: {message}"))
}

// ---------------------------------------------------------------------------------------------
// Settings, presets, models

/// The library's presets, by name.
#[pyfunction]
fn presets() -> Vec<&'static str> {
    wallwheel::settings::PRESETS.to_vec()
}

/// The wheel models, by name.
#[pyfunction]
fn models() -> Vec<&'static str> {
    Model::ALL.iter().map(|m| m.name()).collect()
}

/// A preset's settings as a dict with the library's flat keys (units and ranges:
/// docs/scenario.md).
#[pyfunction]
fn preset<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let s = preset_settings(name, "name")?;
    settings_dict(py, &s)
}

fn preset_settings(name: &str, arg: &str) -> PyResult<VehicleSettings> {
    VehicleSettings::preset(name).ok_or_else(|| {
        value_error(
            arg,
            format!(
                "unknown preset {name:?}: one of {}",
                wallwheel::settings::PRESETS.join(", ")
            ),
        )
    })
}

fn settings_dict<'py>(py: Python<'py>, s: &VehicleSettings) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, s).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// `preset` with the keys of `settings` (a dict, or None) replacing its values; unknown keys,
/// wrong types and out-of-range values are errors naming the key.
fn build_settings(preset: &str, settings: Option<&Bound<'_, PyAny>>) -> PyResult<VehicleSettings> {
    let base = preset_settings(preset, "preset")?;
    let Some(user) = settings.filter(|s| !s.is_none()) else {
        return Ok(base);
    };
    let user = user
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("`settings`: must be a dict of setting name to value"))?;
    let serde_json::Value::Object(base_map) =
        serde_json::to_value(&base).map_err(|e| PyValueError::new_err(e.to_string()))?
    else {
        unreachable!("settings serialise to a map");
    };
    let mut merged = base_map.clone();
    for (k, v) in user.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("`settings`: keys must be strings"))?;
        if !base_map.contains_key(&key) {
            return Err(value_error(
                &format!("settings.{key}"),
                "unknown vehicle setting (see wallwheel.preset(...) for the keys)",
            ));
        }
        let value: serde_json::Value =
            pythonize::depythonize(&v).map_err(|e| value_error(&format!("settings.{key}"), e))?;
        // Check this one value's type alone, so that the error names it.
        let mut one = base_map.clone();
        one.insert(key.clone(), value.clone());
        serde_json::from_value::<VehicleSettings>(serde_json::Value::Object(one))
            .map_err(|e| value_error(&format!("settings.{key}"), e))?;
        merged.insert(key, value);
    }
    let s: VehicleSettings = serde_json::from_value(serde_json::Value::Object(merged))
        .map_err(|e| value_error("settings", e))?;
    s.validate()
        .map_err(|e| value_error(&format!("settings.{}", e.field), e))?;
    Ok(s)
}

fn parse_model(name: &str) -> PyResult<Model> {
    Model::from_name(name).ok_or_else(|| {
        value_error(
            "model",
            format!(
                "unknown model {name:?}: one of {}",
                Model::ALL.map(|m| m.name()).join(", ")
            ),
        )
    })
}

fn parse_surface(name: &str, friction: Option<f64>) -> PyResult<Surface> {
    let kind: SurfaceKind = serde_json::from_value(serde_json::Value::String(name.into()))
        .map_err(|_| {
            value_error(
                "surface",
                format!(
                    "unknown surface {name:?}: one of asphalt, concrete, gravel, grass, sand, ice"
                ),
            )
        })?;
    let mut s = kind.surface();
    if let Some(f) = friction {
        if !(f.is_finite() && f >= 0.0) {
            return Err(value_error(
                "friction",
                format!("{f}: must be finite and >= 0"),
            ));
        }
        s.friction = f;
    }
    Ok(s)
}

fn check_gravity(g: f64) -> PyResult<f64> {
    if g.is_finite() && (0.0..=100.0).contains(&g) {
        Ok(g)
    } else {
        Err(value_error(
            "gravity",
            format!("{g}: must be in [0, 100] (m/s²)"),
        ))
    }
}

// ---------------------------------------------------------------------------------------------
// Grounds

/// A static ground and the gravity of its world. Build one with `Ground.plane(...)` or
/// `Ground.heightfield(...)`; a mesh ground (from a file) joins them with the open-world work,
/// as one more `Terrain` of the library and one more constructor here.
#[pyclass(frozen, module = "wallwheel")]
struct Ground {
    world: World<Terrain>,
}

#[pymethods]
impl Ground {
    /// An infinite plane through the origin, tilted by `slope` rad (in [0, pi/2)) so that
    /// downhill is world +X; `surface` by name, `friction` (>= 0) overriding its typical
    /// coefficient; `gravity` (m/s², [0, 100]) along world −Y.
    #[staticmethod]
    #[pyo3(signature = (slope=0.0, surface="asphalt", friction=None, gravity=STANDARD_GRAVITY))]
    fn plane(slope: f64, surface: &str, friction: Option<f64>, gravity: f64) -> PyResult<Ground> {
        if !(slope.is_finite() && (0.0..core::f64::consts::FRAC_PI_2).contains(&slope)) {
            return Err(value_error(
                "slope",
                format!("{slope}: must be in [0, pi/2) (rad)"),
            ));
        }
        let surface = parse_surface(surface, friction)?;
        Ok(Ground {
            world: World {
                ground: Terrain::Plane(Plane::new(slope, surface)),
                gravity: check_gravity(gravity)?,
            },
        })
    }

    /// A heightfield from a 2-D array `heights[j, i]` (m, world Y) of vertex `(i, j)` at world
    /// `(origin[0] + i·cell, origin[1] + j·cell)`: rows along +Z, columns along +X, at least
    /// 2 × 2; `cell` (m) > 0. One `surface` for every cell. Outside it there is no ground.
    #[staticmethod]
    #[pyo3(signature = (heights, cell, origin=(0.0, 0.0), surface="asphalt", friction=None, gravity=STANDARD_GRAVITY))]
    fn heightfield(
        heights: PyReadonlyArray2<'_, f64>,
        cell: f64,
        origin: (f64, f64),
        surface: &str,
        friction: Option<f64>,
        gravity: f64,
    ) -> PyResult<Ground> {
        let shape = heights.shape();
        let (nz, nx) = (shape[0], shape[1]);
        if nx < 2 || nz < 2 || nx.saturating_mul(nz) > 16_000_000 {
            return Err(value_error(
                "heights",
                format!("shape ({nz}, {nx}): needs at least (2, 2) and at most 16e6 vertices"),
            ));
        }
        if !(cell.is_finite() && cell > 0.0) {
            return Err(value_error(
                "cell",
                format!("{cell}: must be finite and > 0 (m)"),
            ));
        }
        if !(origin.0.is_finite() && origin.1.is_finite()) {
            return Err(value_error(
                "origin",
                format!("{origin:?}: must be finite (m)"),
            ));
        }
        let a = heights.as_array();
        let mut h = Vec::with_capacity(nx * nz);
        for ((j, i), v) in a.indexed_iter() {
            if !v.is_finite() {
                return Err(value_error(
                    "heights",
                    format!("heights[{j}, {i}] = {v}: must be finite"),
                ));
            }
            h.push(*v);
        }
        let surface = parse_surface(surface, friction)?;
        let field = RsHeightfield {
            nx,
            nz,
            cell,
            origin_x: origin.0,
            origin_z: origin.1,
            heights: h,
            surfaces: vec![surface],
            surface_map: vec![0; (nx - 1) * (nz - 1)],
        };
        Ok(Ground {
            world: World {
                ground: Terrain::Heightfield(field),
                gravity: check_gravity(gravity)?,
            },
        })
    }

    /// Gravity along world −Y (m/s²).
    #[getter]
    fn gravity(&self) -> f64 {
        self.world.gravity
    }

    /// The ground under world `(x, z)` (m): `(height (m), normal (3,), surface name, friction)`,
    /// or None where there is no ground.
    fn sample<'py>(
        &self,
        py: Python<'py>,
        x: f64,
        z: f64,
    ) -> Option<(f64, Bound<'py, PyArray1<f64>>, String, f64)> {
        let g = self.world.ground.sample(x, z)?;
        Some((
            g.height,
            g.normal_ws.to_array().to_vec().into_pyarray(py),
            surface_name(g.surface.kind),
            g.surface.friction,
        ))
    }

    fn __repr__(&self) -> String {
        match &self.world.ground {
            Terrain::Plane(p) => format!(
                "Ground.plane(slope={}, gravity={})",
                p.slope, self.world.gravity
            ),
            Terrain::Heightfield(h) => format!(
                "Ground.heightfield({} x {} vertices, cell={}, gravity={})",
                h.nz, h.nx, h.cell, self.world.gravity
            ),
            _ => format!("Ground(gravity={})", self.world.gravity),
        }
    }
}

fn surface_name(k: SurfaceKind) -> String {
    serde_json::to_value(k)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}

// ---------------------------------------------------------------------------------------------
// Vehicle

fn controls_from(
    throttle: f64,
    brake: f64,
    steer: f64,
    handbrake: bool,
    reverse: bool,
) -> PyResult<Controls> {
    for (name, v) in [("throttle", throttle), ("brake", brake), ("steer", steer)] {
        if !v.is_finite() {
            return Err(value_error(name, format!("{v}: must be finite")));
        }
    }
    // Controls the library adds later keep their defaults.
    #[allow(clippy::needless_update)]
    Ok(Controls {
        throttle,
        brake,
        steer,
        handbrake,
        reverse,
        ..Default::default()
    })
}

fn check_dt(dt: f64) -> PyResult<f64> {
    if dt.is_finite() && dt > 0.0 && dt <= 0.1 {
        Ok(dt)
    } else {
        Err(value_error("dt", format!("{dt}: must be in (0, 0.1] (s)")))
    }
}

fn vec3<'py>(py: Python<'py>, v: wallwheel::Vec3) -> Bound<'py, PyArray1<f64>> {
    vec![v.x, v.y, v.z].into_pyarray(py)
}

/// The state of one car as a dict of arrays (world frame, SI units).
fn state_dict<'py>(py: Python<'py>, v: &RsVehicle) -> PyResult<Bound<'py, PyDict>> {
    let b = v.body();
    let d = PyDict::new(py);
    d.set_item("position", vec3(py, b.position_ws))?;
    let q = b.orientation;
    d.set_item("orientation", vec![q.x, q.y, q.z, q.w].into_pyarray(py))?;
    d.set_item("velocity", vec3(py, b.velocity_ws))?;
    d.set_item("angular_velocity", vec3(py, b.angular_velocity_ws))?;
    d.set_item("steer", v.state().steer)?;
    d.set_item("time", v.state().time)?;
    Ok(d)
}

/// Per-wheel telemetry of one or many cars: `rows` of four wheels each.
fn telemetry_dict<'py>(
    py: Python<'py>,
    rows: &[&[WheelTelemetry; 4]],
) -> PyResult<Bound<'py, PyDict>> {
    let n = rows.len();
    let d = PyDict::new(py);
    let scalar = |f: &dyn Fn(&WheelTelemetry) -> f64| -> Array2<f64> {
        Array2::from_shape_fn((n, 4), |(i, w)| f(&rows[i][w]))
    };
    let flag = |f: &dyn Fn(&WheelTelemetry) -> bool| -> Array2<bool> {
        Array2::from_shape_fn((n, 4), |(i, w)| f(&rows[i][w]))
    };
    let vector = |f: &dyn Fn(&WheelTelemetry) -> wallwheel::Vec3| -> numpy::ndarray::Array3<f64> {
        numpy::ndarray::Array3::from_shape_fn((n, 4, 3), |(i, w, k)| f(&rows[i][w]).to_array()[k])
    };
    d.set_item("in_contact", flag(&|w| w.in_contact).into_pyarray(py))?;
    d.set_item("sliding", flag(&|w| w.sliding).into_pyarray(py))?;
    for (name, f) in [
        (
            "load",
            &(|w: &WheelTelemetry| w.load) as &dyn Fn(&WheelTelemetry) -> f64,
        ),
        ("normal_impulse", &|w| w.normal_impulse),
        ("lateral_impulse", &|w| w.lateral_impulse),
        ("longitudinal_impulse", &|w| w.longitudinal_impulse),
        ("slip_angle", &|w| w.slip_angle),
        ("grip_use", &|w| w.grip_use),
        ("steer", &|w| w.steer),
        ("suspension_length", &|w| w.suspension_length),
    ] {
        d.set_item(name, scalar(f).into_pyarray(py))?;
    }
    for (name, f) in [
        (
            "center",
            &(|w: &WheelTelemetry| w.center_ws) as &dyn Fn(&WheelTelemetry) -> wallwheel::Vec3,
        ),
        ("contact_point", &|w| w.contact_point_ws),
        ("normal", &|w| w.normal_ws),
    ] {
        d.set_item(name, vector(f).into_pyarray(py))?;
    }
    Ok(d)
}

fn hash_of(state: &VehicleState, h: &mut u64) {
    state.hash_into(h);
}

/// One car: settings, wheel model, state and last step's telemetry.
#[pyclass(module = "wallwheel")]
#[derive(Clone)]
struct Vehicle {
    inner: RsVehicle,
}

#[pymethods]
impl Vehicle {
    /// A car from a preset (see `presets()`), its settings overridden by the keys of
    /// `settings` (flat keys, as `preset(name)` gives them), with the wheel `model`.
    #[new]
    #[pyo3(signature = (preset="bmw320i", model="default", settings=None))]
    fn new(preset: &str, model: &str, settings: Option<&Bound<'_, PyAny>>) -> PyResult<Vehicle> {
        let s = build_settings(preset, settings)?;
        let m = parse_model(model)?;
        let inner =
            RsVehicle::new(s, m).map_err(|e| value_error(&format!("settings.{}", e.field), e))?;
        Ok(Vehicle { inner })
    }

    /// Put the car at rest-equilibrium on `ground` under world `(x, z)` (m), facing `heading`
    /// (rad about +Y, 0 = +Z, pi/2 = +X), moving forward at `speed` (m/s).
    #[pyo3(signature = (ground, x=0.0, z=0.0, heading=0.0, speed=0.0))]
    fn place(&mut self, ground: &Ground, x: f64, z: f64, heading: f64, speed: f64) -> PyResult<()> {
        self.inner
            .place(
                &ground.world,
                Placement::at(x, z).facing(heading).moving(speed),
            )
            .map_err(|e| value_error("place", e))
    }

    /// Advance by `dt` s ((0, 0.1]) with the driver's controls: throttle and brake in [0, 1],
    /// steer (rad at the front wheels, + left), handbrake, reverse. Out-of-range values are
    /// clamped; NaN is an error.
    #[pyo3(signature = (ground, dt, throttle=0.0, brake=0.0, steer=0.0, handbrake=false, reverse=false))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        ground: &Ground,
        dt: f64,
        throttle: f64,
        brake: f64,
        steer: f64,
        handbrake: bool,
        reverse: bool,
    ) -> PyResult<()> {
        let c = controls_from(throttle, brake, steer, handbrake, reverse)?;
        self.inner
            .step(&ground.world, &c, check_dt(dt)?)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Position (3,), orientation quaternion (x, y, z, w), velocity (3,), angular velocity (3,)
    /// in the world frame; front steering angle (rad); simulated time (s).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state_dict(py, &self.inner)
    }

    /// Last step's telemetry: arrays of shape (4,) per wheel (0 FL, 1 FR, 2 RL, 3 RR), (4, 3)
    /// for points and normals.
    #[getter]
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = telemetry_dict(py, &[self.inner.telemetry()])?;
        // One car: drop the leading axis.
        for (k, v) in d.iter() {
            d.set_item(k, v.get_item(0)?)?;
        }
        Ok(d)
    }

    /// The settings as a dict (flat keys).
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        settings_dict(py, self.inner.settings())
    }

    #[getter]
    fn model(&self) -> &'static str {
        self.inner.model().name()
    }

    /// The whole dynamic state as checksummed bytes; `restore` continues bit-identically.
    fn snapshot<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.inner.snapshot().to_bytes())
    }

    fn restore(&mut self, data: &[u8]) -> PyResult<()> {
        let s = VehicleState::from_bytes(data).map_err(|e| value_error("data", e))?;
        self.inner.restore(&s).map_err(|e| value_error("data", e))
    }

    /// FNV-1a hash of the whole state's bits (equal hashes: bit-identical states).
    fn hash(&self) -> u64 {
        let mut h = HASH_SEED;
        hash_of(self.inner.state(), &mut h);
        h
    }

    fn __repr__(&self) -> String {
        let p = self.inner.body().position_ws;
        format!(
            "Vehicle(model={:?}, position=({:.3}, {:.3}, {:.3}))",
            self.inner.model().name(),
            p.x,
            p.y,
            p.z
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Fleet

/// A per-car argument: a number for every car, or an array (or sequence) of `n`.
fn per_car(name: &str, v: &Bound<'_, PyAny>, n: usize, out: &mut Vec<f64>) -> PyResult<()> {
    out.clear();
    if let Ok(x) = v.extract::<f64>() {
        out.resize(n, x);
    } else {
        let a: PyArrayLike1<'_, f64, AllowTypeChange> = v.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "`{name}`: must be a number or a 1-D array of {n} numbers"
            ))
        })?;
        let a = a.as_array();
        if a.len() != n {
            return Err(value_error(
                name,
                format!("{} entries: must be {n} (one per car)", a.len()),
            ));
        }
        out.extend(a.iter().copied());
    }
    if let Some(i) = out.iter().position(|x| !x.is_finite()) {
        return Err(value_error(
            name,
            format!("entry {i} = {}: must be finite", out[i]),
        ));
    }
    Ok(())
}

fn per_car_bool(name: &str, v: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<bool>> {
    if let Ok(x) = v.extract::<bool>() {
        return Ok(vec![x; n]);
    }
    let a: PyArrayLike1<'_, bool, AllowTypeChange> = v.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "`{name}`: must be a bool or a 1-D array of {n} bools"
        ))
    })?;
    let a = a.as_array();
    if a.len() != n {
        return Err(value_error(
            name,
            format!("{} entries: must be {n} (one per car)", a.len()),
        ));
    }
    Ok(a.to_vec())
}

/// Many independent cars on one ground, stepped together in parallel (the GIL released), bit
/// for bit as each alone.
#[pyclass(module = "wallwheel")]
struct Fleet {
    inner: RsFleet,
    controls: Vec<Controls>,
    scratch: Vec<f64>,
}

#[pymethods]
impl Fleet {
    /// `n` cars of one preset, settings and model (see `Vehicle`), all at the origin until
    /// placed.
    #[new]
    #[pyo3(signature = (n, preset="bmw320i", model="default", settings=None))]
    fn new(
        n: usize,
        preset: &str,
        model: &str,
        settings: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Fleet> {
        if n == 0 || n > 10_000_000 {
            return Err(value_error("n", format!("{n}: must be 1 to 1e7")));
        }
        let car = Vehicle::new(preset, model, settings)?.inner;
        Ok(Fleet {
            inner: RsFleet::from_vehicles(vec![car; n]),
            controls: vec![Controls::default(); n],
            scratch: Vec::new(),
        })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// Place every car: `x`, `z`, `heading`, `speed` are numbers or arrays of `n` (see
    /// `Vehicle.place`).
    #[pyo3(signature = (ground, x, z, heading=None, speed=None))]
    fn place(
        &mut self,
        ground: &Ground,
        x: &Bound<'_, PyAny>,
        z: &Bound<'_, PyAny>,
        heading: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let n = self.inner.len();
        let zero = 0.0f64.into_pyobject(x.py())?.into_any();
        let mut cols = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
        per_car("x", x, n, &mut cols[0])?;
        per_car("z", z, n, &mut cols[1])?;
        per_car("heading", heading.unwrap_or(&zero), n, &mut cols[2])?;
        per_car("speed", speed.unwrap_or(&zero), n, &mut cols[3])?;
        for (i, car) in self.inner.vehicles_mut().iter_mut().enumerate() {
            car.place(
                &ground.world,
                Placement::at(cols[0][i], cols[1][i])
                    .facing(cols[2][i])
                    .moving(cols[3][i]),
            )
            .map_err(|e| value_error("place", format!("car {i}: {e}")))?;
        }
        Ok(())
    }

    /// Step every car by `dt` s in parallel: each control a number for all cars or an array of
    /// `n` (see `Vehicle.step`). Every control is checked before any car moves.
    #[pyo3(signature = (ground, dt, throttle=None, brake=None, steer=None, handbrake=None, reverse=None))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        ground: &Ground,
        dt: f64,
        throttle: Option<&Bound<'_, PyAny>>,
        brake: Option<&Bound<'_, PyAny>>,
        steer: Option<&Bound<'_, PyAny>>,
        handbrake: Option<&Bound<'_, PyAny>>,
        reverse: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let dt = check_dt(dt)?;
        let n = self.inner.len();
        for c in &mut self.controls {
            *c = Controls::default();
        }
        for (name, arg) in [("throttle", throttle), ("brake", brake), ("steer", steer)] {
            if let Some(a) = arg {
                per_car(name, a, n, &mut self.scratch)?;
                for (c, v) in self.controls.iter_mut().zip(&self.scratch) {
                    match name {
                        "throttle" => c.throttle = *v,
                        "brake" => c.brake = *v,
                        _ => c.steer = *v,
                    }
                }
            }
        }
        if let Some(a) = handbrake {
            for (c, v) in self
                .controls
                .iter_mut()
                .zip(per_car_bool("handbrake", a, n)?)
            {
                c.handbrake = v;
            }
        }
        if let Some(a) = reverse {
            for (c, v) in self.controls.iter_mut().zip(per_car_bool("reverse", a, n)?) {
                c.reverse = v;
            }
        }
        let (fleet, controls) = (&mut self.inner, &self.controls);
        py.detach(|| fleet.step(&ground.world, controls, dt))
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Every car's state: position (n, 3), orientation (n, 4) quaternions (x, y, z, w),
    /// velocity (n, 3), angular_velocity (n, 3), steer (n,), time (n,).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let cars = self.inner.vehicles();
        let n = cars.len();
        let d = PyDict::new(py);
        let v3 = |f: &dyn Fn(&RsVehicle) -> wallwheel::Vec3| {
            Array2::from_shape_fn((n, 3), |(i, k)| f(&cars[i]).to_array()[k])
        };
        d.set_item("position", v3(&|c| c.body().position_ws).into_pyarray(py))?;
        let q = Array2::from_shape_fn((n, 4), |(i, k)| {
            let q = cars[i].body().orientation;
            [q.x, q.y, q.z, q.w][k]
        });
        d.set_item("orientation", q.into_pyarray(py))?;
        d.set_item("velocity", v3(&|c| c.body().velocity_ws).into_pyarray(py))?;
        d.set_item(
            "angular_velocity",
            v3(&|c| c.body().angular_velocity_ws).into_pyarray(py),
        )?;
        let s = |f: &dyn Fn(&RsVehicle) -> f64| Array1::from_iter(cars.iter().map(f));
        d.set_item("steer", s(&|c| c.state().steer).into_pyarray(py))?;
        d.set_item("time", s(&|c| c.state().time).into_pyarray(py))?;
        Ok(d)
    }

    /// Every car's last telemetry: arrays of shape (n, 4), (n, 4, 3) for points and normals.
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let rows: Vec<&[WheelTelemetry; 4]> = self
            .inner
            .vehicles()
            .iter()
            .map(|c| c.telemetry())
            .collect();
        telemetry_dict(py, &rows)
    }

    /// A copy of car `i`.
    fn vehicle(&self, i: usize) -> PyResult<Vehicle> {
        let n = self.inner.len();
        self.inner
            .vehicles()
            .get(i)
            .map(|v| Vehicle { inner: v.clone() })
            .ok_or_else(|| value_error("i", format!("{i}: the fleet has {n} cars")))
    }

    /// FNV-1a hash of every car's state in index order.
    fn hash(&self) -> u64 {
        self.inner.hash()
    }
}

// ---------------------------------------------------------------------------------------------
// Scenarios

fn load_scenario(path: &str) -> PyResult<Scenario> {
    let p = std::path::Path::new(path);
    if !p.is_file() {
        return Err(PyFileNotFoundError::new_err(format!(
            "`path`: no such file: {path}"
        )));
    }
    Scenario::load(p).map_err(|e| value_error("path", e))
}

/// Run a scenario file as `wallwheel run` does: a dict of the CSV's columns (in the CSV's
/// order, `dict` keeps it), each a float64 array with one entry per step, holding the very
/// numbers the CSV prints (0/1 for the contact and sliding flags).
#[pyfunction]
fn run_scenario<'py>(py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyDict>> {
    let s = load_scenario(path)?;
    let header = csv_header();
    let names: Vec<&str> = header.split(',').collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(s.steps() as usize); names.len()];
    let mut bad = None;
    // The CSV row is the one definition of the columns: parse it back (Rust's shortest
    // round-trip form, so the numbers are exactly the CSV's).
    py.detach(|| {
        s.run(|v| {
            for (k, field) in Sample::of(v).csv_row().split(',').enumerate() {
                match field.parse::<f64>() {
                    Ok(x) if k < cols.len() => cols[k].push(x),
                    _ => bad = Some(field.to_string()),
                }
            }
        })
    })
    .map_err(|e| value_error("path", e))?;
    if let Some(f) = bad {
        return Err(PyValueError::new_err(format!("unreadable CSV field {f:?}")));
    }
    let d = PyDict::new(py);
    for (name, col) in names.iter().zip(cols) {
        d.set_item(*name, col.into_pyarray(py))?;
    }
    Ok(d)
}

/// The trajectory hash of a scenario file, as `wallwheel hash` prints it (16 hex digits).
#[pyfunction]
fn scenario_hash(py: Python<'_>, path: &str) -> PyResult<String> {
    let s = load_scenario(path)?;
    let r = py
        .detach(|| s.run(|_| {}))
        .map_err(|e| value_error("path", e))?;
    Ok(format!("{:016x}", r.hash))
}

// ---------------------------------------------------------------------------------------------
// The race environment

fn env_config(d: Option<&Bound<'_, PyDict>>) -> PyResult<EnvConfig> {
    let mut c = EnvConfig::default();
    let Some(d) = d else { return Ok(c) };
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        let f = |v: &Bound<'_, PyAny>| -> PyResult<f64> {
            v.extract::<f64>()
                .map_err(|_| PyTypeError::new_err(format!("`{key}`: must be a number")))
        };
        let u = |v: &Bound<'_, PyAny>| -> PyResult<i64> {
            if v.is_instance_of::<pyo3::types::PyBool>() {
                return Err(PyTypeError::new_err(format!("`{key}`: must be an integer")));
            }
            v.extract::<i64>()
                .map_err(|_| PyTypeError::new_err(format!("`{key}`: must be an integer")))
        };
        let b = |v: &Bound<'_, PyAny>| -> PyResult<bool> {
            v.extract::<bool>()
                .map_err(|_| PyTypeError::new_err(format!("`{key}`: must be a bool")))
        };
        let list = |v: &Bound<'_, PyAny>| -> PyResult<Vec<f64>> {
            v.extract::<Vec<f64>>().map_err(|_| {
                PyTypeError::new_err(format!("`{key}`: must be a sequence of numbers"))
            })
        };
        let count = |x: i64, lo: i64, hi: i64| -> PyResult<i64> {
            if (lo..=hi).contains(&x) {
                Ok(x)
            } else {
                Err(value_error(&key, format!("{x}: must be {lo} to {hi}")))
            }
        };
        match key.as_str() {
            "opponents" => c.opponents = count(u(&v)?, 0, 5)? as usize,
            "frame_skip" => c.frame_skip = count(u(&v)?, 1, 120)? as u32,
            "max_episode_steps" => c.max_steps = count(u(&v)?, 1, u32::MAX as i64)? as u32,
            "lookahead" => c.lookahead = list(&v)?,
            "ray_angles" => c.ray_angles = list(&v)?,
            "ray_range" => c.ray_range = f(&v)?,
            "barrier_penalty" => c.barrier_penalty = f(&v)?,
            "reverse_penalty" => c.reverse_penalty = f(&v)?,
            "random_start" => c.random_start = b(&v)?,
            "terminate_off_track" => c.terminate_off_track = b(&v)?,
            "model" => {
                c.model = parse_model(
                    &v.extract::<String>()
                        .map_err(|_| PyTypeError::new_err("`model`: must be a str"))?,
                )?
            }
            "difficulty" => {
                let name: String = v
                    .extract()
                    .map_err(|_| PyTypeError::new_err("`difficulty`: must be a str"))?;
                c.difficulty = race::race::Difficulty::from_name(&name).ok_or_else(|| {
                    value_error(
                        "difficulty",
                        format!("unknown difficulty {name:?}: one of easy, medium, hard"),
                    )
                })?;
            }
            "car" => {
                let name: String = v
                    .extract()
                    .map_err(|_| PyTypeError::new_err("`car`: must be a preset name"))?;
                c.car = preset_settings(&name, "car")?;
            }
            "car_settings" => {
                let base = wallwheel::settings::PRESETS
                    .iter()
                    .find(|p| VehicleSettings::preset(p).as_ref() == Some(&c.car))
                    .copied()
                    .unwrap_or("sport");
                c.car = build_settings(base, Some(&v))?;
            }
            _ => return Err(value_error(&key, "unknown option")),
        }
    }
    c.validate().map_err(|e| value_error(&e.field, e.message))?;
    Ok(c)
}

/// The native core of `wallwheel.gym`: `num_envs` race environments stepped in one call, in
/// parallel with the GIL released, writing into the caller's NumPy buffers (no allocation per
/// step). The Python classes in `wallwheel.gym` wrap it.
#[pyclass(module = "wallwheel")]
struct RaceEnvCore {
    inner: VecEnv,
    actions: Vec<Action>,
}

fn check_shape(name: &str, got: &[usize], want: &[usize]) -> PyResult<()> {
    if got == want {
        Ok(())
    } else {
        Err(value_error(
            name,
            format!("shape {got:?}: must be {want:?}"),
        ))
    }
}

#[pymethods]
impl RaceEnvCore {
    #[new]
    #[pyo3(signature = (num_envs, config=None))]
    fn new(num_envs: i64, config: Option<&Bound<'_, PyDict>>) -> PyResult<RaceEnvCore> {
        if !(1..=1_000_000).contains(&num_envs) {
            return Err(value_error(
                "num_envs",
                format!("{num_envs}: must be 1 to 1e6"),
            ));
        }
        let config = env_config(config)?;
        let inner =
            VecEnv::new(config, num_envs as usize).map_err(|e| value_error(&e.field, e.message))?;
        Ok(RaceEnvCore {
            actions: vec![Action::default(); num_envs as usize],
            inner,
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.len()
    }

    #[getter]
    fn obs_len(&self) -> usize {
        self.inner.obs_len()
    }

    /// The observation's entries, in order, with units.
    #[getter]
    fn obs_names(&self) -> Vec<String> {
        self.inner.config().obs_names()
    }

    /// The fixed physics step (s) times the frame skip: simulated seconds per env step.
    #[getter]
    fn step_seconds(&self) -> f64 {
        race::DT * self.inner.config().frame_skip as f64
    }

    #[getter]
    fn max_episode_steps(&self) -> u32 {
        self.inner.config().max_steps
    }

    /// Reset all environments (`seed`: env i from seed + i; None: continue their streams).
    fn reset(
        &mut self,
        py: Python<'_>,
        seed: Option<u64>,
        mut obs: PyReadwriteArray2<'_, f32>,
    ) -> PyResult<()> {
        check_shape(
            "obs",
            obs.shape(),
            &[self.inner.len(), self.inner.obs_len()],
        )?;
        let o = obs
            .as_slice_mut()
            .map_err(|_| value_error("obs", "must be C-contiguous"))?;
        let v = &mut self.inner;
        py.detach(|| v.reset(seed, o))
            .map_err(|e| value_error(&e.field, e.message))
    }

    /// Reset environment `index` alone; writes its observation into `obs` (obs_len,).
    fn reset_one(
        &mut self,
        index: usize,
        seed: Option<u64>,
        mut obs: PyReadwriteArray1<'_, f32>,
    ) -> PyResult<()> {
        check_shape("obs", obs.shape(), &[self.inner.obs_len()])?;
        let o = obs
            .as_slice_mut()
            .map_err(|_| value_error("obs", "must be C-contiguous"))?;
        self.inner
            .reset_one(index, seed, o)
            .map_err(|e| value_error(&e.field, e.message))
    }

    /// Step all environments with `actions` (num_envs, 3) of (steer, throttle, brake), or
    /// discrete actions (num_envs,) of integers 0–8; writes the outputs in place. With
    /// `autoreset`, Gymnasium's next-step autoreset.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: &Bound<'_, PyAny>,
        autoreset: bool,
        mut obs: PyReadwriteArray2<'_, f32>,
        mut reward: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
    ) -> PyResult<()> {
        let n = self.inner.len();
        self.read_actions(actions)?;
        check_shape("obs", obs.shape(), &[n, self.inner.obs_len()])?;
        for (name, s) in [
            ("reward", reward.shape()),
            ("terminated", terminated.shape()),
            ("truncated", truncated.shape()),
        ] {
            check_shape(name, s, &[n])?;
        }
        let contiguous = |name: &str| value_error(name, "must be C-contiguous");
        let out = StepOut {
            obs: obs.as_slice_mut().map_err(|_| contiguous("obs"))?,
            reward: reward.as_slice_mut().map_err(|_| contiguous("reward"))?,
            terminated: terminated
                .as_slice_mut()
                .map_err(|_| contiguous("terminated"))?,
            truncated: truncated
                .as_slice_mut()
                .map_err(|_| contiguous("truncated"))?,
        };
        let (v, a) = (&mut self.inner, &self.actions);
        py.detach(|| v.step(a, autoreset, out))
            .map_err(|e| value_error(&e.field, e.message))
    }

    /// The episodes in progress: steps, progress (m), laps, barrier_hits, return, each (num_envs,).
    fn episodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e: Vec<_> = self.inner.envs().iter().map(|e| *e.episode()).collect();
        let d = PyDict::new(py);
        d.set_item(
            "steps",
            Array1::from_iter(e.iter().map(|e| e.steps as i64)).into_pyarray(py),
        )?;
        d.set_item(
            "progress",
            Array1::from_iter(e.iter().map(|e| e.progress)).into_pyarray(py),
        )?;
        d.set_item(
            "laps",
            Array1::from_iter(e.iter().map(|e| e.laps as i64)).into_pyarray(py),
        )?;
        d.set_item(
            "barrier_hits",
            Array1::from_iter(e.iter().map(|e| e.barrier_hits as i64)).into_pyarray(py),
        )?;
        d.set_item(
            "return",
            Array1::from_iter(e.iter().map(|e| e.reward)).into_pyarray(py),
        )?;
        Ok(d)
    }

    /// The cars of environment `index`, for drawing: rows of (x, z, heading, length, width)
    /// (m, rad); row 0 is the agent's car.
    fn cars<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.len();
        let env =
            self.inner.envs().get(index).ok_or_else(|| {
                value_error("index", format!("{index}: there are {n} environments"))
            })?;
        let cars = &env.race().cars;
        // Each car's chassis box seen from above: its centre, heading, length and width.
        let rows = Array2::from_shape_fn((cars.len(), 5), |(i, k)| {
            let v = &cars[i].vehicle;
            let (b, body) = (v.body(), &v.settings().body);
            let centre = b.point_ws(wallwheel::Vec3::from_array(body.chassis_offset));
            let (_, _, fwd) = b.axes_ws();
            match k {
                0 => centre.x,
                1 => centre.z,
                2 => fwd.x.atan2(fwd.z),
                3 => body.chassis_size[2],
                _ => body.chassis_size[0],
            }
        });
        Ok(rows.into_pyarray(py))
    }

    /// The track, for drawing: centre line, left and right barriers (each (n, 2) of x, z in
    /// m), half widths (n, 2), kerb width (m), and the terrain's surface kinds per 1 m cell
    /// (names in `surface_names`, origin and cell size).
    fn track<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.inner.track();
        let d = PyDict::new(py);
        let xy = |p: &[race::track::P2]| {
            Array2::from_shape_fn((p.len(), 2), |(i, k)| if k == 0 { p[i].x } else { p[i].z })
        };
        let centre: Vec<_> = t.samples.iter().map(|s| s.pos).collect();
        d.set_item("centre", xy(&centre).into_pyarray(py))?;
        d.set_item("left_barrier", xy(t.barriers[0].points()).into_pyarray(py))?;
        d.set_item("right_barrier", xy(t.barriers[1].points()).into_pyarray(py))?;
        d.set_item(
            "width",
            Array2::from_shape_fn((t.samples.len(), 2), |(i, k)| t.samples[i].width[k])
                .into_pyarray(py),
        )?;
        d.set_item("kerb_width", t.kerb_width)?;
        d.set_item("length", t.length)?;
        // The terrain's surfaces (a layered track's road mesh is not in this raster).
        let g = &t.ground.terrain;
        let kinds = Array2::from_shape_fn((g.nz - 1, g.nx - 1), |(j, i)| {
            g.surface_map[j * (g.nx - 1) + i]
        });
        d.set_item("surface_map", kinds.into_pyarray(py))?;
        let names: Vec<String> = g.surfaces.iter().map(|s| surface_name(s.kind)).collect();
        d.set_item("surface_names", names)?;
        d.set_item("origin", (g.origin_x, g.origin_z))?;
        d.set_item("cell", g.cell)?;
        Ok(d)
    }
}

impl RaceEnvCore {
    fn read_actions(&mut self, actions: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = self.inner.len();
        let arr = actions
            .cast::<numpy::PyUntypedArray>()
            .map_err(|_| PyTypeError::new_err("`actions`: must be a NumPy array"))?;
        if arr.ndim() == 1 {
            let a: PyArrayLike1<'_, i64, AllowTypeChange> = actions.extract().map_err(|_| {
                PyTypeError::new_err("`actions`: discrete actions must be integers")
            })?;
            let a = a.as_array();
            if a.len() != n {
                return Err(value_error(
                    "actions",
                    format!("shape ({},): must be ({n},)", a.len()),
                ));
            }
            for (i, (slot, k)) in self.actions.iter_mut().zip(a.iter()).enumerate() {
                *slot = usize::try_from(*k)
                    .ok()
                    .and_then(Action::discrete)
                    .ok_or_else(|| {
                        value_error("actions", format!("entry {i} = {k}: must be 0 to 8"))
                    })?;
            }
            return Ok(());
        }
        let a: numpy::PyArrayLike2<'_, f64, AllowTypeChange> = actions.extract().map_err(|_| {
            PyTypeError::new_err("`actions`: must be a float array of shape (num_envs, 3)")
        })?;
        let a = a.as_array();
        if a.shape() != [n, 3] {
            return Err(value_error(
                "actions",
                format!("shape {:?}: must be [{n}, 3]", a.shape()),
            ));
        }
        for (i, (slot, row)) in self.actions.iter_mut().zip(a.rows()).enumerate() {
            *slot = Action {
                steer: row[0],
                throttle: row[1],
                brake: row[2],
            };
            slot.check().map_err(|e| {
                value_error("actions", format!("row {i}: `{}` {}", e.field, e.message))
            })?;
        }
        Ok(())
    }
}

#[pymodule]
fn _wallwheel(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("STANDARD_GRAVITY", STANDARD_GRAVITY)?;
    m.add("RACE_DT", race::DT)?;
    m.add_class::<Ground>()?;
    m.add_class::<Vehicle>()?;
    m.add_class::<Fleet>()?;
    m.add_class::<RaceEnvCore>()?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(preset, m)?)?;
    m.add_function(wrap_pyfunction!(models, m)?)?;
    m.add_function(wrap_pyfunction!(run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_hash, m)?)?;
    Ok(())
}
