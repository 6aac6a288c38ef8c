//! The three row paths give the same pixels bit for bit: the row renderer
//! with bundle walks, the same with every ray on its own, and the
//! hit-by-hit layers path with its scalar shading. On the reference scenes
//! and the showcase (point, spot and directional lights, textures, smooth
//! and flat normals), an unlit material and instances (mirrored and
//! non-uniformly scaled), at 1 and several samples, on 1 and 3 threads.
use std::path::Path;

use glam::{Mat4, Vec3};
use strahl_scene::{Instance, LightKind, LoadOptions, MaterialModel, Scene};
use strahl_shade::{Film, RenderSettings, RowPath, TextureDecode};

mod common;

fn load(rel: &str) -> Scene {
    load_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel))
}

fn load_path(path: &Path) -> Scene {
    strahl_scene::load(path, &LoadOptions { headlight: true, texcoord0: true, ..Default::default() })
        .expect("scene loads")
}

fn settings(spp: u32) -> RenderSettings {
    RenderSettings {
        width: 72,
        height: 40,
        spp,
        ambient: Vec3::splat(0.02),
        background: Vec3::new(0.1, 0.2, 0.3),
        texture_decode: TextureDecode::Srgb,
    }
}

fn film(scene: &Scene, spp: u32, path: RowPath, threads: usize) -> (Film, u64) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let s = settings(spp);
    let (film, counts) = pool.install(|| common::render_with(scene, &s, &[], Some(path)));
    (film, counts.shadow)
}

fn bits(f: &Film) -> Vec<[u32; 4]> {
    f.pixels.iter().map(|p| p.map(f32::to_bits)).collect()
}

/// Fails, naming `what`, the first differing pixel and how many differ,
/// unless the two films' pixels are the same bits.
fn assert_same_bits(got: &Film, want: &Film, what: &str) {
    let (got, want) = (bits(got), bits(want));
    assert_eq!(got.len(), want.len(), "{what}: size");
    let differ: Vec<usize> = (0..got.len()).filter(|&i| got[i] != want[i]).collect();
    if let Some(&i) = differ.first() {
        panic!("{what}: {} pixels differ, first {i}: {:?} vs {:?}", differ.len(), got[i], want[i]);
    }
}

/// A copy of the scene's first light as a directional and a spot light
/// too, so every light kind's shadow packets are exercised.
fn with_more_lights(scene: Scene) -> Scene {
    let mut parts = scene.into_parts();
    let base = parts.lights[0].clone();
    let mut sun = base.clone();
    sun.kind = LightKind::Directional { direction: Vec3::new(-0.3, -1.0, -0.4).normalize() };
    sun.const_att = 1.0;
    sun.lin_att = 0.0;
    sun.quad_att = 0.0;
    parts.lights.push(sun);
    if let LightKind::Point { position } | LightKind::Spot { position, .. } = base.kind {
        let mut spot = base;
        spot.kind = LightKind::Spot { position, direction: (-position).normalize(), inner_cone: 0.2, outer_cone: 0.5 };
        parts.lights.push(spot);
    }
    Scene::try_new(parts).expect("only lights were added")
}

/// The scene's triangles also drawn as a mesh by two small instances
/// halfway to the camera: one mirrored and non-uniformly scaled.
fn with_instances(scene: Scene) -> Scene {
    let eye = scene.active_camera().world_from_camera.translation;
    let mut parts = scene.into_parts();
    let (lo, hi) = parts
        .triangles
        .positions
        .iter()
        .flatten()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let center = (lo + hi) / 2.0;
    let near = center.lerp(eye.into(), 0.5);
    let side = 0.1 * (hi - lo).length() * Vec3::X;
    let place = |at: Vec3, scale: Vec3| {
        Instance::new(0, Mat4::from_translation(at) * Mat4::from_scale(scale) * Mat4::from_translation(-center))
    };
    parts.meshes.push(parts.triangles.clone());
    parts.instances.push(place(near + side, Vec3::splat(0.2)));
    parts.instances.push(place(near - side, Vec3::new(-0.25, 0.15, 0.2)));
    Scene::try_new(parts).expect("the mesh is the scene's own triangles")
}

/// The scene with its first material unlit (KHR_materials_unlit).
fn with_unlit(scene: Scene) -> Scene {
    let mut parts = scene.into_parts();
    parts.materials[0].model = MaterialModel::Unlit;
    Scene::try_new(parts).expect("only a material changed")
}

#[test]
fn the_three_row_paths_give_the_same_bits() {
    let mut scenes: Vec<(&str, Scene)> =
        ["diffuse_triangle", "specular_shininess", "spheres_flat_smooth", "texture_nearest"]
            .iter()
            .map(|c| (*c, load_path(&strahl_compare::refcases_dir().join(format!("{c}/scene.gltf")))))
            .collect();
    scenes.push(("showcase", load("scenes/showcase.gltf")));
    let (name, s) = scenes.remove(2);
    scenes.push((name, with_more_lights(s)));
    scenes.push(("showcase, instanced", with_instances(load("scenes/showcase.gltf"))));
    scenes.push(("showcase, unlit", with_unlit(load("scenes/showcase.gltf"))));
    assert!(!scenes[5].1.instances().is_empty());
    let mut shadow_total = 0;
    for (name, scene) in &scenes {
        assert_eq!(RowPath::choose(scene), RowPath::Bundles, "{name}");
        for spp in [1, 5] {
            let (want, want_shadow) = film(scene, spp, RowPath::Layers, 1);
            for path in [RowPath::SingleRays, RowPath::Bundles] {
                for threads in [1, 3] {
                    let (got, got_shadow) = film(scene, spp, path, threads);
                    assert_same_bits(&got, &want, &format!("{name} {path:?} spp {spp} threads {threads}"));
                    assert_eq!(got_shadow, want_shadow, "{name} {path:?}: shadow ray count");
                }
            }
            let lit = want.pixels.iter().filter(|p| p[3] > 0.0).count();
            assert!(lit > 100, "{name}: only {lit} covered pixels, test too weak");
            shadow_total += want_shadow;
        }
    }
    assert!(shadow_total > 10_000, "{shadow_total}");
    // The instances and the unlit material are in the picture.
    let (plain, _) = film(&scenes[3].1, 1, RowPath::Bundles, 1);
    for (name, scene) in &scenes[5..] {
        let (got, _) = film(scene, 1, RowPath::Bundles, 1);
        let changed = bits(&got).iter().zip(bits(&plain)).filter(|(a, b)| **a != *b).count();
        assert!(changed > 300, "{name}: only {changed} pixels differ from the plain showcase");
    }
}

/// Every pass is the same bits on every row path and any thread count,
/// and asking for passes leaves the beauty's bits alone.
#[test]
fn passes_are_the_same_bits_on_both_paths() {
    let scene = with_more_lights(load("scenes/showcase.gltf"));
    let s = settings(3);
    let (plain, _) = common::render_with(&scene, &s, &[], Some(RowPath::Bundles));
    let all = strahl_shade::Pass::ALL;
    let (want, _) = common::render_with(&scene, &s, &all, Some(RowPath::Layers));
    assert_same_bits(&want, &plain, "passes changed the beauty");
    assert_eq!(want.passes.len(), 9 + scene.lights().len());
    let pass_bits = |f: &Film| {
        f.passes.iter().map(|p| p.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>()).collect::<Vec<_>>()
    };
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        for path in [RowPath::SingleRays, RowPath::Bundles] {
            let (got, _) = pool.install(|| common::render_with(&scene, &s, &all, Some(path)));
            assert_same_bits(&got, &want, &format!("{path:?} threads {threads}"));
            assert_eq!(pass_bits(&got), pass_bits(&want), "{path:?} threads {threads}");
        }
    }
    let diffuse = want.pass("diffuse").unwrap();
    assert!(diffuse.values.iter().any(|&v| v > 0.01), "the diffuse pass is lit");
}
