//! Contract, Tiles: `render --tile K/N` writes a band (the whole image as
//! display window, the band as data window), `merge` joins the bands into
//! the single render's file, bit for bit, and refuses bands that do not
//! make one image (gaps, overlaps, other sizes, other settings).
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod cli_common;
use cli_common::{scene, stderr, strahl};

fn scratch(test: &str) -> PathBuf {
    cli_common::scratch("tiles", test)
}

use strahl_image::read_exr_band;

/// Renders `scene` at 40×30, 2 spp, plus `extra` flags, to `out`.
fn render(scene: &str, out: &Path, extra: &[&str]) {
    let mut args: Vec<String> = ["render", scene, "--width", "40", "--height", "30", "--spp", "2", "--quiet", "-o"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.push(out.display().to_string());
    args.extend(extra.iter().map(|s| s.to_string()));
    let o = strahl(&args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
}

/// Band 1 of 4 of `scene` at 40 × `height`, `spp` samples, to `out`.
fn band_1_of_4(scene: &str, height: &str, spp: &str, out: &Path) {
    let o = strahl(&[
        "render",
        scene,
        "--width",
        "40",
        "--height",
        height,
        "--spp",
        spp,
        "--tile",
        "1/4",
        "--quiet",
        "-o",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

fn merge(bands: &[PathBuf], out: &Path) -> Output {
    let mut args: Vec<String> = vec!["merge".into()];
    args.extend(bands.iter().map(|b| b.display().to_string()));
    args.extend(["-o".into(), out.display().to_string()]);
    strahl(&args)
}

/// Renders the 7 bands of `scene` into `dir`; their paths, top band first.
fn bands(dir: &Path, scene: &str, n: u32, extra: &[&str]) -> Vec<PathBuf> {
    (0..n)
        .map(|k| {
            let band = dir.join(format!("band{k}.exr"));
            let mut flags = vec!["--tile".to_string(), format!("{k}/{n}")];
            flags.extend(extra.iter().map(|s| s.to_string()));
            render(scene, &band, &flags.iter().map(String::as_str).collect::<Vec<_>>());
            band
        })
        .collect()
}

#[test]
fn a_band_is_the_whole_image_display_window_and_its_rows_as_data_window() {
    let dir = scratch("band_windows");
    let whole = dir.join("whole.exr");
    render(&scene("spheres_flat_smooth"), &whole, &[]);
    let whole = read_exr_band(&whole).unwrap();
    // 30 rows in 7 bands: band 3 is rows ⌊3·30/7⌋ = 12 to ⌊4·30/7⌋ − 1 = 16.
    let band_path = dir.join("band.exr");
    render(&scene("spheres_flat_smooth"), &band_path, &["--tile", "3/7"]);
    let band = read_exr_band(&band_path).unwrap();
    assert_eq!((band.width, band.display_height, band.first_row, band.height), (40, 30, 12, 5));
    assert_eq!(band.pixels, whole.pixels[12 * 40..17 * 40]);
    let settings = band.text_attribute("strahlSettings").expect("the settings are recorded");
    assert!(settings.contains("\"spp\":2") && settings.contains("\"height\":30"), "{settings}");
    assert_eq!(Some(settings), whole.text_attribute("strahlSettings"), "the band is not recorded in the settings");
}

#[test]
fn merged_bands_are_the_single_render_byte_for_byte() {
    let dir = scratch("merge_equals_single");
    let tri = scene("spheres_flat_smooth");
    let single = dir.join("single.exr");
    render(&tri, &single, &[]);
    let mut parts = bands(&dir, &tri, 7, &[]);
    parts.reverse(); // any order
    let merged = dir.join("merged.exr");
    let o = merge(&parts, &merged);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&merged).unwrap(), std::fs::read(&single).unwrap());

    // Half floats stay half, and equal too.
    let single_half = dir.join("single_half.exr");
    render(&tri, &single_half, &["--half"]);
    let half_dir = dir.join("half");
    std::fs::create_dir_all(&half_dir).unwrap();
    let parts = bands(&half_dir, &tri, 3, &["--half"]);
    let merged_half = dir.join("merged_half.exr");
    let o = merge(&parts, &merged_half);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&merged_half).unwrap(), std::fs::read(&single_half).unwrap());
}

/// One line on stderr that contains every needle, exit 1, and no output.
fn refused(o: &Output, out: &Path, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for needle in needles {
        assert!(err.contains(needle), "{needle:?} not in {err}");
    }
    assert!(!out.exists(), "{} was written", out.display());
}

#[test]
fn merge_refuses_bands_that_do_not_make_one_image() {
    let dir = scratch("merge_refusals");
    let spheres = scene("spheres_flat_smooth");
    let b = bands(&dir, &spheres, 4, &[]);
    let out = dir.join("out.exr");
    let name = |p: &PathBuf| p.display().to_string();

    // A gap: band 1 missing.
    refused(
        &merge(&[b[0].clone(), b[2].clone(), b[3].clone()], &out),
        &out,
        &["rows 7–14", &name(&b[0]), &name(&b[2])],
    );
    // The last band missing.
    refused(&merge(&b[..3], &out), &out, &["rows 22–29", &name(&b[2])]);
    // The same band twice.
    refused(
        &merge(&[b[0].clone(), b[1].clone(), b[1].clone(), b[2].clone(), b[3].clone()], &out),
        &out,
        &["both hold rows 7–14", &name(&b[1])],
    );
    // Overlapping bands of two splits.
    let third = dir.join("third.exr");
    render(&spheres, &third, &["--tile", "0/3"]);
    refused(
        &merge(&[third.clone(), b[1].clone(), b[2].clone(), b[3].clone()], &out),
        &out,
        &["both hold rows 7–9", &name(&third), &name(&b[1])],
    );
    // Another image size.
    let other_size = dir.join("other_size.exr");
    band_1_of_4(&spheres, "32", "2", &other_size);
    refused(
        &merge(&[b[0].clone(), other_size.clone(), b[2].clone(), b[3].clone()], &out),
        &out,
        &["40×30", "40×32", &name(&other_size)],
    );
    // Other settings: spp.
    let other_spp = dir.join("other_spp.exr");
    band_1_of_4(&spheres, "30", "4", &other_spp);
    refused(
        &merge(&[b[0].clone(), other_spp.clone(), b[2].clone(), b[3].clone()], &out),
        &out,
        &["different settings", "spp 2 ≠ 4", &name(&other_spp)],
    );
    // Another scene.
    let other_scene = dir.join("other_scene.exr");
    render(&scene("diffuse_triangle"), &other_scene, &["--tile", "2/4"]);
    refused(
        &merge(&[b[0].clone(), b[1].clone(), other_scene.clone(), b[3].clone()], &out),
        &out,
        &["scene_file", &name(&other_scene)],
    );
    // Not an EXR at all, and an EXR without strahl's record.
    let junk = dir.join("junk.exr");
    std::fs::write(&junk, b"junk").unwrap();
    refused(&merge(std::slice::from_ref(&junk), &out), &out, &[&name(&junk)]);
    let foreign = dir.join("foreign.exr");
    strahl_image::write_exr(&foreign, 1, 1, &[[0.0; 4]], strahl_image::ExrPrecision::Float).unwrap();
    refused(&merge(std::slice::from_ref(&foreign), &out), &out, &["strahlSettings", &name(&foreign)]);
    // Nothing was left behind, temporary files included.
    assert!(std::fs::read_dir(&dir).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().contains("strahl-tmp")));
}

#[test]
fn tile_usage_errors_are_one_line_with_exit_2() {
    let dir = scratch("tile_usage");
    let out = dir.join("out.exr").display().to_string();
    let png = dir.join("out.png").display().to_string();
    let spheres = scene("spheres_flat_smooth");
    for (tile, needle, output) in [
        ("8/8", "K must be less than N", &out),
        ("9/8", "K must be less than N", &out),
        ("0/0", "N must be at least 1", &out),
        ("3", "K/N", &out),
        ("a/8", "\"a\"", &out),
        ("1/2", "needs an .exr output", &png),
        ("5/40", "no rows", &out),
    ] {
        let o = strahl(&["render", &spheres, "--width", "8", "--height", "6", "--tile", tile, "-o", output]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "--tile {tile}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "--tile {tile}: {err}");
        assert!(err.contains(needle), "--tile {tile}: {needle:?} not in {err}");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    let o = strahl(&["merge", "a.exr", "-o", &png]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// Slurm's scancel and time limit send SIGTERM: like Ctrl-C, the render
/// stops with exit 130 and leaves neither the band nor a temporary file.
#[cfg(unix)]
#[test]
fn sigterm_mid_render_leaves_nothing() {
    let dir = scratch("sigterm");
    let out = dir.join("band.exr");
    let mut child = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(["render", &scene("specular_shininess"), "--width", "4000", "--height", "3000", "--spp", "64"])
        .args(["--tile", "1/2", "--quiet", "-o"])
        .arg(&out)
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "something was left behind");
}
