//! # strahl-image
//!
//! The one place where strahl converts between linear light and stored
//! pixels:
//! - [`srgb`]: the sRGB transfer curves (IEC 61966-2-1), used to decode
//!   base color textures (shade), to read PNG references (compare) and to
//!   write PNG images (app, python);
//! - [`write_exr`] and [`write_png`] / [`encode_png`]: a linear RGBA
//!   framebuffer (row-major, row 0 at the top) as a file, by the contract's
//!   Output rules; [`write_exr_with`] also writes a band of a taller image
//!   (contract, Tiles) and text attributes, and [`read_exr_band`] reads
//!   such a file back; [`read_exr_file`] reads any EXR (compare's images).
//!
//! Writers write to the path they are given; [`atomic`] makes a write
//! atomic (a temporary file beside the target, then a rename), the one way
//! every strahl writer (app, compare, python) does it. Cleaning up after an
//! interrupt stays the caller's job (the app tracks its temporary files).
//!
//! ```
//! use strahl_image::{encode_png, PngTransform};
//! // A 2×1 image: linear 0.5 grey, then white.
//! let pixels = [[0.5, 0.5, 0.5, 1.0], [1.0, 1.0, 1.0, 1.0]];
//! let png = encode_png(2, 1, &pixels, PngTransform::Srgb).unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! assert_eq!(strahl_image::encode_8bit(0.5, PngTransform::Srgb), 188);
//! ```
pub mod atomic;
pub mod choice;
mod read_exr;
mod read_exr_band;
pub mod srgb;
mod write_exr;
mod write_png;

pub use read_exr::{ExrChannel, ExrFile, ExrPart, ExrSampleType, ExrWindow, read_exr_file};
pub use read_exr_band::{ExrBandImage, ExrBandLayer, read_exr_band, read_exr_band_from};
pub use srgb::{linear_to_srgb, srgb_to_linear};
pub use write_exr::{ExrBand, ExrLayer, ExrOptions, ExrPrecision, write_exr, write_exr_layers, write_exr_with};
pub use write_png::{PngTransform, encode_8bit, encode_png, write_png};

/// A pixel buffer that does not hold `width × height` pixels.
#[derive(Debug)]
pub struct SizeMismatch {
    pub width: u32,
    pub height: u32,
    pub pixels: usize,
}

impl std::fmt::Display for SizeMismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} pixels given for a {}×{} image", self.pixels, self.width, self.height)
    }
}

impl std::error::Error for SizeMismatch {}

pub(crate) fn check_size(width: u32, height: u32, pixels: &[[f32; 4]]) -> Result<(), SizeMismatch> {
    if (width as usize).checked_mul(height as usize) == Some(pixels.len()) {
        Ok(())
    } else {
        Err(SizeMismatch { width, height, pixels: pixels.len() })
    }
}
