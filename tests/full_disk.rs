//! A full file system (issue 23): `render` (EXR and PNG), `merge`, `export`
//! and `farm slurm` writing to a 1 MiB tmpfs that is already full each end
//! with one error line naming the file, exit 1, and leave no temporary or
//! partial file. The tmpfs is mounted in a private user and mount
//! namespace (`unshare -rm`), so no root is needed and nothing outlives
//! the test; where the machine does not allow that, the test says so and
//! passes without checking.
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `args` (with `@` standing for the full directory) in a namespace
/// where that directory is a full 1 MiB tmpfs; returns the exit code, the
/// stderr, and what the command left there (besides the filler), or
/// `None` when the namespace or the mount is not allowed here.
fn on_full_disk(test: &str, args: &[&str]) -> Option<(i32, String, String)> {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("full_disk").join(test);
    let _ = std::fs::remove_dir_all(&root);
    let full: PathBuf = root.join("full");
    std::fs::create_dir_all(&full).unwrap();
    let script = r#"
        d=$1; shift
        mount -t tmpfs -o size=1m tmpfs "$d" || exit 200
        mkdir "$d/ex"
        head -c 2M /dev/zero > "$d/filler" 2>/dev/null
        "$@" 2> "$d.stderr"; rc=$?
        rm -f "$d/filler"
        rmdir "$d/ex" 2>/dev/null
        ls -A "$d" > "$d.left"
        [ -d "$d/ex" ] && ls -A "$d/ex" >> "$d.left"
        exit $rc"#;
    let exe = env!("CARGO_BIN_EXE_strahl");
    let full_s = full.to_str().unwrap();
    let status = Command::new("unshare")
        .args(["-rm", "sh", "-c", script, "sh", full_s, exe])
        .args(args.iter().map(|a| a.replace('@', full_s)))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .status();
    let code = match status {
        Ok(s) if s.code() != Some(200) && s.code().is_some() => s.code().unwrap(),
        other => {
            println!("SKIPPED: cannot mount a tmpfs in a user namespace here (unshare -rm: {other:?})");
            return None;
        }
    };
    let read = |ext: &str| std::fs::read_to_string(root.join(format!("full{ext}"))).unwrap_or_default();
    Some((code, read(".stderr"), read(".left")))
}

fn check(test: &str, args: &[&str], names: &str) {
    let Some((code, stderr, left)) = on_full_disk(test, args) else { return };
    assert_eq!(code, 1, "{test}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{test}: {stderr}");
    assert!(stderr.contains(names) && stderr.contains("No space left on device"), "{test}: {stderr}");
    assert_eq!(stderr.matches("No space left").count(), 1, "{test}: said twice: {stderr}");
    assert!(left.trim().is_empty(), "{test}: left {left:?}");
}

#[test]
fn render_to_a_full_disk() {
    check("exr", &["render", "scenes/showcase.gltf", "--width", "64", "-q", "-o", "@/out.exr"], "full/out.exr");
    check("png", &["render", "scenes/showcase.gltf", "--width", "64", "-q", "-o", "@/out.png"], "full/out.png");
    check(
        "frames",
        &["render", "scenes/showcase.gltf", "--width", "16", "-q", "--frames", "1-2", "-o", "@/f_##.exr"],
        "full/f_01.exr",
    );
}

#[test]
fn merge_to_a_full_disk() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("full_disk_bands");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = env!("CARGO_BIN_EXE_strahl");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for k in 0..2 {
        let band = dir.join(format!("b{k}.exr"));
        let tile = format!("{k}/2");
        let o = Command::new(exe)
            .current_dir(&root)
            .args(["render", "scenes/showcase.gltf", "--width", "64", "-q", "--tile", &tile, "-o"])
            .arg(&band)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let b0 = dir.join("b0.exr");
    let b1 = dir.join("b1.exr");
    check("merge", &["merge", b0.to_str().unwrap(), b1.to_str().unwrap(), "-o", "@/m.exr"], "full/m.exr");
}

#[test]
fn export_to_a_full_disk() {
    check(
        "povray",
        &["export", "scenes/showcase.gltf", "--to", "povray", "--width", "64", "-o", "@/ex/s.pov"],
        "full/ex/s",
    );
    check(
        "mitsuba",
        &["export", "scenes/showcase.gltf", "--to", "mitsuba", "--width", "64", "-o", "@/ex/s.xml"],
        "full/ex/s",
    );
}

#[test]
fn farm_scripts_to_a_full_disk() {
    check("farm", &["farm", "slurm", "scenes/showcase.gltf", "--frames", "1-2", "-o", "@/f_#.exr"], "full/f.sbatch");
    check("farm_tiles", &["farm", "slurm", "scenes/showcase.gltf", "--tiles", "2", "-o", "@/p.exr"], "full/p.sbatch");
}
