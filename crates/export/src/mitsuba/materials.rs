//! Mitsuba BSDFs: a `twosided` `diffuse` per used material with reflectance
//! π·O_d, as an rgb value or a raw bitmap NAME_texM.exr.
use std::f32::consts::PI;
use std::fmt::Write as _;

use glam::Vec2;
use strahl_scene::{Filter, Wrap};

use crate::numbers::{list3, pov3, quoted_name};
use crate::scene_view::{MeshGroup, SceneView};
use crate::texture_bake::{self, Unroll};
use crate::warnings::Warnings;
use crate::{ExportError, ExportOptions, ExportedFile};

/// The BSDF `material{M}` of `group`'s material, its texture pushed to
/// `files`. Returns the unroll that the mesh's uv coordinates must follow.
pub(super) fn write_material(
    xml: &mut String,
    files: &mut Vec<ExportedFile>,
    view: &SceneView,
    group: &MeshGroup,
    options: &ExportOptions,
    warnings: &mut Warnings,
) -> Result<Unroll, ExportError> {
    let name = &options.name;
    let settings = &options.settings;
    let m = &view.materials()[group.material];
    let label = format!("material {} \"{}\"", group.material, quoted_name(&m.name));
    warnings.material_model(&label, m);
    if group.triangles.iter().any(|&t| view.has_vertex_colors(t)) {
        warnings.add(format!("{label}: COLOR_0 vertex colours"), "not written (the material's own colours are used)");
    }
    if m.emissive.max_element() > 0.0 {
        warnings.add(
            format!("{label}: emission {}", pov3(m.emissive)),
            "a Mitsuba area emitter would light the scene; not written",
        );
    }
    let reflectance = m.diffuse * PI;
    let _ =
        writeln!(xml, "  <bsdf type=\"twosided\" id=\"material{}\"> <!-- {} -->", group.material, quoted_name(&m.name));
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
            let coords: Vec<Vec2> =
                group.triangles.iter().flat_map(|&t| view.triangle(t).uv.map(|uv| tex_ref.transform_uv(uv))).collect();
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
        let bytes = texture_bake::bake(view.texture(tex_ref.texture), settings.texture_decode, reflectance, unroll)?;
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
    Ok(unroll)
}
