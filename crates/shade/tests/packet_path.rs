//! The packet row renderer gives the plain renderer's pixels bit for bit:
//! the reference scenes and the showcase (point, spot and directional
//! lights, textures, smooth and flat normals), at 1 and several samples,
//! on 1 and 3 threads.
use std::path::Path;

use glam::Vec3;
use strahl_scene::{LightKind, LoadOptions, Scene};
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

#[test]
fn packet_rows_equal_single_rows() {
    let mut scenes: Vec<(&str, Scene)> =
        ["diffuse_triangle", "specular_shininess", "spheres_flat_smooth", "texture_nearest"]
            .iter()
            .map(|c| (*c, load_path(&strahl_compare::refcases_dir().join(format!("{c}/scene.gltf")))))
            .collect();
    scenes.push(("showcase", load("scenes/showcase.gltf")));
    let (name, s) = scenes.remove(2);
    scenes.push((name, with_more_lights(s)));
    let mut shadow_total = 0;
    for (name, scene) in &scenes {
        for spp in [1, 5] {
            let (want, want_shadow) = film(scene, spp, RowPath::Single, 1);
            for threads in [1, 3] {
                let (got, got_shadow) = film(scene, spp, RowPath::Packets, threads);
                assert_eq!(bits(&got), bits(&want), "{name} spp {spp} threads {threads}");
                assert_eq!(got_shadow, want_shadow, "{name}: shadow ray count");
            }
            let lit = want.pixels.iter().filter(|p| p[3] > 0.0).count();
            assert!(lit > 100, "{name}: only {lit} covered pixels, test too weak");
            shadow_total += want_shadow;
        }
    }
    assert!(shadow_total > 10_000, "{shadow_total}");
    assert_eq!(RowPath::choose(&scenes[0].1), RowPath::Packets);
}

/// Every pass is the same bits on both row renderers and any thread count,
/// and asking for passes leaves the beauty's bits alone.
#[test]
fn passes_are_the_same_bits_on_both_paths() {
    let scene = with_more_lights(load("scenes/showcase.gltf"));
    let s = settings(3);
    let (plain, _) = common::render_with(&scene, &s, &[], Some(RowPath::Packets));
    let all = strahl_shade::Pass::ALL;
    let (want, _) = common::render_with(&scene, &s, &all, Some(RowPath::Single));
    assert_eq!(bits(&want), bits(&plain), "passes changed the beauty");
    assert_eq!(want.passes.len(), 9 + scene.lights().len());
    let pass_bits = |f: &Film| {
        f.passes.iter().map(|p| p.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>()).collect::<Vec<_>>()
    };
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let (got, _) = pool.install(|| common::render_with(&scene, &s, &all, Some(RowPath::Packets)));
        assert_eq!(bits(&got), bits(&want), "threads {threads}");
        assert_eq!(pass_bits(&got), pass_bits(&want), "threads {threads}");
    }
    let diffuse = want.pass("diffuse").unwrap();
    assert!(diffuse.values.iter().any(|&v| v > 0.01), "the diffuse pass is lit");
}
