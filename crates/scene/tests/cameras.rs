//! Cameras: depth-first order, selection by name and index, the automatic
//! camera, projections and their refusals.
mod common;

use common::{Gltf, defaults, triangle};
use glam::Vec3;
use serde_json::{Value, json};
use strahl_scene::{CameraSelect, LoadOptions, Projection};

fn perspective(name: &str, yfov: f32) -> Value {
    json!({ "name": name, "type": "perspective", "perspective": { "yfov": yfov, "znear": 0.1, "aspectRatio": 1.5 } })
}

/// Roots [a, d]; a has children [b (camera "first"), c]; c holds camera
/// "second"; d holds camera "third". Depth first: first, second, third.
fn three_cameras() -> Gltf {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    g.push("cameras", perspective("third", 0.3));
    g.push("cameras", perspective("first", 0.1));
    g.push(
        "cameras",
        json!({ "name": "second", "type": "orthographic", "orthographic": { "xmag": 2.0, "ymag": 1.0, "znear": 0.1, "zfar": 10.0 } }),
    );
    g.node(json!({ "name": "a", "children": [1, 2], "translation": [0, 0, 5], "mesh": mesh }));
    g.node(json!({ "name": "b", "camera": 1 }));
    g.node(json!({ "name": "c", "camera": 2, "translation": [1, 0, 0] }));
    g.node(json!({ "name": "d-node", "camera": 0 }));
    g.scene(&[0, 3]);
    g
}

#[test]
fn cameras_in_depth_first_order_and_the_first_is_active() {
    let scene = three_cameras().load_default();
    let names: Vec<&str> = scene.cameras().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["first", "second", "third"]);
    assert_eq!(scene.camera_index(), 0);
    assert!(scene.cameras().iter().all(|c| !c.automatic));
    // World transforms include the parent's.
    assert_eq!(scene.cameras()[0].position(), Vec3::new(0.0, 0.0, 5.0));
    assert_eq!(scene.cameras()[1].position(), Vec3::new(1.0, 0.0, 5.0));
    assert_eq!(scene.cameras()[0].projection, Projection::Perspective { yfov: 0.1, aspect_ratio: Some(1.5) });
    assert_eq!(scene.cameras()[1].projection, Projection::Orthographic { xmag: 2.0, ymag: 1.0 });
}

#[test]
fn cameras_by_index_camera_name_and_node_name() {
    let g = three_cameras();
    let pick = |sel: CameraSelect| g.load(&LoadOptions { camera: Some(sel), ..defaults() });
    let s = pick(CameraSelect::Index(2)).unwrap();
    assert_eq!(s.active_camera().name, "third");
    let s = pick(CameraSelect::Name("second".into())).unwrap();
    assert_eq!(s.camera_index(), 1);
    let s = pick(CameraSelect::Name("d-node".into())).unwrap();
    assert_eq!(s.active_camera().name, "third");
    let e = pick(CameraSelect::Index(3)).unwrap_err().to_string();
    assert!(e.starts_with("test.gltf: ") && e.contains("camera 3") && e.contains("3 camera(s)"), "{e}");
    let e = pick(CameraSelect::Name("nope".into())).unwrap_err().to_string();
    assert!(e.contains("'nope'") && e.contains("'first'"), "{e}");
}

#[test]
fn no_camera_gets_an_automatic_one_framing_the_bounds() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[-1.0, -1.0, -1.0], [1.0, -1.0, 1.0], [1.0, 1.0, 1.0]]);
    let m = g.mesh(json!({ "attributes": { "POSITION": pos } }));
    let n = g.node(json!({ "mesh": m, "translation": [10, 0, 0] }));
    g.scene(&[n]);
    let scene = g.load_default();
    assert_eq!(scene.cameras().len(), 1);
    let c = scene.active_camera();
    assert!(c.automatic);
    let Projection::Perspective { yfov, aspect_ratio: None } = c.projection else { panic!("{:?}", c.projection) };
    assert!((yfov - 40f32.to_radians()).abs() < 1e-6);
    // Bounds (9,−1,−1)..(11,1,1): center (10,0,0), radius √3, on +Z.
    let d = 3f32.sqrt() / 20f32.to_radians().sin();
    assert_close!(c.position(), Vec3::new(10.0, 0.0, d));
    // Looking down −Z, unrotated.
    assert_close!(c.world_from_camera.transform_vector3(Vec3::NEG_Z), Vec3::NEG_Z);
    assert!(scene.warnings().iter().any(|w| w.contains("automatic camera")), "{:?}", scene.warnings());
    // Index 0 is the automatic camera; a name is an error.
    assert!(g.load(&LoadOptions { camera: Some(CameraSelect::Index(0)), ..defaults() }).is_ok());
    assert!(g.load(&LoadOptions { camera: Some(CameraSelect::Index(1)), ..defaults() }).is_err());
    assert!(g.load(&LoadOptions { camera: Some(CameraSelect::Name("x".into())), ..defaults() }).is_err());
}

#[test]
fn bad_projections_are_errors() {
    for (camera, what) in [
        (perspective("c", 0.0), "yfov"),
        (perspective("c", -1.0), "yfov"),
        (perspective("c", std::f32::consts::PI), "yfov"),
        (
            json!({ "name": "c", "type": "perspective", "perspective": { "yfov": 0.5, "znear": 0.1, "aspectRatio": 0.0 } }),
            "aspectRatio",
        ),
        (
            json!({ "name": "c", "type": "orthographic", "orthographic": { "xmag": 0.0, "ymag": 1.0, "znear": 0.1, "zfar": 2.0 } }),
            "xmag",
        ),
        (json!({ "name": "c", "type": "orthographic", "perspective": { "yfov": 0.5, "znear": 0.1 } }), "orthographic"),
    ] {
        let mut g = Gltf::new();
        g.push("cameras", camera);
        let n = g.node(json!({ "camera": 0 }));
        g.scene(&[n]);
        let e = g.load(&defaults()).unwrap_err().to_string();
        assert!(e.starts_with("test.gltf: ") && e.contains("camera 0 'c'") && e.contains(what), "{e}");
    }
}
