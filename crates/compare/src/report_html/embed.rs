//! The HTML report's binary data, as text the page can carry and decode
//! itself: float planes as half floats (f32 where half would turn a value
//! into infinity), byte-shuffled, zlib-compressed, base64; 8-bit images as
//! PNG, base64. The page undoes this with `DecompressionStream('deflate')`
//! and `createImageBitmap`, so it needs no request and no library.

use std::io::Write;

use flate2::Compression;
use flate2::write::ZlibEncoder;
use half::f16;
use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use super::base64;

/// How the floats of a [`FloatPayload`] are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FloatKind {
    F16,
    F32,
}

impl FloatKind {
    /// The name the page's decoder knows it by.
    #[must_use]
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            FloatKind::F16 => "f16",
            FloatKind::F32 => "f32",
        }
    }
}

/// Floats encoded for the page.
#[derive(Clone, Debug)]
pub(crate) struct FloatPayload {
    pub(crate) kind: FloatKind,
    /// base64 of the zlib stream of the byte planes.
    pub(crate) base64: String,
}

/// Encodes `values` (in the order the page indexes them). Half floats keep
/// 11 significant bits, which is all a reader of the page can see; values
/// beyond half's range (|v| > 65504) make the whole array f32 instead.
pub(crate) fn float_payload(values: &[f32]) -> std::io::Result<FloatPayload> {
    let fits_half = values.iter().all(|v| !v.is_finite() || v.abs() <= f16::MAX.to_f32());
    let (kind, bytes) = if fits_half {
        (FloatKind::F16, shuffle(values.iter().map(|&v| f16::from_f32(v).to_le_bytes())))
    } else {
        (FloatKind::F32, shuffle(values.iter().map(|&v| v.to_le_bytes())))
    };
    Ok(FloatPayload { kind, base64: base64::encode(&zlib(&bytes)?) })
}

/// Byte planes: every value's first byte, then every value's second byte, …
/// Exponent bytes of neighbouring pixels are alike, so deflate finds them;
/// interleaved with noisy mantissa bytes it would not.
#[must_use]
fn shuffle<const B: usize>(values: impl ExactSizeIterator<Item = [u8; B]>) -> Vec<u8> {
    let n = values.len();
    let mut out = vec![0u8; n * B];
    for (i, bytes) in values.enumerate() {
        for (k, b) in bytes.into_iter().enumerate() {
            out[k * n + i] = b;
        }
    }
    out
}

/// A zlib stream (RFC 1950: what `DecompressionStream('deflate')` reads).
fn zlib(bytes: &[u8]) -> std::io::Result<Vec<u8>> {
    let mut encoder = ZlibEncoder::new(Vec::with_capacity(bytes.len() / 2), Compression::default());
    encoder.write_all(bytes)?;
    encoder.finish()
}

/// An 8-bit RGB image (row-major, 3 bytes a pixel) as base64 of a PNG file.
pub(crate) fn png_payload(rgb: &[u8], width: usize, height: usize) -> Result<String, image::ImageError> {
    let mut png = Vec::new();
    PngEncoder::new_with_quality(&mut png, CompressionType::Default, FilterType::Adaptive).write_image(
        rgb,
        width as u32,
        height as u32,
        image::ExtendedColorType::Rgb8,
    )?;
    Ok(base64::encode(&png))
}

#[cfg(test)]
mod tests {
    use std::io::Read;

    use super::*;

    /// Undoes [`float_payload`] the way the page does, in Rust.
    fn decode(p: &FloatPayload, n: usize) -> Vec<f32> {
        let text = p.base64.as_bytes();
        let value = |c: u8| {
            let alphabet = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
            alphabet.iter().position(|&a| a == c).map(|v| v as u32)
        };
        let mut zipped = Vec::new();
        for quad in text.chunks(4) {
            let digits: Vec<u32> = quad.iter().filter_map(|&c| value(c)).collect();
            let n = digits.iter().enumerate().fold(0u32, |acc, (k, d)| acc | d << (18 - 6 * k));
            zipped.extend_from_slice(&n.to_be_bytes()[1..digits.len()]);
        }
        let mut bytes = Vec::new();
        flate2::read::ZlibDecoder::new(zipped.as_slice()).read_to_end(&mut bytes).unwrap();
        match p.kind {
            FloatKind::F16 => (0..n).map(|i| f16::from_le_bytes([bytes[i], bytes[n + i]]).to_f32()).collect(),
            FloatKind::F32 => (0..n)
                .map(|i| f32::from_le_bytes([bytes[i], bytes[n + i], bytes[2 * n + i], bytes[3 * n + i]]))
                .collect(),
        }
    }

    #[test]
    fn half_floats_round_trip_to_half_precision() {
        let values: Vec<f32> = (0..1000).map(|i| (i as f32 * 0.37).sin() * 10f32.powi(i % 9 - 4)).collect();
        let p = float_payload(&values).unwrap();
        assert_eq!(p.kind, FloatKind::F16);
        for (v, d) in values.iter().zip(decode(&p, values.len())) {
            assert_eq!(d, f16::from_f32(*v).to_f32(), "{v}");
            // Half keeps 11 significant bits (subnormals: an absolute 2^-25).
            assert!((d - v).abs() <= v.abs() * 2f32.powi(-11) + 2f32.powi(-25), "{v} -> {d}");
        }
    }

    #[test]
    fn values_beyond_half_range_keep_f32() {
        let values = [1.0, 70000.0, f32::NAN, -f32::INFINITY, 1.0e-30];
        let p = float_payload(&values).unwrap();
        assert_eq!(p.kind, FloatKind::F32);
        let d = decode(&p, values.len());
        assert_eq!(d[..2], values[..2]);
        assert!(d[2].is_nan());
        assert_eq!(d[3..], values[3..]);
    }

    #[test]
    fn non_finite_values_stay_half() {
        let p = float_payload(&[f32::NAN, f32::INFINITY, 65504.0]).unwrap();
        assert_eq!(p.kind, FloatKind::F16);
        let d = decode(&p, 3);
        assert!(d[0].is_nan());
        assert_eq!(d[1..], [f32::INFINITY, 65504.0]);
    }
}
