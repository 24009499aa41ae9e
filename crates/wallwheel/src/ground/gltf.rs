//! The part of glTF 2.0 (<https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html>) that
//! ground needs, read directly: the JSON document (`.gltf`) or the binary container (`.glb`,
//! its JSON chunk and its BIN chunk), the buffers (BIN chunk, base64 data URI or a file beside
//! it), buffer views, accessors (strided, sparse, or all zeros without a view), meshes and
//! their primitives (mode, `POSITION`, `indices`, material), materials' names, nodes (mesh,
//! children, `matrix` or translation/rotation/scale, name) and scenes.
//!
//! Its own small JSON reader and accessor reader instead of the `gltf` crate: that crate
//! deserialises the whole glTF schema (animations, cameras, skins, textures, extensions) through
//! serde_json, a quarter of the JavaScript package's wasm, to use a tenth of it. Everything is
//! checked where it is read, and each bad reference, range or type is a [`MeshError::Format`]
//! naming the place in the document (`meshes[0].primitives[1].indices = 7: the file has 3
//! accessors`). A node's translation/rotation/scale become its matrix in `f32` arithmetic, the
//! operations in the order of the gltf crate (1.4) that this replaces, so meshes load to the
//! same bits as before.

use super::mesh::MeshError;
use std::path::Path;

fn err(message: String) -> MeshError {
    MeshError::Format(format!("glTF: {message}"))
}

// ---------------------------------------------------------------------------------------------
// JSON (RFC 8259)

/// A JSON value; an object keeps its members in file order (the first of a repeated key wins).
#[derive(Debug, PartialEq)]
pub(super) enum Json {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Array(Vec<Json>),
    Object(Vec<(String, Json)>),
}

/// The deepest nesting of arrays and objects read (glTF documents nest about 5 deep).
const MAX_DEPTH: usize = 128;

struct Reader<'a> {
    s: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn fail(&self, what: &str) -> MeshError {
        err(format!("JSON at byte {}: {what}", self.at))
    }

    fn skip_space(&mut self) {
        while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.s.get(self.at) {
            self.at += 1;
        }
    }

    fn eat(&mut self, c: u8) -> bool {
        self.skip_space();
        let yes = self.s.get(self.at) == Some(&c);
        self.at += yes as usize;
        yes
    }

    fn literal(&mut self, word: &str, v: Json) -> Result<Json, MeshError> {
        if self.s[self.at..].starts_with(word.as_bytes()) {
            self.at += word.len();
            Ok(v)
        } else {
            Err(self.fail("expected a value"))
        }
    }

    fn value(&mut self, depth: usize) -> Result<Json, MeshError> {
        if depth > MAX_DEPTH {
            return Err(self.fail(&format!("nested more than {MAX_DEPTH} deep")));
        }
        self.skip_space();
        match self.s.get(self.at) {
            Some(b'{') => {
                self.at += 1;
                let mut members: Vec<(String, Json)> = Vec::new();
                if self.eat(b'}') {
                    return Ok(Json::Object(members));
                }
                loop {
                    self.skip_space();
                    if self.s.get(self.at) != Some(&b'"') {
                        return Err(self.fail("expected a key in quotes"));
                    }
                    let key = self.string()?;
                    if !self.eat(b':') {
                        return Err(self.fail("expected `:`"));
                    }
                    let v = self.value(depth + 1)?;
                    if !members.iter().any(|(k, _)| *k == key) {
                        members.push((key, v));
                    }
                    if self.eat(b'}') {
                        return Ok(Json::Object(members));
                    }
                    if !self.eat(b',') {
                        return Err(self.fail("expected `,` or `}`"));
                    }
                }
            }
            Some(b'[') => {
                self.at += 1;
                let mut items = Vec::new();
                if self.eat(b']') {
                    return Ok(Json::Array(items));
                }
                loop {
                    items.push(self.value(depth + 1)?);
                    if self.eat(b']') {
                        return Ok(Json::Array(items));
                    }
                    if !self.eat(b',') {
                        return Err(self.fail("expected `,` or `]`"));
                    }
                }
            }
            Some(b'"') => Ok(Json::String(self.string()?)),
            Some(b't') => self.literal("true", Json::Bool(true)),
            Some(b'f') => self.literal("false", Json::Bool(false)),
            Some(b'n') => self.literal("null", Json::Null),
            Some(b'-' | b'0'..=b'9') => self.number(),
            Some(_) => Err(self.fail("expected a value")),
            None => Err(self.fail("unexpected end")),
        }
    }

    /// A number by JSON's grammar, converted exactly rounded.
    fn number(&mut self) -> Result<Json, MeshError> {
        let start = self.at;
        let digits = |r: &mut Self| {
            let from = r.at;
            while let Some(b'0'..=b'9') = r.s.get(r.at) {
                r.at += 1;
            }
            r.at > from
        };
        self.at += (self.s[self.at] == b'-') as usize;
        let int_start = self.at;
        if !digits(self) || (self.s[int_start] == b'0' && self.at - int_start > 1) {
            return Err(self.fail("a malformed number"));
        }
        if self.s.get(self.at) == Some(&b'.') {
            self.at += 1;
            if !digits(self) {
                return Err(self.fail("a malformed number"));
            }
        }
        if let Some(b'e' | b'E') = self.s.get(self.at) {
            self.at += 1;
            if let Some(b'+' | b'-') = self.s.get(self.at) {
                self.at += 1;
            }
            if !digits(self) {
                return Err(self.fail("a malformed number"));
            }
        }
        // ASCII by construction.
        let text = std::str::from_utf8(&self.s[start..self.at]).unwrap_or("");
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Json::Number(x)),
            _ => Err(self.fail("a number out of range")),
        }
    }

    fn hex4(&mut self) -> Result<u32, MeshError> {
        let h = self
            .s
            .get(self.at..self.at + 4)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u32::from_str_radix(h, 16).ok())
            .ok_or_else(|| self.fail("a malformed \\u escape"))?;
        self.at += 4;
        Ok(h)
    }

    /// A string; `self.at` is at its opening quote.
    fn string(&mut self) -> Result<String, MeshError> {
        self.at += 1;
        let mut out = Vec::new();
        loop {
            let Some(&c) = self.s.get(self.at) else {
                return Err(self.fail("an unterminated string"));
            };
            self.at += 1;
            match c {
                b'"' => break,
                b'\\' => {
                    let Some(&e) = self.s.get(self.at) else {
                        return Err(self.fail("an unterminated string"));
                    };
                    self.at += 1;
                    let ch = match e {
                        b'"' => '"',
                        b'\\' => '\\',
                        b'/' => '/',
                        b'b' => '\u{8}',
                        b'f' => '\u{c}',
                        b'n' => '\n',
                        b'r' => '\r',
                        b't' => '\t',
                        b'u' => {
                            let hi = self.hex4()?;
                            let code = if (0xD800..0xDC00).contains(&hi)
                                && self.s[self.at..].starts_with(b"\\u")
                            {
                                self.at += 2;
                                let lo = self.hex4()?;
                                if !(0xDC00..0xE000).contains(&lo) {
                                    return Err(self.fail("an unpaired surrogate"));
                                }
                                0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00)
                            } else {
                                hi
                            };
                            char::from_u32(code)
                                .ok_or_else(|| self.fail("an unpaired surrogate"))?
                        }
                        _ => return Err(self.fail("an unknown escape")),
                    };
                    out.extend_from_slice(ch.encode_utf8(&mut [0; 4]).as_bytes());
                }
                0..=0x1f => return Err(self.fail("a control character in a string")),
                _ => out.push(c),
            }
        }
        String::from_utf8(out).map_err(|_| self.fail("a string that is not UTF-8"))
    }
}

/// A JSON text: one value and nothing after it but white space.
pub(super) fn parse_json(text: &[u8]) -> Result<Json, MeshError> {
    let mut r = Reader { s: text, at: 0 };
    let v = r.value(0)?;
    r.skip_space();
    if r.at != text.len() {
        return Err(r.fail("text after the value"));
    }
    Ok(v)
}

const NULL: Json = Json::Null;
const NO_ITEMS: &[Json] = &[];

impl Json {
    /// The member `key` of an object (`Null` when absent or not an object).
    fn get(&self, key: &str) -> &Json {
        match self {
            Json::Object(m) => m.iter().find(|(k, _)| k == key).map_or(&NULL, |(_, v)| v),
            _ => &NULL,
        }
    }

    fn is_null(&self) -> bool {
        matches!(self, Json::Null)
    }
}

// ---------------------------------------------------------------------------------------------
// Typed reading of the document, each error naming its place

/// A place in the document, for messages: `meshes[0].primitives[1]`.
type At<'a> = &'a str;

/// Member `key` of `obj`, an array (absent: empty).
fn array<'j>(obj: &'j Json, key: &str, at: At) -> Result<&'j [Json], MeshError> {
    match obj.get(key) {
        Json::Null => Ok(NO_ITEMS),
        Json::Array(a) => Ok(a),
        _ => Err(err(format!("{at}{key} must be an array"))),
    }
}

/// Member `key` of `obj`, a whole number in `[lo, hi]` (absent: `None`).
fn whole(obj: &Json, key: &str, at: At, lo: u64, hi: u64) -> Result<Option<u64>, MeshError> {
    match obj.get(key) {
        Json::Null => Ok(None),
        Json::Number(x) if x.fract() == 0.0 && *x >= lo as f64 && *x <= hi as f64 => {
            Ok(Some(*x as u64))
        }
        Json::Number(x) => Err(err(format!(
            "{at}{key} = {x}: must be a whole number in [{lo}, {hi}]"
        ))),
        _ => Err(err(format!("{at}{key} must be a number"))),
    }
}

fn required(v: Option<u64>, key: &str, at: At) -> Result<u64, MeshError> {
    v.ok_or_else(|| err(format!("{at}{key} is missing")))
}

/// Member `key` of `obj`, an index into the document's `len` `what`.
fn index(
    obj: &Json,
    key: &str,
    at: At,
    len: usize,
    what: &str,
) -> Result<Option<usize>, MeshError> {
    match whole(obj, key, at, 0, u32::MAX as u64)? {
        Some(i) if i as usize >= len => {
            Err(err(format!("{at}{key} = {i}: the file has {len} {what}")))
        }
        i => Ok(i.map(|i| i as usize)),
    }
}

/// Member `key` of `obj`, a string (absent: `None`).
fn text<'j>(obj: &'j Json, key: &str, at: At) -> Result<Option<&'j str>, MeshError> {
    match obj.get(key) {
        Json::Null => Ok(None),
        Json::String(s) => Ok(Some(s)),
        _ => Err(err(format!("{at}{key} must be a string"))),
    }
}

/// Member `key` of `obj`, `N` numbers as `f32` (absent: `None`).
fn floats<const N: usize>(obj: &Json, key: &str, at: At) -> Result<Option<[f32; N]>, MeshError> {
    let bad = || err(format!("{at}{key} must be an array of {N} numbers"));
    match obj.get(key) {
        Json::Null => Ok(None),
        Json::Array(a) if a.len() == N => {
            let mut out = [0.0; N];
            for (o, v) in out.iter_mut().zip(a) {
                match v {
                    Json::Number(x) => *o = *x as f32,
                    _ => return Err(bad()),
                }
            }
            Ok(Some(out))
        }
        _ => Err(bad()),
    }
}

/// The document's arrays of objects, checked once when it is read.
const ARRAYS: [&str; 7] = [
    "scenes",
    "nodes",
    "meshes",
    "materials",
    "accessors",
    "bufferViews",
    "buffers",
];

/// Array member `key` of the root: absent, or an array of objects.
fn check_objects(root: &Json, key: &str) -> Result<(), MeshError> {
    for (i, v) in array(root, key, "")?.iter().enumerate() {
        if !matches!(v, Json::Object(_)) {
            return Err(err(format!("{key}[{i}] must be an object")));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// The document

/// The binary container's magic, its chunk types.
const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// The JSON text and the BIN chunk of a `.glb`, or the whole of a `.gltf` (no BIN chunk).
fn container(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), MeshError> {
    if !bytes.starts_with(GLB_MAGIC) {
        return Ok((bytes, None));
    }
    let word = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as usize)
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(err("a binary file shorter than its 12-byte header".into()));
    };
    if version != 2 {
        return Err(err(format!(
            "binary container version {version}: must be 2"
        )));
    }
    if length > bytes.len() {
        return Err(err(format!(
            "the binary header declares {length} bytes, the file has {}",
            bytes.len()
        )));
    }
    let mut chunks = Vec::new();
    let mut at = 12;
    while at < length {
        let (Some(len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(err(format!("a chunk header at byte {at} past the end")));
        };
        let data = bytes
            .get(at + 8..)
            .and_then(|d| d.get(..len))
            .filter(|_| (at + 8) as u64 + len as u64 <= length as u64)
            .ok_or_else(|| {
                err(format!(
                    "the chunk at byte {at} ({len} bytes) runs past the end"
                ))
            })?;
        chunks.push((kind as u32, data));
        at += 8 + len;
    }
    match chunks.as_slice() {
        [(CHUNK_JSON, json), rest @ ..] => {
            let bin = rest
                .first()
                .filter(|(k, _)| *k == CHUNK_BIN)
                .map(|(_, d)| *d);
            Ok((json, bin))
        }
        _ => Err(err("a binary file whose first chunk is not JSON".into())),
    }
}

/// A buffer view: a range of a buffer, and its stride if it holds interleaved elements.
struct View<'b> {
    data: &'b [u8],
    stride: Option<usize>,
}

/// The parsed document, with its buffers' bytes.
pub(super) struct Document {
    json: Json,
    buffers: Vec<Vec<u8>>,
}

/// A node to visit: its index in `nodes`.
pub(super) type NodeId = usize;

/// A node as the loader uses it.
pub(super) struct Node<'d> {
    pub mesh: Option<usize>,
    pub children: Vec<NodeId>,
    pub name: Option<&'d str>,
}

/// A primitive as the loader uses it.
pub(super) struct Primitive<'d> {
    pub mode: Mode,
    /// The vertex positions, in the file's units.
    pub positions: Vec<[f32; 3]>,
    /// The vertex indices (`None`: the vertices in order).
    pub indices: Option<Vec<u32>>,
    pub material: Option<&'d str>,
}

/// How a primitive's vertices make triangles; points and lines make none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Mode {
    Triangles,
    TriangleStrip,
    TriangleFan,
    PointsOrLines,
}

/// Component types (the accessor's `componentType`) as the messages name them.
fn component(code: u64) -> Option<(&'static str, usize)> {
    Some(match code {
        5120 => ("I8", 1),
        5121 => ("U8", 1),
        5122 => ("I16", 2),
        5123 => ("U16", 2),
        5125 => ("U32", 4),
        5126 => ("F32", 4),
        _ => return None,
    })
}

/// Element types (the accessor's `type`): name as messages show it, components.
fn dimensions(t: &str) -> Option<(&'static str, usize)> {
    Some(match t {
        "SCALAR" => ("Scalar", 1),
        "VEC2" => ("Vec2", 2),
        "VEC3" => ("Vec3", 3),
        "VEC4" => ("Vec4", 4),
        "MAT2" => ("Mat2", 4),
        "MAT3" => ("Mat3", 9),
        "MAT4" => ("Mat4", 16),
        _ => return None,
    })
}

impl Document {
    /// Parse `bytes` (`.gltf` or `.glb`) and read its buffers: the BIN chunk, data URIs, or
    /// files in `folder` through `read`.
    pub fn parse(
        bytes: &[u8],
        folder: Option<&Path>,
        read: super::load::ReadFile,
    ) -> Result<Document, MeshError> {
        let (json_text, bin) = container(bytes)?;
        let json = parse_json(json_text)?;
        if !matches!(json, Json::Object(_)) {
            return Err(err("the document is not a JSON object".into()));
        }
        let version = text_of(json.get("asset"), "version").unwrap_or("");
        if !version.starts_with("2.") {
            return Err(err(format!(
                "asset.version = \"{}\": only glTF 2.0 is read",
                crate::text::shown(version)
            )));
        }
        for key in ARRAYS {
            check_objects(&json, key)?;
        }
        let mut buffers = Vec::new();
        for (i, b) in array(&json, "buffers", "")?.iter().enumerate() {
            let at = &format!("buffers[{i}].");
            let length = required(
                whole(b, "byteLength", at, 1, u32::MAX as u64)?,
                "byteLength",
                at,
            )?;
            let data = match text(b, "uri", at)? {
                None => bin.map(<[u8]>::to_vec).ok_or_else(|| {
                    err("buffer refers to a binary chunk the file does not have".into())
                })?,
                Some(uri) => {
                    if let Some(data) = uri.strip_prefix("data:") {
                        let (_, payload) = data
                            .split_once(";base64,")
                            .ok_or_else(|| err("a data URI that is not base64".into()))?;
                        super::load::base64(payload)?
                    } else {
                        let folder = folder.ok_or_else(|| {
                            err(format!(
                                "buffer \"{}\" is a separate file, and there is no folder to read it from",
                                crate::text::shown(uri)
                            ))
                        })?;
                        read(&folder.join(uri)).map_err(|e| {
                            MeshError::Read(format!(
                                "glTF buffer \"{}\": {e}",
                                crate::text::shown(uri)
                            ))
                        })?
                    }
                }
            };
            if (data.len() as u64) < length {
                return Err(err(format!(
                    "buffer {} holds {} bytes, declares {length}",
                    buffers.len(),
                    data.len()
                )));
            }
            buffers.push(data);
        }
        Ok(Document { json, buffers })
    }

    fn items(&self, key: &str) -> &[Json] {
        match self.json.get(key) {
            Json::Array(a) => a,
            _ => NO_ITEMS,
        }
    }

    fn item(&self, key: &str, i: usize) -> &Json {
        self.items(key).get(i).unwrap_or(&NULL)
    }

    fn count(&self, key: &str) -> usize {
        self.items(key).len()
    }

    /// The root nodes: the default scene's, else the first scene's, else every node.
    pub fn roots(&self) -> Result<Vec<NodeId>, MeshError> {
        let scenes = self.count("scenes");
        let nodes = self.count("nodes");
        let first = (scenes > 0).then_some(0);
        match index(&self.json, "scene", "", scenes, "scenes")?.or(first) {
            Some(s) => {
                let at = &format!("scenes[{s}].");
                array(self.item("scenes", s), "nodes", at)?
                    .iter()
                    .enumerate()
                    .map(|(i, n)| node_ref(n, &format!("{at}nodes[{i}]"), nodes))
                    .collect()
            }
            None => Ok((0..nodes).collect()),
        }
    }

    /// Node `n`'s mesh, children, and name.
    pub fn node(&self, n: NodeId) -> Result<Node<'_>, MeshError> {
        let node = self.item("nodes", n);
        let at = &format!("nodes[{n}].");
        let mesh = index(node, "mesh", at, self.count("meshes"), "meshes")?;
        let nodes = self.count("nodes");
        let children = array(node, "children", at)?
            .iter()
            .enumerate()
            .map(|(i, c)| node_ref(c, &format!("{at}children[{i}]"), nodes))
            .collect::<Result<_, _>>()?;
        Ok(Node {
            mesh,
            children,
            name: text(node, "name", at)?,
        })
    }

    /// Node `n`'s local transform, column-major: its `matrix`, or its translation · rotation ·
    /// scale computed in `f32` as the gltf crate (1.4) computes it.
    pub fn local_matrix(&self, n: NodeId) -> Result<[[f32; 4]; 4], MeshError> {
        let node = self.item("nodes", n);
        let at = &format!("nodes[{n}].");
        if let Some(m) = floats::<16>(node, "matrix", at)? {
            return Ok([
                [m[0], m[1], m[2], m[3]],
                [m[4], m[5], m[6], m[7]],
                [m[8], m[9], m[10], m[11]],
                [m[12], m[13], m[14], m[15]],
            ]);
        }
        let t = floats::<3>(node, "translation", at)?.unwrap_or([0.0; 3]);
        let [x, y, z, w] = floats::<4>(node, "rotation", at)?.unwrap_or([0.0, 0.0, 0.0, 1.0]);
        let s = floats::<3>(node, "scale", at)?.unwrap_or([1.0; 3]);
        let tm = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [t[0], t[1], t[2], 1.0],
        ];
        let (x2, y2, z2) = (x + x, y + y, z + z);
        let (xx2, xy2, xz2) = (x2 * x, x2 * y, x2 * z);
        let (yy2, yz2, zz2) = (y2 * y, y2 * z, z2 * z);
        let (sy2, sz2, sx2) = (y2 * w, z2 * w, x2 * w);
        let rm = [
            [1.0 - yy2 - zz2, xy2 + sz2, xz2 - sy2, 0.0],
            [xy2 - sz2, 1.0 - xx2 - zz2, yz2 + sx2, 0.0],
            [xz2 + sy2, yz2 - sx2, 1.0 - xx2 - yy2, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        let sm = [
            [s[0], 0.0, 0.0, 0.0],
            [0.0, s[1], 0.0, 0.0],
            [0.0, 0.0, s[2], 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        Ok(mul_f32(&mul_f32(&tm, &rm), &sm))
    }

    /// How many meshes the document has.
    pub fn meshes(&self) -> usize {
        self.count("meshes")
    }

    /// Mesh `m`'s name and its primitives' count.
    pub fn mesh(&self, m: usize) -> Result<(Option<&str>, usize), MeshError> {
        let mesh = self.item("meshes", m);
        let at = &format!("meshes[{m}].");
        Ok((
            text(mesh, "name", at)?,
            array(mesh, "primitives", at)?.len(),
        ))
    }

    fn primitive_json(&self, m: usize, p: usize) -> Result<(&Json, String), MeshError> {
        let at = format!("meshes[{m}].primitives[{p}].");
        match array(self.item("meshes", m), "primitives", &at)?.get(p) {
            Some(v @ Json::Object(_)) => Ok((v, at)),
            _ => Err(err(format!(
                "meshes[{m}].primitives[{p}] must be an object"
            ))),
        }
    }

    fn mode(prim: &Json, at: At) -> Result<Mode, MeshError> {
        Ok(match whole(prim, "mode", at, 0, 6)?.unwrap_or(4) {
            4 => Mode::Triangles,
            5 => Mode::TriangleStrip,
            6 => Mode::TriangleFan,
            _ => Mode::PointsOrLines,
        })
    }

    /// The accessors of a primitive's `POSITION` and `indices`.
    fn primitive_accessors(
        &self,
        prim: &Json,
        at: At,
    ) -> Result<(Option<usize>, Option<usize>), MeshError> {
        let accessors = self.count("accessors");
        let attributes = prim.get("attributes");
        if !matches!(attributes, Json::Object(_)) {
            return Err(err(format!("{at}attributes must be an object")));
        }
        let position = index(
            attributes,
            "POSITION",
            &format!("{at}attributes."),
            accessors,
            "accessors",
        )?;
        let indices = index(prim, "indices", at, accessors, "accessors")?;
        Ok((position, indices))
    }

    /// How many triangles primitive `p` of mesh `m` makes, from its accessors' counts.
    pub fn triangle_count(&self, m: usize, p: usize) -> Result<u64, MeshError> {
        let (prim, at) = self.primitive_json(m, p)?;
        let (position, indices) = self.primitive_accessors(prim, &at)?;
        let count = |a: Option<usize>| -> Result<u64, MeshError> {
            Ok(match a {
                Some(a) => {
                    let at = format!("accessors[{a}].");
                    whole(self.item("accessors", a), "count", &at, 0, u32::MAX as u64)?.unwrap_or(0)
                }
                None => 0,
            })
        };
        let n = if indices.is_some() {
            count(indices)?
        } else {
            count(position)?
        };
        Ok(match Self::mode(prim, &at)? {
            Mode::Triangles => n / 3,
            Mode::TriangleStrip | Mode::TriangleFan => n.saturating_sub(2),
            Mode::PointsOrLines => 0,
        })
    }

    /// Primitive `p` of mesh `m`, its accessors read.
    pub fn primitive(&self, m: usize, p: usize) -> Result<Primitive<'_>, MeshError> {
        let (prim, at) = self.primitive_json(m, p)?;
        let mode = Self::mode(prim, &at)?;
        let material = match index(prim, "material", &at, self.count("materials"), "materials")? {
            Some(i) => text(
                self.item("materials", i),
                "name",
                &format!("materials[{i}]."),
            )?,
            None => None,
        };
        if mode == Mode::PointsOrLines {
            return Ok(Primitive {
                mode,
                positions: Vec::new(),
                indices: None,
                material,
            });
        }
        let (position, indices) = self.primitive_accessors(prim, &at)?;
        let position = position.ok_or_else(|| err("a primitive without positions".into()))?;
        let (ty, dims, raw) = self.accessor(position)?;
        if (ty, dims) != ("F32", "Vec3") {
            return Err(err(format!(
                "{at}attributes.POSITION: accessor {position} holds {ty} {dims}, positions must be F32 Vec3"
            )));
        }
        let positions = raw
            .chunks_exact(12)
            .map(|v| {
                let f = |k: usize| f32::from_le_bytes([v[k], v[k + 1], v[k + 2], v[k + 3]]);
                [f(0), f(4), f(8)]
            })
            .collect();
        let indices = match indices {
            None => None,
            Some(a) => {
                let (ty, dims, raw) = self.accessor(a)?;
                let size = match (ty, dims) {
                    ("U8", "Scalar") => 1,
                    ("U16", "Scalar") => 2,
                    ("U32", "Scalar") => 4,
                    _ => {
                        return Err(err(format!(
                            "meshes[{m}].primitives[{p}].indices: accessor {a} holds {ty} {dims}, \
                             indices must be unsigned integer scalars (U8, U16 or U32)"
                        )))
                    }
                };
                Some(raw.chunks_exact(size).map(le_uint).collect())
            }
        };
        Ok(Primitive {
            mode,
            positions,
            indices,
            material,
        })
    }

    /// The bytes of buffer view `v`.
    fn view(&self, v: usize) -> Result<View<'_>, MeshError> {
        let view = self.item("bufferViews", v);
        let at = &format!("bufferViews[{v}].");
        let buffer = required(
            index(view, "buffer", at, self.buffers.len(), "buffers")?.map(|b| b as u64),
            "buffer",
            at,
        )? as usize;
        let offset = whole(view, "byteOffset", at, 0, u32::MAX as u64)?.unwrap_or(0) as usize;
        let length = required(
            whole(view, "byteLength", at, 1, u32::MAX as u64)?,
            "byteLength",
            at,
        )? as usize;
        let stride = whole(view, "byteStride", at, 4, 252)?.map(|s| s as usize);
        let data = self.buffers[buffer]
            .get(offset..)
            .and_then(|d| d.get(..length))
            .ok_or_else(|| {
                err(format!(
                    "bufferViews[{v}]: bytes {offset}..{} are past the end of buffer {buffer} ({} bytes)",
                    offset as u64 + length as u64,
                    self.buffers[buffer].len()
                ))
            })?;
        Ok(View { data, stride })
    }

    /// `count` elements of `size` bytes from byte `offset` of buffer view `v`, packed.
    fn elements(
        &self,
        v: usize,
        offset: usize,
        count: usize,
        size: usize,
        at: At,
    ) -> Result<Vec<u8>, MeshError> {
        let view = self.view(v)?;
        let stride = view.stride.unwrap_or(size).max(size);
        let end = (count.max(1) - 1) as u64 * stride as u64 + size as u64 + offset as u64;
        if count > 0 && end > view.data.len() as u64 {
            return Err(err(format!(
                "{at}{count} elements of {size} bytes from byte {offset} (stride {stride}) do not fit in bufferViews[{v}] ({} bytes)",
                view.data.len()
            )));
        }
        let mut out = Vec::with_capacity(count * size);
        for i in 0..count {
            let from = offset + i * stride;
            out.extend_from_slice(&view.data[from..from + size]);
        }
        Ok(out)
    }

    /// Accessor `a`: its component type and dimensions (as messages name them) and its
    /// elements, packed little-endian bytes (sparse substitutions applied; no buffer view: zeros).
    fn accessor(&self, a: usize) -> Result<(&'static str, &'static str, Vec<u8>), MeshError> {
        let acc = self.item("accessors", a);
        let at = &format!("accessors[{a}].");
        let views = self.items("bufferViews").len();
        let code = required(
            whole(acc, "componentType", at, 0, u32::MAX as u64)?,
            "componentType",
            at,
        )?;
        let (ty, bytes) = component(code).ok_or_else(|| {
            err(format!(
                "{at}componentType = {code}: not a glTF component type"
            ))
        })?;
        let kind = text(acc, "type", at)?.ok_or_else(|| err(format!("{at}type is missing")))?;
        let (dims, n) = dimensions(kind).ok_or_else(|| {
            err(format!(
                "{at}type = \"{}\": not a glTF element type",
                crate::text::shown(kind)
            ))
        })?;
        let count = required(whole(acc, "count", at, 1, u32::MAX as u64)?, "count", at)? as usize;
        let size = bytes * n;
        let offset = whole(acc, "byteOffset", at, 0, u32::MAX as u64)?.unwrap_or(0) as usize;
        let mut data = match index(acc, "bufferView", at, views, "bufferViews")? {
            Some(v) => self.elements(v, offset, count, size, at)?,
            None => {
                // All zeros: at most as many bytes as the positions of a mesh of the most
                // triangles (the count is only the file's word).
                let max = 3 * 12 * super::Mesh::MAX_TRIANGLES;
                if count.saturating_mul(size) > max {
                    return Err(err(format!(
                        "{at}count = {count}: an accessor without a buffer view (zeros) holds at most {max} bytes"
                    )));
                }
                vec![0; count * size]
            }
        };
        let sparse = acc.get("sparse");
        if !sparse.is_null() {
            let at = &format!("{at}sparse.");
            let k = required(whole(sparse, "count", at, 1, count as u64)?, "count", at)? as usize;
            let (ij, vj) = (sparse.get("indices"), sparse.get("values"));
            let (iat, vat) = (&format!("{at}indices."), &format!("{at}values."));
            let iv = required(
                index(ij, "bufferView", iat, views, "bufferViews")?.map(|v| v as u64),
                "bufferView",
                iat,
            )?;
            let icode = required(
                whole(ij, "componentType", iat, 0, u32::MAX as u64)?,
                "componentType",
                iat,
            )?;
            let isize = match component(icode) {
                Some(("U8" | "U16" | "U32", s)) => s,
                _ => {
                    return Err(err(format!(
                        "{iat}componentType = {icode}: must be U8, U16 or U32"
                    )))
                }
            };
            let ioff = whole(ij, "byteOffset", iat, 0, u32::MAX as u64)?.unwrap_or(0) as usize;
            let indices = self.elements(iv as usize, ioff, k, isize, iat)?;
            let vv = required(
                index(vj, "bufferView", vat, views, "bufferViews")?.map(|v| v as u64),
                "bufferView",
                vat,
            )?;
            let voff = whole(vj, "byteOffset", vat, 0, u32::MAX as u64)?.unwrap_or(0) as usize;
            let values = self.elements(vv as usize, voff, k, size, vat)?;
            for (i, v) in indices.chunks_exact(isize).zip(values.chunks_exact(size)) {
                let i = le_uint(i) as usize;
                let slot = (i < count)
                    .then(|| &mut data[i * size..(i + 1) * size])
                    .ok_or_else(|| {
                        err(format!(
                            "{iat}: index {i} is past the accessor's {count} elements"
                        ))
                    })?;
                slot.copy_from_slice(v);
            }
        }
        Ok((ty, dims, data))
    }
}

/// A string member of an object, if it is one.
fn text_of<'j>(obj: &'j Json, key: &str) -> Option<&'j str> {
    match obj.get(key) {
        Json::String(s) => Some(s),
        _ => None,
    }
}

/// A reference to a node in an array of them.
fn node_ref(v: &Json, at: At, nodes: usize) -> Result<NodeId, MeshError> {
    match v {
        Json::Number(x) if x.fract() == 0.0 && *x >= 0.0 && *x < nodes as f64 => Ok(*x as usize),
        _ => Err(err(format!(
            "{at} must name one of the file's {nodes} nodes"
        ))),
    }
}

/// An unsigned little-endian integer of 1, 2 or 4 bytes.
fn le_uint(b: &[u8]) -> u32 {
    b.iter().rev().fold(0, |acc, &x| (acc << 8) | x as u32)
}

/// Column-major 4×4 `f32` product `a · b`, each column summed in the gltf crate's order.
fn mul_f32(a: &[[f32; 4]; 4], b: &[[f32; 4]; 4]) -> [[f32; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for (c, col) in m.iter_mut().enumerate() {
        for (r, v) in col.iter_mut().enumerate() {
            *v = a[0][r] * b[c][0] + a[1][r] * b[c][1] + a[2][r] * b[c][2] + a[3][r] * b[c][3];
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_reads_every_kind_of_value() {
        let v = parse_json(
            br#" {"a": [1, -2.5e1, true, false, null], "s": "x\"\u00e9\ud83d\ude00\n", "a": 3} "#,
        )
        .unwrap();
        assert_eq!(
            v,
            Json::Object(vec![
                (
                    "a".into(),
                    Json::Array(vec![
                        Json::Number(1.0),
                        Json::Number(-25.0),
                        Json::Bool(true),
                        Json::Bool(false),
                        Json::Null
                    ])
                ),
                ("s".into(), Json::String("x\"é😀\n".into())),
            ])
        );
        assert_eq!(parse_json(b"0.1").unwrap(), Json::Number(0.1));
    }

    #[test]
    fn malformed_json_is_a_named_error() {
        for bad in [
            &b"{not json"[..],
            b"[1,]",
            b"01",
            b"1.",
            b"\"abc",
            b"\"\\x\"",
            b"[1] 2",
            b"1e999",
            b"\"\\ud800\\u0041\"",
            b"",
            &[b'['; 200],
        ] {
            match parse_json(bad) {
                Err(MeshError::Format(m)) => assert!(m.starts_with("glTF: JSON at byte"), "{m}"),
                other => panic!("{:?}: {other:?}", String::from_utf8_lossy(bad)),
            }
        }
    }

    /// The translation/rotation/scale product against values worked by hand: a quarter turn
    /// about +Y (x → −z), scale 2, then up 3.
    #[test]
    fn a_node_transform_is_translation_rotation_scale() {
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"nodes":[{{"translation":[0,3,0],"rotation":[0,{h},0,{h}],"scale":[2,2,2]}}]}}"#
        );
        let d = Document::parse(json.as_bytes(), None, &super::super::load::read_file).unwrap();
        let m = d.local_matrix(0).unwrap();
        // Column 0 is where +X goes: 2 · (0, 0, −1), to within f32 rounding.
        assert!(
            (m[0][2] + 2.0).abs() < 1e-6 && m[0][0].abs() < 1e-6,
            "{m:?}"
        );
        assert_eq!(m[3], [0.0, 3.0, 0.0, 1.0]);
    }
}
