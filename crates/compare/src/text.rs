//! The human-readable form of a [`CompareReport`].

use std::fmt::Write;

use crate::metrics::Metrics;
use crate::report::{CompareReport, Coverage, ImageSummary, ScaleFit};

/// The report as a few aligned lines of text, ending with PASS or FAIL when
/// bounds were given.
#[must_use]
pub fn format_report(r: &CompareReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "test       {}", describe(&r.test, "TEST"));
    let _ = writeln!(s, "reference  {}", describe(&r.reference, "REFERENCE"));
    let n = r.width * r.height;
    let covered = match r.coverage {
        Coverage::NoAlpha => "no alpha in either image".to_string(),
        Coverage::Test => format!("{} covered (alpha > 0 in TEST)", r.covered.pixels),
        Coverage::Reference => format!("{} covered (alpha > 0 in REFERENCE)", r.covered.pixels),
        Coverage::Either => format!("{} covered (alpha > 0 in either)", r.covered.pixels),
    };
    let _ = write!(s, "pixels     {}x{} = {n}, {covered}", r.width, r.height);
    if r.ignore_edges > 0 {
        let _ = write!(s, ", {} within {} px of an edge left out", r.ignored_pixels, r.ignore_edges);
    }
    s.push('\n');
    for (label, img) in [("TEST", &r.test), ("REFERENCE", &r.reference)] {
        if img.nonfinite_pixels > 0 {
            let _ = writeln!(s, "warning    {label} has {} pixels with NaN or infinite values", img.nonfinite_pixels);
        }
    }
    s.push('\n');

    let with_covered = r.coverage != Coverage::NoAlpha;
    table(&mut s, "", &r.all, with_covered.then_some(&r.covered), r.threshold);

    s.push('\n');
    let _ = writeln!(s, "scale fit  {}", scale_fit_sentence(&r.scale_fit));
    if r.scale_fit.k.is_some() {
        if let Some(all) = &r.scale_fit.all {
            table(&mut s, "after fit ", all, r.scale_fit.covered.as_ref().filter(|_| with_covered), r.threshold);
        }
        if let Some(h) = &r.scale_fit.hint {
            let _ = writeln!(s, "hint       {h}");
        }
    }
    if let Some((f, e)) = r.flip.as_ref().and_then(|f| f.exposures.map(|e| (f, e))) {
        let _ = writeln!(
            s,
            "HDR-FLIP   {:.2} ppd, {} tone mapping, {} exposures from {:+.2} to {:+.2} EV",
            f.ppd, f.tone_mapper, e.count, e.start, e.stop
        );
    }
    if let Some(l) = &r.flip_ldr {
        let _ = write!(s, "LDR-FLIP   at {:+.2} EV: {:.5} all", l.exposure, l.all);
        if let (Some(c), true) = (l.covered, with_covered) {
            let _ = write!(s, ", {c:.5} covered");
        }
        s.push('\n');
    }

    if !r.checks.is_empty() {
        s.push('\n');
        for c in &r.checks {
            let value = c.value.map_or("n/a".to_string(), |v| format!("{v:.6e}"));
            let verdict = if c.exceeded { "EXCEEDED" } else { "ok" };
            let _ = writeln!(
                s,
                "check      {} <= {}: {value}  {verdict}",
                c.bound.spec.split('=').next().unwrap_or(""),
                c.bound.limit
            );
        }
        let _ = writeln!(s, "result     {}", if r.passed { "PASS" } else { "FAIL" });
    }
    s
}

/// The scale fit in one sentence, as the text and HTML reports give it
/// (without the unit hint, which is a sentence of its own).
#[must_use]
pub fn scale_fit_sentence(fit: &ScaleFit) -> String {
    match (fit.k, fit.test_over_reference) {
        (Some(k), Some(ratio)) => format!("REFERENCE ≈ k·TEST with k = {k:.6} (TEST/REFERENCE = {ratio:.6})"),
        _ => "none: TEST is black where REFERENCE is covered".to_string(),
    }
}

/// A file as the reports name it: path, format, channels, layer.
pub(crate) fn describe(img: &ImageSummary, fallback: &str) -> String {
    let mut out = img.path.clone().unwrap_or_else(|| fallback.to_string());
    if let Some(src) = &img.source {
        let fmt = match src.format {
            crate::SourceFormat::Exr => "EXR",
            crate::SourceFormat::Png => "PNG",
            crate::SourceFormat::Jpeg => "JPEG",
        };
        let _ = write!(out, "  ({fmt} {}", src.channels.join(" "));
        if let Some(layer) = &src.layer {
            let _ = write!(out, ", layer {layer}");
        }
        if src.layers.len() > 1 {
            let _ = write!(out, "; layers: {}", src.layers.join(", "));
        }
        out.push(')');
    }
    out
}

fn table(s: &mut String, prefix: &str, all: &Metrics, covered: Option<&Metrics>, threshold: f64) {
    let _ = writeln!(
        s,
        "{prefix:<10} {:<26} {:>14} {:>14}",
        "",
        "all pixels",
        if covered.is_some() { "covered" } else { "" }
    );
    let mut row = |name: &str, f: &dyn Fn(&Metrics) -> String| {
        let _ = writeln!(s, "{:<10} {name:<26} {:>14} {:>14}", "", f(all), covered.map_or(String::new(), f));
    };
    row("RMSE", &|m| sci(m.rmse));
    row("relative MSE", &|m| sci(m.rel_mse));
    row("PSNR (dB, peak 1)", &|m| {
        if m.psnr.is_infinite() { "inf".into() } else { format!("{:.2}", m.psnr) }
    });
    row("mean |error|", &|m| sci(m.mean_abs));
    row("max |error|", &|m| sci(m.max_abs));
    row("  at (x, y)", &|m| m.max_abs_at.map_or("-".into(), |[x, y]| format!("({x}, {y})")));
    row(&format!("error > {threshold}·(1+|ref|)"), &|m| format!("{:.3} %", 100.0 * m.frac_over));
    row("HDR-FLIP mean", &|m| m.flip.map_or("-".into(), |f| format!("{f:.5}")));
}

/// A metric in the reports' notation: 4 decimals, scientific.
pub(crate) fn sci(v: f64) -> String {
    if v == 0.0 { "0".into() } else { format!("{v:.4e}") }
}
