//! The reference cases under `tests/refcases/`: render each scene with the
//! command line of its `case.json` and compare with both reference images
//! by the rule of `tests/refcases/README.md`. On failure the actual image
//! and a diff image are left under `target/tmp/refcases/<case>/`.
use std::path::{Path, PathBuf};
use std::process::Command;

use strahl_compare::{Tolerance, read_image, refcase_verdict, write_diff_png};

fn cases_dir() -> PathBuf {
    strahl_compare::refcases_dir()
}

fn run_case(name: &str) {
    let dir = cases_dir().join(name);
    let case: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("case.json")).expect("case.json is readable"))
            .expect("case.json is JSON");
    let render = &case["render"];
    let out_dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("refcases").join(name);
    std::fs::create_dir_all(&out_dir).unwrap();
    let out = out_dir.join("out.exr");
    let _ = std::fs::remove_file(&out);

    let mut cmd = Command::new(env!("CARGO_BIN_EXE_strahl"));
    cmd.arg("render").arg(dir.join("scene.gltf")).arg("-o").arg(&out).arg("--quiet");
    for key in ["width", "height", "spp"] {
        cmd.arg(format!("--{key}")).arg(render[key].as_u64().expect("case.json render size").to_string());
    }
    for a in render["args"].as_array().expect("case.json render.args") {
        cmd.arg(a.as_str().expect("args are strings"));
    }
    let status = cmd.status().expect("strahl runs");
    assert!(status.success(), "{name}: strahl render failed ({status})");

    let test = read_image(&out).expect("the render is readable");
    let oracle = read_image(&dir.join("ref_oracle.exr")).expect("ref_oracle.exr must exist and be readable");
    let povray = read_image(&dir.join("ref_povray.exr")).expect("ref_povray.exr must exist and be readable");
    let mut failures = vec![];
    for (which, reference) in [("oracle", &oracle), ("povray", &povray)] {
        let tol: Tolerance = serde_json::from_value(case["tolerance"][which].clone()).expect("case.json tolerance");
        let verdict = refcase_verdict(&test, reference, &tol, Some(&oracle)).expect("images are comparable");
        eprintln!(
            "{name} vs {which}: bad {} (interior {}), rmse {:.2e}, alpha mismatches {:?}",
            verdict.bad, verdict.bad_interior, verdict.rmse, verdict.alpha_mismatch
        );
        if !verdict.passed {
            let diff = out_dir.join(format!("diff_{which}.png"));
            write_diff_png(&test, reference, &diff).expect("diff image is written");
            failures.push(format!(
                "against ref_{which}.exr: {} (actual: {}, diff: {})",
                verdict.failures.join("; "),
                out.display(),
                diff.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{name}:\n{}", failures.join("\n"));
}

#[test]
fn diffuse_triangle() {
    run_case("diffuse_triangle");
}

#[test]
fn spheres_flat_smooth() {
    run_case("spheres_flat_smooth");
}

#[test]
fn specular_shininess() {
    run_case("specular_shininess");
}

#[test]
fn texture_nearest() {
    run_case("texture_nearest");
}

/// Every case folder in the repo is one of the tests above.
#[test]
fn no_case_is_left_out() {
    let mut names: Vec<String> = std::fs::read_dir(cases_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["diffuse_triangle", "specular_shininess", "spheres_flat_smooth", "texture_nearest"]);
}
