//! What the shade tests share: one render of a scene through the crate's
//! single entry point.
#![allow(dead_code)]
use std::sync::atomic::AtomicBool;

use glam::{Affine3A, Vec2, Vec3};
use strahl_scene::{Camera, LightKind, Lightsource, Material, Projection, Scene, SceneParts};
use strahl_shade::{Film, Pass, Prepared, RayCounts, RenderOptions, RenderRequest, RenderSettings, RowPath, render};

/// `scene` rendered with exactly `settings` (and `passes`) on the row
/// renderer `path` would pick by itself.
pub fn render_film(scene: &Scene, settings: &RenderSettings) -> Film {
    render_with(scene, settings, &[], None).0
}

/// [`render_film`] with passes and, optionally, a row renderer forced.
pub fn render_with(
    scene: &Scene,
    settings: &RenderSettings,
    passes: &[Pass],
    path: Option<RowPath>,
) -> (Film, RayCounts) {
    let prepared = match path {
        Some(path) => Prepared::with_row_path(scene.clone(), path),
        None => Prepared::new(scene.clone()),
    };
    let options = RenderOptions { passes: passes.to_vec(), ..RenderOptions::from_settings(settings) };
    let request = RenderRequest::new(prepared.scene(), &options).expect("a valid request");
    let done = render(&prepared, &request, &|_, _| {}, &AtomicBool::new(false)).expect("not cancelled");
    (done.film, done.rays)
}

/// A camera at `eye` looking down −Z.
pub fn camera_at(eye: Vec3) -> Camera {
    Camera {
        name: "cam".into(),
        world_from_camera: Affine3A::from_translation(eye),
        projection: Projection::Perspective { yfov: 0.5, aspect_ratio: None },
        automatic: false,
    }
}

/// A camera transform at `eye` whose −Z looks at `target`, +Y up.
pub fn look_from(eye: Vec3, target: Vec3) -> Affine3A {
    let z = (eye - target).normalize();
    let x = Vec3::Y.cross(z).normalize();
    let y = z.cross(x);
    Affine3A::from_cols(x.into(), y.into(), z.into(), eye.into())
}

/// A 2 × 2 quad in the plane z = `z`, facing +Z (or −Z when `flipped`),
/// with uvs (0,0) top-left to (1,1) bottom-right.
pub fn quad(scene: &mut SceneParts, z: f32, half: f32, flipped: bool, material: u32) {
    let p = |x: f32, y: f32| Vec3::new(x * half, y * half, z);
    let uv = |x: f32, y: f32| Vec2::new((x + 1.0) / 2.0, (1.0 - y) / 2.0);
    let corners = [[(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0)], [(-1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]];
    let normal = if flipped { Vec3::NEG_Z } else { Vec3::Z };
    for mut tri in corners {
        if flipped {
            tri.swap(1, 2);
        }
        scene.triangles.positions.push(tri.map(|(x, y)| p(x, y)));
        scene.triangles.normals.push([normal; 3]);
        scene.triangles.base_uvs.push(tri.map(|(x, y)| uv(x, y)));
        scene.triangles.material_ids.push(material);
    }
}

pub fn point_light(position: Vec3, diffuse: f32, specular: f32, ambient: f32) -> Lightsource {
    Lightsource {
        name: "l".into(),
        kind: LightKind::Point { position },
        ambient: Vec3::splat(ambient),
        diffuse: Vec3::splat(diffuse),
        specular: Vec3::splat(specular),
        const_att: 0.0,
        lin_att: 0.0,
        quad_att: 1.0,
        range: None,
    }
}

/// The parts of a scene to fill by hand; [`center_pixel`] checks them.
pub fn scene(materials: Vec<Material>, lights: Vec<Lightsource>) -> SceneParts {
    // No TEXCOORD_0 here: the uv pass reads 0.
    SceneParts {
        materials,
        lights,
        cameras: vec![camera_at(Vec3::new(0.0, 0.0, 5.0))],
        keeps_texcoord0: true,
        ..SceneParts::default()
    }
}

pub fn close(got: f32, want: f32) {
    assert!((got - want).abs() <= 1e-6 * (1.0 + want.abs()), "got {got}, want {want}");
}

pub fn matte(ambient: f32, diffuse: f32) -> Material {
    Material::phong_values("m", Vec3::splat(ambient), Vec3::splat(diffuse), Vec3::ZERO, 1.0)
}
