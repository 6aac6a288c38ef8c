//! Alpha data (alphaMode, alphaCutoff, factor alpha, texture alpha in RGBA
//! and LA images of 8 and 16 bits, COLOR_0 alpha) and the material models
//! KHR_materials_pbrSpecularGlossiness and KHR_materials_unlit, by known
//! answer.
mod common;

use std::f32::consts::PI;

use common::{Gltf, defaults};
use glam::Vec3;
use serde_json::{Value, json};
use strahl_scene::{AlphaMode, MaterialModel, Scene, summary};

fn png(image: image::DynamicImage) -> Vec<u8> {
    let mut out = Vec::new();
    image.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png).unwrap();
    out
}

/// One triangle with material 0 = `material`, TEXCOORD_0, and, when
/// given, a four-component COLOR_0.
fn scene_with(material: Value, image: Option<Vec<u8>>, color: Option<[[f32; 4]; 3]>) -> Gltf {
    let mut g = Gltf::new();
    if let Some(bytes) = image {
        let img = g.image_png(&bytes);
        g.texture(img, None);
    }
    g.push("materials", material);
    let pos = g.vec3s(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let uv = g.vec2s(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let mut attributes = json!({ "POSITION": pos, "TEXCOORD_0": uv });
    if let Some(c) = color {
        let flat: Vec<f32> = c.iter().flatten().copied().collect();
        attributes["COLOR_0"] = json!(g.floats(&flat, "VEC4"));
    }
    let m = g.mesh(json!({ "attributes": attributes, "material": 0 }));
    let n = g.node(json!({ "mesh": m }));
    g.scene(&[n]);
    g
}

fn load(g: &Gltf) -> Scene {
    let s = g.load(&defaults()).unwrap();
    assert!(s.warnings().iter().all(|w| !w.contains("xtension")), "{:?}", s.warnings());
    s
}

#[test]
fn alpha_mode_cutoff_and_factor() {
    let pbr = json!({ "baseColorFactor": [1.0, 1.0, 1.0, 0.25] });
    let s = load(&scene_with(json!({ "pbrMetallicRoughness": pbr }), None, None));
    assert_eq!(s.materials()[0].alpha_mode, AlphaMode::Opaque);
    assert!(!s.has_non_opaque() && s.non_opaque_triangles().is_empty());
    let s = load(&scene_with(json!({ "alphaMode": "MASK", "pbrMetallicRoughness": pbr }), None, None));
    assert_eq!(s.materials()[0].alpha_mode, AlphaMode::Mask { cutoff: 0.5 });
    assert_eq!(s.materials()[0].alpha, 0.25);
    assert_eq!(s.non_opaque_triangles(), vec![true]);
    let s = load(&scene_with(json!({ "alphaMode": "MASK", "alphaCutoff": 0.8 }), None, None));
    assert_eq!(s.materials()[0].alpha_mode, AlphaMode::Mask { cutoff: 0.8 });
    let s = load(&scene_with(json!({ "alphaMode": "BLEND", "pbrMetallicRoughness": pbr }), None, None));
    assert_eq!(s.materials()[0].alpha_mode, AlphaMode::Blend);
    assert!(s.has_blend());
    let text = summary(&s).to_string();
    assert!(text.contains("alpha BLEND 0.25"), "{text}");
}

#[test]
fn texture_alpha_kept_only_for_non_opaque_materials() {
    let rgba = png(image::DynamicImage::ImageRgba8(image::RgbaImage::from_fn(2, 1, |x, _| {
        image::Rgba([10, 20, 30, if x == 0 { 0 } else { 200 }])
    })));
    let tex = json!({ "baseColorTexture": { "index": 0 } });
    let opaque = load(&scene_with(json!({ "pbrMetallicRoughness": tex }), Some(rgba.clone()), None));
    assert!(opaque.textures()[0].alpha.is_empty(), "an opaque scene keeps no alpha");
    assert_eq!(opaque.textures()[0].texels, vec![[10, 20, 30]; 2]);
    let masked = load(&scene_with(json!({ "alphaMode": "MASK", "pbrMetallicRoughness": tex }), Some(rgba), None));
    assert_eq!(masked.textures()[0].alpha, vec![0, 200]);
    assert_eq!(masked.textures()[0].texels, vec![[10, 20, 30]; 2]);

    // Grey + alpha, 8 and 16 bits; 16 bits are rounded to 8 like the color.
    let la8 = png(image::DynamicImage::ImageLumaA8(image::GrayAlphaImage::from_fn(2, 1, |x, _| {
        image::LumaA([50, if x == 0 { 255 } else { 64 }])
    })));
    let la16 = png(image::DynamicImage::ImageLumaA16(image::ImageBuffer::from_fn(2, 1, |x, _| {
        image::LumaA([50 * 257, if x == 0 { 65535 } else { 64 * 257 }])
    })));
    let rgba16 = png(image::DynamicImage::ImageRgba16(image::ImageBuffer::from_fn(2, 1, |x, _| {
        image::Rgba([50 * 257, 50 * 257, 50 * 257, if x == 0 { 65535 } else { 64 * 257 }])
    })));
    for bytes in [la8, la16, rgba16] {
        let s = load(&scene_with(json!({ "alphaMode": "BLEND", "pbrMetallicRoughness": tex }), Some(bytes), None));
        assert_eq!(s.textures()[0].alpha, vec![255, 64]);
        assert_eq!(s.textures()[0].texels, vec![[50, 50, 50]; 2]);
    }
    // An image without alpha: none kept (α = 1).
    let rgb = common::png_rgb(1, 1, |_, _| [1, 2, 3]);
    let s = load(&scene_with(json!({ "alphaMode": "MASK", "pbrMetallicRoughness": tex }), Some(rgb), None));
    assert!(s.textures()[0].alpha.is_empty());
}

#[test]
fn color_0_alpha_only_where_needed() {
    let c = [[1.0, 1.0, 1.0, 0.1], [1.0, 1.0, 1.0, 0.5], [0.5, 1.0, 1.0, 0.9]];
    let s = load(&scene_with(json!({}), None, Some(c)));
    assert!(s.triangles().color_alphas.is_empty());
    assert_eq!(s.triangles().colors[0][2], Vec3::new(0.5, 1.0, 1.0));
    let s = load(&scene_with(json!({ "alphaMode": "BLEND" }), None, Some(c)));
    assert_eq!(s.triangles().color_alphas, vec![[0.1, 0.5, 0.9]]);
}

#[test]
fn specular_glossiness_known_answers() {
    let mut g = scene_with(
        json!({ "name": "sg", "extensions": { "KHR_materials_pbrSpecularGlossiness": {
            "diffuseFactor": [0.6, 0.3, 0.1, 0.7], "specularFactor": [0.2, 0.5, 0.1], "glossinessFactor": 0.5,
            "diffuseTexture": { "index": 0 } } },
            "alphaMode": "BLEND" }),
        Some(common::png_rgb(1, 1, |_, _| [255, 255, 255])),
        None,
    );
    g.use_extension("KHR_materials_pbrSpecularGlossiness");
    let s = load(&g);
    let m = &s.materials()[0];
    let (b, f0) = (Vec3::new(0.6, 0.3, 0.1), Vec3::new(0.2, 0.5, 0.1));
    assert_eq!(m.model, MaterialModel::SpecularGlossiness { f0 });
    assert_close!(m.ambient, b);
    assert_close!(m.diffuse, b * (1.0 - 0.5) / PI);
    assert_eq!(m.shininess, 30.0); // r = 1 − 0.5, 2 / 0.5⁴ − 2
    assert_close!(m.specular, f0 * 32.0 / (2.0 * PI));
    assert_eq!(m.alpha, 0.7);
    assert!(m.texture.is_some(), "diffuseTexture is the texture");
    let text = summary(&s).to_string();
    assert!(text.contains("specular-glossiness"), "{text}");
    // Defaults: diffuse 1, specular 1, glossiness 1.
    let mut g = scene_with(json!({ "extensions": { "KHR_materials_pbrSpecularGlossiness": {} } }), None, None);
    g.use_extension("KHR_materials_pbrSpecularGlossiness");
    let defaults = load(&g);
    let m = &defaults.materials()[0];
    assert_eq!(m.diffuse, Vec3::ZERO);
    assert_eq!(m.shininess, 10000.0);
}

#[test]
fn unlit_is_supported_even_when_required() {
    let mut g = scene_with(
        json!({ "name": "flat", "pbrMetallicRoughness": { "baseColorFactor": [0.2, 0.4, 0.8, 1.0] },
            "extensions": { "KHR_materials_unlit": {} } }),
        None,
        None,
    );
    g.require_extension("KHR_materials_unlit");
    let s = load(&g);
    assert!(s.warnings().is_empty() || s.warnings().iter().all(|w| !w.contains("unlit")), "{:?}", s.warnings());
    let m = &s.materials()[0];
    assert_eq!(m.model, MaterialModel::Unlit);
    assert_eq!(m.base_color, Vec3::new(0.2, 0.4, 0.8));
    let text = summary(&s).to_string();
    assert!(text.contains("'flat'  unlit"), "{text}");
    let plain = load(&scene_with(json!({ "name": "p" }), None, None));
    assert!(summary(&plain).to_string().contains("'p'  metallic-roughness"));
}
