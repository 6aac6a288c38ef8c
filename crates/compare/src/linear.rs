//! The in-memory image every comparison works on.

use crate::CompareError;

/// A linear-light RGB image with optional alpha.
///
/// Row-major, row 0 on top, `rgb[y * width + x]`. Values are scene-linear (the
/// sRGB curve of a PNG has been removed), not clamped, not tone mapped. Alpha is
/// the covered fraction of the pixel; EXR colour stays as stored (premultiplied by
/// convention), PNG colour too (straight alpha, PNG's convention).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearImage {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<[f32; 3]>,
    pub alpha: Option<Vec<f32>>,
}

impl LinearImage {
    /// A black image without alpha.
    #[must_use]
    pub fn new(width: usize, height: usize) -> Self {
        LinearImage { width, height, rgb: vec![[0.0; 3]; width * height], alpha: None }
    }

    /// An image whose pixel (x, y) is `f(x, y)`; no alpha.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> [f32; 3]) -> Self {
        let mut rgb = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                rgb.push(f(x, y));
            }
        }
        LinearImage { width, height, rgb, alpha: None }
    }

    /// Number of pixels.
    #[must_use]
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The colour of pixel (x, y).
    #[must_use]
    pub fn pixel(&self, x: usize, y: usize) -> [f32; 3] {
        self.rgb[y * self.width + x]
    }

    /// The image with every channel multiplied by `k` (alpha unchanged).
    #[must_use]
    pub fn scaled(&self, k: f32) -> LinearImage {
        LinearImage {
            width: self.width,
            height: self.height,
            rgb: self.rgb.iter().map(|p| [p[0] * k, p[1] * k, p[2] * k]).collect(),
            alpha: self.alpha.clone(),
        }
    }

    /// Checks that the buffers match width × height (a hand-built image may not).
    pub(crate) fn check_buffers(&self, what: &str) -> Result<(), CompareError> {
        let n = self.len();
        let alpha_ok = self.alpha.as_ref().is_none_or(|a| a.len() == n);
        if self.rgb.len() != n || !alpha_ok {
            return Err(CompareError::InvalidArgument(format!(
                "{what}: {}x{} image holds {} colour and {} alpha values",
                self.width,
                self.height,
                self.rgb.len(),
                self.alpha.as_ref().map_or(0, Vec::len)
            )));
        }
        Ok(())
    }
}

/// Errors unless both images have the same size; `test`/`reference` label them.
pub(crate) fn check_same_size(
    test: &LinearImage,
    reference: &LinearImage,
    test_label: &str,
    ref_label: &str,
) -> Result<(), CompareError> {
    test.check_buffers(test_label)?;
    reference.check_buffers(ref_label)?;
    if test.width != reference.width || test.height != reference.height {
        return Err(CompareError::SizeMismatch {
            test: test_label.to_string(),
            reference: ref_label.to_string(),
            test_size: (test.width, test.height),
            ref_size: (reference.width, reference.height),
        });
    }
    Ok(())
}

/// Rec. 709 / sRGB luminance of a linear colour.
pub(crate) fn luminance(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// Largest |value| over R, G, B.
pub(crate) fn max_abs3(c: [f32; 3]) -> f32 {
    c[0].abs().max(c[1].abs()).max(c[2].abs())
}

/// Largest |t − r| over R, G, B; NaN when any channel difference is NaN
/// (plain `f32::max` would hide it).
pub(crate) fn max_channel_diff(t: [f32; 3], r: [f32; 3]) -> f32 {
    let mut m = 0.0f32;
    for c in 0..3 {
        let d = (t[c] - r[c]).abs();
        if d.is_nan() {
            return f32::NAN;
        }
        m = m.max(d);
    }
    m
}

/// v ≤ limit, and false when either is NaN: "not within" is how NaN fails a bound.
pub(crate) fn within<T: PartialOrd>(v: T, limit: T) -> bool {
    v <= limit
}
