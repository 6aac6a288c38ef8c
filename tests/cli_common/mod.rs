//! Helpers the command-line test files share (tests/cli.rs, aov.rs,
//! tiles.rs, farm_slurm.rs, …): run the built `strahl`, a fresh scratch folder
//! per test, the reference-case scenes.
#![allow(dead_code)] // each test file uses its own subset

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `strahl` binary of this build with `args`.
pub fn strahl<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strahl")).args(args).output().expect("strahl runs")
}

/// [`strahl`] in the working directory `dir`.
pub fn strahl_in<S: AsRef<OsStr>>(dir: &Path, args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strahl")).current_dir(dir).args(args).output().expect("strahl runs")
}

/// An empty folder `suite/test` under cargo's test scratch directory.
pub fn scratch(suite: &str, test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(suite).join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The scene of reference case `name` (tests/refcases/NAME/scene.gltf, or
/// under `STRAHL_REFCASES`).
pub fn scene(name: &str) -> String {
    strahl_compare::refcases_dir().join(name).join("scene.gltf").display().to_string()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
