//! The pass/fail rule of the project's reference cases
//! (`shared/refcases/README.md`, "Tolerance"), exactly as written there.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::edges::edge_mask;
use crate::linear::{check_same_size, max_abs3, max_channel_diff, within};
use crate::{CompareError, LinearImage};

/// The folder of the reference cases: the one `STRAHL_REFCASES` names
/// (e.g. a newer `shared/refcases`), else the source tree's
/// `tests/refcases`. Every test and tool that reads the cases finds them
/// here, so the override reaches all of them.
#[must_use]
pub fn refcases_dir() -> PathBuf {
    match std::env::var_os("STRAHL_REFCASES") {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/refcases"),
    }
}

/// One reference's tolerance: `case.json` → `tolerance.oracle` / `tolerance.povray`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tolerance {
    /// Absolute part of the per-pixel bound (linear units).
    pub abs: f32,
    /// Relative part, times the pixel's largest |ref| channel.
    pub rel: f32,
    /// Largest RMSE over all channels of the pixels that are not bad.
    pub rmse: f32,
    /// Largest fraction of bad pixels (of all pixels).
    pub max_bad: f32,
    /// Largest fraction of bad pixels that are not edge pixels (of all pixels).
    pub max_bad_interior: f32,
    /// Edge test: 3 × 3 span above `edge_jump · (1 + max |ref|)`.
    pub edge_jump: f32,
}

/// Both tolerances of a case.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseTolerances {
    pub oracle: Tolerance,
    pub povray: Tolerance,
}

/// Reads `tolerance` from a refcase's `case.json`.
pub fn read_case_tolerances(case_json: &Path) -> Result<CaseTolerances, CompareError> {
    #[derive(Deserialize)]
    struct Case {
        tolerance: CaseTolerances,
    }
    let text = std::fs::read_to_string(case_json).map_err(|e| CompareError::io(case_json, e))?;
    let case: Case = serde_json::from_str(&text).map_err(|e| CompareError::Unsupported {
        path: case_json.to_path_buf(),
        what: format!("not a case description with a tolerance: {e}"),
    })?;
    Ok(case.tolerance)
}

/// The outcome of [`refcase_verdict`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RefcaseVerdict {
    pub passed: bool,
    /// Pixels whose error exceeds `abs + rel · max |ref|` (NaN counts as bad).
    pub bad: usize,
    /// Bad pixels that are not edge pixels.
    pub bad_interior: usize,
    /// RMSE over R, G, B of the pixels that are not bad (0 when all are bad).
    pub rmse: f64,
    /// Pixels with |A − A_ref| > 0.001, when an alpha reference was given and
    /// the test has alpha.
    pub alpha_mismatch: Option<usize>,
    /// One line per violated rule; empty when passed.
    pub failures: Vec<String>,
}

/// Largest fraction of pixels whose alpha may differ from the alpha reference.
pub const ALPHA_MAX_MISMATCH: f64 = 0.005;
/// Alpha difference above which a pixel's coverage differs.
pub const ALPHA_EPS: f32 = 0.001;

/// Judges `test` against `reference` by the refcase README's rule; with
/// `alpha_reference` (normally `ref_oracle.exr`) also the A channel. Only R, G, B
/// of `reference` count. Errors when sizes differ or `alpha_reference` has no alpha;
/// a test without alpha (when alpha is checked) is a failure, not an error.
pub fn refcase_verdict(
    test: &LinearImage,
    reference: &LinearImage,
    tol: &Tolerance,
    alpha_reference: Option<&LinearImage>,
) -> Result<RefcaseVerdict, CompareError> {
    check_same_size(test, reference, "test", "reference")?;
    if let Some(a) = alpha_reference {
        check_same_size(test, a, "test", "alpha reference")?;
        if a.alpha.is_none() {
            return Err(CompareError::MissingAlpha { what: "the alpha reference".into() });
        }
    }
    let n = test.len();
    let edges = edge_mask(reference, tol.edge_jump);

    let (mut bad, mut bad_interior) = (0usize, 0usize);
    let (mut sum_sq, mut good) = (0.0f64, 0usize);
    for ((&t, &r), &edge) in test.rgb.iter().zip(&reference.rgb).zip(&edges) {
        let err = max_channel_diff(t, r);
        let bound = tol.abs + tol.rel * max_abs3(r);
        // NaN is bad.
        if !within(err, bound) {
            bad += 1;
            if !edge {
                bad_interior += 1;
            }
        } else {
            good += 1;
            for c in 0..3 {
                let d = (t[c] - r[c]) as f64;
                sum_sq += d * d;
            }
        }
    }
    let rmse = if good > 0 { (sum_sq / (3 * good) as f64).sqrt() } else { 0.0 };

    let mut failures = Vec::new();
    let allowed_bad = allowed_count(tol.max_bad, n);
    if bad > allowed_bad {
        failures.push(format!(
            "{bad} bad pixels ({:.3} %), more than {:.3} % ({allowed_bad})",
            100.0 * bad as f64 / n as f64,
            decimal(tol.max_bad) * 100.0,
        ));
    }
    let allowed_interior = allowed_count(tol.max_bad_interior, n);
    if bad_interior > allowed_interior {
        failures.push(format!(
            "{bad_interior} bad pixels away from edges ({:.3} %), more than {:.3} % ({allowed_interior})",
            100.0 * bad_interior as f64 / n as f64,
            decimal(tol.max_bad_interior) * 100.0,
        ));
    }
    if !within(rmse, decimal(tol.rmse)) {
        failures.push(format!("RMSE of the good pixels {rmse:.3e} exceeds {:.3e}", tol.rmse));
    }

    let mut alpha_mismatch = None;
    if let Some(a_ref) = alpha_reference.and_then(|a| a.alpha.as_ref()) {
        match &test.alpha {
            None => failures.push("the test image has no alpha channel".to_string()),
            Some(a_test) => {
                let m = a_test.iter().zip(a_ref).filter(|(t, r)| !within((*t - *r).abs(), ALPHA_EPS)).count();
                alpha_mismatch = Some(m);
                let allowed = (ALPHA_MAX_MISMATCH * n as f64 + 1e-9).floor() as usize;
                if m > allowed {
                    failures.push(format!(
                        "alpha differs by more than {ALPHA_EPS} on {m} pixels ({:.3} %), more than {:.1} % ({allowed})",
                        100.0 * m as f64 / n as f64,
                        100.0 * ALPHA_MAX_MISMATCH,
                    ));
                }
            }
        }
    }

    Ok(RefcaseVerdict { passed: failures.is_empty(), bad, bad_interior, rmse, alpha_mismatch, failures })
}

/// The f64 a person meant by an f32 from JSON: 0.005f32 is 0.00499999988…, and
/// 0.00499999988 × 19 200 would allow 95 pixels where the README says 96.
fn decimal(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(x as f64)
}

/// How many of `n` pixels a fraction allows (rounded down).
fn allowed_count(fraction: f32, n: usize) -> usize {
    (decimal(fraction) * n as f64 + 1e-9).floor().max(0.0) as usize
}

/// A render judged against both references of a case folder.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseVerdict {
    /// Against `ref_oracle.exr` with `tolerance.oracle`, alpha checked.
    pub oracle: RefcaseVerdict,
    /// Against `ref_povray.exr` with `tolerance.povray` (alpha is the oracle's job).
    pub povray: RefcaseVerdict,
    /// Both passed.
    pub passed: bool,
}

/// Judges `test` against a refcase folder (`case.json`, `ref_oracle.exr`,
/// `ref_povray.exr`) as its README says: it must pass against each reference.
pub fn judge_refcase(test: &LinearImage, case_dir: &Path) -> Result<CaseVerdict, CompareError> {
    let tol = read_case_tolerances(&case_dir.join("case.json"))?;
    let oracle_path = case_dir.join("ref_oracle.exr");
    let povray_path = case_dir.join("ref_povray.exr");
    let oracle_img = crate::read_image(&oracle_path)?;
    let povray_img = crate::read_image(&povray_path)?;
    let label = |e: CompareError, p: &Path| match e {
        CompareError::SizeMismatch { test_size, ref_size, .. } => CompareError::SizeMismatch {
            test: "the render".into(),
            reference: p.display().to_string(),
            test_size,
            ref_size,
        },
        CompareError::MissingAlpha { .. } => CompareError::MissingAlpha { what: p.display().to_string() },
        other => other,
    };
    let oracle =
        refcase_verdict(test, &oracle_img, &tol.oracle, Some(&oracle_img)).map_err(|e| label(e, &oracle_path))?;
    let povray = refcase_verdict(test, &povray_img, &tol.povray, None).map_err(|e| label(e, &povray_path))?;
    let passed = oracle.passed && povray.passed;
    Ok(CaseVerdict { oracle, povray, passed })
}
