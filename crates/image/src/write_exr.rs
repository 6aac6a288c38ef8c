//! Linear RGBA EXR, values exactly as rendered (contract, Output).
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use crate::check_size;

/// The EXR channel type.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ExrPrecision {
    /// 32-bit float: the values exactly.
    #[default]
    Float,
    /// 16-bit half float (`--half`): each value rounded to nearest.
    Half,
}

/// Writes a `width × height` linear RGBA image to `path` (created or
/// truncated): scanlines stored top first, RLE-compressed (lossless, fast;
/// the black background still compresses). The increasing line order keeps
/// the file's bytes independent of how many threads compressed it.
pub fn write_exr(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[[f32; 4]],
    precision: ExrPrecision,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    use exr::prelude::*;
    check_size(width, height, pixels)?;
    let encoding =
        Encoding { compression: Compression::RLE, blocks: Blocks::ScanLines, line_order: LineOrder::Increasing };
    let (w, h) = (width as usize, height as usize);
    let px = |p: Vec2<usize>| pixels[p.y() * w + p.x()];
    let file = BufWriter::new(File::create(path)?);
    match precision {
        ExrPrecision::Half => {
            let channels = SpecificChannels::rgba(|p: Vec2<usize>| {
                let [r, g, b, a] = px(p);
                (f16::from_f32(r), f16::from_f32(g), f16::from_f32(b), f16::from_f32(a))
            });
            Image::from_encoded_channels((w, h), encoding, channels).write().to_buffered(file)?;
        }
        ExrPrecision::Float => {
            let channels = SpecificChannels::rgba(|p: Vec2<usize>| {
                let [r, g, b, a] = px(p);
                (r, g, b, a)
            });
            Image::from_encoded_channels((w, h), encoding, channels).write().to_buffered(file)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exr_round_trip_is_exact() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.exr");
        let pixels = [[0.1, -2.0, 1e20, 1.0], [f32::MIN_POSITIVE, 0.0, 3.5, 0.25]];
        write_exr(&path, 2, 1, &pixels, ExrPrecision::Float).unwrap();
        let image = exr::prelude::read_first_rgba_layer_from_file(
            &path,
            |res, _| vec![[0f32; 4]; res.width() * res.height()],
            |px: &mut Vec<[f32; 4]>, p, (r, g, b, a): (f32, f32, f32, f32)| px[p.y() * 2 + p.x()] = [r, g, b, a],
        )
        .unwrap();
        assert_eq!(image.layer_data.channel_data.pixels, pixels.to_vec());
    }
}
