//! The refcase README's tolerance rule on crafted images of the refcases' size
//! (160 × 120 = 19 200 pixels: 96 bad pixels allowed, 9 away from edges).

mod common;

use strahl_compare::{CompareError, LinearImage, Tolerance, refcase_verdict};

const W: usize = 160;
const H: usize = 120;

fn oracle_tol() -> Tolerance {
    // Parsed from the same text as case.json holds.
    serde_json::from_str(
        r#"{"abs": 0.001, "rel": 0.001, "rmse": 0.0005, "max_bad": 0.005, "max_bad_interior": 0.0005, "edge_jump": 0.02}"#,
    )
    .unwrap()
}

fn flat() -> LinearImage {
    common::constant(W, H, [0.5, 0.4, 0.3])
}

/// `count` pixels, far from each other and from edges, off by +0.01 in green.
fn with_bad_pixels(base: &LinearImage, count: usize) -> LinearImage {
    let mut img = base.clone();
    for k in 0..count {
        let (x, y) = (10 + 12 * (k % 12), 10 + 12 * (k / 12));
        img.rgb[y * W + x][1] += 0.01;
    }
    img
}

/// A black image with a `bw` × `bh` block of grey at (40, 20).
fn block(bw: usize, bh: usize, dx: usize) -> LinearImage {
    LinearImage::from_fn(W, H, |x, y| {
        if (40 + dx..40 + dx + bw).contains(&x) && (20..20 + bh).contains(&y) { [0.8; 3] } else { [0.0; 3] }
    })
}

#[test]
fn nine_interior_bad_pixels_pass_ten_fail() {
    let reference = flat();
    let nine = refcase_verdict(&with_bad_pixels(&reference, 9), &reference, &oracle_tol(), None).unwrap();
    assert!(nine.passed, "{:?}", nine.failures);
    assert_eq!((nine.bad, nine.bad_interior), (9, 9));

    let ten = refcase_verdict(&with_bad_pixels(&reference, 10), &reference, &oracle_tol(), None).unwrap();
    assert!(!ten.passed);
    assert_eq!((ten.bad, ten.bad_interior), (10, 10));
    assert_eq!(ten.failures.len(), 1, "{:?}", ten.failures);
    assert!(ten.failures[0].contains("away from edges"), "{:?}", ten.failures);
    // The bad pixels are left out of the RMSE.
    assert!(ten.rmse < 1e-7, "{}", ten.rmse);
}

#[test]
fn silhouette_pixels_are_tolerated() {
    // The block moved by one pixel: two columns of 20 pixels flip, all on the edge.
    let reference = block(20, 20, 0);
    let v = refcase_verdict(&block(20, 20, 1), &reference, &oracle_tol(), None).unwrap();
    assert!(v.passed, "{:?}", v.failures);
    assert_eq!((v.bad, v.bad_interior), (40, 0));
}

#[test]
fn too_many_edge_pixels_fail() {
    // 2 columns × 48 rows = 96 bad pixels: allowed; 2 × 49 = 98: not.
    let ok = refcase_verdict(&block(20, 48, 1), &block(20, 48, 0), &oracle_tol(), None).unwrap();
    assert!(ok.passed, "{:?}", ok.failures);
    assert_eq!(ok.bad, 96);
    let too_many = refcase_verdict(&block(20, 49, 1), &block(20, 49, 0), &oracle_tol(), None).unwrap();
    assert!(!too_many.passed);
    assert_eq!((too_many.bad, too_many.bad_interior), (98, 0));
    assert_eq!(too_many.failures.len(), 1);
    assert!(too_many.failures[0].contains("98 bad pixels"), "{:?}", too_many.failures);
}

#[test]
fn rmse_of_good_pixels_is_bounded() {
    let reference = flat();
    // +0.0009 everywhere: under the per-pixel bound (0.001 + 0.001·0.5) but an RMSE of 0.0009.
    let test = LinearImage::from_fn(W, H, |x, y| reference.pixel(x, y).map(|v| v + 0.0009));
    let v = refcase_verdict(&test, &reference, &oracle_tol(), None).unwrap();
    assert_eq!(v.bad, 0);
    assert!((v.rmse - 0.0009).abs() < 1e-6, "{}", v.rmse);
    assert!(!v.passed);
    assert!(v.failures[0].contains("RMSE"), "{:?}", v.failures);
}

#[test]
fn nan_is_bad() {
    let reference = flat();
    let mut test = reference.clone();
    test.rgb[60 * W + 80][2] = f32::NAN;
    let v = refcase_verdict(&test, &reference, &oracle_tol(), None).unwrap();
    assert_eq!((v.bad, v.bad_interior), (1, 1));
    assert!(v.passed && v.rmse == 0.0);
}

#[test]
fn alpha_rule() {
    let mut reference = flat();
    reference.alpha = Some(vec![1.0; W * H]);
    let test = flat();

    // Missing test alpha fails.
    let v = refcase_verdict(&test, &reference, &oracle_tol(), Some(&reference)).unwrap();
    assert!(!v.passed);
    assert_eq!(v.alpha_mismatch, None);
    assert!(v.failures.iter().any(|f| f.contains("no alpha")), "{:?}", v.failures);

    // 96 differing pixels (0.5 %) pass, 97 do not; 0.0005 apart counts as equal.
    let with_alpha = |wrong: usize| {
        let mut t = test.clone();
        let mut a = vec![1.0f32; W * H];
        for v in a.iter_mut().take(wrong) {
            *v = 0.5;
        }
        a[W * H - 1] = 0.9995;
        t.alpha = Some(a);
        t
    };
    let ok = refcase_verdict(&with_alpha(96), &reference, &oracle_tol(), Some(&reference)).unwrap();
    assert!(ok.passed, "{:?}", ok.failures);
    assert_eq!(ok.alpha_mismatch, Some(96));
    let bad = refcase_verdict(&with_alpha(97), &reference, &oracle_tol(), Some(&reference)).unwrap();
    assert!(!bad.passed);
    assert_eq!(bad.alpha_mismatch, Some(97));

    // An alpha reference without alpha is a usage error.
    let err = refcase_verdict(&test, &reference, &oracle_tol(), Some(&flat())).unwrap_err();
    assert!(matches!(err, CompareError::MissingAlpha { .. }));
}

#[test]
fn sizes_must_match() {
    let err =
        refcase_verdict(&common::constant(4, 4, [0.0; 3]), &common::constant(4, 5, [0.0; 3]), &oracle_tol(), None)
            .unwrap_err();
    assert!(matches!(err, CompareError::SizeMismatch { .. }));
    assert!(err.to_string().contains("4x4") && err.to_string().contains("4x5"));
}
