//! Writing a film to EXR and PNG, each through a temporary file and a
//! rename so that a failed or interrupted write leaves nothing behind.
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use anyhow::Context;
use strahl_shade::Film;

use crate::interrupt::TempFile;
use crate::settings::WriteOptions;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    Exr,
    Png,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Output {
    pub path: PathBuf,
    pub format: OutputFormat,
}

/// How linear values become 8-bit PNG values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PngTransform {
    /// Clamp to [0, 1], then the sRGB transfer function.
    Srgb,
    /// round(clamp(I) · 255), the original raytracer's plain conversion.
    Linear,
}

pub fn write(film: &Film, output: &Output, options: &WriteOptions) -> anyhow::Result<()> {
    let temp = TempFile::beside(&output.path);
    match output.format {
        OutputFormat::Exr => write_exr(film, temp.path(), options.half),
        OutputFormat::Png => write_png(film, temp.path(), options.png_transform),
    }
    .and_then(|()| temp.persist(&output.path).context("cannot move the finished file into place"))
    .with_context(|| format!("{}: cannot write the image", output.path.display()))
}

/// Linear RGBA, 32-bit float (or 16-bit with `half`), values exactly as
/// rendered; scanlines stored top first, RLE-compressed (lossless; on the
/// dragon benchmark at 1080p it writes in half the time of ZIP, and the
/// black background still compresses). The increasing line order keeps the
/// file's bytes independent of how many threads compressed it.
fn write_exr(film: &Film, path: &std::path::Path, half: bool) -> anyhow::Result<()> {
    use exr::prelude::*;
    let encoding =
        Encoding { compression: Compression::RLE, blocks: Blocks::ScanLines, line_order: LineOrder::Increasing };
    let (w, h) = (film.width as usize, film.height as usize);
    let px = |p: Vec2<usize>| film.pixels[p.y() * w + p.x()];
    let file = BufWriter::new(File::create(path)?);
    if half {
        let channels = SpecificChannels::rgba(|p: Vec2<usize>| {
            let [r, g, b, a] = px(p);
            (f16::from_f32(r), f16::from_f32(g), f16::from_f32(b), f16::from_f32(a))
        });
        Image::from_encoded_channels((w, h), encoding, channels).write().to_buffered(file)?;
    } else {
        let channels = SpecificChannels::rgba(|p: Vec2<usize>| {
            let [r, g, b, a] = px(p);
            (r, g, b, a)
        });
        Image::from_encoded_channels((w, h), encoding, channels).write().to_buffered(file)?;
    }
    Ok(())
}

fn write_png(film: &Film, path: &std::path::Path, transform: PngTransform) -> anyhow::Result<()> {
    use image::ImageEncoder;
    let bytes: Vec<u8> =
        film.pixels.iter().flat_map(|p| [p[0], p[1], p[2]]).map(|c| encode_8bit(c, transform)).collect();
    let mut file = BufWriter::new(File::create(path)?);
    image::codecs::png::PngEncoder::new(&mut file).write_image(
        &bytes,
        film.width,
        film.height,
        image::ExtendedColorType::Rgb8,
    )?;
    file.flush()?;
    Ok(())
}

/// One linear channel value → an 8-bit PNG value (NaN reads as 0).
pub fn encode_8bit(c: f32, transform: PngTransform) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    let v = match transform {
        PngTransform::Srgb => linear_to_srgb(c),
        PngTransform::Linear => c,
    };
    (v * 255.0).round() as u8
}

/// The sRGB transfer function (inverse EOTF), c ∈ [0, 1].
fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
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
}
