//! Mitsuba 3: NAME.xml, NAME_meshM.ply (world space), NAME_texM.exr and
//! NAME_spotL.exr. `mitsuba NAME.xml` (or `mi.render(mi.load_file(…))`)
//! renders it with any variant; the tests use `scalar_rgb`.
//!
//! The mapping (checked by real renders in tests/export.rs):
//! * sensor: `perspective`, fov_axis y, fov = yfov, to_world = the camera's
//!   world matrix × diag(−1, 1, −1) (Mitsuba looks down +Z with +X to the
//!   left of the image); spp 1 is a stratified sampler without jitter (the
//!   pixel centre), more a jittered stratified one, box filter, rgba float32
//!   film;
//! * materials: `twosided` `diffuse` with reflectance π·O_d (Mitsuba's
//!   diffuse BSDF is reflectance / π), times the texture;
//! * lights: `point` intensity I_d / c2, `directional` irradiance I_d / c0
//!   (or I_d), `spot` with t² as its projected texture;
//! * integrator `direct`, one emitter sample and no BSDF sample per hit: one
//!   shadow ray per hit, as strahl (exactly so with one light).
use std::f32::consts::PI;
use std::fmt::Write as _;

use glam::{Vec2, Vec3};
use strahl_scene::{Filter, LightKind, Projection, Wrap};

use crate::numbers::{list3, num, num64, pov3, quoted_name};
use crate::scene_view::SceneView;
use crate::texture_bake::{self, Unroll};
use crate::warnings::Warnings;
use crate::{ExportError, ExportOptions, ExportedFile, ExportedFiles, ply, spot_texture};

pub fn write(view: &SceneView, options: &ExportOptions) -> Result<ExportedFiles, ExportError> {
    let mut warnings = Warnings::default();
    let mut files = Vec::new();
    let name = &options.name;
    let settings = &options.settings;
    let (lo, hi) = view.bounds();
    let camera = view.camera();
    let reach = (hi - lo).length() + (camera.position() - (lo + hi) * 0.5).length();

    let mut xml = String::new();
    let _ = writeln!(xml, "<!-- Written by strahl export for Mitsuba 3: mitsuba {name}.xml -o {name}.exr -->");
    let _ = writeln!(xml, "<scene version=\"3.0.0\">");
    let _ = writeln!(
        xml,
        "  <integrator type=\"direct\">\n    <integer name=\"emitter_samples\" value=\"1\"/>\n    <integer name=\"bsdf_samples\" value=\"0\"/>\n  </integrator>"
    );
    write_sensor(&mut xml, view, options, reach, &mut warnings);

    // Things with no Mitsuba form.
    let ambient = settings.ambient + view.lights().iter().map(|l| l.ambient).sum::<Vec3>();
    if ambient.max_element() > 0.0 && view.materials().iter().any(|m| m.ambient.max_element() > 0.0) {
        warnings.add(format!("ambient light {}", pov3(ambient)), "Mitsuba has no ambient term; not written");
    }
    if settings.background.max_element() > 0.0 {
        warnings.add(
            format!("background {}", pov3(settings.background)),
            "a Mitsuba environment would light the scene; not written (background black)",
        );
    }

    // Lights.
    let mut emitters = 0;
    for (i, light) in view.lights().iter().enumerate() {
        let label = format!("light {i} \"{}\"", quoted_name(&light.name));
        let (c0, c1, c2) = (light.const_att, light.lin_att, light.quad_att);
        if light.range.is_some() {
            warnings.add(format!("{label}: range"), "Mitsuba has no range window; written without it");
        }
        if light.specular.max_element() > 0.0 && view.materials().iter().any(|m| m.specular.max_element() > 0.0) {
            warnings
                .add(format!("Phong specular (light {i})"), "Mitsuba's diffuse BSDF has no Phong lobe; not written");
        }
        if light.diffuse.max_element() <= 0.0 {
            continue;
        }
        match light.kind {
            LightKind::Point { .. } | LightKind::Spot { .. } => {
                let scale = if c0 == 0.0 && c1 == 0.0 && c2 > 0.0 {
                    1.0 / c2
                } else {
                    let how = if c2 > 0.0 { 1.0 / c2 } else { 1.0 };
                    warnings.add(
                        format!("{label}: attenuation (constAtt {}, linAtt {}, quadAtt {})", num(c0), num(c1), num(c2)),
                        format!(
                            "Mitsuba's point and spot lights fall off as 1/d² only; written as intensity × {} / d²",
                            num(how)
                        ),
                    );
                    how
                };
                let intensity = light.diffuse * scale;
                match light.kind {
                    LightKind::Point { position } => {
                        let _ = writeln!(
                            xml,
                            "  <emitter type=\"point\">\n    <point name=\"position\" value=\"{}\"/>\n    <rgb name=\"intensity\" value=\"{}\"/>\n  </emitter>",
                            list3(position),
                            list3(intensity)
                        );
                    }
                    LightKind::Spot { position, direction, inner_cone, outer_cone } => {
                        let max_cone = 89.0f32.to_radians();
                        let outer = if outer_cone > max_cone {
                            warnings.add(
                                format!("{label}: spot outer cone {}°", num(outer_cone.to_degrees())),
                                "Mitsuba's projected spot texture needs a cone below 90°; written as 89°",
                            );
                            max_cone
                        } else {
                            outer_cone
                        };
                        let inner = inner_cone.min(outer);
                        let file = format!("{name}_spot{i}.exr");
                        files.push(ExportedFile {
                            name: file.clone(),
                            bytes: spot_texture::falloff_texture(inner, outer)?,
                        });
                        let up = if direction.cross(Vec3::Y).length() > 1e-3 { Vec3::Y } else { Vec3::X };
                        let deg = num64((outer as f64).to_degrees());
                        let _ = writeln!(
                            xml,
                            "  <emitter type=\"spot\">\n    <transform name=\"to_world\"><lookat origin=\"{}\" target=\"{}\" up=\"{}\"/></transform>\n    <rgb name=\"intensity\" value=\"{}\"/>\n    <float name=\"cutoff_angle\" value=\"{deg}\"/>\n    <float name=\"beam_width\" value=\"{deg}\"/>\n    <texture type=\"bitmap\" name=\"texture\">\n      <string name=\"filename\" value=\"{file}\"/>\n      <boolean name=\"raw\" value=\"true\"/>\n      <string name=\"filter_type\" value=\"bilinear\"/>\n      <string name=\"wrap_mode\" value=\"clamp\"/>\n    </texture>\n  </emitter>",
                            list3(position),
                            list3(position + direction),
                            list3(up),
                            list3(intensity)
                        );
                    }
                    LightKind::Directional { .. } => unreachable!(),
                }
            }
            LightKind::Directional { direction } => {
                let scale = if c1 > 0.0 || c2 > 0.0 {
                    0.0
                } else if c0 > 0.0 {
                    1.0 / c0
                } else {
                    1.0
                };
                let _ = writeln!(
                    xml,
                    "  <emitter type=\"directional\">\n    <vector name=\"direction\" value=\"{}\"/>\n    <rgb name=\"irradiance\" value=\"{}\"/>\n  </emitter>",
                    list3(direction),
                    list3(light.diffuse * scale)
                );
            }
        }
        emitters += 1;
    }
    if emitters > 1 && settings.spp == 1 {
        warnings.add(
            format!("{emitters} lights at 1 sample per pixel"),
            "Mitsuba's direct integrator samples one light per shadow ray; the images agree only as spp grows",
        );
    }

    // Materials and meshes.
    for group in view.groups() {
        let m = &view.materials()[group.material];
        let label = format!("material {} \"{}\"", group.material, quoted_name(&m.name));
        warnings.material_model(&label, m);
        if group.triangles.iter().any(|&t| view.has_vertex_colors(t)) {
            warnings
                .add(format!("{label}: COLOR_0 vertex colours"), "not written (the material's own colours are used)");
        }
        if m.emissive.max_element() > 0.0 {
            warnings.add(
                format!("{label}: emission {}", pov3(m.emissive)),
                "a Mitsuba area emitter would light the scene; not written",
            );
        }
        let reflectance = m.diffuse * PI;
        let _ = writeln!(
            xml,
            "  <bsdf type=\"twosided\" id=\"material{}\"> <!-- {} -->",
            group.material,
            quoted_name(&m.name)
        );
        let _ = writeln!(xml, "    <bsdf type=\"diffuse\">");
        let mut unroll = Unroll::default();
        if let Some(tex_ref) = &m.texture {
            let s = tex_ref.sampler;
            let wrap_of = |w: Wrap| match w {
                Wrap::Repeat => "repeat",
                Wrap::ClampToEdge => "clamp",
                Wrap::MirroredRepeat => "mirror",
            };
            // Mitsuba's bitmap has one wrap mode: two different ones are
            // unrolled into an image read with REPEAT.
            let mut ws = s.wrap_s;
            if s.wrap_s != s.wrap_t {
                let texture = view.texture(tex_ref.texture);
                let coords: Vec<Vec2> = group
                    .triangles
                    .iter()
                    .flat_map(|&t| view.triangle(t).uv.map(|uv| tex_ref.transform_uv(uv)))
                    .collect();
                let (u, too_long) = texture_bake::unroll_all(s, (texture.width, texture.height), &coords);
                unroll = u;
                ws = Wrap::Repeat;
                if too_long.iter().any(|&f| f) {
                    warnings.add(
                        format!("{label}: texture wraps {:?} on s and {:?} on t", s.wrap_s, s.wrap_t),
                        format!(
                            "the clamped range would exceed {} texels when unrolled; written as repeat",
                            texture_bake::MAX_UNROLLED_SIDE
                        ),
                    );
                }
            }
            let file = format!("{name}_tex{}.exr", group.material);
            let bytes =
                texture_bake::bake(view.texture(tex_ref.texture), settings.texture_decode, reflectance, unroll)?;
            files.push(ExportedFile { name: file.clone(), bytes });
            let filter = if s.mag_filter == Filter::Nearest { "nearest" } else { "bilinear" };
            let _ = writeln!(
                xml,
                "      <texture type=\"bitmap\" name=\"reflectance\">\n        <string name=\"filename\" value=\"{file}\"/>\n        <boolean name=\"raw\" value=\"true\"/>\n        <string name=\"filter_type\" value=\"{filter}\"/>\n        <string name=\"wrap_mode\" value=\"{}\"/>\n      </texture>",
                wrap_of(ws)
            );
        } else if reflectance.max_element() > 1.0 {
            // Mitsuba refuses an rgb reflectance above 1; a one-texel raw bitmap
            // carries any value.
            let file = format!("{name}_tex{}.exr", group.material);
            let bytes = texture_bake::encode_exr(1, 1, &m.name, |_, _| reflectance.to_array())?;
            files.push(ExportedFile { name: file.clone(), bytes });
            let _ = writeln!(
                xml,
                "      <texture type=\"bitmap\" name=\"reflectance\">\n        <string name=\"filename\" value=\"{file}\"/>\n        <boolean name=\"raw\" value=\"true\"/>\n        <string name=\"filter_type\" value=\"nearest\"/>\n      </texture>"
            );
        } else {
            let _ = writeln!(xml, "      <rgb name=\"reflectance\" value=\"{}\"/>", list3(reflectance));
        }
        let _ = writeln!(xml, "    </bsdf>\n  </bsdf>");

        let tris: Vec<_> = group.triangles.iter().map(|&t| view.triangle(t)).collect();
        let uvs: Option<Vec<[Vec2; 3]>> = m
            .texture
            .as_ref()
            .map(|tex_ref| tris.iter().map(|t| t.uv.map(|uv| unroll.map_uv(tex_ref.transform_uv(uv)))).collect());
        let file = format!("{name}_mesh{}.ply", group.material);
        files.push(ExportedFile { name: file.clone(), bytes: ply::encode(&tris, uvs.as_deref()) });
        let _ = writeln!(
            xml,
            "  <shape type=\"ply\">\n    <string name=\"filename\" value=\"{file}\"/>\n    <ref id=\"material{}\"/>\n  </shape>",
            group.material
        );
    }
    let _ = writeln!(xml, "</scene>");
    files.push(ExportedFile { name: format!("{name}.xml"), bytes: xml.into_bytes() });
    Ok(ExportedFiles { files, warnings: warnings.into_vec() })
}

fn write_sensor(xml: &mut String, view: &SceneView, options: &ExportOptions, reach: f32, warnings: &mut Warnings) {
    let settings = &options.settings;
    let camera = view.camera();
    let m = camera.world_from_camera;
    let (x, y, z) = (Vec3::from(m.matrix3.x_axis), Vec3::from(m.matrix3.y_axis), Vec3::from(m.matrix3.z_axis));
    let (lx, ly, lz) = (x.length(), y.length(), z.length());
    let similar = (lx - ly).abs() <= 1e-5 * lx
        && (lx - lz).abs() <= 1e-5 * lx
        && x.dot(y).abs() <= 1e-5 * lx * ly
        && x.dot(z).abs() <= 1e-5 * lx * lz
        && y.dot(z).abs() <= 1e-5 * ly * lz;
    if !similar {
        warnings.add(
            "camera transform with non-uniform scale or shear",
            "Mitsuba's sensor takes a rigid transform; written with the axes normalized",
        );
    }
    // to_world = M (axes normalized) × diag(−1, 1, −1).
    let (cx, cy, cz) = (-x / lx, y / ly, -z / lz);
    let t = camera.position();
    let matrix = [cx.x, cy.x, cz.x, t.x, cx.y, cy.y, cz.y, t.y, cx.z, cy.z, cz.z, t.z, 0.0, 0.0, 0.0, 1.0];
    let matrix: Vec<String> = matrix.iter().map(|&v| num(v)).collect();
    let (kind, fov) = match camera.projection {
        Projection::Perspective { yfov, .. } => ("perspective", Some(yfov)),
        Projection::Orthographic { .. } => ("orthographic", None),
    };
    let _ = writeln!(xml, "  <sensor type=\"{kind}\">");
    if let Some(yfov) = fov {
        let _ = writeln!(
            xml,
            "    <string name=\"fov_axis\" value=\"y\"/>\n    <float name=\"fov\" value=\"{}\"/>",
            num64((yfov as f64).to_degrees())
        );
    }
    if let Projection::Orthographic { ymag, .. } = camera.projection {
        warnings.add(
            "orthographic camera",
            "written as Mitsuba's orthographic sensor scaled by ymag; its view has been seen to differ from strahl's: not a verified reference",
        );
        // Mitsuba's orthographic sensor spans [−1, 1] along y (aspect along x) in camera space.
        let matrix_scaled = [cx * ymag, cy * ymag, cz];
        let m = matrix_scaled;
        let values =
            [m[0].x, m[1].x, m[2].x, t.x, m[0].y, m[1].y, m[2].y, t.y, m[0].z, m[1].z, m[2].z, t.z, 0.0, 0.0, 0.0, 1.0];
        let values: Vec<String> = values.iter().map(|&v| num(v)).collect();
        let _ = writeln!(xml, "    <transform name=\"to_world\"><matrix value=\"{}\"/></transform>", values.join(" "));
    } else {
        let _ = writeln!(xml, "    <transform name=\"to_world\"><matrix value=\"{}\"/></transform>", matrix.join(" "));
    }
    let near = (reach * 1e-6).max(1e-7);
    let far = reach * 10.0 + 1.0;
    let _ = writeln!(
        xml,
        "    <float name=\"near_clip\" value=\"{}\"/>\n    <float name=\"far_clip\" value=\"{}\"/>",
        num(near),
        num(far)
    );
    if settings.spp == 1 {
        let _ = writeln!(
            xml,
            "    <sampler type=\"stratified\">\n      <integer name=\"sample_count\" value=\"1\"/>\n      <boolean name=\"jitter\" value=\"false\"/>\n    </sampler>"
        );
    } else {
        // Stratified and jittered, as strahl's own samples are: with
        // `independent`, Mitsuba's emitter choice adds noise that strahl's
        // image does not have. (Mitsuba rounds the count up to a square.)
        let _ = writeln!(
            xml,
            "    <sampler type=\"stratified\">\n      <integer name=\"sample_count\" value=\"{}\"/>\n      <boolean name=\"jitter\" value=\"true\"/>\n    </sampler>",
            settings.spp
        );
    }
    let _ = writeln!(
        xml,
        "    <film type=\"hdrfilm\">\n      <integer name=\"width\" value=\"{}\"/>\n      <integer name=\"height\" value=\"{}\"/>\n      <string name=\"pixel_format\" value=\"rgba\"/>\n      <string name=\"component_format\" value=\"float32\"/>\n      <rfilter type=\"box\"/>\n    </film>\n  </sensor>",
        settings.width, settings.height
    );
}
