//! Two writers at once (issue 23). Every output goes to a temporary name
//! unique to the process (`.NAME.strahl-tmp-PID`) and is renamed into
//! place, and a rename replaces a file whole, so two `strahl render`
//! processes writing one path both succeed and the file is one of the two
//! images, never a mix. Two workers running one `--frames` sequence with
//! `--skip-existing` write every frame, each whole, and render each once:
//! a worker claims a frame with a lock on `.NAME.strahl-lock` beside its
//! first output, and skips a frame another worker holds.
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

/// The frame a line of `strahl render`'s stderr is about, and whether it
/// says the frame was rendered: "strahl: frame 7: …" (rendered) or
/// "strahl: …/f_07.exr: exists, skipped (--skip-existing)".
fn frame_of(line: &str) -> Option<(u32, bool)> {
    if let Some(rest) = line.strip_prefix("strahl: frame ") {
        return Some((rest.split(':').next()?.parse().ok()?, true));
    }
    let name = line.strip_suffix(", skipped (--skip-existing)")?.rsplit('/').next()?;
    Some((name.strip_prefix("f_")?.split(['.', ':']).next()?.parse().ok()?, false))
}

fn stderr_of(child: Child) -> String {
    let o = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "exit {:?}: {text}", o.status.code());
    text
}

#[test]
fn two_workers_on_one_sequence_render_every_frame_once_and_whole() {
    let dir = scratch("sequence");
    let one = dir.join("one");
    let shared = dir.join("shared");
    std::fs::create_dir_all(&one).unwrap();
    std::fs::create_dir_all(&shared).unwrap();
    const N: u32 = 8;
    // Slow enough per frame (tenths of a second) that the two overlap.
    let worker = |out: &Path, quiet: bool| {
        let pattern = out.join("f_##.exr");
        let mut args = vec![
            "render",
            "scenes/turntable.gltf",
            "--width",
            "96",
            "--spp",
            "64",
            "--threads",
            "1",
            "--frames",
            "1-8",
            "--skip-existing",
            "-o",
            pattern.to_str().unwrap(),
        ];
        if quiet {
            args.push("-q");
        }
        spawn(&args)
    };
    finish(worker(&one, true));
    let (a, b) = (worker(&shared, false), worker(&shared, false));
    let logs = [stderr_of(a), stderr_of(b)];
    let mut rendered = vec![0; N as usize + 1];
    for log in &logs {
        let mut seen = vec![0; N as usize + 1];
        let mut mine = 0;
        for (frame, done) in log.lines().filter_map(frame_of) {
            seen[frame as usize] += 1;
            if done {
                rendered[frame as usize] += 1;
                mine += 1;
            }
        }
        assert_eq!(&seen[1..], &[1; N as usize], "a worker did not say once what it did with each frame:\n{log}");
        assert!(mine >= 1, "a worker rendered nothing, so the two did not overlap:\n{}\n---\n{}", logs[0], logs[1]);
    }
    assert_eq!(&rendered[1..], &[1; N as usize], "a frame not rendered exactly once:\n{}\n---\n{}", logs[0], logs[1]);
    let expected: Vec<String> = (1..=N).map(|f| format!("f_{f:02}.exr")).collect();
    assert_eq!(names(&shared), expected, "every frame, and no temporary or lock file");
    for name in &expected {
        let (got, want) = (std::fs::read(shared.join(name)).unwrap(), std::fs::read(one.join(name)).unwrap());
        assert!(got == want, "{name} differs from the single-process render ({} vs {} bytes)", got.len(), want.len());
    }
    // Run again: everything exists, nothing is rewritten.
    let before: Vec<_> =
        expected.iter().map(|n| std::fs::metadata(shared.join(n)).unwrap().modified().unwrap()).collect();
    let again = stderr_of(worker(&shared, false));
    assert!(again.contains("exists already"), "{again}");
    let after: Vec<_> =
        expected.iter().map(|n| std::fs::metadata(shared.join(n)).unwrap().modified().unwrap()).collect();
    assert_eq!(before, after);
}

/// A frame whose lock another process holds is skipped, with a message; a
/// lock file that nobody holds (left by a killed worker) does not block,
/// and is removed once the frame is written. Without `--skip-existing`
/// nothing is claimed, so a held lock changes nothing.
#[test]
fn a_held_frame_lock_skips_the_frame_and_a_stale_one_does_not() {
    let dir = scratch("lock");
    let pattern = dir.join("f_##.exr");
    let render = |extra: &[&str]| {
        let mut args = vec![
            "render",
            "scenes/turntable.gltf",
            "--width",
            "32",
            "--frames",
            "1-2",
            "-o",
            pattern.to_str().unwrap(),
        ];
        args.extend(extra);
        spawn(&args)
    };
    let lock_path = dir.join(".f_01.exr.strahl-lock");
    let lock = std::fs::File::create(&lock_path).unwrap();
    lock.try_lock().unwrap();

    let log = stderr_of(render(&["--skip-existing"]));
    assert!(log.contains("f_01.exr: being rendered by another worker, skipped (--skip-existing)"), "{log}");
    assert!(log.contains("strahl: frame 2:"), "{log}");
    assert_eq!(names(&dir), [".f_01.exr.strahl-lock", "f_02.exr"], "frame 1 was rendered under another's lock");

    // The holder dies: its lock goes, its file stays.
    drop(lock);
    let log = stderr_of(render(&["--skip-existing"]));
    assert!(log.contains("strahl: frame 1:"), "the stale lock file blocked frame 1: {log}");
    assert!(log.contains("f_02.exr: exists, skipped"), "{log}");
    assert_eq!(names(&dir), ["f_01.exr", "f_02.exr"], "the lock file was not removed");

    // Without --skip-existing: no claim, the frames are rendered as asked.
    let lock = std::fs::File::create(&lock_path).unwrap();
    lock.try_lock().unwrap();
    let log = stderr_of(render(&[]));
    assert!(log.contains("strahl: frame 1:") && log.contains("strahl: frame 2:"), "{log}");
    assert_eq!(names(&dir), [".f_01.exr.strahl-lock", "f_01.exr", "f_02.exr"]);
}
