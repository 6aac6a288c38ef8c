//! FLIP, the perceptual difference of "FLIP: A Difference Evaluator for
//! Alternating Images" (Andersson et al., HPG 2020), and HDR-FLIP for linear
//! input ("Visualizing Errors in Rendered High Dynamic Range Images", EG 2021).
//!
//! Per pixel, in [0, 1]: 0 for identical images, about 1 for the largest visible
//! difference. The pipeline: opponent colour space (YCxCz), contrast-sensitivity
//! filtering, Hunt-adjusted CIELab and the HyAB distance for colour; edge and point
//! detectors on the achromatic channel for features; error = colour^(1 − feature).
//! HDR-FLIP tone maps both images (ACES fit) at a range of exposures derived from
//! the reference and keeps the per-pixel maximum. Constants are the paper's; the
//! exposure range clamps the median luminance to f32::EPSILON as NVIDIA's tool
//! does, so images with a mostly black background work.
//!
//! Computation is in f32 like the reference implementation; results agree with
//! NVIDIA's `flip-evaluator` 1.7 to about 1e-6 per pixel (tests/flip.rs).

// The paper's constants are kept digit for digit, beyond f32 precision.
#![allow(clippy::excessive_precision)]

use rayon::prelude::*;
use serde::Serialize;

use crate::linear::{check_same_size, luminance};
use crate::{CompareError, LinearImage};

/// Viewing conditions and exposure range.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FlipParams {
    /// Pixels per degree of visual angle. Default 67.02: a 0.7 m wide 4K monitor
    /// seen from 0.7 m, FLIP's default.
    pub ppd: f32,
    /// HDR-FLIP exposure range in stops; `None`: derived from the reference.
    pub start_exposure: Option<f32>,
    pub stop_exposure: Option<f32>,
    /// Number of exposures; `None`: max(2, ⌈stop − start⌉).
    pub num_exposures: Option<usize>,
}

impl Default for FlipParams {
    fn default() -> Self {
        // The same f32 expression as FLIP's default, so the value matches bit for bit.
        let ppd = 0.7f32 * (3840.0f32 / 0.7f32) * (std::f32::consts::PI / 180.0f32);
        FlipParams { ppd, start_exposure: None, stop_exposure: None, num_exposures: None }
    }
}

/// The exposures HDR-FLIP evaluated, in stops (2^e multiplies the linear image).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ExposureRange {
    pub start: f32,
    pub stop: f32,
    pub count: usize,
}

/// A per-pixel FLIP error map, row-major like [`LinearImage`].
#[derive(Clone, Debug, PartialEq)]
pub struct FlipMap {
    pub width: usize,
    pub height: usize,
    pub values: Vec<f32>,
    /// Set by [`hdr_flip`].
    pub exposures: Option<ExposureRange>,
}

impl FlipMap {
    /// Mean over all pixels (0 for an empty map).
    #[must_use]
    pub fn mean(&self) -> f64 {
        if self.values.is_empty() {
            return 0.0;
        }
        self.values.iter().map(|&v| v as f64).sum::<f64>() / self.values.len() as f64
    }

    /// Mean over the pixels where `mask` is true; `None` when there are none.
    #[must_use]
    pub fn mean_over(&self, mask: &[bool]) -> Option<f64> {
        let (mut sum, mut n) = (0.0f64, 0usize);
        for (&v, &m) in self.values.iter().zip(mask) {
            if m {
                sum += v as f64;
                n += 1;
            }
        }
        (n > 0).then(|| sum / n as f64)
    }
}

/// LDR-FLIP of two linear images, each clamped to [0, 1] first (what a display shows).
/// For sRGB-encoded LDR images, decode them first (PNG input already is).
pub fn ldr_flip(test: &LinearImage, reference: &LinearImage, ppd: f32) -> Result<FlipMap, CompareError> {
    check_same_size(test, reference, "test", "reference")?;
    let clamp = |img: &LinearImage| -> Vec<[f32; 3]> { img.rgb.iter().map(|p| p.map(clamp01)).collect() };
    let filters = Filters::new(ppd);
    let values = ldr_flip_linear(&clamp(reference), &clamp(test), reference.width, reference.height, &filters);
    Ok(FlipMap { width: reference.width, height: reference.height, values, exposures: None })
}

/// HDR-FLIP of two linear HDR images. Negative and NaN values count as 0 and
/// values above 65504 as 65504 (FLIP is defined for non-negative radiance).
pub fn hdr_flip(test: &LinearImage, reference: &LinearImage, params: &FlipParams) -> Result<FlipMap, CompareError> {
    check_same_size(test, reference, "test", "reference")?;
    let sanitize = |img: &LinearImage| -> Vec<[f32; 3]> {
        img.rgb.iter().map(|p| p.map(|v| if v.is_nan() { 0.0 } else { v.clamp(0.0, 65504.0) })).collect()
    };
    let (r, t) = (sanitize(reference), sanitize(test));
    let (w, h) = (reference.width, reference.height);

    let (auto_start, auto_stop) = exposure_range(&r);
    let start = params.start_exposure.unwrap_or(auto_start);
    let stop = params.stop_exposure.unwrap_or(auto_stop).max(start);
    let count = params.num_exposures.unwrap_or_else(|| (stop - start).ceil().max(2.0) as usize).max(2);
    let step = (stop - start) / (count - 1) as f32;

    let filters = Filters::new(params.ppd);
    let mut best = vec![0.0f32; w * h];
    let tone = |img: &[[f32; 3]], m: f32| -> Vec<[f32; 3]> {
        img.par_iter().map(|p| p.map(|v| clamp01(aces(v * m)))).collect()
    };
    for i in 0..count {
        let m = (start + i as f32 * step).exp2();
        let e = ldr_flip_linear(&tone(&r, m), &tone(&t, m), w, h, &filters);
        for (b, v) in best.iter_mut().zip(e) {
            if v > *b {
                *b = v;
            }
        }
    }
    Ok(FlipMap { width: w, height: h, values: best, exposures: Some(ExposureRange { start, stop, count }) })
}

// ---- constants of the paper -------------------------------------------------

/// Colour pipeline exponent (q_c), break point (p_c) and its target (p_t).
const QC: f32 = 0.7;
const PC: f32 = 0.4;
const PT: f32 = 0.95;
/// Feature detector width in degrees (w); its exponent q_f = 0.5 is a square root below.
const FEATURE_WIDTH: f32 = 0.082;

/// Contrast sensitivity as sums of Gaussians a·sqrt(π/b)·exp(−π²x²/b), x in
/// degrees: achromatic (one), red–green (one), blue–yellow (two).
const CSF_Y: (f32, f32) = (1.0, 0.0047);
const CSF_CX: (f32, f32) = (1.0, 0.0053);
const CSF_CZ1: (f32, f32) = (34.1, 0.04);
const CSF_CZ2: (f32, f32) = (13.5, 0.025);
/// The widest of the b values sets the filter radius.
const CSF_B_MAX: f32 = 0.04;

/// D65 white in XYZ, and its reciprocal.
const WHITE: [f32; 3] = [0.950428545, 1.0, 1.088900371];
const INV_WHITE: [f32; 3] = [1.052156925, 1.0, 0.918357670];

/// ACES filmic fit (Narkowicz) with its 0.6 pre-exposure folded in:
/// (a x² + b x + c) / (d x² + e x + f).
const ACES: [f32; 6] = [0.6 * 0.6 * 2.51, 0.6 * 0.03, 0.0, 0.6 * 0.6 * 2.43, 0.6 * 0.59, 0.14];

fn clamp01(v: f32) -> f32 {
    v.clamp(0.0, 1.0)
}

fn aces(x: f32) -> f32 {
    let [a, b, c, d, e, f] = ACES;
    (x * x * a + x * b + c) / (x * x * d + x * e + f)
}

/// Start and stop exposure from the reference: the brightest pixel maps to where
/// the tone curve reaches 0.85, and so does the median pixel at the other end.
fn exposure_range(reference: &[[f32; 3]]) -> (f32, f32) {
    let t = 0.85f32;
    let [a, b, c, d, e, f] = ACES;
    let (qa, qb, qc) = (a - t * d, b - t * e, c - t * f);
    let x_max = if qa == 0.0 {
        -qc / qb
    } else {
        let d1 = -0.5 * (qb / qa);
        d1 + (d1 * d1 - qc / qa).sqrt()
    };
    let mut lum: Vec<f32> = reference.iter().map(|&p| luminance(p)).collect();
    if lum.is_empty() {
        return (0.0, 0.0);
    }
    let y_max = lum.iter().copied().fold(f32::NEG_INFINITY, f32::max).max(f32::EPSILON);
    let mid = lum.len() / 2;
    let (_, median, _) = lum.select_nth_unstable_by(mid, f32::total_cmp);
    let y_median = median.max(f32::EPSILON);
    ((x_max / y_max).log2(), (x_max / y_median).log2())
}

// ---- colour conversions (linear sRGB primaries, D65) ------------------------

fn rgb_to_xyz(c: [f32; 3]) -> [f32; 3] {
    let m = [
        [10135552.0 / 24577794.0, 8788810.0 / 24577794.0, 4435075.0 / 24577794.0],
        [2613072.0 / 12288897.0, 8788810.0 / 12288897.0, 887015.0 / 12288897.0],
        [1425312.0 / 73733382.0, 8788810.0 / 73733382.0, 70074185.0 / 73733382.0],
    ];
    mat3(&m, c)
}

fn xyz_to_rgb(c: [f32; 3]) -> [f32; 3] {
    let m = [
        [3.241003275, -1.537398934, -0.498615861],
        [-0.969224334, 1.875930071, 0.041554224],
        [0.055639423, -0.204011202, 1.057148933],
    ];
    mat3(&m, c)
}

fn mat3(m: &[[f32; 3]; 3], c: [f32; 3]) -> [f32; 3] {
    [
        m[0][0] * c[0] + m[0][1] * c[1] + m[0][2] * c[2],
        m[1][0] * c[0] + m[1][1] * c[1] + m[1][2] * c[2],
        m[2][0] * c[0] + m[2][1] * c[1] + m[2][2] * c[2],
    ]
}

/// XYZ → YCxCz, the linear opponent space the CSF filters work in.
fn xyz_to_ycxcz(c: [f32; 3]) -> [f32; 3] {
    let (x, y, z) = (c[0] * INV_WHITE[0], c[1] * INV_WHITE[1], c[2] * INV_WHITE[2]);
    [116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)]
}

fn ycxcz_to_xyz(c: [f32; 3]) -> [f32; 3] {
    let y = (c[0] + 16.0) / 116.0;
    let x = y + c[1] / 500.0;
    let z = y - c[2] / 200.0;
    [x * WHITE[0], y * WHITE[1], z * WHITE[2]]
}

fn xyz_to_lab(c: [f32; 3]) -> [f32; 3] {
    let delta = 6.0f32 / 29.0;
    let f = |t: f32| {
        if t > delta * delta * delta { t.cbrt() } else { t / (3.0 * delta * delta) + 4.0 / 29.0 }
    };
    let (fx, fy, fz) = (f(c[0] * INV_WHITE[0]), f(c[1] * INV_WHITE[1]), f(c[2] * INV_WHITE[2]));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// Hunt effect: chroma shrinks with lightness.
fn hunt(lab: [f32; 3]) -> [f32; 3] {
    [lab[0], 0.01 * lab[0] * lab[1], 0.01 * lab[0] * lab[2]]
}

/// HyAB: city-block in lightness, Euclidean in the chroma plane.
fn hyab(p: [f32; 3], q: [f32; 3]) -> f32 {
    (p[0] - q[0]).abs() + ((p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2])).sqrt()
}

/// The largest colour difference, between pure green and pure blue, raised to q_c.
fn max_colour_distance() -> f32 {
    let g = hunt(xyz_to_lab(rgb_to_xyz([0.0, 1.0, 0.0])));
    let b = hunt(xyz_to_lab(rgb_to_xyz([0.0, 0.0, 1.0])));
    hyab(g, b).powf(QC)
}

// ---- filters ----------------------------------------------------------------

/// One-dimensional kernels, odd length, centre in the middle. 2-D filtering is
/// separable: a row pass, then a column pass.
struct Filters {
    /// Achromatic and red–green contrast sensitivity, each summing to 1.
    y: Vec<f32>,
    cx: Vec<f32>,
    /// The two blue–yellow Gaussians, each the square root of its 2-D amplitude
    /// so that a row and a column pass multiply back to it.
    cz1: Vec<f32>,
    cz2: Vec<f32>,
    /// Feature detectors: Gaussian, its first and its second derivative.
    g: Vec<f32>,
    dg: Vec<f32>,
    ddg: Vec<f32>,
}

impl Filters {
    fn new(ppd: f32) -> Self {
        let pi = std::f32::consts::PI;
        let pi2 = pi * pi;
        let radius = (3.0 * (CSF_B_MAX / (2.0 * pi2)).sqrt() * ppd).ceil() as i32;
        let gauss = |x2: f32, (a, b): (f32, f32)| a * (pi / b).sqrt() * (-pi2 * x2 / b).exp();
        let gauss_sqrt = |x2: f32, (a, b): (f32, f32)| (a * (pi / b).sqrt()).sqrt() * (-pi2 * x2 / b).exp();

        let x2s: Vec<f32> = (-radius..=radius)
            .map(|i| {
                let x = i as f32 / ppd; // degrees
                x * x
            })
            .collect();
        let mut y: Vec<f32> = x2s.iter().map(|&x2| gauss(x2, CSF_Y)).collect();
        let mut cx: Vec<f32> = x2s.iter().map(|&x2| gauss(x2, CSF_CX)).collect();
        let mut cz1: Vec<f32> = x2s.iter().map(|&x2| gauss_sqrt(x2, CSF_CZ1)).collect();
        let mut cz2: Vec<f32> = x2s.iter().map(|&x2| gauss_sqrt(x2, CSF_CZ2)).collect();
        // Achromatic and red–green sum to 1; the blue–yellow pair is scaled so
        // that the 2-D sum S1² + S2² is 1.
        let (sy, scx) = (y.iter().sum::<f32>(), cx.iter().sum::<f32>());
        let (s1, s2) = (cz1.iter().sum::<f32>(), cz2.iter().sum::<f32>());
        let scz = 1.0 / (s1 * s1 + s2 * s2).sqrt();
        y.iter_mut().for_each(|w| *w /= sy);
        cx.iter_mut().for_each(|w| *w /= scx);
        cz1.iter_mut().for_each(|w| *w *= scz);
        cz2.iter_mut().for_each(|w| *w *= scz);

        let sd = 0.5 * FEATURE_WIDTH * ppd; // pixels
        let fr = (3.0 * sd).ceil() as i32;
        let xs: Vec<f32> = (-fr..=fr).map(|i| i as f32).collect();
        let mut g: Vec<f32> = xs.iter().map(|&x| (-(x * x) / (2.0 * sd * sd)).exp()).collect();
        let mut dg: Vec<f32> = xs.iter().zip(&g).map(|(&x, &g)| -x * g).collect();
        let mut ddg: Vec<f32> = xs.iter().zip(&g).map(|(&x, &g)| (x * x / (sd * sd) - 1.0) * g).collect();
        // The Gaussian sums to 1; each derivative's positive lobe to 1, its negative to −1.
        let g_sum: f32 = g.iter().sum();
        g.iter_mut().for_each(|w| *w /= g_sum);
        for k in [&mut dg, &mut ddg] {
            let pos: f32 = k.iter().filter(|&&v| v > 0.0).sum();
            let neg: f32 = -k.iter().filter(|&&v| v <= 0.0).sum::<f32>();
            k.iter_mut().for_each(|w| *w /= if *w > 0.0 { pos } else { neg });
        }
        Filters { y, cx, cz1, cz2, g, dg, ddg }
    }
}

/// Convolves every row with `kernel`, clamping at the left and right border.
/// Taps are added in kernel order, each as one pass over the row, which the
/// compiler vectorises.
fn conv_rows(src: &[f32], w: usize, kernel: &[f32]) -> Vec<f32> {
    let r = kernel.len() / 2;
    let mut out = vec![0.0f32; src.len()];
    out.par_chunks_mut(w).zip(src.par_chunks(w)).for_each_init(
        || vec![0.0f32; w + 2 * r],
        |padded, (out_row, row)| {
            padded[..r].fill(row[0]);
            padded[r..r + w].copy_from_slice(row);
            padded[r + w..].fill(row[w - 1]);
            for (k, &wk) in kernel.iter().enumerate() {
                for (o, &v) in out_row.iter_mut().zip(&padded[k..k + w]) {
                    *o += wk * v;
                }
            }
        },
    );
    out
}

/// Convolves every column with `kernel`, clamping at the top and bottom border.
fn conv_cols(src: &[f32], w: usize, kernel: &[f32]) -> Vec<f32> {
    let h = src.len() / w;
    let r = kernel.len() as isize / 2;
    let mut out = vec![0.0f32; src.len()];
    out.par_chunks_mut(w).enumerate().for_each(|(y, out_row)| {
        for (k, &wk) in kernel.iter().enumerate() {
            let sy = (y as isize + k as isize - r).clamp(0, h as isize - 1) as usize;
            for (o, &v) in out_row.iter_mut().zip(&src[sy * w..sy * w + w]) {
                *o += wk * v;
            }
        }
    });
    out
}

/// Y, Cx, Cz planes of a linear image.
fn opponent_planes(img: &[[f32; 3]]) -> [Vec<f32>; 3] {
    let mut planes = [vec![0.0f32; img.len()], vec![0.0f32; img.len()], vec![0.0f32; img.len()]];
    for (i, &p) in img.iter().enumerate() {
        let o = xyz_to_ycxcz(rgb_to_xyz(p));
        for c in 0..3 {
            planes[c][i] = o[c];
        }
    }
    planes
}

/// Colour pipeline of one image: CSF filtering of the opponent planes, back to
/// clamped linear RGB, then Hunt-adjusted CIELab per pixel.
fn csf_lab(opp: &[Vec<f32>; 3], w: usize, f: &Filters) -> Vec<[f32; 3]> {
    let y = conv_cols(&conv_rows(&opp[0], w, &f.y), w, &f.y);
    let cx = conv_cols(&conv_rows(&opp[1], w, &f.cx), w, &f.cx);
    let cz1 = conv_cols(&conv_rows(&opp[2], w, &f.cz1), w, &f.cz1);
    let cz2 = conv_cols(&conv_rows(&opp[2], w, &f.cz2), w, &f.cz2);
    (0..y.len())
        .into_par_iter()
        .map(|i| {
            let rgb = xyz_to_rgb(ycxcz_to_xyz([y[i], cx[i], cz1[i] + cz2[i]])).map(clamp01);
            hunt(xyz_to_lab(rgb_to_xyz(rgb)))
        })
        .collect()
}

/// Feature pipeline of one image: edge and point strength of the achromatic
/// channel normalised to [0, 1].
fn features(y_plane: &[f32], w: usize, f: &Filters) -> (Vec<f32>, Vec<f32>) {
    let grey: Vec<f32> = y_plane.iter().map(|&v| (v + 16.0) / 116.0).collect();
    let dx = conv_cols(&conv_rows(&grey, w, &f.dg), w, &f.g);
    let ddx = conv_cols(&conv_rows(&grey, w, &f.ddg), w, &f.g);
    let smooth = conv_rows(&grey, w, &f.g);
    let dy = conv_cols(&smooth, w, &f.dg);
    let ddy = conv_cols(&smooth, w, &f.ddg);
    let edge = dx.iter().zip(&dy).map(|(a, b)| (a * a + b * b).sqrt()).collect();
    let point = ddx.iter().zip(&ddy).map(|(a, b)| (a * a + b * b).sqrt()).collect();
    (edge, point)
}

/// FLIP of two linear images already in [0, 1].
fn ldr_flip_linear(reference: &[[f32; 3]], test: &[[f32; 3]], w: usize, h: usize, filters: &Filters) -> Vec<f32> {
    if w == 0 || h == 0 {
        return Vec::new();
    }
    let (r_opp, t_opp) = (opponent_planes(reference), opponent_planes(test));
    let (r_lab, t_lab) = (csf_lab(&r_opp, w, filters), csf_lab(&t_opp, w, filters));
    let (r_edge, r_point) = features(&r_opp[0], w, filters);
    let (t_edge, t_point) = features(&t_opp[0], w, filters);

    let cmax = max_colour_distance();
    let pccmax = PC * cmax;
    (0..w * h)
        .into_par_iter()
        .map(|i| {
            let dist = hyab(r_lab[i], t_lab[i]);
            if dist == 0.0 {
                // Same colour: 0 whatever the features (most of a background).
                return 0.0;
            }
            let d = dist.powf(QC);
            // Compress large differences: [0, p_c·cmax) → [0, p_t), the rest → [p_t, 1].
            let colour = if d < pccmax { d * PT / pccmax } else { PT + (d - pccmax) / (cmax - pccmax) * (1.0 - PT) };
            let edge = (r_edge[i] - t_edge[i]).abs();
            let point = (r_point[i] - t_point[i]).abs();
            // q_f = 0.5: a square root.
            let feature = (std::f32::consts::FRAC_1_SQRT_2 * edge.max(point)).sqrt();
            colour.powf(1.0 - feature)
        })
        .collect()
}
