//! Loading triangle meshes from glTF 2.0 (`.gltf`, `.glb`) and Wavefront OBJ files, with
//! surfaces from material and object names.
//!
//! Every triangle of every mesh primitive (glTF: of the default scene, node transforms
//! applied; OBJ: every face, polygons fanned into triangles) becomes ground. Its surface comes
//! from its names, material first, then object (glTF: the mesh, then the node; OBJ: `usemtl`,
//! then `o`/`g`), each tried against [`MeshOptions::surfaces`] (exact name), then as a
//! surface kind itself (`grass`, `Grass.001` and `grass_verge` are grass: the name's leading
//! letters, any case), and otherwise [`MeshOptions::default`]. Points and lines are ignored.
//! Files are read whole with a cap ([`MAX_MESH_BYTES`]); the triangles are counted before any
//! is built, so more than [`Mesh::MAX_TRIANGLES`] is an error before the memory is spent.

use super::mesh::{Mesh, MeshError};
use super::{Surface, SurfaceKind};
use crate::math::Vec3;
use std::path::Path;

/// The largest mesh file read: 512 MiB.
pub const MAX_MESH_BYTES: u64 = 512 << 20;

/// How a mesh file's names become surfaces, and its scale.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshOptions {
    /// Uniform scale from file units to m, finite and > 0.
    pub scale: f64,
    /// The surface of every triangle whose names match nothing.
    pub default: Surface,
    /// Names (material or object, exact) and the surface they stand for; tried first.
    pub surfaces: Vec<(String, Surface)>,
}

impl Default for MeshOptions {
    fn default() -> Self {
        MeshOptions {
            scale: 1.0,
            default: Surface::ASPHALT,
            surfaces: Vec::new(),
        }
    }
}

impl MeshOptions {
    /// The surface for a triangle with these names (most specific first).
    pub fn surface_for(&self, names: &[Option<&str>]) -> Surface {
        for name in names.iter().flatten() {
            if let Some((_, s)) = self.surfaces.iter().find(|(n, _)| n == name) {
                return *s;
            }
        }
        for name in names.iter().flatten() {
            let head: String = name
                .chars()
                .take_while(|c| c.is_ascii_alphabetic())
                .collect::<String>()
                .to_ascii_lowercase();
            if let Some(k) = SurfaceKind::from_name(&head) {
                return k.surface();
            }
        }
        self.default
    }
}

/// The mesh file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    Obj,
    /// glTF 2.0, JSON (`.gltf`) or binary (`.glb`): the parser tells them apart.
    Gltf,
}

impl MeshFormat {
    /// The format of a file by its extension (any case).
    pub fn of_path(path: &Path) -> Result<MeshFormat, MeshError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "obj" => Ok(MeshFormat::Obj),
            "gltf" | "glb" => Ok(MeshFormat::Gltf),
            _ => Err(MeshError::Unsupported(if ext.is_empty() {
                "(no extension)".into()
            } else {
                format!(".{}", crate::text::shown(&ext))
            })),
        }
    }
}

/// Reads a file for the loaders: its bytes, or why not.
pub type ReadFile<'a> = &'a dyn Fn(&Path) -> Result<Vec<u8>, MeshError>;

/// Read and build the mesh in `path` (`.obj`, `.gltf` or `.glb`). A `.gltf` may name buffer
/// files beside it (or hold them as data URIs); an `.obj` its `.mtl` (only the material names
/// matter, and those come from its `usemtl` lines, so the `.mtl` is not read).
pub fn load_mesh(path: &Path, options: &MeshOptions) -> Result<Mesh, MeshError> {
    load_mesh_with(path, options, &read_file)
}

/// [`load_mesh`], reading the file (and a `.gltf`'s buffer files) with `read`: from memory, in
/// a browser.
pub fn load_mesh_with(
    path: &Path,
    options: &MeshOptions,
    read: ReadFile,
) -> Result<Mesh, MeshError> {
    let format = MeshFormat::of_path(path)?;
    let bytes = read(path)?;
    let folder = path.parent().unwrap_or(Path::new(""));
    mesh_from_bytes_with(&bytes, format, Some(folder), options, read)
}

/// Build a mesh from a file's bytes. `folder` is where a `.gltf`'s external buffers are
/// (`None`: only embedded buffers and data URIs).
pub fn mesh_from_bytes(
    bytes: &[u8],
    format: MeshFormat,
    folder: Option<&Path>,
    options: &MeshOptions,
) -> Result<Mesh, MeshError> {
    mesh_from_bytes_with(bytes, format, folder, options, &read_file)
}

fn mesh_from_bytes_with(
    bytes: &[u8],
    format: MeshFormat,
    folder: Option<&Path>,
    options: &MeshOptions,
    read: ReadFile,
) -> Result<Mesh, MeshError> {
    if !(options.scale.is_finite() && options.scale > 0.0) {
        return Err(MeshError::Format(format!(
            "scale = {}: must be finite and > 0",
            options.scale
        )));
    }
    let soup = match format {
        MeshFormat::Obj => obj(bytes, options)?,
        MeshFormat::Gltf => gltf(bytes, folder, options, read)?,
    };
    soup.build()
}

/// Read a file from disk with the [`MAX_MESH_BYTES`] cap.
pub fn read_file(path: &Path) -> Result<Vec<u8>, MeshError> {
    crate::files::read_capped(path, MAX_MESH_BYTES).map_err(|e| MeshError::Read(e.to_string()))
}

/// Triangles as they are read, before [`Mesh::new`].
#[derive(Default)]
struct Soup {
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    surface_of: Vec<u8>,
    surfaces: Vec<Surface>,
}

impl Soup {
    fn surface_index(&mut self, s: Surface) -> Result<u8, MeshError> {
        if let Some(k) = self.surfaces.iter().position(|t| *t == s) {
            return Ok(k as u8);
        }
        if self.surfaces.len() == 256 {
            return Err(MeshError::TooManySurfaces);
        }
        self.surfaces.push(s);
        Ok((self.surfaces.len() - 1) as u8)
    }

    fn build(self) -> Result<Mesh, MeshError> {
        Mesh::new(
            self.vertices,
            self.triangles,
            self.surface_of,
            self.surfaces,
        )
    }
}

fn check_count(count: u64) -> Result<(), MeshError> {
    if count > Mesh::MAX_TRIANGLES as u64 {
        return Err(MeshError::TooManyTriangles {
            count: count as usize,
        });
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// OBJ

fn obj(bytes: &[u8], options: &MeshOptions) -> Result<Soup, MeshError> {
    // First pass over the text: count the triangles (a face of n corners is n − 2) and collect
    // the material names `usemtl` uses, so that they survive without the .mtl file.
    let text = String::from_utf8_lossy(bytes);
    let mut count: u64 = 0;
    let mut names: Vec<String> = Vec::new();
    for line in text.lines() {
        let line = line.trim_start();
        if let Some(rest) = line.strip_prefix("f ").or_else(|| line.strip_prefix("f\t")) {
            count += (rest.split_whitespace().count() as u64).saturating_sub(2);
        } else if let Some(rest) = line.strip_prefix("usemtl ") {
            let n = rest.trim().to_string();
            if !names.contains(&n) {
                names.push(n);
            }
        }
    }
    check_count(count)?;
    let materials: Vec<tobj::Material> = names
        .iter()
        .map(|n| tobj::Material {
            name: n.clone(),
            ..Default::default()
        })
        .collect();
    let loader = |_: &Path| -> tobj::MTLLoadResult {
        let map = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i))
            .collect();
        Ok((materials.clone(), map))
    };
    let mut reader = std::io::BufReader::new(
        std::io::Cursor::new(b"mtllib wallwheel-material-names\n".to_vec())
            .chain(std::io::Cursor::new(bytes)),
    );
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _) = tobj::load_obj_buf(&mut reader, &opts, loader)
        .map_err(|e| MeshError::Format(format!("OBJ: {e}")))?;
    let mut soup = Soup::default();
    for m in &models {
        let mesh = &m.mesh;
        let material = mesh
            .material_id
            .and_then(|i| names.get(i))
            .map(String::as_str);
        let s = options.surface_for(&[material, Some(m.name.as_str())]);
        let s = soup.surface_index(s)?;
        let base = soup.vertices.len() as u64;
        for p in mesh.positions.chunks_exact(3) {
            soup.vertices
                .push(Vec3::new(p[0], p[1], p[2]) * options.scale);
        }
        for t in mesh.indices.chunks_exact(3) {
            let k = |i: u32| u32::try_from(base + i as u64).unwrap_or(u32::MAX);
            soup.triangles.push([k(t[0]), k(t[1]), k(t[2])]);
            soup.surface_of.push(s);
        }
    }
    Ok(soup)
}

use std::io::Read as _;

// ---------------------------------------------------------------------------------------------
// glTF

/// The glTF document of `bytes`, validated. gltf-json 1.4's validation looks up each
/// primitive's `POSITION` accessor before checking that it exists, and panics on an index past
/// the accessors (found by the `mesh` fuzzer): those indices are checked first.
fn gltf_document(bytes: &[u8]) -> Result<gltf::Gltf, MeshError> {
    use gltf::json::{mesh::Semantic, validation::Checked};
    let format = |e: gltf::Error| MeshError::Format(format!("glTF: {e}"));
    let raw = gltf::Gltf::from_slice_without_validation(bytes).map_err(format)?;
    let json = raw.document.into_json();
    let accessors = json.accessors.len();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let Some(a) = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
            else {
                continue;
            };
            if a.value() >= accessors {
                return Err(MeshError::Format(format!(
                    "glTF: meshes[{m}].primitives[{p}].attributes.POSITION = {}: the file has \
                     {accessors} accessors",
                    a.value()
                )));
            }
        }
    }
    let document = gltf::Document::from_json(json).map_err(format)?;
    Ok(gltf::Gltf {
        document,
        blob: raw.blob,
    })
}

fn gltf(
    bytes: &[u8],
    folder: Option<&Path>,
    options: &MeshOptions,
    read: ReadFile,
) -> Result<Soup, MeshError> {
    let g = gltf_document(bytes)?;
    let doc = &g.document;
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in doc.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => g.blob.clone().ok_or_else(|| {
                MeshError::Format(
                    "glTF: buffer refers to a binary chunk the file does not have".into(),
                )
            })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(data) = uri.strip_prefix("data:") {
                    let (_, payload) = data.split_once(";base64,").ok_or_else(|| {
                        MeshError::Format("glTF: a data URI that is not base64".into())
                    })?;
                    base64(payload)?
                } else {
                    let folder = folder.ok_or_else(|| {
                        MeshError::Format(format!(
                            "glTF: buffer \"{}\" is a separate file, and there is no folder to read it from",
                            crate::text::shown(uri)
                        ))
                    })?;
                    read(&folder.join(uri)).map_err(|e| {
                        MeshError::Read(format!("glTF buffer \"{}\": {e}", crate::text::shown(uri)))
                    })?
                }
            }
        };
        if (data.len() as u64) < b.length() as u64 {
            return Err(MeshError::Format(format!(
                "glTF: buffer {} holds {} bytes, declares {}",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        buffers.push(data);
    }
    let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => doc.nodes().collect(),
    };
    // Count first (instanced meshes count once per use).
    let mut count: u64 = 0;
    let mut stack: Vec<(gltf::Node, usize)> = roots.iter().map(|n| (n.clone(), 0)).collect();
    while let Some((node, depth)) = stack.pop() {
        if depth > 64 {
            return Err(MeshError::Format(
                "glTF: nodes nested more than 64 deep".into(),
            ));
        }
        if let Some(mesh) = node.mesh() {
            for p in mesh.primitives() {
                let n = match p.indices() {
                    Some(a) => a.count() as u64,
                    None => p
                        .get(&gltf::Semantic::Positions)
                        .map_or(0, |a| a.count() as u64),
                };
                count = count.saturating_add(match p.mode() {
                    gltf::mesh::Mode::Triangles => n / 3,
                    gltf::mesh::Mode::TriangleStrip | gltf::mesh::Mode::TriangleFan => {
                        n.saturating_sub(2)
                    }
                    _ => 0,
                });
            }
        }
        check_count(count)?;
        stack.extend(node.children().map(|c| (c, depth + 1)));
    }
    let mut soup = Soup::default();
    let mut stack: Vec<(gltf::Node, [[f64; 4]; 4])> =
        roots.into_iter().map(|n| (n, IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let local = node.transform().matrix().map(|c| c.map(|v| v as f64));
        let world = mat_mul(&parent, &local);
        if let Some(mesh) = node.mesh() {
            for p in mesh.primitives() {
                let triangles = match p.mode() {
                    gltf::mesh::Mode::Triangles
                    | gltf::mesh::Mode::TriangleStrip
                    | gltf::mesh::Mode::TriangleFan => p.mode(),
                    _ => continue,
                };
                // gltf 1.4's `read_indices` reaches `unreachable!()` on an index accessor that
                // is not an unsigned integer (found by the `mesh` fuzzer).
                if let Some(a) = p.indices() {
                    use gltf::accessor::{DataType, Dimensions};
                    let integer =
                        matches!(a.data_type(), DataType::U8 | DataType::U16 | DataType::U32);
                    if !integer || a.dimensions() != Dimensions::Scalar {
                        return Err(MeshError::Format(format!(
                            "glTF: meshes[{}].primitives[{}].indices: accessor {} holds {:?} {:?}, \
                             indices must be unsigned integer scalars (U8, U16 or U32)",
                            mesh.index(),
                            p.index(),
                            a.index(),
                            a.data_type(),
                            a.dimensions()
                        )));
                    }
                }
                let reader = p.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
                let positions: Vec<[f32; 3]> = reader
                    .read_positions()
                    .ok_or_else(|| MeshError::Format("glTF: a primitive without positions".into()))?
                    .collect();
                let indices: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..positions.len() as u32).collect(),
                };
                let s = options.surface_for(&[p.material().name(), mesh.name(), node.name()]);
                let s = soup.surface_index(s)?;
                let base = soup.vertices.len() as u64;
                for q in &positions {
                    let v = transform(&world, [q[0] as f64, q[1] as f64, q[2] as f64]);
                    soup.vertices.push(v * options.scale);
                }
                let k = |i: u32| u32::try_from(base + i as u64).unwrap_or(u32::MAX);
                let mut push = |a: u32, b: u32, c: u32| {
                    soup.triangles.push([k(a), k(b), k(c)]);
                    soup.surface_of.push(s);
                };
                match triangles {
                    gltf::mesh::Mode::Triangles => {
                        for t in indices.chunks_exact(3) {
                            push(t[0], t[1], t[2]);
                        }
                    }
                    gltf::mesh::Mode::TriangleStrip => {
                        for i in 2..indices.len() {
                            let (a, b, c) = (indices[i - 2], indices[i - 1], indices[i]);
                            if i % 2 == 0 {
                                push(a, b, c);
                            } else {
                                push(b, a, c);
                            }
                        }
                    }
                    _ => {
                        for i in 2..indices.len() {
                            push(indices[0], indices[i - 1], indices[i]);
                        }
                    }
                }
            }
        }
        stack.extend(node.children().map(|c| (c, world)));
    }
    Ok(soup)
}

const IDENTITY: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Column-major 4×4 product `a · b`.
fn mat_mul(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for (c, col) in m.iter_mut().enumerate() {
        for (r, v) in col.iter_mut().enumerate() {
            *v = a[0][r] * b[c][0] + a[1][r] * b[c][1] + a[2][r] * b[c][2] + a[3][r] * b[c][3];
        }
    }
    m
}

/// A point through a column-major affine matrix.
fn transform(m: &[[f64; 4]; 4], p: [f64; 3]) -> Vec3 {
    Vec3::new(
        m[0][0] * p[0] + m[1][0] * p[1] + m[2][0] * p[2] + m[3][0],
        m[0][1] * p[0] + m[1][1] * p[1] + m[2][1] * p[2] + m[3][1],
        m[0][2] * p[0] + m[1][2] * p[1] + m[2][2] * p[2] + m[3][2],
    )
}

/// Standard base64 (RFC 4648, padding optional), for glTF data URIs.
fn base64(s: &str) -> Result<Vec<u8>, MeshError> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3);
    let mut acc: u32 = 0;
    let mut bits = 0;
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            b'=' => break,
            _ => {
                return Err(MeshError::Format(
                    "glTF: a data URI with a character that is not base64".into(),
                ))
            }
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::{Cast, Ground};

    /// A glTF file's bytes loaded with the default options.
    fn load_gltf(bytes: &[u8]) -> Result<Mesh, MeshError> {
        mesh_from_bytes(bytes, MeshFormat::Gltf, None, &MeshOptions::default())
    }

    /// Regression (found by the `mesh` fuzzer): a primitive whose `POSITION` names an accessor
    /// the file does not have panicked inside gltf-json's validation (index out of bounds); it
    /// is a named error.
    #[test]
    fn a_gltf_position_accessor_past_the_end_is_an_error_not_a_panic() {
        let json = r#"{"asset":{"version":"2.0"},"accessors":[],
            "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]}"#;
        let msg = load_gltf(json.as_bytes()).unwrap_err().to_string();
        assert!(
            msg.contains("POSITION = 0") && msg.contains("0 accessors"),
            "{msg}"
        );
    }

    /// Regression (found by the `mesh` fuzzer): a primitive whose `indices` accessor holds
    /// floats reached an `unreachable!()` in gltf's index reader; it is a named error.
    #[test]
    fn gltf_indices_that_are_not_unsigned_integers_are_an_error_not_a_panic() {
        let json = r#"{"asset":{"version":"2.0"},
            "buffers":[{"byteLength":48,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAAAAAAIA/AAAAAAAAAAAAAIA/"}],
            "bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":12}],
            "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,0,1]},
                         {"bufferView":1,"componentType":5126,"count":3,"type":"SCALAR"}],
            "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
            "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0}"#;
        let msg = load_gltf(json.as_bytes()).unwrap_err().to_string();
        assert!(
            msg.contains("primitives[0].indices") && msg.contains("F32"),
            "{msg}"
        );
    }

    /// The glTF loader on broken files: scenes/meshes/overpass.glb cut at every length, and
    /// 4000 copies with bytes of its JSON chunk replaced by JSON's punctuation and digits
    /// (a fixed pseudo-random sequence). Each is a mesh or an error, never a panic; the whole
    /// file still loads to its 216 triangles.
    #[test]
    fn broken_gltf_files_are_errors_not_panics() {
        let glb = include_bytes!("../../../../scenes/meshes/overpass.glb");
        assert_eq!(load_gltf(glb).unwrap().triangle_count(), 216);
        for n in 0..glb.len() {
            let _ = load_gltf(&glb[..n]);
        }
        let json_len = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as u64;
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = |n: u64| {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 33) % n
        };
        const BYTES: &[u8] = b"0123456789-.e\"[]{},: ";
        for _ in 0..4000 {
            let mut bytes = glb.to_vec();
            for _ in 0..1 + next(4) {
                let at = 20 + next(json_len) as usize;
                bytes[at] = BYTES[next(BYTES.len() as u64) as usize];
            }
            let _ = load_gltf(&bytes);
        }
    }

    #[test]
    fn base64_decodes_a_known_string() {
        assert_eq!(base64("aGVsbG8gd29ybGQ=").unwrap(), b"hello world");
        assert_eq!(base64("AAEC").unwrap(), vec![0, 1, 2]);
        assert!(base64("a*b").is_err());
    }

    /// Names become surfaces: the mapping first, then a kind's name at the start of a name,
    /// then the default.
    #[test]
    fn names_map_to_surfaces() {
        let o = MeshOptions {
            default: SurfaceKind::Concrete.surface(),
            surfaces: vec![("Verge".into(), SurfaceKind::Sand.surface())],
            ..Default::default()
        };
        assert_eq!(
            o.surface_for(&[Some("Verge"), Some("grass")]).kind,
            SurfaceKind::Sand
        );
        assert_eq!(
            o.surface_for(&[None, Some("Grass.001")]).kind,
            SurfaceKind::Grass
        );
        assert_eq!(o.surface_for(&[Some("ice_rink")]).kind, SurfaceKind::Ice);
        assert_eq!(
            o.surface_for(&[Some("Road"), None]).kind,
            SurfaceKind::Concrete
        );
    }

    /// An OBJ with two objects, a triangle of grass (by object name) and a quad of asphalt (by
    /// material), scaled by 2: the quad is fanned into two triangles, the surfaces follow
    /// the names, a ray meets the scaled geometry.
    #[test]
    fn an_obj_loads_with_names_and_scale() {
        // (A material holds until the next `usemtl`, across objects: the grass comes first.)
        let text = "o grass_patch\nv 2 0 0\nv 3 0 0\nv 2 0 1\nf 1 3 2\no road\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nusemtl asphalt\nf 4 5 6 7\nl 1 2\n";
        let m = mesh_from_bytes(
            text.as_bytes(),
            MeshFormat::Obj,
            None,
            &MeshOptions {
                scale: 2.0,
                default: SurfaceKind::Sand.surface(),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(m.triangle_count(), 3);
        let hit = m
            .cast(&Cast::ray(Vec3::new(1.5, 3.0, 1.5), -Vec3::Y, 5.0))
            .unwrap();
        assert_eq!(hit.surface.kind, SurfaceKind::Asphalt);
        let hit = m
            .cast(&Cast::ray(Vec3::new(4.5, 3.0, 0.5), -Vec3::Y, 5.0))
            .unwrap();
        assert_eq!(hit.surface.kind, SurfaceKind::Grass);
        assert!(m
            .cast(&Cast::ray(Vec3::new(2.5, 3.0, 0.5), -Vec3::Y, 5.0))
            .is_none());
        // Named errors.
        let e =
            |t: &str| mesh_from_bytes(t.as_bytes(), MeshFormat::Obj, None, &MeshOptions::default());
        assert_eq!(e("v 0 0 0\nl 1 1\n").unwrap_err(), MeshError::NoTriangles);
        assert!(matches!(
            e("v 0 0 0\nv nan 0 0\nv 0 0 1\nf 1 2 3\n").unwrap_err(),
            MeshError::NotFinite { index: 1, .. }
        ));
        assert!(matches!(
            e("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap_err(),
            MeshError::OnlyDegenerate { count: 1 }
        ));
    }

    /// A glTF with a node transform and a data-URI buffer: one triangle, moved up 2 m and
    /// named by its material.
    #[test]
    fn a_gltf_loads_with_node_transforms() {
        // Three vertices (0,0,0), (4,0,0), (0,0,4) as little-endian f32.
        let mut bin = Vec::new();
        for v in [0.0f32, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 0.0, 4.0] {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        let b64 = {
            const T: &[u8; 64] =
                b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
            let mut s = String::new();
            for c in bin.chunks(3) {
                let n = (c[0] as u32) << 16
                    | (*c.get(1).unwrap_or(&0) as u32) << 8
                    | *c.get(2).unwrap_or(&0) as u32;
                for k in 0..4 {
                    if k <= c.len() {
                        s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
                    } else {
                        s.push('=');
                    }
                }
            }
            s
        };
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
            "nodes":[{{"mesh":0,"translation":[0,2,0]}}],
            "materials":[{{"name":"Gravel"}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"material":0}}]}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[4,0,4]}}],
            "bufferViews":[{{"buffer":0,"byteLength":36}}],
            "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{b64}"}}]}}"#
        );
        let m = load_gltf(json.as_bytes()).unwrap();
        let hit = m
            .cast(&Cast::ray(Vec3::new(1.0, 5.0, 1.0), -Vec3::Y, 10.0))
            .unwrap();
        assert_eq!(hit.distance, 3.0);
        assert_eq!(hit.surface.kind, SurfaceKind::Gravel);
        assert!(matches!(load_gltf(b"{not json"), Err(MeshError::Format(_))));
        assert!(matches!(
            MeshFormat::of_path(Path::new("track.stl")),
            Err(MeshError::Unsupported(_))
        ));
    }
}
