//! The POV-Ray writer without POV-Ray: scenes built by hand, the written
//! text read back and compared with the mapping of `povray/mod.rs`'s docs.
mod common;

use common::*;
use glam::{Affine3A, Vec3};
use strahl_export::{ExportError, Target};
use strahl_scene::{Filter, LightKind, Material, Sampler, Wrap};

const POV: Target = Target::PovRay;

#[test]
fn files_are_named_after_the_stem_and_the_main_file_is_last() {
    let out = ok(parts(vec![matte(Vec3::ONE)], vec![]), POV, settings(4, 3, 1));
    let names: Vec<_> = out.files.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["out.inc", "out.ini", "out.pov"]);
    assert!(text(&out, "out.pov").contains("#include \"out.inc\""));
}

#[test]
fn camera_vectors_span_the_field_of_view() {
    let (eye, target, yfov) = (Vec3::new(3.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), 0.7f32);
    let mut p = parts(vec![matte(Vec3::ONE)], vec![]);
    p.cameras = vec![perspective(look_from(eye, target), yfov)];
    let pov = ok(p, POV, settings(40, 20, 1)).files.pop().unwrap();
    let pov = String::from_utf8(pov.bytes).unwrap();
    let camera = after(&pov, "camera {");
    assert!(camera.contains("perspective"), "{camera}");
    close_all(&pov_vec(camera, "location"), &v3(eye), 1e-6);
    // direction is the unit view direction; up and right are 2·tan(yfov/2)
    // long (right × W/H) along the camera's y and x.
    let t = (0.5 * yfov as f64).tan();
    let forward = (target - eye).normalize();
    let right = Vec3::Y.cross(-forward).normalize();
    let up = (-forward).cross(right);
    close_all(&pov_vec(camera, "direction"), &v3(forward), 1e-6);
    let scale = |v: Vec3, s: f64| v3(v).map(|c| c * s);
    close_all(&pov_vec(camera, "up"), &scale(up, 2.0 * t), 1e-6);
    close_all(&pov_vec(camera, "right"), &scale(right, 2.0 * t * 2.0), 1e-6);
}

/// POV-Ray's fade: colour × 2 / (1 + (d/D)^p), D and p as written.
fn pov_factor(light: &str, d: f64) -> f64 {
    let color = pov_vec(light, "color rgb")[0];
    let (fade_d, fade_p) = (scalar(light, "fade_distance"), scalar(light, "fade_power"));
    color * 2.0 / (1.0 + (d / fade_d).powf(fade_p))
}

#[test]
fn point_light_falls_off_as_one_over_quad_att_d_squared() {
    let (position, i_d, c2) = (Vec3::new(1.0, 2.0, 3.0), 0.8, 0.5);
    let l = light(LightKind::Point { position }, Vec3::splat(i_d), (0.0, 0.0, c2));
    let out = ok(parts(vec![matte(Vec3::ONE)], vec![l]), POV, settings(4, 3, 1));
    let pov = text(&out, "out.pov");
    let light = after(pov, "light_source {");
    close_all(&numbers(&light[..light.find('>').unwrap()]), &v3(position), 1e-6);
    assert_eq!(scalar(light, "fade_power"), 2.0);
    for d in [0.5, 2.0, 7.0] {
        close(pov_factor(light, d), i_d as f64 / (c2 as f64 * d * d), 1e-5);
    }
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
}

#[test]
fn constant_and_linear_attenuation_is_one_over_c0_plus_c1_d() {
    let l = light(LightKind::Point { position: Vec3::Z }, Vec3::ONE, (2.0, 0.5, 0.0));
    let out = ok(parts(vec![matte(Vec3::ONE)], vec![l]), POV, settings(4, 3, 1));
    let light = after(text(&out, "out.pov"), "light_source {");
    assert_eq!(scalar(light, "fade_power"), 1.0);
    for d in [0.5, 4.0] {
        close(pov_factor(light, d), 1.0 / (2.0 + 0.5 * d), 1e-9);
    }
}

#[test]
fn directional_light_is_parallel_along_its_direction_divided_by_const_att() {
    let direction = Vec3::new(1.0, -2.0, -0.5).normalize();
    let l = light(LightKind::Directional { direction }, Vec3::new(0.4, 0.6, 1.0), (2.0, 0.0, 0.0));
    let out = ok(parts(vec![matte(Vec3::ONE)], vec![l]), POV, settings(4, 3, 1));
    let light = after(text(&out, "out.pov"), "light_source {");
    assert!(light.contains(" parallel point_at "), "{light}");
    assert!(!light.contains("fade_distance"), "{light}");
    close_all(&pov_vec(light, "color rgb"), &[0.2, 0.3, 0.5], 1e-6);
    let location = numbers(&light[..light.find('>').unwrap()]);
    let point_at = pov_vec(light, "point_at");
    let along: Vec<f64> = (0..3).map(|k| point_at[k] - location[k]).collect();
    let length = along.iter().map(|c| c * c).sum::<f64>().sqrt();
    close_all(&along.iter().map(|c| c / length).collect::<Vec<_>>(), &v3(direction), 1e-6);
    // The quad's bounds are centred at the origin: point_at is the centre.
    close_all(&point_at, &[0.0, 0.0, 0.0], 1e-9);
}

#[test]
fn directional_light_with_distance_attenuation_is_black() {
    let l = light(LightKind::Directional { direction: Vec3::NEG_Y }, Vec3::ONE, (0.0, 0.0, 1.0));
    let out = ok(parts(vec![matte(Vec3::ONE)], vec![l]), POV, settings(4, 3, 1));
    close_all(&pov_vec(after(text(&out, "out.pov"), "light_source {"), "color rgb"), &[0.0; 3], 0.0);
}

#[test]
fn spot_radius_and_falloff_are_the_cones_in_degrees() {
    let (position, direction) = (Vec3::new(0.0, 0.0, 4.0), Vec3::NEG_Z);
    let (inner, outer) = (0.2f32, 0.45f32);
    let kind = LightKind::Spot { position, direction, inner_cone: inner, outer_cone: outer };
    let out = ok(parts(vec![matte(Vec3::ONE)], vec![light(kind, Vec3::ONE, (1.0, 0.0, 0.0))]), POV, settings(4, 3, 1));
    let light = after(text(&out, "out.pov"), "light_source {");
    assert!(light.contains(" spotlight "), "{light}");
    close(scalar(light, "radius"), (inner as f64).to_degrees(), 1e-6);
    close(scalar(light, "falloff"), (outer as f64).to_degrees(), 1e-6);
    assert_eq!(scalar(light, "tightness"), 0.0);
    close_all(&pov_vec(light, "point_at"), &v3(position + direction), 1e-6);
    // POV-Ray's ramp between the cones is not KHR's t²: said so.
    assert!(out.warnings.iter().any(|w| w.what.contains("spot cone falloff")), "{:?}", out.warnings);
}

/// The numbers of `#declare Strahl_material_{index}`'s finish.
fn finish(pov: &str, index: usize) -> String {
    let declare = pov.find(&format!("#declare Strahl_material_{index} =")).expect("the material is declared");
    let rest = &pov[declare..];
    after(rest, "finish {").to_owned()
}

#[test]
fn phong_material_becomes_pigment_and_finish() {
    let (ambient, diffuse, specular, shininess) =
        (Vec3::new(0.05, 0.1, 0.2), Vec3::new(0.2, 0.4, 0.8), Vec3::splat(0.5), 32.0);
    let m = Material::phong_values("shiny", ambient, diffuse, specular, shininess);
    let mut l = light(LightKind::Point { position: Vec3::Z * 3.0 }, Vec3::ONE, (0.0, 0.0, 1.0));
    l.specular = Vec3::ONE;
    l.ambient = Vec3::splat(0.25);
    let mut s = settings(4, 3, 1);
    s.ambient = Vec3::splat(0.5);
    let out = ok(parts(vec![m], vec![l]), POV, s);
    let pov = text(&out, "out.pov");
    // ambient_light = global ambient + Σ I_a.
    close_all(&pov_vec(pov, "ambient_light rgb"), &[0.75; 3], 1e-6);
    // pigment = O_d / max(O_d), diffuse = max(O_d), ambient = O_a / pigment,
    // phong = max(O_s), phong_size = shininess.
    let declare = after(pov, "#declare Strahl_material_0 =");
    assert!(declare.contains("\"shiny\""), "{declare}");
    let body = &pov[pov.find("#declare Strahl_material_0").unwrap()..];
    close_all(&pov_vec(body, "pigment { rgb"), &[0.25, 0.5, 1.0], 1e-6);
    let finish = finish(pov, 0);
    close_all(&pov_vec(&finish, "ambient rgb"), &[0.2, 0.2, 0.2], 1e-6);
    close_all(&pov_vec(&finish, "emission rgb"), &[0.0; 3], 0.0);
    close(scalar(&finish, "diffuse"), 0.8, 1e-6);
    close(scalar(&finish, "phong"), 0.5, 1e-6);
    close(scalar(&finish, "phong_size"), 32.0, 1e-6);
    assert!(text(&out, "out.inc").contains("texture { Strahl_material_0 }"));
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
}

#[test]
fn specular_without_a_specular_light_is_no_phong() {
    let m = Material::phong_values("m", Vec3::ZERO, Vec3::ONE, Vec3::splat(0.7), 10.0);
    let l = light(LightKind::Point { position: Vec3::Z }, Vec3::ONE, (0.0, 0.0, 1.0));
    let out = ok(parts(vec![m], vec![l]), POV, settings(4, 3, 1));
    assert_eq!(scalar(&finish(text(&out, "out.pov"), 0), "phong"), 0.0);
}

#[test]
fn textured_material_reads_its_baked_image_with_flipped_v() {
    for (filter, interpolate) in [(Filter::Linear, true), (Filter::Nearest, false)] {
        let mut m = matte(Vec3::splat(0.5));
        m.texture = Some(texture_ref(Sampler { wrap_s: Wrap::Repeat, wrap_t: Wrap::Repeat, mag_filter: filter }));
        let mut p = parts(vec![m], vec![]);
        p.textures = vec![texture_2x2().into()];
        let out = ok(p, POV, settings(4, 3, 1));
        let names: Vec<_> = out.files.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["out_tex0.exr", "out.inc", "out.ini", "out.pov"]);
        assert_eq!(&bytes(&out, "out_tex0.exr")[..4], &[0x76, 0x2f, 0x31, 0x01], "an OpenEXR file");
        let pov = text(&out, "out.pov");
        let map = after(pov, "image_map {");
        assert!(map.contains("exr \"out_tex0.exr\""), "{map}");
        assert_eq!(map.contains("interpolate 2"), interpolate, "{map}");
        let inc = text(&out, "out.inc");
        assert!(inc.contains("  uv_mapping\n"), "{inc}");
        // The quad's first corner (−1, −1) has uv (0, 1): POV-Ray's (0, 0).
        let uvs = after(inc, "uv_vectors {");
        assert_eq!(numbers(uvs), [6.0]);
        let first = &inc[inc.find("uv_vectors").unwrap()..];
        close_all(&pov_vec(first.split_once('\n').unwrap().1, ""), &[0.0, 0.0], 0.0);
    }
}

#[test]
fn one_mesh2_per_material_with_its_own_triangles() {
    let mut p = parts(vec![matte(Vec3::ONE), matte(Vec3::splat(0.5))], vec![]);
    quad(&mut p, -1.0, 1);
    // A third triangle of material 1, and a degenerate one that is left out.
    p.triangles.positions.push([Vec3::ZERO, Vec3::X, Vec3::Y]);
    p.triangles.normals.push([Vec3::Z; 3]);
    p.triangles.base_uvs.push(Default::default());
    p.triangles.material_ids.push(1);
    p.triangles.positions.push([Vec3::ZERO; 3]);
    p.triangles.normals.push([Vec3::ZERO; 3]);
    p.triangles.base_uvs.push(Default::default());
    p.triangles.material_ids.push(0);
    let out = ok(p, POV, settings(4, 3, 1));
    let inc = text(&out, "out.inc");
    assert_eq!(inc.matches("mesh2 {").count(), 2, "{inc}");
    let second = &inc[inc.find("mesh2 { // material 1").expect("material 1's mesh")..];
    let first = &inc[..inc.find("mesh2 { // material 1").unwrap()];
    assert_eq!(numbers(after(first, "vertex_vectors {")), [6.0]);
    assert_eq!(numbers(after(first, "face_indices {")), [2.0]);
    assert_eq!(numbers(after(second, "vertex_vectors {")), [9.0]);
    assert_eq!(numbers(after(second, "normal_vectors {")), [9.0]);
    assert_eq!(numbers(after(second, "face_indices {")), [3.0]);
    assert!(second.contains("texture { Strahl_material_1 }"));
    assert!(!inc.contains("uv_vectors"), "no texture, no uvs");
    // The second quad's corner, world space.
    close_all(&pov_vec(second, "vertex_vectors { 9,\n   "), &[-1.0, -1.0, -1.0], 0.0);
}

#[test]
fn ini_sets_size_and_antialiasing_from_spp() {
    let ini = |spp| {
        let out = ok(parts(vec![matte(Vec3::ONE)], vec![]), POV, settings(40, 30, spp));
        text(&out, "out.ini").to_owned()
    };
    let one = ini(1);
    assert!(one.contains("Input_File_Name=out.pov\n") && one.contains("Output_File_Name=out.exr\n"), "{one}");
    assert!(one.contains("Width=40\nHeight=30\n"), "{one}");
    assert!(one.contains("Antialias=Off\n"), "{one}");
    // A grid of ⌈√spp⌉² samples.
    let ten = ini(10);
    assert!(ten.contains("Antialias=On\n") && ten.contains("Jitter=On\n"), "{ten}");
    assert_eq!(scalar(&ten, "Antialias_Depth="), 4.0);
}

#[test]
fn strict_turns_a_warning_into_an_error() {
    let mut s = settings(4, 3, 1);
    s.background = Vec3::new(0.1, 0.2, 0.3);
    let loose = run(parts(vec![matte(Vec3::ONE)], vec![]), POV, s.clone(), false).expect("approximated");
    assert!(loose.warnings.iter().any(|w| w.what.starts_with("background")), "{:?}", loose.warnings);
    assert!(text(&loose, "out.pov").contains("background { rgb <0.1, 0.2, 0.3> }"));
    match run(parts(vec![matte(Vec3::ONE)], vec![]), POV, s, true) {
        Err(ExportError::Strict { warnings }) => assert_eq!(warnings, loose.warnings),
        other => panic!("want ExportError::Strict, got {other:?}"),
    }
    // Nothing to approximate: strict passes.
    run(parts(vec![matte(Vec3::ONE)], vec![]), POV, settings(4, 3, 1), true).expect("nothing approximated");
}

#[test]
fn orthographic_camera_is_written_with_a_warning() {
    let mut p = parts(vec![matte(Vec3::ONE)], vec![]);
    p.cameras[0].world_from_camera = Affine3A::from_translation(Vec3::new(0.0, 0.0, 5.0));
    p.cameras[0].projection = strahl_scene::Projection::Orthographic { xmag: 2.0, ymag: 1.5 };
    let out = ok(p, POV, settings(4, 3, 1));
    let camera = after(text(&out, "out.pov"), "camera {");
    assert!(camera.contains("orthographic"), "{camera}");
    close_all(&pov_vec(camera, "right"), &[4.0, 0.0, 0.0], 0.0);
    close_all(&pov_vec(camera, "up"), &[0.0, 3.0, 0.0], 0.0);
    assert!(out.warnings.iter().any(|w| w.what == "orthographic camera"));
}
