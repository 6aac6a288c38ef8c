//! The fuzz targets' bodies, shared by the cargo-fuzz targets
//! (`fuzz/fuzz_targets/*.rs`) and by the smoke replay of the kept corpora
//! (`tests/fuzz_corpus.rs`, run by `scripts/fuzz.sh --smoke`),
//! so that CI runs the same code without cargo-fuzz.
//!
//! The v2 targets turn the fuzzer's bytes into a small glTF file whose
//! structure is fixed and whose numbers (keyframes, joints, weights,
//! sparse indices, texels, counts) come from the bytes, so the input
//! reaches the animation, skin, morph and alpha code instead of dying in
//! the JSON parser. Each one loads the file, and when it loads renders an
//! 8 × 6 image with every pass: nothing may panic, and every pixel must be
//! finite.
#![allow(dead_code)]

use std::path::Path;
use std::sync::atomic::AtomicBool;

use serde_json::{Value, json};
use strahl_scene::{LoadOptions, load_bytes};
use strahl_shade::{Pass, Prepared, RenderOptions, RenderRequest, render};

/// The fuzzer's bytes, read front to back; past the end every read is 0.
pub struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 { 0 } else { self.u8() as usize % n }
    }
    /// A float: mostly small values and the troublemakers (NaN, ±inf, 0,
    /// huge, tiny), sometimes any bit pattern.
    pub fn f32(&mut self) -> f32 {
        const SPECIAL: [f32; 12] =
            [0.0, 1.0, -1.0, 0.5, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30, -1e30, 1e-30, 3e38, -3e38];
        match self.u8() {
            b @ 0..=127 => (b as f32 - 64.0) / 16.0,
            b @ 128..=191 => SPECIAL[(b as usize - 128) % SPECIAL.len()],
            _ => f32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()]),
        }
    }
    pub fn f32s(&mut self, n: usize) -> Vec<f32> {
        (0..n).map(|_| self.f32()).collect()
    }
}

/// A glTF document with one buffer, built up accessor by accessor.
pub struct Doc {
    pub json: Value,
    pub bin: Vec<u8>,
}

impl Doc {
    pub fn new() -> Doc {
        Doc {
            json: json!({ "asset": { "version": "2.0" }, "scene": 0, "scenes": [{ "nodes": [] }], "nodes": [],
                "meshes": [], "accessors": [], "bufferViews": [], "materials": [] }),
            bin: Vec::new(),
        }
    }
    fn push(&mut self, key: &str, v: Value) -> usize {
        let a = self.json[key].as_array_mut().expect("an array");
        a.push(v);
        a.len() - 1
    }
    pub fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.push("bufferViews", json!({ "buffer": 0, "byteOffset": offset, "byteLength": bytes.len() }))
    }
    /// A float accessor of `ty` over `data` that claims `count` elements
    /// (which may not match the data: the loader must notice).
    pub fn floats(&mut self, data: &[f32], ty: &str, count: usize) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.push("accessors", json!({ "bufferView": view, "componentType": 5126, "count": count, "type": ty }))
    }
    pub fn u16s(&mut self, data: &[u16], ty: &str, count: usize) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.push("accessors", json!({ "bufferView": view, "componentType": 5123, "count": count, "type": ty }))
    }
    pub fn node(&mut self, node: Value) -> usize {
        self.push("nodes", node)
    }
    pub fn root(&mut self, node: usize) {
        self.json["scenes"][0]["nodes"].as_array_mut().expect("nodes").push(json!(node));
    }
    /// A quad of two triangles in the xy plane (POSITION, NORMAL, TEXCOORD_0
    /// accessors and indices); returns the primitive JSON.
    pub fn quad(&mut self) -> Value {
        let pos = [-1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0];
        let p = self.floats(&pos, "VEC3", 4);
        self.json["accessors"][p]["min"] = json!([-1, -1, 0]);
        self.json["accessors"][p]["max"] = json!([1, 1, 0]);
        let n = self.floats(&[0.0, 0.0, 1.0].repeat(4), "VEC3", 4);
        let uv = self.floats(&[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0], "VEC2", 4);
        let i = self.u16s(&[0, 1, 2, 0, 2, 3], "SCALAR", 6);
        json!({ "attributes": { "POSITION": p, "NORMAL": n, "TEXCOORD_0": uv }, "indices": i })
    }
    pub fn mesh(&mut self, primitive: Value) -> usize {
        self.push("meshes", json!({ "primitives": [primitive] }))
    }
    /// The `.gltf` bytes, the buffer as a `data:` URI, with a camera and a
    /// light so that the render sees the geometry.
    pub fn gltf(mut self) -> Vec<u8> {
        self.json["cameras"] = json!([{ "type": "perspective", "perspective": { "yfov": 1.0, "znear": 0.01 } }]);
        let cam = self.node(json!({ "camera": 0, "translation": [0, 0, 4] }));
        self.root(cam);
        self.json["extensionsUsed"] = json!(["KHR_lights_punctual"]);
        self.json["extensions"] =
            json!({ "KHR_lights_punctual": { "lights": [{ "type": "point", "intensity": 683 }] } });
        let light =
            self.node(json!({ "translation": [1, 1, 3], "extensions": { "KHR_lights_punctual": { "light": 0 } } }));
        self.root(light);
        self.json["buffers"] = json!([{ "byteLength": self.bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&self.bin)) }]);
        serde_json::to_vec(&self.json).expect("JSON")
    }
}

pub fn base64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            s.push(if k <= c.len() { T[(n >> (18 - 6 * k) & 63) as usize] as char } else { '=' });
        }
    }
    s
}

/// Loads `gltf` (at `time`), and when it loads renders it: no panic, every
/// pixel finite.
pub fn load_and_render(gltf: &[u8], time: Option<f32>) {
    let options =
        LoadOptions { headlight: true, max_memory: Some(256 << 20), texcoord0: true, time, ..LoadOptions::default() };
    let Ok(scene) = load_bytes(gltf, Path::new("fuzz.gltf"), Path::new("/nonexistent-strahl-fuzz"), &options) else {
        return;
    };
    let prepared = Prepared::new(scene);
    let options = RenderOptions {
        width: Some(8),
        height: Some(6),
        spp: 2,
        passes: Pass::ALL.to_vec(),
        ..RenderOptions::default()
    };
    let Ok(request) = RenderRequest::new(prepared.scene(), &options) else { return };
    let film = render(&prepared, &request, &|_, _| {}, &AtomicBool::new(false)).expect("never cancelled").film;
    assert!(film.pixels.iter().flatten().all(|v| v.is_finite()), "non-finite pixel");
}

const INTERPOLATIONS: [&str; 4] = ["LINEAR", "STEP", "CUBICSPLINE", "SMOOTH"];

/// A sampler of `keys` keyframes for `width`-wide values; the output may
/// claim a count that does not fit.
fn sampler(d: &mut Doc, b: &mut Bytes<'_>, width: usize, ty: &str) -> Value {
    let kinds = if b.below(16) == 0 { 4 } else { 3 };
    let interpolation = INTERPOLATIONS[b.below(kinds)];
    let keys = b.below(5);
    let mut times: Vec<f32> = (0..keys).map(|_| b.f32()).collect();
    if b.below(4) != 0 {
        times.sort_by(f32::total_cmp);
    }
    let per_key = if interpolation == "CUBICSPLINE" { 3 } else { 1 };
    let n = keys * per_key + b.below(3) - b.below(2).min(keys * per_key);
    let values = b.f32s(n * width);
    let input = d.floats(&times, "SCALAR", keys);
    // A SCALAR output (weights) holds `width` scalars per value.
    let output = d.floats(&values, ty, if ty == "SCALAR" { n * width } else { n });
    json!({ "input": input, "output": output, "interpolation": interpolation })
}

/// Animation sampling: a quad with two morph targets animated by up to
/// four channels (translation, rotation, scale, weights) with keyframes,
/// interpolation (CUBICSPLINE tangents included) and counts from the
/// bytes, and sometimes a channel naming a sampler that does not exist.
pub fn animation(data: &[u8]) {
    let mut b = Bytes(data);
    let mut d = Doc::new();
    let mut prim = d.quad();
    let t0 = d.floats(&[0.0, 0.0, 1.0].repeat(4), "VEC3", 4);
    let t1 = d.floats(&b.f32s(12), "VEC3", 4);
    prim["targets"] = json!([{ "POSITION": t0 }, { "POSITION": t1 }]);
    let mesh = d.mesh(prim);
    let node = d.node(json!({ "mesh": mesh }));
    d.root(node);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for _ in 0..1 + b.below(4) {
        let (path, width, ty) =
            [("translation", 3, "VEC3"), ("rotation", 4, "VEC4"), ("scale", 3, "VEC3"), ("weights", 2, "SCALAR")]
                [b.below(4)];
        // Weights: one scalar per morph target (two) per value.
        let s = sampler(&mut d, &mut b, width, ty);
        samplers.push(s);
        let index = if b.below(32) == 0 { samplers.len() + b.below(3) } else { samplers.len() - 1 };
        channels.push(json!({ "sampler": index, "target": { "node": node, "path": path } }));
    }
    d.json["animations"] = json!([{ "samplers": samplers, "channels": channels }]);
    let t = b.f32();
    load_and_render(&d.gltf(), Some(t));
}

/// Skins: a quad skinned to up to four joints (node indices from the
/// bytes, possibly missing), JOINTS_0 indices possibly past the skin,
/// WEIGHTS_0 that need not sum to 1, inverseBindMatrices of any count, the
/// joints' rotations animated.
pub fn skin(data: &[u8]) {
    let mut b = Bytes(data);
    let mut d = Doc::new();
    let mut prim = d.quad();
    let joints: Vec<u16> = (0..16)
        .map(|_| {
            let n = if b.below(8) == 0 { 256 } else { 4 };
            b.below(n) as u16
        })
        .collect();
    let j = d.u16s(&joints, "VEC4", 4);
    let w = d.floats(&b.f32s(16), "VEC4", 4);
    prim["attributes"]["JOINTS_0"] = json!(j);
    prim["attributes"]["WEIGHTS_0"] = json!(w);
    let mesh = d.mesh(prim);
    let n_joints = b.below(5);
    let mut joint_nodes = Vec::new();
    for k in 0..n_joints {
        let node = d.node(json!({ "translation": [b.f32(), b.f32(), b.f32()], "rotation": [0, 0, 0, 1] }));
        if k == 0 || b.below(2) == 0 {
            d.root(node);
        } else {
            let parent = joint_nodes[b.below(joint_nodes.len())];
            d.json["nodes"][parent]["children"] = json!([node]);
        }
        joint_nodes.push(node);
    }
    let mut skin =
        json!({ "joints": joint_nodes.iter().map(|&n| if b.below(16) == 0 { n + 50 } else { n }).collect::<Vec<_>>() });
    if b.below(3) != 0 {
        let count = if b.below(4) == 0 { b.below(6) } else { n_joints };
        let mut m = Vec::new();
        for _ in 0..count {
            let mut id = [1.0f32, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
            if b.below(2) == 0 {
                id[b.below(16)] = b.f32();
            }
            m.extend(id);
        }
        skin["inverseBindMatrices"] = json!(d.floats(&m, "MAT4", count));
    }
    d.json["skins"] = json!([skin]);
    let node = d.node(json!({ "mesh": mesh, "skin": 0 }));
    d.root(node);
    if !joint_nodes.is_empty() && b.below(2) == 0 {
        let s = sampler(&mut d, &mut b, 4, "VEC4");
        d.json["animations"] = json!([{ "samplers": [s], "channels": [{ "sampler": 0, "target": { "node": joint_nodes[0], "path": "rotation" } }] }]);
    }
    let t = b.f32();
    load_and_render(&d.gltf(), Some(t));
}

/// Morph targets: up to three targets, each POSITION and NORMAL either
/// dense or sparse (indices of any type, order and range; values of any
/// count), with weights from the bytes on the mesh or the node.
pub fn morph(data: &[u8]) {
    let mut b = Bytes(data);
    let mut d = Doc::new();
    let mut prim = d.quad();
    let mut targets = Vec::new();
    for _ in 0..b.below(4) {
        let mut target = json!({});
        for attribute in ["POSITION", "NORMAL"] {
            if b.below(3) == 0 {
                continue;
            }
            let a = if b.below(2) == 0 {
                d.floats(&b.f32s(12), "VEC3", 4)
            } else {
                let count = b.below(6);
                let indices: Vec<u16> = (0..count)
                    .map(|_| {
                        let n = if b.below(8) == 0 { 65536 } else { 5 };
                        b.below(n) as u16
                    })
                    .collect();
                let iv = d.view(&indices.iter().flat_map(|i| i.to_le_bytes()).collect::<Vec<_>>());
                let (more, fewer) = (b.below(2), b.below(2));
                let values: Vec<u8> =
                    b.f32s(3 * (count + more).saturating_sub(fewer)).iter().flat_map(|f| f.to_le_bytes()).collect();
                let vv = d.view(&values);
                let base = if b.below(2) == 0 { json!(null) } else { json!(d.view(&[0u8; 48])) };
                let mut a = json!({ "componentType": 5126, "count": 4, "type": "VEC3",
                    "sparse": { "count": count.max(1), "indices": { "bufferView": iv, "componentType": 5123 }, "values": { "bufferView": vv } } });
                if !base.is_null() {
                    a["bufferView"] = base;
                }
                d.push("accessors", a)
            };
            target[attribute] = json!(a);
        }
        targets.push(target);
    }
    if !targets.is_empty() {
        prim["targets"] = json!(targets);
    }
    let n_weights = b.below(5);
    let weights = b.f32s(n_weights);
    let mut mesh = json!({ "primitives": [prim] });
    let mut node = json!({});
    let w =
        Value::from(weights.iter().map(|&w| if w.is_finite() { json!(w) } else { json!(1e39) }).collect::<Vec<_>>());
    if b.below(2) == 0 {
        mesh["weights"] = w;
    } else {
        node["weights"] = w;
    }
    let m = d.push("meshes", mesh);
    node["mesh"] = json!(m);
    let n = d.node(node);
    d.root(n);
    load_and_render(&d.gltf(), None);
}

/// Alpha textures: a small grey-alpha or RGBA PNG (8 or 16 bits; size and
/// texels from the bytes) as base color of a MASK or BLEND material with
/// cutoff, factor alpha and COLOR_0 alpha from the bytes, over a second
/// quad behind it.
pub fn alpha(data: &[u8]) {
    load_and_render(&alpha_gltf(data), None);
}

/// [`alpha`]'s file.
pub fn alpha_gltf(data: &[u8]) -> Vec<u8> {
    let mut b = Bytes(data);
    let mut d = Doc::new();
    let (w, h) = (1 + b.below(4) as u32, 1 + b.below(4) as u32);
    let color_type = [4u8, 6, 2, 0][b.below(4)];
    let depth = if b.below(2) == 0 { 8 } else { 16 };
    let channels = match color_type {
        4 => 2,
        6 => 4,
        2 => 3,
        _ => 1,
    };
    let row = w as usize * channels * depth / 8;
    let pixels: Vec<u8> = (0..h as usize * row).map(|_| b.u8()).collect();
    let png = png(w, h, color_type, depth as u8, &pixels);
    let view = d.view(&png);
    d.json["images"] = json!([{ "bufferView": view, "mimeType": "image/png" }]);
    d.json["textures"] = json!([{ "source": 0 }]);
    let mode = ["MASK", "BLEND", "OPAQUE"][b.below(3)];
    let cutoff = b.f32();
    let factor = b.f32();
    let mut material = json!({ "alphaMode": mode, "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 },
        "baseColorFactor": [1, 1, 1, if factor.is_finite() { json!(factor) } else { json!(0.5) }] } });
    if b.below(2) == 0 {
        material["alphaCutoff"] = if cutoff.is_finite() { json!(cutoff) } else { json!(-0.5) };
    }
    if b.below(4) == 0 {
        material["doubleSided"] = json!(true);
    }
    d.json["materials"] = json!([material, {}]);
    let mut front = d.quad();
    front["material"] = json!(0);
    if b.below(2) == 0 {
        let c = d.floats(&b.f32s(16), "VEC4", 4);
        front["attributes"]["COLOR_0"] = json!(c);
    }
    let m = d.mesh(front);
    let n = d.node(json!({ "mesh": m }));
    d.root(n);
    let mut back = d.quad();
    back["material"] = json!(1);
    let m = d.mesh(back);
    let n = d.node(json!({ "mesh": m, "translation": [0.3, 0.2, -1], "scale": [2, 2, 2] }));
    d.root(n);
    d.gltf()
}

/// A PNG whose header claims `width` × `height` (colour type
/// `color_type`, 8 bits) over one row of pixel data.
pub fn png_header(width: u32, height: u32, color_type: u8) -> Vec<u8> {
    let mut p = png(1, 1, color_type, 8, &[0; 4]);
    p[16..20].copy_from_slice(&width.to_be_bytes());
    p[20..24].copy_from_slice(&height.to_be_bytes());
    let crc = crc32(&p[12..29]);
    p[29..33].copy_from_slice(&crc.to_be_bytes());
    p
}

/// A PNG with stored (uncompressed) deflate blocks, filter 0 on every row.
pub fn png(width: u32, height: u32, color_type: u8, depth: u8, pixels: &[u8]) -> Vec<u8> {
    let row = pixels.len() / height.max(1) as usize;
    let mut raw = Vec::new();
    for r in pixels.chunks(row.max(1)) {
        raw.push(0);
        raw.extend_from_slice(r);
    }
    let mut z = vec![0x78, 0x01];
    let chunks: Vec<&[u8]> = raw.chunks(65535).collect();
    for (k, c) in chunks.iter().enumerate() {
        z.push(u8::from(k + 1 == chunks.len()));
        z.extend((c.len() as u16).to_le_bytes());
        z.extend((!(c.len() as u16)).to_le_bytes());
        z.extend_from_slice(c);
    }
    let (mut a, mut bsum) = (1u32, 0u32);
    for &x in &raw {
        a = (a + x as u32) % 65521;
        bsum = (bsum + a) % 65521;
    }
    z.extend(((bsum << 16) | a).to_be_bytes());
    let chunk = |tag: &[u8], data: &[u8]| {
        let mut c = (data.len() as u32).to_be_bytes().to_vec();
        c.extend_from_slice(tag);
        c.extend_from_slice(data);
        c.extend(crc32(&c[4..]).to_be_bytes());
        c
    };
    let mut ihdr = width.to_be_bytes().to_vec();
    ihdr.extend(height.to_be_bytes());
    ihdr.extend([depth, color_type, 0, 0, 0]);
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    out.extend(chunk(b"IHDR", &ihdr));
    out.extend(chunk(b"IDAT", &z));
    out.extend(chunk(b"IEND", &[]));
    out
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &x in data {
        c ^= x as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

/// `merge`'s band reader on any bytes: Ok or Err, never a panic; a band
/// that reads has consistent sizes.
pub fn exr_band(data: &[u8]) {
    if let Ok(band) = strahl_image::read_exr_band_from(std::io::Cursor::new(data)) {
        let _ = band.text_attribute("strahlSettings");
    }
}
