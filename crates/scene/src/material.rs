use glam::Vec3;

use crate::TextureRef;

/// The sheet's material, as mapped from pbrMetallicRoughness (and `extras`
/// overrides) by the contract. Colors are linear RGB.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The glTF material's name ("" when it has none; "default" for the
    /// glTF default material).
    pub name: String,
    /// baseColorFactor.rgb (b) and metallicFactor (m): kept so that COLOR_0
    /// can be applied per hit before the mapping ([`Material::phong`]).
    pub base_color: Vec3,
    pub metallic: f32,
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
        let shininess = (2.0 / roughness.max(0.01).powi(4) - 2.0).min(10000.0);
        let phong = map_pbr(base_color, metallic, shininess);
        Material {
            name: name.into(),
            base_color,
            metallic,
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
    pub fn gltf_default() -> Self {
        Material::from_pbr("default", Vec3::ONE, 1.0, 1.0)
    }

    /// Phong coefficients at a hit whose interpolated COLOR_0 is
    /// `vertex_color` (white when the primitive has none): the color
    /// multiplies b before the mapping; overridden terms stay as given.
    pub fn phong(&self, vertex_color: Vec3) -> Phong {
        let own = Phong { ambient: self.ambient, diffuse: self.diffuse, specular: self.specular, shininess: self.shininess };
        if vertex_color == Vec3::ONE {
            return own;
        }
        let mapped = map_pbr(self.base_color * vertex_color, self.metallic, self.shininess);
        Phong {
            ambient: if self.ambient_override { own.ambient } else { mapped.ambient },
            diffuse: if self.diffuse_override { own.diffuse } else { mapped.diffuse },
            specular: if self.specular_override { own.specular } else { mapped.specular },
            shininess: self.shininess,
        }
    }
}

fn map_pbr(b: Vec3, m: f32, s: f32) -> Phong {
    use std::f32::consts::PI;
    let f0 = Vec3::splat(0.04 * (1.0 - m)) + b * m;
    Phong {
        ambient: b,
        diffuse: b * (1.0 - m) / PI,
        specular: f0 * (s + 2.0) / (2.0 * PI),
        shininess: s,
    }
}
