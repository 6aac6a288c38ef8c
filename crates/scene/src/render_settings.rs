//! The image a scene is rendered (or exported) for: size, sampling,
//! colours and how base color texels are decoded.
use glam::Vec3;

/// How 8-bit base color texels become linear values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TextureDecode {
    /// The sRGB transfer function (glTF's rule for baseColor textures).
    #[default]
    Srgb,
    /// value / 255, as the original raytracer did.
    Raw,
}

strahl_image::option_words!(TextureDecode, "`--texture-decode`, `texture_decode=`", [("srgb", Srgb), ("raw", Raw)]);

impl TextureDecode {
    /// The linear value of every 8-bit texel value (the renderer's lookup
    /// and the exporters' baked textures both read it).
    #[must_use]
    pub fn table(self) -> [f32; 256] {
        match self {
            TextureDecode::Srgb => strahl_image::srgb::decode_table_8bit(),
            TextureDecode::Raw => std::array::from_fn(|i| i as f32 / 255.0),
        }
    }
}

/// What to render, already checked by the caller (sizes ≥ 1, spp ≥ 1,
/// finite colors).
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel: 1 traces the pixel center, N > 1 averages N
    /// stratified, jittered samples (box filter).
    pub spp: u32,
    /// Global ambient intensity (linear RGB), added to every light's ambient.
    pub ambient: Vec3,
    /// Radiance of a ray that hits nothing (linear RGB).
    pub background: Vec3,
    pub texture_decode: TextureDecode,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 800,
            height: 600,
            spp: 1,
            ambient: Vec3::ZERO,
            background: Vec3::ZERO,
            texture_decode: TextureDecode::Srgb,
        }
    }
}
