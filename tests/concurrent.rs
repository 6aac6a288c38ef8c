//! Two writers at once (issue 23). Every output goes to a temporary name
//! unique to the process (`.NAME.strahl-tmp-PID`) and is renamed into
//! place, and a rename replaces a file whole, so two `strahl render`
//! processes writing one path both succeed and the file is one of the two
//! images, never a mix; two workers running one `--frames` sequence with
//! `--skip-existing` write every frame, each whole.
use std::path::{Path, PathBuf};
use std::process::{Child, Command};

fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("concurrent").join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_strahl"))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .args(args)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

fn finish(child: Child) {
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "exit {:?}: {}", o.status.code(), String::from_utf8_lossy(&o.stderr));
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn two_renders_to_one_path_leave_one_whole_image() {
    let dir = scratch("one_path");
    let render = |background: &str, out: &Path| {
        spawn(&[
            "render",
            "scenes/showcase.gltf",
            "--width",
            "160",
            "-q",
            "--background",
            background,
            "-o",
            out.to_str().unwrap(),
        ])
    };
    // The two images, each alone.
    let (red, blue) = (dir.join("red.exr"), dir.join("blue.exr"));
    finish(render("1,0,0", &red));
    finish(render("0,0,1", &blue));
    let (red, blue) = (std::fs::read(red).unwrap(), std::fs::read(blue).unwrap());
    assert_ne!(red, blue);
    let shared = dir.join("shared.exr");
    for round in 0..4 {
        let a = render("1,0,0", &shared);
        let b = render("0,0,1", &shared);
        finish(a);
        finish(b);
        let got = std::fs::read(&shared).unwrap();
        assert!(got == red || got == blue, "round {round}: the file is neither image ({} bytes)", got.len());
        assert_eq!(names(&dir), ["blue.exr", "red.exr", "shared.exr"], "round {round}");
    }
}

#[test]
fn two_workers_on_one_sequence_write_every_frame_whole() {
    let dir = scratch("sequence");
    let pattern = dir.join("f_##.png");
    let worker = || {
        spawn(&[
            "render",
            "scenes/turntable.gltf",
            "--width",
            "48",
            "-q",
            "--frames",
            "1-16",
            "--skip-existing",
            "-o",
            pattern.to_str().unwrap(),
        ])
    };
    let (a, b) = (worker(), worker());
    finish(a);
    finish(b);
    let expected: Vec<String> = (1..=16).map(|f| format!("f_{f:02}.png")).collect();
    assert_eq!(names(&dir), expected, "every frame, and no temporary file");
    for name in &expected {
        let image = strahl_compare::read_image(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(image.width, 48, "{name}");
    }
    // Run again: everything exists, nothing is rewritten.
    let before: Vec<_> = expected.iter().map(|n| std::fs::metadata(dir.join(n)).unwrap().modified().unwrap()).collect();
    finish(worker());
    let after: Vec<_> = expected.iter().map(|n| std::fs::metadata(dir.join(n)).unwrap().modified().unwrap()).collect();
    assert_eq!(before, after);
}
