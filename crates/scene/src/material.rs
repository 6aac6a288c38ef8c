use glam::Vec3;

use crate::TextureRef;

/// The largest shininess the PBR mapping gives, and the value an `extras`
/// shininess too large for an f32 is clamped to.
pub const MAX_SHININESS: f32 = 10000.0;

/// The sheet's material, as mapped from pbrMetallicRoughness,
/// KHR_materials_pbrSpecularGlossiness or KHR_materials_unlit (and `extras`
/// overrides) by the contract. Colors are linear RGB.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The glTF material's name ("" when it has none; "default" for the
    /// glTF default material).
    pub name: String,
    /// Which glTF material model the values were mapped from.
    pub model: MaterialModel,
    /// baseColorFactor.rgb (b) and metallicFactor (m): kept so that COLOR_0
    /// can be applied per hit before the mapping ([`Material::phong`]).
    /// Specular-glossiness: b = diffuseFactor.rgb, m unused (0).
    pub base_color: Vec3,
    pub metallic: f32,
    /// alphaMode and alphaCutoff.
    pub alpha_mode: AlphaMode,
    /// baseColorFactor.a (specular-glossiness: diffuseFactor.a), in [0, 1];
    /// the texture's and COLOR_0's alpha multiply it per hit. Read only
    /// for MASK and BLEND.
    pub alpha: f32,
    /// The shininess mapped from roughnessFactor, s = min(2/max(r, 0.01)⁴ − 2,
    /// 10000): the s in the mapped specular F0 (s + 2)/(2π), also when
    /// `shininess` itself is overridden (an override replaces only its own
    /// value).
    pub pbr_shininess: f32,
    /// The mapped values for a vertex color of white.
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub shininess: f32,
    /// Which of ambient, diffuse, specular were set by `extras` (and so are
    /// not multiplied by COLOR_0).
    pub ambient_override: bool,
    pub diffuse_override: bool,
    pub specular_override: bool,
    /// baseColorTexture: modulates the whole shaded color.
    pub texture: Option<TextureRef>,
    /// emissiveFactor × KHR_materials_emissive_strength.
    pub emissive: Vec3,
    /// emissiveTexture (always sRGB-decoded); multiplies `emissive`.
    pub emissive_texture: Option<TextureRef>,
}

/// The glTF material model a [`Material`] came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MaterialModel {
    /// pbrMetallicRoughness (also the glTF default material).
    MetallicRoughness,
    /// KHR_materials_pbrSpecularGlossiness, with its specularFactor F0
    /// (linear RGB) that the mapping keeps per hit.
    SpecularGlossiness { f0: Vec3 },
    /// KHR_materials_unlit: I = b · T, no lights, shadows, ambient or
    /// emission.
    Unlit,
}

impl MaterialModel {
    /// The name `strahl info` shows.
    #[must_use]
    pub fn label(&self) -> &'static str {
        match self {
            MaterialModel::MetallicRoughness => "metallic-roughness",
            MaterialModel::SpecularGlossiness { .. } => "specular-glossiness",
            MaterialModel::Unlit => "unlit",
        }
    }
}

/// glTF's alphaMode (contract, Alpha).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    /// α is ignored.
    #[default]
    Opaque,
    /// A hit with α < cutoff is no hit (glTF's alphaCutoff, default 0.5).
    Mask { cutoff: f32 },
    /// Composited front to back; shadows scaled by 1 − α.
    Blend,
}

impl AlphaMode {
    #[must_use]
    pub fn is_opaque(&self) -> bool {
        matches!(self, AlphaMode::Opaque)
    }

    /// The name `strahl info` shows.
    #[must_use]
    pub fn label(&self) -> String {
        match self {
            AlphaMode::Opaque => "OPAQUE".into(),
            AlphaMode::Mask { cutoff } => format!("MASK (cutoff {cutoff})"),
            AlphaMode::Blend => "BLEND".into(),
        }
    }
}

/// The Phong coefficients at one hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phong {
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub shininess: f32,
}

impl Material {
    /// The contract's mapping from pbrMetallicRoughness, with no overrides
    /// and no textures:
    /// ambient = b, diffuse = b(1 − m)/π, s = min(2/max(r, 0.01)⁴ − 2, 10000),
    /// specular = F0 (s + 2)/(2π) with F0 = 0.04(1 − m) + b·m.
    pub fn from_pbr(name: impl Into<String>, base_color: Vec3, metallic: f32, roughness: f32) -> Self {
        let shininess = (2.0 / roughness.max(0.01).powi(4) - 2.0).min(MAX_SHININESS);
        let phong = map_pbr(base_color, metallic, shininess);
        Material {
            name: name.into(),
            model: MaterialModel::MetallicRoughness,
            base_color,
            metallic,
            alpha_mode: AlphaMode::Opaque,
            alpha: 1.0,
            pbr_shininess: shininess,
            ambient: phong.ambient,
            diffuse: phong.diffuse,
            specular: phong.specular,
            shininess,
            ambient_override: false,
            diffuse_override: false,
            specular_override: false,
            texture: None,
            emissive: Vec3::ZERO,
            emissive_texture: None,
        }
    }

    /// The contract's mapping from KHR_materials_pbrSpecularGlossiness, with
    /// b = diffuseFactor.rgb, F0 = specularFactor, r = 1 − glossinessFactor:
    /// ambient = b, diffuse = b(1 − max(F0))/π, s from r as for
    /// [`Material::from_pbr`], specular = F0 (s + 2)/(2π).
    pub fn from_specular_glossiness(name: impl Into<String>, diffuse: Vec3, f0: Vec3, glossiness: f32) -> Self {
        let roughness = 1.0 - glossiness;
        let shininess = (2.0 / roughness.max(0.01).powi(4) - 2.0).min(10000.0);
        let phong = map_specular_glossiness(diffuse, f0, shininess);
        Material {
            model: MaterialModel::SpecularGlossiness { f0 },
            metallic: 0.0,
            ambient: phong.ambient,
            diffuse: phong.diffuse,
            specular: phong.specular,
            ..Material::from_pbr(name, diffuse, 0.0, roughness)
        }
    }

    /// KHR_materials_unlit with base color b: shaded as I = b · COLOR_0 · T.
    /// The Phong values are those of a black, unlit surface (ambient = b
    /// only for messages; the renderer does not read them).
    pub fn unlit(name: impl Into<String>, base_color: Vec3) -> Self {
        Material { model: MaterialModel::Unlit, ..Material::from_pbr(name, base_color, 0.0, 1.0) }
    }

    /// Whether hits on this material need α (MASK or BLEND).
    #[must_use]
    pub fn is_non_opaque(&self) -> bool {
        !self.alpha_mode.is_opaque()
    }

    /// A material given directly by its Phong values (all three overridden).
    pub fn phong_values(name: impl Into<String>, ambient: Vec3, diffuse: Vec3, specular: Vec3, shininess: f32) -> Self {
        Material {
            ambient,
            diffuse,
            specular,
            shininess,
            ambient_override: true,
            diffuse_override: true,
            specular_override: true,
            ..Material::from_pbr(name, Vec3::ONE, 0.0, 1.0)
        }
    }

    /// The glTF default material (baseColor 1, metallic 1, roughness 1).
    #[must_use]
    pub fn gltf_default() -> Self {
        Material::from_pbr("default", Vec3::ONE, 1.0, 1.0)
    }

    /// Phong coefficients at a hit whose interpolated COLOR_0 is
    /// `vertex_color` (white when the primitive has none): the color
    /// multiplies b before the mapping; overridden terms stay as given.
    #[must_use]
    #[inline]
    pub fn phong(&self, vertex_color: Vec3) -> Phong {
        let own =
            Phong { ambient: self.ambient, diffuse: self.diffuse, specular: self.specular, shininess: self.shininess };
        if vertex_color == Vec3::ONE {
            return own;
        }
        let b = self.base_color * vertex_color;
        let mapped = match self.model {
            MaterialModel::SpecularGlossiness { f0 } => map_specular_glossiness(b, f0, self.pbr_shininess),
            MaterialModel::MetallicRoughness | MaterialModel::Unlit => map_pbr(b, self.metallic, self.pbr_shininess),
        };
        Phong {
            ambient: if self.ambient_override { own.ambient } else { mapped.ambient },
            diffuse: if self.diffuse_override { own.diffuse } else { mapped.diffuse },
            specular: if self.specular_override { own.specular } else { mapped.specular },
            shininess: self.shininess,
        }
    }
}

/// `extras` overrides of a material (keys `ambient`, `diffuse`, `specular`
/// as [r, g, b], `shininess` as a number): a given key replaces the mapped
/// value whole; baseColorFactor and COLOR_0 do not multiply an override.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MaterialOverrides {
    pub ambient: Option<Vec3>,
    pub diffuse: Option<Vec3>,
    pub specular: Option<Vec3>,
    pub shininess: Option<f32>,
}

impl MaterialOverrides {
    /// Replaces the given values of `material` and sets its `*_override`
    /// flags. A shininess override replaces `shininess`; a specular that is
    /// not overridden keeps the mapping F0 (s + 2)/(2π) with that new s, as
    /// [`Material::phong`] computes it for vertex colors, so that the two
    /// agree.
    pub fn apply(&self, material: &mut Material) {
        if let Some(s) = self.shininess {
            material.shininess = s;
        }
        if let Some(v) = self.ambient {
            material.ambient = v;
            material.ambient_override = true;
        }
        if let Some(v) = self.diffuse {
            material.diffuse = v;
            material.diffuse_override = true;
        }
        if let Some(v) = self.specular {
            material.specular = v;
            material.specular_override = true;
        }
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        *self == MaterialOverrides::default()
    }
}

fn map_pbr(b: Vec3, m: f32, s: f32) -> Phong {
    use std::f32::consts::PI;
    let f0 = Vec3::splat(0.04 * (1.0 - m)) + b * m;
    Phong { ambient: b, diffuse: b * (1.0 - m) / PI, specular: f0 * (s + 2.0) / (2.0 * PI), shininess: s }
}

fn map_specular_glossiness(b: Vec3, f0: Vec3, s: f32) -> Phong {
    use std::f32::consts::PI;
    Phong {
        ambient: b,
        diffuse: b * (1.0 - f0.max_element()) / PI,
        specular: f0 * (s + 2.0) / (2.0 * PI),
        shininess: s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::PI;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() <= 1e-5 * b.abs().max_element().max(1.0)
    }

    #[test]
    fn pbr_mapping_known_answers() {
        // b = (0.8, 0.4, 0.2), m = 0.25, r = 0.5: s = 2/0.0625 - 2 = 30.
        let m = Material::from_pbr("m", Vec3::new(0.8, 0.4, 0.2), 0.25, 0.5);
        assert_eq!(m.shininess, 30.0);
        assert!(close(m.ambient, Vec3::new(0.8, 0.4, 0.2)));
        assert!(close(m.diffuse, Vec3::new(0.8, 0.4, 0.2) * 0.75 / PI));
        let f0 = Vec3::splat(0.04 * 0.75) + Vec3::new(0.8, 0.4, 0.2) * 0.25;
        assert!(close(m.specular, f0 * 32.0 / (2.0 * PI)));
        // Roughness 0 clamps at 0.01 and s at 10000.
        assert_eq!(Material::from_pbr("m", Vec3::ONE, 0.0, 0.0).shininess, 10000.0);
        // Roughness 1: s = 0.
        assert_eq!(Material::from_pbr("m", Vec3::ONE, 0.0, 1.0).shininess, 0.0);
    }

    #[test]
    fn specular_glossiness_mapping_known_answers() {
        // b = (0.6, 0.3, 0.1), F0 = (0.2, 0.5, 0.1), glossiness 0.5: r = 0.5, s = 30.
        let b = Vec3::new(0.6, 0.3, 0.1);
        let f0 = Vec3::new(0.2, 0.5, 0.1);
        let m = Material::from_specular_glossiness("sg", b, f0, 0.5);
        assert_eq!(m.model, MaterialModel::SpecularGlossiness { f0 });
        assert_eq!(m.shininess, 30.0);
        assert!(close(m.ambient, b));
        assert!(close(m.diffuse, b * 0.5 / PI), "1 − max(F0) = 0.5: {}", m.diffuse);
        assert!(close(m.specular, f0 * 32.0 / (2.0 * PI)));
        // Glossiness 1 is roughness 0: s clamps at 10000.
        assert_eq!(Material::from_specular_glossiness("sg", b, f0, 1.0).shininess, 10000.0);
        // COLOR_0 multiplies b only: the specular stays F0's.
        let p = m.phong(Vec3::new(0.5, 1.0, 1.0));
        assert!(close(p.diffuse, Vec3::new(0.3, 0.3, 0.1) * 0.5 / PI));
        assert!(close(p.ambient, Vec3::new(0.3, 0.3, 0.1)));
        assert!(close(p.specular, m.specular));
    }

    #[test]
    fn overrides_replace_whole_and_set_flags() {
        let mut m = Material::from_pbr("m", Vec3::new(0.5, 0.5, 0.5), 0.0, 0.5);
        let before = m.clone();
        MaterialOverrides { diffuse: Some(Vec3::new(1.0, 0.0, 0.0)), shininess: Some(8.0), ..Default::default() }
            .apply(&mut m);
        assert_eq!(m.diffuse, Vec3::new(1.0, 0.0, 0.0));
        assert!(m.diffuse_override && !m.ambient_override && !m.specular_override);
        assert_eq!(m.ambient, before.ambient);
        assert_eq!(m.shininess, 8.0);
        // The specular keeps its mapped value, made with the roughness' s = 30.
        assert_eq!(m.specular, before.specular);
        assert!(close(m.specular, Vec3::splat(0.04) * 32.0 / (2.0 * PI)));
        // The vertex-color path agrees with the stored values for white,
        // and keeps the overridden diffuse for any color.
        let p = m.phong(Vec3::new(0.999_999, 1.0, 1.0));
        assert!(close(p.specular, m.specular));
        assert_eq!(p.diffuse, m.diffuse);
    }
}
