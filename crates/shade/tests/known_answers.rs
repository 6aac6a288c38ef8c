//! "A quad lit head-on must read exactly this": scenes built by hand, one
//! pixel each, with the value worked out from the contract's formula.
use std::f32::consts::FRAC_1_SQRT_2;

use glam::{Affine2, Vec2, Vec3};
use strahl_scene::{Filter, LightKind, Lightsource, Material, Sampler, Scene, SceneParts, Texture, TextureRef, Wrap};
mod common;
use common::{close, look_from, matte, point_light, quad, render_film, scene};
use strahl_shade::{RenderSettings, TextureDecode};

/// The center pixel of a 1 × 1 image looks exactly down the camera's −Z.
fn center_pixel(parts: &SceneParts, settings: RenderSettings) -> [f32; 4] {
    let scene = Scene::try_new(parts.clone()).expect("a consistent scene");
    render_film(&scene, &RenderSettings { width: 1, height: 1, ..settings }).pixels[0]
}

fn center(scene: &SceneParts) -> [f32; 4] {
    center_pixel(scene, RenderSettings::default())
}

#[test]
fn quad_lit_head_on() {
    let mut s = scene(vec![matte(0.1, 0.5)], vec![point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 0.0, 0.2)]);
    quad(&mut s, 0.0, 1.0, false, 0);
    // ambient 0.2·0.1 + f_att(2) = 1/4 times diffuse 0.5 · (n·l = 1).
    let px = center(&s);
    close(px[0], 0.02 + 0.125);
    assert_eq!(px[3], 1.0, "covered");
}

#[test]
fn back_face_is_shaded_with_the_flipped_normal() {
    let mut front = scene(vec![matte(0.1, 0.5)], vec![point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 0.0, 0.2)]);
    quad(&mut front, 0.0, 1.0, false, 0);
    let mut back = front.clone();
    back.triangles.positions.clear();
    back.triangles.normals.clear();
    back.triangles.base_uvs.clear();
    back.triangles.material_ids.clear();
    quad(&mut back, 0.0, 1.0, true, 0);
    assert_eq!(center(&front), center(&back));
}

#[test]
fn each_attenuation_term() {
    for (c0, c1, c2, want) in
        [(0.0, 0.0, 0.0, 1.0), (2.0, 0.0, 0.0, 0.5), (0.0, 1.0, 0.0, 1.0 / 3.0), (1.0, 1.0, 1.0, 1.0 / 13.0)]
    {
        let mut light = point_light(Vec3::new(0.0, 0.0, 3.0), 1.0, 0.0, 0.0);
        (light.const_att, light.lin_att, light.quad_att) = (c0, c1, c2);
        let mut s = scene(vec![matte(0.0, 1.0)], vec![light]);
        quad(&mut s, 0.0, 1.0, false, 0);
        close(center(&s)[0], want);
    }
}

#[test]
fn phong_highlight_uses_the_reflected_light_direction() {
    // Light at 45° in the xz plane, eye straight above the hit point:
    // r·a = 1/√2, so the highlight is (1/√2)^s.
    let mut light = point_light(Vec3::new(1.0, 0.0, 1.0), 0.0, 1.0, 0.0);
    (light.const_att, light.quad_att) = (1.0, 0.0);
    let m = Material::phong_values("shiny", Vec3::ZERO, Vec3::ZERO, Vec3::new(0.5, 0.25, 1.0), 4.0);
    let mut s = scene(vec![m], vec![light]);
    quad(&mut s, 0.0, 2.0, false, 0);
    let px = center(&s);
    let h = FRAC_1_SQRT_2.powi(4);
    close(px[0], 0.5 * h);
    close(px[1], 0.25 * h);
    close(px[2], h);
}

#[test]
fn ambient_counts_for_a_shadowed_light() {
    let mut s = scene(vec![matte(0.5, 1.0)], vec![point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 1.0, 0.2)]);
    quad(&mut s, 0.0, 1.0, false, 0);
    // A blocker between the light and the quad, but not between the eye
    // and the hit point: a small quad seen edge-on is enough, so tilt it.
    s.triangles.positions.push([Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, -1.0, 1.0), Vec3::new(0.0, 1.0, 1.5)]);
    s.triangles.normals.push([Vec3::Z; 3]);
    s.triangles.base_uvs.push([Vec2::ZERO; 3]);
    s.triangles.material_ids.push(0);
    // Move the eye aside so that it sees the hit point past the blocker.
    s.cameras[0].world_from_camera = look_from(Vec3::new(3.0, 0.0, 0.5), Vec3::ZERO);
    let px = center(&s);
    close(px[0], 0.2 * 0.5);
}

#[test]
fn global_ambient_adds_to_the_lights_ambient() {
    let mut s = scene(vec![matte(0.5, 0.0)], vec![point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 0.0, 0.2)]);
    quad(&mut s, 0.0, 1.0, false, 0);
    let px = center_pixel(&s, RenderSettings { ambient: Vec3::new(0.1, 0.2, 0.3), ..Default::default() });
    close(px[0], 0.5 * 0.3);
    close(px[1], 0.5 * 0.4);
    close(px[2], 0.5 * 0.5);
}

fn one_texel(rgb: [u8; 3]) -> Texture {
    Texture { name: "t".into(), width: 1, height: 1, texels: vec![rgb], alpha: Vec::new() }
}

#[test]
fn texture_multiplies_the_whole_color_specular_too() {
    let mut light = point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 1.0, 1.0);
    light.quad_att = 0.0;
    let mut m = Material::phong_values("tex", Vec3::splat(0.1), Vec3::splat(0.2), Vec3::splat(0.3), 8.0);
    m.texture = Some(TextureRef { texture: 0, sampler: Sampler::default(), transform: Affine2::IDENTITY });
    let mut s = scene(vec![m], vec![light]);
    s.textures.push(one_texel([255, 128, 0]).into());
    quad(&mut s, 0.0, 1.0, false, 0);
    let unmodulated = 0.1 + 0.2 + 0.3; // head on: n·l = 1, r·a = 1
    let px = center(&s);
    close(px[0], unmodulated);
    close(px[1], unmodulated * 0.215_860_5);
    close(px[2], 0.0);
    let raw = center_pixel(&s, RenderSettings { texture_decode: TextureDecode::Raw, ..Default::default() });
    close(raw[1], unmodulated * 128.0 / 255.0);
}

#[test]
fn texture_coordinates_are_interpolated_top_left_origin() {
    // A 2 × 2 texture: the quad's center sits at uv (0.5, 0.5), between all
    // four texels; nearest picks the bottom-right one (s, t ≥ 0.5).
    let light = Lightsource { ambient: Vec3::ONE, ..point_light(Vec3::ZERO, 0.0, 0.0, 1.0) };
    let mut m = matte(1.0, 0.0);
    let sampler = Sampler { wrap_s: Wrap::Repeat, wrap_t: Wrap::Repeat, mag_filter: Filter::Nearest };
    m.texture = Some(TextureRef { texture: 0, sampler, transform: Affine2::from_translation(Vec2::splat(-0.1)) });
    let mut s = scene(vec![m], vec![light]);
    s.textures.push(
        Texture {
            name: "4".into(),
            width: 2,
            height: 2,
            texels: vec![[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]],
            alpha: Vec::new(),
        }
        .into(),
    );
    quad(&mut s, 0.0, 1.0, false, 0);
    // uv (0.4, 0.4) after the transform: the top-left texel, red.
    let px = center_pixel(&s, RenderSettings { texture_decode: TextureDecode::Raw, ..Default::default() });
    assert_eq!(&px[..3], &[1.0, 0.0, 0.0]);
}

#[test]
fn directional_light_has_no_falloff_and_casts_shadows() {
    let sun = Lightsource {
        kind: LightKind::Directional { direction: Vec3::new(0.0, -0.6, -0.8) },
        const_att: 0.0,
        quad_att: 0.0,
        ..point_light(Vec3::ZERO, 1.0, 0.0, 0.0)
    };
    let mut s = scene(vec![matte(0.0, 1.0)], vec![sun]);
    quad(&mut s, 0.0, 1.0, false, 0);
    close(center(&s)[0], 0.8);
    // A far-away blocker toward the sun shadows it.
    s.triangles.positions.push([
        Vec3::new(-50.0, 30.0, 80.0),
        Vec3::new(50.0, 30.0, 80.0),
        Vec3::new(0.0, 110.0, 80.0),
    ]);
    s.triangles.normals.push([Vec3::Z; 3]);
    s.triangles.base_uvs.push([Vec2::ZERO; 3]);
    s.triangles.material_ids.push(0);
    close(center(&s)[0], 0.0);
}

#[test]
fn spot_with_equal_cones_is_a_hard_edge() {
    let spot = |outer: f32| Lightsource {
        kind: LightKind::Spot {
            position: Vec3::new(1.0, 0.0, 1.0),
            direction: Vec3::NEG_Z,
            inner_cone: outer,
            outer_cone: outer,
        },
        const_att: 1.0,
        quad_att: 0.0,
        ..point_light(Vec3::ZERO, 1.0, 0.0, 0.0)
    };
    // The hit point is 45° off the spot's axis.
    for (cone, lit) in [(0.8f32, true), (0.7f32, false)] {
        let mut s = scene(vec![matte(0.0, 1.0)], vec![spot(cone)]);
        quad(&mut s, 0.0, 1.0, false, 0);
        close(center(&s)[0], if lit { FRAC_1_SQRT_2 } else { 0.0 });
    }
}

#[test]
fn headlight_lights_head_on_with_no_falloff() {
    let mut s = scene(vec![matte(0.0, 0.4)], vec![Lightsource::headlight(Vec3::new(0.0, 0.0, 5.0))]);
    quad(&mut s, 0.0, 1.0, false, 0);
    close(center(&s)[0], 0.4);
}

#[test]
fn vertex_color_multiplies_base_color_before_mapping() {
    let light = Lightsource { ambient: Vec3::ONE, ..point_light(Vec3::ZERO, 0.0, 0.0, 1.0) };
    let m = Material::from_pbr("pbr", Vec3::new(1.0, 0.5, 0.25), 0.0, 1.0);
    let mut s = scene(vec![m], vec![light]);
    quad(&mut s, 0.0, 1.0, false, 0);
    s.triangles.colors = vec![[Vec3::new(0.5, 1.0, 2.0); 3]; 2];
    let px = center(&s);
    close(px[0], 0.5);
    close(px[1], 0.5);
    close(px[2], 0.5);
}

#[test]
fn emission_is_added_last_and_a_miss_is_background() {
    let mut m = matte(0.0, 0.0);
    m.emissive = Vec3::new(0.5, 1.5, 0.0);
    let mut s = scene(vec![m], vec![point_light(Vec3::new(0.0, 0.0, 2.0), 1.0, 0.0, 0.0)]);
    let bg = RenderSettings { background: Vec3::new(0.25, 0.5, 0.75), ..Default::default() };
    assert_eq!(center_pixel(&s, bg.clone()), [0.25, 0.5, 0.75, 0.0]);
    quad(&mut s, 0.0, 1.0, false, 0);
    let px = center_pixel(&s, bg);
    assert_eq!(px, [0.5, 1.5, 0.0, 1.0]);
}

#[test]
fn coverage_is_the_fraction_of_samples_that_hit() {
    // A quad covering exactly the left half of a 1-pixel image.
    let light = point_light(Vec3::new(0.0, 0.0, 2.0), 0.0, 0.0, 1.0);
    let mut s = scene(vec![matte(1.0, 0.0)], vec![light]);
    let far = 10.0;
    s.triangles.positions.push([Vec3::new(-far, -far, 0.0), Vec3::new(0.0, -far, 0.0), Vec3::new(0.0, far, 0.0)]);
    s.triangles.positions.push([Vec3::new(-far, -far, 0.0), Vec3::new(0.0, far, 0.0), Vec3::new(-far, far, 0.0)]);
    s.triangles.normals = vec![[Vec3::Z; 3]; 2];
    s.triangles.material_ids = vec![0; 2];
    let px = center_pixel(&s, RenderSettings { spp: 16, ..Default::default() });
    assert_eq!(px[3], 0.5, "16 stratified samples on a 4 × 4 grid: 8 hit");
    close(px[0], 0.5);
}

#[test]
fn same_bits_with_one_and_two_threads() {
    let mut s = scene(
        vec![matte(0.1, 0.5), Material::from_pbr("red", Vec3::new(0.8, 0.1, 0.1), 0.0, 0.3)],
        vec![
            point_light(Vec3::new(1.0, 2.0, 3.0), 5.0, 5.0, 0.05),
            point_light(Vec3::new(-2.0, 1.0, 1.0), 2.0, 1.0, 0.0),
        ],
    );
    quad(&mut s, 0.0, 1.5, false, 0);
    quad(&mut s, 0.5, 0.4, false, 1);
    let s = Scene::try_new(s).unwrap();
    let settings = RenderSettings { width: 37, height: 23, spp: 4, ..Default::default() };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| render_film(&s, &settings))
    };
    let (one, two) = (run(1), run(2));
    let bits = |f: &strahl_shade::Film| f.pixels.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&one), bits(&two));
    assert!(one.pixels.iter().any(|p| p[3] > 0.0 && p[3] < 1.0), "some silhouette pixel is partly covered");
}
