//! Builds small glTF files for the tests: JSON plus one binary buffer,
//! written as a `.gltf` with a base64 `data:` URI, as a `.gltf` with an
//! external `.bin`, or as `.glb` bytes.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use serde_json::{Value, json};
use strahl_scene::{LoadError, LoadOptions, Scene};

pub const FLOAT: u32 = 5126;
pub const UBYTE: u32 = 5121;
pub const USHORT: u32 = 5123;
pub const UINT: u32 = 5125;

pub struct Gltf {
    pub json: Value,
    pub bin: Vec<u8>,
}

impl Default for Gltf {
    fn default() -> Self {
        Gltf::new()
    }
}

impl Gltf {
    pub fn new() -> Self {
        Gltf { json: json!({ "asset": { "version": "2.0" } }), bin: Vec::new() }
    }

    /// Appends `value` to the top-level array `key`; returns its index.
    pub fn push(&mut self, key: &str, value: Value) -> usize {
        let array = self.json.as_object_mut().unwrap().entry(key).or_insert_with(|| json!([]));
        let array = array.as_array_mut().unwrap();
        array.push(value);
        array.len() - 1
    }

    /// Sets a top-level key.
    pub fn set(&mut self, key: &str, value: Value) {
        self.json.as_object_mut().unwrap().insert(key.into(), value);
    }

    /// Adds `bytes` to the buffer (4-aligned) as a bufferView.
    pub fn view(&mut self, bytes: &[u8], stride: Option<usize>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        let mut v = json!({ "buffer": 0, "byteOffset": offset, "byteLength": bytes.len() });
        if let Some(s) = stride {
            v["byteStride"] = json!(s);
        }
        self.push("bufferViews", v)
    }

    /// A float accessor; VEC3 accessors get min/max (glTF requires them
    /// for POSITION).
    pub fn floats(&mut self, data: &[f32], ty: &str) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let dims = dims(ty);
        let view = self.view(&bytes, None);
        let mut a = json!({ "bufferView": view, "componentType": FLOAT, "count": data.len() / dims, "type": ty });
        if ty == "VEC3" && data.iter().all(|v| v.is_finite()) && !data.is_empty() {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for c in data.chunks(3) {
                for k in 0..3 {
                    lo[k] = lo[k].min(c[k]);
                    hi[k] = hi[k].max(c[k]);
                }
            }
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        } else if ty == "VEC3" {
            a["min"] = json!([0, 0, 0]);
            a["max"] = json!([0, 0, 0]);
        }
        self.push("accessors", a)
    }

    pub fn vec3s(&mut self, data: &[[f32; 3]]) -> usize {
        self.floats(&data.concat(), "VEC3")
    }

    /// An animation sampler's input (SCALAR times) and output (`ty`)
    /// accessors, and the sampler JSON that uses them.
    pub fn sampler(&mut self, times: &[f32], values: &[f32], ty: &str, interpolation: &str) -> Value {
        let input = self.floats(times, "SCALAR");
        let output = self.floats(values, ty);
        json!({ "input": input, "output": output, "interpolation": interpolation })
    }

    /// An animation of one channel per (node, path, sampler); returns its index.
    pub fn animation(&mut self, name: &str, channels: Vec<(usize, &str, Value)>) -> usize {
        let mut samplers = Vec::new();
        let mut list = Vec::new();
        for (k, (node, path, sampler)) in channels.into_iter().enumerate() {
            samplers.push(sampler);
            list.push(json!({ "sampler": k, "target": { "node": node, "path": path } }));
        }
        self.push("animations", json!({ "name": name, "samplers": samplers, "channels": list }))
    }

    pub fn vec2s(&mut self, data: &[[f32; 2]]) -> usize {
        self.floats(&data.concat(), "VEC2")
    }

    /// An accessor over raw bytes of any component type.
    pub fn raw(&mut self, bytes: &[u8], component: u32, count: usize, ty: &str, normalized: bool) -> usize {
        let view = self.view(bytes, None);
        self.push(
            "accessors",
            json!({ "bufferView": view, "componentType": component, "count": count, "type": ty, "normalized": normalized }),
        )
    }

    pub fn indices_u16(&mut self, idx: &[u16]) -> usize {
        let bytes: Vec<u8> = idx.iter().flat_map(|i| i.to_le_bytes()).collect();
        self.raw(&bytes, USHORT, idx.len(), "SCALAR", false)
    }

    pub fn indices_u32(&mut self, idx: &[u32]) -> usize {
        let bytes: Vec<u8> = idx.iter().flat_map(|i| i.to_le_bytes()).collect();
        self.raw(&bytes, UINT, idx.len(), "SCALAR", false)
    }

    /// A mesh of one primitive with `attributes` (name → accessor).
    pub fn mesh(&mut self, primitive: Value) -> usize {
        self.push("meshes", json!({ "primitives": [primitive] }))
    }

    pub fn node(&mut self, node: Value) -> usize {
        self.push("nodes", node)
    }

    /// A scene of `roots`, made the default scene when it is the first.
    pub fn scene(&mut self, roots: &[usize]) -> usize {
        let s = self.push("scenes", json!({ "nodes": roots }));
        if s == 0 {
            self.set("scene", json!(0));
        }
        s
    }

    pub fn light(&mut self, light: Value) -> usize {
        let root = self.json.as_object_mut().unwrap();
        let ext = root.entry("extensions").or_insert_with(|| json!({}));
        let lights =
            ext.as_object_mut().unwrap().entry("KHR_lights_punctual").or_insert_with(|| json!({ "lights": [] }));
        let lights = lights["lights"].as_array_mut().unwrap();
        lights.push(light);
        self.use_extension("KHR_lights_punctual");
        lights_len(&self.json) - 1
    }

    /// An image stored in the buffer.
    pub fn image_png(&mut self, png: &[u8]) -> usize {
        let view = self.view(png, None);
        self.push("images", json!({ "bufferView": view, "mimeType": "image/png" }))
    }

    /// A texture of `image`, with a sampler when given.
    pub fn texture(&mut self, image: usize, sampler: Option<Value>) -> usize {
        match sampler {
            Some(s) => {
                let s = self.push("samplers", s);
                self.push("textures", json!({ "source": image, "sampler": s }))
            }
            None => self.push("textures", json!({ "source": image })),
        }
    }

    pub fn use_extension(&mut self, name: &str) {
        let used = self.json.as_object_mut().unwrap().entry("extensionsUsed").or_insert_with(|| json!([]));
        let used = used.as_array_mut().unwrap();
        if !used.iter().any(|v| v == name) {
            used.push(json!(name));
        }
    }

    pub fn require_extension(&mut self, name: &str) {
        self.use_extension(name);
        let req = self.json.as_object_mut().unwrap().entry("extensionsRequired").or_insert_with(|| json!([]));
        req.as_array_mut().unwrap().push(json!(name));
    }

    /// The JSON with the buffer as a base64 data URI.
    pub fn to_gltf(&self) -> Vec<u8> {
        let mut j = self.json.clone();
        if !self.bin.is_empty() || j.get("bufferViews").is_some() {
            j["buffers"] = json!([{
                "byteLength": self.bin.len(),
                "uri": format!("data:application/octet-stream;base64,{}", base64(&self.bin)),
            }]);
        }
        serde_json::to_vec_pretty(&j).unwrap()
    }

    /// The JSON with the buffer in an external file named `bin_uri`
    /// (which may be percent-encoded) next to it.
    pub fn write_external(&self, dir: &Path, name: &str, bin_uri: &str, bin_file: &str) -> PathBuf {
        let mut j = self.json.clone();
        j["buffers"] = json!([{ "byteLength": self.bin.len(), "uri": bin_uri }]);
        std::fs::write(dir.join(bin_file), &self.bin).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, serde_json::to_vec(&j).unwrap()).unwrap();
        path
    }

    /// A GLB container with the buffer as its BIN chunk.
    pub fn to_glb(&self) -> Vec<u8> {
        let mut j = self.json.clone();
        let mut bin = self.bin.clone();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        if !bin.is_empty() {
            j["buffers"] = json!([{ "byteLength": self.bin.len() }]);
        }
        let mut text = serde_json::to_vec(&j).unwrap();
        while !text.len().is_multiple_of(4) {
            text.push(b' ');
        }
        let total = 12 + 8 + text.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        if !bin.is_empty() {
            out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
            out.extend_from_slice(b"BIN\0");
            out.extend_from_slice(&bin);
        }
        out
    }

    pub fn load(&self, options: &LoadOptions) -> Result<Scene, LoadError> {
        strahl_scene::load_bytes(&self.to_gltf(), Path::new("test.gltf"), Path::new("."), options)
    }

    /// Loads with the headlight on (as the CLI defaults) and no other option.
    pub fn load_default(&self) -> Scene {
        match self.load(&defaults()) {
            Ok(s) => s,
            Err(e) => panic!("load failed: {e}"),
        }
    }
}

fn lights_len(j: &Value) -> usize {
    j["extensions"]["KHR_lights_punctual"]["lights"].as_array().unwrap().len()
}

pub fn defaults() -> LoadOptions {
    LoadOptions { headlight: true, ..Default::default() }
}

/// [`defaults`] at time `t` seconds.
pub fn at(t: f32) -> LoadOptions {
    LoadOptions { time: Some(t), ..defaults() }
}

fn dims(ty: &str) -> usize {
    match ty {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        "MAT4" => 16,
        _ => panic!("type {ty}"),
    }
}

pub fn base64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// A one-triangle scene: positions in the xy plane, counter-clockwise seen
/// from +Z; returns the builder and the mesh index (not yet in a node).
pub fn triangle(g: &mut Gltf) -> usize {
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    g.mesh(json!({ "attributes": { "POSITION": pos } }))
}

pub fn close(a: glam::Vec3, b: glam::Vec3) -> bool {
    (a - b).abs().max_element() <= 1e-5 * b.abs().max_element().max(1.0)
}

#[macro_export]
macro_rules! assert_close {
    ($a:expr, $b:expr) => {{
        let (a, b) = ($a, $b);
        assert!(common::close(a, b), "{} = {a} is not {b}", stringify!($a));
    }};
}

/// PNG bytes of an 8-bit RGB image.
pub fn png_rgb(width: u32, height: u32, texel: impl Fn(u32, u32) -> [u8; 3]) -> Vec<u8> {
    let img = image::RgbImage::from_fn(width, height, |x, y| image::Rgb(texel(x, y)));
    let mut out = Vec::new();
    image::DynamicImage::ImageRgb8(img).write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png).unwrap();
    out
}

/// CRC-32 (PNG's), for hand-made chunks.
pub fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

/// A PNG whose header claims `width × height` (its data is a 1×1 image).
pub fn png_claiming(width: u32, height: u32) -> Vec<u8> {
    let mut png = png_rgb(1, 1, |_, _| [0, 0, 0]);
    // IHDR data starts at byte 16 (8 signature + 4 length + 4 type).
    png[16..20].copy_from_slice(&width.to_be_bytes());
    png[20..24].copy_from_slice(&height.to_be_bytes());
    let crc = crc32(&png[12..29]);
    png[29..33].copy_from_slice(&crc.to_be_bytes());
    png
}
