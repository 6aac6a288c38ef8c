//! # strahl-compare
//!
//! Reads linear images (EXR, PNG) and judges one against another: pixel error
//! metrics, FLIP/HDR-FLIP, a least-squares scale fit that recognises unit
//! mismatches, false-colour diff images, a self-contained HTML report to
//! inspect a comparison in a browser, and the pass/fail rule of the project's
//! reference cases (`shared/refcases/README.md`).
//!
//! Images are [`LinearImage`]s: linear light, row 0 on top. Errors name the file
//! and what is wrong; nothing here prints.
//!
//! ```
//! use strahl_compare::{CompareOptions, LinearImage, compare};
//! // A reference, and a test image that is the reference at 683× the
//! // brightness (one rendered with the other light unit).
//! let reference = LinearImage::from_fn(8, 8, |x, y| [x as f32 / 8.0, y as f32 / 8.0, 0.25]);
//! let test = reference.scaled(683.0);
//! let report = compare(&test, &reference, &CompareOptions::default()).unwrap();
//! assert!(report.all.rmse > 1.0);
//! // The scale fit finds the factor and says what it probably means.
//! let k = report.scale_fit.k.unwrap();
//! assert!((k * 683.0 - 1.0).abs() < 1e-6);
//! assert!(report.scale_fit.hint.unwrap().contains("683"));
//! ```

mod bounds;
mod diff_image;
mod edges;
mod error;
mod flip;
mod glyphs;
mod linear;
mod metrics;
mod read;
mod read_exr;
mod read_png;
mod refcase;
mod report;
mod report_html;
mod scale_fit;
mod text;
mod write;

pub use bounds::{Bound, BoundCheck, MetricName, Scope};
pub use diff_image::{
    DECADES, DiffOptions, IGNORED_COLOUR, NAN_COLOUR, Rgb8Image, diff_image, write_diff_png, write_diff_png_with,
};
pub use edges::{edge_band, edge_mask};
pub use error::CompareError;
pub use flip::{ExposureRange, FlipMap, FlipParams, hdr_flip, ldr_flip};
pub use linear::LinearImage;
pub use metrics::{Metrics, REL_MSE_EPS, compute_metrics};
pub use read::{ReadOptions, SourceFormat, SourceInfo, read_image, read_image_with};
pub use refcase::{
    ALPHA_EPS, ALPHA_MAX_MISMATCH, CaseTolerances, CaseVerdict, RefcaseVerdict, Tolerance, judge_refcase,
    read_case_tolerances, refcase_verdict, refcases_dir,
};
pub use report::{
    CompareOptions, CompareReport, Comparison, Coverage, FlipSummary, ImageSummary, LdrFlipSummary, ScaleFit, compare,
    compare_files, compare_files_full, compare_files_with_images, compare_keeping_flip,
};
pub use report_html::{HtmlReportOptions, write_html_report};
pub use scale_fit::{HINT_TOLERANCE, fit_scale, unit_hint};
pub use strahl_image::{linear_to_srgb, srgb_to_linear};
pub use text::{format_report, scale_fit_sentence};
