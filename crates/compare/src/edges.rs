//! Edge pixels of a reference: silhouettes and shadow boundaries, where two
//! renderers' epsilons may legitimately flip a pixel.

use crate::LinearImage;
use crate::linear::max_abs3;

/// The refcase rule's edge test, per pixel: the 3 × 3 neighbourhood (cut at the
/// image border) of the pixel in `reference` spans, in R, G or B, more than
/// `edge_jump · (1 + max |ref| of the pixel)`.
#[must_use]
pub fn edge_mask(reference: &LinearImage, edge_jump: f32) -> Vec<bool> {
    let (w, h) = (reference.width, reference.height);
    let mut mask = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for yy in y.saturating_sub(1)..(y + 2).min(h) {
                for xx in x.saturating_sub(1)..(x + 2).min(w) {
                    let p = reference.rgb[yy * w + xx];
                    for c in 0..3 {
                        lo[c] = lo[c].min(p[c]);
                        hi[c] = hi[c].max(p[c]);
                    }
                }
            }
            let limit = edge_jump * (1.0 + max_abs3(reference.rgb[y * w + x]));
            mask[y * w + x] = (0..3).any(|c| hi[c] - lo[c] > limit);
        }
    }
    mask
}

/// Pixels within `n` pixels (Chebyshev distance) of an edge of `reference`, for
/// `--ignore-edges N`. An edge is where [`edge_mask`] (jump 0.02) fires or, when
/// the reference has alpha, where alpha spans more than 0.02 in the 3 × 3
/// neighbourhood. Both sides of a jump are edge pixels, so `n` = 1 is exactly
/// those; each further step grows the band by one pixel. `n` = 0: nothing.
#[must_use]
pub fn edge_band(reference: &LinearImage, n: usize) -> Vec<bool> {
    let (w, h) = (reference.width, reference.height);
    if n == 0 {
        return vec![false; w * h];
    }
    let mut mask = edge_mask(reference, 0.02);
    if let Some(alpha) = &reference.alpha {
        for y in 0..h {
            for x in 0..w {
                let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
                for yy in y.saturating_sub(1)..(y + 2).min(h) {
                    for xx in x.saturating_sub(1)..(x + 2).min(w) {
                        lo = lo.min(alpha[yy * w + xx]);
                        hi = hi.max(alpha[yy * w + xx]);
                    }
                }
                if hi - lo > 0.02 {
                    mask[y * w + x] = true;
                }
            }
        }
    }
    dilate(&mask, w, h, n - 1)
}

/// Grows a mask by `r` pixels in every direction (a (2r+1)² square), separably.
pub(crate) fn dilate(mask: &[bool], w: usize, h: usize, r: usize) -> Vec<bool> {
    if r == 0 {
        return mask.to_vec();
    }
    let mut rows = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            rows[y * w + x] = (x.saturating_sub(r)..(x + r + 1).min(w)).any(|xx| mask[y * w + xx]);
        }
    }
    let mut out = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            out[y * w + x] = (y.saturating_sub(r)..(y + r + 1).min(h)).any(|yy| rows[yy * w + x]);
        }
    }
    out
}
