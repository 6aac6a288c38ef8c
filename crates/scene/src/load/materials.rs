//! glTF materials → [`Material`] by the contract's mapping
//! ([`Material::from_pbr`]), emissive, texture slots and `extras` overrides.
use glam::Vec3;
use gltf::json::Root;

use super::textures::{ImageSlots, texture_ref};
use super::warnings::Warnings;
use crate::{Material, extras};

/// Every material of the file, in file order, and what the geometry needs
/// to know about each.
pub(crate) struct MaterialTable {
    pub materials: Vec<Material>,
    /// The texCoord set each material's base color texture reads.
    pub base_set: Vec<Option<u32>>,
    /// The texCoord set each material's emissive texture reads.
    pub emissive_set: Vec<Option<u32>>,
    pub images: ImageSlots,
    default: Option<u32>,
}

impl MaterialTable {
    /// The index of the glTF default material, appended on first use (for
    /// primitives without a material).
    pub fn default_material(&mut self) -> u32 {
        *self.default.get_or_insert_with(|| {
            self.materials.push(Material::gltf_default());
            self.base_set.push(None);
            self.emissive_set.push(None);
            (self.materials.len() - 1) as u32
        })
    }
}

pub(crate) fn map_all(root: &Root, warnings: &mut Warnings) -> Result<MaterialTable, String> {
    let mut table = MaterialTable {
        materials: Vec::with_capacity(root.materials.len() + 1),
        base_set: Vec::with_capacity(root.materials.len() + 1),
        emissive_set: Vec::with_capacity(root.materials.len() + 1),
        images: ImageSlots::default(),
        default: None,
    };
    for (i, m) in root.materials.iter().enumerate() {
        let (material, base, emissive) = map_material(root, i, m, &mut table.images, warnings)?;
        table.materials.push(material);
        table.base_set.push(base);
        table.emissive_set.push(emissive);
    }
    Ok(table)
}

/// One material: the pbrMetallicRoughness mapping, baseColorTexture,
/// emissiveFactor × KHR_materials_emissive_strength and emissiveTexture,
/// then the `extras` overrides. Returns the texCoord sets of the base
/// color and emissive textures.
fn map_material(
    root: &Root,
    index: usize,
    m: &gltf::json::Material,
    images: &mut ImageSlots,
    warnings: &mut Warnings,
) -> Result<(Material, Option<u32>, Option<u32>), String> {
    let name = m.name.clone().unwrap_or_default();
    let owner = if name.is_empty() { format!("material {index}") } else { format!("material {index} '{name}'") };
    let pbr = &m.pbr_metallic_roughness;
    let [r, g, b, _alpha] = pbr.base_color_factor.0;
    let base_color = Vec3::new(r, g, b);
    let metallic = pbr.metallic_factor.0;
    let roughness = pbr.roughness_factor.0;
    if !(base_color.is_finite() && metallic.is_finite() && roughness.is_finite()) {
        return Err(format!("{owner}: baseColorFactor, metallicFactor and roughnessFactor must be finite"));
    }
    let in_unit = |v: f32| (0.0..=1.0).contains(&v);
    if !(base_color.to_array().into_iter().all(in_unit) && in_unit(metallic) && in_unit(roughness)) {
        warnings.push(format!("{owner}: baseColorFactor/metallicFactor/roughnessFactor outside [0, 1] clamped"));
    }
    let mut material = Material::from_pbr(
        name,
        base_color.clamp(Vec3::ZERO, Vec3::ONE),
        metallic.clamp(0.0, 1.0),
        roughness.clamp(0.0, 1.0),
    );

    let mut base_set = None;
    if let Some(info) = &pbr.base_color_texture {
        let (tex, set) = texture_ref(root, info, images).map_err(|e| format!("{owner} baseColorTexture: {e}"))?;
        material.texture = Some(tex);
        base_set = Some(set);
    }

    let strength =
        m.extensions.as_ref().and_then(|e| e.emissive_strength.as_ref()).map_or(1.0, |s| s.emissive_strength.0);
    let emissive = Vec3::from_array(m.emissive_factor.0) * strength;
    if !emissive.is_finite() || emissive.min_element() < 0.0 {
        return Err(format!("{owner}: emissiveFactor × emissive_strength must be finite and >= 0, got {emissive}"));
    }
    material.emissive = emissive;
    let mut emissive_set = None;
    if let Some(info) = &m.emissive_texture {
        let (tex, set) = texture_ref(root, info, images).map_err(|e| format!("{owner} emissiveTexture: {e}"))?;
        material.emissive_texture = Some(tex);
        emissive_set = Some(set);
    }

    let (overrides, near_misses) = extras::material_overrides(m.extras.as_deref().map(|r| r.get()), &owner)?;
    overrides.apply(&mut material);
    for w in near_misses {
        warnings.push(w);
    }
    Ok((material, base_set, emissive_set))
}
