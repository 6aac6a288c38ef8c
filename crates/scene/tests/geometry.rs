//! Input rules: hierarchy transforms, normals, winding, primitive modes,
//! accessor encodings, instancing, containers and malformed geometry.
mod common;

use common::{FLOAT, Gltf, UBYTE, USHORT, defaults, triangle};
use glam::{Vec2, Vec3};
use serde_json::json;

fn v(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(x, y, z)
}

#[test]
fn trs_hierarchy_is_parent_times_local() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    let s = std::f32::consts::FRAC_1_SQRT_2;
    // Child: rotate 90° about +Z. Parent: scale 2, then translate (10, 0, 0).
    let child = g.node(json!({ "mesh": mesh, "rotation": [0.0, 0.0, s, s] }));
    let parent = g.node(json!({ "children": [child], "translation": [10.0, 0.0, 0.0], "scale": [2.0, 2.0, 2.0] }));
    g.scene(&[parent]);
    let scene = g.load_default();
    assert_eq!(scene.triangle_count(), 1);
    let [a, b, c] = scene.positions()[0];
    assert_close!(a, v(10.0, 0.0, 0.0));
    assert_close!(b, v(10.0, 2.0, 0.0));
    assert_close!(c, v(8.0, 0.0, 0.0));
    assert_eq!(scene.stats().nodes, 2);
    assert_eq!(scene.stats().meshes, 1);
}

#[test]
fn matrix_nodes_are_column_major() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    // Scale 2 and translate (1, 2, 3), column-major.
    let m = [2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 1.0, 2.0, 3.0, 1.0];
    let child = g.node(json!({ "mesh": mesh }));
    let parent = g.node(json!({ "children": [child], "matrix": m }));
    g.scene(&[parent]);
    let scene = g.load_default();
    let [a, b, c] = scene.positions()[0];
    assert_close!(a, v(1.0, 2.0, 3.0));
    assert_close!(b, v(3.0, 2.0, 3.0));
    assert_close!(c, v(1.0, 4.0, 3.0));
}

#[test]
fn negative_determinant_flips_winding_consistently() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let nrm = g.vec3s(&[[0.0, 0.0, 1.0]; 3]);
    let col = g.vec3s(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    let mesh = g.mesh(json!({ "attributes": { "POSITION": pos, "NORMAL": nrm, "COLOR_0": col } }));
    let flat = g.mesh(json!({ "attributes": { "POSITION": pos } }));
    let a = g.node(json!({ "mesh": mesh, "scale": [-1.0, 1.0, 1.0] }));
    let b = g.node(json!({ "mesh": flat, "scale": [-1.0, 1.0, 1.0] }));
    g.scene(&[a, b]);
    let scene = g.load_default();
    // Mirrored corners (0,0,0), (−1,0,0), (0,1,0), written as 0, 2, 1.
    assert_eq!(scene.positions()[0], [v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), v(-1.0, 0.0, 0.0)]);
    let [p0, p1, p2] = scene.positions()[0];
    let geometric = (p1 - p0).cross(p2 - p0).normalize();
    assert_close!(geometric, v(0.0, 0.0, 1.0));
    // The vertex normal (inverse-transpose of diag(−1, 1, 1)) agrees with
    // the flipped winding.
    for n in scene.triangles().normals[0] {
        assert_close!(n, v(0.0, 0.0, 1.0));
    }
    // Colors follow their corners.
    assert_eq!(scene.triangles().colors[0], [v(1.0, 0.0, 0.0), v(0.0, 0.0, 1.0), v(0.0, 1.0, 0.0)]);
    // A flat triangle carries its geometric normal, also flipped correctly.
    assert_eq!(scene.triangles().normals[1], [v(0.0, 0.0, 1.0); 3]);
    // The primitive without COLOR_0 is white once the scene has colors.
    assert_eq!(scene.triangles().colors[1], [Vec3::ONE; 3]);
}

#[test]
fn non_uniform_scale_transforms_normals_by_inverse_transpose() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, -1.0, 0.0]]);
    let n = std::f32::consts::FRAC_1_SQRT_2;
    let nrm = g.vec3s(&[[n, n, 0.0]; 3]);
    let mesh = g.mesh(json!({ "attributes": { "POSITION": pos, "NORMAL": nrm } }));
    let node = g.node(json!({ "mesh": mesh, "scale": [2.0, 1.0, 1.0] }));
    g.scene(&[node]);
    let scene = g.load_default();
    let want = v(1.0, 2.0, 0.0).normalize(); // not (2, 1, 0): that is M·n.
    for n in scene.triangles().normals[0] {
        assert_close!(n, want);
        assert!((n.length() - 1.0).abs() < 1e-6);
    }
    let [p0, p1, p2] = scene.positions()[0];
    assert_close!((p1 - p0).cross(p2 - p0).normalize(), want);
}

#[test]
fn strips_and_fans_follow_gltf_winding() {
    let mut g = Gltf::new();
    // A quad in the xy plane as a strip: 0 (0,0), 1 (1,0), 2 (0,1), 3 (1,1).
    let quad = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]);
    let strip = g.mesh(json!({ "attributes": { "POSITION": quad }, "mode": 5 }));
    // The same quad as an indexed fan around vertex 0: 0, 1, 3, 2.
    let idx = g.indices_u16(&[0, 1, 3, 2]);
    let fan = g.mesh(json!({ "attributes": { "POSITION": quad }, "indices": idx, "mode": 6 }));
    let a = g.node(json!({ "mesh": strip }));
    let b = g.node(json!({ "mesh": fan }));
    g.scene(&[a, b]);
    let scene = g.load_default();
    assert_eq!(scene.triangle_count(), 4);
    let p = |i: usize| [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0), v(1.0, 1.0, 0.0)][i];
    // Strip: (0,1,2), then (v1, v3, v2) by glTF's rule.
    assert_eq!(scene.positions()[0], [p(0), p(1), p(2)]);
    assert_eq!(scene.positions()[1], [p(1), p(3), p(2)]);
    // Fan: (v1, v2, v0) per triangle, over the index list.
    assert_eq!(scene.positions()[2], [p(1), p(3), p(0)]);
    assert_eq!(scene.positions()[3], [p(3), p(2), p(0)]);
    for t in 0..4 {
        assert_eq!(scene.triangles().normals[t], [v(0.0, 0.0, 1.0); 3], "triangle {t} faces +Z");
    }
}

#[test]
fn indexed_u16_u32_and_non_indexed_agree() {
    let corners = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
    let mut g = Gltf::new();
    let quad = g.vec3s(&corners);
    let i16 = g.indices_u16(&[0, 1, 2, 2, 1, 3]);
    let i32 = g.indices_u32(&[0, 1, 2, 2, 1, 3]);
    let unrolled = g.vec3s(&[corners[0], corners[1], corners[2], corners[2], corners[1], corners[3]]);
    let m16 = g.mesh(json!({ "attributes": { "POSITION": quad }, "indices": i16 }));
    let m32 = g.mesh(json!({ "attributes": { "POSITION": quad }, "indices": i32 }));
    let flat = g.mesh(json!({ "attributes": { "POSITION": unrolled } }));
    let nodes = [m16, m32, flat].map(|m| g.node(json!({ "mesh": m })));
    g.scene(&nodes);
    let scene = g.load_default();
    assert_eq!(scene.triangle_count(), 6);
    assert_eq!(scene.positions()[0..2], scene.positions()[2..4]);
    assert_eq!(scene.positions()[0..2], scene.positions()[4..6]);
}

#[test]
fn sparse_accessors_substitute_values() {
    let mut g = Gltf::new();
    let base = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let idx_bytes: Vec<u8> = [1u16].iter().flat_map(|i| i.to_le_bytes()).collect();
    let val_bytes: Vec<u8> = [5.0f32, 0.0, 0.0].iter().flat_map(|f| f.to_le_bytes()).collect();
    let iv = g.view(&idx_bytes, None);
    let vv = g.view(&val_bytes, None);
    let mut sparse = g.json["accessors"][base].clone();
    sparse["sparse"] =
        json!({ "count": 1, "indices": { "bufferView": iv, "componentType": USHORT }, "values": { "bufferView": vv } });
    sparse["max"] = json!([5, 1, 0]);
    let a = g.push("accessors", sparse);
    // Sparse without a bufferView: zeros except the substituted element.
    let zeros = g.push(
        "accessors",
        json!({ "componentType": FLOAT, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [5,0,0],
                "sparse": { "count": 1, "indices": { "bufferView": iv, "componentType": USHORT }, "values": { "bufferView": vv } } }),
    );
    let m1 = g.mesh(json!({ "attributes": { "POSITION": a } }));
    let m2 = g.mesh(json!({ "attributes": { "POSITION": zeros } }));
    let n1 = g.node(json!({ "mesh": m1 }));
    let n2 = g.node(json!({ "mesh": m2 }));
    g.scene(&[n1, n2]);
    let scene = g.load_default();
    assert_eq!(scene.positions()[0], [v(0.0, 0.0, 0.0), v(5.0, 0.0, 0.0), v(0.0, 1.0, 0.0)]);
    assert_eq!(scene.positions()[1], [Vec3::ZERO, v(5.0, 0.0, 0.0), Vec3::ZERO]);
}

#[test]
fn sparse_index_out_of_range_is_an_error() {
    let mut g = Gltf::new();
    let base = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let iv = g.view(&7u16.to_le_bytes(), None);
    let vv = g.view(&[0u8; 12], None);
    g.json["accessors"][base]["sparse"] =
        json!({ "count": 1, "indices": { "bufferView": iv, "componentType": USHORT }, "values": { "bufferView": vv } });
    let m = g.mesh(json!({ "attributes": { "POSITION": base } }));
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.starts_with("test.gltf:") && e.contains("sparse index 7"), "{e}");
}

/// A triangle whose material has a base color texture reading `set`.
fn textured(g: &mut Gltf, uv_attr: &str, uv_accessor: usize, set: u32) -> usize {
    let png = common::png_rgb(1, 1, |_, _| [255, 255, 255]);
    let img = g.image_png(&png);
    let tex = g.texture(img, None);
    let mat = g.push(
        "materials",
        json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": tex, "texCoord": set } } }),
    );
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    g.mesh(json!({ "attributes": { "POSITION": pos, uv_attr: uv_accessor }, "material": mat }))
}

#[test]
fn normalized_u8_and_u16_uvs() {
    let mut g = Gltf::new();
    let u8s = g.raw(&[0, 0, 255, 0, 0, 51], UBYTE, 3, "VEC2", true);
    let m8 = textured(&mut g, "TEXCOORD_0", u8s, 0);
    let u16_bytes: Vec<u8> = [0u16, 65535, 65535, 65535, 32768, 0].iter().flat_map(|x| x.to_le_bytes()).collect();
    let u16s = g.raw(&u16_bytes, USHORT, 3, "VEC2", true);
    let m16 = textured(&mut g, "TEXCOORD_1", u16s, 1);
    let n8 = g.node(json!({ "mesh": m8 }));
    let n16 = g.node(json!({ "mesh": m16 }));
    g.scene(&[n8, n16]);
    let scene = g.load_default();
    assert_eq!(scene.triangles().base_uvs.len(), 2);
    assert_eq!(scene.triangles().base_uvs[0], [Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.2)]);
    let [a, b, c] = scene.triangles().base_uvs[1];
    assert_eq!((a, b), (Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0)));
    assert!((c.x - 32768.0 / 65535.0).abs() < 1e-7 && c.y == 0.0);
    assert_eq!(scene.textures().len(), 2);
}

#[test]
fn color_0_rgb_and_rgba_normalized() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    // RGBA u8 normalized: alpha dropped.
    let rgba = g.raw(&[255, 0, 0, 7, 0, 255, 0, 7, 0, 0, 51, 7], UBYTE, 3, "VEC4", true);
    let rgb = g.vec3s(&[[0.5, 0.25, 1.0]; 3]);
    let m1 = g.mesh(json!({ "attributes": { "POSITION": pos, "COLOR_0": rgba } }));
    let m2 = g.mesh(json!({ "attributes": { "POSITION": pos, "COLOR_0": rgb } }));
    let n1 = g.node(json!({ "mesh": m1 }));
    let n2 = g.node(json!({ "mesh": m2 }));
    g.scene(&[n1, n2]);
    let scene = g.load_default();
    assert_eq!(scene.triangles().colors[0], [v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.2)]);
    assert_eq!(scene.triangles().colors[1], [v(0.5, 0.25, 1.0); 3]);
    // No texture anywhere: no uv arrays.
    assert!(scene.triangles().base_uvs.is_empty() && scene.triangles().emissive_uvs.is_empty());
}

#[test]
fn scene_without_color_0_has_no_color_array() {
    let mut g = Gltf::new();
    let m = triangle(&mut g);
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    assert!(g.load_default().triangles().colors.is_empty());
}

#[test]
fn points_and_lines_are_skipped_with_one_warning_each() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let mesh = g.push(
        "meshes",
        json!({ "primitives": [
            { "attributes": { "POSITION": pos }, "mode": 0 },
            { "attributes": { "POSITION": pos }, "mode": 0 },
            { "attributes": { "POSITION": pos }, "mode": 1 },
            { "attributes": { "POSITION": pos }, "mode": 3 },
            { "attributes": { "POSITION": pos }, "mode": 4 },
        ] }),
    );
    let n = g.node(json!({ "mesh": mesh }));
    g.scene(&[n]);
    let scene = g.load_default();
    assert_eq!(scene.triangle_count(), 1);
    assert_eq!(scene.warnings().iter().filter(|w| w.contains("POINTS")).count(), 1, "{:?}", scene.warnings());
    assert_eq!(scene.warnings().iter().filter(|w| w.contains("LINES")).count(), 1, "{:?}", scene.warnings());
}

#[test]
fn index_past_vertex_count_is_an_error_naming_the_primitive() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let idx = g.indices_u16(&[0, 1, 3]);
    let m = g.push(
        "meshes",
        json!({ "name": "Broken", "primitives": [{ "attributes": { "POSITION": pos }, "indices": idx }] }),
    );
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.starts_with("test.gltf: ") && e.contains("'Broken' primitive 0") && e.contains("index 3"), "{e}");
    assert!(!e.contains('\n'));
}

#[test]
fn accessor_past_its_buffer_is_an_error() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    g.json["accessors"][pos]["count"] = json!(1000);
    let m = g.mesh(json!({ "attributes": { "POSITION": pos } }));
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("POSITION") && e.contains("accessor 0"), "{e}");
}

#[test]
fn mismatched_attribute_counts_are_an_error() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let nrm = g.vec3s(&[[0.0, 0.0, 1.0]; 2]);
    let m = g.mesh(json!({ "attributes": { "POSITION": pos, "NORMAL": nrm } }));
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("NORMAL has 2 elements"), "{e}");
}

#[test]
fn non_finite_positions_are_kept_and_warned_once() {
    let mut g = Gltf::new();
    let bad = g.vec3s(&[[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, f32::INFINITY, 0.0]]);
    let m = g.mesh(json!({ "attributes": { "POSITION": bad } }));
    let a = g.node(json!({ "mesh": m }));
    let b = g.node(json!({ "mesh": m }));
    g.scene(&[a, b]);
    let scene = g.load_default();
    assert_eq!((scene.meshes().len(), scene.instances().len()), (1, 2));
    assert!(scene.meshes()[0].positions[0][0].x.is_nan());
    let scene = scene.to_baked();
    assert_eq!(scene.triangle_count(), 2);
    assert!(scene.positions()[0][0].x.is_nan());
    assert_eq!(scene.warnings().iter().filter(|w| w.contains("NaN or infinite")).count(), 1, "{:?}", scene.warnings());
}

#[test]
fn broken_normals_fall_back_to_the_geometric_normal() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let nrm = g.vec3s(&[[f32::NAN, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 2.0]]);
    let m = g.mesh(json!({ "attributes": { "POSITION": pos, "NORMAL": nrm } }));
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    let scene = g.load_default();
    // NaN and zero → geometric; (0, 0, 2) renormalized.
    assert_eq!(scene.triangles().normals[0], [v(0.0, 0.0, 1.0); 3]);
    assert!(scene.warnings().iter().any(|w| w.starts_with("2 vertex normal(s)")), "{:?}", scene.warnings());
}

#[test]
fn degenerate_flat_triangle_has_zero_normals() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
    let m = g.mesh(json!({ "attributes": { "POSITION": pos } }));
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    assert_eq!(g.load_default().triangles().normals[0], [Vec3::ZERO; 3]);
}

#[test]
fn gpu_instancing_expands_world_times_instance() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    let t = g.vec3s(&[[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]]);
    let s = g.vec3s(&[[1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]);
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let r = g.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, h, h], "VEC4");
    let node = g.node(json!({
        "mesh": mesh, "translation": [0.0, 10.0, 0.0],
        "extensions": { "EXT_mesh_gpu_instancing": { "attributes": { "TRANSLATION": t, "ROTATION": r, "SCALE": s } } }
    }));
    g.require_extension("EXT_mesh_gpu_instancing");
    g.scene(&[node]);
    let scene = g.load_default();
    assert_eq!(scene.stats().instances, 2);
    assert_eq!((scene.triangle_count(), scene.meshes().len(), scene.instances().len()), (0, 1, 2));
    let scene = scene.to_baked();
    assert_eq!(scene.triangle_count(), 2);
    assert_eq!(scene.positions()[0], [v(0.0, 10.0, 0.0), v(1.0, 10.0, 0.0), v(0.0, 11.0, 0.0)]);
    // Instance 1: scale 2, rotate 90° about Z, translate (5, 0, 0), then the node.
    let [a, b, c] = scene.positions()[1];
    assert_close!(a, v(5.0, 10.0, 0.0));
    assert_close!(b, v(5.0, 12.0, 0.0));
    assert_close!(c, v(3.0, 10.0, 0.0));
    assert!(scene.warnings().iter().all(|w| !w.contains("EXT_mesh_gpu_instancing")), "{:?}", scene.warnings());
}

#[test]
fn gpu_instancing_with_bad_accessor_is_an_error() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    let node = g.node(
        json!({ "mesh": mesh, "extensions": { "EXT_mesh_gpu_instancing": { "attributes": { "TRANSLATION": 99 } } } }),
    );
    g.scene(&[node]);
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("EXT_mesh_gpu_instancing") && e.contains("TRANSLATION"), "{e}");
}

#[test]
fn node_cycles_are_an_error() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    g.node(json!({ "mesh": mesh, "children": [1] }));
    g.node(json!({ "children": [0] }));
    g.scene(&[0]);
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("cycle"), "{e}");
    // A node that is its own child, too.
    let mut g = Gltf::new();
    g.node(json!({ "children": [0] }));
    g.scene(&[0]);
    assert!(g.load(&defaults()).unwrap_err().to_string().contains("cycle"));
}

#[test]
fn glb_and_external_bin_load_the_same_triangles() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    let n = g.node(json!({ "mesh": mesh, "translation": [0.0, 0.0, -3.0] }));
    g.scene(&[n]);
    let embedded = g.load_default();

    let glb =
        strahl_scene::load_bytes(&g.to_glb(), std::path::Path::new("t.glb"), std::path::Path::new("."), &defaults())
            .unwrap();
    assert_eq!(glb.positions(), embedded.positions());

    let dir = tempfile::tempdir().unwrap();
    let path = g.write_external(dir.path(), "scene.gltf", "my%20mesh.bin", "my mesh.bin");
    let external = strahl_scene::load(&path, &defaults()).unwrap();
    assert_eq!(external.positions(), embedded.positions());

    // The .glb written to disk, loaded by path.
    let glb_path = dir.path().join("scene.glb");
    std::fs::write(&glb_path, g.to_glb()).unwrap();
    assert_eq!(strahl_scene::load(&glb_path, &defaults()).unwrap().positions(), embedded.positions());

    // A missing .bin: an error naming the buffer and the file.
    std::fs::remove_file(dir.path().join("my mesh.bin")).unwrap();
    let e = strahl_scene::load(&path, &defaults()).unwrap_err().to_string();
    assert!(e.starts_with(&path.display().to_string()) && e.contains("buffer 0") && e.contains("my mesh.bin"), "{e}");
}

#[test]
fn malformed_containers_are_clean_errors() {
    let mut g = Gltf::new();
    let mesh = triangle(&mut g);
    let n = g.node(json!({ "mesh": mesh }));
    g.scene(&[n]);
    let glb = g.to_glb();
    let load = |bytes: &[u8]| {
        strahl_scene::load_bytes(bytes, std::path::Path::new("bad.glb"), std::path::Path::new("."), &defaults())
    };
    for cut in [3, 12, 16, 20, 40, glb.len() - 5] {
        let e = load(&glb[..cut]).unwrap_err().to_string();
        assert!(e.starts_with("bad.glb: ") && !e.contains('\n'), "cut {cut}: {e}");
    }
    // A header that claims less than its own size.
    let mut short = glb.clone();
    short[8..12].copy_from_slice(&4u32.to_le_bytes());
    assert!(load(&short).is_err());
    for junk in [&b""[..], b"{", b"not json at all", b"{\"asset\":{\"version\":\"1.0\"}}", b"[1,2]"] {
        let e = load(junk).unwrap_err().to_string();
        assert!(e.starts_with("bad.glb: "), "{e}");
    }
    let missing = strahl_scene::load(std::path::Path::new("/nonexistent/x.gltf"), &defaults()).unwrap_err();
    assert!(matches!(missing, strahl_scene::LoadError::Io { .. }));
    assert!(missing.to_string().starts_with("/nonexistent/x.gltf: "));
}

#[test]
fn bad_accessor_index_in_position_is_an_error_not_a_panic() {
    let mut g = Gltf::new();
    let m = g.mesh(json!({ "attributes": { "POSITION": 42 } }));
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    let e = g.load(&defaults()).unwrap_err().to_string();
    assert!(e.contains("POSITION accessor 42"), "{e}");
}

#[test]
fn integer_positions_from_mesh_quantization() {
    let mut g = Gltf::new();
    // i16 positions, not normalized (KHR_mesh_quantization).
    let bytes: Vec<u8> = [0i16, 0, 0, 2, 0, 0, 0, 2, 0].iter().flat_map(|x| x.to_le_bytes()).collect();
    let pos = g.raw(&bytes, 5122, 3, "VEC3", false);
    g.json["accessors"][pos]["min"] = json!([0, 0, 0]);
    g.json["accessors"][pos]["max"] = json!([2, 2, 0]);
    let m = g.mesh(json!({ "attributes": { "POSITION": pos } }));
    let n = g.node(json!({ "mesh": m }));
    g.require_extension("KHR_mesh_quantization");
    g.scene(&[n]);
    let scene = g.load_default();
    assert_eq!(scene.positions()[0], [Vec3::ZERO, v(2.0, 0.0, 0.0), v(0.0, 2.0, 0.0)]);
}

#[test]
fn material_ids_per_primitive() {
    let mut g = Gltf::new();
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    g.push("materials", json!({ "name": "a" }));
    g.push("materials", json!({ "name": "b" }));
    let m = g.push(
        "meshes",
        json!({ "primitives": [
            { "attributes": { "POSITION": pos }, "material": 1 },
            { "attributes": { "POSITION": pos } },
            { "attributes": { "POSITION": pos }, "material": 0 },
        ] }),
    );
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    let scene = g.load_default();
    // The glTF default material is appended after the file's.
    assert_eq!(scene.triangles().material_ids, vec![1, 2, 0]);
    assert_eq!(scene.materials()[2].name, "default");
}

/// A mesh drawn twice is instanced, unless it has a MASK or BLEND material:
/// then both draws are baked, so that the α test (world level only) sees it.
#[test]
fn a_shared_mesh_with_a_mask_or_blend_material_is_baked() {
    for (mode, instanced) in [("OPAQUE", true), ("MASK", false), ("BLEND", false)] {
        let mut g = Gltf::new();
        let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let mat = g.push("materials", json!({ "alphaMode": mode }));
        let m = g.mesh(json!({ "attributes": { "POSITION": pos }, "material": mat }));
        let a = g.node(json!({ "mesh": m }));
        let b = g.node(json!({ "mesh": m, "translation": [2.0, 0.0, 0.0] }));
        g.scene(&[a, b]);
        let scene = g.load_default();
        let counts = (scene.triangle_count(), scene.meshes().len(), scene.instances().len());
        assert_eq!(counts, if instanced { (0, 1, 2) } else { (2, 0, 0) }, "{mode}");
        assert_eq!(scene.drawn_triangle_count(), 2, "{mode}");
        assert_eq!(scene.has_non_opaque(), !instanced, "{mode}");
    }
}
