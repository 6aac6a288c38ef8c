//! 8-bit RGB PNG from linear RGBA (alpha is dropped), by the contract's
//! Output rule: clamp to [0, 1], then the sRGB curve (or, with
//! [`PngTransform::Linear`], no curve), then round to 8 bits.
use std::io::Write;
use std::path::Path;

use image::ImageEncoder;

use crate::{check_size, linear_to_srgb};

/// How linear values become 8-bit PNG values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PngTransform {
    /// Clamp to [0, 1], then the sRGB transfer function.
    #[default]
    Srgb,
    /// round(clamp(I) · 255), the original raytracer's plain conversion.
    Linear,
}

crate::option_words!(PngTransform, "`--png-transform`, `png_transform=`", [("srgb", Srgb), ("linear", Linear)]);

/// One linear channel value → an 8-bit PNG value (NaN reads as 0).
#[must_use]
pub fn encode_8bit(c: f32, transform: PngTransform) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    let v = match transform {
        PngTransform::Srgb => linear_to_srgb(c as f64) as f32,
        PngTransform::Linear => c,
    };
    (v * 255.0).round() as u8
}

/// The PNG file's bytes for a `width × height` image.
pub fn encode_png(
    width: u32,
    height: u32,
    pixels: &[[f32; 4]],
    transform: PngTransform,
) -> Result<Vec<u8>, Box<dyn std::error::Error + Send + Sync>> {
    let mut out = Vec::new();
    encode_into(&mut out, width, height, pixels, transform)?;
    Ok(out)
}

/// Writes the PNG to `path` (created or truncated).
pub fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[[f32; 4]],
    transform: PngTransform,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
    encode_into(&mut file, width, height, pixels, transform)?;
    file.flush()?;
    Ok(())
}

fn encode_into(
    out: &mut impl Write,
    width: u32,
    height: u32,
    pixels: &[[f32; 4]],
    transform: PngTransform,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    check_size(width, height, pixels)?;
    let bytes: Vec<u8> = pixels.iter().flat_map(|p| [p[0], p[1], p[2]]).map(|c| encode_8bit(c, transform)).collect();
    image::codecs::png::PngEncoder::new(out).write_image(&bytes, width, height, image::ExtendedColorType::Rgb8)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_transforms() {
        assert_eq!(encode_8bit(0.5, PngTransform::Linear), 128);
        assert_eq!(encode_8bit(0.5, PngTransform::Srgb), 188);
        assert_eq!(encode_8bit(0.214_041_14, PngTransform::Srgb), 128);
        assert_eq!(encode_8bit(2.0, PngTransform::Srgb), 255);
        assert_eq!(encode_8bit(-1.0, PngTransform::Linear), 0);
        assert_eq!(encode_8bit(f32::NAN, PngTransform::Srgb), 0);
        assert_eq!(encode_8bit(0.001, PngTransform::Srgb), 3);
    }

    #[test]
    fn png_round_trip() {
        let pixels = [[0.0, 0.5, 1.0, 1.0], [0.214_041_14, 2.0, -1.0, 0.0]];
        let png = encode_png(2, 1, &pixels, PngTransform::Srgb).unwrap();
        let back = image::load_from_memory(&png).unwrap().into_rgb8();
        assert_eq!(back.dimensions(), (2, 1));
        assert_eq!(back.as_raw(), &[0, 188, 255, 128, 255, 0]);
    }

    #[test]
    fn wrong_size_is_an_error() {
        let e = encode_png(3, 1, &[[0.0; 4]], PngTransform::Srgb).unwrap_err();
        assert_eq!(e.to_string(), "1 pixels given for a 3×1 image");
    }
}
