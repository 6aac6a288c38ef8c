//! `strahl farm slurm` without Slurm: the scripts it writes (their
//! #SBATCH lines, quoting, per-task flags), that running them as Slurm
//! would (each task with its SLURM_ARRAY_TASK_ID, then the merge) gives the
//! single render's file, and its usage errors. The real cluster is
//! scripts/suite-slurm.sh.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod cli_common;
use cli_common::{scene, stderr, strahl_in};

fn scratch(test: &str) -> PathBuf {
    cli_common::scratch("farm", test)
}

fn stdout_lines(o: &Output) -> Vec<String> {
    String::from_utf8_lossy(&o.stdout).lines().map(str::to_string).collect()
}

/// Runs `script` with bash as Slurm would run array task `task` (or a
/// plain job for `None`).
fn run_script(script: &Path, task: Option<u32>) {
    let mut command = Command::new("bash");
    command.arg(script);
    if let Some(k) = task {
        command.env("SLURM_ARRAY_TASK_ID", k.to_string());
    }
    let o = command.output().unwrap();
    assert!(o.status.success(), "{} task {task:?}: {}", script.display(), stderr(&o));
}

#[test]
fn tile_scripts_run_as_slurm_would_give_the_single_render() {
    // A directory name that needs quoting, and a relative output.
    let dir = scratch("tiles").join("it's a dir");
    std::fs::create_dir_all(&dir).unwrap();
    let spheres = scene("spheres_flat_smooth");
    let flags = ["--width", "32", "--height", "24", "--spp", "2", "--background", "0.1,0.2,0.3"];
    let mut args = vec!["farm", "slurm", &spheres, "-o", "poster.exr", "--tiles", "5", "--max-parallel", "3"];
    args.extend(flags);
    args.extend(["--sbatch-arg=--partition=short", "--sbatch-arg", "--comment=a b#c", "--quiet"]);
    let o = strahl_in(&dir, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines = stdout_lines(&o);
    assert_eq!(lines.len(), 2, "{lines:?}");
    let (array, merge) = (PathBuf::from(&lines[0]), PathBuf::from(&lines[1]));
    assert_eq!(array, dir.join("poster.sbatch"));
    assert_eq!(merge, dir.join("poster.merge.sbatch"));

    let text = std::fs::read_to_string(&array).unwrap();
    let exe = env!("CARGO_BIN_EXE_strahl");
    for needle in [
        "#!/bin/bash\n",
        "\n#SBATCH --job-name=strahl-poster\n",
        "\n#SBATCH --array=0-4%3\n",
        "\n#SBATCH --partition=short\n",
        "\n#SBATCH '--comment=a b#c'\n",
        &format!("\n#SBATCH '--output={}/poster-%A_%a.log'\n", dir.display().to_string().replace('\'', "\\'")),
        &format!("\nexec {exe} render {spheres} "),
        " --width 32 --height 24 --spp 2 --background 0.1,0.2,0.3 ",
        " --tile \"$SLURM_ARRAY_TASK_ID\"/5\n",
        "/it'\\''s a dir/poster.tile-'\"$SLURM_ARRAY_TASK_ID\"-of-5.exr",
    ] {
        assert!(text.contains(needle), "{needle:?} not in\n{text}");
    }
    let merge_text = std::fs::read_to_string(&merge).unwrap();
    assert!(merge_text.contains(&format!("\n{exe} merge ")), "{merge_text}");
    assert!(!merge_text.contains("--array"), "{merge_text}");

    let single = dir.join("single.exr");
    let mut render_args = vec!["render", &spheres, "--quiet", "-o", single.to_str().unwrap()];
    render_args.extend(flags);
    let o = strahl_in(&dir, &render_args);
    assert!(o.status.success(), "{}", stderr(&o));
    for k in [3, 0, 4, 1, 2] {
        run_script(&array, Some(k));
    }
    assert!(dir.join("poster.tile-3-of-5.exr").is_file());
    run_script(&merge, None);
    assert_eq!(std::fs::read(dir.join("poster.exr")).unwrap(), std::fs::read(&single).unwrap());
    assert!(!dir.join("poster.tile-3-of-5.exr").exists(), "the merge job removes the tiles");
}

#[test]
fn frame_script_runs_one_frame_per_task() {
    let dir = scratch("frames");
    let tri = scene("diffuse_triangle");
    let args = [
        "farm",
        "slurm",
        &tri,
        "-o",
        "shot_####.exr",
        "-o",
        "png/shot_####.png",
        "--frames",
        "1-12:2",
        "--width",
        "16",
        "--no-headlight",
    ];
    let o = strahl_in(&dir, &args);
    // The png directory does not exist yet: refused before anything is written.
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("png/shot_####.png"), "{}", stderr(&o));
    std::fs::create_dir(dir.join("png")).unwrap();
    let o = strahl_in(&dir, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines = stdout_lines(&o);
    assert_eq!(lines, [dir.join("shot.sbatch").display().to_string()]);
    let text = std::fs::read_to_string(&lines[0]).unwrap();
    for needle in [
        "\n#SBATCH --array=1-12:2\n",
        "\n#SBATCH --job-name=strahl-shot\n",
        &format!(" -o '{}/shot_####.exr' -o '{}/png/shot_####.png' ", dir.display(), dir.display()),
        " --no-headlight --width 16 ",
        " --frame \"$SLURM_ARRAY_TASK_ID\"\n",
    ] {
        assert!(text.contains(needle), "{needle:?} not in\n{text}");
    }
    assert!(!text.contains("--frames"), "{text}");
}

#[test]
fn farm_usage_errors_are_one_line_with_exit_2() {
    let dir = scratch("usage");
    let tri = scene("diffuse_triangle");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["-o", "a.exr"], "--frames"),
        (vec!["-o", "a.exr", "--tiles", "4", "--frames", "1-2"], "--frames"),
        (vec!["-o", "a.exr", "--tiles", "0"], "--tiles"),
        (vec!["-o", "a.png", "--tiles", "4"], "must be .exr"),
        (vec!["-o", "a.exr", "-o", "b.exr", "--tiles", "4"], "exactly one"),
        (vec!["-o", "a.exr", "--tiles", "4", "--tile", "1/4"], "--tiles N"),
        (vec!["-o", "a.exr", "--tiles", "40", "--height", "30"], "30 rows"),
        (vec!["-o", "a.exr", "--frames", "1-12"], "run of #"),
        (vec!["-o", "a_#.exr", "--frames", "12-1"], "after the last"),
        (vec!["-o", "a_#.exr", "--frames", "1-3:0"], "step"),
        (vec!["-o", "a.exr", "--tiles", "4", "--wait"], "--submit"),
        (vec!["-o", "a.exr", "--tiles", "4", "--max-parallel", "0"], "--max-parallel"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["farm", "slurm", &tri];
        args.extend(&extra);
        let o = strahl_in(&dir, &args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {needle:?} not in {err}");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "nothing written");
}

#[test]
fn submit_without_slurm_is_an_error_that_says_so() {
    let dir = scratch("no_sbatch");
    let empty = dir.join("empty-path");
    std::fs::create_dir(&empty).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .current_dir(&dir)
        .env("PATH", &empty)
        .args(["farm", "slurm", &scene("diffuse_triangle"), "-o", "a.exr", "--tiles", "2", "--submit"])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot run sbatch"), "{err}");
}

/// `--tiles` with `--frame N`: one frame in bands; the frame number is in
/// the band and merge names, and every task renders that frame.
#[test]
fn a_tiled_frame_names_its_bands_by_the_frame() {
    let dir = scratch("tiled_frame");
    let o = strahl_in(
        &dir,
        &[
            "farm",
            "slurm",
            &scene("diffuse_triangle"),
            "-o",
            "poster_###.exr",
            "--tiles",
            "3",
            "--frame",
            "7",
            "--width",
            "16",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.join("poster_007.sbatch")).unwrap();
    assert!(text.contains(" --frame 7 "), "{text}");
    assert!(text.contains("/poster_007.tile-\"$SLURM_ARRAY_TASK_ID\"-of-3.exr "), "{text}");
    let merge = std::fs::read_to_string(dir.join("poster_007.merge.sbatch")).unwrap();
    assert!(merge.contains(&format!(" -o {}/poster_007.exr\n", dir.display())), "{merge}");
    // Without --frame, a # in a tiled image's name is a usage error.
    let o = strahl_in(&dir, &["farm", "slurm", &scene("diffuse_triangle"), "-o", "p_#.exr", "--tiles", "3"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("needs --frame N"), "{}", stderr(&o));
}
