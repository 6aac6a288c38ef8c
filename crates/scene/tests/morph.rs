//! Morph targets (contract: Input): POSITION and NORMAL deltas with the
//! node's weights, else the mesh's, else 0; sparse targets; weights
//! animated at the time rendered.
mod common;

use common::{FLOAT, Gltf, UINT, at, defaults};
use glam::Vec3;
use serde_json::{Value, json};

const CORNERS: [[f32; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];
const FACES: [u16; 36] =
    [0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 3, 6, 2, 3, 7, 6, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5];

/// A cube of side 2 whose one morph target doubles it (delta = the corner
/// itself); `mesh_weights` on the mesh, `node` the node JSON to draw it.
fn cube(mesh_weights: Option<Value>, node: Value) -> Gltf {
    let mut g = Gltf::new();
    let pos = g.vec3s(&CORNERS);
    let delta = g.vec3s(&CORNERS);
    let idx = g.indices_u16(&FACES);
    let mut mesh = json!({ "primitives": [{ "attributes": { "POSITION": pos }, "indices": idx, "targets": [{ "POSITION": delta }] }] });
    if let Some(w) = mesh_weights {
        mesh["weights"] = w;
    }
    g.push("meshes", mesh);
    let mut node = node;
    node["mesh"] = json!(0);
    g.node(node);
    g.scene(&[0]);
    g
}

/// The largest |coordinate| of any corner: the cube's half side.
fn half_side(scene: &strahl_scene::Scene) -> f32 {
    scene.positions().iter().flatten().map(|p| p.abs().max_element()).fold(0.0, f32::max)
}

#[test]
fn weight_from_the_node_over_the_mesh() {
    let scene = cube(Some(json!([1.0])), json!({ "weights": [0.5] })).load_default();
    assert!((half_side(&scene) - 1.5).abs() < 1e-6, "{}", half_side(&scene));
    assert!(scene.positions().iter().flatten().all(|p| (p.abs() - Vec3::splat(1.5)).max_element().abs() < 1e-6));
    assert!(!scene.warnings().iter().any(|w| w.contains("morph")), "{:?}", scene.warnings());
}

#[test]
fn weight_from_the_mesh() {
    let scene = cube(Some(json!([0.5])), json!({})).load_default();
    assert!((half_side(&scene) - 1.5).abs() < 1e-6);
}

#[test]
fn no_weights_is_the_base_shape() {
    let scene = cube(None, json!({})).load_default();
    assert_eq!(half_side(&scene), 1.0);
    assert!(!scene.warnings().iter().any(|w| w.contains("morph")), "{:?}", scene.warnings());
    // One weight too many is used as far as there are targets, with a warning.
    let extra = cube(None, json!({ "weights": [0.5, 1.0] })).load_default();
    assert!((half_side(&extra) - 1.5).abs() < 1e-6);
    assert!(extra.warnings().iter().any(|w| w.contains("2 morph weight(s) for 1 target(s)")), "{:?}", extra.warnings());
}

#[test]
fn a_node_transform_applies_after_the_morph() {
    let scene = cube(None, json!({ "weights": [0.5], "translation": [10, 0, 0] })).load_default();
    let max_x = scene.positions().iter().flatten().map(|p| p.x).fold(f32::MIN, f32::max);
    assert!((max_x - 11.5).abs() < 1e-5, "{max_x}");
}

#[test]
fn animated_weights_at_the_time_rendered() {
    let mut g = cube(Some(json!([0.0])), json!({}));
    let s = g.sampler(&[0.0, 1.0], &[0.0, 1.0], "SCALAR", "LINEAR");
    g.animation("breathe", vec![(0, "weights", s)]);
    assert!((half_side(&g.load(&at(0.25)).unwrap()) - 1.25).abs() < 1e-6);
    assert!((half_side(&g.load(&at(5.0)).unwrap()) - 2.0).abs() < 1e-6);
    assert_eq!(half_side(&g.load(&defaults()).unwrap()), 1.0);
}

#[test]
fn sparse_targets_and_normal_deltas() {
    // A triangle in z = 0 with normals +Z; the target moves vertex 2 only
    // (sparse, no bufferView: the rest are zeros) and tilts every normal
    // toward +X.
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let nrm = g.vec3s(&[[0.0, 0.0, 1.0]; 3]);
    let index_view = g.view(&2u32.to_le_bytes(), None);
    let value_bytes: Vec<u8> = [0.0f32, 0.0, 4.0].iter().flat_map(|f| f.to_le_bytes()).collect();
    let value_view = g.view(&value_bytes, None);
    let sparse = g.push(
        "accessors",
        json!({ "componentType": FLOAT, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 4],
                "sparse": { "count": 1, "indices": { "bufferView": index_view, "componentType": UINT },
                            "values": { "bufferView": value_view } } }),
    );
    let dn = g.vec3s(&[[1.0, 0.0, 0.0]; 3]);
    g.push(
        "meshes",
        json!({ "primitives": [{ "attributes": { "POSITION": pos, "NORMAL": nrm }, "targets": [{ "POSITION": sparse, "NORMAL": dn }] }] }),
    );
    g.node(json!({ "mesh": 0, "weights": [0.5] }));
    g.scene(&[0]);
    let scene = g.load_default();
    assert_eq!(scene.positions()[0], [Vec3::ZERO, Vec3::X, Vec3::new(0.0, 1.0, 2.0)]);
    // (0, 0, 1) + 0.5 · (1, 0, 0), normalized.
    let n = Vec3::new(0.5, 0.0, 1.0).normalize();
    assert!(
        scene.triangles().normals[0].iter().all(|m| (*m - n).length() < 1e-6),
        "{:?}",
        scene.triangles().normals[0]
    );
}

#[test]
fn one_mesh_drawn_with_different_weights_per_node() {
    let mut g = cube(None, json!({ "weights": [1.0] }));
    g.node(json!({ "mesh": 0, "translation": [10, 0, 0] }));
    g.set("scenes", json!([{ "nodes": [0, 1] }]));
    let scene = g.load_default();
    let (big, small): (Vec<Vec3>, Vec<Vec3>) = scene.positions().iter().flatten().partition(|p| p.x < 5.0);
    assert!(big.iter().all(|p| p.abs().max_element() == 2.0));
    assert!(small.iter().all(|p| (p.x - 10.0).abs() == 1.0));
}
