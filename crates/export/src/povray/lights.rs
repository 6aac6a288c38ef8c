//! POV-Ray light sources: colour scaled and faded by [`crate::pov_fade`],
//! spot radius/falloff from the cones, a parallel light placed far away.
use std::fmt::Write as _;

use glam::{DVec3, Vec3};
use strahl_scene::LightKind;

use crate::numbers::{num, num64, pov3, quoted_name};
use crate::pov_fade;
use crate::scene_view::SceneView;
use crate::warnings::Warnings;

/// One `light_source` per light with a diffuse or specular part (ambient
/// only lights are in `ambient_light` already). `lo`/`hi` are the scene's
/// bounds, `size` their diagonal.
pub(super) fn write_lights(
    pov: &mut String,
    view: &SceneView,
    (lo, hi): (Vec3, Vec3),
    size: f32,
    any_specular_light: bool,
    warnings: &mut Warnings,
) {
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
}

fn light_label(i: usize, name: &str) -> String {
    format!("light {i} \"{}\"", quoted_name(name))
}
