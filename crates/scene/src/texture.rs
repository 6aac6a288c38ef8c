use glam::{Affine2, Vec2};

/// A decoded image: 8-bit RGB texels as stored in the file (not yet
/// decoded from sRGB), row 0 at the top, and its alpha where needed.
///
/// The loader converts every PNG or JPEG to this form: 16-bit channels are
/// rounded to 8 bits, grey is replicated to R = G = B, palettes are
/// expanded. Alpha (RGBA and grey-alpha images) is kept only when a MASK or
/// BLEND material reads the image as its base color texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// The image's name or URI, for messages.
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// `width × height` texels, row-major from the top-left.
    pub texels: Vec<[u8; 3]>,
    /// `width × height` alpha values (linear, value / 255), same order as
    /// `texels`; empty when the image has no alpha channel or no MASK/BLEND
    /// material needs it (then α = 1).
    pub alpha: Vec<u8>,
}

/// A material's use of a texture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    /// Index into `Scene::textures`.
    pub texture: u32,
    pub sampler: Sampler,
    /// KHR_texture_transform as a matrix: uv' = transform · uv
    /// (identity when absent). The texCoord set is already resolved into
    /// the scene's per-triangle uv arrays.
    pub transform: Affine2,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sampler {
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    pub mag_filter: Filter,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    #[default]
    Repeat,
    ClampToEdge,
    MirroredRepeat,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    Nearest,
    #[default]
    Linear,
}

impl TextureRef {
    /// uv after the texture transform.
    #[must_use]
    pub fn transform_uv(&self, uv: Vec2) -> Vec2 {
        self.transform.transform_point2(uv)
    }
}
