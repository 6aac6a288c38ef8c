//! `strahl compare --report`: the whole comparison as one self-contained
//! HTML file — the metrics table, and test, reference, |test − reference| and
//! the HDR-FLIP map in four views with synchronised zoom and pan, exposure,
//! a test ⇄ reference flip and a pixel readout.
//!
//! The page makes no request: script and style are inline (page.html,
//! report.css, report.js, embedded at compile time) and the pixels are data
//! in the page (see [`embed`]). Test and reference travel as half floats, so
//! the readout and `window.strahlReport.valueAt` give linear values to half
//! precision. The numbers are the [`CompareReport`] as `--json` prints it;
//! the diff view is [`diff_image`] (its legend drawn in HTML) and the FLIP view the map the report's
//! FLIP mean was computed from.

mod base64;
mod embed;
mod table;
mod template;

use std::io::Write;
use std::path::Path;

use crate::diff_image::{DiffOptions, Rgb8Image, diff_image};
use crate::report::{CompareReport, Comparison};
use crate::text::{describe, format_report};
use crate::write::write_atomically;
use crate::{CompareError, LinearImage};

const PAGE: &str = include_str!("page.html");
const STYLE: &str = include_str!("report.css");
const SCRIPT: &str = include_str!("report.js");

/// How the report is drawn.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HtmlReportOptions {
    /// The diff view's exposure and ignored pixels, as for `--diff`.
    pub diff: DiffOptions,
}

/// Writes the report of `comparison` to `path`, via a temporary file beside
/// it (see [`crate::write_diff_png`]); `path`'s folder must exist.
pub fn write_html_report(
    path: &Path,
    comparison: &Comparison,
    options: &HtmlReportOptions,
) -> Result<(), CompareError> {
    let page = html_report(comparison, options, path)?;
    write_atomically(path, |w| w.write_all(page.as_bytes()).map_err(|e| CompareError::io(path, e)))
}

/// The page as text; `path` names the report in errors.
fn html_report(c: &Comparison, options: &HtmlReportOptions, path: &Path) -> Result<String, CompareError> {
    let r = &c.report;
    let (w, h) = (r.width, r.height);
    let diff = diff_image(&c.test, &c.reference, &options.diff)?;
    let png_error = |source| CompareError::Image { path: path.to_path_buf(), action: "encode the PNG", source };
    let io_error = |e| CompareError::io(path, e);

    // The four payloads are independent; compress them side by side.
    let ((test, reference), (flip, diff_png)) = rayon::join(
        || rayon::join(|| embed::float_payload(&planes(&c.test)), || embed::float_payload(&planes(&c.reference))),
        || {
            rayon::join(
                || c.flip_map.as_ref().map(|m| embed::float_payload(&m.values)).transpose(),
                || {
                    let area = crop(&diff, w, h);
                    embed::png_payload(&area.data, area.width, area.height)
                },
            )
        },
    );
    let (test, reference, flip) = (test.map_err(io_error)?, reference.map_err(io_error)?, flip.map_err(io_error)?);
    let diff_png = diff_png.map_err(png_error)?;

    let name = |p: &Option<String>, fallback: &str| {
        p.as_deref()
            .and_then(|p| Path::new(p).file_name())
            .map_or(fallback.to_string(), |n| n.to_string_lossy().into_owned())
    };
    let title = format!("strahl compare: {} vs {}", name(&r.test.path, "test"), name(&r.reference.path, "reference"));
    let nan = r.test.nonfinite_pixels + r.reference.nonfinite_pixels > 0;
    let values = [
        ("TITLE", table::escape(&title)),
        ("STYLE", STYLE.to_string()),
        ("TEST_NAME", table::escape(&describe(&r.test, "TEST"))),
        ("REFERENCE_NAME", table::escape(&describe(&r.reference, "REFERENCE"))),
        ("SIZE", format!("{w}×{h}")),
        ("WIDTH", w.to_string()),
        ("HEIGHT", h.to_string()),
        ("FLIP_CAPTION", table::escape(&table::flip_caption(r))),
        ("DIFF_LEGEND", table::diff_legend(options.diff.exposure, options.diff.ignored.is_some(), nan)),
        ("FLIP_LEGEND", table::flip_legend(flip.is_some())),
        ("METRICS", table::metrics_section(r)),
        ("TEXT_REPORT", table::escape(&format_report(r))),
        ("METRICS_JSON", metrics_json(r)?),
        ("FLIP_COLOURS", table::flip_colours_json()),
        ("TEST_KIND", test.kind.as_str().into()),
        ("TEST_DATA", test.base64),
        ("REFERENCE_KIND", reference.kind.as_str().into()),
        ("REFERENCE_DATA", reference.base64),
        ("FLIP_KIND", flip.as_ref().map_or("none", |f| f.kind.as_str()).into()),
        ("FLIP_DATA", flip.map_or(String::new(), |f| f.base64)),
        ("DIFF_PNG", diff_png),
        ("SCRIPT", SCRIPT.to_string()),
    ];
    template::fill(PAGE, |key| values.iter().find(|(k, _)| *k == key).map(|(_, v)| v.as_str()))
        .map_err(|e| CompareError::InvalidArgument(format!("report page template: {e}")))
}

/// The image's R, G and B planes, one after the other (how the page indexes them).
#[must_use]
fn planes(img: &LinearImage) -> Vec<f32> {
    (0..3).flat_map(|c| img.rgb.iter().map(move |p| p[c])).collect()
}

/// The `--json` object, safe inside a `<script>` element: `<` escaped as
/// `\u003c` (the same JSON value), so no file name can close the element.
fn metrics_json(r: &CompareReport) -> Result<String, CompareError> {
    let json = serde_json::to_string(r).map_err(|e| CompareError::InvalidArgument(format!("report JSON: {e}")))?;
    Ok(json.replace('<', "\\u003c"))
}

/// The error image of the diff image, which draws its colour bar below it
/// (the page draws its own legend, in the page's type).
#[must_use]
fn crop(diff: &Rgb8Image, w: usize, h: usize) -> Rgb8Image {
    let data = (0..h).flat_map(|y| (0..w).flat_map(move |x| diff.get(x, y))).collect();
    Rgb8Image { width: w, height: h, data }
}
