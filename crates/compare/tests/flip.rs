//! FLIP against NVIDIA's implementation and its basic properties.
//!
//! The expected numbers come from NVIDIA's `flip-evaluator` 1.7 (PyPI; the
//! reference implementation of the FLIP papers), run on the same synthetic pairs
//! built from the formulas below: `flip_evaluator.evaluate(ref, test, "LDR",
//! inputsRGB=False)` for the LDR pair (our images are linear) and
//! `evaluate(ref, test, "HDR")` for the HDR pairs.

mod common;

use strahl_compare::{FlipParams, LinearImage, hdr_flip, ldr_flip};

fn ldr_pair() -> (LinearImage, LinearImage) {
    let (w, h) = (40, 30);
    let reference = LinearImage::from_fn(w, h, |x, y| {
        [x as f64 / 39.0, y as f64 / 29.0, 0.25 + 0.5 * ((x * y) % 7) as f64 / 6.0].map(|v| v as f32)
    });
    let test = LinearImage::from_fn(w, h, |x, y| {
        if (10..16).contains(&x) && (8..14).contains(&y) {
            return [1.0, 0.2, 0.1];
        }
        let r = [x as f64 / 39.0, y as f64 / 29.0, 0.25 + 0.5 * ((x * y) % 7) as f64 / 6.0];
        let wobble = 0.05 * (x as f64 * 0.7).sin() * (y as f64 * 0.3).cos();
        r.map(|c| (c + wobble).clamp(0.0, 1.0) as f32)
    });
    (reference, test)
}

fn hdr_pair() -> (LinearImage, LinearImage) {
    let (w, h) = (48, 32);
    let disc = |x: usize, y: usize, cx: f64, cy: f64| -> [f64; 3] {
        let d2 = (x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2);
        if d2 < 100.0 {
            let s = 1.0 - d2 / 100.0;
            [2.0 * s, 1.2 * s, 0.6 * s]
        } else {
            [0.0; 3]
        }
    };
    let gradient = |x: usize, y: usize| [0.02 * (x as f64 - 29.0), 0.01 * (y as f64 + 1.0), 0.5];
    let reference = LinearImage::from_fn(w, h, |x, y| {
        let v = if (x, y) == (20, 12) {
            [8.0; 3]
        } else if x >= 30 {
            gradient(x, y)
        } else {
            disc(x, y, 16.0, 16.0)
        };
        v.map(|c| c as f32)
    });
    let test = LinearImage::from_fn(w, h, |x, y| {
        let v = if (x, y) == (20, 12) {
            [6.0, 8.0, 9.0]
        } else if x >= 30 {
            let g = gradient(x, y);
            [g[0] * 1.1, g[1], g[2] * 0.9]
        } else {
            disc(x, y, 17.0, 16.0).map(|c| 1.05 * c)
        };
        v.map(|c| c as f32)
    });
    (reference, test)
}

/// Mostly black: the median luminance is 0, so the exposure range ends at
/// log2(x_max / f32::EPSILON).
fn dark_pair() -> (LinearImage, LinearImage) {
    let reference = LinearImage::from_fn(32, 24, |x, y| {
        if (8..20).contains(&x) && (8..16).contains(&y) { [0.5, 1.5, 0.2] } else { [0.0; 3] }
    });
    let mut test = reference.clone();
    test.rgb[10 * 32 + 10] = [3.0; 3];
    (reference, test)
}

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!((got - want).abs() <= tol, "{what}: got {got}, NVIDIA's FLIP gives {want}");
}

#[test]
fn ldr_flip_matches_nvidia_reference() {
    let (reference, test) = ldr_pair();
    let map = ldr_flip(&test, &reference, FlipParams::default().ppd).unwrap();
    close(map.mean(), 0.120323360, 1e-6, "mean");
    let at = |x: usize, y: usize| map.values[y * 40 + x] as f64;
    close(at(12, 10), 0.7084698, 5e-6, "pixel (12, 10)");
    close(at(0, 0), 0.2036489, 5e-6, "pixel (0, 0)");
    close(at(39, 29), 0.1102500, 5e-6, "pixel (39, 29)");
    let max = map.values.iter().copied().fold(0.0f32, f32::max) as f64;
    close(max, 0.7495755, 5e-6, "max");
}

#[test]
fn hdr_flip_matches_nvidia_reference() {
    let (reference, test) = hdr_pair();
    let map = hdr_flip(&test, &reference, &FlipParams::default()).unwrap();
    let e = map.exposures.unwrap();
    close(e.start as f64, -1.9167027, 1e-5, "start exposure");
    close(e.stop as f64, 4.1776814, 1e-5, "stop exposure");
    assert_eq!(e.count, 7);
    close(map.mean(), 0.178499818, 1e-6, "mean");
    let at = |x: usize, y: usize| map.values[y * 48 + x] as f64;
    close(at(20, 12), 0.2139332, 5e-6, "pixel (20, 12)");
    close(at(6, 16), 0.6330281, 5e-6, "pixel (6, 16)");
    close(at(40, 20), 0.1181963, 5e-6, "pixel (40, 20)");
}

#[test]
fn hdr_flip_on_black_background_matches_nvidia_reference() {
    let (reference, test) = dark_pair();
    let map = hdr_flip(&test, &reference, &FlipParams::default()).unwrap();
    let e = map.exposures.unwrap();
    close(e.start as f64, 0.8280502, 1e-5, "start exposure");
    close(e.stop as f64, 24.0832977, 1e-4, "stop exposure");
    assert_eq!(e.count, 24);
    close(map.mean(), 0.007331323, 1e-6, "mean");
}

#[test]
fn identical_images_give_zero() {
    for (reference, _) in [ldr_pair(), hdr_pair(), dark_pair()] {
        let h = hdr_flip(&reference, &reference, &FlipParams::default()).unwrap();
        assert!(h.values.iter().all(|&v| v == 0.0), "HDR-FLIP of an image with itself is not 0");
        let l = ldr_flip(&reference, &reference, 67.0).unwrap();
        assert!(l.values.iter().all(|&v| v == 0.0), "LDR-FLIP of an image with itself is not 0");
    }
}

#[test]
fn grows_with_the_error() {
    let reference = common::gradient(32, 32).scaled(0.5);
    let mut last = -1.0;
    for step in [0.0f32, 0.01, 0.03, 0.1, 0.3] {
        let test = LinearImage::from_fn(32, 32, |x, y| {
            let p = reference.pixel(x, y);
            // A disc that differs, so that features and colour both change.
            let inside = (x as f32 - 16.0).powi(2) + (y as f32 - 16.0).powi(2) < 64.0;
            if inside { [p[0] + step, p[1], p[2] + step] } else { p }
        });
        let ldr = ldr_flip(&test, &reference, 67.0).unwrap().mean();
        let hdr = hdr_flip(&test, &reference, &FlipParams::default()).unwrap().mean();
        assert!(
            ldr > last || (step == 0.0 && ldr == 0.0),
            "LDR-FLIP not increasing at step {step}: {ldr} after {last}"
        );
        assert!(hdr >= ldr * 0.5, "HDR-FLIP suspiciously small at step {step}");
        assert!((0.0..=1.0).contains(&ldr) && (0.0..=1.0).contains(&hdr));
        last = ldr;
    }
}

#[test]
fn mean_over_a_mask() {
    let (reference, test) = hdr_pair();
    let map = hdr_flip(&test, &reference, &FlipParams::default()).unwrap();
    let all = vec![true; map.values.len()];
    assert_eq!(map.mean_over(&all), Some(map.mean()));
    assert_eq!(map.mean_over(&vec![false; map.values.len()]), None);
    let mut one = vec![false; map.values.len()];
    one[12 * 48 + 20] = true;
    assert_eq!(map.mean_over(&one), Some(map.values[12 * 48 + 20] as f64));
}

#[test]
fn size_mismatch_is_an_error() {
    let a = common::gradient(8, 8);
    let b = common::gradient(8, 9);
    assert!(hdr_flip(&a, &b, &FlipParams::default()).is_err());
}
