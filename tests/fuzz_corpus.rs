//! The fuzz targets' smoke mode (`scripts/fuzz.sh --smoke`, CI): every
//! kept input (`fuzz/kept/<target>/`: the minimized corpora and every
//! finding, kept as a regression case) and the bad-input corpus run
//! through the same harness functions the cargo-fuzz targets call, without
//! cargo-fuzz or sanitizers. None may panic.
#[path = "../fuzz/harness.rs"]
mod harness;

use std::path::{Path, PathBuf};

fn inputs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> =
        std::fs::read_dir(dir).map_or_else(|_| Vec::new(), |d| d.map(|e| e.unwrap().path()).collect());
    v.sort();
    v
}

fn replay(target: &str, run: fn(&[u8])) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let kept = inputs(&root.join("fuzz/kept").join(target));
    assert!(!kept.is_empty(), "fuzz/kept/{target} is empty");
    for path in kept {
        let bytes = std::fs::read(&path).unwrap();
        let result = std::panic::catch_unwind(|| run(&bytes));
        assert!(result.is_ok(), "{} panicked", path.display());
    }
    // A few fixed byte strings as well: all zeros, all ones, a ramp.
    for bytes in [vec![0u8; 256], vec![0xFF; 256], (0..=255).collect()] {
        run(&bytes);
    }
}

#[test]
fn animation() {
    replay("animation", harness::animation);
}

#[test]
fn skin() {
    replay("skin", harness::skin);
}

#[test]
fn morph() {
    replay("morph", harness::morph);
}

#[test]
fn alpha() {
    replay("alpha", harness::alpha);
}

#[test]
fn exr_band() {
    replay("exr_band", harness::exr_band);
}
