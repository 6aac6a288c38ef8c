//! POV-Ray 3.7: NAME.pov (settings, camera, lights, materials), NAME.inc
//! (the meshes, world space), NAME_texM.exr (textures), NAME.ini (size,
//! sampling, EXR output). `povray NAME.ini` in the directory renders it.
//!
//! How the contract's terms become POV-Ray's (checked by real renders in
//! tests/export.rs):
//! * ambient: POV-Ray computes pigment × finish.ambient × `ambient_light`,
//!   so `ambient_light` = the global ambient + Σ lights' I_a and
//!   finish.ambient = O_a / pigment;
//! * diffuse: pigment × finish.diffuse (one number) × light colour × n·l, so
//!   pigment = O_d / max(O_d), diffuse = max(O_d), brilliance 1;
//! * specular: finish.phong (one number, not multiplied by the pigment) ×
//!   light colour × max(0, r·a)^phong_size: exact for grey O_s and I_s = I_d;
//! * attenuation: fade_distance / fade_power ([`crate::pov_fade`]);
//! * textures: an EXR image map of texel × pigment, uv_mapping with
//!   (s, t) → (s, 1 − t) because POV-Ray's v runs up.
use std::fmt::Write as _;

use glam::{DVec3, Vec2, Vec3};
use strahl_scene::{Filter, LightKind, Material, Projection};

use crate::numbers::{num, num64, pov2, pov3, quoted_name};
use crate::scene_view::SceneView;
use crate::texture_bake::{self, Unroll};
use crate::warnings::Warnings;
use crate::{ExportError, ExportOptions, ExportedFile, ExportedFiles, pov_fade};

pub fn write(view: &SceneView, options: &ExportOptions) -> Result<ExportedFiles, ExportError> {
    let mut warnings = Warnings::default();
    let mut files = Vec::new();
    let name = &options.name;
    let settings = &options.settings;
    let (lo, hi) = view.bounds();
    let size = (hi - lo).length().max(1e-6);
    let any_specular_light = view.lights().iter().any(|l| l.specular.max_element() > 0.0);

    let mut pov = String::new();
    let _ = writeln!(
        pov,
        "// Written by strahl export for POV-Ray 3.7: render with `povray {name}.ini` in this directory."
    );
    let _ = writeln!(pov, "#version 3.7;");
    let ambient_light = settings.ambient + view.lights().iter().map(|l| l.ambient).sum::<Vec3>();
    let _ = writeln!(pov, "global_settings {{ assumed_gamma 1.0 ambient_light rgb {} }}", pov3(ambient_light));
    // A black background with transmit 1 gives alpha 0 where a ray hits
    // nothing, as strahl's EXR; POV-Ray premultiplies, so a coloured one must
    // stay opaque to keep its colour.
    let b = settings.background;
    if b.max_element() > 0.0 {
        warnings.add(
            format!("background {}", pov3(b)),
            "POV-Ray writes a coloured background with alpha 1 (strahl: 0); colour kept",
        );
        let _ = writeln!(pov, "background {{ rgb {} }}", pov3(b));
    } else {
        let _ = writeln!(pov, "background {{ rgbt <0, 0, 0, 1> }}");
    }
    write_camera(&mut pov, view, settings.width, settings.height, &mut warnings);

    for (i, light) in view.lights().iter().enumerate() {
        let label = light_label(i, &light.name);
        if light.range.is_some() {
            warnings.add(
                format!("{label}: range {}", num(light.range.unwrap_or(0.0))),
                "POV-Ray has no range window; written without it (lit beyond the range)",
            );
        }
        if light.specular != light.diffuse && any_specular_light {
            warnings.add(
                format!("{label}: specular {} differs from diffuse {}", pov3(light.specular), pov3(light.diffuse)),
                "a POV-Ray light has one colour; the highlight uses the diffuse colour",
            );
        }
        if light.diffuse.max_element() <= 0.0 && light.specular.max_element() <= 0.0 {
            continue; // ambient only: already in ambient_light
        }
        let fade = pov_fade(light.const_att, light.lin_att, light.quad_att, size);
        if !fade.exact {
            warnings.add(
                format!(
                    "{label}: attenuation with both linAtt {} and quadAtt {}",
                    num(light.lin_att),
                    num(light.quad_att)
                ),
                "POV-Ray's fade has one power; written as constAtt + quadAtt·d² (linAtt dropped)",
            );
        }
        let mut color = light.diffuse.as_dvec3() * fade.color_scale;
        // POV-Ray wants the location and colour first, then the modifiers.
        let (location, modifiers) = match light.kind {
            LightKind::Point { position } => (pov3(position), String::new()),
            LightKind::Spot { position, direction, inner_cone, outer_cone } => {
                if inner_cone != outer_cone {
                    warnings.add(
                        format!("{label}: spot cone falloff"),
                        "POV-Ray's spotlight ramps by 3t² − 2t³ between radius and falloff, not KHR's t²; written with radius = inner cone, falloff = outer cone",
                    );
                }
                let m = format!(
                    " spotlight point_at {} radius {} falloff {} tightness 0",
                    pov3(position + direction),
                    num64((inner_cone as f64).to_degrees()),
                    num64((outer_cone as f64).to_degrees())
                );
                (pov3(position), m)
            }
            LightKind::Directional { direction } => {
                if light.lin_att > 0.0 || light.quad_att > 0.0 {
                    color = DVec3::ZERO; // f_att(∞) = 0
                }
                // A parallel light still has a location: far enough that every
                // surface is in front of it, in f64 so that point_at − location
                // is the direction to f32 precision.
                let centre = ((lo + hi) * 0.5).as_dvec3();
                let far = centre - direction.as_dvec3() * (1000.0 * size as f64);
                let v = |d: DVec3| format!("<{}, {}, {}>", num64(d.x), num64(d.y), num64(d.z));
                (v(far), format!(" parallel point_at {}", v(centre)))
            }
        };
        let _ = write!(
            pov,
            "light_source {{ {location} color rgb <{}, {}, {}>{modifiers}",
            num64(color.x),
            num64(color.y),
            num64(color.z)
        );
        if let (Some((d, p)), false) = (fade.fade, matches!(light.kind, LightKind::Directional { .. })) {
            let _ = write!(pov, " fade_distance {} fade_power {}", num64(d), num64(p));
        }
        let _ = writeln!(pov, " }}");
    }

    // Materials.
    let groups = view.groups();
    let mut unrolls = vec![Unroll::default(); view.materials().len()];
    for group in &groups {
        let m = &view.materials()[group.material];
        let label = format!("material {} \"{}\"", group.material, quoted_name(&m.name));
        warnings.material_model(&label, m);
        if group.triangles.iter().any(|&t| view.has_vertex_colors(t)) {
            warnings
                .add(format!("{label}: COLOR_0 vertex colours"), "not written (the material's own colours are used)");
        }
        let (texture_file, unroll) = match &m.texture {
            Some(tex_ref) => {
                let texture = view.texture(tex_ref.texture);
                let coords: Vec<Vec2> = group
                    .triangles
                    .iter()
                    .flat_map(|&t| view.triangle(t).uv.map(|uv| tex_ref.transform_uv(uv)))
                    .collect();
                // POV-Ray image maps only repeat: every other wrap is unrolled.
                let (unroll, too_long) =
                    texture_bake::unroll_all(tex_ref.sampler, (texture.width, texture.height), &coords);
                for (axis, failed) in ["s", "t"].into_iter().zip(too_long) {
                    if failed {
                        warnings.add(
                            format!("{label}: texture wrap CLAMP_TO_EDGE on {axis} over a long coordinate range"),
                            format!(
                                "the unrolled image would exceed {} texels; written as REPEAT",
                                texture_bake::MAX_UNROLLED_SIDE
                            ),
                        );
                    }
                }
                let file = format!("{name}_tex{}.exr", group.material);
                let pigment = pigment_of(m);
                let bytes = texture_bake::bake(texture, settings.texture_decode, pigment, unroll)?;
                files.push(ExportedFile { name: file.clone(), bytes });
                (Some((file, tex_ref.sampler.mag_filter)), unroll)
            }
            None => (None, Unroll::default()),
        };
        unrolls[group.material] = unroll;
        write_material(
            &mut pov,
            group.material,
            m,
            texture_file,
            ambient_light,
            any_specular_light,
            &label,
            &mut warnings,
        );
    }

    // Meshes.
    let mut inc = String::new();
    let _ = writeln!(inc, "// Meshes of {name}.pov, world space (written by strahl export).");
    for group in &groups {
        let m = &view.materials()[group.material];
        let n = group.triangles.len();
        let tris: Vec<_> = group.triangles.iter().map(|&t| view.triangle(t)).collect();
        let _ = writeln!(inc, "mesh2 {{ // material {} \"{}\"", group.material, quoted_name(&m.name));
        let _ = write!(inc, "  vertex_vectors {{ {}", 3 * n);
        for t in &tris {
            for p in t.p {
                let _ = write!(inc, ",\n    {}", pov3(p));
            }
        }
        let _ = write!(inc, "\n  }}\n  normal_vectors {{ {}", 3 * n);
        for t in &tris {
            for v in t.n {
                let _ = write!(inc, ",\n    {}", pov3(v));
            }
        }
        let _ = writeln!(inc, "\n  }}");
        if let Some(tex_ref) = &m.texture {
            let unroll = unrolls[group.material];
            let _ = write!(inc, "  uv_vectors {{ {}", 3 * n);
            for t in &tris {
                for uv in t.uv {
                    let st = unroll.map_uv(tex_ref.transform_uv(uv));
                    let _ = write!(inc, ",\n    {}", pov2(Vec2::new(st.x, 1.0 - st.y)));
                }
            }
            let _ = writeln!(inc, "\n  }}");
        }
        let _ = write!(inc, "  face_indices {{ {n}");
        for i in 0..n {
            let _ = write!(inc, ",\n    <{}, {}, {}>", 3 * i, 3 * i + 1, 3 * i + 2);
        }
        let _ = writeln!(inc, "\n  }}");
        if m.texture.is_some() {
            let _ = writeln!(inc, "  uv_mapping");
        }
        let _ = writeln!(inc, "  texture {{ Strahl_material_{} }}\n}}", group.material);
    }
    let _ = writeln!(pov, "#include \"{name}.inc\"");

    if settings.spp > 1 {
        warnings.add(
            format!("{} samples per pixel", settings.spp),
            "POV-Ray's antialiasing (method 1, threshold 0, a grid of ⌈√spp⌉² jittered samples) instead of strahl's strata",
        );
    }
    let ini = ini_file(name, settings);
    files.push(ExportedFile { name: format!("{name}.inc"), bytes: inc.into_bytes() });
    files.push(ExportedFile { name: format!("{name}.ini"), bytes: ini.into_bytes() });
    files.push(ExportedFile { name: format!("{name}.pov"), bytes: pov.into_bytes() });
    Ok(ExportedFiles { files, warnings: warnings.into_vec() })
}

fn light_label(i: usize, name: &str) -> String {
    format!("light {i} \"{}\"", quoted_name(name))
}

/// pigment = O_d / max(O_d); a material without diffuse takes its colour
/// from O_a instead (white when that is black too).
fn pigment_of(m: &Material) -> Vec3 {
    let kd = m.diffuse.max_element();
    let ka = m.ambient.max_element();
    if kd > 0.0 {
        m.diffuse / kd
    } else if ka > 0.0 {
        m.ambient / ka
    } else {
        Vec3::ONE
    }
}

/// `value / pigment` per channel; a channel where the pigment is 0 cannot
/// carry a non-zero value (POV-Ray multiplies it by the pigment): 0 there,
/// and `lost` is set.
fn over_pigment(value: Vec3, pigment: Vec3, lost: &mut bool) -> Vec3 {
    let mut out = Vec3::ZERO;
    for c in 0..3 {
        if pigment[c] > 0.0 {
            out[c] = value[c] / pigment[c];
        } else if value[c] > 0.0 {
            *lost = true;
        }
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn write_material(
    pov: &mut String,
    index: usize,
    m: &Material,
    texture: Option<(String, Filter)>,
    ambient_light: Vec3,
    any_specular_light: bool,
    label: &str,
    warnings: &mut Warnings,
) {
    let pigment = pigment_of(m);
    let kd = m.diffuse.max_element().max(0.0);
    // Only the part of O_a that ambient_light can see matters.
    let mut lost = false;
    let seen = Vec3::select(ambient_light.cmpgt(Vec3::ZERO), m.ambient, Vec3::ZERO);
    let ambient = over_pigment(seen, pigment, &mut lost);
    if lost {
        warnings.add(
            format!("{label}: ambient {} in a channel where diffuse {} is 0", pov3(m.ambient), pov3(m.diffuse)),
            "POV-Ray's ambient is multiplied by the pigment; that channel's ambient is written as 0",
        );
    }
    let mut lost = false;
    let emission = over_pigment(m.emissive, pigment, &mut lost);
    if lost {
        warnings.add(
            format!("{label}: emission {} in a channel where diffuse {} is 0", pov3(m.emissive), pov3(m.diffuse)),
            "POV-Ray's emission is multiplied by the pigment; that channel's emission is written as 0",
        );
    }
    if m.emissive_texture.is_some() && m.emissive.max_element() > 0.0 {
        warnings.add(format!("{label}: emissive texture"), "not written (emission is the emissive factor alone)");
    }
    if texture.is_some() && m.emissive.max_element() > 0.0 {
        warnings.add(
            format!("{label}: emission on a textured material"),
            "POV-Ray's image pigment multiplies emission; the emission is multiplied by the texture",
        );
    }
    let specular_matters = m.specular.max_element() > 0.0 && any_specular_light;
    let phong = if specular_matters { m.specular.max_element() } else { 0.0 };
    if specular_matters && m.specular.max_element() - m.specular.min_element() > 1e-6 * phong {
        warnings.add(
            format!("{label}: coloured specular {}", pov3(m.specular)),
            format!("POV-Ray's phong is one number; written as {} (the largest channel)", num(phong)),
        );
    }
    if specular_matters && texture.is_some() {
        warnings.add(
            format!("{label}: textured specular material"),
            "POV-Ray's image pigment does not multiply phong; the highlight is not modulated by the texture",
        );
    }
    let _ = writeln!(pov, "#declare Strahl_material_{index} = texture {{ // \"{}\"", quoted_name(&m.name));
    match texture {
        Some((file, filter)) => {
            let interpolate = if filter == Filter::Linear { " interpolate 2" } else { "" };
            let _ = writeln!(pov, "  pigment {{ uv_mapping image_map {{ exr \"{file}\"{interpolate} }} }}");
        }
        None => {
            let _ = writeln!(pov, "  pigment {{ rgb {} }}", pov3(pigment));
        }
    }
    let _ = writeln!(
        pov,
        "  finish {{ ambient rgb {} emission rgb {} diffuse {} brilliance 1 phong {} phong_size {} specular 0 }}\n}}",
        pov3(ambient),
        pov3(emission),
        num(kd),
        num(phong),
        num(m.shininess)
    );
}

/// `location` and explicit vectors from the camera's world basis: a ray
/// through screen point (x, y) ∈ [−0.5, 0.5]² is direction + x·right + y·up,
/// the contract's M·(x', y', −1) for right = 2·tan(yfov/2)·(W/H)·M x̂ and
/// up = 2·tan(yfov/2)·M ŷ. No look_at, so POV-Ray's handedness never enters.
fn write_camera(pov: &mut String, view: &SceneView, width: u32, height: u32, warnings: &mut Warnings) {
    let camera = view.camera();
    let m = camera.world_from_camera;
    let (x, y, z) = (
        DVec3::from(Vec3::from(m.matrix3.x_axis)),
        DVec3::from(Vec3::from(m.matrix3.y_axis)),
        DVec3::from(Vec3::from(m.matrix3.z_axis)),
    );
    let aspect = width as f64 / height as f64;
    let v = |d: DVec3| format!("<{}, {}, {}>", num64(d.x), num64(d.y), num64(d.z));
    let location = pov3(camera.position());
    let _ = match camera.projection {
        Projection::Perspective { yfov, .. } => {
            let t = (0.5 * yfov as f64).tan();
            writeln!(
                pov,
                "camera {{ perspective location {location} direction {} right {} up {} }}",
                v(-z),
                v(x * (2.0 * t * aspect)),
                v(y * (2.0 * t))
            )
        }
        Projection::Orthographic { xmag, ymag } => {
            warnings.add(
                "orthographic camera",
                "written as POV-Ray's orthographic camera; its pixels' rays match strahl's, but its shading has been seen to differ by a constant factor: not a verified reference",
            );
            writeln!(
                pov,
                "camera {{ orthographic location {location} direction {} right {} up {} }}",
                v(-z),
                v(x * (2.0 * xmag as f64)),
                v(y * (2.0 * ymag as f64))
            )
        }
    };
}

fn ini_file(name: &str, settings: &strahl_scene::RenderSettings) -> String {
    let mut ini = String::new();
    let _ = writeln!(ini, "; Written by strahl export: `povray {name}.ini` renders {name}.pov to {name}.exr (linear).");
    let _ = writeln!(ini, "Input_File_Name={name}.pov");
    let _ = writeln!(ini, "Output_File_Name={name}.exr");
    let _ = writeln!(ini, "Output_File_Type=E");
    let _ = writeln!(ini, "Output_Alpha=On");
    let _ = writeln!(ini, "Width={}", settings.width);
    let _ = writeln!(ini, "Height={}", settings.height);
    let _ = writeln!(ini, "Display=Off");
    if settings.spp <= 1 {
        let _ = writeln!(ini, "Antialias=Off");
    } else {
        let depth = (settings.spp as f64).sqrt().ceil() as u32;
        let _ = writeln!(
            ini,
            "Antialias=On\nSampling_Method=1\nAntialias_Threshold=0\nAntialias_Depth={}\nJitter=On",
            depth.clamp(1, 9)
        );
    }
    ini
}
