//! The HTML report as a file, without a browser (tests/report.rs opens it in
//! Chromium): the page carries the `--json` object, the pixels to half
//! precision, the diff image and the FLIP map; it names no other resource;
//! it is written whole or not at all.

mod common;

use std::io::Read;
use std::path::Path;

use strahl_compare::{
    CompareError, CompareOptions, Comparison, DiffOptions, HtmlReportOptions, LinearImage, compare_keeping_flip,
    diff_image, write_html_report,
};

/// A comparison of two small images that differ, FLIP map and all.
fn comparison(options: &CompareOptions) -> Comparison {
    let reference = common::gradient(23, 17);
    let mut rng = common::Rng(3);
    let test =
        LinearImage::from_fn(23, 17, |x, y| reference.pixel(x, y).map(|c| c * (0.7 + 0.6 * rng.uniform() as f32)));
    let (report, flip_map) = compare_keeping_flip(&test, &reference, options).unwrap();
    Comparison { report, test, reference, flip_map }
}

/// The text of the element `<script ... id="ID" ...>`, and its data-kind.
fn element<'a>(page: &'a str, id: &str) -> (&'a str, Option<&'a str>) {
    let start = page.find(&format!("id=\"{id}\"")).unwrap_or_else(|| panic!("no element {id}"));
    let tag_end = start + page[start..].find('>').unwrap();
    let tag = &page[start..tag_end];
    let kind = tag.find("data-kind=\"").map(|k| {
        let rest = &tag[k + 11..];
        &rest[..rest.find('"').unwrap()]
    });
    let body = &page[tag_end + 1..];
    (&body[..body.find("</script>").unwrap()], kind)
}

fn base64_decode(text: &str) -> Vec<u8> {
    let alphabet = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let digits: Vec<u32> = text
        .bytes()
        .filter(|&c| c != b'=')
        .map(|c| alphabet.iter().position(|&a| a == c).expect("base64 digit") as u32)
        .collect();
    let mut out = Vec::new();
    for quad in digits.chunks(4) {
        let n = quad.iter().enumerate().fold(0u32, |acc, (k, d)| acc | d << (18 - 6 * k));
        out.extend_from_slice(&n.to_be_bytes()[1..quad.len()]);
    }
    out
}

/// The floats of a payload, as the page decodes them.
fn floats(page: &str, id: &str, count: usize) -> Vec<f32> {
    let (text, kind) = element(page, id);
    let mut bytes = Vec::new();
    flate2::read::ZlibDecoder::new(base64_decode(text).as_slice()).read_to_end(&mut bytes).unwrap();
    match kind {
        Some("f16") => {
            assert_eq!(bytes.len(), 2 * count);
            (0..count).map(|i| half::f16::from_le_bytes([bytes[i], bytes[count + i]]).to_f32()).collect()
        }
        other => panic!("{id}: kind {other:?}"),
    }
}

fn write(c: &Comparison, path: &Path, options: &HtmlReportOptions) -> String {
    write_html_report(path, c, options).unwrap();
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn the_page_carries_the_report_and_the_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let c = comparison(&CompareOptions::default());
    let page = write(&c, &dir.path().join("r.html"), &HtmlReportOptions::default());
    assert!(page.starts_with("<!DOCTYPE html>"));
    assert!(!page.contains("{{"), "every template marker filled");
    for needle in ["http:", "https:", "src=", "@import", "url(", "<link"] {
        assert!(!page.contains(needle), "the page names no resource ({needle})");
    }

    // The `--json` object (compared as parsed text: serde_json turns f32
    // fields into other f64s when it converts without text).
    let json: serde_json::Value = serde_json::from_str(element(&page, "strahl-metrics").0).unwrap();
    let expected: serde_json::Value = serde_json::from_str(&serde_json::to_string(&c.report).unwrap()).unwrap();
    assert_eq!(json, expected);

    let n = c.test.len();
    for (id, img) in [("strahl-test", &c.test), ("strahl-reference", &c.reference)] {
        let planes = floats(&page, id, 3 * n);
        for (i, p) in img.rgb.iter().enumerate() {
            for ch in 0..3 {
                let (got, want) = (planes[ch * n + i], p[ch]);
                assert!(
                    (got - want).abs() <= want.abs() * 2f32.powi(-11),
                    "{id} pixel {i} channel {ch}: {got} vs {want}"
                );
            }
        }
    }
    let flip = floats(&page, "strahl-flip", n);
    let map = c.flip_map.as_ref().unwrap();
    for (got, want) in flip.iter().zip(&map.values) {
        assert!((got - want).abs() <= want.abs() * 2f32.powi(-11), "FLIP {got} vs {want}");
    }

    // The diff view is the diff image's error area, pixel for pixel.
    let png = image::load_from_memory(&base64_decode(element(&page, "strahl-diff").0)).unwrap().to_rgb8();
    let diff = diff_image(&c.test, &c.reference, &DiffOptions::default()).unwrap();
    assert_eq!((png.width() as usize, png.height() as usize), (c.test.width, c.test.height));
    for (x, y, p) in png.enumerate_pixels() {
        assert_eq!(p.0, diff.get(x as usize, y as usize), "diff at ({x}, {y})");
    }

    // The table and the sentences.
    let rmse = serde_json::to_string(&c.report.all.rmse).unwrap();
    assert!(page.contains(&format!("data-key=\"all.rmse\" data-value=\"{rmse}\"")), "the RMSE cell");
    assert!(page.contains(&strahl_compare::scale_fit_sentence(&c.report.scale_fit)));
    assert!(page.contains(&format!("mean {:.5}", c.report.all.flip.unwrap())));
}

#[test]
fn file_names_cannot_break_the_page() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = comparison(&CompareOptions::default());
    c.report.test.path = Some("a</script><script>alert(1)</script>&.exr".into());
    c.report.reference.path = Some("{{SCRIPT}}\"'<b>.exr".into());
    let page = write(&c, &dir.path().join("r.html"), &HtmlReportOptions::default());
    assert!(!page.contains("alert(1)</script>"), "escaped everywhere");
    assert!(!page.contains("<b>.exr"));
    assert!(page.contains("{{SCRIPT}}"), "a marker in a name is text, not a marker");
    let json: serde_json::Value = serde_json::from_str(element(&page, "strahl-metrics").0).unwrap();
    assert_eq!(json["test"]["path"], "a</script><script>alert(1)</script>&.exr");
}

#[test]
fn without_flip_the_view_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let c = comparison(&CompareOptions { flip: None, ..Default::default() });
    assert!(c.flip_map.is_none());
    let page = write(&c, &dir.path().join("r.html"), &HtmlReportOptions::default());
    assert_eq!(element(&page, "strahl-flip"), ("", Some("none")));
    assert!(page.contains("skipped (--no-flip)"));
}

#[test]
fn ignored_pixels_and_exposure_reach_the_diff_view() {
    let dir = tempfile::tempdir().unwrap();
    let c = comparison(&CompareOptions::default());
    let mut ignored = vec![false; c.test.len()];
    ignored[0] = true;
    let diff = DiffOptions { exposure: 3.0, ignored: Some(ignored) };
    let page = write(&c, &dir.path().join("r.html"), &HtmlReportOptions { diff: diff.clone() });
    let png = image::load_from_memory(&base64_decode(element(&page, "strahl-diff").0)).unwrap().to_rgb8();
    assert_eq!(png.get_pixel(0, 0).0, strahl_compare::IGNORED_COLOUR);
    assert_eq!(png.get_pixel(5, 5).0, diff_image(&c.test, &c.reference, &diff).unwrap().get(5, 5));
    assert!(page.contains("left out"), "the legend names the grey");
}

#[test]
fn a_report_in_a_missing_folder_is_an_error_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("missing/r.html");
    let err =
        write_html_report(&path, &comparison(&CompareOptions::default()), &HtmlReportOptions::default()).unwrap_err();
    assert!(matches!(err, CompareError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("r.html"), "{err}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
