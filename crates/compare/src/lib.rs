//! # strahl-compare
//!
//! Reads linear images (EXR, PNG) and judges one against another: pixel error
//! metrics, FLIP/HDR-FLIP, a least-squares scale fit that recognises unit
//! mismatches, false-colour diff images, and the pass/fail rule of the project's
//! reference cases (`shared/refcases/README.md`).
//!
//! Images are [`LinearImage`]s: linear light, row 0 on top. Errors name the file
//! and what is wrong; nothing here prints.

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
    read_case_tolerances, refcase_verdict,
};
pub use report::{
    CompareOptions, CompareReport, Coverage, FlipSummary, ImageSummary, LdrFlipSummary, ScaleFit, compare,
    compare_files, compare_files_with_images,
};
pub use scale_fit::{HINT_TOLERANCE, fit_scale, unit_hint};
pub use strahl_image::{linear_to_srgb, srgb_to_linear};
pub use text::format_report;
