//! The `wallwheel` entry's module (feature `game`): presets, settings, grounds (plane,
//! heightfield, triangle mesh from arrays), cars and fleets. No file reader and no TOML parser:
//! settings go from JS values to `toml::Value`s and through the library's serde.

use crate::{
    bytes_arg, check_keys, get, hex, named, number, object, out_of_range, set, shown, string,
    string_arg, surface_from, whole,
};
use js_sys::{Array, Float32Array, Float64Array, Object, Reflect, Uint8Array};
use serde::Deserialize;
use std::cell::RefCell;
use wallwheel::{
    Controls, Heightfield, KeyError, Mesh, MeshError, Model, Placement, Plane, Surface, Terrain,
    Vec3, VehicleSettings, VehicleState, World, HASH_SEED, PRESETS,
};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

// ---------------------------------------------------------------------------------------------
// ---------------------------------------------------------------------------------------------
// Presets, models, settings

/// The preset names, for `new Vehicle({ preset })`.
#[wasm_bindgen]
pub fn presets() -> Vec<String> {
    PRESETS.iter().map(|s| s.to_string()).collect()
}

/// The wheel model names, for `new Vehicle({ model })`.
#[wasm_bindgen]
pub fn models() -> Vec<String> {
    Model::ALL.iter().map(|m| m.name().to_string()).collect()
}

/// The package's version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").into()
}

fn preset_settings(name: &str, field: &str) -> Result<VehicleSettings, JsValue> {
    VehicleSettings::preset(name).ok_or_else(|| {
        named(
            field,
            format!(
                "unknown preset \"{}\": expected one of {}",
                wallwheel::text::one_line(name),
                PRESETS.join(", ")
            ),
        )
    })
}

/// A TOML value (what the library's settings serialise to) as a plain JS value.
fn toml_to_js(v: &toml::Value) -> JsValue {
    match v {
        toml::Value::String(s) => s.into(),
        toml::Value::Integer(i) => (*i as f64).into(),
        toml::Value::Float(x) => (*x).into(),
        toml::Value::Boolean(b) => (*b).into(),
        toml::Value::Datetime(d) => d.to_string().into(),
        toml::Value::Array(a) => a.iter().map(toml_to_js).collect::<Array>().into(),
        toml::Value::Table(t) => {
            let o = Object::new();
            for (k, v) in t {
                set(&o, k, &toml_to_js(v));
            }
            o.into()
        }
    }
}

/// A plain JS value as a TOML value, so that settings go through the same serde path as a
/// scenario file's `[vehicle]` table: whole numbers are integers, other numbers floats, typed
/// arrays arrays of floats.
fn js_to_toml(v: &JsValue, field: &str) -> Result<toml::Value, JsValue> {
    if let Some(b) = v.as_bool() {
        Ok(toml::Value::Boolean(b))
    } else if let Some(x) = v.as_f64() {
        if x.fract() == 0.0 && x.abs() <= 9_007_199_254_740_991.0 {
            Ok(toml::Value::Integer(x as i64))
        } else {
            Ok(toml::Value::Float(x))
        }
    } else if let Some(s) = v.as_string() {
        Ok(toml::Value::String(s))
    } else if Array::is_array(v) {
        let a: &Array = v.unchecked_ref();
        a.iter()
            .enumerate()
            .map(|(i, x)| js_to_toml(&x, &format!("{field}[{i}]")))
            .collect::<Result<Vec<_>, _>>()
            .map(toml::Value::Array)
    } else if js_sys::ArrayBuffer::is_view(v) && !v.is_instance_of::<js_sys::DataView>() {
        let a = Float64Array::new(v);
        Ok(toml::Value::Array(
            a.to_vec().into_iter().map(toml::Value::Float).collect(),
        ))
    } else if let Some(o) = object(v, field).ok().flatten() {
        let mut t = toml::Table::new();
        for k in Object::keys(&o).iter() {
            let key = k.as_string().unwrap_or_default();
            let value = js_to_toml(
                &Reflect::get(&o, &k).unwrap_or(JsValue::UNDEFINED),
                &format!("{field}.{key}"),
            )?;
            t.insert(key, value);
        }
        Ok(toml::Value::Table(t))
    } else {
        Err(named(
            field,
            format!(
                "must be a number, boolean, string or array, got {}",
                shown(v)
            ),
        ))
    }
}

fn settings_value(s: &VehicleSettings) -> JsValue {
    toml_to_js(&toml::Value::Table(s.to_table()))
}

/// A preset's settings as a plain object with the library's flat keys (the keys of scenario
/// files' `[vehicle]` table; units and ranges in docs/scenario.md).
#[wasm_bindgen(unchecked_return_type = "VehicleSettings")]
pub fn preset(
    #[wasm_bindgen(unchecked_param_type = "string")] name: JsValue,
) -> Result<JsValue, JsValue> {
    Ok(settings_value(&preset_settings(
        &string_arg(&name, "name")?,
        "name",
    )?))
}

/// The controls with every key at its default (all zero, all false).
#[wasm_bindgen(js_name = defaultControls, unchecked_return_type = "ControlsAll")]
pub fn default_controls() -> JsValue {
    toml_to_js(&toml::Value::Table(
        toml::Table::try_from(Controls::default()).expect("controls serialise"),
    ))
}

/// `base` with the keys of `user` (a plain object, or undefined) replacing its values, by the
/// library's rules for flat keys (`VehicleSettings::with_keys`, as a scenario file's
/// `[vehicle]` table), then validated: unknown keys, wrong types and values out of range are
/// errors naming `settings.KEY`.
fn merge_settings(base: VehicleSettings, user: &JsValue) -> Result<VehicleSettings, JsValue> {
    let Some(user) = object(user, "settings")? else {
        return Ok(base);
    };
    let mut keys = Vec::new();
    for k in Object::keys(&user).iter() {
        let key = k.as_string().unwrap_or_default();
        let value = js_to_toml(
            &Reflect::get(&user, &k).unwrap_or(JsValue::UNDEFINED),
            &format!("settings.{key}"),
        )?;
        keys.push((key, value));
    }
    let pairs: Vec<(&str, &toml::Value)> = keys.iter().map(|(k, v)| (k.as_str(), v)).collect();
    let s = base.with_keys(&pairs).map_err(|e| match e {
        KeyError::Unknown(key) => named(
            &format!("settings.{key}"),
            "unknown vehicle setting (the keys are those of preset(name), listed in docs/scenario.md)",
        ),
        KeyError::Type { key, message } => named(&format!("settings.{key}"), message),
        KeyError::Together(message) => named("settings", message),
    })?;
    s.validate()
        .map_err(|e| out_of_range(&format!("settings.{}", e.field), &e.value, &e.expected))?;
    Ok(s)
}

fn model_named(name: &str, field: &str) -> Result<Model, JsValue> {
    Model::from_name(name).ok_or_else(|| {
        named(
            field,
            format!(
                "unknown model \"{}\": expected one of {}",
                wallwheel::text::one_line(name),
                Model::ALL.map(|m| m.name()).join(", ")
            ),
        )
    })
}

/// A car from `{ preset, model, settings }` (keys under `field`).
fn vehicle_from(
    options: &JsValue,
    field: &str,
    extra: &[&str],
) -> Result<wallwheel::Vehicle, JsValue> {
    let (preset, model, settings) = match object(options, field)? {
        None => (None, None, JsValue::UNDEFINED),
        Some(o) => {
            let mut allowed = vec!["preset", "model", "settings"];
            allowed.extend_from_slice(extra);
            check_keys(&o, &allowed, field)?;
            (
                string(&o, "preset", field)?,
                string(&o, "model", field)?,
                get(&o, "settings"),
            )
        }
    };
    let base = preset_settings(preset.as_deref().unwrap_or("bmw320i"), "preset")?;
    let model = model_named(model.as_deref().unwrap_or("default"), "model")?;
    let s = merge_settings(base, &settings)?;
    wallwheel::Vehicle::new(s, model)
        .map_err(|e| out_of_range(&format!("settings.{}", e.field), &e.value, &e.expected))
}

fn gravity_from(o: &Object, field: &str) -> Result<f64, JsValue> {
    let g = number(o, "gravity", field, wallwheel::STANDARD_GRAVITY)?;
    if !(0.0..=100.0).contains(&g) {
        return Err(out_of_range(
            &format!("{field}.gravity"),
            g,
            "in [0, 100] (m/s²)",
        ));
    }
    Ok(g)
}

/// Heights from a Float64Array, a Float32Array (each value exactly as an f64) or an array of
/// numbers.
fn heights_from(v: &JsValue, field: &str) -> Result<Vec<f64>, JsValue> {
    if let Some(a) = v.dyn_ref::<Float64Array>() {
        Ok(a.to_vec())
    } else if let Some(a) = v.dyn_ref::<Float32Array>() {
        Ok(a.to_vec().into_iter().map(f64::from).collect())
    } else if Array::is_array(v) {
        let a: &Array = v.unchecked_ref();
        a.iter()
            .enumerate()
            .map(|(i, x)| {
                x.as_f64().ok_or_else(|| {
                    named(
                        &format!("{field}[{i}]"),
                        format!("must be a number, got {}", shown(&x)),
                    )
                })
            })
            .collect()
    } else {
        Err(named(
            field,
            format!(
                "must be a Float32Array, a Float64Array or an array of numbers, got {}",
                shown(v)
            ),
        ))
    }
}

/// Vertex indices from a Uint32Array, Uint16Array, Uint8Array or array of whole numbers.
fn indices_from(v: &JsValue, field: &str) -> Result<Vec<u32>, JsValue> {
    if let Some(a) = v.dyn_ref::<js_sys::Uint32Array>() {
        Ok(a.to_vec())
    } else if let Some(a) = v.dyn_ref::<js_sys::Uint16Array>() {
        Ok(a.to_vec().into_iter().map(u32::from).collect())
    } else if let Some(a) = v.dyn_ref::<Uint8Array>() {
        Ok(a.to_vec().into_iter().map(u32::from).collect())
    } else if Array::is_array(v) {
        let a: &Array = v.unchecked_ref();
        a.iter()
            .enumerate()
            .map(|(i, x)| match x.as_f64() {
                Some(k) if k.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&k) => Ok(k as u32),
                _ => Err(named(
                    &format!("{field}[{i}]"),
                    format!("must be a whole number in [0, 2^32), got {}", shown(&x)),
                )),
            })
            .collect()
    } else {
        Err(named(
            field,
            format!(
                "must be a Uint32Array, a Uint16Array or an array of whole numbers, got {}",
                shown(v)
            ),
        ))
    }
}

/// A mesh's surfaces: `surfaces` (objects of `surface` and `friction`) indexed by
/// `triangleSurfaces`, or the one of `surface` and `friction`.
fn mesh_surfaces(o: &Object, triangles: usize) -> Result<(Vec<u8>, Vec<Surface>), JsValue> {
    let list = get(o, "surfaces");
    let index = get(o, "triangleSurfaces");
    if list.is_undefined() {
        if !index.is_undefined() {
            return Err(named(
                "options.triangleSurfaces",
                "needs options.surfaces, the surfaces it indexes",
            ));
        }
        return Ok((Vec::new(), vec![surface_from(o, "options")?]));
    }
    for key in ["surface", "friction"] {
        if !get(o, key).is_undefined() {
            return Err(named(
                &format!("options.{key}"),
                "give options.surfaces or options.surface and friction, not both",
            ));
        }
    }
    if !Array::is_array(&list) {
        return Err(named(
            "options.surfaces",
            format!(
                "must be an array of {{ surface, friction }} objects, got {}",
                shown(&list)
            ),
        ));
    }
    let list: &Array = list.unchecked_ref();
    if list.length() == 0 || list.length() > 256 {
        return Err(out_of_range(
            "options.surfaces",
            format!("{} surfaces", list.length()),
            "1 to 256 surfaces",
        ));
    }
    let mut surfaces = Vec::with_capacity(list.length() as usize);
    for (i, s) in list.iter().enumerate() {
        let field = format!("options.surfaces[{i}]");
        let s = object(&s, &field)?.ok_or_else(|| named(&field, "must be an object"))?;
        check_keys(&s, &["surface", "friction"], &field)?;
        surfaces.push(surface_from(&s, &field)?);
    }
    let surface_of = if index.is_undefined() {
        Vec::new()
    } else {
        let k = indices_from(&index, "options.triangleSurfaces")?;
        if k.len() > triangles {
            return Err(named(
                "options.triangleSurfaces",
                format!(
                    "{} indices for {triangles} triangles: at most one a triangle",
                    k.len()
                ),
            ));
        }
        if let Some(i) = k.iter().position(|&k| k as usize >= surfaces.len()) {
            return Err(out_of_range(
                &format!("options.triangleSurfaces[{i}]"),
                k[i],
                &format!("an index into options.surfaces, in [0, {})", surfaces.len()),
            ));
        }
        k.into_iter().map(|k| k as u8).collect()
    };
    Ok((surface_of, surfaces))
}

/// The world a car drives in: a ground (plane or heightfield) and its gravity. Static: build
/// it once and pass it to every step.
#[wasm_bindgen]
pub struct Ground {
    world: World<Terrain>,
}

#[wasm_bindgen]
impl Ground {
    /// An infinite plane through height `height` at x = 0, tilted by `slope` rad about the Z
    /// axis so that downhill is +X (`y = height − x·tan(slope)`), of one surface.
    /// Options: `slope` (rad, [0, 1.5], default 0), `height` (m, default 0), `surface` (a name,
    /// default "asphalt"), `friction` (overrides the surface's, [0, 10]), `gravity` (m/s²,
    /// [0, 100], default 9.81).
    pub fn plane(
        #[wasm_bindgen(unchecked_param_type = "PlaneOptions")] options: Option<JsValue>,
    ) -> Result<Ground, JsValue> {
        let o = object(&options.unwrap_or(JsValue::UNDEFINED), "options")?.unwrap_or_default();
        check_keys(
            &o,
            &["slope", "height", "surface", "friction", "gravity"],
            "options",
        )?;
        let slope = number(&o, "slope", "options", 0.0)?;
        if !(0.0..=1.5).contains(&slope) {
            return Err(out_of_range("options.slope", slope, "in [0, 1.5] (rad)"));
        }
        let mut p = Plane::new(slope, surface_from(&o, "options")?);
        p.height = number(&o, "height", "options", 0.0)?;
        Ok(Ground {
            world: World {
                ground: Terrain::Plane(p),
                gravity: gravity_from(&o, "options")?,
            },
        })
    }

    /// A heightfield: `nx × nz` vertices `cell` m apart from `origin` = `[x, z]` (m, default
    /// `[0, 0]`); vertex `(i, j)` is at `(x + i·cell, z + j·cell)` with height `heights[j·nx + i]`
    /// (a Float32Array, Float64Array or array of nx·nz numbers, m). Each cell is two triangles
    /// split along its diagonal from vertex (i, j) to (i + 1, j + 1). Outside the grid there is
    /// no ground. Also `surface`, `friction`, `gravity` as for `plane`.
    pub fn heightfield(
        #[wasm_bindgen(unchecked_param_type = "HeightfieldOptions")] options: JsValue,
    ) -> Result<Ground, JsValue> {
        let o = object(&options, "options")?
            .ok_or_else(|| named("options", "must be an object with nx, nz, cell and heights"))?;
        check_keys(
            &o,
            &[
                "nx", "nz", "cell", "origin", "heights", "surface", "friction", "gravity",
            ],
            "options",
        )?;
        let side = Heightfield::MAX_SIDE;
        let nx = whole(&get(&o, "nx"), "options.nx", 2, side)?;
        let nz = whole(&get(&o, "nz"), "options.nz", 2, side)?;
        let cell = number(&o, "cell", "options", f64::NAN)?;
        if cell.is_nan() || cell <= 0.0 {
            return Err(out_of_range(
                "options.cell",
                shown(&get(&o, "cell")),
                "a number > 0 (m)",
            ));
        }
        let origin = get(&o, "origin");
        let origin = if origin.is_undefined() {
            (0.0, 0.0)
        } else {
            match heights_from(&origin, "options.origin")?.as_slice() {
                [x, z] if x.is_finite() && z.is_finite() => (*x, *z),
                _ => {
                    return Err(named(
                        "options.origin",
                        "must be [x, z], two finite numbers (m)",
                    ))
                }
            }
        };
        let heights = heights_from(&get(&o, "heights"), "options.heights")?;
        let h =
            Heightfield::from_heights(nx, nz, cell, origin, heights, surface_from(&o, "options")?)
                .map_err(|e| named("options.heights", e))?;
        Ok(Ground {
            world: World {
                ground: Terrain::Heightfield(h),
                gravity: gravity_from(&o, "options")?,
            },
        })
    }

    /// A triangle mesh, two-sided: `vertices` (x, y, z of each vertex, world m: a Float32Array,
    /// Float64Array or array of numbers, as a three.js BufferGeometry's position attribute
    /// holds them) and `indices` (three vertex indices a triangle: a Uint32Array, Uint16Array
    /// or array of whole numbers, as its index). Triangles of zero area are dropped. One
    /// surface (`surface`, `friction` as for `plane`), or several: `surfaces` (at most 256
    /// `{ surface, friction }` objects) with `triangleSurfaces` (each triangle's index into
    /// them; a Uint8Array or array; missing ones 0), what `meshFile` of `wallwheel/files`
    /// returns. Also `gravity`.
    pub fn mesh(
        #[wasm_bindgen(unchecked_param_type = "MeshOptions")] options: JsValue,
    ) -> Result<Ground, JsValue> {
        let o = object(&options, "options")?
            .ok_or_else(|| named("options", "must be an object with vertices and indices"))?;
        check_keys(
            &o,
            &[
                "vertices",
                "indices",
                "surface",
                "friction",
                "surfaces",
                "triangleSurfaces",
                "gravity",
            ],
            "options",
        )?;
        let xyz = heights_from(&get(&o, "vertices"), "options.vertices")?;
        if xyz.len() % 3 != 0 {
            return Err(named(
                "options.vertices",
                format!(
                    "{} numbers: must be x, y, z of each vertex (a multiple of 3)",
                    xyz.len()
                ),
            ));
        }
        let vertices = xyz
            .chunks_exact(3)
            .map(|v| Vec3::new(v[0], v[1], v[2]))
            .collect();
        let idx = indices_from(&get(&o, "indices"), "options.indices")?;
        if idx.len() % 3 != 0 {
            return Err(named(
                "options.indices",
                format!(
                    "{} indices: must be three a triangle (a multiple of 3)",
                    idx.len()
                ),
            ));
        }
        let triangles = idx.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        let (surface_of, surfaces) = mesh_surfaces(&o, idx.len() / 3)?;
        let m = Mesh::new(vertices, triangles, surface_of, surfaces).map_err(|e| {
            let field = match e {
                MeshError::BadIndex { .. } | MeshError::NoTriangles => "options.indices",
                MeshError::NotFinite { .. } => "options.vertices",
                _ => "options",
            };
            named(field, e)
        })?;
        Ok(Ground {
            world: World {
                ground: Terrain::Mesh(m),
                gravity: gravity_from(&o, "options")?,
            },
        })
    }

    /// The world as the scenario runner passes it (`World<&Terrain>`), so that the module holds
    /// one copy of the step and placement code, not one per way of holding the terrain.
    fn at(&self) -> World<&Terrain> {
        World {
            ground: &self.world.ground,
            gravity: self.world.gravity,
        }
    }

    /// Gravitational acceleration along −Y (m/s²).
    #[wasm_bindgen(getter)]
    pub fn gravity(&self) -> f64 {
        self.world.gravity
    }

    /// The highest surface under world `(x, z)` (m): `{ height (m), normal ([x, y, z], unit,
    /// upward), surface (name), friction }`, or `undefined` where there is no ground.
    #[wasm_bindgen(unchecked_return_type = "GroundSample | undefined")]
    pub fn sample(&self, x: f64, z: f64) -> JsValue {
        use wallwheel::Ground as _;
        let Some(s) = self.at().sample(x, z) else {
            return JsValue::UNDEFINED;
        };
        let o = Object::new();
        set(&o, "height", &s.height.into());
        set(
            &o,
            "normal",
            &Float64Array::from(&s.normal_ws.to_array()[..]).into(),
        );
        set(&o, "surface", &s.surface.kind.name().into());
        set(&o, "friction", &s.surface.friction.into());
        o.into()
    }
}

// ---------------------------------------------------------------------------------------------
// Placement, controls, dt

fn placement_from(v: &JsValue, field: &str) -> Result<Placement, JsValue> {
    let Some(o) = object(v, field)? else {
        return Ok(Placement::default());
    };
    check_keys(&o, &["x", "z", "heading", "speed", "y"], field)?;
    let mut p = Placement::at(number(&o, "x", field, 0.0)?, number(&o, "z", field, 0.0)?)
        .facing(number(&o, "heading", field, 0.0)?)
        .moving(number(&o, "speed", field, 0.0)?);
    if !get(&o, "y").is_undefined() {
        p = p.below(number(&o, "y", field, 0.0)?);
    }
    Ok(p)
}

// Controls are read every step, so their reading costs one call into JS: `readControls` copies
// the values of the library's control keys (the list comes from Rust, from serde) into a
// Float64Array and says what is wrong, if anything; Rust then builds `Controls` through serde.
#[wasm_bindgen(inline_js = r#"
// out[i] = the value of key names[i] (a switch as 0 or 1), out[n + i] = 1 where it is given.
// Returns 0, or -1 - i when names[i] has the wrong type, -1000 when obj is not an object,
// -1001 when obj has a key that is not a control.
export function readControls(obj, names, kinds, out) {
  if (obj === null || typeof obj !== "object" || Array.isArray(obj)) return -1000;
  const n = names.length;
  let seen = 0;
  for (let i = 0; i < n; i++) {
    const v = obj[names[i]];
    if (v === undefined) {
      out[n + i] = 0;
      if (names[i] in obj) seen++;
      continue;
    }
    seen++;
    if (kinds[i] === 1 ? typeof v !== "boolean" : typeof v !== "number") return -1 - i;
    out[i] = kinds[i] === 1 ? (v ? 1 : 0) : v;
    out[n + i] = 1;
  }
  return seen === Object.keys(obj).length ? 0 : -1001;
}
"#)]
extern "C" {
    #[wasm_bindgen(js_name = readControls)]
    fn read_controls(obj: &JsValue, names: &Array, kinds: &Uint8Array, out: &Float64Array) -> i32;
}

/// What a control holds, from its default value.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Number,
    Switch,
    Whole,
}

/// One control's value as serde's derive for `Controls` reads it: a number, a switch, or a
/// whole number (for a key whose default serialises as an integer).
#[derive(Clone, Copy)]
enum ControlValue {
    Number(f64),
    Switch(bool),
    Whole(i64),
}

impl<'de> serde::de::IntoDeserializer<'de, serde::de::value::Error> for ControlValue {
    type Deserializer = ControlValue;
    fn into_deserializer(self) -> ControlValue {
        self
    }
}

impl<'de> serde::Deserializer<'de> for ControlValue {
    type Error = serde::de::value::Error;
    fn deserialize_any<V: serde::de::Visitor<'de>>(self, v: V) -> Result<V::Value, Self::Error> {
        match self {
            ControlValue::Number(x) => v.visit_f64(x),
            ControlValue::Switch(b) => v.visit_bool(b),
            ControlValue::Whole(i) => v.visit_i64(i),
        }
    }
    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map struct enum identifier
        ignored_any
    }
}

/// The library's control keys (from `Controls::default()` serialised) and the reader's buffers.
struct ControlKeys {
    names: Vec<String>,
    kinds: Vec<Kind>,
    js_names: Array,
    js_kinds: Uint8Array,
    out: Float64Array,
    buf: Vec<f64>,
}

impl ControlKeys {
    fn new() -> ControlKeys {
        let t = toml::Table::try_from(Controls::default()).expect("controls serialise");
        let (names, kinds): (Vec<String>, Vec<Kind>) = t
            .iter()
            .map(|(k, v)| {
                let kind = match v {
                    toml::Value::Boolean(_) => Kind::Switch,
                    toml::Value::Integer(_) => Kind::Whole,
                    _ => Kind::Number,
                };
                (k.clone(), kind)
            })
            .unzip();
        let n = names.len();
        let codes: Vec<u8> = kinds.iter().map(|k| (*k == Kind::Switch) as u8).collect();
        ControlKeys {
            js_names: names.iter().map(|k| JsValue::from_str(k)).collect(),
            js_kinds: Uint8Array::from(&codes[..]),
            out: Float64Array::new_with_length(2 * n as u32),
            buf: vec![0.0; 2 * n],
            names,
            kinds,
        }
    }

    fn value(&self, i: usize) -> ControlValue {
        let x = self.buf[i];
        match self.kinds[i] {
            Kind::Switch => ControlValue::Switch(x != 0.0),
            Kind::Whole if x.fract() == 0.0 && x.abs() < 9e15 => ControlValue::Whole(x as i64),
            _ => ControlValue::Number(x),
        }
    }

    /// Controls from the given keys: serde's derive for `Controls` over (key, value) pairs,
    /// straight from the buffer (no allocation: this runs every step).
    fn build(
        &self,
        which: impl Iterator<Item = usize>,
    ) -> Result<Controls, serde::de::value::Error> {
        Controls::deserialize(serde::de::value::MapDeserializer::new(
            which.map(|i| (self.names[i].as_str(), self.value(i))),
        ))
    }

    fn read(&mut self, v: &JsValue, field: &str) -> Result<Controls, JsValue> {
        let n = self.names.len();
        match read_controls(v, &self.js_names, &self.js_kinds, &self.out) {
            0 => {}
            -1000 => {
                return Err(named(
                    field,
                    format!("must be an object, e.g. {{ throttle: 1, steer: 0.1 }} ({{}} for no input), got {}", shown(v)),
                ))
            }
            -1001 => {
                let o: &Object = v.unchecked_ref();
                let unknown = Object::keys(o)
                    .iter()
                    .filter_map(|k| k.as_string())
                    .find(|k| !self.names.contains(k))
                    .unwrap_or_default();
                return Err(named(
                    &format!("{field}.{unknown}"),
                    format!("unknown key: expected one of {}", self.names.join(", ")),
                ));
            }
            e => {
                let i = (-1 - e) as usize;
                let key = &self.names[i.min(n - 1)];
                let got = Reflect::get(v, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED);
                let want = if self.kinds[i.min(n - 1)] == Kind::Switch { "true or false" } else { "a number" };
                return Err(named(&format!("{field}.{key}"), format!("must be {want}, got {}", shown(&got))));
            }
        }
        self.out.copy_to(&mut self.buf);
        let given = || (0..n).filter(|i| self.buf[n + i] != 0.0);
        self.build(given()).map_err(|e| {
            // Which key: the first that fails alone.
            match given().find(|&i| self.build(std::iter::once(i)).is_err()) {
                Some(i) => named(&format!("{field}.{}", self.names[i]), &e),
                None => named(field, &e),
            }
        })
    }
}

thread_local! {
    static CONTROL_KEYS: RefCell<Option<ControlKeys>> = const { RefCell::new(None) };
}

fn controls_from(v: &JsValue, field: &str) -> Result<Controls, JsValue> {
    CONTROL_KEYS.with(|k| {
        k.borrow_mut()
            .get_or_insert_with(ControlKeys::new)
            .read(v, field)
    })
}

/// The library's step errors, named: `dt`, or the control.
fn step_error(e: wallwheel::StepError, controls: &str) -> JsValue {
    match e {
        wallwheel::StepError::Dt(v) => out_of_range("dt", v, "finite and in (0, 0.1] (s)"),
        wallwheel::StepError::Control(c) => {
            out_of_range(&format!("{controls}.{}", c.field), c.value, "finite")
        }
        other => named("model", other),
    }
}

fn place_error(e: wallwheel::PlaceError, field: &str) -> JsValue {
    match e {
        wallwheel::PlaceError::NotFinite(f, v) => {
            out_of_range(&format!("{field}.{f}"), v, "finite")
        }
        wallwheel::PlaceError::OutOfRange(f, v, limit) => {
            let unit = if f == "speed" { "m/s" } else { "m" };
            out_of_range(
                &format!("{field}.{f}"),
                v,
                &format!("within ±{limit:e} ({unit})"),
            )
        }
        other => named(field, other),
    }
}

// ---------------------------------------------------------------------------------------------
// Telemetry

fn f64s(v: impl IntoIterator<Item = f64>) -> JsValue {
    let v: Vec<f64> = v.into_iter().collect();
    Float64Array::from(&v[..]).into()
}

fn vec3s(v: impl IntoIterator<Item = Vec3>) -> JsValue {
    f64s(v.into_iter().flat_map(|p| p.to_array()))
}

fn flags(v: impl IntoIterator<Item = bool>) -> JsValue {
    let v: Vec<u8> = v.into_iter().map(u8::from).collect();
    Uint8Array::from(&v[..]).into()
}

/// The per-wheel telemetry of the last step as typed arrays (wheel i's numbers at index i, its
/// vectors at 3i..3i+3).
fn wheels_of(v: &wallwheel::Vehicle) -> JsValue {
    let t = v.telemetry();
    let st = &v.state().wheels;
    let o = Object::new();
    set(&o, "position", &vec3s(t.iter().map(|w| w.center_ws)));
    set(&o, "steer", &f64s(t.iter().map(|w| w.steer)));
    set(&o, "spin", &f64s(st.iter().map(|w| w.spin)));
    set(
        &o,
        "angularVelocity",
        &f64s(t.iter().map(|w| w.angular_velocity)),
    );
    set(
        &o,
        "suspensionLength",
        &f64s(t.iter().map(|w| w.suspension_length)),
    );
    set(&o, "inContact", &flags(t.iter().map(|w| w.in_contact)));
    set(&o, "sliding", &flags(t.iter().map(|w| w.sliding)));
    set(
        &o,
        "contactPoint",
        &vec3s(t.iter().map(|w| w.contact_point_ws)),
    );
    set(&o, "normal", &vec3s(t.iter().map(|w| w.normal_ws)));
    set(&o, "load", &f64s(t.iter().map(|w| w.load)));
    set(
        &o,
        "normalImpulse",
        &f64s(t.iter().map(|w| w.normal_impulse)),
    );
    set(
        &o,
        "longitudinalImpulse",
        &f64s(t.iter().map(|w| w.longitudinal_impulse)),
    );
    set(
        &o,
        "lateralImpulse",
        &f64s(t.iter().map(|w| w.lateral_impulse)),
    );
    set(&o, "slipAngle", &f64s(t.iter().map(|w| w.slip_angle)));
    set(&o, "slipRatio", &f64s(t.iter().map(|w| w.slip_ratio)));
    set(&o, "gripUse", &f64s(t.iter().map(|w| w.grip_use)));
    set(&o, "driveTorque", &f64s(t.iter().map(|w| w.drive_torque)));
    set(&o, "brakeTorque", &f64s(t.iter().map(|w| w.brake_torque)));
    let surfaces = Array::new();
    for w in t {
        surfaces.push(&w.surface.map_or(JsValue::NULL, |s| s.name().into()));
    }
    set(&o, "surface", &surfaces.into());
    o.into()
}

/// The whole car's telemetry of the last step.
fn car_telemetry_of(v: &wallwheel::Vehicle) -> JsValue {
    let c = v.vehicle_telemetry();
    let o = Object::new();
    set(&o, "rpm", &c.engine_rpm.into());
    set(&o, "gear", &c.gear.into());
    set(&o, "clutch", &c.clutch.into());
    set(&o, "throttle", &c.throttle.into());
    set(&o, "abs", &c.abs.into());
    set(&o, "tcs", &c.tcs.into());
    set(&o, "esc", &c.esc.into());
    o.into()
}

fn state_hash(s: &VehicleState) -> String {
    let mut h = HASH_SEED;
    s.hash_into(&mut h);
    hex(h)
}

// ---------------------------------------------------------------------------------------------
// Vehicle

/// One car: settings, wheel model, state and the last step's telemetry.
#[wasm_bindgen]
pub struct Vehicle {
    inner: wallwheel::Vehicle,
}

#[wasm_bindgen]
impl Vehicle {
    /// A car at rest at the origin (call `place`). Options: `preset` (a name of `presets()`,
    /// default "bmw320i"), `model` (a name of `models()`, default "default"), `settings` (an
    /// object of the library's flat setting keys, as `preset(name)` gives them, replacing the
    /// preset's values).
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "VehicleOptions")] options: Option<JsValue>,
    ) -> Result<Vehicle, JsValue> {
        Ok(Vehicle {
            inner: vehicle_from(&options.unwrap_or(JsValue::UNDEFINED), "options", &[])?,
        })
    }

    /// Put the car at rest on the ground under `(x, z)` (m; the highest surface there, or with
    /// `y` the highest at or below y + 2 m), facing `heading` (rad: 0 faces +Z, π/2 faces +X),
    /// moving forward at `speed` (m/s), its suspension at static equilibrium.
    pub fn place(
        &mut self,
        ground: &Ground,
        #[wasm_bindgen(unchecked_param_type = "Placement")] placement: Option<JsValue>,
    ) -> Result<(), JsValue> {
        let p = placement_from(&placement.unwrap_or(JsValue::UNDEFINED), "placement")?;
        self.inner
            .place(&ground.at(), p)
            .map_err(|e| place_error(e, "placement"))
    }

    /// Advance by `dt` s ((0, 0.1]) with the driver's `controls` (the library's keys:
    /// `throttle`, `brake`, `clutch` in [0, 1], `steer` in rad (+ left), `handbrake`,
    /// `reverse`, `shift_up`, `shift_down`, `abs_off`, `tcs_off`, `esc_off`; missing keys are 0
    /// or false).
    pub fn step(
        &mut self,
        ground: &Ground,
        #[wasm_bindgen(unchecked_param_type = "Controls")] controls: JsValue,
        dt: f64,
    ) -> Result<(), JsValue> {
        let c = controls_from(&controls, "controls")?;
        self.inner
            .step(&ground.at(), &c, dt)
            .map_err(|e| step_error(e, "controls"))
    }

    /// Centre of mass (world, m): `[x, y, z]`.
    #[wasm_bindgen(getter)]
    pub fn position(&self) -> Vec<f64> {
        self.inner.body().position_ws.to_array().to_vec()
    }

    /// Orientation, vehicle frame to world, as a unit quaternion `[x, y, z, w]` (three.js's
    /// `Quaternion.fromArray` order).
    #[wasm_bindgen(getter)]
    pub fn orientation(&self) -> Vec<f64> {
        let q = self.inner.body().orientation;
        vec![q.x, q.y, q.z, q.w]
    }

    /// Velocity of the centre of mass (world, m/s).
    #[wasm_bindgen(getter)]
    pub fn velocity(&self) -> Vec<f64> {
        self.inner.body().velocity_ws.to_array().to_vec()
    }

    /// Angular velocity (world, rad/s).
    #[wasm_bindgen(getter, js_name = angularVelocity)]
    pub fn angular_velocity(&self) -> Vec<f64> {
        self.inner.body().angular_velocity_ws.to_array().to_vec()
    }

    /// Speed of the centre of mass (m/s), ≥ 0.
    #[wasm_bindgen(getter)]
    pub fn speed(&self) -> f64 {
        self.inner.body().velocity_ws.length()
    }

    /// Front steering angle after the rate limit (rad, + left).
    #[wasm_bindgen(getter)]
    pub fn steer(&self) -> f64 {
        self.inner.state().steer
    }

    /// Simulated time (s).
    #[wasm_bindgen(getter)]
    pub fn time(&self) -> f64 {
        self.inner.state().time
    }

    /// The drift parameter μ ([0, 1]) the next step's imaginary walls use at this speed.
    #[wasm_bindgen(getter, js_name = driftParameter)]
    pub fn drift_parameter(&self) -> f64 {
        self.inner.drift_parameter()
    }

    /// The wheel model's name.
    #[wasm_bindgen(getter)]
    pub fn model(&self) -> String {
        self.inner.model().name().into()
    }

    /// Switch the wheel model (a name of `models()`); the state is kept.
    #[wasm_bindgen(js_name = setModel)]
    pub fn set_model(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "string")] model: JsValue,
    ) -> Result<(), JsValue> {
        let name = string_arg(&model, "model")?;
        self.inner.set_model(model_named(&name, "model")?);
        Ok(())
    }

    /// The settings as a plain object (flat keys).
    #[wasm_bindgen(unchecked_return_type = "VehicleSettings")]
    pub fn settings(&self) -> JsValue {
        settings_value(self.inner.settings())
    }

    /// Replace some settings (an object of flat keys over the current settings); the state is
    /// kept.
    #[wasm_bindgen(js_name = setSettings)]
    pub fn set_settings(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Partial<VehicleSettings>")] settings: JsValue,
    ) -> Result<(), JsValue> {
        let s = merge_settings(self.inner.settings().clone(), &settings)?;
        self.inner
            .set_settings(s)
            .map_err(|e| out_of_range(&format!("settings.{}", e.field), &e.value, &e.expected))
    }

    /// The last step's per-wheel telemetry as typed arrays (wheel i at index i; vectors at
    /// 3i..3i+3): what drawing needs (`position` of the wheel centre, `steer`, `spin` angle,
    /// `suspensionLength`) and more.
    #[wasm_bindgen(unchecked_return_type = "WheelTelemetry")]
    pub fn wheels(&self) -> JsValue {
        wheels_of(&self.inner)
    }

    /// The last step's telemetry of the whole car: engine rpm, gear, clutch, throttle after
    /// the assists, and whether ABS, TCS and ESC acted.
    #[wasm_bindgen(unchecked_return_type = "CarTelemetry")]
    pub fn telemetry(&self) -> JsValue {
        car_telemetry_of(&self.inner)
    }

    /// Apply an impulse `impulse` (world, N·s, `[x, y, z]`) at world point `point` (m):
    /// collisions the game resolves itself.
    #[wasm_bindgen(js_name = applyImpulse)]
    pub fn apply_impulse(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "ArrayLike<number>")] impulse: JsValue,
        #[wasm_bindgen(unchecked_param_type = "ArrayLike<number>")] point: JsValue,
    ) -> Result<(), JsValue> {
        let v = |a: &JsValue, field: &str| match heights_from(a, field)?.as_slice() {
            [x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => {
                Ok(Vec3::new(*x, *y, *z))
            }
            _ => Err(named(field, "must be [x, y, z], three finite numbers")),
        };
        self.inner
            .apply_impulse(v(&impulse, "impulse")?, v(&point, "point")?)
            .map_err(|e| named(e.field, e))
    }

    /// The whole dynamic state as checksummed bytes (`restore` continues bit-identically).
    pub fn snapshot(&self) -> Vec<u8> {
        self.inner.snapshot().to_bytes()
    }

    /// Continue from `snapshot()` bytes.
    pub fn restore(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Uint8Array")] bytes: JsValue,
    ) -> Result<(), JsValue> {
        let bytes = bytes_arg(&bytes, "snapshot")?;
        let s = VehicleState::from_bytes(&bytes).map_err(|e| named("snapshot", e))?;
        self.inner.restore(&s).map_err(|e| named("snapshot", e))
    }

    /// FNV-1a 64 of the state's bit patterns, as 16 hex digits: equal hashes, equal states.
    pub fn hash(&self) -> String {
        state_hash(self.inner.state())
    }

    /// An independent copy of this car.
    #[wasm_bindgen(js_name = clone)]
    pub fn copy(&self) -> Vehicle {
        Vehicle {
            inner: self.inner.clone(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Fleet

/// The most cars a fleet may hold.
const MAX_CARS: usize = 100_000;

/// Many independent cars stepped together on one ground (the library's `Fleet`; on wasm, one
/// thread). Each car's step is exactly `Vehicle.step`.
#[wasm_bindgen]
pub struct Fleet {
    inner: wallwheel::Fleet,
}

#[wasm_bindgen]
impl Fleet {
    /// `count` cars ([0, 100000]) of one `preset`, `model` and `settings` (as for `Vehicle`),
    /// all at the origin until placed.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "FleetOptions")] options: JsValue,
    ) -> Result<Fleet, JsValue> {
        let count = match object(&options, "options")? {
            Some(o) => whole(&get(&o, "count"), "options.count", 0, MAX_CARS)?,
            None => return Err(named("options", "must be an object with count")),
        };
        let car = vehicle_from(&options, "options", &["count"])?;
        Ok(Fleet {
            inner: wallwheel::Fleet::from_vehicles(vec![car; count]),
        })
    }

    /// Number of cars.
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> usize {
        self.inner.len()
    }

    /// Add a copy of `vehicle`; its index is the previous `length`.
    pub fn push(&mut self, vehicle: &Vehicle) -> Result<(), JsValue> {
        if self.inner.len() >= MAX_CARS {
            return Err(named(
                "fleet",
                format!("has {MAX_CARS} cars, the most it may hold"),
            ));
        }
        self.inner.push(vehicle.inner.clone());
        Ok(())
    }

    fn car(&self, index: usize) -> Result<&wallwheel::Vehicle, JsValue> {
        self.inner
            .vehicles()
            .get(index)
            .ok_or_else(|| self.bad_index(index))
    }

    fn bad_index(&self, index: usize) -> JsValue {
        out_of_range("index", index, &format!("in [0, {})", self.inner.len()))
    }

    /// Place car `index` (see `Vehicle.place`).
    pub fn place(
        &mut self,
        index: usize,
        ground: &Ground,
        #[wasm_bindgen(unchecked_param_type = "Placement")] placement: Option<JsValue>,
    ) -> Result<(), JsValue> {
        let p = placement_from(&placement.unwrap_or(JsValue::UNDEFINED), "placement")?;
        let n = self.inner.len();
        let car = self
            .inner
            .vehicles_mut()
            .get_mut(index)
            .ok_or_else(|| out_of_range("index", index, &format!("in [0, {n})")))?;
        car.place(&ground.at(), p)
            .map_err(|e| place_error(e, "placement"))
    }

    /// Step every car by `dt` s: `controls[i]` drives car `i` (one object per car). A refused
    /// car is left unchanged and the error names the car of the lowest index.
    pub fn step(
        &mut self,
        ground: &Ground,
        #[wasm_bindgen(unchecked_param_type = "Controls[]")] controls: JsValue,
        dt: f64,
    ) -> Result<(), JsValue> {
        if !Array::is_array(&controls) {
            return Err(named(
                "controls",
                "must be an array of controls, one per car",
            ));
        }
        let a: &Array = controls.unchecked_ref();
        let c = a
            .iter()
            .enumerate()
            .map(|(i, c)| controls_from(&c, &format!("controls[{i}]")))
            .collect::<Result<Vec<_>, _>>()?;
        self.inner.step(&ground.at(), &c, dt).map_err(|e| match e {
            wallwheel::FleetStepError::Car { index, error } => {
                step_error(error, &format!("controls[{index}]"))
            }
            other => named("controls", other),
        })
    }

    /// Every car's centre of mass (world, m): car i at 3i..3i+3.
    pub fn positions(&self) -> Vec<f64> {
        self.inner
            .vehicles()
            .iter()
            .flat_map(|v| v.body().position_ws.to_array())
            .collect()
    }

    /// Every car's orientation quaternion: car i's `[x, y, z, w]` at 4i..4i+4.
    pub fn orientations(&self) -> Vec<f64> {
        self.inner
            .vehicles()
            .iter()
            .flat_map(|v| {
                let q = v.body().orientation;
                [q.x, q.y, q.z, q.w]
            })
            .collect()
    }

    /// Every car's velocity (world, m/s): car i at 3i..3i+3.
    pub fn velocities(&self) -> Vec<f64> {
        self.inner
            .vehicles()
            .iter()
            .flat_map(|v| v.body().velocity_ws.to_array())
            .collect()
    }

    /// Car `index`'s per-wheel telemetry (see `Vehicle.wheels`).
    #[wasm_bindgen(unchecked_return_type = "WheelTelemetry")]
    pub fn wheels(&self, index: usize) -> Result<JsValue, JsValue> {
        Ok(wheels_of(self.car(index)?))
    }

    /// Car `index`'s telemetry (see `Vehicle.telemetry`).
    #[wasm_bindgen(unchecked_return_type = "CarTelemetry")]
    pub fn telemetry(&self, index: usize) -> Result<JsValue, JsValue> {
        Ok(car_telemetry_of(self.car(index)?))
    }

    /// A copy of car `index` as a `Vehicle`.
    pub fn vehicle(&self, index: usize) -> Result<Vehicle, JsValue> {
        Ok(Vehicle {
            inner: self.car(index)?.clone(),
        })
    }

    /// The states of all cars folded in index order into one FNV-1a 64 hash (16 hex digits).
    pub fn hash(&self) -> String {
        hex(self.inner.hash())
    }
}

#[wasm_bindgen(typescript_custom_section)]
const TYPES: &str = r#"
/** Where and how `place` puts a car down. Angles in rad, distances in m. */
export interface Placement {
  /** World X (m) of the centre of mass; default 0. */
  x?: number;
  /** World Z (m); default 0. */
  z?: number;
  /** Heading (rad about +Y): 0 faces +Z, π/2 faces +X; default 0. */
  heading?: number;
  /** Speed forward along the ground (m/s); default 0. */
  speed?: number;
  /** Look for the ground at or below y + 2 m (on a bridge or under it); default: the highest surface. */
  y?: number;
}
/** A surface name. */
export type SurfaceName = "asphalt" | "concrete" | "gravel" | "grass" | "sand" | "ice";
/** A wheel model name. */
export type ModelName = "default" | "paper" | "angular-velocity" | "front-wheel" | "pacejka";
/** A preset name. */
export type PresetName = "bmw320i" | "sport" | "hatchback" | "rally" | "bench-box";
export interface SurfaceOptions {
  /** The surface (default "asphalt"). */
  surface?: SurfaceName;
  /** Coulomb friction, [0, 10]; default the surface's typical value (asphalt 1.0, grass 0.55, ice 0.1). */
  friction?: number;
  /** Gravitational acceleration along −Y (m/s²), [0, 100]; default 9.81. */
  gravity?: number;
}
export interface PlaneOptions extends SurfaceOptions {
  /** Tilt about Z (rad, [0, 1.5]): downhill is +X; default 0. */
  slope?: number;
  /** Height at x = 0 (m); default 0. */
  height?: number;
}
export interface HeightfieldOptions extends SurfaceOptions {
  /** Vertices along X, [2, 4096]. */
  nx: number;
  /** Vertices along Z, [2, 4096]. */
  nz: number;
  /** Vertex spacing (m), > 0. */
  cell: number;
  /** World [x, z] of vertex (0, 0) (m); default [0, 0]. */
  origin?: [number, number];
  /** nx·nz heights (m), row by row along X: heights[j·nx + i] is vertex (i, j). */
  heights: Float32Array | Float64Array | number[];
}
export interface MeshOptions extends SurfaceOptions {
  /** x, y, z of each vertex (world, m): a three.js BufferGeometry's position array. */
  vertices: Float32Array | Float64Array | number[];
  /** Three vertex indices a triangle: a BufferGeometry's index array. */
  indices: Uint32Array | Uint16Array | Uint8Array | number[];
  /** Several surfaces, in place of `surface` and `friction`: triangle k is of surfaces[triangleSurfaces[k]] (1 to 256). */
  surfaces?: { surface?: SurfaceName; friction?: number }[];
  /** Each triangle's index into `surfaces`; missing ones 0. */
  triangleSurfaces?: Uint8Array | Uint16Array | Uint32Array | number[];
}
export interface GroundSample {
  /** Height (m). */
  height: number;
  /** Upward unit normal [x, y, z]. */
  normal: Float64Array;
  surface: SurfaceName;
  friction: number;
}
export interface VehicleOptions {
  /** The base settings (default "bmw320i"). */
  preset?: PresetName;
  /** The wheel model (default "default"). */
  model?: ModelName;
  /** Settings replacing the preset's, by the library's flat keys. */
  settings?: Partial<VehicleSettings>;
}
export interface FleetOptions extends VehicleOptions {
  /** Number of cars, [0, 100000]. */
  count: number;
}
/** Per-wheel telemetry of the last step: wheel i (0 FL, 1 FR, 2 RL, 3 RR) at index i, vectors at 3i..3i+3. World frame, SI units. */
export interface WheelTelemetry {
  /** Wheel centres (m), 12 numbers. */
  position: Float64Array;
  /** Each wheel's steering angle (rad, + left). */
  steer: Float64Array;
  /** Rotation angle about the axle for drawing (rad, + rolling forward), [0, 2π). */
  spin: Float64Array;
  /** Angular velocity about the axle (rad/s, + rolling forward). */
  angularVelocity: Float64Array;
  /** Suspension length, mount to wheel centre along the body's −Y (m). */
  suspensionLength: Float64Array;
  /** 1 where the wheel touched the ground in the step. */
  inContact: Uint8Array;
  /** 1 where the tyre slid (at the friction limit, or sideways faster than `skid_speed`). */
  sliding: Uint8Array;
  /** Contact points on the ground (m), 12 numbers; meaningful where inContact. */
  contactPoint: Float64Array;
  /** Ground normals at the contacts (unit), 12 numbers. */
  normal: Float64Array;
  /** Wheel loads (N), ≥ 0. */
  load: Float64Array;
  /** Normal impulses this step (N·s). */
  normalImpulse: Float64Array;
  /** Longitudinal impulses (N·s, + along the wheel's heading). */
  longitudinalImpulse: Float64Array;
  /** Lateral impulses (N·s, + toward the wheel's left). */
  lateralImpulse: Float64Array;
  /** Slip angles (rad), [−π/2, π/2]. */
  slipAngle: Float64Array;
  /** Slip ratios (+ spinning, −1 locked). */
  slipRatio: Float64Array;
  /** Grip use |J| / (μ N); 1 at the friction limit. */
  gripUse: Float64Array;
  /** Drive torque (N·m, + forward), mean over the step. */
  driveTorque: Float64Array;
  /** Brake torque (N·m, ≥ 0), mean over the step. */
  brakeTorque: Float64Array;
  /** The surface under each wheel, or null off the ground. */
  surface: (SurfaceName | null)[];
}
/** The whole car's telemetry of the last step. */
export interface CarTelemetry {
  /** Engine speed (rpm), ≥ 0. */
  rpm: number;
  /** Gear: −1 reverse, 0 neutral, 1… forward. */
  gear: number;
  /** Clutch engagement [0, 1]: 1 transmits fully. */
  clutch: number;
  /** Throttle after the speed limiter and the assists, [0, 1]. */
  throttle: number;
  /** The anti-lock brakes acted. */
  abs: boolean;
  /** Traction control acted. */
  tcs: boolean;
  /** Stability control acted. */
  esc: boolean;
}
"#;
