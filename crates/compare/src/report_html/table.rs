//! The numbers of the HTML report as HTML: the metrics table and the
//! sentences under it. Every number cell names its field of the `--json`
//! object in `data-key` and holds that field's JSON in `data-value`, so a
//! reader (or a test) can check the table against `--json` exactly.

use std::fmt::Write;

use serde::Serialize;

use crate::diff_image::{DECADES, IGNORED_COLOUR, NAN_COLOUR, colour_map};
use crate::metrics::Metrics;
use crate::report::{CompareReport, Coverage};
use crate::text::{scale_fit_sentence, sci};

/// `s` safe as HTML text and as a quoted attribute value.
#[must_use]
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A value as `--json` prints it (non-finite numbers as null).
fn json(v: &impl Serialize) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}

type Cell = fn(&Metrics) -> (String, String);

/// The rows: field, label (`None`: the threshold row), display and JSON.
fn rows() -> [(&'static str, Option<&'static str>, Cell); 10] {
    [
        ("pixels", Some("pixels"), |m| (m.pixels.to_string(), json(&m.pixels))),
        ("mse", Some("MSE"), |m| (sci(m.mse), json(&m.mse))),
        ("rmse", Some("RMSE"), |m| (sci(m.rmse), json(&m.rmse))),
        ("rel_mse", Some("relative MSE"), |m| (sci(m.rel_mse), json(&m.rel_mse))),
        ("psnr", Some("PSNR (dB, peak 1)"), |m| {
            (if m.psnr.is_infinite() { "inf".into() } else { format!("{:.2}", m.psnr) }, json(&m.psnr))
        }),
        ("mean_abs", Some("mean |error|"), |m| (sci(m.mean_abs), json(&m.mean_abs))),
        ("max_abs", Some("max |error|"), |m| (sci(m.max_abs), json(&m.max_abs))),
        ("max_abs_at", Some("at (x, y)"), |m| {
            (m.max_abs_at.map_or("-".into(), |[x, y]| format!("({x}, {y})")), json(&m.max_abs_at))
        }),
        ("frac_over", None, |m| (format!("{:.3} %", 100.0 * m.frac_over), json(&m.frac_over))),
        ("flip", Some("HDR-FLIP mean"), |m| (m.flip.map_or("-".into(), |f| format!("{f:.5}")), json(&m.flip))),
    ]
}

/// Everything the report says in numbers, in the text report's order: the
/// metrics, coverage, the scale fit (sentence, unit hint, metrics after it),
/// FLIP's settings, the checks.
#[must_use]
pub(crate) fn metrics_section(r: &CompareReport) -> String {
    let with_covered = r.coverage != Coverage::NoAlpha;
    let mut s = String::new();
    let mut before = vec![("all pixels", "all", &r.all)];
    if with_covered {
        before.push(("covered", "covered", &r.covered));
    }
    s.push_str(&table("TEST vs REFERENCE", &before, r.threshold));

    let p = |s: &mut String, class: &str, text: String| {
        let _ = writeln!(s, "<p class=\"sentence {class}\">{text}</p>");
    };
    let n = r.width * r.height;
    let covered = match r.coverage {
        Coverage::NoAlpha => "no alpha in either image".to_string(),
        Coverage::Test => format!("{} covered (alpha &gt; 0 in TEST)", r.covered.pixels),
        Coverage::Reference => format!("{} covered (alpha &gt; 0 in REFERENCE)", r.covered.pixels),
        Coverage::Either => format!("{} covered (alpha &gt; 0 in either)", r.covered.pixels),
    };
    let mut line = format!("{}×{} = {n} pixels, {covered}", r.width, r.height);
    if r.ignore_edges > 0 {
        let _ = write!(line, ", {} within {} px of an edge left out", r.ignored_pixels, r.ignore_edges);
    }
    p(&mut s, "coverage", line);
    for (label, img) in [("TEST", &r.test), ("REFERENCE", &r.reference)] {
        if img.nonfinite_pixels > 0 {
            p(&mut s, "fail", format!("{label} has {} pixels with NaN or infinite values", img.nonfinite_pixels));
        }
    }

    p(&mut s, "scale-fit", format!("<b>scale fit</b> {}", escape(&scale_fit_sentence(&r.scale_fit))));
    if let Some(h) = &r.scale_fit.hint {
        p(&mut s, "hint", format!("<b>hint</b> {}", escape(h)));
    }
    if let Some(all) = &r.scale_fit.all {
        let mut after = vec![("all pixels", "scale_fit.all", all)];
        if let (true, Some(covered)) = (with_covered, &r.scale_fit.covered) {
            after.push(("covered", "scale_fit.covered", covered));
        }
        s.push_str(&table("k·TEST vs REFERENCE (after the fit)", &after, r.threshold));
    }

    if let Some((f, e)) = r.flip.as_ref().and_then(|f| f.exposures.map(|e| (f, e))) {
        let text = format!(
            "<b>HDR-FLIP</b> {:.2} ppd, {} tone mapping, {} exposures from {:+.2} to {:+.2} EV",
            f.ppd, f.tone_mapper, e.count, e.start, e.stop
        );
        p(&mut s, "flip", text);
    }
    if let Some(l) = &r.flip_ldr {
        let covered = l.covered.filter(|_| with_covered).map_or(String::new(), |c| format!(", {c:.5} covered"));
        p(&mut s, "flip-ldr", format!("<b>LDR-FLIP</b> at {:+.2} EV: {:.5} all{covered}", l.exposure, l.all));
    }
    for c in &r.checks {
        let value = c.value.map_or("n/a".to_string(), |v| format!("{v:.6e}"));
        let (class, verdict) = if c.exceeded { ("fail", "EXCEEDED") } else { ("pass", "ok") };
        let metric = c.bound.spec.split('=').next().unwrap_or("");
        p(&mut s, class, format!("<b>check</b> {} &lt;= {}: {value} {verdict}", escape(metric), c.bound.limit));
    }
    if !r.checks.is_empty() {
        let (class, result) = if r.passed { ("pass", "PASS") } else { ("fail", "FAIL") };
        p(&mut s, class, format!("<b>result</b> {result}"));
    }
    s
}

/// One metrics table: a column per (heading, JSON path, metrics).
#[must_use]
fn table(caption: &str, columns: &[(&str, &str, &Metrics)], threshold: f64) -> String {
    let mut s = format!("<table class=\"metrics\">\n<caption>{}</caption>\n<thead><tr><th></th>", escape(caption));
    for (head, _, _) in columns {
        let _ = write!(s, "<th>{}</th>", escape(head));
    }
    s.push_str("</tr></thead>\n<tbody>\n");
    for (field, label, cell) in rows() {
        let label = label.map_or_else(|| format!("error &gt; {threshold}·(1+|ref|)"), escape);
        let _ = write!(s, "<tr><td>{label}</td>");
        for (_, prefix, m) in columns {
            let (shown, value) = cell(m);
            let _ = write!(
                s,
                "<td class=\"num\" data-key=\"{prefix}.{field}\" data-value=\"{}\">{}</td>",
                escape(&value),
                escape(&shown)
            );
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody>\n</table>\n");
    s
}

/// The FLIP view's caption: its mean over all (and covered) pixels.
#[must_use]
pub(crate) fn flip_caption(r: &CompareReport) -> String {
    match (r.all.flip, r.covered.flip) {
        (Some(all), Some(covered)) if r.coverage != Coverage::NoAlpha => {
            format!("mean {all:.5} all, {covered:.5} covered")
        }
        (Some(all), _) => format!("mean {all:.5}"),
        _ => "skipped (--no-flip)".into(),
    }
}

/// FLIP's colour scale from 0 to 1 (the ramp of the diff image, linear here).
#[must_use]
pub(crate) fn flip_legend(computed: bool) -> String {
    if !computed {
        return "<span>FLIP was not computed</span>".into();
    }
    let mut s = format!("<span class=\"scale\"><span class=\"bar\" style=\"background: {}\"></span>", ramp_gradient());
    for (at, label) in [(0, "0"), (25, "0.25"), (50, "0.5"), (75, "0.75"), (100, "1")] {
        let _ = write!(s, "<span class=\"tick\" style=\"left: {at}%\">{label}</span>");
    }
    s.push_str("</span>");
    s
}

/// A CSS gradient of the diff/FLIP colour ramp, left (0) to right (1).
#[must_use]
fn ramp_gradient() -> String {
    let stops: Vec<String> = (0..=16)
        .map(|i| {
            let [r, g, b] = colour_map(i as f32 / 16.0);
            format!("rgb({r},{g},{b}) {}%", 100 * i / 16)
        })
        .collect();
    format!("linear-gradient(to right, {})", stops.join(", "))
}

/// The diff view's colour scale: the scale of [`crate::diff_image`], whose
/// brightest colour is an error of 2^−EV, down [`DECADES`] decades, with a
/// label at every decade; notes for the colours of left-out (`ignored`) and
/// NaN (`nan`) pixels where there are any.
#[must_use]
pub(crate) fn diff_legend(exposure: f32, ignored: bool, nan: bool) -> String {
    let top = (-exposure).exp2().log10();
    let bottom = top - DECADES;
    let mut s = format!("<span class=\"scale\"><span class=\"bar\" style=\"background: {}\"></span>", ramp_gradient());
    let mut d = bottom.ceil() as i32;
    while d as f32 <= top + 1e-4 {
        let at = (100.0 * (d as f32 - bottom) / DECADES).clamp(0.0, 100.0);
        let label = if d == 0 { "1".to_string() } else { format!("1e{d}") };
        let _ = write!(s, "<span class=\"tick\" style=\"left: {at:.2}%\">{label}</span>");
        d += 1;
    }
    s.push_str("</span>");
    let swatch = |[r, g, b]: [u8; 3], text: &str| {
        format!("<span><span class=\"swatch\" style=\"background: rgb({r},{g},{b})\"></span> {text}</span>")
    };
    if ignored {
        s.push_str(&swatch(IGNORED_COLOUR, "left out"));
    }
    if nan {
        s.push_str(&swatch(NAN_COLOUR, "NaN"));
    }
    s
}

/// The same ramp as 256 colours, for the page to paint the FLIP map with.
#[must_use]
pub(crate) fn flip_colours_json() -> String {
    json(&(0..256).map(|i| colour_map(i as f32 / 255.0)).collect::<Vec<_>>())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diff_legend_labels_the_decades_of_the_scale() {
        let at_0 = diff_legend(0.0, false, false);
        assert!(!at_0.contains("NaN") && !at_0.contains("left out"));
        assert!(diff_legend(0.0, true, true).contains("NaN"));
        for label in ["1e-4", "1e-3", "1e-2", "1e-1", ">1<"] {
            assert!(at_0.contains(label), "{label} in {at_0}");
        }
        assert!(at_0.contains("left: 0.00%\">1e-4") && at_0.contains("left: 100.00%\">1<"), "{at_0}");
        // At +10 EV the scale tops out at 2^-10 ≈ 1e-3.01: no label 1e-3, a label 1e-7.
        let at_10 = diff_legend(10.0, false, false);
        assert!(at_10.contains(">1e-7<") && !at_10.contains(">1e-3<") && at_10.contains(">1e-4<"), "{at_10}");
    }

    #[test]
    fn escapes_markup_and_quotes() {
        assert_eq!(escape(r#"a<b>&"c"'d'"#), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
    }
}
