//! Metrics on synthetic images whose values are known in closed form, the
//! scale fit and its unit hint, coverage, `--ignore-edges` and bounds.

mod common;

use common::{Rng, constant, gradient};
use strahl_compare::{
    Bound, CompareOptions, Coverage, LinearImage, MetricName, Scope, compare, compute_metrics, fit_scale, unit_hint,
};

fn no_flip() -> CompareOptions {
    CompareOptions { flip: None, ..CompareOptions::default() }
}

fn rel_close(got: f64, want: f64, rel: f64, what: &str) {
    assert!((got - want).abs() <= rel * want.abs(), "{what}: got {got}, want {want}");
}

#[test]
fn constant_offset() {
    let d = 1.0 / 64.0; // exact in binary, so t − r is exactly d
    let reference = constant(16, 16, [0.5; 3]);
    let test = constant(16, 16, [0.5 + d as f32; 3]);
    let m = compute_metrics(&test, &reference, None, 0.01, None);
    assert_eq!(m.pixels, 256);
    assert_eq!(m.mse, d * d);
    assert_eq!(m.rmse, d);
    assert_eq!(m.mean_abs, d);
    assert_eq!(m.max_abs, d);
    assert_eq!(m.max_abs_at, Some([0, 0]));
    rel_close(m.rel_mse, d * d / (0.25 + 0.01), 1e-12, "relative MSE");
    rel_close(m.psnr, -20.0 * d.log10(), 1e-12, "PSNR");
    // Over when d > T·(1 + 0.5): T = 0.01 → 0.015 < d; T = 0.011 → 0.0165 > d.
    assert_eq!(m.frac_over, 1.0);
    assert_eq!(compute_metrics(&test, &reference, None, 0.011, None).frac_over, 0.0);
    // k = Σ t·r / Σ t² = 0.5 / (0.5 + d).
    rel_close(fit_scale(&test, &reference, None).unwrap(), 0.5 / (0.5 + d), 1e-12, "k");
}

#[test]
fn single_hot_pixel() {
    let reference = LinearImage::new(10, 10);
    let mut test = reference.clone();
    test.rgb[7 * 10 + 3] = [2.0, 2.0, 2.0];
    let m = compute_metrics(&test, &reference, None, 0.01, None);
    assert_eq!(m.mse, 4.0 / 100.0);
    rel_close(m.rmse, 0.2, 1e-12, "RMSE");
    assert_eq!(m.mean_abs, 0.02);
    assert_eq!((m.max_abs, m.max_abs_at), (2.0, Some([3, 7])));
    assert_eq!(m.frac_over, 0.01);
    rel_close(m.psnr, -10.0 * 0.04f64.log10(), 1e-12, "PSNR");
    rel_close(m.rel_mse, 4.0 / 0.01 / 100.0, 1e-12, "relative MSE");

    // One channel only: a third of the squared error.
    test.rgb[7 * 10 + 3] = [0.0, 2.0, 0.0];
    let m = compute_metrics(&test, &reference, None, 0.01, None);
    rel_close(m.mse, 4.0 / 300.0, 1e-12, "MSE");
    assert_eq!(m.frac_over, 0.01);
}

#[test]
fn exact_scale_683_gives_k_and_the_hint() {
    let reference = gradient(24, 16);
    let test = reference.scaled(683.0);
    let report = compare(&test, &reference, &no_flip()).unwrap();
    let k = report.scale_fit.k.unwrap();
    rel_close(k, 1.0 / 683.0, 1e-6, "k");
    rel_close(report.scale_fit.test_over_reference.unwrap(), 683.0, 1e-6, "ratio");
    let hint = report.scale_fit.hint.expect("a hint for 683");
    assert!(hint.starts_with("TEST is 683× REFERENCE"), "{hint}");
    assert!(hint.contains("light units (683 lm/W)"), "{hint}");
    assert_eq!(hint.matches(". ").count(), 0, "one sentence: {hint}");
    // After the fit the images agree to float precision.
    let after = report.scale_fit.all.unwrap();
    assert!(after.rmse < 1e-6 && report.all.rmse > 100.0, "{} {}", after.rmse, report.all.rmse);

    // And the other way round.
    let back = compare(&reference, &test, &no_flip()).unwrap();
    rel_close(back.scale_fit.k.unwrap(), 683.0, 1e-6, "k");
    assert!(back.scale_fit.hint.unwrap().starts_with("TEST is 1/683 of REFERENCE"));
}

#[test]
fn unit_hints_for_each_anchor_and_none_elsewhere() {
    let pi = std::f64::consts::PI;
    for (ratio, start) in [
        (683.0, "TEST is 683×"),
        (1.0 / 683.0, "TEST is 1/683 of"),
        (pi, "TEST is π×"),
        (1.0 / pi, "TEST is 1/π of"),
        (4.0 * pi, "TEST is 4π×"),
        (1.0 / (4.0 * pi), "TEST is 1/(4π) of"),
        (690.0, "TEST is 683×"), // 1 % off: still a unit mismatch with noise
    ] {
        let hint = unit_hint(1.0 / ratio).unwrap_or_default();
        assert!(hint.starts_with(start), "ratio {ratio}: {hint:?}");
    }
    for ratio in [1.0, 2.0, 0.5, 720.0, 3.3, 10.0, 100.0] {
        assert_eq!(unit_hint(1.0 / ratio), None, "ratio {ratio}");
    }
    assert_eq!(unit_hint(0.0), None);
    assert_eq!(unit_hint(f64::NAN), None);
}

#[test]
fn no_hint_when_scaling_does_not_explain_the_difference() {
    // k is exactly 1/π (a flat π·c against a noisy reference of mean c), but the
    // noise (σ = 3c) dominates: scaling leaves most of the error, so no hint.
    let c = 0.2f32;
    let mut rng = Rng(7);
    let noisy = LinearImage::from_fn(64, 64, |_, _| [c + 3.0 * c * rng.normal() as f32; 3]);
    let mean = noisy.rgb.iter().map(|p| p[0] as f64).sum::<f64>() / noisy.len() as f64;
    let test = constant(64, 64, [(std::f64::consts::PI * mean) as f32; 3]);
    let report = compare(&test, &noisy, &no_flip()).unwrap();
    rel_close(report.scale_fit.k.unwrap(), 1.0 / std::f64::consts::PI, 1e-5, "k");
    assert!(unit_hint(report.scale_fit.k.unwrap()).is_some(), "k alone would give a hint");
    assert_eq!(report.scale_fit.hint, None);
}

#[test]
fn noise_of_known_variance() {
    let sigma = 0.01;
    let mut rng = Rng(0x5eed);
    let reference = constant(256, 256, [0.5, 0.3, 0.7]);
    let test = LinearImage::from_fn(256, 256, |x, y| reference.pixel(x, y).map(|v| v + (sigma * rng.normal()) as f32));
    let m = compute_metrics(&test, &reference, None, 0.01, None);
    // 196 608 samples: the RMSE is within 1 % of σ with overwhelming probability.
    rel_close(m.rmse, sigma, 0.01, "RMSE");
    rel_close(m.mean_abs, sigma * (2.0 / std::f64::consts::PI).sqrt(), 0.01, "mean |error|");
    assert!((m.psnr - 40.0).abs() < 0.1, "PSNR {}", m.psnr);
    let k = fit_scale(&test, &reference, None).unwrap();
    assert!((k - 1.0).abs() < 1e-3, "k {k}");
    assert_eq!(unit_hint(k), None);
}

#[test]
fn covered_pixels_follow_alpha() {
    let mut reference = gradient(8, 4);
    reference.alpha = Some((0..32).map(|i| if i % 8 < 4 { 1.0 } else { 0.0 }).collect());
    // The test differs only where the reference is uncovered.
    let test = LinearImage::from_fn(8, 4, |x, y| {
        let p = reference.pixel(x, y);
        if x >= 4 { p.map(|v| v + 0.25) } else { p }
    });
    let report = compare(&test, &reference, &no_flip()).unwrap();
    assert_eq!(report.coverage, Coverage::Reference);
    assert_eq!((report.all.pixels, report.covered.pixels), (32, 16));
    assert_eq!(report.covered.rmse, 0.0);
    rel_close(report.all.max_abs, 0.25, 1e-6, "max |error|");
    rel_close(report.all.rmse, (0.25f64 * 0.25 / 2.0).sqrt(), 1e-6, "RMSE over all pixels");
    // The scale fit uses covered pixels only: there the images are equal.
    rel_close(report.scale_fit.k.unwrap(), 1.0, 1e-6, "k");
}

#[test]
fn ignore_edges_leaves_out_the_band_around_a_step() {
    // A vertical step between columns 7 and 8; the test has it one pixel later.
    let step = |at: usize| LinearImage::from_fn(16, 16, move |x, _| if x >= at { [1.0; 3] } else { [0.0; 3] });
    let (reference, test) = (step(8), step(9));
    let mut opts = no_flip();
    let plain = compare(&test, &reference, &opts).unwrap();
    assert_eq!(plain.ignored_pixels, 0);
    assert_eq!(plain.all.max_abs, 1.0);
    rel_close(plain.all.frac_over, 1.0 / 16.0, 1e-12, "fraction over");

    opts.ignore_edges = 1;
    let one = compare(&test, &reference, &opts).unwrap();
    assert_eq!(one.ignored_pixels, 2 * 16, "columns 7 and 8");
    assert_eq!((one.all.pixels, one.all.max_abs, one.all.frac_over), (14 * 16, 0.0, 0.0));

    opts.ignore_edges = 3;
    assert_eq!(compare(&test, &reference, &opts).unwrap().ignored_pixels, 6 * 16, "columns 5 to 10");
}

#[test]
fn bounds_parse_and_decide() {
    let b: Bound = "covered.max_abs=1e-3".parse().unwrap();
    assert_eq!((b.scope, b.metric, b.limit), (Scope::Covered, MetricName::MaxAbs, 1e-3));
    let b: Bound = "scaled.covered.flip=0.1".parse().unwrap();
    assert_eq!((b.scope, b.metric), (Scope::ScaledCovered, MetricName::Flip));
    assert_eq!("mae=1".parse::<Bound>().unwrap().metric, MetricName::MeanAbs);
    for bad in ["psnr=30", "rmse", "rmse=abc", "sharpness=1", "rmse=NaN"] {
        let err = bad.parse::<Bound>().unwrap_err().to_string();
        assert!(err.contains(bad), "{bad}: {err}");
    }

    let reference = constant(8, 8, [0.5; 3]);
    let test = constant(8, 8, [0.5 + 1.0 / 64.0; 3]);
    let opts = |specs: &[&str]| CompareOptions {
        flip: None,
        bounds: specs.iter().map(|s| s.parse().unwrap()).collect(),
        ..CompareOptions::default()
    };
    let pass = compare(&test, &reference, &opts(&["rmse=0.02", "max_abs=0.015625"])).unwrap();
    assert!(pass.passed, "{:?}", pass.checks);
    let fail = compare(&test, &reference, &opts(&["rmse=0.02", "mean_abs=0.01"])).unwrap();
    assert!(!fail.passed);
    assert_eq!(fail.checks.iter().map(|c| c.exceeded).collect::<Vec<_>>(), [false, true]);
    // After the scale fit the constant offset is (almost) gone.
    assert!(compare(&test, &reference, &opts(&["scaled.rmse=1e-6"])).unwrap().passed);
    // A bound on FLIP with FLIP switched off is a usage error.
    assert!(compare(&test, &reference, &opts(&["flip=0.5"])).is_err());
}

#[test]
fn nan_is_counted_and_fails_every_bound() {
    let reference = constant(4, 4, [0.5; 3]);
    let mut test = reference.clone();
    test.rgb[5] = [f32::NAN, 0.5, 0.5];
    let opts = CompareOptions {
        bounds: vec!["rmse=1".parse().unwrap(), "flip=1".parse().unwrap()],
        ..CompareOptions::default()
    };
    let report = compare(&test, &reference, &opts).unwrap();
    assert_eq!(report.test.nonfinite_pixels, 1);
    assert!(report.all.rmse.is_nan() && report.all.max_abs.is_nan());
    assert_eq!(report.all.max_abs_at, Some([1, 1]));
    assert!(!report.passed && report.checks[0].exceeded);
    // FLIP treats NaN as black, so it stays defined.
    assert!(!report.checks[1].exceeded, "{:?}", report.checks[1]);
    let json = serde_json::to_value(&report).unwrap();
    assert!(json["all"]["rmse"].is_null());
}

#[test]
fn report_serialises_all_numbers() {
    let reference = gradient(12, 10);
    let test = reference.scaled(1.01);
    let report = compare(&test, &reference, &CompareOptions::default()).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    for key in ["rmse", "mse", "rel_mse", "psnr", "mean_abs", "max_abs", "max_abs_at", "frac_over", "flip"] {
        assert!(json["all"][key].is_number() || json["all"][key].is_array(), "all.{key}: {}", json["all"][key]);
        assert!(!json["covered"][key].is_null(), "covered.{key}");
    }
    assert!(json["scale_fit"]["k"].is_number());
    assert!(json["flip"]["exposures"]["count"].is_number());
    assert_eq!(json["coverage"], "no_alpha");
    assert!(report.all.flip.unwrap() > 0.0 && report.scale_fit.all.unwrap().flip.unwrap() < report.all.flip.unwrap());
}

#[test]
fn ignore_edges_uses_alpha_silhouettes_too() {
    // A black object on black: only alpha shows the silhouette between columns 7 and 8.
    let mut reference = LinearImage::new(16, 8);
    reference.alpha = Some((0..128).map(|i| if i % 16 < 8 { 1.0 } else { 0.0 }).collect());
    let test = LinearImage::from_fn(16, 8, |x, _| if x == 7 { [0.5; 3] } else { [0.0; 3] });
    let mut opts = no_flip();
    assert_eq!(compare(&test, &reference, &opts).unwrap().all.max_abs, 0.5);
    opts.ignore_edges = 1;
    let r = compare(&test, &reference, &opts).unwrap();
    assert_eq!((r.ignored_pixels, r.all.max_abs), (16, 0.0));
}

#[test]
fn exposure_adds_ldr_flip_at_that_exposure() {
    // Every value at least 1: at 0 EV both images clip to white everywhere.
    let reference = gradient(16, 16).scaled(10.0);
    let test = reference.scaled(1.2);
    let at = |ev: Option<f32>| {
        let opts = CompareOptions { exposure: ev, ..CompareOptions::default() };
        compare(&test, &reference, &opts).unwrap().flip_ldr
    };
    assert_eq!(at(None), None);
    let clipped = at(Some(0.0)).unwrap();
    let visible = at(Some(-3.0)).unwrap();
    assert_eq!(visible.exposure, -3.0);
    assert!(visible.all > 2.0 * clipped.all, "{visible:?} vs {clipped:?}");
    assert!((0.0..=1.0).contains(&visible.all));
}
