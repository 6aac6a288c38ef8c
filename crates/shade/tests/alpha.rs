//! Alpha MASK and BLEND, KHR_materials_unlit and specular-glossiness
//! renders, by known answer (contract, Alpha and Materials).
use glam::{Affine2, Affine3A, Vec2, Vec3};
use strahl_scene::{
    AlphaMode, Camera, Filter, LightKind, Lightsource, Material, Projection, Sampler, Scene, SceneParts, Texture,
    TextureRef, Wrap,
};
mod common;
use common::render_film;
use strahl_shade::{CameraRays, RenderSettings};

const EYE: Vec3 = Vec3::new(0.0, 0.0, 5.0);

fn scene(materials: Vec<Material>, lights: Vec<Lightsource>) -> SceneParts {
    let camera = Camera {
        name: "cam".into(),
        world_from_camera: Affine3A::from_translation(EYE),
        projection: Projection::Perspective { yfov: 0.5, aspect_ratio: None },
        automatic: false,
    };
    SceneParts { materials, lights, cameras: vec![camera], ..SceneParts::default() }
}

/// A 2·half square quad in the plane z = `z` facing +Z, uvs (0,0) top-left
/// to (1,1) bottom-right. Its diagonal runs through (0, 0, z), where the
/// center pixel's ray meets it: on the edge both triangles share.
fn quad(s: &mut SceneParts, z: f32, half: f32, material: u32) {
    let p = |x: f32, y: f32| Vec3::new(x * half, y * half, z);
    let uv = |x: f32, y: f32| Vec2::new((x + 1.0) / 2.0, (1.0 - y) / 2.0);
    for tri in [[(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0)], [(-1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]] {
        s.triangles.positions.push(tri.map(|(x, y)| p(x, y)));
        s.triangles.normals.push([Vec3::Z; 3]);
        s.triangles.base_uvs.push(tri.map(|(x, y)| uv(x, y)));
        s.triangles.material_ids.push(material);
    }
}

fn light(position: Vec3) -> Lightsource {
    Lightsource {
        name: "l".into(),
        kind: LightKind::Point { position },
        ambient: Vec3::ZERO,
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
        const_att: 0.0,
        lin_att: 0.0,
        quad_att: 1.0,
        range: None,
    }
}

fn matte(diffuse: Vec3) -> Material {
    Material::phong_values("m", Vec3::ZERO, diffuse, Vec3::ZERO, 1.0)
}

fn with_alpha(mut m: Material, mode: AlphaMode, alpha: f32) -> Material {
    m.alpha_mode = mode;
    m.alpha = alpha;
    m
}

fn render_image(s: &SceneParts, width: u32, height: u32, background: Vec3) -> Vec<[f32; 4]> {
    let s = &Scene::try_new(s.clone()).unwrap();
    let settings = RenderSettings { width, height, background, ..RenderSettings::default() };
    render_film(s, &settings).pixels
}

fn center(s: &SceneParts, background: Vec3) -> [f32; 4] {
    render_image(s, 1, 1, background)[0]
}

fn close(got: f32, want: f32) {
    assert!((got - want).abs() <= 1e-5 * (1.0 + want.abs()), "got {got}, want {want}");
}

/// The case: a BLEND quad of α = 0.25 in front of a lit quad: the
/// pixel is 0.25·front + 0.75·back, and the back quad's light (the floor's
/// shadow) is scaled by 1 − 0.25.
#[test]
fn blend_quad_in_front_of_a_lit_quad() {
    let front = with_alpha(matte(Vec3::splat(0.4)), AlphaMode::Blend, 0.25);
    let mut s = scene(vec![front, matte(Vec3::ONE)], vec![light(Vec3::new(0.0, 0.0, 3.0))]);
    quad(&mut s, 1.0, 0.5, 0);
    quad(&mut s, 0.0, 2.0, 1);
    // Front: f_att = 1/2², n·l = 1. Back: f_att = 1/3², shadowed by 0.75.
    let (f, b) = (0.4 / 4.0, 1.0 / 9.0 * 0.75);
    let px = center(&s, Vec3::splat(7.0));
    close(px[0], 0.25 * f + 0.75 * b);
    assert_eq!(px[3], 1.0, "ends on an opaque hit");

    // Nothing behind: the background shows through; alpha is α.
    let mut alone = scene(s.materials.clone(), s.lights.clone());
    quad(&mut alone, 1.0, 0.5, 0);
    let px = center(&alone, Vec3::splat(2.0));
    close(px[0], 0.25 * f + 0.75 * 2.0);
    close(px[3], 0.25);

    // α = 0 is invisible and casts no shadow; α = 1 is opaque and blocks.
    s.materials[0].alpha = 0.0;
    close(center(&s, Vec3::ZERO)[0], 1.0 / 9.0);
    s.materials[0].alpha = 1.0;
    close(center(&s, Vec3::ZERO)[0], f);
}

#[test]
fn two_blend_layers() {
    let a = with_alpha(matte(Vec3::splat(0.4)), AlphaMode::Blend, 0.25);
    let b = with_alpha(matte(Vec3::splat(0.8)), AlphaMode::Blend, 0.5);
    let mut s = scene(vec![a, b, matte(Vec3::ONE)], vec![light(Vec3::new(0.0, 0.0, 3.0))]);
    quad(&mut s, 1.0, 0.5, 0);
    quad(&mut s, 0.5, 1.0, 1);
    quad(&mut s, 0.0, 2.0, 2);
    let front = 0.4 / 4.0;
    let middle = 0.8 / 6.25 * 0.75; // behind the front layer
    let back = 1.0 / 9.0 * 0.75 * 0.5; // behind both
    let px = center(&s, Vec3::ZERO);
    close(px[0], 0.25 * front + 0.75 * (0.5 * middle + 0.5 * back));
    assert_eq!(px[3], 1.0);
    // Without the opaque quad: alpha = 1 − (1 − 0.25)(1 − 0.5).
    s.triangles.positions.truncate(4);
    s.triangles.normals.truncate(4);
    s.triangles.base_uvs.truncate(4);
    s.triangles.material_ids.truncate(4);
    let px = center(&s, Vec3::ZERO);
    close(px[0], 0.25 * front + 0.75 * 0.5 * middle);
    close(px[3], 0.625);
}

#[test]
fn blend_alpha_from_color_0() {
    // α = 0.2 at (−1, −1) and 0.6 at (1, 1): 0.4 where the center ray meets
    // the diagonal between them, on either triangle.
    let m = with_alpha(matte(Vec3::splat(0.4)), AlphaMode::Blend, 1.0);
    let mut s = scene(vec![m], vec![light(Vec3::new(0.0, 0.0, 3.0))]);
    quad(&mut s, 1.0, 0.5, 0);
    s.triangles.color_alphas = vec![[0.2, 0.9, 0.6], [0.2, 0.6, 0.9]];
    let px = center(&s, Vec3::splat(1.0));
    close(px[0], 0.4 * 0.1 + 0.6);
    close(px[3], 0.4);
    // The factor multiplies it.
    s.materials[0].alpha = 0.5;
    close(center(&s, Vec3::ZERO)[3], 0.2);
}

#[test]
fn mask_cutoff_0_and_1() {
    let lit = 0.4 / 4.0;
    for (cutoff, alpha, kept) in [(0.0, 0.0, true), (1.0, 0.999, false), (1.0, 1.0, true), (0.5, 0.49, false)] {
        let m = with_alpha(matte(Vec3::splat(0.4)), AlphaMode::Mask { cutoff }, alpha);
        let mut s = scene(vec![m], vec![light(Vec3::new(0.0, 0.0, 3.0))]);
        quad(&mut s, 1.0, 0.5, 0);
        let px = center(&s, Vec3::splat(3.0));
        if kept {
            close(px[0], lit);
            assert_eq!(px[3], 1.0);
        } else {
            assert_eq!(px, [3.0, 3.0, 3.0, 0.0], "cutoff {cutoff}, α {alpha}: a hole");
        }
    }
}

/// A 2 × 2 checker of alpha 0 / 255 with NEAREST filtering on a MASK quad
/// between the light and a red floor: holes in the camera image and in the
/// floor's shadow exactly where the ray (or shadow ray) meets a texel
/// below the cutoff, worked out per pixel here by ray–plane geometry.
#[test]
fn mask_checker_holes_in_image_and_shadow() {
    let checker =
        Texture { name: "checker".into(), width: 2, height: 2, texels: vec![[255; 3]; 4], alpha: vec![0, 255, 255, 0] };
    let sampler = Sampler { wrap_s: Wrap::ClampToEdge, wrap_t: Wrap::ClampToEdge, mag_filter: Filter::Nearest };
    let mut mask = with_alpha(
        Material::phong_values("mask", Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, 1.0),
        AlphaMode::Mask { cutoff: 0.5 },
        1.0,
    );
    mask.emissive = Vec3::Z; // blue marks the mask quad
    mask.texture = Some(TextureRef { texture: 0, sampler, transform: Affine2::IDENTITY });
    let light_at = Vec3::new(0.3, 0.2, 4.0);
    let mut s = scene(vec![mask, matte(Vec3::X)], vec![light(light_at)]);
    s.textures.push(checker.into());
    let (mask_z, mask_half) = (2.0, 0.5);
    quad(&mut s, mask_z, mask_half, 0);
    quad(&mut s, 0.0, 3.0, 1);

    // Whether a point of the mask plane is a kept texel; None near a texel
    // border or the quad's edge (left out: rounding decides there).
    let kept = |p: Vec3| -> Option<bool> {
        let (x, y) = (p.x / mask_half, p.y / mask_half);
        if x.abs() > 1.0 + 1e-3 || y.abs() > 1.0 + 1e-3 {
            return Some(false);
        }
        if x.abs() < 1e-3 || y.abs() < 1e-3 || x.abs() > 1.0 - 1e-3 || y.abs() > 1.0 - 1e-3 {
            return None;
        }
        let (col, row) = ((x > 0.0) as usize, (y < 0.0) as usize); // uv t grows downward
        Some([false, true, true, false][row * 2 + col])
    };
    let at_z = |o: Vec3, d: Vec3, z: f32| o + d * ((z - o.z) / d.z);

    let (w, h) = (24, 24);
    let img = render_image(&s, w, h, Vec3::ZERO);
    let rays = CameraRays::new(&s.cameras[s.camera], w, h);
    let (mut holes, mut shadowed, mut lit, mut mask_hits) = (0, 0, 0, 0);
    for j in 0..h {
        for i in 0..w {
            let ray = rays.ray(i, j, 0.5, 0.5);
            let px = img[(j * w + i) as usize];
            let Some(on_mask) = kept(at_z(ray.origin, ray.direction, mask_z)) else { continue };
            if on_mask {
                assert!(px[2] > 0.99 && px[0] == 0.0, "({i}, {j}) should see the mask quad: {px:?}");
                mask_hits += 1;
                continue;
            }
            assert_eq!(px[2], 0.0, "({i}, {j}) is a hole: {px:?}");
            let floor = at_z(ray.origin, ray.direction, 0.0);
            let through = at_z(floor, light_at - floor, mask_z);
            let Some(blocked) = kept(through) else { continue };
            if blocked {
                assert_eq!(px[0], 0.0, "({i}, {j}) is in the shadow: {px:?}");
                shadowed += 1;
            } else {
                assert!(px[0] > 0.0, "({i}, {j}) is lit through a hole: {px:?}");
                lit += 1;
            }
            holes += 1;
        }
    }
    assert!(holes > 50 && shadowed > 10 && lit > 20 && mask_hits > 50, "{holes} {shadowed} {lit} {mask_hits}");
}

#[test]
fn unlit_is_base_color_times_texture_only() {
    let mut m = Material::unlit("flat", Vec3::new(0.2, 0.4, 0.8));
    m.emissive = Vec3::ONE; // not added
    let mut s = scene(vec![m], vec![Lightsource { ambient: Vec3::ONE, ..light(Vec3::new(0.0, 0.0, 3.0)) }]);
    quad(&mut s, 1.0, 0.5, 0);
    let px = center(&s, Vec3::ZERO);
    assert_eq!(&px[..3], &[0.2, 0.4, 0.8]);
    // A texture and COLOR_0 multiply it (raw decode keeps 51/255 = 0.2).
    s.textures
        .push(Texture { name: "t".into(), width: 1, height: 1, texels: vec![[51, 255, 255]], alpha: vec![] }.into());
    s.materials[0].texture = Some(TextureRef { texture: 0, sampler: Sampler::default(), transform: Affine2::IDENTITY });
    s.triangles.colors = vec![[Vec3::new(1.0, 0.5, 1.0); 3]; 2];
    let s = Scene::try_new(s).unwrap();
    let settings = RenderSettings {
        width: 1,
        height: 1,
        texture_decode: strahl_shade::TextureDecode::Raw,
        ..RenderSettings::default()
    };
    let px = render_film(&s, &settings).pixels[0];
    close(px[0], 0.2 * 0.2);
    close(px[1], 0.4 * 0.5);
    close(px[2], 0.8);
}

#[test]
fn specular_glossiness_render() {
    let (b, f0) = (Vec3::new(0.6, 0.3, 0.1), Vec3::new(0.2, 0.5, 0.1));
    let m = Material::from_specular_glossiness("sg", b, f0, 0.5);
    let mut s = scene(vec![m.clone()], vec![light(Vec3::new(0.0, 0.0, 3.0))]);
    quad(&mut s, 1.0, 0.5, 0);
    // Head on, l = a = n, so r·a = 1: I = f_att (diffuse + specular).
    let want = (m.diffuse + m.specular) / 4.0;
    let px = center(&s, Vec3::ZERO);
    for c in 0..3 {
        close(px[c], want[c]);
    }
    close(m.diffuse.x, 0.6 * 0.5 / std::f32::consts::PI);
}
