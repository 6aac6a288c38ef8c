//! The `strahl` command line as a user meets it: flag checks, the written
//! files (EXR read back by OpenEXR itself, PNG transforms), and that a
//! failed or interrupted render leaves no file behind.
use std::path::{Path, PathBuf};
use std::process::Command;

mod cli_common;
use cli_common::{scene, stderr, strahl};

fn scratch(test: &str) -> PathBuf {
    cli_common::scratch("cli", test)
}

use strahl_compare::read_image;

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// Every bad flag: one line on stderr that says what is wrong, exit 2, and
/// nothing written.
#[test]
fn bad_flags_are_one_line_errors() {
    let dir = scratch("bad_flags");
    let out = dir.join("out.exr").display().to_string();
    let missing_dir = dir.join("no/such/dir/out.exr").display().to_string();
    let tri = scene("diffuse_triangle");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--width", "0"], "--width"),
        (vec!["--width", "-5"], "-5"),
        (vec!["--width", "99999999999"], "--width"),
        (vec!["--height", "0"], "--height"),
        (vec!["--spp", "0"], "--spp"),
        (vec!["--ambient", "red"], "--ambient"),
        (vec!["--background", "1,2"], "--background"),
        (vec!["--background", "1,nan,0"], "--background"),
        (vec!["--light-units", "lumens"], "--light-units"),
        (vec!["--threads", "0"], "--threads"),
        (vec!["--png-transform", "gamma"], "--png-transform"),
        (vec!["--max-memory", "lots"], "--max-memory"),
        (vec!["--width", "60000", "--height", "60000"], "--max-memory"),
        (vec!["--width", "2000", "--height", "2000", "--max-memory", "1M"], "--max-memory"),
    ];
    for (extra, mention) in cases {
        let mut args = vec!["render", &tri, "-o", &out];
        args.extend(&extra);
        let o = strahl(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: one line, got {err:?}");
        assert!(err.contains(mention), "{extra:?}: the error names {mention}: {err}");
    }
    for (target, mention) in [(dir.join("out.jpg").display().to_string(), "out.jpg"), (missing_dir, "does not exist")] {
        let o = strahl(&["render", &tri, "-o", &target]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{target}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
        assert!(err.contains(mention), "{err}");
    }
    let o = strahl(&["render", &tri]);
    assert_eq!(o.status.code(), Some(2), "no output given");
    assert!(files_in(&dir).is_empty(), "nothing was written: {:?}", files_in(&dir));
}

#[test]
fn missing_scene_is_an_error_that_names_it() {
    let dir = scratch("missing_scene");
    let out = dir.join("out.exr").display().to_string();
    let o = strahl(&["render", "/no/such/scene.gltf", "-o", &out]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("/no/such/scene.gltf"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
    assert!(files_in(&dir).is_empty());
}

#[test]
fn a_broken_scene_leaves_no_output() {
    let dir = scratch("broken_scene");
    let broken = dir.join("broken.gltf");
    std::fs::write(
        &broken,
        b"{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [{\"byteLength\": 1000, \"uri\": \"gone.bin\"}]",
    )
    .unwrap();
    let out = dir.join("out.exr").display().to_string();
    let o = strahl(&["render", broken.to_str().unwrap(), "-o", &out]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("broken.gltf"), "{}", stderr(&o));
    assert_eq!(files_in(&dir), ["broken.gltf"]);
}

/// Ctrl-C mid-render: exit 130, and neither the output nor a temporary file
/// remains.
#[cfg(unix)]
#[test]
fn interrupted_render_leaves_nothing() {
    let dir = scratch("interrupted");
    let out = dir.join("big.exr");
    let mut child = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args([
            "render",
            &scene("specular_shininess"),
            "--width",
            "4000",
            "--height",
            "3000",
            "--spp",
            "64",
            "--quiet",
            "-o",
        ])
        .arg(&out)
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status}");
    assert!(files_in(&dir).is_empty(), "left behind: {:?}", files_in(&dir));
}

/// Reads an EXR with OpenEXR's Python binding (an independent reader):
/// channel names with types, and the RGBA planes.
fn read_with_openexr(path: &Path) -> (String, usize, usize, Vec<(char, Vec<f32>)>) {
    let raw = path.with_extension("raw");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/read_exr.py");
    let o = Command::new("python3").arg(&script).arg(path).arg(&raw).output().expect("python3 runs");
    assert!(
        o.status.success(),
        "OpenEXR's Python binding could not read {} (install it with `python3 -m pip install OpenEXR numpy`): {}",
        path.display(),
        stderr(&o)
    );
    let bytes = std::fs::read(&raw).unwrap();
    let w = u32::from_le_bytes(bytes[0..4].try_into().unwrap()) as usize;
    let h = u32::from_le_bytes(bytes[4..8].try_into().unwrap()) as usize;
    let mut planes = vec![];
    let mut at = 8;
    while at < bytes.len() {
        let name = bytes[at] as char;
        at += 1;
        let plane: Vec<f32> =
            bytes[at..at + 4 * w * h].chunks(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect();
        at += 4 * w * h;
        planes.push((name, plane));
    }
    (String::from_utf8_lossy(&o.stdout).trim().to_string(), w, h, planes)
}

#[test]
fn exr_round_trip_through_openexr() {
    let dir = scratch("exr_round_trip");
    let full = dir.join("full.exr");
    let half = dir.join("half.exr");
    let tri = scene("spheres_flat_smooth");
    let o =
        strahl(&["render", &tri, "--width", "64", "--height", "48", "--spp", "4", "-q", "-o", full.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = strahl(&[
        "render",
        &tri,
        "--width",
        "64",
        "--height",
        "48",
        "--spp",
        "4",
        "--half",
        "-q",
        "-o",
        half.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));

    let ours = read_image(&full).unwrap();
    let (types, w, h, planes) = read_with_openexr(&full);
    assert_eq!((w, h), (64, 48));
    assert_eq!(types, "R:float32 G:float32 B:float32 A:float32");
    let alpha = ours.alpha.as_ref().expect("alpha channel");
    assert!(alpha.iter().any(|&a| a > 0.0 && a < 1.0), "edge pixels are partly covered at 4 spp");
    for (name, plane) in &planes {
        for (k, &v) in plane.iter().enumerate() {
            let want = match name {
                'R' => ours.rgb[k][0],
                'G' => ours.rgb[k][1],
                'B' => ours.rgb[k][2],
                _ => alpha[k],
            };
            assert_eq!(v.to_bits(), want.to_bits(), "{name} at pixel {k}");
        }
    }

    let (types, _, _, half_planes) = read_with_openexr(&half);
    assert_eq!(types, "R:float16 G:float16 B:float16 A:float16");
    for ((name, h), (_, f)) in half_planes.iter().zip(&planes) {
        for (k, (&hv, &fv)) in h.iter().zip(f).enumerate() {
            assert_eq!(hv, half::f16::from_f32(fv).to_f32(), "{name} at pixel {k}: half is the f32 value rounded");
        }
    }
}

#[test]
fn png_srgb_and_linear_transforms() {
    let dir = scratch("png");
    let tri = scene("diffuse_triangle");
    let (exr, srgb, linear) = (dir.join("a.exr"), dir.join("srgb.png"), dir.join("linear.png"));
    let o = strahl(&[
        "render",
        &tri,
        "--width",
        "80",
        "--height",
        "60",
        "-q",
        "-o",
        exr.to_str().unwrap(),
        "-o",
        srgb.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = strahl(&[
        "render",
        &tri,
        "--width",
        "80",
        "--height",
        "60",
        "-q",
        "--png-transform",
        "linear",
        "-o",
        linear.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let film = read_image(&exr).unwrap();
    let s = image::open(&srgb).unwrap().to_rgb8();
    let l = image::open(&linear).unwrap().to_rgb8();
    assert_eq!((s.width(), s.height()), (80, 60));
    let mut mid_tones = 0;
    for (k, rgb) in film.rgb.iter().enumerate() {
        let (x, y) = ((k % 80) as u32, (k / 80) as u32);
        for (c, &value) in rgb.iter().enumerate() {
            let v = value.clamp(0.0, 1.0);
            let want_linear = (v * 255.0).round() as u8;
            let srgb_v = if v <= 0.003_130_8 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
            let want_srgb = (srgb_v * 255.0).round() as u8;
            assert_eq!(l.get_pixel(x, y)[c], want_linear, "linear PNG at ({x}, {y}) channel {c}");
            assert_eq!(s.get_pixel(x, y)[c], want_srgb, "sRGB PNG at ({x}, {y}) channel {c}");
            if v > 0.05 && v < 0.95 {
                mid_tones += 1;
                assert!(want_srgb > want_linear, "sRGB lifts mid tones");
            }
        }
    }
    assert!(mid_tones > 100, "the image has mid tones to tell the transforms apart ({mid_tones})");
}

#[test]
fn same_file_for_one_and_two_threads() {
    let dir = scratch("threads");
    let tri = scene("specular_shininess");
    let mut bytes = vec![];
    for threads in ["1", "2"] {
        let out = dir.join(format!("t{threads}.exr"));
        let o = strahl(&[
            "render",
            &tri,
            "--width",
            "96",
            "--height",
            "72",
            "--spp",
            "4",
            "--threads",
            threads,
            "-q",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        bytes.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(bytes[0], bytes[1]);
}

#[test]
fn summary_line_names_the_files() {
    let dir = scratch("summary");
    let out = dir.join("s.png");
    let o = strahl(&["render", &scene("diffuse_triangle"), "--width", "32", "-o", out.to_str().unwrap()]);
    assert!(o.status.success());
    let err = stderr(&o);
    assert!(err.contains("32×24") && err.contains("Mrays/s") && err.contains("s.png"), "{err}");
    assert_eq!(files_in(&dir), ["s.png"]);
}

/// The README's first command, smaller: the showcase loads with no warning
/// and lights every object.
#[test]
fn showcase_renders_cleanly() {
    let dir = scratch("showcase");
    let out = dir.join("showcase.exr");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/showcase.gltf");
    let o = strahl(&["render", scene.to_str().unwrap(), "--width", "96", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(!err.contains("warning"), "{err}");
    let img = read_image(&out).unwrap();
    assert_eq!((img.width, img.height), (96, 54), "16:9 from the camera's aspectRatio");
    let lit = img.rgb.iter().filter(|p| p.iter().any(|&c| c > 0.05)).count();
    assert!(lit > img.rgb.len() / 2, "most of the frame is lit ground and objects ({lit})");
}

fn turntable() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/turntable.gltf").display().to_string()
}

/// `--frames` renders every frame from one process into the `#` names; each
/// equals the same frame rendered alone with `--frame`; `--skip-existing`
/// renders only what is missing.
#[test]
fn frames_fill_the_hash_names_and_skip_existing_renders_only_the_missing() {
    let dir = scratch("frames");
    let pattern = dir.join("shot_###.png").display().to_string();
    let scene = turntable();
    let base = ["--width", "32", "--height", "18", "--threads", "2"];
    let mut args = vec!["render", &scene, "--frames", "1-25:12", "-o", &pattern];
    args.extend(base);
    let o = strahl(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(files_in(&dir), ["shot_001.png", "shot_013.png", "shot_025.png"]);
    let read = |name: &str| std::fs::read(dir.join(name)).unwrap();
    assert_ne!(read("shot_001.png"), read("shot_013.png"), "the camera turns between frames");

    let single = dir.join("alone.png").display().to_string();
    let mut args = vec!["render", &scene, "--frame", "13", "-o", &single];
    args.extend(base);
    assert_eq!(strahl(&args).status.code(), Some(0));
    assert_eq!(read("alone.png"), read("shot_013.png"));

    std::fs::remove_file(dir.join("shot_013.png")).unwrap();
    std::fs::remove_file(dir.join("alone.png")).unwrap();
    let before = std::fs::metadata(dir.join("shot_001.png")).unwrap().modified().unwrap();
    let mut args = vec!["render", &scene, "--frames", "1-25:12", "--skip-existing", "-o", &pattern];
    args.extend(base);
    let o = strahl(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stderr(&o).matches("skipped").count(), 2, "{}", stderr(&o));
    assert_eq!(files_in(&dir), ["shot_001.png", "shot_013.png", "shot_025.png"]);
    assert_eq!(std::fs::metadata(dir.join("shot_001.png")).unwrap().modified().unwrap(), before);
    let mut args = vec!["render", &scene, "--frame", "13", "-o", &single];
    args.extend(base);
    strahl(&args);
    assert_eq!(read("alone.png"), read("shot_013.png"));
}

/// Bad frame flags: one line, exit 2, nothing written.
#[test]
fn bad_frame_flags_are_one_line_usage_errors() {
    let dir = scratch("bad_frames");
    let scene = turntable();
    let plain = dir.join("out.png").display().to_string();
    let hashed = dir.join("f_##.png").display().to_string();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--frames", "1-3", "-o", &plain], "#"),
        (vec!["--frames", "3-1", "-o", &hashed], "--frames"),
        (vec!["--frames", "1-5:0", "-o", &hashed], "--frames"),
        (vec!["--frames", "x", "-o", &hashed], "--frames"),
        (vec!["--frames", "1-3", "--time", "0.5", "-o", &hashed], "--time"),
        (vec!["--frame", "2", "--time", "0.5", "-o", &plain], "--time"),
        (vec!["--frame", "-2", "-o", &plain], "-2"),
        (vec!["--fps", "0", "--frame", "2", "-o", &plain], "--fps"),
        (vec!["--animation", "Walk", "-o", &plain], "--animation"),
    ];
    for (extra, mention) in cases {
        let mut args = vec!["render", &scene, "--width", "8", "--height", "8"];
        args.extend(&extra);
        let o = strahl(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: one line, got {err:?}");
        assert!(err.contains(mention), "{extra:?}: the error names {mention}: {err}");
    }
    assert!(files_in(&dir).is_empty());
}

/// With only the camera animated (`--animation` picks the turntable), the
/// geometry does not move: the second frame reuses the BVH, and its image
/// is still the same bits as that frame rendered alone.
#[test]
fn frames_with_still_geometry_reuse_the_bvh() {
    let dir = scratch("frames_reuse");
    let pattern = dir.join("turn_#.exr").display().to_string();
    let scene = turntable();
    let base = ["--width", "24", "--height", "16", "--animation", "TurntableAction"];
    let mut args = vec!["render", &scene, "--frames", "1-13:12", "-o", &pattern];
    args.extend(base);
    let o = strahl(&args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.contains("frame ")).collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(!lines[0].contains("reused") && lines[1].contains("reused"), "{err}");
    let single = dir.join("alone.exr").display().to_string();
    let mut args = vec!["render", &scene, "--frame", "13", "-o", &single];
    args.extend(base);
    assert_eq!(strahl(&args).status.code(), Some(0));
    assert_eq!(std::fs::read(dir.join("turn_13.exr")).unwrap(), std::fs::read(dir.join("alone.exr")).unwrap());
    assert_ne!(std::fs::read(dir.join("turn_1.exr")).unwrap(), std::fs::read(dir.join("turn_13.exr")).unwrap());
}
