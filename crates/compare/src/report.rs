//! The whole comparison behind `strahl compare`: every metric over all and over
//! covered pixels, before and after the scale fit, FLIP, and the bound checks.

use std::path::Path;

use serde::Serialize;

use crate::bounds::{Bound, BoundCheck, MetricName, Scope};
use crate::edges::edge_band;
use crate::flip::{ExposureRange, FlipMap, FlipParams, hdr_flip, ldr_flip};
use crate::linear::check_same_size;
use crate::metrics::{Metrics, compute_metrics};
use crate::read::{ReadOptions, SourceInfo, read_image_with};
use crate::scale_fit::{fit_scale, unit_hint};
use crate::{CompareError, LinearImage};

/// What to compute.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareOptions {
    /// Bound of [`Metrics::frac_over`]: a pixel is over when its largest channel
    /// error exceeds `threshold · (1 + max |ref|)`. Default 0.01.
    pub threshold: f64,
    /// Leave out pixels within this many pixels of an edge of the reference
    /// (see [`crate::edge_band`]). Default 0.
    pub ignore_edges: usize,
    /// `Some(ev)`: also LDR-FLIP of both images exposed by 2^ev and clamped to
    /// [0, 1], i.e. as a viewer shows them at that exposure. Default `None`.
    pub exposure: Option<f32>,
    /// HDR-FLIP settings; `None` skips FLIP (the slowest part). Default: FLIP's own.
    pub flip: Option<FlipParams>,
    /// Upper bounds to check.
    pub bounds: Vec<Bound>,
    /// EXR layer to read from each file (`None`: choose).
    pub test_layer: Option<String>,
    pub reference_layer: Option<String>,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            threshold: 0.01,
            ignore_edges: 0,
            exposure: None,
            flip: Some(FlipParams::default()),
            bounds: Vec::new(),
            test_layer: None,
            reference_layer: None,
        }
    }
}

/// One input image as the report describes it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImageSummary {
    /// The file, when read from one.
    pub path: Option<String>,
    /// Format, layer and channels, when read from a file.
    pub source: Option<SourceInfo>,
    pub has_alpha: bool,
    /// Pixels with a NaN or infinite channel.
    pub nonfinite_pixels: usize,
}

/// Where the covered-pixel set comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Coverage {
    /// Neither image has alpha: covered = all pixels.
    NoAlpha,
    /// alpha > 0 in the test image.
    Test,
    /// alpha > 0 in the reference.
    Reference,
    /// alpha > 0 in either image.
    Either,
}

/// The scale fit: REFERENCE ≈ k · TEST.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScaleFit {
    /// Least squares over covered pixels; `None` when TEST is black there.
    pub k: Option<f64>,
    /// 1/k.
    pub test_over_reference: Option<f64>,
    /// One sentence when 1/k is near a unit factor (683, π, 4π and inverses).
    pub hint: Option<String>,
    /// Metrics of k·TEST against REFERENCE.
    pub all: Option<Metrics>,
    pub covered: Option<Metrics>,
}

/// HDR-FLIP's settings as used.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FlipSummary {
    pub ppd: f32,
    pub tone_mapper: &'static str,
    pub exposures: Option<ExposureRange>,
}

/// LDR-FLIP at one exposure (`--exposure`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LdrFlipSummary {
    pub exposure: f32,
    pub all: f64,
    pub covered: Option<f64>,
}

/// Everything `strahl compare` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompareReport {
    pub test: ImageSummary,
    pub reference: ImageSummary,
    pub width: usize,
    pub height: usize,
    pub threshold: f64,
    pub ignore_edges: usize,
    /// Pixels left out by `ignore_edges`.
    pub ignored_pixels: usize,
    pub coverage: Coverage,
    /// Metrics over all pixels (less ignored ones).
    pub all: Metrics,
    /// Metrics over covered pixels (less ignored ones).
    pub covered: Metrics,
    pub scale_fit: ScaleFit,
    /// `None` when FLIP was skipped.
    pub flip: Option<FlipSummary>,
    pub flip_ldr: Option<LdrFlipSummary>,
    pub checks: Vec<BoundCheck>,
    /// No bound exceeded.
    pub passed: bool,
}

/// Reads both files and compares them; errors name the file.
pub fn compare_files(test: &Path, reference: &Path, options: &CompareOptions) -> Result<CompareReport, CompareError> {
    compare_files_with_images(test, reference, options).map(|(report, _, _)| report)
}

/// [`compare_files`], also handing back the two images as read (test, reference),
/// e.g. to draw a diff image without reading them again.
pub fn compare_files_with_images(
    test: &Path,
    reference: &Path,
    options: &CompareOptions,
) -> Result<(CompareReport, LinearImage, LinearImage), CompareError> {
    compare_files_full(test, reference, options).map(|c| (c.report, c.test, c.reference))
}

/// A comparison with everything it computed on the way: the report, the two
/// images as read, and the per-pixel HDR-FLIP map (for an HTML report).
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub report: CompareReport,
    pub test: LinearImage,
    pub reference: LinearImage,
    /// `None` when FLIP was skipped.
    pub flip_map: Option<FlipMap>,
}

/// [`compare_files_with_images`], also keeping the HDR-FLIP map.
pub fn compare_files_full(test: &Path, reference: &Path, options: &CompareOptions) -> Result<Comparison, CompareError> {
    let read = |path: &Path, layer: &Option<String>| read_image_with(path, &ReadOptions { layer: layer.clone() });
    let (t, t_info) = read(test, &options.test_layer)?;
    let (r, r_info) = read(reference, &options.reference_layer)?;
    check_same_size(&t, &r, &test.display().to_string(), &reference.display().to_string())?;
    let (mut report, flip_map) = compare_keeping_flip(&t, &r, options)?;
    report.test.path = Some(test.display().to_string());
    report.test.source = Some(t_info);
    report.reference.path = Some(reference.display().to_string());
    report.reference.source = Some(r_info);
    Ok(Comparison { report, test: t, reference: r, flip_map })
}

/// Compares two images in memory (see [`CompareReport`]).
pub fn compare(
    test: &LinearImage,
    reference: &LinearImage,
    options: &CompareOptions,
) -> Result<CompareReport, CompareError> {
    compare_keeping_flip(test, reference, options).map(|(report, _)| report)
}

/// [`compare`], also handing back the HDR-FLIP map it averaged (`None` when
/// FLIP was skipped), so that a report can show it without computing it twice.
pub fn compare_keeping_flip(
    test: &LinearImage,
    reference: &LinearImage,
    options: &CompareOptions,
) -> Result<(CompareReport, Option<FlipMap>), CompareError> {
    check_same_size(test, reference, "test", "reference")?;
    if !(options.threshold.is_finite() && options.threshold >= 0.0) {
        return Err(CompareError::InvalidArgument(format!(
            "--threshold must be a number >= 0, not {}",
            options.threshold
        )));
    }
    if let Some(ev) = options.exposure.filter(|ev| !ev.is_finite()) {
        return Err(CompareError::InvalidArgument(format!("--exposure must be a finite number of stops, not {ev}")));
    }
    if options.flip.is_none() && options.bounds.iter().any(|b| b.metric == MetricName::Flip) {
        return Err(CompareError::InvalidArgument("a bound on flip needs FLIP, which was switched off".into()));
    }
    let n = test.len();

    let ignored = edge_band(reference, options.ignore_edges);
    let ignored_pixels = ignored.iter().filter(|&&b| b).count();
    let all_mask: Vec<bool> = ignored.iter().map(|&b| !b).collect();
    let (coverage, covered_raw) = coverage(test, reference);
    let covered_mask: Vec<bool> = (0..n).map(|i| all_mask[i] && covered_raw[i]).collect();

    let flip_map = match &options.flip {
        Some(p) => Some(hdr_flip(test, reference, p)?),
        None => None,
    };
    let flip_values = flip_map.as_ref().map(|m| m.values.as_slice());
    let all = compute_metrics(test, reference, Some(&all_mask), options.threshold, flip_values);
    let covered = compute_metrics(test, reference, Some(&covered_mask), options.threshold, flip_values);

    let k = fit_scale(test, reference, Some(&covered_mask));
    let scale_fit = match k {
        Some(k) => {
            let scaled = test.scaled(k as f32);
            let scaled_flip = match &options.flip {
                Some(p) => Some(hdr_flip(&scaled, reference, p)?),
                None => None,
            };
            let sf = scaled_flip.as_ref().map(|m| m.values.as_slice());
            let s_all = compute_metrics(&scaled, reference, Some(&all_mask), options.threshold, sf);
            let s_cov = compute_metrics(&scaled, reference, Some(&covered_mask), options.threshold, sf);
            // A hint only where scaling explains most of the difference.
            let explains = s_cov.rmse <= 0.5 * covered.rmse;
            ScaleFit {
                k: Some(k),
                test_over_reference: Some(1.0 / k),
                hint: if explains { unit_hint(k) } else { None },
                all: Some(s_all),
                covered: Some(s_cov),
            }
        }
        None => ScaleFit { k: None, test_over_reference: None, hint: None, all: None, covered: None },
    };

    let flip_ldr = match (options.exposure, &options.flip) {
        (Some(ev), Some(p)) => {
            let m = ev.exp2();
            let map = ldr_flip(&test.scaled(m), &reference.scaled(m), p.ppd)?;
            Some(LdrFlipSummary {
                exposure: ev,
                all: map.mean_over(&all_mask).unwrap_or(0.0),
                covered: map.mean_over(&covered_mask),
            })
        }
        _ => None,
    };

    let summary = |img: &LinearImage| ImageSummary {
        path: None,
        source: None,
        has_alpha: img.alpha.is_some(),
        nonfinite_pixels: img.rgb.iter().filter(|p| p.iter().any(|v| !v.is_finite())).count(),
    };
    let mut report = CompareReport {
        test: summary(test),
        reference: summary(reference),
        width: test.width,
        height: test.height,
        threshold: options.threshold,
        ignore_edges: options.ignore_edges,
        ignored_pixels,
        coverage,
        all,
        covered,
        scale_fit,
        flip: options.flip.map(|p| FlipSummary {
            ppd: p.ppd,
            tone_mapper: "ACES",
            exposures: flip_map.as_ref().and_then(|m| m.exposures),
        }),
        flip_ldr,
        checks: Vec::new(),
        passed: true,
    };
    report.checks = options.bounds.iter().map(|b| check(&report, b)).collect();
    report.passed = report.checks.iter().all(|c| !c.exceeded);
    Ok((report, flip_map))
}

/// The covered pixels: alpha > 0 wherever an image has alpha.
fn coverage(test: &LinearImage, reference: &LinearImage) -> (Coverage, Vec<bool>) {
    let n = test.len();
    match (&test.alpha, &reference.alpha) {
        (None, None) => (Coverage::NoAlpha, vec![true; n]),
        (Some(a), None) => (Coverage::Test, a.iter().map(|&v| v > 0.0).collect()),
        (None, Some(a)) => (Coverage::Reference, a.iter().map(|&v| v > 0.0).collect()),
        (Some(a), Some(b)) => (Coverage::Either, a.iter().zip(b).map(|(&x, &y)| x > 0.0 || y > 0.0).collect()),
    }
}

fn check(report: &CompareReport, bound: &Bound) -> BoundCheck {
    let metrics = match bound.scope {
        Scope::All => Some(&report.all),
        Scope::Covered => Some(&report.covered),
        Scope::ScaledAll => report.scale_fit.all.as_ref(),
        Scope::ScaledCovered => report.scale_fit.covered.as_ref(),
    };
    let value = metrics.and_then(|m| bound.metric.value(m));
    BoundCheck {
        bound: bound.clone(),
        value,
        // NaN and "not available" both fail.
        exceeded: !value.is_some_and(|v| v <= bound.limit),
    }
}
