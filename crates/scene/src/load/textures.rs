//! A material's texture slots → [`TextureRef`] (sampler, KHR_texture_transform,
//! texCoord set), and the images they name decoded once each into
//! [`Texture`]s.
use std::collections::HashMap;
use std::io::Cursor;
use std::sync::atomic::{AtomicU64, Ordering};

use glam::{Affine2, Mat2, Vec2};
use gltf::json::Root;
use gltf::json::texture::{MagFilter, WrappingMode};
use gltf::json::validation::Checked;
use image::{DynamicImage, ImageDecoder, ImageFormat, ImageReader, Limits};

use rayon::prelude::*;

use super::accessor::Buffers;
use super::uri;
use crate::{Filter, Sampler, Texture, TextureRef, Wrap};

/// Images larger than this in either dimension are refused before decoding.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Images whose decoded pixels would take more than this are refused
/// before decoding.
pub const MAX_IMAGE_BYTES: u64 = 256 << 20;

/// The glTF images that materials use, in [`crate::Scene::textures`] order.
#[derive(Default)]
pub(crate) struct ImageSlots {
    pub images: Vec<usize>,
    /// Per slot: whether a MASK/BLEND material reads its alpha.
    pub keep_alpha: Vec<bool>,
    slot_of: HashMap<usize, u32>,
}

impl ImageSlots {
    /// Keeps the alpha channel of the image in `slot` when decoding it.
    pub fn keep_alpha(&mut self, slot: u32) {
        self.keep_alpha[slot as usize] = true;
    }

    fn slot(&mut self, image: usize) -> u32 {
        *self.slot_of.entry(image).or_insert_with(|| {
            self.images.push(image);
            self.keep_alpha.push(false);
            (self.images.len() - 1) as u32
        })
    }
}

/// The [`TextureRef`] of one texture slot and the texCoord set it reads
/// (the KHR_texture_transform texCoord override applied).
pub(crate) fn texture_ref(
    root: &Root,
    info: &gltf::json::texture::Info,
    slots: &mut ImageSlots,
) -> Result<(TextureRef, u32), String> {
    let t = info.index.value();
    let texture = root.textures.get(t).ok_or_else(|| format!("texture {t} does not exist"))?;
    let image = texture.source.value();
    if image >= root.images.len() {
        return Err(format!("texture {t}: image {image} does not exist"));
    }
    let sampler = match texture.sampler {
        Some(s) => map_sampler(
            root.samplers.get(s.value()).ok_or_else(|| format!("texture {t}: sampler {} does not exist", s.value()))?,
        ),
        None => Sampler::default(),
    };
    let khr = info.extensions.as_ref().and_then(|e| e.texture_transform.as_ref());
    let transform = match khr {
        Some(k) => {
            let (offset, rotation, scale) = (Vec2::from_array(k.offset.0), k.rotation.0, Vec2::from_array(k.scale.0));
            if !(offset.is_finite() && rotation.is_finite() && scale.is_finite()) {
                return Err(format!("texture {t}: KHR_texture_transform values must be finite"));
            }
            khr_texture_transform(offset, rotation, scale)
        }
        None => Affine2::IDENTITY,
    };
    let set = khr.and_then(|k| k.tex_coord).unwrap_or(info.tex_coord);
    Ok((TextureRef { texture: slots.slot(image), sampler, transform }, set))
}

/// KHR_texture_transform as one matrix, uv' = T · R · S · uv, with the
/// extension's rotation matrix [[cos r, sin r], [−sin r, cos r]] (rows).
#[must_use]
pub fn khr_texture_transform(offset: Vec2, rotation: f32, scale: Vec2) -> Affine2 {
    let (sin, cos) = rotation.sin_cos();
    let r = Mat2::from_cols(Vec2::new(cos, -sin), Vec2::new(sin, cos));
    Affine2::from_translation(offset) * Affine2::from_mat2(r) * Affine2::from_scale(scale)
}

/// Wrap S/T and magFilter; glTF's defaults are REPEAT and (for us) LINEAR.
fn map_sampler(s: &gltf::json::texture::Sampler) -> Sampler {
    let wrap = |w: &Checked<WrappingMode>| match w {
        Checked::Valid(WrappingMode::ClampToEdge) => Wrap::ClampToEdge,
        Checked::Valid(WrappingMode::MirroredRepeat) => Wrap::MirroredRepeat,
        Checked::Valid(WrappingMode::Repeat) | Checked::Invalid => Wrap::Repeat,
    };
    Sampler {
        wrap_s: wrap(&s.wrap_s),
        wrap_t: wrap(&s.wrap_t),
        mag_filter: match s.mag_filter {
            Some(Checked::Valid(MagFilter::Nearest)) => Filter::Nearest,
            _ => Filter::Linear,
        },
    }
}

/// Decodes every image in `slots` (in parallel), each once; one result
/// per slot, so that a broken image can be dropped on its own.
/// `memory_left`: the bytes that `--max-memory` leaves for decoded
/// textures; each image's decode buffer and stored texels are taken from
/// it, from the image's header, before its pixels are decoded. An image
/// that does not fit is [`TextureError::OverMemory`].
pub(crate) fn decode_all(
    root: &Root,
    buffers: &Buffers<'_>,
    files: &uri::Files,
    slots: &ImageSlots,
    memory_left: Option<u64>,
) -> Vec<Result<Texture, TextureError>> {
    let left = AtomicU64::new(memory_left.unwrap_or(u64::MAX));
    slots
        .images
        .par_iter()
        .zip(&slots.keep_alpha)
        .map(|(&i, &a)| decode_image(root, buffers, files, i, a, &left))
        .collect()
}

/// Why an image was not decoded.
pub(crate) enum TextureError {
    /// Missing, corrupt, or over the per-image size limits: a warning.
    Broken(String),
    /// More than `--max-memory` leaves: the scene is refused.
    OverMemory(String),
}

/// One glTF image as 8-bit RGB: 16-bit channels are rounded to 8 bits,
/// grey is replicated, palettes are expanded; alpha is kept (as 8 bits)
/// when `keep_alpha` and the image has it, else dropped.
fn decode_image(
    root: &Root,
    buffers: &Buffers<'_>,
    files: &uri::Files,
    index: usize,
    keep_alpha: bool,
    memory_left: &AtomicU64,
) -> Result<Texture, TextureError> {
    let broken = TextureError::Broken;
    let image = root.images.get(index).ok_or_else(|| broken(format!("image {index} does not exist")))?;
    let name = match (&image.name, &image.uri) {
        (Some(n), _) => n.clone(),
        (None, Some(u)) => uri::short(u),
        (None, None) => format!("image {index}"),
    };
    let label = format!("image {index} '{name}'");
    let bytes: std::borrow::Cow<'_, [u8]> = match (&image.uri, &image.buffer_view) {
        (Some(u), _) => files.read(u).map_err(|e| broken(format!("{label}: {e}")))?.into(),
        (None, Some(v)) => {
            let view = root
                .buffer_views
                .get(v.value())
                .ok_or_else(|| broken(format!("{label}: bufferView {} does not exist", v.value())))?;
            let data = buffers
                .get(view.buffer.value())
                .ok_or_else(|| broken(format!("{label}: buffer {} does not exist", view.buffer.value())))?;
            let start = usize::try_from(view.byte_offset.map_or(0, |o| o.0)).unwrap_or(usize::MAX);
            let len = usize::try_from(view.byte_length.0).unwrap_or(usize::MAX);
            start
                .checked_add(len)
                .and_then(|end| data.get(start..end))
                .ok_or_else(|| broken(format!("{label}: bufferView {} reaches past the end of its buffer", v.value())))?
                .into()
        }
        (None, None) => return Err(broken(format!("{label} has neither a uri nor a bufferView"))),
    };
    let format = match image.mime_type.as_ref().map(|m| m.0.as_str()) {
        Some("image/png") => Some(ImageFormat::Png),
        Some("image/jpeg") => Some(ImageFormat::Jpeg),
        _ => None,
    };
    let image = decode(&bytes, format, keep_alpha, memory_left).map_err(|e| match e {
        TextureError::Broken(e) => broken(format!("{label}: {e}")),
        TextureError::OverMemory(e) => TextureError::OverMemory(format!("{label}: {e}")),
    })?;
    let (width, height) = (image.width(), image.height());
    if keep_alpha && image.color().has_alpha() {
        let rgba = image.into_rgba8().into_raw();
        let texels = rgba.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect();
        let alpha = rgba.chunks_exact(4).map(|c| c[3]).collect();
        return Ok(Texture { name, width, height, texels, alpha });
    }
    let texels = image.into_rgb8().into_raw().chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    Ok(Texture { name, width, height, texels, alpha: Vec::new() })
}

/// Decodes PNG or JPEG bytes (the content decides when the MIME type is
/// absent or wrong), refusing absurd sizes from the header before any
/// pixel is decoded.
fn decode(
    bytes: &[u8],
    hint: Option<ImageFormat>,
    keep_alpha: bool,
    memory_left: &AtomicU64,
) -> Result<DynamicImage, TextureError> {
    let broken = TextureError::Broken;
    let mut reader = ImageReader::new(Cursor::new(bytes)).with_guessed_format().map_err(|e| broken(e.to_string()))?;
    if reader.format().is_none() {
        match hint {
            Some(f) => reader.set_format(f),
            None => return Err(broken("not a PNG or JPEG image".into())),
        }
    }
    let mut limits = Limits::default();
    // The sides are checked below, from the header, with a message that
    // says what the image would need.
    limits.max_alloc = Some(MAX_IMAGE_BYTES * 2);
    reader.limits(limits);
    let decoder = reader.into_decoder().map_err(|e| broken(format!("cannot decode: {e}")))?;
    let (w, h) = decoder.dimensions();
    let decoded = decoder.total_bytes();
    if w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE || decoded > MAX_IMAGE_BYTES {
        return Err(broken(format!(
            "{w}×{h} pixels ({decoded} bytes decoded) is over the limit of {MAX_IMAGE_SIDE}×{MAX_IMAGE_SIDE} and {MAX_IMAGE_BYTES} bytes"
        )));
    }
    if w == 0 || h == 0 {
        return Err(broken("the image has no pixels".into()));
    }
    // The decode buffer plus the stored texels (RGB, and alpha when kept).
    let stored = u64::from(w) * u64::from(h) * if keep_alpha { 4 } else { 3 };
    let need = decoded.saturating_add(stored);
    if memory_left.fetch_update(Ordering::Relaxed, Ordering::Relaxed, |left| left.checked_sub(need)).is_err() {
        return Err(TextureError::OverMemory(format!(
            "{w}×{h} pixels would need about {} decoded, more than the memory limit (--max-memory) leaves after the geometry",
            super::budget::human_bytes(need)
        )));
    }
    DynamicImage::from_decoder(decoder).map_err(|e| broken(format!("cannot decode: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn khr_transform_order_is_t_r_s() {
        let m = khr_texture_transform(Vec2::new(0.5, 0.0), std::f32::consts::FRAC_PI_2, Vec2::new(2.0, 1.0));
        // S: (1, 0) → (2, 0); R (rotation π/2 per the KHR matrix): → (0, −2); T: → (0.5, −2).
        let p = m.transform_point2(Vec2::new(1.0, 0.0));
        assert!((p - Vec2::new(0.5, -2.0)).length() < 1e-6, "{p}");
        let q = m.transform_point2(Vec2::new(0.0, 1.0));
        assert!((q - Vec2::new(1.5, 0.0)).length() < 1e-6, "{q}");
    }
}
