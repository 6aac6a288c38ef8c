//! PNG and JPEG input: 8- or 16-bit sRGB-encoded samples decoded to linear light.
//! Embedded gamma/ICC chunks are ignored; the data are taken as sRGB.

use std::path::Path;

use image::DynamicImage;
use strahl_image::srgb_to_linear;

use crate::read::{SourceFormat, SourceInfo};
use crate::{CompareError, LinearImage};

pub(crate) fn read_png_or_jpeg(path: &Path, format: SourceFormat) -> Result<(LinearImage, SourceInfo), CompareError> {
    let decoded = image::ImageReader::open(path)
        .map_err(|e| CompareError::io(path, e))?
        .with_guessed_format()
        .map_err(|e| CompareError::io(path, e))?
        .decode()
        .map_err(|source| CompareError::Image { path: path.to_path_buf(), action: "decode the image", source })?;
    let (width, height) = (decoded.width() as usize, decoded.height() as usize);

    // 8-bit data go through a table: 256 exact decodes instead of one per sample.
    let lut8 = strahl_image::srgb::decode_table_8bit();
    let c8 = |v: u8| lut8[v as usize];
    let c16 = |v: u16| srgb_to_linear(v as f64 / 65535.0) as f32;
    let a8 = |v: u8| v as f32 / 255.0;
    let a16 = |v: u16| v as f32 / 65535.0;

    let (rgb, alpha, layout): (Vec<[f32; 3]>, Option<Vec<f32>>, &str) = match &decoded {
        DynamicImage::ImageLuma8(img) => (img.pixels().map(|p| [c8(p[0]); 3]).collect(), None, "Y:8-bit"),
        DynamicImage::ImageLumaA8(img) => {
            (img.pixels().map(|p| [c8(p[0]); 3]).collect(), Some(img.pixels().map(|p| a8(p[1])).collect()), "YA:8-bit")
        }
        DynamicImage::ImageRgb8(img) => {
            (img.pixels().map(|p| [c8(p[0]), c8(p[1]), c8(p[2])]).collect(), None, "RGB:8-bit")
        }
        DynamicImage::ImageRgba8(img) => (
            img.pixels().map(|p| [c8(p[0]), c8(p[1]), c8(p[2])]).collect(),
            Some(img.pixels().map(|p| a8(p[3])).collect()),
            "RGBA:8-bit",
        ),
        DynamicImage::ImageLuma16(img) => (img.pixels().map(|p| [c16(p[0]); 3]).collect(), None, "Y:16-bit"),
        DynamicImage::ImageLumaA16(img) => (
            img.pixels().map(|p| [c16(p[0]); 3]).collect(),
            Some(img.pixels().map(|p| a16(p[1])).collect()),
            "YA:16-bit",
        ),
        DynamicImage::ImageRgb16(img) => {
            (img.pixels().map(|p| [c16(p[0]), c16(p[1]), c16(p[2])]).collect(), None, "RGB:16-bit")
        }
        DynamicImage::ImageRgba16(img) => (
            img.pixels().map(|p| [c16(p[0]), c16(p[1]), c16(p[2])]).collect(),
            Some(img.pixels().map(|p| a16(p[3])).collect()),
            "RGBA:16-bit",
        ),
        other => {
            return Err(CompareError::Unsupported {
                path: path.to_path_buf(),
                what: format!("pixel layout {:?} is not supported", other.color()),
            });
        }
    };
    let info = SourceInfo { format, layer: None, channels: vec![layout.to_string()], layers: Vec::new() };
    Ok((LinearImage { width, height, rgb, alpha }, info))
}
