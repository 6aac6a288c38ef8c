//! POV-Ray materials: one `#declare Strahl_material_M = texture { … }` per
//! used material (pigment, finish), and its baked image map.
use std::fmt::Write as _;

use glam::{Vec2, Vec3};
use strahl_scene::{Filter, Material};

use crate::numbers::{num, pov3, quoted_name};
use crate::scene_view::{MeshGroup, SceneView};
use crate::texture_bake::{self, Unroll};
use crate::warnings::Warnings;
use crate::{ExportError, ExportOptions, ExportedFile};

/// The materials of `groups`, their textures pushed to `files` as
/// NAME_texM.exr. Returns each material's unroll (indexed by material), which
/// the meshes' uv coordinates must follow.
#[allow(clippy::too_many_arguments)]
pub(super) fn write_materials(
    pov: &mut String,
    files: &mut Vec<ExportedFile>,
    view: &SceneView,
    groups: &[MeshGroup],
    options: &ExportOptions,
    ambient_light: Vec3,
    any_specular_light: bool,
    warnings: &mut Warnings,
) -> Result<Vec<Unroll>, ExportError> {
    let name = &options.name;
    let settings = &options.settings;
    let mut unrolls = vec![Unroll::default(); view.materials().len()];
    for group in groups {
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
        write_material(pov, group.material, m, texture_file, ambient_light, any_specular_light, &label, warnings);
    }
    Ok(unrolls)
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
