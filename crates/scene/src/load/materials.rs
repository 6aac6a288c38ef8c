//! glTF materials → [`Material`] by the contract's mapping
//! ([`Material::from_pbr`], [`Material::from_specular_glossiness`],
//! [`Material::unlit`]), alpha mode, emissive, texture slots and `extras`
//! overrides.
use glam::Vec3;
use gltf::json::Root;

use super::textures::{ImageSlots, texture_ref};
use super::warnings::Warnings;
use crate::{AlphaMode, Material, extras};
use gltf::json::validation::Checked;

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
    let ext = m.extensions.as_ref();
    let spec_gloss = ext.and_then(|e| e.pbr_specular_glossiness.as_ref());
    let unlit = ext.is_some_and(|e| e.unlit.is_some());
    let in_unit = |v: f32| (0.0..=1.0).contains(&v);
    // Unlit wins over specular-glossiness where a file has both: it says
    // how to shade, the other only what the PBR values are.
    let (mut material, factor_alpha, texture_info, texture_slot) = match spec_gloss {
        Some(sg) if !unlit => {
            let [r, g, b, a] = sg.diffuse_factor.0;
            let diffuse = Vec3::new(r, g, b);
            let f0 = Vec3::from_array(sg.specular_factor.0);
            let gloss = sg.glossiness_factor.0;
            if !(diffuse.is_finite() && a.is_finite() && f0.is_finite() && gloss.is_finite()) {
                return Err(format!("{owner}: diffuseFactor, specularFactor and glossinessFactor must be finite"));
            }
            if !(diffuse.to_array().into_iter().chain(f0.to_array()).all(in_unit) && in_unit(gloss) && in_unit(a)) {
                warnings.push(format!("{owner}: diffuseFactor/specularFactor/glossinessFactor outside [0, 1] clamped"));
            }
            let material = Material::from_specular_glossiness(
                name,
                diffuse.clamp(Vec3::ZERO, Vec3::ONE),
                f0.clamp(Vec3::ZERO, Vec3::ONE),
                gloss.clamp(0.0, 1.0),
            );
            (material, a, sg.diffuse_texture.as_ref(), "diffuseTexture")
        }
        _ => {
            let [r, g, b, a] = pbr.base_color_factor.0;
            let base_color = Vec3::new(r, g, b);
            let metallic = pbr.metallic_factor.0;
            let roughness = pbr.roughness_factor.0;
            if !(base_color.is_finite() && a.is_finite() && metallic.is_finite() && roughness.is_finite()) {
                return Err(format!("{owner}: baseColorFactor, metallicFactor and roughnessFactor must be finite"));
            }
            if !(base_color.to_array().into_iter().all(in_unit)
                && in_unit(metallic)
                && in_unit(roughness)
                && in_unit(a))
            {
                warnings
                    .push(format!("{owner}: baseColorFactor/metallicFactor/roughnessFactor outside [0, 1] clamped"));
            }
            let base_color = base_color.clamp(Vec3::ZERO, Vec3::ONE);
            let material = if unlit {
                Material::unlit(name, base_color)
            } else {
                Material::from_pbr(name, base_color, metallic.clamp(0.0, 1.0), roughness.clamp(0.0, 1.0))
            };
            (material, a, pbr.base_color_texture.as_ref(), "baseColorTexture")
        }
    };
    material.alpha = factor_alpha.clamp(0.0, 1.0);
    material.alpha_mode = match m.alpha_mode {
        Checked::Valid(gltf::json::material::AlphaMode::Mask) => {
            let cutoff = m.alpha_cutoff.map_or(0.5, |c| c.0);
            if !cutoff.is_finite() {
                return Err(format!("{owner}: alphaCutoff must be finite, got {cutoff}"));
            }
            if cutoff < 0.0 {
                warnings.push(format!(
                    "{owner}: alphaCutoff {cutoff} is negative (glTF requires >= 0); taken as 0, so no hit is cut"
                ));
            }
            AlphaMode::Mask { cutoff: cutoff.max(0.0) }
        }
        Checked::Valid(gltf::json::material::AlphaMode::Blend) => AlphaMode::Blend,
        Checked::Valid(gltf::json::material::AlphaMode::Opaque) | Checked::Invalid => AlphaMode::Opaque,
    };

    let mut base_set = None;
    if let Some(info) = texture_info {
        let (tex, set) = texture_ref(root, info, images).map_err(|e| format!("{owner} {texture_slot}: {e}"))?;
        if material.is_non_opaque() {
            images.keep_alpha(tex.texture);
        }
        material.texture = Some(tex);
        base_set = Some(set);
    }

    let strength = ext.and_then(|e| e.emissive_strength.as_ref()).map_or(1.0, |s| s.emissive_strength.0);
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
