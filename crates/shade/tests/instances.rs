//! Instancing (contract, "Instances"): a scene whose meshes are drawn by
//! several nodes and by EXT_mesh_gpu_instancing renders equal to the same
//! scene with every instance baked into world space, judged by the
//! reference cases' tolerance rule (only rounding at triangle edges may
//! differ). The scene has non-uniform scale, a mirrored instance, nested
//! transforms, instancing on a node under a transformed parent, and a mesh
//! of two primitives with different materials.
use std::path::Path;

use serde_json::{Value, json};
use strahl_compare::{LinearImage, read_case_tolerances, refcase_verdict};
use strahl_scene::{LoadOptions, Scene, load_bytes};
mod common;
use common::render_film;
use strahl_shade::RenderSettings;

/// A glTF built in memory, written as a .glb.
struct Glb {
    json: Value,
    bin: Vec<u8>,
}

impl Glb {
    fn new() -> Glb {
        let json = json!({ "asset": { "version": "2.0" }, "buffers": [], "bufferViews": [], "accessors": [],
            "meshes": [], "nodes": [], "materials": [] });
        Glb { json, bin: Vec::new() }
    }

    fn push(&mut self, key: &str, v: Value) -> usize {
        let a = self.json[key].as_array_mut().unwrap();
        a.push(v);
        a.len() - 1
    }

    fn floats(&mut self, data: &[f32], kind: &str) -> usize {
        let offset = self.bin.len();
        for f in data {
            self.bin.extend_from_slice(&f.to_le_bytes());
        }
        let view = self.push("bufferViews", json!({ "buffer": 0, "byteOffset": offset, "byteLength": data.len() * 4 }));
        let dims = match kind {
            "VEC3" => 3,
            "VEC4" => 4,
            _ => 1,
        };
        let mut acc = json!({ "bufferView": view, "componentType": 5126, "count": data.len() / dims, "type": kind });
        if kind == "VEC3" {
            let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
            for c in data.chunks(3) {
                for k in 0..3 {
                    lo[k] = lo[k].min(c[k]);
                    hi[k] = hi[k].max(c[k]);
                }
            }
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        self.push("accessors", acc)
    }

    fn bytes(mut self) -> Vec<u8> {
        self.json["buffers"] = json!([{ "byteLength": self.bin.len() }]);
        let mut text = serde_json::to_vec(&self.json).unwrap();
        while !text.len().is_multiple_of(4) {
            text.push(b' ');
        }
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let total = 12 + 8 + text.len() + 8 + self.bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        out
    }
}

/// A UV sphere of radius 1, smooth normals, as two primitives: the upper
/// half (material 0) and the lower half (material 1).
fn sphere_halves(g: &mut Glb) -> usize {
    let (rings, segments) = (12, 16);
    let mut prims = Vec::new();
    for (half, material) in [(0..rings / 2, 0), (rings / 2..rings, 1)] {
        let (mut pos, mut nrm) = (Vec::new(), Vec::new());
        let at = |r: usize, s: usize| {
            let th = std::f32::consts::PI * r as f32 / rings as f32;
            let ph = std::f32::consts::TAU * s as f32 / segments as f32;
            [th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()]
        };
        for r in half {
            for s in 0..segments {
                let q = [at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s + 1)];
                for k in [0, 2, 1, 0, 3, 2] {
                    pos.extend_from_slice(&q[k]);
                    nrm.extend_from_slice(&q[k]);
                }
            }
        }
        let p = g.floats(&pos, "VEC3");
        let n = g.floats(&nrm, "VEC3");
        prims.push(json!({ "attributes": { "POSITION": p, "NORMAL": n }, "material": material }));
    }
    g.push("meshes", json!({ "primitives": prims }))
}

fn ground(g: &mut Glb) -> usize {
    let s = 8.0;
    let pos = [-s, 0.0, -s, -s, 0.0, s, s, 0.0, s, -s, 0.0, -s, s, 0.0, s, s, 0.0, -s];
    let p = g.floats(&pos, "VEC3");
    g.push("meshes", json!({ "primitives": [{ "attributes": { "POSITION": p }, "material": 2 }] }))
}

fn scene_bytes() -> Vec<u8> {
    let mut g = Glb::new();
    for (c, m) in [([0.8, 0.2, 0.1], 0.0), ([0.1, 0.3, 0.9], 0.0), ([0.6, 0.6, 0.6], 0.0)] {
        g.push(
            "materials",
            json!({ "pbrMetallicRoughness": { "baseColorFactor": [c[0], c[1], c[2], 1.0], "metallicFactor": m, "roughnessFactor": 0.4 } }),
        );
    }
    let sphere = sphere_halves(&mut g);
    let floor = ground(&mut g);
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let mut roots = Vec::new();
    roots.push(g.push("nodes", json!({ "mesh": floor, "translation": [0.0, -1.0, 0.0] })));
    // Non-uniform scale, rotated.
    roots.push(g.push(
        "nodes",
        json!({ "mesh": sphere, "translation": [-3.0, 0.0, 0.0], "rotation": [0.0, 0.0, 0.3826834, 0.9238795], "scale": [1.5, 0.5, 1.0] }),
    ));
    // Mirrored.
    roots.push(g.push("nodes", json!({ "mesh": sphere, "translation": [0.0, 0.2, 0.0], "scale": [-1.0, 1.2, 0.8] })));
    // Nested: a transformed parent, a transformed child.
    let child = g.push("nodes", json!({ "mesh": sphere, "translation": [1.0, 0.0, 0.0], "scale": [0.7, 0.7, 0.7] }));
    let inst_t = g.floats(&[0.0, 0.0, 0.0, 0.0, 0.0, 2.0, -2.0, 0.5, 2.5], "VEC3");
    let inst_r = g.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, h, 0.0, h, h, 0.0, 0.0, h], "VEC4");
    let inst_s = g.floats(&[0.4, 0.4, 0.4, 0.3, 0.6, 0.3, -0.5, 0.5, 0.5], "VEC3");
    // EXT_mesh_gpu_instancing on a node whose parent is transformed.
    let gpu = g.push(
        "nodes",
        json!({ "mesh": sphere, "translation": [0.0, 0.0, 0.5],
            "extensions": { "EXT_mesh_gpu_instancing": { "attributes": { "TRANSLATION": inst_t, "ROTATION": inst_r, "SCALE": inst_s } } } }),
    );
    roots.push(g.push(
        "nodes",
        json!({ "children": [child, gpu], "translation": [2.0, 0.0, -1.0], "rotation": [0.0, 0.2588190, 0.0, 0.9659258] }),
    ));
    // Lights: a point light and a sun, so instances shadow each other and the floor.
    g.json["extensions"] = json!({ "KHR_lights_punctual": { "lights": [
        { "type": "point", "intensity": 40000.0, "color": [1.0, 0.9, 0.8] },
        { "type": "directional", "intensity": 1500.0 }
    ] } });
    g.json["extensionsUsed"] = json!(["KHR_lights_punctual", "EXT_mesh_gpu_instancing"]);
    roots.push(g.push(
        "nodes",
        json!({ "translation": [1.0, 5.0, 3.0], "extensions": { "KHR_lights_punctual": { "light": 0 } } }),
    ));
    roots.push(g.push(
        "nodes",
        json!({ "rotation": [-0.5, 0.3, 0.1, 0.8], "extensions": { "KHR_lights_punctual": { "light": 1 } } }),
    ));
    g.json["cameras"] = json!([{ "type": "perspective", "perspective": { "yfov": 0.8, "znear": 0.1 } }]);
    roots.push(g.push(
        "nodes",
        json!({ "camera": 0, "translation": [0.0, 3.0, 9.0], "rotation": [-0.1736482, 0.0, 0.0, 0.9848078] }),
    ));
    g.json["scenes"] = json!([{ "nodes": roots }]);
    g.json["scene"] = json!(0);
    g.bytes()
}

fn image(scene: &Scene, width: u32, height: u32) -> LinearImage {
    let settings = RenderSettings { width, height, spp: 1, ..RenderSettings::default() };
    let film = render_film(scene, &settings);
    LinearImage {
        width: width as usize,
        height: height as usize,
        rgb: film.pixels.iter().map(|p| [p[0], p[1], p[2]]).collect(),
        alpha: Some(film.pixels.iter().map(|p| p[3]).collect()),
    }
}

#[test]
fn instanced_render_equals_the_baked_render() {
    let options = LoadOptions { headlight: false, ..LoadOptions::default() };
    let scene = load_bytes(&scene_bytes(), Path::new("instances.glb"), Path::new("."), &options).unwrap();
    // One sphere mesh, drawn by 3 nodes + 3 GPU instances; the floor baked.
    assert_eq!(scene.meshes().len(), 1);
    assert_eq!(scene.instances().len(), 6);
    assert_eq!(scene.triangle_count(), 2);
    assert!(scene.instances().iter().filter(|i| i.is_mirrored()).count() >= 2);
    let baked = scene.to_baked();
    assert!(baked.instances().is_empty());
    assert_eq!(baked.triangle_count() as u64, scene.drawn_triangle_count());

    let (w, h) = (160, 120);
    let instanced = image(&scene, w, h);
    let reference = image(&baked, w, h);
    let alpha = reference.alpha.as_ref().unwrap();
    let covered = alpha.iter().filter(|&&a| a > 0.0).count();
    assert!(covered > (w * h / 2) as usize, "the test scene fills the picture: {covered}");
    let lit = reference.rgb.iter().filter(|c| c[0] > 0.05).count();
    assert!(lit > (w * h / 4) as usize, "the test scene is lit: {lit}");

    let case = strahl_compare::refcases_dir().join("spheres_flat_smooth/case.json");
    let tol = read_case_tolerances(&case).unwrap().oracle;
    let verdict = refcase_verdict(&instanced, &reference, &tol, Some(&reference)).unwrap();
    assert!(verdict.passed, "{:?}", verdict.failures);
}
