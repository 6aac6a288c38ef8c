//! The bad-input corpus (`tests/robustness/`, made by `make_corpus.py`):
//! every case gets its expected outcome, and none panics, hangs, writes
//! NaN/Inf or leaves a partial file.
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use strahl_compare::read_image;

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/robustness")
}

#[cfg(unix)]
fn case_path(entry: &serde_json::Value) -> PathBuf {
    use std::os::unix::ffi::OsStringExt;
    let dir = corpus_dir().join("corpus");
    match entry["file"].as_str() {
        Some(name) => dir.join(name),
        None => {
            let hex = entry["file_hex"].as_str().unwrap();
            let bytes: Vec<u8> =
                (0..hex.len()).step_by(2).map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap()).collect();
            dir.join(std::ffi::OsString::from_vec(bytes))
        }
    }
}

#[cfg(unix)]
#[test]
fn every_bad_input_gets_its_expected_outcome() {
    let expected: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(corpus_dir().join("expected.json")).unwrap()).unwrap();
    assert!(expected.len() >= 40, "the corpus has {} cases", expected.len());
    let out_root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("robustness");
    let _ = std::fs::remove_dir_all(&out_root);
    let mut problems = vec![];
    for (k, entry) in expected.iter().enumerate() {
        let path = case_path(entry);
        let label = entry["file"].as_str().map(str::to_owned).unwrap_or_else(|| path.display().to_string());
        let out_dir = out_root.join(k.to_string());
        std::fs::create_dir_all(&out_dir).unwrap();
        let out = out_dir.join("out.exr");
        let start = Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_strahl"))
            .arg("render")
            .arg(&path)
            .args(["--width", "32", "--height", "24", "-o"])
            .arg(&out)
            .args(entry["args"].as_array().unwrap().iter().map(|a| a.as_str().unwrap()))
            .output()
            .unwrap();
        let took = start.elapsed();
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        let mentions: Vec<&str> = entry["mentions"].as_array().unwrap().iter().map(|m| m.as_str().unwrap()).collect();
        let mut fail = |why: String| problems.push(format!("{label}: {why}\n    stderr: {}", stderr.trim_end()));
        if took > Duration::from_secs(20) {
            fail(format!("took {took:?}"));
        }
        if o.status.code() == Some(101) || stderr.contains("panicked") || stderr.contains("internal error") {
            fail("panicked".into());
            continue;
        }
        let leftovers: Vec<_> =
            std::fs::read_dir(&out_dir).unwrap().map(|e| e.unwrap().file_name()).filter(|n| n != "out.exr").collect();
        if !leftovers.is_empty() {
            fail(format!("left temporary files {leftovers:?}"));
        }
        match entry["expect"].as_str().unwrap() {
            "error" => {
                if o.status.code() != Some(1) {
                    fail(format!("expected exit 1, got {:?}", o.status.code()));
                }
                if stderr.trim_end().lines().count() != 1 {
                    fail("expected exactly one line on stderr".into());
                }
                let file_name = path.file_name().unwrap().to_string_lossy().into_owned();
                if !stderr.contains(&file_name) && !stderr.contains(&path.display().to_string()) {
                    fail("the error does not name the file".into());
                }
                if out.exists() {
                    fail("an output file was written".into());
                }
                for m in &mentions {
                    if !stderr.contains(m) {
                        fail(format!("the error does not mention {m:?}"));
                    }
                }
            }
            expect @ ("warn" | "ok") => {
                if !o.status.success() {
                    fail(format!("expected success, got {:?}", o.status.code()));
                    continue;
                }
                match read_image(&out) {
                    Ok(img) => {
                        let finite = img.rgb.iter().flatten().chain(img.alpha.iter().flatten()).all(|v| v.is_finite());
                        if !finite {
                            fail("the image has NaN or Inf".into());
                        }
                    }
                    Err(e) => fail(format!("the image is not readable: {e}")),
                }
                let warnings: Vec<&str> = stderr.lines().filter(|l| l.contains("warning")).collect();
                if expect == "warn" && warnings.is_empty() {
                    fail("expected a warning".into());
                }
                for m in &mentions {
                    if !warnings.iter().any(|w| w.contains(m)) {
                        fail(format!("no warning mentions {m:?}"));
                    }
                }
            }
            other => panic!("unknown expectation {other}"),
        }
    }
    assert!(problems.is_empty(), "{} of {} cases went wrong:\n{}", problems.len(), expected.len(), problems.join("\n"));
}
