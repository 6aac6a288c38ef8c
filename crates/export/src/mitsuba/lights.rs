//! Mitsuba emitters: `point` and `spot` (1/d² only, the spot's t² falloff
//! as a projected texture NAME_spotL.exr) and `directional`.
use std::fmt::Write as _;

use glam::Vec3;
use strahl_scene::LightKind;

use crate::numbers::{list3, num, num64, quoted_name};
use crate::scene_view::SceneView;
use crate::warnings::Warnings;
use crate::{ExportError, ExportOptions, ExportedFile, spot_texture};

/// One emitter per light with a diffuse part; spot textures are pushed to
/// `files`.
pub(super) fn write_lights(
    xml: &mut String,
    files: &mut Vec<ExportedFile>,
    view: &SceneView,
    options: &ExportOptions,
    warnings: &mut Warnings,
) -> Result<(), ExportError> {
    let name = &options.name;
    let settings = &options.settings;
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
    Ok(())
}
