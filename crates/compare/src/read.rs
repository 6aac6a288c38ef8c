//! Reading an image file into a [`LinearImage`]: picks the decoder by the file's
//! first bytes, not its name.

use std::io::Read;
use std::path::Path;

use serde::Serialize;

use crate::{CompareError, LinearImage, read_exr, read_png};

/// Which file format an image came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SourceFormat {
    Exr,
    Png,
    Jpeg,
}

/// What was read from a file, besides the pixels: for reports and error messages.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SourceInfo {
    pub format: SourceFormat,
    /// The EXR layer the image came from (`None`: the file's only/default layer).
    pub layer: Option<String>,
    /// The channels used, in R, G, B(, A) order, with their stored type:
    /// e.g. `["R:half", "G:half", "B:half"]`, or `["Y:float"]`, or `["RGB:8-bit"]`.
    pub channels: Vec<String>,
    /// Every colour layer the file holds (EXR), the used one included.
    pub layers: Vec<String>,
}

/// How to read a file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// EXR: take this layer (a name from [`SourceInfo::layers`]) instead of choosing.
    pub layer: Option<String>,
}

/// Reads an EXR (half/float/uint, scanline/tiled, RGB/RGBA/Y, the beauty layer of
/// a multi-layer file), a PNG (8/16-bit, sRGB decoded to linear) or a JPEG.
pub fn read_image(path: &Path) -> Result<LinearImage, CompareError> {
    read_image_with(path, &ReadOptions::default()).map(|(image, _)| image)
}

/// [`read_image`] with options, also telling which layer and channels were used.
///
/// EXR layer choice: the unnamed default layer; else the one layer named
/// `beauty` or `combined` (any part of a dotted name, any case); else the first
/// RGB layer; an error lists the candidates when two layers are named beauty or
/// combined, or when only several Y layers exist.
pub fn read_image_with(path: &Path, options: &ReadOptions) -> Result<(LinearImage, SourceInfo), CompareError> {
    let mut magic = [0u8; 4];
    let n = std::fs::File::open(path)
        .and_then(|mut f| read_up_to(&mut f, &mut magic))
        .map_err(|e| CompareError::io(path, e))?;
    let magic = &magic[..n];
    if magic == [0x76, 0x2f, 0x31, 0x01] {
        read_exr::read_exr(path, options)
    } else if magic == [0x89, b'P', b'N', b'G'] {
        read_png::read_png_or_jpeg(path, SourceFormat::Png)
    } else if magic.len() >= 3 && magic[..3] == [0xff, 0xd8, 0xff] {
        read_png::read_png_or_jpeg(path, SourceFormat::Jpeg)
    } else {
        Err(CompareError::UnknownFormat { path: path.to_path_buf() })
    }
}

/// Like `read_exact`, but a short file is not an error: returns how much was read.
fn read_up_to(f: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match f.read(&mut buf[filled..])? {
            0 => break,
            k => filled += k,
        }
    }
    Ok(filled)
}
