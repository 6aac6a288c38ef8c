//! Linear RGBA EXR, values exactly as rendered (contract, Output), whole
//! images and horizontal bands of one (contract, Tiles).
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

/// Where the pixels given sit in a taller whole image: rows
/// `first_row .. first_row + height` of a `width × display_height` image.
/// The file's display window is the whole image, its data window the band.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExrBand {
    pub display_height: u32,
    pub first_row: u32,
}

/// How [`write_exr_with`] writes: precision, an optional band, and text
/// attributes stored in the header (name, value; UTF-8).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ExrOptions {
    pub precision: ExrPrecision,
    /// `None`: the pixels are the whole image.
    pub band: Option<ExrBand>,
    pub text_attributes: Vec<(String, String)>,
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
    write_exr_with(path, width, height, pixels, &ExrOptions { precision, ..ExrOptions::default() })
}

/// A layer written beside the RGBA beauty (a pass): channels
/// `name.CHANNEL`, `channels.len()` values per pixel, interleaved, in the
/// beauty's pixel order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExrLayer<'a> {
    pub name: &'a str,
    pub channels: &'a [&'a str],
    pub values: &'a [f32],
}

/// [`write_exr`] with a band and header attributes: `pixels` holds
/// `width × height` pixels, rows `band.first_row ..` of the whole image.
/// The same pixels and options give the same bytes.
pub fn write_exr_with(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[[f32; 4]],
    options: &ExrOptions,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    write_exr_layers(path, width, height, pixels, &[], options)
}

/// [`write_exr_with`] with extra layers in the same part (contract,
/// Passes): the beauty stays `R, G, B, A`, each layer adds
/// `LAYER.CHANNEL` channels of the same precision. Without layers the
/// file is exactly [`write_exr_with`]'s.
pub fn write_exr_layers(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[[f32; 4]],
    layers: &[ExrLayer],
    options: &ExrOptions,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    use exr::prelude::*;
    check_size(width, height, pixels)?;
    for layer in layers {
        if layer.channels.is_empty() || layer.values.len() != pixels.len() * layer.channels.len() {
            return Err(format!(
                "layer {}: {} values for {} pixels of {} channels",
                layer.name,
                layer.values.len(),
                pixels.len(),
                layer.channels.len()
            )
            .into());
        }
    }
    let band = options.band.unwrap_or(ExrBand { display_height: height, first_row: 0 });
    if band.first_row.checked_add(height).is_none_or(|end| end > band.display_height) {
        return Err(format!(
            "rows {}..{} do not lie in an image {} rows high",
            band.first_row,
            band.first_row as u64 + height as u64,
            band.display_height
        )
        .into());
    }
    let encoding =
        Encoding { compression: Compression::RLE, blocks: Blocks::ScanLines, line_order: LineOrder::Increasing };
    let (w, h) = (width as usize, height as usize);
    let mut layer_attributes =
        LayerAttributes { layer_position: Vec2(0, i32::try_from(band.first_row)?), ..LayerAttributes::default() };
    for (name, value) in &options.text_attributes {
        layer_attributes.other.insert(
            Text::from_slice_unchecked(name.as_bytes()),
            AttributeValue::Text(Text::from_slice_unchecked(value.as_bytes())),
        );
    }
    let display = ImageAttributes::new(IntegerBounds::new((0, 0), (w, band.display_height as usize)));
    let px = |p: Vec2<usize>| pixels[p.y() * w + p.x()];
    let file = BufWriter::new(File::create(path)?);
    if !layers.is_empty() {
        let channels = any_channels(pixels, layers, options.precision);
        Image::new(display, Layer::new((w, h), layer_attributes, encoding, channels)).write().to_buffered(file)?;
        return Ok(());
    }
    match options.precision {
        ExrPrecision::Half => {
            let channels = SpecificChannels::rgba(|p: Vec2<usize>| {
                let [r, g, b, a] = px(p);
                (f16::from_f32(r), f16::from_f32(g), f16::from_f32(b), f16::from_f32(a))
            });
            Image::new(display, Layer::new((w, h), layer_attributes, encoding, channels)).write().to_buffered(file)?;
        }
        ExrPrecision::Float => {
            let channels = SpecificChannels::rgba(|p: Vec2<usize>| {
                let [r, g, b, a] = px(p);
                (r, g, b, a)
            });
            Image::new(display, Layer::new((w, h), layer_attributes, encoding, channels)).write().to_buffered(file)?;
        }
    }
    Ok(())
}

/// Every channel as its own plane: R, G, B, A of the beauty, then each
/// layer's, sorted by name as EXR stores them.
fn any_channels(
    pixels: &[[f32; 4]],
    layers: &[ExrLayer],
    precision: ExrPrecision,
) -> exr::prelude::AnyChannels<exr::prelude::FlatSamples> {
    use exr::prelude::*;
    let samples = |plane: Vec<f32>| match precision {
        ExrPrecision::Float => FlatSamples::F32(plane),
        ExrPrecision::Half => FlatSamples::F16(plane.into_iter().map(f16::from_f32).collect()),
    };
    let mut list: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
    for (c, name) in ["R", "G", "B", "A"].into_iter().enumerate() {
        list.push(AnyChannel::new(name, samples(pixels.iter().map(|p| p[c]).collect())));
    }
    for layer in layers {
        let n = layer.channels.len();
        for (c, channel) in layer.channels.iter().enumerate() {
            let name = format!("{}.{channel}", layer.name);
            let plane = layer.values.iter().skip(c).step_by(n).copied().collect();
            list.push(AnyChannel::new(Text::from_slice_unchecked(name.as_bytes()), samples(plane)));
        }
    }
    AnyChannels::sort(list)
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

    #[test]
    fn a_band_outside_the_image_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let band = Some(ExrBand { display_height: 3, first_row: 2 });
        let options = ExrOptions { band, ..ExrOptions::default() };
        let err = write_exr_with(&dir.path().join("a.exr"), 1, 2, &[[0.0; 4]; 2], &options).unwrap_err();
        assert_eq!(err.to_string(), "rows 2..4 do not lie in an image 3 rows high");
    }
}
