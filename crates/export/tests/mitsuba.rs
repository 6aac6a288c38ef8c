//! The Mitsuba writer without Mitsuba: scenes built by hand, the written
//! XML and PLY read back and compared with the mapping of
//! `mitsuba/mod.rs`'s docs.
mod common;

use std::f64::consts::PI;

use common::*;
use glam::Vec3;
use strahl_export::{ExportError, Target};
use strahl_scene::{Filter, LightKind, Material, Sampler, Wrap};

const MI: Target = Target::Mitsuba;

/// The `<emitter type="{kind}">` element.
fn emitter<'a>(xml: &'a str, kind: &str) -> &'a str {
    let open = format!("<emitter type=\"{kind}\">");
    let start = xml.find(&open).unwrap_or_else(|| panic!("no {open} in:\n{xml}"));
    let len = xml[start..].find("</emitter>").expect("a closed emitter");
    &xml[start..start + len]
}

#[test]
fn files_are_the_mesh_then_the_main_file() {
    let out = ok(parts(vec![matte(Vec3::splat(0.2))], vec![]), MI, settings(4, 3, 1));
    let names: Vec<_> = out.files.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["out_mesh0.ply", "out.xml"]);
}

#[test]
fn sensor_has_the_fov_and_to_world_mirrored_in_x_and_z() {
    let (eye, target, yfov) = (Vec3::new(3.0, 2.0, 5.0), Vec3::new(0.0, 0.5, 0.0), 0.7f32);
    let mut p = parts(vec![matte(Vec3::splat(0.2))], vec![]);
    p.cameras = vec![perspective(look_from(eye, target), yfov)];
    let out = ok(p, MI, settings(40, 20, 1));
    let xml = text(&out, "out.xml");
    assert!(xml.contains("<sensor type=\"perspective\">"));
    assert_eq!(attr(xml, "fov_axis"), "y");
    close(attr(xml, "fov").parse().unwrap(), (yfov as f64).to_degrees(), 1e-9);
    // Columns: −x (Mitsuba's +X is the image's left), y, the view direction
    // (Mitsuba looks down +Z), the eye; row-major in the text.
    let forward = (target - eye).normalize();
    let right = Vec3::Y.cross(-forward).normalize();
    let up = (-forward).cross(right);
    let matrix = after(xml, "<matrix value=\"");
    let matrix = numbers(&matrix[..matrix.find('"').unwrap()]);
    assert_eq!(matrix.len(), 16, "{matrix:?}");
    let column = |k: usize| [matrix[k], matrix[4 + k], matrix[8 + k]];
    close_all(&column(0), &v3(-right), 1e-6);
    close_all(&column(1), &v3(up), 1e-6);
    close_all(&column(2), &v3(forward), 1e-6);
    close_all(&column(3), &v3(eye), 1e-6);
    close_all(&matrix[12..], &[0.0, 0.0, 0.0, 1.0], 0.0);
    assert_eq!(attr(xml, "width"), "40");
    assert_eq!(attr(xml, "height"), "20");
}

#[test]
fn sampler_is_stratified_jittered_only_above_one_spp() {
    for (spp, jitter) in [(1, "false"), (16, "true")] {
        let out = ok(parts(vec![matte(Vec3::splat(0.2))], vec![]), MI, settings(4, 3, spp));
        let xml = text(&out, "out.xml");
        assert!(xml.contains("<sampler type=\"stratified\">"), "{xml}");
        assert_eq!(attr(xml, "sample_count"), spp.to_string());
        assert_eq!(attr(xml, "jitter"), jitter);
    }
}

#[test]
fn point_light_intensity_is_diffuse_over_quad_att() {
    let (position, c2) = (Vec3::new(1.0, 2.0, 3.0), 0.5);
    let l = light(LightKind::Point { position }, Vec3::new(0.2, 0.4, 0.8), (0.0, 0.0, c2));
    let out = ok(parts(vec![matte(Vec3::splat(0.2))], vec![l]), MI, settings(4, 3, 1));
    let point = emitter(text(&out, "out.xml"), "point");
    close_all(&numbers(attr(point, "position")), &v3(position), 0.0);
    // Mitsuba's point light gives intensity / d²: I_d / (c2·d²) needs I_d / c2.
    close_all(&numbers(attr(point, "intensity")), &[0.4, 0.8, 1.6], 1e-6);
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
}

#[test]
fn point_light_with_other_attenuation_is_approximated_with_a_warning() {
    let l = light(LightKind::Point { position: Vec3::Z }, Vec3::ONE, (1.0, 0.0, 0.25));
    let out = ok(parts(vec![matte(Vec3::splat(0.2))], vec![l]), MI, settings(4, 3, 1));
    close_all(&numbers(attr(emitter(text(&out, "out.xml"), "point"), "intensity")), &[4.0; 3], 1e-6);
    assert!(out.warnings.iter().any(|w| w.what.contains("attenuation")), "{:?}", out.warnings);
}

#[test]
fn directional_light_irradiance_is_diffuse_over_const_att() {
    let direction = Vec3::new(1.0, -2.0, -0.5).normalize();
    let l = light(LightKind::Directional { direction }, Vec3::new(0.4, 0.6, 1.0), (2.0, 0.0, 0.0));
    let out = ok(parts(vec![matte(Vec3::splat(0.2))], vec![l]), MI, settings(4, 3, 1));
    let directional = emitter(text(&out, "out.xml"), "directional");
    close_all(&numbers(attr(directional, "direction")), &v3(direction), 1e-6);
    close_all(&numbers(attr(directional, "irradiance")), &[0.2, 0.3, 0.5], 1e-6);
}

#[test]
fn spot_projects_its_falloff_texture_through_the_outer_cone() {
    let (position, direction) = (Vec3::new(0.0, 1.0, 4.0), Vec3::NEG_Z);
    let outer = 0.45f32;
    let kind = LightKind::Spot { position, direction, inner_cone: 0.2, outer_cone: outer };
    let out =
        ok(parts(vec![matte(Vec3::splat(0.2))], vec![light(kind, Vec3::ONE, (0.0, 0.0, 1.0))]), MI, settings(4, 3, 1));
    let names: Vec<_> = out.files.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["out_spot0.exr", "out_mesh0.ply", "out.xml"]);
    assert_eq!(&bytes(&out, "out_spot0.exr")[..4], &[0x76, 0x2f, 0x31, 0x01], "an OpenEXR file");
    let spot = emitter(text(&out, "out.xml"), "spot");
    assert_eq!(attr(spot, "filename"), "out_spot0.exr");
    close(attr(spot, "cutoff_angle").parse().unwrap(), (outer as f64).to_degrees(), 1e-9);
    let lookat = after(spot, "<lookat ");
    let origin = &lookat[lookat.find("origin=\"").unwrap() + 8..];
    close_all(&numbers(&origin[..origin.find('"').unwrap()]), &v3(position), 0.0);
    let target = &lookat[lookat.find("target=\"").unwrap() + 8..];
    close_all(&numbers(&target[..target.find('"').unwrap()]), &v3(position + direction), 0.0);
}

#[test]
fn diffuse_reflectance_is_pi_times_o_d() {
    let m = Material::phong_values("grey", Vec3::ZERO, Vec3::new(0.1, 0.2, 0.3), Vec3::ZERO, 1.0);
    let out = ok(parts(vec![m], vec![]), MI, settings(4, 3, 1));
    let xml = text(&out, "out.xml");
    assert!(xml.contains("<bsdf type=\"twosided\" id=\"material0\">"), "{xml}");
    assert!(xml.contains("<bsdf type=\"diffuse\">"), "{xml}");
    close_all(&numbers(attr(xml, "reflectance")), &[0.1 * PI, 0.2 * PI, 0.3 * PI], 1e-6);
}

#[test]
fn reflectance_above_one_is_a_one_texel_bitmap() {
    // π · 0.5 > 1: Mitsuba refuses it as rgb.
    let out = ok(parts(vec![matte(Vec3::splat(0.5))], vec![]), MI, settings(4, 3, 1));
    let xml = text(&out, "out.xml");
    assert!(xml.contains("<texture type=\"bitmap\" name=\"reflectance\">"), "{xml}");
    assert_eq!(attr(xml, "filename"), "out_tex0.exr");
    assert_eq!(&bytes(&out, "out_tex0.exr")[..4], &[0x76, 0x2f, 0x31, 0x01]);
}

#[test]
fn textured_material_reads_its_bitmap_with_the_samplers_wrap_and_filter() {
    for (wrap, filter, want_wrap, want_filter) in
        [(Wrap::Repeat, Filter::Linear, "repeat", "bilinear"), (Wrap::ClampToEdge, Filter::Nearest, "clamp", "nearest")]
    {
        let mut m = matte(Vec3::splat(0.2));
        m.texture = Some(texture_ref(Sampler { wrap_s: wrap, wrap_t: wrap, mag_filter: filter }));
        let mut p = parts(vec![m], vec![]);
        p.textures = vec![texture_2x2().into()];
        let out = ok(p, MI, settings(4, 3, 1));
        let names: Vec<_> = out.files.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["out_tex0.exr", "out_mesh0.ply", "out.xml"]);
        let xml = text(&out, "out.xml");
        assert_eq!(attr(xml, "filename"), "out_tex0.exr");
        assert_eq!(attr(xml, "raw"), "true");
        assert_eq!(attr(xml, "filter_type"), want_filter);
        assert_eq!(attr(xml, "wrap_mode"), want_wrap);
        // A textured mesh carries its uvs.
        let ply = bytes(&out, "out_mesh0.ply");
        let header = String::from_utf8_lossy(&ply[..ply.windows(10).position(|w| w == b"end_header").unwrap()]);
        assert!(header.contains("property float u\nproperty float v\n"), "{header}");
    }
}

/// The PLY header of `name` and the byte count after it.
fn ply_header(out: &strahl_export::ExportedFiles, name: &str) -> (String, usize) {
    let ply = bytes(out, name);
    let end = ply.windows(11).position(|w| w == b"end_header\n").expect("a PLY header") + 11;
    (String::from_utf8(ply[..end].to_vec()).unwrap(), ply.len() - end)
}

#[test]
fn one_ply_per_material_with_its_triangle_count() {
    let mut p = parts(vec![matte(Vec3::splat(0.2)), matte(Vec3::splat(0.1))], vec![]);
    quad(&mut p, -1.0, 1);
    p.triangles.positions.push([Vec3::ZERO, Vec3::X, Vec3::Y]);
    p.triangles.normals.push([Vec3::Z; 3]);
    p.triangles.base_uvs.push(Default::default());
    p.triangles.material_ids.push(1);
    let out = ok(p, MI, settings(4, 3, 1));
    for (name, triangles) in [("out_mesh0.ply", 2), ("out_mesh1.ply", 3)] {
        let (header, body) = ply_header(&out, name);
        assert!(header.starts_with("ply\nformat binary_little_endian 1.0\n"), "{header}");
        assert!(header.contains(&format!("element vertex {}\n", 3 * triangles)), "{header}");
        assert!(header.contains(&format!("element face {triangles}\n")), "{header}");
        assert!(!header.contains("property float u"), "no texture, no uvs: {header}");
        // Per vertex six float32; per face a count byte and three int32.
        assert_eq!(body, 3 * triangles * 6 * 4 + triangles * 13);
    }
    let xml = text(&out, "out.xml");
    for m in 0..2 {
        let shape = &xml[xml.find(&format!("value=\"out_mesh{m}.ply\"")).expect("the shape")..];
        assert!(shape[..shape.find("</shape>").unwrap()].contains(&format!("<ref id=\"material{m}\"/>")));
    }
}

#[test]
fn strict_turns_a_warning_into_an_error() {
    let mut l = light(LightKind::Point { position: Vec3::Z }, Vec3::ONE, (0.0, 0.0, 1.0));
    l.range = Some(3.0);
    let scene = || parts(vec![matte(Vec3::splat(0.2))], vec![l.clone()]);
    let loose = run(scene(), MI, settings(4, 3, 1), false).expect("approximated");
    assert!(loose.warnings.iter().any(|w| w.what.ends_with(": range")), "{:?}", loose.warnings);
    match run(scene(), MI, settings(4, 3, 1), true) {
        Err(ExportError::Strict { warnings }) => assert_eq!(warnings, loose.warnings),
        other => panic!("want ExportError::Strict, got {other:?}"),
    }
    let mut clean = l.clone();
    clean.range = None;
    run(parts(vec![matte(Vec3::splat(0.2))], vec![clean]), MI, settings(4, 3, 1), true).expect("nothing approximated");
}

#[test]
fn a_name_with_a_separator_is_refused() {
    let scene = strahl_scene::Scene::try_new(parts(vec![matte(Vec3::ONE)], vec![])).unwrap();
    let options =
        strahl_export::ExportOptions { target: MI, settings: settings(4, 3, 1), name: "a/b".into(), strict: false };
    assert!(matches!(strahl_export::export(&scene, &options), Err(ExportError::BadName(n)) if n == "a/b"));
}
