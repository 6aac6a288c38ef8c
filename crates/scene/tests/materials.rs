//! Materials: the pbrMetallicRoughness mapping with known answers, the
//! default material, `extras` overrides, emissive, and textures (sampler,
//! KHR_texture_transform, texCoord sets, decoding once, refusals).
mod common;

use std::f32::consts::PI;

use common::{Gltf, defaults, png_rgb};
use glam::{Vec2, Vec3};
use serde_json::{Value, json};
use strahl_scene::{Filter, Wrap, khr_texture_transform};

/// A scene of one triangle using material 0 (which the caller adds),
/// with TEXCOORD_0 = (0,0), (1,0), (0,1) and TEXCOORD_1 = (0.5, 0.5) each.
fn one_triangle(g: &mut Gltf) {
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let uv0 = g.vec2s(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let uv1 = g.vec2s(&[[0.5, 0.5]; 3]);
    let m = g.mesh(json!({ "attributes": { "POSITION": pos, "TEXCOORD_0": uv0, "TEXCOORD_1": uv1 }, "material": 0 }));
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
}

fn with_material(material: Value) -> Gltf {
    let mut g = Gltf::new();
    g.push("materials", material);
    one_triangle(&mut g);
    g
}

#[test]
fn pbr_mapping_known_answers() {
    let g = with_material(json!({ "name": "m", "pbrMetallicRoughness": {
        "baseColorFactor": [0.8, 0.4, 0.2, 0.5], "metallicFactor": 0.25, "roughnessFactor": 0.5 } }));
    let scene = g.load_default();
    let m = &scene.materials()[0];
    let b = Vec3::new(0.8, 0.4, 0.2);
    assert_eq!(m.name, "m");
    assert_eq!(m.base_color, b);
    assert_eq!(m.metallic, 0.25);
    assert_close!(m.ambient, b);
    assert_close!(m.diffuse, b * 0.75 / PI);
    assert_eq!(m.shininess, 30.0); // 2 / 0.5⁴ − 2
    let f0 = Vec3::splat(0.04 * 0.75) + b * 0.25;
    assert_close!(m.specular, f0 * 32.0 / (2.0 * PI));
    assert!(!m.ambient_override && !m.diffuse_override && !m.specular_override);
    assert_eq!(m.emissive, Vec3::ZERO);
    assert!(m.texture.is_none());
}

#[test]
fn gltf_defaults_when_pbr_is_absent() {
    // No pbrMetallicRoughness: base 1, metallic 1, roughness 1 (glTF defaults).
    let scene = with_material(json!({})).load_default();
    let m = &scene.materials()[0];
    assert_eq!(m.ambient, Vec3::ONE);
    assert_eq!(m.diffuse, Vec3::ZERO);
    assert_eq!(m.shininess, 0.0);
    assert_close!(m.specular, Vec3::ONE * 2.0 / (2.0 * PI));
}

#[test]
fn extras_override_replaces_given_keys_whole() {
    let g = with_material(json!({ "name": "painted",
        "pbrMetallicRoughness": { "baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5 },
        "extras": { "diffuse": [1.0, 0.0, 0.0], "ambient": [0, 0, 1], "shininess": 8, "note": "kept out" } }));
    let scene = g.load_default();
    let m = &scene.materials()[0];
    assert_eq!(m.diffuse, Vec3::new(1.0, 0.0, 0.0)); // not multiplied by baseColorFactor
    assert_eq!(m.ambient, Vec3::new(0.0, 0.0, 1.0));
    assert_eq!(m.shininess, 8.0);
    assert!(m.diffuse_override && m.ambient_override && !m.specular_override);
    // Specular keeps its mapped value, made with roughness 0.5's s = 30:
    // the shininess override replaces only the exponent.
    assert_close!(m.specular, Vec3::splat(0.04) * 32.0 / (2.0 * PI));
    let g = with_material(json!({ "extras": { "specular": [0.1, 0.2, 0.3] } }));
    let scene = g.load_default();
    let m = &scene.materials()[0];
    assert_eq!(m.specular, Vec3::new(0.1, 0.2, 0.3));
    assert!(m.specular_override);
    assert_eq!(m.shininess, 0.0);
}

#[test]
fn extras_with_wrong_types_are_errors_naming_material_and_key() {
    for (extras, key) in [
        (json!({ "diffuse": "red" }), "diffuse"),
        (json!({ "ambient": [1, 2] }), "ambient"),
        (json!({ "specular": [1, "x", 2] }), "specular"),
        (json!({ "shininess": "shiny" }), "shininess"),
        (json!({ "shininess": -1 }), "shininess"),
    ] {
        let g = with_material(json!({ "name": "Bad", "extras": extras }));
        let e = g.load(&defaults()).unwrap_err().to_string();
        assert!(e.starts_with("test.gltf: ") && e.contains("'Bad'") && e.contains(&format!("\"{key}\"")), "{e}");
    }
}

/// Any finite JSON number is a valid value; one that f32 cannot hold is
/// clamped to the documented range (shininess: 10000) with a warning.
#[test]
fn huge_extras_numbers_are_clamped_with_a_warning() {
    let g = with_material(json!({ "name": "Shiny", "extras": { "shininess": 1e308 } }));
    let scene = g.load_default();
    assert_eq!(scene.materials()[0].shininess, strahl_scene::MAX_SHININESS);
    assert!(
        scene.warnings().iter().any(|w| w.contains("'Shiny'") && w.contains("\"shininess\"") && w.contains("10000")),
        "{:?}",
        scene.warnings()
    );
}

#[test]
fn misspelt_extras_keys_warn() {
    let g = with_material(json!({ "extras": { "Diffuse": [1, 0, 0] } }));
    let scene = g.load_default();
    assert!(!scene.materials()[0].diffuse_override);
    assert!(
        scene.warnings().iter().any(|w| w.contains("\"Diffuse\"") && w.contains("\"diffuse\"")),
        "{:?}",
        scene.warnings()
    );
}

#[test]
fn emissive_factor_times_strength_and_its_texture() {
    let mut g = Gltf::new();
    let img = g.image_png(&png_rgb(2, 2, |_, _| [10, 20, 30]));
    let tex = g.texture(img, None);
    g.push(
        "materials",
        json!({ "emissiveFactor": [1.0, 0.5, 0.25], "emissiveTexture": { "index": tex, "texCoord": 1 },
                "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 4.0 } } }),
    );
    g.use_extension("KHR_materials_emissive_strength");
    one_triangle(&mut g);
    let scene = g.load_default();
    let m = &scene.materials()[0];
    assert_eq!(m.emissive, Vec3::new(4.0, 2.0, 1.0));
    let t = m.emissive_texture.expect("emissive texture");
    assert_eq!(t.texture, 0);
    assert!(m.texture.is_none());
    // The emissive texture reads TEXCOORD_1; no base color texture, so no base uvs.
    assert!(scene.triangles().base_uvs.is_empty());
    assert_eq!(scene.triangles().emissive_uvs, vec![[Vec2::splat(0.5); 3]]);
    assert!(
        scene.warnings().is_empty() || scene.warnings().iter().all(|w| !w.contains("emissive")),
        "{:?}",
        scene.warnings()
    );
}

#[test]
fn sampler_and_texture_transform_are_resolved() {
    let mut g = Gltf::new();
    let img = g.image_png(&png_rgb(4, 2, |x, y| [x as u8 * 60, y as u8 * 100, 7]));
    let tex = g.texture(img, Some(json!({ "wrapS": 33071, "wrapT": 33648, "magFilter": 9728, "minFilter": 9987 })));
    g.push(
        "materials",
        json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": tex, "texCoord": 0,
            "extensions": { "KHR_texture_transform": { "offset": [0.5, 0.25], "rotation": 0.3, "scale": [2.0, 3.0], "texCoord": 1 } } } } }),
    );
    g.use_extension("KHR_texture_transform");
    one_triangle(&mut g);
    let scene = g.load_default();
    let t = scene.materials()[0].texture.expect("base color texture");
    assert_eq!(t.sampler.wrap_s, Wrap::ClampToEdge);
    assert_eq!(t.sampler.wrap_t, Wrap::MirroredRepeat);
    assert_eq!(t.sampler.mag_filter, Filter::Nearest);
    let want = khr_texture_transform(Vec2::new(0.5, 0.25), 0.3, Vec2::new(2.0, 3.0));
    assert!(t.transform.abs_diff_eq(want, 1e-6));
    // By the KHR spec's matrices: uv = (1, 0) → S (2, 0) → R (2cos, −2sin) → T.
    let p = t.transform_uv(Vec2::new(1.0, 0.0));
    assert!((p - Vec2::new(0.5 + 2.0 * 0.3f32.cos(), 0.25 - 2.0 * 0.3f32.sin())).length() < 1e-6, "{p}");
    // The transform's texCoord (1) overrides the textureInfo's (0).
    assert_eq!(scene.triangles().base_uvs, vec![[Vec2::splat(0.5); 3]]);
    // Texels as stored, row 0 at the top.
    let tx = &scene.textures()[0];
    assert_eq!((tx.width, tx.height), (4, 2));
    assert_eq!(tx.texels[1], [60, 0, 7]);
    assert_eq!(tx.texels[4], [0, 100, 7]);
}

#[test]
fn default_sampler_is_repeat_linear_and_uvs_follow_texcoord() {
    let mut g = Gltf::new();
    let img = g.image_png(&png_rgb(1, 1, |_, _| [1, 2, 3]));
    let tex = g.texture(img, Some(json!({})));
    g.push("materials", json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": tex } } }));
    one_triangle(&mut g);
    let scene = g.load_default();
    let t = scene.materials()[0].texture.unwrap();
    assert_eq!(
        (t.sampler.wrap_s, t.sampler.wrap_t, t.sampler.mag_filter),
        (Wrap::Repeat, Wrap::Repeat, Filter::Linear)
    );
    assert_eq!(t.transform, glam::Affine2::IDENTITY);
    assert_eq!(scene.triangles().base_uvs, vec![[Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)]]);
}

#[test]
fn an_image_used_twice_is_decoded_once() {
    let mut g = Gltf::new();
    let img = g.image_png(&png_rgb(2, 2, |_, _| [9, 9, 9]));
    let t_repeat = g.texture(img, None);
    let t_clamp = g.texture(img, Some(json!({ "wrapS": 33071, "wrapT": 33071 })));
    g.push("materials", json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": t_repeat } } }));
    g.push(
        "materials",
        json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": t_clamp } }, "emissiveTexture": { "index": t_repeat } }),
    );
    one_triangle(&mut g);
    let scene = g.load_default();
    assert_eq!(scene.textures().len(), 1);
    let (a, b) = (scene.materials()[0].texture.unwrap(), scene.materials()[1].texture.unwrap());
    assert_eq!((a.texture, b.texture), (0, 0));
    assert_eq!(b.sampler.wrap_s, Wrap::ClampToEdge);
    assert_eq!(a.sampler.wrap_s, Wrap::Repeat);
    assert_eq!(scene.materials()[1].emissive_texture.unwrap().texture, 0);
}

#[test]
fn images_no_material_color_slot_uses_are_not_decoded() {
    let mut g = Gltf::new();
    // A corrupt image referenced only as a normal map: never decoded.
    let bad = g.image_png(b"definitely not a png");
    let tex = g.texture(bad, None);
    g.push("materials", json!({ "normalTexture": { "index": tex }, "occlusionTexture": { "index": tex } }));
    one_triangle(&mut g);
    let scene = g.load_default();
    assert!(scene.textures().is_empty());
}

/// A broken image costs its texture, not the picture: one warning naming it.
fn load_warning(g: &Gltf) -> String {
    let scene = g.load(&defaults()).unwrap();
    assert!(scene.textures().is_empty());
    assert!(scene.materials().iter().all(|m| m.texture.is_none()), "the material falls back to no texture");
    let w: Vec<&String> = scene.warnings().iter().filter(|w| w.contains("image 0")).collect();
    assert_eq!(w.len(), 1, "{:?}", scene.warnings());
    w[0].clone()
}

#[test]
fn corrupt_or_missing_images_are_warnings_naming_them() {
    let mut g = Gltf::new();
    let bad = g.image_png(b"definitely not a png");
    g.json["images"][bad]["name"] = json!("broken.png");
    let tex = g.texture(bad, None);
    g.push("materials", json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": tex } } }));
    one_triangle(&mut g);
    let e = load_warning(&g);
    assert!(e.contains("'broken.png'") && e.contains("without it"), "{e}");

    let mut g = Gltf::new();
    g.push("images", json!({ "uri": "nowhere/missing.png" }));
    g.push("textures", json!({ "source": 0 }));
    g.push("materials", json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }));
    one_triangle(&mut g);
    let e = load_warning(&g);
    assert!(e.contains("missing.png"), "{e}");
}

#[test]
fn absurd_image_sizes_are_refused_before_decoding() {
    let mut g = Gltf::new();
    let img = g.image_png(&common::png_claiming(100_000, 100_000));
    let tex = g.texture(img, None);
    g.push("materials", json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": tex } } }));
    one_triangle(&mut g);
    let e = load_warning(&g);
    assert!(e.contains("100000×100000"), "says what it would need: {e}");
    // Within the side limit but over the decoded-bytes limit (16384² × 3 > 256 MiB).
    let mut g = Gltf::new();
    let img = g.image_png(&common::png_claiming(16384, 16384));
    let tex = g.texture(img, None);
    g.push("materials", json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": tex } } }));
    one_triangle(&mut g);
    let e = load_warning(&g);
    assert!(e.contains("limit"), "{e}");
}

#[test]
fn sixteen_bit_and_grey_images_become_8_bit_rgb() {
    let mut png16 = Vec::new();
    let img16 = image::ImageBuffer::<image::Rgb<u16>, _>::from_fn(2, 1, |x, _| {
        image::Rgb([if x == 0 { 65535 } else { 0 }, 32896, 0])
    });
    image::DynamicImage::ImageRgb16(img16)
        .write_to(&mut std::io::Cursor::new(&mut png16), image::ImageFormat::Png)
        .unwrap();
    let mut grey = Vec::new();
    let imgl = image::GrayImage::from_fn(1, 2, |_, y| image::Luma([if y == 0 { 200 } else { 50 }]));
    image::DynamicImage::ImageLuma8(imgl)
        .write_to(&mut std::io::Cursor::new(&mut grey), image::ImageFormat::Png)
        .unwrap();
    let mut g = Gltf::new();
    let a = g.image_png(&png16);
    let b = g.image_png(&grey);
    let ta = g.texture(a, None);
    let tb = g.texture(b, None);
    g.push(
        "materials",
        json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": ta } }, "emissiveTexture": { "index": tb } }),
    );
    one_triangle(&mut g);
    let scene = g.load_default();
    assert_eq!(scene.textures()[0].texels, vec![[255, 128, 0], [0, 128, 0]]);
    assert_eq!(scene.textures()[1].texels, vec![[200, 200, 200], [50, 50, 50]]);
}

#[test]
fn missing_texcoord_set_gives_zero_uvs_and_a_warning() {
    let mut g = Gltf::new();
    let img = g.image_png(&png_rgb(1, 1, |_, _| [1, 2, 3]));
    let tex = g.texture(img, None);
    g.push("materials", json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": tex, "texCoord": 3 } } }));
    one_triangle(&mut g);
    let scene = g.load_default();
    assert_eq!(scene.triangles().base_uvs, vec![[Vec2::ZERO; 3]]);
    assert!(scene.warnings().iter().any(|w| w.contains("TEXCOORD_3")), "{:?}", scene.warnings());
}

#[test]
fn vertex_color_multiplies_base_color_but_not_overrides() {
    let g = with_material(
        json!({ "pbrMetallicRoughness": { "baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0 },
        "extras": { "ambient": [0.1, 0.1, 0.1] } }),
    );
    let scene = g.load_default();
    let m = &scene.materials()[0];
    let p = m.phong(Vec3::new(1.0, 0.0, 0.0));
    assert_close!(p.diffuse, Vec3::new(0.5, 0.0, 0.0) / PI);
    assert_eq!(p.ambient, Vec3::splat(0.1));
}
