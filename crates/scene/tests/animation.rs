//! Time (contract: "Time"): the file's animations applied at `time`, nodes
//! as stored without one; cameras and lights move with their nodes; the
//! choice of animation and the later-wins rule for conflicting channels.
mod common;

use common::{Gltf, at, defaults, triangle};
use glam::{Quat, Vec3};
use serde_json::json;
use strahl_scene::{AnimationSelect, LightKind, LoadOptions};

/// A camera on node 1 moving along +X from 0 to 10 between t = 0 and 1 s;
/// node 0 draws a triangle.
fn moving_camera(interpolation: &str) -> Gltf {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    g.push("cameras", json!({ "type": "perspective", "perspective": { "yfov": 0.5, "znear": 0.1 } }));
    g.node(json!({ "mesh": mesh }));
    g.node(json!({ "camera": 0, "translation": [0, 0, 5] }));
    g.scene(&[0, 1]);
    let s = g.sampler(&[0.0, 1.0], &[0.0, 0.0, 5.0, 10.0, 0.0, 5.0], "VEC3", interpolation);
    g.animation("fly", vec![(1, "translation", s)]);
    g
}

#[test]
fn an_animated_camera_moves_with_its_node() {
    let g = moving_camera("LINEAR");
    let pos = |t: f32| g.load(&at(t)).unwrap().active_camera().position();
    assert_close!(pos(0.5), Vec3::new(5.0, 0.0, 5.0));
    assert_close!(pos(0.25), Vec3::new(2.5, 0.0, 5.0));
    // Clamped outside the keyframes.
    assert_close!(pos(-3.0), Vec3::new(0.0, 0.0, 5.0));
    assert_close!(pos(7.0), Vec3::new(10.0, 0.0, 5.0));
    let step = moving_camera("STEP");
    assert_close!(step.load(&at(0.9)).unwrap().active_camera().position(), Vec3::new(0.0, 0.0, 5.0));
}

#[test]
fn without_a_time_nodes_are_as_stored_and_a_warning_says_so() {
    let scene = moving_camera("LINEAR").load_default();
    assert_close!(scene.active_camera().position(), Vec3::new(0.0, 0.0, 5.0));
    assert!(scene.warnings().iter().any(|w| w.contains("1 animation(s) not applied")), "{:?}", scene.warnings());
    let timed = moving_camera("LINEAR").load(&at(0.5)).unwrap();
    assert!(!timed.warnings().iter().any(|w| w.contains("animation")), "{:?}", timed.warnings());
}

#[test]
fn a_light_on_an_animated_parent_moves_and_turns_with_it() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    let point = g.light(json!({ "type": "point", "intensity": 683.0 }));
    let spot = g.light(json!({ "type": "spot", "intensity": 683.0, "spot": { "outerConeAngle": 0.5 } }));
    g.node(json!({ "mesh": mesh }));
    g.node(json!({ "children": [2, 3] })); // the turntable
    g.node(json!({ "translation": [1, 0, 0], "extensions": { "KHR_lights_punctual": { "light": point } } }));
    g.node(json!({ "extensions": { "KHR_lights_punctual": { "light": spot } } }));
    g.scene(&[0, 1]);
    // 0 → 90° about +Y over one second.
    let quarter = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    let s = g.sampler(&[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, quarter.x, quarter.y, quarter.z, quarter.w], "VEC4", "LINEAR");
    g.animation("turn", vec![(1, "rotation", s)]);
    let scene = g.load(&at(1.0)).unwrap();
    let LightKind::Point { position } = scene.lights()[0].kind else { panic!("point light") };
    // +X turned 90° about +Y is −Z.
    assert_close!(position, Vec3::new(0.0, 0.0, -1.0));
    let LightKind::Spot { direction, .. } = scene.lights()[1].kind else { panic!("spot light") };
    // The spot's −Z turned 90° about +Y is −X.
    assert_close!(direction, Vec3::new(-1.0, 0.0, 0.0));
    // Halfway: 45°.
    let half = g.load(&at(0.5)).unwrap();
    let LightKind::Point { position } = half.lights()[0].kind else { panic!("point light") };
    let c = std::f32::consts::FRAC_1_SQRT_2;
    assert_close!(position, Vec3::new(c, 0.0, -c));
}

#[test]
fn animated_mesh_nodes_move_their_triangles() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    g.node(json!({ "mesh": mesh, "scale": [1, 1, 1] }));
    g.scene(&[0]);
    let s = g.sampler(&[0.0, 2.0], &[1.0, 1.0, 1.0, 3.0, 3.0, 3.0], "VEC3", "LINEAR");
    g.animation("grow", vec![(0, "scale", s)]);
    let scene = g.load(&at(1.0)).unwrap();
    assert_close!(scene.positions()[0][1], Vec3::new(2.0, 0.0, 0.0));
}

/// Two animations move node 1 (the camera); the second in the file wins.
fn two_animations() -> Gltf {
    let mut g = moving_camera("LINEAR");
    let s = g.sampler(&[0.0], &[0.0, 7.0, 0.0], "VEC3", "STEP");
    g.animation("lift", vec![(1, "translation", s)]);
    g
}

#[test]
fn the_later_animation_wins_a_conflict_with_one_warning() {
    let scene = two_animations().load(&at(0.5)).unwrap();
    assert_close!(scene.active_camera().position(), Vec3::new(0.0, 7.0, 0.0));
    let conflicts: Vec<&String> =
        scene.warnings().iter().filter(|w| w.contains("the later one in the file wins")).collect();
    assert_eq!(conflicts.len(), 1, "{:?}", scene.warnings());
    assert!(conflicts[0].contains("node 1") && conflicts[0].contains("translation"), "{}", conflicts[0]);
}

#[test]
fn one_animation_by_name_or_index() {
    let g = two_animations();
    let pick = |a: AnimationSelect| g.load(&LoadOptions { time: Some(0.5), animation: Some(a), ..defaults() });
    let first = pick(AnimationSelect::Name("fly".into())).unwrap();
    assert_close!(first.active_camera().position(), Vec3::new(5.0, 0.0, 5.0));
    assert!(!first.warnings().iter().any(|w| w.contains("wins")), "{:?}", first.warnings());
    let second = pick(AnimationSelect::Index(1)).unwrap();
    assert_close!(second.active_camera().position(), Vec3::new(0.0, 7.0, 0.0));
    let e = pick(AnimationSelect::Name("walk".into())).unwrap_err().to_string();
    assert!(e.contains("'walk'") && e.contains("'fly', 'lift'"), "{e}");
    let e = pick(AnimationSelect::Index(2)).unwrap_err().to_string();
    assert!(e.contains("animation 2 does not exist"), "{e}");
}

#[test]
fn broken_samplers_are_errors_that_name_them() {
    let mut g = moving_camera("LINEAR");
    let s = g.sampler(&[1.0, 0.0], &[0.0; 6], "VEC3", "LINEAR");
    g.animation("back", vec![(1, "translation", s)]);
    let e = g.load(&at(0.5)).unwrap_err().to_string();
    assert!(e.contains("animation 1 'back' sampler 0") && e.contains("decrease"), "{e}");
}

/// [`moving_camera`] with a textured material on its triangle.
fn moving_textured_camera() -> Gltf {
    let mut g = moving_camera("LINEAR");
    let img = g.image_png(&common::png_rgb(2, 2, |x, y| [x as u8 * 100, y as u8 * 100, 9]));
    let tex = g.texture(img, None);
    let material = g.push("materials", json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": tex } } }));
    let uv = g.vec2s(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    g.json["meshes"][0]["primitives"][0]["material"] = json!(material);
    g.json["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(uv);
    g
}

#[test]
fn a_scene_file_decodes_its_textures_once_for_every_frame() {
    let dir = tempfile::tempdir().unwrap();
    let g = moving_textured_camera();
    for (name, bytes) in [("moving.glb", g.to_glb()), ("moving.gltf", g.to_gltf())] {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let file = strahl_scene::SceneFile::read(&path).unwrap();
        let frames: Vec<_> = [0.0, 0.5, 1.0].iter().map(|&t| file.load(&at(t)).unwrap()).collect();
        for (frame, &t) in frames.iter().zip(&[0.0, 0.5, 1.0]) {
            // Each frame is what a load of its own gives.
            let alone = strahl_scene::load(&path, &at(t)).unwrap();
            assert_eq!(frame.active_camera().position(), alone.active_camera().position(), "{name} at {t}");
            assert_eq!(frame.positions(), alone.positions());
            assert_eq!(frame.triangles().base_uvs, alone.triangles().base_uvs);
            assert_eq!(frame.materials(), alone.materials());
            assert_eq!(frame.textures(), alone.textures());
            assert_eq!(frame.warnings(), alone.warnings());
            // One decoded image, shared by every frame.
            assert_eq!(frame.textures().len(), 1);
            assert!(std::sync::Arc::ptr_eq(&frame.textures()[0], &frames[0].textures()[0]), "{name} at {t}");
        }
        assert_close!(frames[1].active_camera().position(), Vec3::new(5.0, 0.0, 5.0));
    }
}
