//! Contract, Passes: each pass by known answer on hand-built one-pixel
//! scenes (a quad lit head-on, a shadowed quad, a textured quad, two
//! lights), and the identities beauty = ambient + diffuse + specular +
//! emission + (1 − A)·background and Σ lightᵢ = diffuse + specular on the
//! reference scenes and the showcase.
use std::path::Path;

use glam::{Affine2, Vec2, Vec3};
use strahl_scene::{LoadOptions, Material, Sampler, Scene, SceneParts, Texture, TextureRef};
use strahl_shade::{Film, Pass, RenderSettings, RowPath};

mod common;
use common::{close, look_from, matte, point_light, quad, render_with, scene};

/// The one pixel of a 1 × 1 render with every pass, by pass name.
fn passes_at_center(parts: &SceneParts) -> (Film, impl Fn(&str) -> Vec<f32>) {
    let scene = Scene::try_new(parts.clone()).expect("a consistent scene");
    let settings = RenderSettings { width: 1, height: 1, ..RenderSettings::default() };
    let (film, _) = render_with(&scene, &settings, &Pass::ALL, None);
    let f = film.clone();
    (film, move |name: &str| f.pass(name).unwrap_or_else(|| panic!("no pass {name}")).values.clone())
}

fn close3(got: &[f32], want: [f32; 3]) {
    assert_eq!(got.len(), 3, "{got:?}");
    for (g, w) in got.iter().zip(want) {
        close(*g, w);
    }
}

#[test]
fn quad_lit_head_on() {
    let mut s = scene(vec![matte(0.1, 0.5)], vec![point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 0.0, 0.2)]);
    quad(&mut s, 0.0, 1.0, false, 0);
    let (film, pass) = passes_at_center(&s);
    // ambient 0.2 · 0.1; diffuse f_att(2) = 1/4 · 0.5 · (n·l = 1); no specular.
    close3(&pass("ambient"), [0.02; 3]);
    close3(&pass("diffuse"), [0.125; 3]);
    close3(&pass("specular"), [0.0; 3]);
    close3(&pass("emission"), [0.0; 3]);
    close3(&pass("shadowed"), [0.0; 3]);
    close3(&pass("light0"), [0.125; 3]);
    close3(&pass("normal"), [0.0, 0.0, 1.0]);
    // The camera sits at z = 5 looking down −Z at the quad's center.
    close(pass("depth")[0], 5.0);
    close3(&pass("position"), [0.0, 0.0, 0.0]);
    // No TEXCOORD_0 kept in a hand-built scene: 0 (the base uvs are the
    // texture's, not the uv pass's).
    assert_eq!(pass("uv"), [0.0, 0.0]);
    close(film.pixels[0][0], 0.02 + 0.125);
}

#[test]
fn shadowed_quad_moves_the_light_into_the_shadowed_pass() {
    let mut light = point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 1.0, 0.2);
    (light.const_att, light.quad_att) = (1.0, 0.0);
    let m = Material::phong_values("m", Vec3::splat(0.5), Vec3::splat(0.25), Vec3::splat(0.5), 4.0);
    let mut s = scene(vec![m], vec![light]);
    quad(&mut s, 0.0, 1.0, false, 0);
    // A blocker between the light and the hit, out of the eye's way.
    s.triangles.positions.push([Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, -1.0, 1.0), Vec3::new(0.0, 1.0, 1.5)]);
    s.triangles.normals.push([Vec3::Z; 3]);
    s.triangles.base_uvs.push([Vec2::ZERO; 3]);
    s.triangles.material_ids.push(0);
    let eye = Vec3::new(3.0, 0.0, 0.5);
    s.cameras[0].world_from_camera = look_from(eye, Vec3::ZERO);
    let (film, pass) = passes_at_center(&s);
    close3(&pass("ambient"), [0.1; 3]);
    close3(&pass("diffuse"), [0.0; 3]);
    close3(&pass("specular"), [0.0; 3]);
    close3(&pass("light0"), [0.0; 3]);
    // What the light would have added: diffuse 0.25 · (n·l = 1), and the
    // specular 0.5 · max(0, r·a)^4 with r = +Z, a toward the eye.
    let a = eye.normalize();
    let specular = 0.5 * a.z.powi(4);
    close3(&pass("shadowed"), [0.25 + specular; 3]);
    close(pass("depth")[0], eye.length());
    close(film.pixels[0][0], 0.1);
}

#[test]
fn textured_quad_modulates_the_lit_terms_not_the_emission() {
    let mut light = point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 1.0, 1.0);
    light.quad_att = 0.0;
    let mut m = Material::phong_values("tex", Vec3::splat(0.1), Vec3::splat(0.2), Vec3::splat(0.3), 8.0);
    m.texture = Some(TextureRef { texture: 0, sampler: Sampler::default(), transform: Affine2::IDENTITY });
    m.emissive = Vec3::new(0.0, 0.0, 0.5);
    let mut s = scene(vec![m], vec![light]);
    s.textures
        .push(Texture { name: "t".into(), width: 1, height: 1, texels: vec![[255, 128, 0]], alpha: Vec::new() }.into());
    quad(&mut s, 0.0, 1.0, false, 0);
    let t = [1.0, 0.215_860_5, 0.0]; // sRGB 128 decoded
    let (film, pass) = passes_at_center(&s);
    close3(&pass("ambient"), t.map(|k| 0.1 * k));
    close3(&pass("diffuse"), t.map(|k| 0.2 * k));
    close3(&pass("specular"), t.map(|k| 0.3 * k));
    close3(&pass("light0"), t.map(|k| 0.5 * k));
    close3(&pass("emission"), [0.0, 0.0, 0.5]);
    let beauty = &film.pixels[0];
    close(beauty[1], 0.6 * t[1]);
    close(beauty[2], 0.5);
}

#[test]
fn two_lights_each_get_a_layer() {
    let lights = vec![
        point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 0.0, 0.0),
        point_light(Vec3::new(0.0, 0.0, 4.0), 2.0, 0.0, 0.0),
    ];
    let mut s = scene(vec![matte(0.0, 0.5)], lights);
    quad(&mut s, 0.0, 1.0, false, 0);
    let (film, pass) = passes_at_center(&s);
    // f_att = 1/d²: 1/4 · 1 · 0.5 and 1/16 · 2 · 0.5.
    close3(&pass("light0"), [0.125; 3]);
    close3(&pass("light1"), [0.0625; 3]);
    close3(&pass("diffuse"), [0.1875; 3]);
    assert!(film.pass("light2").is_none());
    let names: Vec<&str> = film.passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "ambient", "diffuse", "specular", "emission", "shadowed", "light0", "light1", "normal", "depth",
            "position", "uv"
        ]
    );
}

#[test]
fn a_miss_adds_nothing_and_coverage_stays_in_alpha() {
    let mut s = scene(vec![matte(0.1, 0.5)], vec![point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 0.0, 0.2)]);
    quad(&mut s, 0.0, 1.0, false, 0);
    s.cameras[0].world_from_camera = look_from(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 50.0, 0.0));
    let (film, pass) = passes_at_center(&s);
    assert_eq!(film.pixels[0][3], 0.0);
    for layer in &film.passes {
        assert!(layer.values.iter().all(|&v| v == 0.0), "{}", layer.name);
    }
    assert_eq!(pass("depth"), [0.0]);
}

fn load(rel: &str) -> Scene {
    load_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel))
}

fn load_path(path: &Path) -> Scene {
    let options = LoadOptions { headlight: true, texcoord0: true, ..Default::default() };
    strahl_scene::load(path, &options).expect("scene loads")
}

/// The contract's identities, per pixel, to float rounding.
fn check_identities(name: &str, scene: &Scene, path: RowPath) {
    let background = Vec3::new(0.05, 0.1, 0.2);
    let settings = RenderSettings { width: 48, height: 32, spp: 4, background, ..RenderSettings::default() };
    let (film, _) = render_with(scene, &settings, &Pass::ALL, Some(path));
    let layer = |n: &str| &film.pass(n).unwrap().values;
    let (ambient, diffuse, specular, emission) =
        (layer("ambient"), layer("diffuse"), layer("specular"), layer("emission"));
    let lights: Vec<&Vec<f32>> = (0..scene.lights().len()).map(|i| layer(&format!("light{i}"))).collect();
    let mut lit = 0;
    for (p, px) in film.pixels.iter().enumerate() {
        for c in 0..3 {
            let k = 3 * p + c;
            let terms = ambient[k] + diffuse[k] + specular[k] + emission[k];
            let want = terms + (1.0 - px[3]) * background[c];
            let tol = 1e-5 * (1.0 + px[c].abs());
            assert!((px[c] - want).abs() <= tol, "{name}: pixel {p} channel {c}: beauty {} vs passes {want}", px[c]);
            let sum: f32 = lights.iter().map(|l| l[k]).sum();
            let direct = diffuse[k] + specular[k];
            assert!((sum - direct).abs() <= 1e-5 * (1.0 + direct), "{name}: pixel {p}: Σ lights {sum} vs {direct}");
            lit += (direct > 1e-3) as usize;
        }
    }
    assert!(lit > 100, "{name}: only {lit} lit channels, test too weak");
}

#[test]
fn identities_hold_on_the_refcases_and_the_showcase() {
    for case in ["diffuse_triangle", "specular_shininess", "spheres_flat_smooth", "texture_nearest"] {
        let scene = load_path(&strahl_compare::refcases_dir().join(format!("{case}/scene.gltf")));
        check_identities(case, &scene, RowPath::Bundles);
    }
    let showcase = load("scenes/showcase.gltf");
    check_identities("showcase bundles", &showcase, RowPath::Bundles);
    check_identities("showcase layers", &showcase, RowPath::Layers);
}

#[test]
fn the_uv_pass_reads_texcoord_0() {
    let scene = load_path(&strahl_compare::refcases_dir().join("texture_nearest/scene.gltf"));
    assert!(scene.keeps_texcoord0());
    let settings = RenderSettings { width: 16, height: 16, ..RenderSettings::default() };
    let (film, _) = render_with(&scene, &settings, &[Pass::Uv], None);
    let uv = &film.pass("uv").unwrap().values;
    let covered: Vec<usize> = (0..film.pixels.len()).filter(|&p| film.pixels[p][3] == 1.0).collect();
    assert!(covered.len() > 16);
    // The quad's TEXCOORD_0 spans [-0.25, 1.25] in u and v (its corners):
    // every covered pixel's uv lies inside, and both vary across it.
    let inside = |x: f32| (-0.25..=1.25).contains(&x);
    assert!(covered.iter().all(|&p| inside(uv[2 * p]) && inside(uv[2 * p + 1])));
    for c in 0..2 {
        let (lo, hi) =
            covered.iter().map(|&p| uv[2 * p + c]).fold((f32::MAX, f32::MIN), |(l, h), x| (l.min(x), h.max(x)));
        assert!(hi - lo > 0.5, "channel {c} spans {lo}..{hi}");
    }
    // Without the uv pass asked for at load, TEXCOORD_0 is not kept.
    let path = strahl_compare::refcases_dir().join("texture_nearest/scene.gltf");
    let plain = strahl_scene::load(&path, &LoadOptions::default()).unwrap();
    assert!(!plain.keeps_texcoord0() && plain.triangles().uvs0.is_empty());
}
