//! The `wallwheel/files` entry's module (feature `files`): `runScenario` (scenario text, the
//! TOML parser and the runner: the CLI's hash and CSV) and `meshFile` (glTF/GLB/OBJ bytes to
//! the plain arrays that `Ground.mesh` of the `wallwheel` entry takes).

use crate::{
    bytes_arg, check_keys, get, hex, named, number, object, out_of_range, set, string, string_arg,
    surface_from,
};
use js_sys::{Array, Float64Array, Object, Reflect, Uint32Array, Uint8Array};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use wallwheel::ground::load::{MeshFormat, MeshOptions};
use wallwheel::scenario::{csv_header, Sample, Scenario, ScenarioError};
use wallwheel::{MeshError, SurfaceKind};
use wasm_bindgen::prelude::*;

// ---------------------------------------------------------------------------------------------
// Mesh files

/// A triangle mesh from a file's bytes (a Uint8Array), as plain arrays for `Ground.mesh` of
/// the `wallwheel` entry (objects of one wasm module cannot go to another): `format` "glb",
/// "gltf" (buffers embedded or as data URIs) or "obj"; `scale` (file units to m, default 1);
/// `surfaces` (material or object name → surface name; a name that starts with a surface's
/// name, like "grass_01", is that surface); `surface` for every other triangle (default
/// "asphalt"), `friction` overriding its value. Returns `{ vertices (Float64Array, x, y, z of
/// each vertex, world m, the glTF nodes' transforms applied), indices (Uint32Array, three a
/// triangle, degenerate ones dropped), surfaces ([{ surface, friction }]), triangleSurfaces
/// (Uint8Array, each triangle's index into surfaces) }`: `Ground.mesh` of it is the mesh a
/// scenario's `[terrain] kind = "mesh"` drives on, bit for bit.
#[wasm_bindgen(js_name = meshFile, unchecked_return_type = "MeshData")]
pub fn mesh_file(
    #[wasm_bindgen(unchecked_param_type = "Uint8Array")] bytes: JsValue,
    #[wasm_bindgen(unchecked_param_type = "MeshFileOptions")] options: JsValue,
) -> Result<JsValue, JsValue> {
    let bytes = bytes_arg(&bytes, "bytes")?;
    let o = object(&options, "options")?
        .ok_or_else(|| named("options", "must be an object with format"))?;
    check_keys(
        &o,
        &["format", "scale", "surfaces", "surface", "friction"],
        "options",
    )?;
    let format = match string(&o, "format", "options")?.as_deref() {
        Some("glb" | "gltf") => MeshFormat::Gltf,
        Some("obj") => MeshFormat::Obj,
        other => {
            return Err(named(
                "options.format",
                format!(
                    "{}: expected \"glb\", \"gltf\" or \"obj\"",
                    other.map_or("undefined".into(), |f| format!(
                        "\"{}\"",
                        wallwheel::text::one_line(f)
                    ))
                ),
            ))
        }
    };
    let scale = number(&o, "scale", "options", 1.0)?;
    if scale <= 0.0 {
        return Err(out_of_range("options.scale", scale, "finite and > 0"));
    }
    let mut surfaces = Vec::new();
    if let Some(map) = object(&get(&o, "surfaces"), "options.surfaces")? {
        for k in Object::keys(&map).iter() {
            let name = k.as_string().unwrap_or_default();
            let field = format!("options.surfaces.{name}");
            let kind = Reflect::get(&map, &k)
                .ok()
                .and_then(|v| v.as_string())
                .and_then(|v| SurfaceKind::from_name(&v));
            let kind = kind.ok_or_else(|| {
                named(
                    &field,
                    format!(
                        "must be a surface name: one of {}",
                        SurfaceKind::ALL.map(|k| k.name()).join(", ")
                    ),
                )
            })?;
            surfaces.push((name, kind.surface()));
        }
    }
    let options = MeshOptions {
        scale,
        default: surface_from(&o, "options")?,
        surfaces,
    };
    let m = wallwheel::ground::load::mesh_from_bytes(&bytes, format, None, &options)
        .map_err(|e| named("bytes", e))?;
    let o = Object::new();
    let xyz: Vec<f64> = m.vertices().iter().flat_map(|v| v.to_array()).collect();
    set(&o, "vertices", &Float64Array::from(&xyz[..]).into());
    let idx: Vec<u32> = m.triangles().iter().flatten().copied().collect();
    set(&o, "indices", &Uint32Array::from(&idx[..]).into());
    let surfaces: Array = m
        .surfaces()
        .iter()
        .map(|s| {
            let e = Object::new();
            set(&e, "surface", &s.kind.name().into());
            set(&e, "friction", &s.friction.into());
            JsValue::from(e)
        })
        .collect();
    set(&o, "surfaces", &surfaces.into());
    set(
        &o,
        "triangleSurfaces",
        &Uint8Array::from(m.surface_indices()).into(),
    );
    Ok(o.into())
}

// ---------------------------------------------------------------------------------------------
// Scenarios

/// A scenario's trajectory: the hash `wallwheel hash` prints and the CSV `wallwheel run --out`
/// writes, byte for byte. A mesh terrain's `path` is looked up in `files`, as the scenario
/// writes it (a module has no file system).
pub fn scenario_csv(
    text: &str,
    files: &BTreeMap<PathBuf, Vec<u8>>,
) -> Result<(u64, String), ScenarioError> {
    let read = |p: &Path| -> Result<Vec<u8>, MeshError> {
        files.get(p).cloned().ok_or_else(|| {
            MeshError::Read(
                "not among the files given to runScenario (options.files, by the path as the scenario writes it)"
                    .into(),
            )
        })
    };
    let s = Scenario::parse_with(text, None, &read)?;
    let mut csv = csv_header();
    csv.push('\n');
    let r = s.run(|v| {
        csv.push_str(&Sample::of(v).csv_row());
        csv.push('\n');
    })?;
    Ok((r.hash, csv))
}

#[wasm_bindgen]
extern "C" {
    /// runScenario's options (typed in the .d.ts; checked by run_scenario).
    #[wasm_bindgen(typescript_type = "ScenarioOptions")]
    pub type ScenarioOptions;
}

/// Run scenario text (TOML, the format of docs/scenario.md) as `wallwheel run` does:
/// `{ hash, csv, steps }`, the trajectory hash (16 hex digits) and the CSV text byte for byte.
/// A mesh terrain's file comes from `options.files` (`{ "meshes/a.glb": Uint8Array }`, by the
/// path as the scenario writes it). An invalid scenario throws an `Error` naming the line and
/// the field (`field`, `line`, `column` properties).
#[wasm_bindgen(js_name = runScenario, unchecked_return_type = "ScenarioResult")]
pub fn run_scenario(
    #[wasm_bindgen(unchecked_param_type = "string")] text: JsValue,
    options: Option<ScenarioOptions>,
) -> Result<JsValue, JsValue> {
    let text = string_arg(&text, "text")?;
    let mut files = BTreeMap::new();
    let options: JsValue = options.map_or(JsValue::UNDEFINED, Into::into);
    if let Some(o) = object(&options, "options")? {
        check_keys(&o, &["files"], "options")?;
        if let Some(f) = object(&get(&o, "files"), "options.files")? {
            for k in Object::keys(&f).iter() {
                let name = k.as_string().unwrap_or_default();
                let v = Reflect::get(&f, &k).unwrap_or(JsValue::UNDEFINED);
                let bytes = bytes_arg(&v, &format!("options.files.{name}"))?;
                files.insert(PathBuf::from(name), bytes);
            }
        }
    }
    let (hash, csv) = scenario_csv(&text, &files).map_err(|e| {
        let err = js_sys::Error::new(&e.to_string());
        let _ = Reflect::set(
            &err,
            &"field".into(),
            &e.field.map_or(JsValue::UNDEFINED, |f| f.into()),
        );
        if let Some((l, c)) = e.line {
            let _ = Reflect::set(&err, &"line".into(), &(l as f64).into());
            let _ = Reflect::set(&err, &"column".into(), &(c as f64).into());
        }
        JsValue::from(err)
    })?;
    let o = Object::new();
    set(&o, "steps", &((csv.lines().count() - 1) as f64).into());
    set(&o, "hash", &hex(hash).into());
    set(&o, "csv", &csv.into());
    Ok(o.into())
}

#[wasm_bindgen(typescript_custom_section)]
const TYPES: &str = r#"
export interface MeshFileOptions {
  /** The file's format. */
  format: "glb" | "gltf" | "obj";
  /** File units to m (> 0); default 1. */
  scale?: number;
  /** Material or object name → its surface. */
  surfaces?: Record<string, import("./bindings.js").SurfaceName>;
  /** The surface of every other triangle (default "asphalt"). */
  surface?: import("./bindings.js").SurfaceName;
  /** Coulomb friction of that surface, [0, 10]; default its typical value. */
  friction?: number;
}
/** A mesh file's triangles as plain arrays: `Ground.mesh(data)` of the `wallwheel` entry drives on them (add `gravity` to the object to change it). */
export interface MeshData {
  /** x, y, z of each vertex (world m, the file's node transforms and scale applied). */
  vertices: Float64Array;
  /** Three vertex indices a triangle (degenerate triangles dropped). */
  indices: Uint32Array;
  /** The surfaces the triangles use. */
  surfaces: { surface: import("./bindings.js").SurfaceName; friction: number }[];
  /** Each triangle's index into `surfaces`. */
  triangleSurfaces: Uint8Array;
}
export interface ScenarioOptions {
  /** A mesh terrain's files, by the path as the scenario writes it. */
  files?: Record<string, Uint8Array>;
}
export interface ScenarioResult {
  /** The trajectory hash, as `wallwheel hash` prints it (16 hex digits). */
  hash: string;
  /** The CSV that `wallwheel run --out` writes, byte for byte (header and one row per step). */
  csv: string;
  /** Number of steps run. */
  steps: number;
}
"#;

#[cfg(test)]
mod tests {
    /// The CSV is the header and one row per step, each line ending in a newline, and the hash
    /// is the runner's.
    #[test]
    fn scenario_csv_is_header_and_a_row_per_step() {
        let text = "dt = 0.01\nduration = 0.5\n[[controls]]\nt = 0\nthrottle = 1\n";
        let none = std::collections::BTreeMap::new();
        let (hash, csv) = super::scenario_csv(text, &none).unwrap();
        let s = wallwheel::scenario::Scenario::parse(text).unwrap();
        assert_eq!(hash, s.run(|_| {}).unwrap().hash);
        let lines: Vec<&str> = csv.split_terminator('\n').collect();
        assert_eq!(lines.len(), 51);
        assert_eq!(lines[0], wallwheel::scenario::csv_header());
        assert!(csv.ends_with('\n'));
        assert!(lines[50].starts_with("0.5"), "{}", lines[50]);
        let e = super::scenario_csv("dt = 7\nduration = 1\n", &none).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("dt"));
    }
}
