//! File-level rules: which scene is rendered, extensions (supported,
//! ignored, unsupported required and optional), and the summary that
//! `strahl info` prints.
mod common;

use common::{Gltf, defaults, triangle};
use serde_json::json;
use strahl_scene::{LoadError, LoadOptions};

/// Two scenes: scene 0 has one triangle, scene 1 has two.
fn two_scenes(default: Option<usize>) -> Gltf {
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    let a = g.node(json!({ "mesh": m }));
    let b = g.node(json!({ "mesh": m }));
    let c = g.node(json!({ "mesh": m }));
    g.push("scenes", json!({ "nodes": [a] }));
    g.push("scenes", json!({ "nodes": [b, c] }));
    if let Some(d) = default {
        g.set("scene", json!(d));
    }
    g
}

#[test]
fn scene_option_then_default_scene_then_scene_0() {
    let tris =
        |g: &Gltf, scene: Option<usize>| g.load(&LoadOptions { scene, ..defaults() }).map(|s| s.drawn_triangle_count());
    let with_default = two_scenes(Some(1));
    assert_eq!(tris(&with_default, None).unwrap(), 2);
    assert_eq!(tris(&with_default, Some(0)).unwrap(), 1);
    let without = two_scenes(None);
    assert_eq!(tris(&without, None).unwrap(), 1);
    assert_eq!(tris(&without, Some(1)).unwrap(), 2);
    let e = tris(&without, Some(2)).unwrap_err().to_string();
    assert!(e.starts_with("test.gltf: ") && e.contains("scene 2") && e.contains("2 scene(s)"), "{e}");
}

#[test]
fn unsupported_required_extension_is_an_error_naming_it() {
    for ext in ["KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_texture_basisu"] {
        let mut g = Gltf::new();
        let m = triangle(&mut g);
        let n = g.node(json!({ "mesh": m }));
        g.scene(&[n]);
        g.require_extension(ext);
        let e = g.load(&defaults()).unwrap_err();
        assert!(matches!(&e, LoadError::UnsupportedExtension { extension, .. } if extension == ext), "{e:?}");
        let text = e.to_string();
        assert!(text.starts_with("test.gltf: ") && text.contains(ext) && !text.contains('\n'), "{text}");
    }
}

#[test]
fn a_refused_extension_is_named_even_when_its_data_breaks_the_parse() {
    // KHR_texture_basisu textures may lack "source", which gltf-json cannot
    // parse; the extension must still be what the error names.
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    g.push("textures", json!({ "extensions": { "KHR_texture_basisu": { "source": 0 } } }));
    g.require_extension("KHR_texture_basisu");
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("KHR_texture_basisu"), "{e}");
}

#[test]
fn optional_unsupported_extensions_warn_once_each() {
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    g.push("materials", json!({ "extensions": { "VENDOR_magic": {} } }));
    g.push("materials", json!({ "extensions": { "VENDOR_magic": {} } }));
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    g.use_extension("VENDOR_magic");
    g.use_extension("KHR_materials_sheen");
    let scene = g.load_default();
    assert_eq!(scene.warnings().iter().filter(|w| w.contains("VENDOR_magic")).count(), 1, "{:?}", scene.warnings());
    assert_eq!(
        scene.warnings().iter().filter(|w| w.contains("KHR_materials_sheen")).count(),
        1,
        "{:?}",
        scene.warnings()
    );
    // Supported ones are silent.
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    for ext in
        ["KHR_lights_punctual", "KHR_texture_transform", "KHR_materials_emissive_strength", "EXT_mesh_gpu_instancing"]
    {
        g.require_extension(ext);
    }
    let scene = g.load_default();
    assert!(scene.warnings().iter().all(|w| !w.contains("extension")), "{:?}", scene.warnings());
}

#[test]
fn required_pbr_refinements_load_with_a_warning() {
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    g.require_extension("KHR_materials_iridescence");
    let scene = g.load_default();
    assert!(
        scene.warnings().iter().any(|w| w.contains("KHR_materials_iridescence") && w.contains("ignored")),
        "{:?}",
        scene.warnings()
    );
}

#[test]
fn invalid_gltf_is_a_one_line_error() {
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    g.node(json!({ "mesh": m, "children": [7] }));
    g.scene(&[0]);
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.starts_with("test.gltf: invalid glTF") && e.contains("nodes[0].children[0]") && !e.contains('\n'), "{e}");
    let mut g = Gltf::new();
    g.set("asset", json!({ "version": "1.0" }));
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("only glTF 2.0"), "{e}");
    let g = Gltf::new();
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("no scenes"), "{e}");
}

#[test]
fn summary_reports_counts_lights_materials_cameras_and_warnings() {
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    g.push(
        "materials",
        json!({ "name": "Red", "pbrMetallicRoughness": { "baseColorFactor": [1, 0, 0, 1] }, "extras": { "diffuse": [0.5, 0, 0] } }),
    );
    g.json["meshes"][m]["primitives"][0]["material"] = json!(0);
    let l = g.light(json!({ "type": "spot", "name": "Spot", "intensity": 683, "spot": { "innerConeAngle": 0.1, "outerConeAngle": 0.1 } }));
    let ln = g.node(json!({ "extensions": { "KHR_lights_punctual": { "light": l } } }));
    let mn = g.node(json!({ "mesh": m }));
    g.scene(&[mn, ln]);
    g.use_extension("VENDOR_magic");
    let scene = g.load_default();
    let s = strahl_scene::summary(&scene);
    assert_eq!(s.counts.triangles, 1);
    assert_eq!(
        (s.counts.lights, s.counts.materials, s.counts.cameras, s.counts.nodes, s.counts.meshes),
        (1, 1, 1, 2, 1)
    );
    assert_eq!(s.lights[0].kind, "spot");
    assert_eq!(s.lights[0].inner_cone, s.lights[0].outer_cone);
    assert_eq!(s.materials[0].overridden, vec!["diffuse"]);
    assert!(s.cameras[0].automatic && s.cameras[0].active);
    let j = serde_json::to_value(&s).unwrap();
    assert_eq!(j["lights"][0]["diffuse"], json!([1.0, 1.0, 1.0]));
    assert_eq!(j["materials"][0]["diffuse"], json!([0.5, 0.0, 0.0]));
    assert_eq!(j["counts"]["triangles"], json!(1));
    assert!(j["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("VENDOR_magic")));
    let text = s.to_string();
    for want in [
        "triangles 1",
        "spot 'Spot'",
        "c2 1",
        "cone inner",
        "'Red'",
        "from extras: diffuse",
        "(automatic)",
        "VENDOR_magic",
    ] {
        assert!(text.contains(want), "missing {want:?} in:\n{text}");
    }
}

/// `max_memory` refuses, from the accessor counts and before decoding, a
/// scene whose baked triangles would not fit.
#[test]
fn memory_limit_counts_every_baked_triangle() {
    let mut g = Gltf::new();
    let nodes: Vec<usize> = (0..10)
        .map(|i| {
            let m = triangle(&mut g);
            g.node(json!({ "mesh": m, "translation": [i as f32, 0.0, 0.0] }))
        })
        .collect();
    g.scene(&nodes);
    let per = strahl_scene::BYTES_PER_TRIANGLE;
    let e = g.load(&LoadOptions { max_memory: Some(9 * per), ..defaults() }).unwrap_err().to_string();
    assert!(e.contains("10 triangles") && e.contains("--max-memory"), "{e}");
    let ok = g.load(&LoadOptions { max_memory: Some(10 * per), ..defaults() }).unwrap();
    assert_eq!(ok.triangle_count(), 10);
    assert!(ok.instances().is_empty());
}

/// A mesh shared by ten nodes costs its triangles once plus ten instances.
#[test]
fn memory_limit_counts_a_shared_mesh_once_plus_its_instances() {
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    let nodes: Vec<usize> =
        (0..10).map(|i| g.node(json!({ "mesh": m, "translation": [i as f32, 0.0, 0.0] }))).collect();
    g.scene(&nodes);
    let need = strahl_scene::BYTES_PER_TRIANGLE + 10 * strahl_scene::BYTES_PER_INSTANCE;
    let e = g.load(&LoadOptions { max_memory: Some(need - 1), ..defaults() }).unwrap_err().to_string();
    assert!(e.contains("1 triangles") && e.contains("10 instance(s)") && e.contains("--max-memory"), "{e}");
    let ok = g.load(&LoadOptions { max_memory: Some(need), ..defaults() }).unwrap();
    assert_eq!((ok.triangle_count(), ok.meshes().len(), ok.instances().len()), (0, 1, 10));
    assert_eq!(ok.drawn_triangle_count(), 10);
}

/// External files must resolve inside the scene file's directory tree or an
/// allowed directory (`--allow-path`): `..`, absolute paths and symbolic
/// links out of it are errors that name the URI, for buffers and images
/// alike (an image outside is not a "missing texture" warning).
#[test]
fn external_files_are_confined_to_the_scene_directory() {
    let top = tempfile::tempdir().unwrap();
    let (scene_dir, outside) = (top.path().join("scene"), top.path().join("outside"));
    std::fs::create_dir_all(&scene_dir).unwrap();
    std::fs::create_dir_all(&outside).unwrap();

    // A buffer that leaves the directory.
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    g.write_external(&outside, "unused.gltf", "x.bin", "tri.bin");
    let path = g.write_external(&scene_dir, "scene.gltf", "../outside/tri.bin", "inside.bin");
    let e = strahl_scene::load(&path, &defaults()).unwrap_err().to_string();
    assert!(e.starts_with(&path.display().to_string()), "{e}");
    assert!(e.contains("\"../outside/tri.bin\"") && e.contains("outside the scene's directory"), "{e}");
    let allowed = LoadOptions { allow_paths: vec![outside.clone()], ..defaults() };
    assert_eq!(strahl_scene::load(&path, &allowed).unwrap().triangle_count(), 1);

    // An image that leaves it: an error, not a warning, even for a file
    // that is not an image at all.
    std::fs::write(outside.join("passwd"), b"root:x:0:0").unwrap();
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    let image = g.push("images", json!({ "uri": "../outside/./passwd" }));
    let texture = g.texture(image, None);
    g.push("materials", json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": texture } } }));
    g.json["meshes"][0]["primitives"][0]["material"] = json!(0);
    let path = g.write_external(&scene_dir, "textured.gltf", "textured.bin", "textured.bin");
    let e = strahl_scene::load(&path, &defaults()).unwrap_err().to_string();
    assert!(e.contains("image 0") && e.contains("passwd") && e.contains("outside the scene's directory"), "{e}");
    // Allowed, it is read, fails to decode, and the scene renders untextured.
    let scene = strahl_scene::load(&path, &allowed).unwrap();
    assert!(scene.warnings().iter().any(|w| w.contains("image 0")), "{:?}", scene.warnings());
}
