//! `strahl compare TEST REFERENCE`: judge a render against a reference image
//! (Mitsuba, POV-Ray, Blender or strahl itself) with the metrics of
//! `strahl-compare`. Exit code 0: compared and no `--fail-above` bound
//! exceeded; 1: a bound exceeded; errors (unreadable files, sizes that differ,
//! bad arguments) are returned for `main` to report. `--diff` and `--report`
//! write their files only once the comparison has succeeded.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use strahl_compare::{
    Bound, CompareOptions, DiffOptions, FlipParams, HtmlReportOptions, compare_files_full, format_report,
    write_html_report,
};

use crate::settings::{parent_dir, usage};

/// Compare a render (TEST) with a reference image.
#[derive(clap::Args, Debug, Clone)]
pub struct CompareArgs {
    /// The image to judge: EXR (half/float, scanline/tiled, RGB/RGBA/Y; the
    /// beauty/combined layer of a multi-layer file) or PNG (decoded to linear).
    #[arg(value_name = "TEST")]
    pub test: PathBuf,

    /// The reference image, in the same formats and of the same size.
    #[arg(value_name = "REFERENCE")]
    pub reference: PathBuf,

    /// Write a false-colour image of the per-pixel error (largest of |R|, |G|,
    /// |B| differences, 4 decades on a log scale, with a colour bar) to this PNG.
    #[arg(long, value_name = "FILE.png")]
    pub diff: Option<PathBuf>,

    /// Write a self-contained HTML page (no network, opens offline) to inspect
    /// the comparison: the metrics, and test, reference, |test − reference|
    /// and the HDR-FLIP map with synchronised zoom and pan, exposure, a
    /// test/reference flip and a readout of the pixel under the pointer.
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,

    /// Print every number as JSON instead of the text report.
    #[arg(long)]
    pub json: bool,

    /// Exit with 1 when METRIC is above VALUE (repeatable). METRIC: mse, rmse,
    /// rel_mse, mean_abs, max_abs, frac_over, flip; over all pixels, or prefixed
    /// `covered.` (alpha > 0), `scaled.` or `scaled.covered.` (after the scale fit).
    #[arg(long = "fail-above", value_name = "METRIC=VALUE", value_parser = parse_bound)]
    pub fail_above: Vec<Bound>,

    /// Leave out pixels within N pixels of a silhouette or shadow edge of the
    /// reference, where two renderers' epsilons legitimately differ.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub ignore_edges: usize,

    /// Exposure in stops for the display: the diff image's scale tops out at an
    /// error of 2^-EV, and LDR-FLIP is also reported for both images as a viewer
    /// shows them at this exposure.
    #[arg(long, value_name = "EV", allow_negative_numbers = true)]
    pub exposure: Option<f32>,

    /// A pixel counts in `frac_over` when its error exceeds T·(1 + its largest
    /// reference channel).
    #[arg(long, value_name = "T", default_value_t = 0.01)]
    pub threshold: f64,

    /// EXR layer of TEST to compare (default: chosen; the report lists them).
    #[arg(long, value_name = "NAME")]
    pub test_layer: Option<String>,

    /// EXR layer of REFERENCE to compare.
    #[arg(long, value_name = "NAME")]
    pub reference_layer: Option<String>,

    /// Skip FLIP (the slowest metric on large images).
    #[arg(long)]
    pub no_flip: bool,
}

fn parse_bound(s: &str) -> Result<Bound, String> {
    s.parse::<Bound>().map_err(|e| e.to_string())
}

/// Runs the comparison, prints the report, writes `--diff`.
pub fn run(args: &CompareArgs) -> anyhow::Result<ExitCode> {
    let options = CompareOptions {
        threshold: args.threshold,
        ignore_edges: args.ignore_edges,
        exposure: args.exposure,
        flip: (!args.no_flip).then(FlipParams::default),
        bounds: args.fail_above.clone(),
        test_layer: args.test_layer.clone(),
        reference_layer: args.reference_layer.clone(),
    };
    // A report that cannot be written is a mistake worth hearing before the work.
    if let Some(path) = &args.report {
        check_report_path(path)?;
    }
    let comparison = compare_files_full(&args.test, &args.reference, &options)?;
    let (report, test, reference) = (&comparison.report, &comparison.test, &comparison.reference);

    let diff = DiffOptions::for_comparison(reference, &options);
    if let Some(path) = &args.diff {
        strahl_compare::write_diff_png_with(test, reference, path, &diff)?;
    }
    if let Some(path) = &args.report {
        write_html_report(path, &comparison, &HtmlReportOptions { diff })?;
    }

    if args.json {
        println!("{}", serde_json::to_string_pretty(report)?);
    } else {
        print!("{}", format_report(report));
        if let Some(path) = &args.diff {
            println!("diff       {}", path.display());
        }
        if let Some(path) = &args.report {
            println!("report     {}", path.display());
        }
    }
    Ok(if report.passed { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// The report's folder must exist and the path must not be a folder.
fn check_report_path(path: &Path) -> anyhow::Result<()> {
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(usage(format!("{}: the report directory {} does not exist", path.display(), dir.display())));
    }
    if path.is_dir() {
        return Err(usage(format!("{}: is a directory", path.display())));
    }
    Ok(())
}
