//! No input makes the loader panic: a glTF using every feature is damaged
//! in thousands of deterministic ways (JSON values replaced by wrong ones,
//! bytes of the GLB flipped or cut), and each load must return Ok or a
//! one-line error naming the file.
mod common;

use std::path::Path;

use common::{Gltf, UBYTE, USHORT, defaults, png_rgb};
use serde_json::{Value, json};

/// Every feature the loader reads, in one small file.
fn everything() -> Gltf {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]);
    let nrm = g.vec3s(&[[0.0, 0.0, 1.0]; 4]);
    let uv = g.raw(&[0, 0, 255, 0, 0, 255, 255, 255], UBYTE, 4, "VEC2", true);
    let col = g.raw(&[255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 9, 9, 9, 9], UBYTE, 4, "VEC4", true);
    let idx = g.indices_u16(&[0, 1, 2, 2, 1, 3]);
    let iv = g.view(&1u16.to_le_bytes(), None);
    let vv = g.view(&[0u8; 12], None);
    let mut sparse = g.json["accessors"][pos].clone();
    sparse["sparse"] =
        json!({ "count": 1, "indices": { "bufferView": iv, "componentType": USHORT }, "values": { "bufferView": vv } });
    let sp = g.push("accessors", sparse);
    let img = g.image_png(&png_rgb(2, 2, |x, y| [x as u8, y as u8, 0]));
    let tex = g.texture(img, Some(json!({ "wrapS": 33071, "magFilter": 9728 })));
    g.push(
        "materials",
        json!({ "name": "M", "pbrMetallicRoughness": { "baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0.5, "roughnessFactor": 0.5,
                "baseColorTexture": { "index": tex, "extensions": { "KHR_texture_transform": { "offset": [0.1, 0.2], "rotation": 0.3, "scale": [2, 2] } } } },
                "emissiveFactor": [1, 1, 1], "emissiveTexture": { "index": tex },
                "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 2 } },
                "extras": { "diffuse": [1, 0, 0], "shininess": 5 } }),
    );
    let mesh = g.push(
        "meshes",
        json!({ "primitives": [
            { "attributes": { "POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv, "COLOR_0": col }, "indices": idx, "material": 0 },
            { "attributes": { "POSITION": sp }, "mode": 5 },
            { "attributes": { "POSITION": pos }, "mode": 0 },
        ] }),
    );
    let t = g.vec3s(&[[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]]);
    let light = g.light(json!({ "type": "spot", "name": "S", "intensity": 100, "range": 9, "spot": { "innerConeAngle": 0.1, "outerConeAngle": 0.5 }, "extras": { "constAtt": 1 } }));
    g.push(
        "cameras",
        json!({ "type": "perspective", "perspective": { "yfov": 0.8, "znear": 0.1, "aspectRatio": 1.5 } }),
    );
    let a = g.node(
        json!({ "mesh": mesh, "scale": [-1, 2, 1], "extensions": { "EXT_mesh_gpu_instancing": { "attributes": { "TRANSLATION": t } } } }),
    );
    let b = g.node(
        json!({ "extensions": { "KHR_lights_punctual": { "light": light } }, "extras": { "linAtt": 0.5 }, "rotation": [0, 0.6, 0, 0.8] }),
    );
    let c = g.node(json!({ "camera": 0, "translation": [0, 0, 5], "children": [b] }));
    let root = g.node(json!({ "children": [a, c], "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1] }));
    g.scene(&[root]);
    g.use_extension("KHR_texture_transform");
    g.use_extension("KHR_materials_emissive_strength");
    g.use_extension("EXT_mesh_gpu_instancing");
    g
}

/// xorshift64*: deterministic, no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Paths to every value in the JSON tree.
fn paths(v: &Value, here: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    out.push(here.clone());
    match v {
        Value::Object(m) => {
            for (k, c) in m {
                here.push(json!(k));
                paths(c, here, out);
                here.pop();
            }
        }
        Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                here.push(json!(i));
                paths(c, here, out);
                here.pop();
            }
        }
        _ => {}
    }
}

/// The JSON pointer of a path.
fn pointer(path: &[Value]) -> String {
    path.iter()
        .map(|k| match k {
            Value::String(s) => format!("/{}", s.replace('~', "~0").replace('/', "~1")),
            other => format!("/{other}"),
        })
        .collect()
}

fn check(bytes: &[u8], what: &str) {
    let result = std::panic::catch_unwind(|| {
        strahl_scene::load_bytes(bytes, Path::new("fuzz.glb"), Path::new("/nonexistent"), &defaults())
    });
    match result {
        Ok(Ok(_)) => {}
        Ok(Err(e)) => {
            let text = e.to_string();
            assert!(text.starts_with("fuzz.glb: ") && !text.contains('\n'), "{what}: {text}");
        }
        Err(_) => panic!("panicked on {what}"),
    }
}

#[test]
fn the_feature_file_itself_loads() {
    let g = everything();
    let scene = strahl_scene::load_bytes(&g.to_glb(), Path::new("x.glb"), Path::new("."), &defaults()).unwrap();
    assert_eq!(scene.stats().instances, 2);
    assert_eq!(scene.lights().len(), 1);
    assert_eq!(scene.textures().len(), 1);
    let baked = scene.to_baked();
    assert!(!baked.triangles().base_uvs.is_empty() && !baked.triangles().colors.is_empty());
}

#[test]
fn wrong_json_values_never_panic() {
    let base = everything();
    let mut all = Vec::new();
    paths(&base.json, &mut Vec::new(), &mut all);
    let replacements = [
        json!(-1),
        json!(0),
        json!(1),
        json!(2),
        json!(7),
        json!(255),
        json!(65536),
        json!(4294967295u64),
        json!(18446744073709551615u64),
        json!(0.5),
        json!(-0.5),
        json!(1e39),
        json!(-1e39),
        json!("x"),
        json!([]),
        json!([0, 0]),
        json!({}),
        json!(null),
        json!(true),
        json!(5126),
        json!(5121),
        json!("VEC2"),
        json!("MAT4"),
    ];
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for round in 0..3000 {
        let mut g = Gltf { json: base.json.clone(), bin: base.bin.clone() };
        // One to three damaged values per file.
        for _ in 0..1 + rng.below(3) {
            let path = &all[1 + rng.below(all.len() - 1)];
            // An earlier replacement may have removed this path.
            if let Some(v) = g.json.pointer_mut(&pointer(path)) {
                *v = replacements[rng.below(replacements.len())].clone();
            }
        }
        check(&g.to_glb(), &format!("round {round}: {}", serde_json::to_string(&g.json).unwrap()));
    }
}

#[test]
fn damaged_bytes_never_panic() {
    let glb = everything().to_glb();
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    for round in 0..2000 {
        let mut bytes = glb.clone();
        match round % 3 {
            0 => bytes.truncate(rng.below(glb.len())),
            _ => {
                for _ in 0..1 + rng.below(8) {
                    let i = rng.below(bytes.len());
                    bytes[i] ^= 1 << rng.below(8);
                }
            }
        }
        check(&bytes, &format!("byte round {round}"));
    }
}
