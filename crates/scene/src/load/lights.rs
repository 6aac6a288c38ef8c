//! KHR_lights_punctual lights placed by nodes → [`Lightsource`]s, with the
//! `extras` overrides of the light object and of its node (the node wins).
use std::f32::consts::FRAC_PI_2;

use glam::Vec3;
use gltf::json::Root;
use gltf::json::extensions::scene::khr_lights_punctual::{Light, Type};
use gltf::json::validation::Checked;

use super::walk::Placed;
use super::warnings::Warnings;
use crate::{LightKind, LightUnits, Lightsource, extras};

pub(crate) fn map_all(
    root: &Root,
    placed: &[Placed],
    units: LightUnits,
    warnings: &mut Warnings,
) -> Result<Vec<Lightsource>, String> {
    let lights: &[Light] =
        root.extensions.as_ref().and_then(|e| e.khr_lights_punctual.as_ref()).map_or(&[], |k| &k.lights);
    let mut out = Vec::with_capacity(placed.len());
    for p in placed {
        let light =
            lights.get(p.index).ok_or_else(|| format!("node {}: KHR light {} does not exist", p.node, p.index))?;
        let node = root.nodes.get(p.node).ok_or_else(|| format!("node {} does not exist", p.node))?;
        if let Some(l) = map_light(light, p, node, units, warnings)? {
            out.push(l);
        }
    }
    Ok(out)
}

/// One placed light: position = the node's world origin, direction = its
/// world −Z normalized; then [`Lightsource::from_punctual`] and the
/// overrides. `None` (and a warning) when the node's matrix gives no
/// direction (a zero scale).
fn map_light(
    light: &Light,
    p: &Placed,
    node: &gltf::json::Node,
    units: LightUnits,
    warnings: &mut Warnings,
) -> Result<Option<Lightsource>, String> {
    let name = light.name.clone().or_else(|| node.name.clone()).unwrap_or_default();
    let owner = if name.is_empty() { format!("light {}", p.index) } else { format!("light {} '{name}'", p.index) };

    let color = Vec3::from_array(light.color);
    if !color.is_finite() || color.min_element() < 0.0 {
        return Err(format!("{owner}: color must be finite and >= 0, got {color}"));
    }
    if !light.intensity.is_finite() || light.intensity < 0.0 {
        return Err(format!("{owner}: intensity must be finite and >= 0, got {}", light.intensity));
    }
    if let Some(range) = light.range
        && !(range.is_finite() && range > 0.0)
    {
        return Err(format!("{owner}: range must be finite and > 0, got {range}"));
    }

    let position = p.world.w_axis.truncate();
    let direction = p.world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
    let kind = match &light.type_ {
        Checked::Valid(Type::Point) => LightKind::Point { position },
        Checked::Valid(Type::Spot) => {
            let spot = light.spot.as_ref().ok_or_else(|| format!("{owner}: a spot light without \"spot\""))?;
            let (inner, outer) = (spot.inner_cone_angle, spot.outer_cone_angle);
            if !(inner.is_finite() && outer.is_finite()) || inner < 0.0 || outer > FRAC_PI_2 + 1e-4 {
                return Err(format!(
                    "{owner}: cone angles must satisfy 0 <= inner <= outer <= pi/2, got inner {inner}, outer {outer}"
                ));
            }
            // inner = outer is legal (Blender writes it): a hard edge.
            if inner > outer {
                return Err(format!("{owner}: spot cone innerConeAngle {inner} is larger than outerConeAngle {outer}"));
            }
            LightKind::Spot { position, direction, inner_cone: inner, outer_cone: outer.min(FRAC_PI_2) }
        }
        Checked::Valid(Type::Directional) => LightKind::Directional { direction },
        Checked::Invalid => return Err(format!("{owner}: unknown light type")),
    };
    if !position.is_finite() || (!matches!(kind, LightKind::Point { .. }) && direction == Vec3::ZERO) {
        warnings.push(format!(
            "{owner}: its node's world matrix gives no position or direction (zero scale?); the light is skipped"
        ));
        return Ok(None);
    }

    let mut out = Lightsource::from_punctual(name, kind, color, light.intensity, light.range, units);
    let (own, own_misses) = extras::light_overrides(light.extras.as_deref().map(|r| r.get()), &owner)?;
    let node_owner = format!("node {}{} (holding {owner})", p.node, super::walk::name_of(node));
    let (on_node, node_misses) = extras::light_overrides(node.extras.as_deref().map(|r| r.get()), &node_owner)?;
    own.overridden_by(on_node).apply(&mut out);
    for w in own_misses.into_iter().chain(node_misses) {
        warnings.push(w);
    }
    Ok(Some(out))
}
