//! `Scene::try_new` refuses inconsistent parts with a clear error, one
//! test per rule; a consistent hand-built scene is accepted.
use glam::{Affine3A, Mat4, Vec2, Vec3};
use strahl_scene::{
    Camera, Instance, Material, Projection, Sampler, Scene, SceneError, SceneParts, TextureRef, Triangles,
    automatic_camera,
};

fn one_triangle() -> Triangles {
    Triangles {
        positions: vec![[Vec3::ZERO, Vec3::X, Vec3::Y]],
        normals: vec![[Vec3::Z; 3]],
        material_ids: vec![0],
        ..Triangles::default()
    }
}

fn parts() -> SceneParts {
    SceneParts {
        triangles: one_triangle(),
        meshes: vec![one_triangle()],
        instances: vec![Instance::new(0, Mat4::from_translation(Vec3::X))],
        materials: vec![Material::gltf_default()],
        cameras: vec![automatic_camera(None)],
        ..SceneParts::default()
    }
}

#[test]
fn consistent_parts_are_accepted() {
    let scene = Scene::try_new(parts()).unwrap();
    assert_eq!((scene.triangle_count(), scene.instances().len(), scene.drawn_triangle_count()), (1, 1, 2));
}

#[test]
fn missing_normals_are_refused() {
    let mut p = parts();
    p.triangles.normals.clear();
    let e = Scene::try_new(p).unwrap_err();
    assert!(matches!(e, SceneError::Length { array: "normals", len: 0, triangles: 1, .. }), "{e}");
    assert_eq!(e.to_string(), "world-space triangles: normals has 0 entries for 1 triangles");
}

#[test]
fn an_optional_array_of_the_wrong_length_is_refused() {
    let mut p = parts();
    p.meshes[0].base_uvs = vec![[Vec2::ZERO; 3]; 2];
    let e = Scene::try_new(p).unwrap_err();
    assert_eq!(e.to_string(), "mesh 0: base_uvs has 2 entries for 1 triangles");
}

#[test]
fn a_material_id_out_of_range_is_refused() {
    let mut p = parts();
    p.triangles.material_ids[0] = 3;
    let e = Scene::try_new(p).unwrap_err();
    assert!(matches!(e, SceneError::MaterialId { id: 3, materials: 1, .. }), "{e}");
}

#[test]
fn a_texture_id_out_of_range_is_refused() {
    let mut p = parts();
    p.materials[0].texture =
        Some(TextureRef { texture: 2, sampler: Sampler::default(), transform: glam::Affine2::IDENTITY });
    let e = Scene::try_new(p).unwrap_err();
    assert!(matches!(e, SceneError::TextureId { id: 2, textures: 0, .. }), "{e}");
}

#[test]
fn an_instanced_mesh_with_a_blend_material_is_refused() {
    let mut p = parts();
    let mut blend = Material::gltf_default();
    blend.name = "glass".into();
    blend.alpha_mode = strahl_scene::AlphaMode::Blend;
    p.materials.push(blend);
    p.meshes[0].material_ids[0] = 1;
    let e = Scene::try_new(p.clone()).unwrap_err();
    assert!(matches!(e, SceneError::InstancedNonOpaque { mesh: 0, triangle: 0, material: 1, .. }), "{e}");
    assert!(e.to_string().contains("'glass'"), "{e}");
    // The same material on a world-space triangle is fine.
    p.meshes[0].material_ids[0] = 0;
    p.triangles.material_ids[0] = 1;
    assert!(Scene::try_new(p).is_ok());
}

#[test]
fn an_instance_of_a_missing_mesh_is_refused() {
    let mut p = parts();
    p.instances.push(Instance::new(5, Mat4::IDENTITY));
    let e = Scene::try_new(p).unwrap_err();
    assert_eq!(e.to_string(), "instance 1 draws mesh 5, but there are 1 meshes");
}

#[test]
fn a_camera_index_out_of_range_and_no_camera_are_refused() {
    let mut p = parts();
    p.camera = 1;
    assert!(matches!(Scene::try_new(p).unwrap_err(), SceneError::CameraIndex { camera: 1, cameras: 1 }));
    let mut p = parts();
    p.cameras.clear();
    assert!(matches!(Scene::try_new(p).unwrap_err(), SceneError::CameraIndex { camera: 0, cameras: 0 }));
}

#[test]
fn a_camera_that_is_not_finite_is_refused() {
    let mut p = parts();
    p.cameras = vec![Camera {
        name: "c".into(),
        world_from_camera: Affine3A::from_translation(Vec3::new(f32::NAN, 0.0, 0.0)),
        projection: Projection::Perspective { yfov: 0.5, aspect_ratio: None },
        automatic: false,
    }];
    assert!(matches!(Scene::try_new(p).unwrap_err(), SceneError::CameraNotFinite { camera: 0, .. }));
}

#[test]
fn instances_precompute_their_matrices() {
    let m = Mat4::from_scale(Vec3::new(-2.0, 1.0, 0.5));
    let i = Instance::new(0, m);
    assert!(i.is_mirrored() && i.is_invertible());
    assert!((i.world_to_object().transform_point3(Vec3::new(-2.0, 1.0, 0.5)) - Vec3::ONE).length() < 1e-6);
    // Normals by the inverse-transpose: a normal (1, 1, 1) becomes ∝ (−1/2, 1, 2).
    let n = i.normal_to_world(Vec3::ONE);
    assert!((n - Vec3::new(-0.5, 1.0, 2.0).normalize()).length() < 1e-6, "{n}");
    assert!(!Instance::new(0, Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0))).is_invertible());
}
