//! Skins (contract: Input): linear blend skinning by the joints' world
//! transforms and inverseBindMatrices; the skinned mesh's own node
//! transform is not applied; joints animated at the time rendered.
mod common;

use common::{Gltf, UBYTE, at, defaults};
use glam::{Mat4, Quat, Vec3};
use serde_json::{Value, json};

const RINGS: [f32; 5] = [0.0, 0.5, 1.0, 1.5, 2.0];
const SEGMENTS: usize = 8;
const RADIUS: f32 = 0.25;

/// A cylinder along +Y from 0 to 2: vertices below y = 1 follow joint 0,
/// above it joint 1, the ring at y = 1 half each. Joint 0 sits at the
/// origin, joint 1 at (0, 1, 0) (its child), bent by `bend` about +Z.
/// The mesh's node is `mesh_node`.
fn cylinder(bend: Quat, mesh_node: Value) -> (Gltf, Vec<Vec3>, Vec<Vec3>, Vec<u16>) {
    let mut g = Gltf::new();
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut joints = Vec::new();
    let mut weights = Vec::new();
    for &y in &RINGS {
        for s in 0..SEGMENTS {
            let a = s as f32 / SEGMENTS as f32 * std::f32::consts::TAU;
            positions.push(Vec3::new(RADIUS * a.cos(), y, RADIUS * a.sin()));
            normals.push(Vec3::new(a.cos(), 0.0, a.sin()));
            joints.extend([0u8, 1, 0, 0]);
            let w1 = if y < 1.0 {
                0.0
            } else if y == 1.0 {
                0.5
            } else {
                1.0
            };
            weights.extend([1.0 - w1, w1, 0.0, 0.0]);
        }
    }
    let mut indices = Vec::new();
    for r in 0..RINGS.len() - 1 {
        for s in 0..SEGMENTS {
            let (a, b) = ((r * SEGMENTS + s) as u16, (r * SEGMENTS + (s + 1) % SEGMENTS) as u16);
            let (c, d) = (a + SEGMENTS as u16, b + SEGMENTS as u16);
            indices.extend([a, c, b, b, c, d]);
        }
    }
    let pos: Vec<[f32; 3]> = positions.iter().map(|p| p.to_array()).collect();
    let nrm: Vec<[f32; 3]> = normals.iter().map(|p| p.to_array()).collect();
    let pos = g.vec3s(&pos);
    let nrm = g.vec3s(&nrm);
    let j = g.raw(&joints, UBYTE, positions.len(), "VEC4", false);
    let w = g.floats(&weights, "VEC4");
    let idx = g.indices_u16(&indices);
    g.mesh(json!({ "attributes": { "POSITION": pos, "NORMAL": nrm, "JOINTS_0": j, "WEIGHTS_0": w }, "indices": idx }));
    let ibm: Vec<f32> = [Mat4::IDENTITY, Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0))]
        .iter()
        .flat_map(|m| m.to_cols_array())
        .collect();
    let ibm = g.floats(&ibm, "MAT4");
    let mut node = mesh_node;
    node["mesh"] = json!(0);
    node["skin"] = json!(0);
    g.node(node); // 0: the skinned mesh
    g.node(json!({ "name": "lower", "children": [2] })); // 1: joint 0
    g.node(json!({ "name": "upper", "translation": [0, 1, 0], "rotation": bend.to_array() })); // 2: joint 1
    g.push("skins", json!({ "joints": [1, 2], "inverseBindMatrices": ibm }));
    g.scene(&[0, 1]);
    (g, positions, normals, indices)
}

/// Bent by 90° about +Z at y = 1: (x, y, z) above the joint goes to
/// (1 − y, 1 + x, z); the ring at y = 1 to the mean of both.
fn bent(p: Vec3) -> Vec3 {
    let up = Vec3::new(1.0 - p.y, 1.0 + p.x, p.z);
    if p.y < 1.0 {
        p
    } else if p.y == 1.0 {
        (p + up) * 0.5
    } else {
        up
    }
}

fn check_bent(scene: &strahl_scene::Scene, positions: &[Vec3], normals: &[Vec3], indices: &[u16]) {
    assert_eq!(scene.positions().len(), indices.len() / 3);
    for (t, tri) in indices.chunks(3).enumerate() {
        for (c, &v) in tri.iter().enumerate() {
            let v = v as usize;
            let want = bent(positions[v]);
            let got = scene.positions()[t][c];
            assert!((got - want).length() < 1e-5, "vertex {v} at {}: {got} is not {want}", positions[v]);
            if positions[v].y > 1.0 {
                // Normals of the upper part turn by the same 90°.
                let n = normals[v];
                let want = Vec3::new(-n.y, n.x, n.z);
                assert!(
                    (scene.triangles().normals[t][c] - want).length() < 1e-5,
                    "normal {}",
                    scene.triangles().normals[t][c]
                );
            }
        }
    }
}

fn quarter() -> Quat {
    Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)
}

#[test]
fn a_two_joint_cylinder_bends_by_90_degrees() {
    let (g, positions, normals, indices) = cylinder(quarter(), json!({}));
    let scene = g.load_default();
    check_bent(&scene, &positions, &normals, &indices);
    assert!(!scene.warnings().iter().any(|w| w.contains("skin")), "{:?}", scene.warnings());
}

#[test]
fn the_skinned_meshs_own_node_transform_is_not_applied() {
    let node =
        json!({ "translation": [100, -3, 7], "rotation": Quat::from_rotation_x(1.0).to_array(), "scale": [3, 3, 3] });
    let (g, positions, normals, indices) = cylinder(quarter(), node);
    check_bent(&g.load_default(), &positions, &normals, &indices);
}

#[test]
fn joints_follow_their_animation() {
    let (mut g, positions, normals, indices) = cylinder(Quat::IDENTITY, json!({}));
    let q = quarter();
    let s = g.sampler(&[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, q.x, q.y, q.z, q.w], "VEC4", "LINEAR");
    g.animation("bend", vec![(2, "rotation", s)]);
    check_bent(&g.load(&at(1.0)).unwrap(), &positions, &normals, &indices);
    // At t = 0 (and without a time) the joint is straight: the bind pose.
    for scene in [g.load(&at(0.0)).unwrap(), g.load(&defaults()).unwrap()] {
        for (t, tri) in indices.chunks(3).enumerate() {
            for (c, &v) in tri.iter().enumerate() {
                assert!((scene.positions()[t][c] - positions[v as usize]).length() < 1e-6);
            }
        }
    }
}

#[test]
fn a_joint_index_past_the_skin_is_an_error() {
    let (mut g, ..) = cylinder(quarter(), json!({}));
    g.json["skins"][0]["joints"] = json!([1]);
    g.json["skins"][0].as_object_mut().unwrap().remove("inverseBindMatrices");
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("joint 1") && e.contains("1 joints"), "{e}");
}
