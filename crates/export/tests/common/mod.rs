//! What the writer tests share: scenes built by hand, one export, and
//! readers for the numbers in the written text (so that a test compares
//! values, not the formatting of a zero's sign).
#![allow(dead_code)]
use glam::{Affine2, Affine3A, Vec2, Vec3};
use strahl_export::{ExportError, ExportOptions, ExportedFiles, Target, export};
use strahl_scene::{
    Camera, LightKind, Lightsource, Material, Projection, RenderSettings, Sampler, Scene, SceneParts, Texture,
    TextureRef,
};

/// A camera transform at `eye` whose −Z looks at `target`, +Y up.
pub fn look_from(eye: Vec3, target: Vec3) -> Affine3A {
    let z = (eye - target).normalize();
    let x = Vec3::Y.cross(z).normalize();
    let y = z.cross(x);
    Affine3A::from_cols(x.into(), y.into(), z.into(), eye.into())
}

pub fn perspective(world_from_camera: Affine3A, yfov: f32) -> Camera {
    Camera {
        name: "cam".into(),
        world_from_camera,
        projection: Projection::Perspective { yfov, aspect_ratio: None },
        automatic: false,
    }
}

/// A 2 × 2 quad in the plane z = `z` facing +Z, uvs (0,0) top-left to
/// (1,1) bottom-right: two triangles of `material`.
pub fn quad(parts: &mut SceneParts, z: f32, material: u32) {
    let p = |x: f32, y: f32| Vec3::new(x, y, z);
    let uv = |x: f32, y: f32| Vec2::new((x + 1.0) / 2.0, (1.0 - y) / 2.0);
    for tri in [[(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0)], [(-1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]] {
        parts.triangles.positions.push(tri.map(|(x, y)| p(x, y)));
        parts.triangles.normals.push([Vec3::Z; 3]);
        parts.triangles.base_uvs.push(tri.map(|(x, y)| uv(x, y)));
        parts.triangles.material_ids.push(material);
    }
}

pub fn light(kind: LightKind, diffuse: Vec3, (c0, c1, c2): (f32, f32, f32)) -> Lightsource {
    Lightsource {
        name: "l".into(),
        kind,
        ambient: Vec3::ZERO,
        diffuse,
        specular: Vec3::ZERO,
        const_att: c0,
        lin_att: c1,
        quad_att: c2,
        range: None,
    }
}

pub fn matte(diffuse: Vec3) -> Material {
    Material::phong_values("m", Vec3::ZERO, diffuse, Vec3::ZERO, 1.0)
}

/// A 2 × 2 texture, read with `sampler` and no transform.
pub fn texture_2x2() -> Texture {
    Texture {
        name: "checker".into(),
        width: 2,
        height: 2,
        texels: vec![[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]],
        alpha: Vec::new(),
    }
}

pub fn texture_ref(sampler: Sampler) -> TextureRef {
    TextureRef { texture: 0, sampler, transform: Affine2::IDENTITY }
}

/// One quad of `materials[0]` at z = 0, seen from (0, 0, 5).
pub fn parts(materials: Vec<Material>, lights: Vec<Lightsource>) -> SceneParts {
    let mut parts = SceneParts {
        materials,
        lights,
        cameras: vec![perspective(Affine3A::from_translation(Vec3::new(0.0, 0.0, 5.0)), 0.5)],
        ..SceneParts::default()
    };
    quad(&mut parts, 0.0, 0);
    parts
}

pub fn settings(width: u32, height: u32, spp: u32) -> RenderSettings {
    RenderSettings { width, height, spp, ..RenderSettings::default() }
}

pub fn run(
    parts: SceneParts,
    target: Target,
    settings: RenderSettings,
    strict: bool,
) -> Result<ExportedFiles, ExportError> {
    let scene = Scene::try_new(parts).expect("a consistent scene");
    export(&scene, &ExportOptions { target, settings, name: "out".into(), strict })
}

pub fn ok(parts: SceneParts, target: Target, settings: RenderSettings) -> ExportedFiles {
    run(parts, target, settings, false).expect("the export succeeds")
}

/// The bytes of the file `name`.
pub fn bytes<'a>(files: &'a ExportedFiles, name: &str) -> &'a [u8] {
    let names: Vec<_> = files.files.iter().map(|f| f.name.as_str()).collect();
    &files.files.iter().find(|f| f.name == name).unwrap_or_else(|| panic!("no {name} in {names:?}")).bytes
}

pub fn text<'a>(files: &'a ExportedFiles, name: &str) -> &'a str {
    std::str::from_utf8(bytes(files, name)).expect("a text file")
}

/// The numbers in `s`, separated by anything that is not part of a number.
pub fn numbers(s: &str) -> Vec<f64> {
    s.split(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .filter(|w| !w.is_empty())
        .map(|w| w.parse().unwrap_or_else(|_| panic!("{w:?} in {s:?} is not a number")))
        .collect()
}

/// The rest of the first line of `text` that contains `key`, after it.
pub fn after<'a>(text: &'a str, key: &str) -> &'a str {
    let at = text.find(key).unwrap_or_else(|| panic!("no {key:?} in:\n{text}"));
    let rest = &text[at + key.len()..];
    &rest[..rest.find('\n').unwrap_or(rest.len())]
}

/// POV-Ray's `<a, b, …>` right after `key`.
pub fn pov_vec(text: &str, key: &str) -> Vec<f64> {
    let rest = after(text, key).trim_start();
    assert!(rest.starts_with('<'), "{key:?} is followed by {rest:?}");
    numbers(&rest[..rest.find('>').expect("a closing >")])
}

/// The one number right after `key`.
pub fn scalar(text: &str, key: &str) -> f64 {
    let word = after(text, key).split_whitespace().next().unwrap_or("");
    word.parse().unwrap_or_else(|_| panic!("{key:?} is followed by {word:?}"))
}

/// The `value` of Mitsuba's `name="{name}"` element in `xml`.
pub fn attr<'a>(xml: &'a str, name: &str) -> &'a str {
    let rest = after(xml, &format!("name=\"{name}\" value=\""));
    &rest[..rest.find('"').expect("a closing quote")]
}

pub fn close(got: f64, want: f64, tolerance: f64) {
    assert!((got - want).abs() <= tolerance * (1.0 + want.abs()), "got {got}, want {want}");
}

pub fn close_all(got: &[f64], want: &[f64], tolerance: f64) {
    assert_eq!(got.len(), want.len(), "got {got:?}, want {want:?}");
    for (&g, &w) in got.iter().zip(want) {
        assert!((g - w).abs() <= tolerance * (1.0 + w.abs()), "got {got:?}, want {want:?}");
    }
}

pub fn v3(v: Vec3) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}
