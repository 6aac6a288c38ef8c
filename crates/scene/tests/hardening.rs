//! Hostile v2 data (issue 23): non-finite or degenerate keyframes, morph
//! weights beyond f32 or absurdly large, a negative alphaCutoff are warned
//! fallbacks; an index out of range names its value and the count.
mod common;

use common::{Gltf, at, defaults, triangle};
use glam::Vec3;
use serde_json::json;
use strahl_scene::{AlphaMode, Scene};

/// A triangle on node 0 at translation (1, 2, 3), animated by one channel.
fn animated(path: &str, times: &[f32], values: &[f32], ty: &str, interpolation: &str) -> Gltf {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    g.node(json!({ "mesh": mesh, "translation": [1, 2, 3] }));
    g.scene(&[0]);
    let s = g.sampler(times, values, ty, interpolation);
    g.animation("a", vec![(0, path, s)]);
    g
}

fn warned(scene: &Scene, needles: &[&str]) -> bool {
    scene.warnings().iter().any(|w| needles.iter().all(|n| w.contains(n)))
}

fn min_corner(scene: &Scene) -> Vec3 {
    scene.positions().iter().flatten().fold(Vec3::splat(f32::INFINITY), |a, &b| a.min(b))
}

#[test]
fn a_nan_or_infinite_keyframe_is_not_applied_with_a_warning() {
    for (path, values, ty) in [
        ("translation", vec![0.0, 0.0, 0.0, f32::NAN, 0.0, 0.0], "VEC3"),
        ("scale", vec![1.0, 1.0, 1.0, f32::INFINITY, 1.0, 1.0], "VEC3"),
        ("rotation", vec![0.0, 0.0, 0.0, 1.0, 0.0, f32::NEG_INFINITY, 0.0, 1.0], "VEC4"),
    ] {
        let s = animated(path, &[0.0, 1.0], &values, ty, "LINEAR").load(&at(0.5)).unwrap();
        assert!(
            warned(&s, &["animation 0 'a' sampler 0", &format!("node 0 {path}"), "keyframe 1", "not a finite number"]),
            "{path}: {:?}",
            s.warnings()
        );
        // The node keeps its stored transform.
        assert_close!(min_corner(&s), Vec3::new(1.0, 2.0, 3.0));
    }
    // A CUBICSPLINE tangent counts too.
    let tangent = [f32::INFINITY, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let mut values = tangent.to_vec();
    values.extend([0.0, 0.0, 0.0, 6.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let s = animated("translation", &[0.0, 1.0], &values, "VEC3", "CUBICSPLINE").load(&at(0.5)).unwrap();
    assert!(warned(&s, &["keyframe 0 holds inf"]), "{:?}", s.warnings());
}

#[test]
fn sampling_that_overflows_is_not_applied() {
    // Finite keys, but b − a in the lerp between ±3e38 overflows.
    let g = animated("translation", &[0.0, 1.0], &[-3e38, 0.0, 0.0, 3e38, 0.0, 0.0], "VEC3", "LINEAR");
    let s = g.load(&at(0.25)).unwrap();
    assert!(warned(&s, &["node 0 translation", "overflows the range of f32", "not applied"]), "{:?}", s.warnings());
    assert_close!(min_corner(&s), Vec3::new(1.0, 2.0, 3.0));
}

#[test]
fn a_zero_length_rotation_keyframe_is_the_identity_with_a_warning() {
    let values = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let s = animated("rotation", &[0.0, 1.0], &values, "VEC4", "STEP").load(&at(0.5)).unwrap();
    assert!(warned(&s, &["node 0 rotation", "rotation keyframe 0 has zero length", "identity"]), "{:?}", s.warnings());
    assert_close!(min_corner(&s), Vec3::new(1.0, 2.0, 3.0));
}

/// A unit triangle whose one morph target moves it by +1 in x.
fn morphed(weights: serde_json::Value) -> Gltf {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let delta = g.vec3s(&[[1.0, 0.0, 0.0]; 3]);
    g.push(
        "meshes",
        json!({ "primitives": [{ "attributes": { "POSITION": pos }, "targets": [{ "POSITION": delta }] }] }),
    );
    g.node(json!({ "mesh": 0, "weights": weights }));
    g.scene(&[0]);
    g
}

#[test]
fn a_morph_weight_beyond_f32_is_zero_and_a_huge_one_is_clamped() {
    // JSON 1e39 parses to +inf as an f32.
    let s = morphed(json!([1e39])).load_default();
    assert!(warned(&s, &["node 0", "morph weight 0 is inf", "taken as 0"]), "{:?}", s.warnings());
    assert_close!(min_corner(&s), Vec3::ZERO);
    let s = morphed(json!([1e30])).load_default();
    assert!(warned(&s, &["node 0", "morph weight 0 is 1e30", "clamped to 1000"]), "{:?}", s.warnings());
    assert_close!(min_corner(&s), Vec3::new(1000.0, 0.0, 0.0));
    // Ordinary weights: no warning.
    let s = morphed(json!([0.5])).load_default();
    assert!(!warned(&s, &["morph weight"]), "{:?}", s.warnings());
}

#[test]
fn an_animated_nan_morph_weight_is_not_applied() {
    let mut g = morphed(json!([0.25]));
    let s = g.sampler(&[0.0, 1.0], &[0.0, f32::NAN], "SCALAR", "LINEAR");
    g.animation("w", vec![(0, "weights", s)]);
    let s = g.load(&at(0.5)).unwrap();
    assert!(warned(&s, &["node 0 weights", "not a finite number"]), "{:?}", s.warnings());
    assert_close!(min_corner(&s), Vec3::new(0.25, 0.0, 0.0));
}

#[test]
fn a_negative_alpha_cutoff_is_zero_with_a_warning() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    g.json["meshes"][mesh]["primitives"][0]["material"] = json!(0);
    g.push("materials", json!({ "name": "leaf", "alphaMode": "MASK", "alphaCutoff": -0.5 }));
    g.node(json!({ "mesh": mesh }));
    g.scene(&[0]);
    let s = g.load_default();
    assert!(warned(&s, &["material 0 'leaf'", "alphaCutoff -0.5 is negative", "taken as 0"]), "{:?}", s.warnings());
    assert_eq!(s.materials()[0].alpha_mode, AlphaMode::Mask { cutoff: 0.0 });
}

#[test]
fn a_channel_naming_a_missing_sampler_names_the_index_and_the_count() {
    let mut g = animated("translation", &[0.0, 1.0], &[0.0; 6], "VEC3", "LINEAR");
    g.json["animations"][0]["channels"][0]["sampler"] = json!(5);
    let e = g.load(&at(0.5)).unwrap_err().to_string();
    assert!(e.contains("test.gltf") && e.contains("sampler 5 does not exist, the animation has 1"), "{e}");
    assert!(!e.contains("Index out of bounds"), "{e}");
}

#[test]
fn a_skin_joint_naming_a_missing_node_names_the_index_and_the_count() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    g.node(json!({ "mesh": mesh, "skin": 0 }));
    g.scene(&[0]);
    g.push("skins", json!({ "joints": [0, 7] }));
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("skins[0].joints[1]") && e.contains("joint node 7 does not exist, the file has 1"), "{e}");
    // And a channel's target node.
    let mut g = animated("translation", &[0.0, 1.0], &[0.0; 6], "VEC3", "LINEAR");
    g.json["animations"][0]["channels"][0]["target"]["node"] = json!(9);
    let e = g.load(&at(0.5)).unwrap_err().to_string();
    assert!(e.contains("node 9 does not exist, the file has 1"), "{e}");
}
