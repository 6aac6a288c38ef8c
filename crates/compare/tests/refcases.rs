//! The shared reference cases: each reference passes against itself, and
//! POV-Ray's image passes against the oracle's with the POV-Ray tolerance (the
//! README says the two agree). The cases are the repository's copy in
//! `tests/refcases/`.

mod common;

use std::path::PathBuf;

use strahl_compare::{
    CompareOptions, Coverage, LinearImage, judge_refcase, read_case_tolerances, read_image, refcase_verdict,
};

fn cases() -> Vec<PathBuf> {
    let dir = common::refcases_dir();
    let mut cases: Vec<PathBuf> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.join("case.json").is_file()).collect();
    cases.sort();
    assert!(!cases.is_empty(), "{} holds no cases", dir.display());
    cases
}

#[test]
fn oracle_passes_against_itself() {
    for case in cases() {
        let oracle = read_image(&case.join("ref_oracle.exr")).unwrap();
        let tol = read_case_tolerances(&case.join("case.json")).unwrap();
        assert!(oracle.alpha.is_some(), "{}: ref_oracle.exr should have alpha", case.display());
        let v = refcase_verdict(&oracle, &oracle, &tol.oracle, Some(&oracle)).unwrap();
        assert!(v.passed, "{}: {:?}", case.display(), v.failures);
        assert_eq!((v.bad, v.bad_interior, v.rmse, v.alpha_mismatch), (0, 0, 0.0, Some(0)));
    }
}

#[test]
fn povray_and_oracle_agree_by_the_povray_tolerance() {
    for case in cases() {
        let name = case.file_name().unwrap().to_string_lossy().to_string();
        let oracle = read_image(&case.join("ref_oracle.exr")).unwrap();
        let povray = read_image(&case.join("ref_povray.exr")).unwrap();
        assert!(povray.alpha.is_none(), "{name}: ref_povray.exr is RGB only");
        let tol = read_case_tolerances(&case.join("case.json")).unwrap();

        // POV-Ray's image judged against the oracle, and the other way round.
        let v = refcase_verdict(&povray, &oracle, &tol.povray, None).unwrap();
        eprintln!("{name}: povray vs oracle: bad {} interior {} rmse {:.3e}", v.bad, v.bad_interior, v.rmse);
        assert!(v.passed, "{name}: {:?}", v.failures);
        let w = refcase_verdict(&oracle, &povray, &tol.povray, None).unwrap();
        assert!(w.passed, "{name}: {:?}", w.failures);

        // Without an alpha channel POV-Ray's image cannot pass the alpha rule.
        let a = refcase_verdict(&povray, &oracle, &tol.povray, Some(&oracle)).unwrap();
        assert!(!a.passed && a.failures.iter().any(|f| f.contains("alpha")), "{name}: {:?}", a.failures);

        // The full comparison: no scale, tiny errors.
        let report = strahl_compare::compare(&povray, &oracle, &CompareOptions::default()).unwrap();
        eprintln!(
            "{name}: rmse {:.3e} max {:.3e} k {:.6} flip {:.5}",
            report.all.rmse,
            report.all.max_abs,
            report.scale_fit.k.unwrap(),
            report.all.flip.unwrap()
        );
        assert_eq!(report.coverage, Coverage::Reference);
        assert!(report.all.rmse < tol.povray.rmse as f64, "{name}: rmse {}", report.all.rmse);
        assert!((report.scale_fit.k.unwrap() - 1.0).abs() < 1e-3, "{name}: k {:?}", report.scale_fit.k);
        assert_eq!(report.scale_fit.hint, None);
        assert!(report.all.flip.unwrap() < 0.01, "{name}: FLIP {:?}", report.all.flip);
    }
}

#[test]
fn judge_refcase_wants_both_references_and_alpha() {
    for case in cases() {
        let oracle = read_image(&case.join("ref_oracle.exr")).unwrap();
        let v = judge_refcase(&oracle, &case).unwrap();
        assert!(v.passed, "{}: {:?} {:?}", case.display(), v.oracle.failures, v.povray.failures);

        // The same colours without alpha fail against the oracle only.
        let no_alpha = LinearImage { alpha: None, ..oracle.clone() };
        let v = judge_refcase(&no_alpha, &case).unwrap();
        assert!(!v.passed && !v.oracle.passed && v.povray.passed);

        // A render of the wrong size is an error naming the reference.
        let err = judge_refcase(&LinearImage::new(10, 10), &case).unwrap_err().to_string();
        assert!(err.contains("ref_oracle.exr") && err.contains("10x10"), "{err}");
    }
}
