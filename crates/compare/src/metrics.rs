//! Pixel error statistics over a chosen set of pixels.
//!
//! All differences are TEST − REFERENCE in linear units, per R, G, B channel;
//! "over the pixels" means every channel of every pixel in the set.

use serde::Serialize;

use crate::LinearImage;
use crate::linear::{max_abs3, max_channel_diff, within};

/// Denominator offset of the relative MSE, (t − r)² / (r² + ε): keeps black
/// reference pixels from dominating (the usual ε of rendering papers).
pub const REL_MSE_EPS: f64 = 0.01;

/// Error statistics of one pixel set. NaN in the input propagates into every
/// sum (JSON shows it as null); see `nonfinite` in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Number of pixels in the set.
    pub pixels: usize,
    /// Mean squared error.
    pub mse: f64,
    /// √mse.
    pub rmse: f64,
    /// Mean of (t − r)² / (r² + 0.01).
    pub rel_mse: f64,
    /// 10·log10(1 / mse) in dB: peak 1.0 = display white. Infinite (JSON null)
    /// when the images are equal.
    pub psnr: f64,
    /// Mean |t − r|.
    pub mean_abs: f64,
    /// Largest |t − r|.
    pub max_abs: f64,
    /// Pixel (x, y) of the largest |t − r|.
    pub max_abs_at: Option<[usize; 2]>,
    /// Fraction of pixels with max-channel |t − r| > threshold·(1 + max |ref|).
    pub frac_over: f64,
    /// Mean FLIP (HDR-FLIP for the main report) over the set, when computed.
    pub flip: Option<f64>,
}

/// Metrics over the pixels where `mask` is true (all pixels without one).
/// `threshold` is the bound of [`Metrics::frac_over`]; `flip` a per-pixel FLIP map to average.
#[must_use]
pub fn compute_metrics(
    test: &LinearImage,
    reference: &LinearImage,
    mask: Option<&[bool]>,
    threshold: f64,
    flip: Option<&[f32]>,
) -> Metrics {
    let (mut n, mut over) = (0usize, 0usize);
    let (mut sq, mut rel, mut abs) = (0.0f64, 0.0f64, 0.0f64);
    let mut max_abs = 0.0f64;
    let mut max_at = None;
    let mut flip_sum = 0.0f64;
    for i in 0..test.len().min(reference.len()) {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        n += 1;
        let (t, r) = (test.rgb[i], reference.rgb[i]);
        for c in 0..3 {
            let (tc, rc) = (t[c] as f64, r[c] as f64);
            let d = tc - rc;
            sq += d * d;
            rel += d * d / (rc * rc + REL_MSE_EPS);
            abs += d.abs();
            // NaN sticks: a NaN pixel is the worst pixel.
            if d.abs() > max_abs || (d.is_nan() && !max_abs.is_nan()) || max_at.is_none() {
                max_abs = d.abs();
                max_at = Some([i % test.width, i / test.width]);
            }
        }
        let err = max_channel_diff(t, r) as f64;
        if !within(err, threshold * (1.0 + max_abs3(r) as f64)) {
            over += 1;
        }
        if let Some(f) = flip {
            flip_sum += f[i] as f64;
        }
    }
    let values = (3 * n).max(1) as f64;
    let mse = sq / values;
    Metrics {
        pixels: n,
        mse,
        rmse: mse.sqrt(),
        rel_mse: rel / values,
        psnr: if n == 0 { f64::NAN } else { -10.0 * mse.log10() },
        mean_abs: abs / values,
        max_abs,
        max_abs_at: max_at,
        frac_over: over as f64 / n.max(1) as f64,
        flip: flip.map(|_| flip_sum / n.max(1) as f64),
    }
}
