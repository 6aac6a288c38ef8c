//! Contract, Passes, through the command line: `render --aov LIST` writes
//! `LAYER.CHANNEL` channels beside R, G, B, A in every EXR (float or half,
//! whole or a tile band), PNGs keep the beauty, `merge` keeps the passes,
//! `compare --reference-layer` reads one, and bad lists are usage errors
//! that name `--aov`.
use std::path::{Path, PathBuf};

mod cli_common;
use cli_common::{scene, stderr, strahl};
use strahl_image::read_exr_band;

fn scratch(test: &str) -> PathBuf {
    cli_common::scratch("aov", test)
}

fn showcase() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/showcase.gltf").display().to_string()
}

/// `strahl render SCENE --width 48 --height 27 --spp 2 -q -o OUT EXTRA…`.
fn render(scene: &str, outs: &[&Path], extra: &[&str]) -> std::process::Output {
    let mut args: Vec<String> =
        ["render", scene, "--width", "48", "--height", "27", "--spp", "2", "--quiet"].map(String::from).to_vec();
    for out in outs {
        args.extend(["-o".to_string(), out.display().to_string()]);
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    strahl(&args)
}

#[test]
fn passes_are_channels_of_the_beauty_part() {
    let dir = scratch("channels");
    let (plain, with) = (dir.join("plain.exr"), dir.join("passes.exr"));
    let o = render(&showcase(), &[&plain], &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = render(&showcase(), &[&with], &["--aov", "all"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) = (read_exr_band(&plain).unwrap(), read_exr_band(&with).unwrap());
    // The beauty is the same bits with and without passes.
    let bits = |p: &[[f32; 4]]| p.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.pixels), bits(&b.pixels));
    assert!(a.layers.is_empty());
    let names: Vec<&str> = b.layers.iter().map(|l| l.name.as_str()).collect();
    for want in
        ["ambient", "diffuse", "specular", "emission", "shadowed", "light0", "normal", "depth", "position", "uv"]
    {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    let channels = |name: &str| b.layers.iter().find(|l| l.name == name).unwrap().channels.clone();
    assert_eq!(channels("diffuse"), ["B", "G", "R"]);
    assert_eq!(channels("normal"), ["X", "Y", "Z"]);
    assert_eq!(channels("depth"), ["Z"]);
    assert_eq!(channels("uv"), ["U", "V"]);
    // The settings record names the passes.
    assert!(b.text_attribute("strahlSettings").unwrap().contains("\"aovs\":[\"ambient\""));
}

#[test]
fn half_covers_the_passes_and_png_gets_the_beauty() {
    let dir = scratch("half_png");
    let (exr, png, plain_png) = (dir.join("half.exr"), dir.join("beauty.png"), dir.join("plain.png"));
    let o = render(&scene("spheres_flat_smooth"), &[&exr, &png], &["--aov", "diffuse,depth", "--half"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let image = read_exr_band(&exr).unwrap();
    assert_eq!(image.precision, strahl_image::ExrPrecision::Half);
    assert_eq!(image.layers.len(), 2);
    let o = render(&scene("spheres_flat_smooth"), &[&plain_png], &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&png).unwrap(), std::fs::read(&plain_png).unwrap());
}

#[test]
fn bad_lists_are_usage_errors_naming_aov() {
    let dir = scratch("bad");
    let out = dir.join("x.exr");
    for (flags, says) in [
        (vec!["--aov", "diffuse,glossy"], "\"glossy\""),
        (vec!["--aov", "diffuse,diffuse"], "twice"),
        (vec!["--aov", ""], "unknown pass"),
    ] {
        let o = render(&scene("diffuse_triangle"), &[&out], &flags);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {e}");
        assert!(e.contains("--aov") && e.contains(says), "{flags:?}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "one line: {e}");
    }
    let e = stderr(&render(&scene("diffuse_triangle"), &[&out], &["--aov", "glossy"]));
    assert!(e.contains("ambient, diffuse, specular, emission, shadowed, lights, normal, depth, position, uv"), "{e}");
    let png = dir.join("only.png");
    let o = render(&scene("diffuse_triangle"), &[&png], &["--aov", "depth"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("--aov") && e.contains("only.png"), "{e}");
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none(), "nothing written");
}

#[test]
fn merged_bands_keep_the_passes_bit_for_bit() {
    let dir = scratch("merge");
    let whole = dir.join("whole.exr");
    let o = render(&showcase(), &[&whole], &["--aov", "all"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut args = vec!["merge".to_string()];
    for k in 0..3 {
        let band = dir.join(format!("band{k}.exr"));
        let o = render(&showcase(), &[&band], &["--aov", "all", "--tile", &format!("{k}/3")]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(!read_exr_band(&band).unwrap().layers.is_empty());
        args.push(band.display().to_string());
    }
    let merged = dir.join("merged.exr");
    args.extend(["-o".to_string(), merged.display().to_string()]);
    let o = strahl(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&merged).unwrap(), std::fs::read(&whole).unwrap(), "merge is the single render's file");

    // A band with other passes is refused by its settings record.
    let other = dir.join("other.exr");
    let o = render(&showcase(), &[&other], &["--aov", "depth", "--tile", "2/3"]);
    assert!(o.status.success());
    let o = strahl(&["merge", &args[1], &args[2], &other.display().to_string(), "-o", &merged.display().to_string()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("aovs"), "{}", stderr(&o));
}

#[test]
fn compare_reads_a_pass_as_the_reference() {
    let dir = scratch("compare_layer");
    let both = dir.join("both.exr");
    let o = render(&scene("spheres_flat_smooth"), &[&both], &["--aov", "diffuse"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = strahl(&[
        "compare",
        &both.display().to_string(),
        &both.display().to_string(),
        "--test-layer",
        "diffuse",
        "--reference-layer",
        "diffuse",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["all"]["max_abs"], 0.0, "{report}");
    // The beauty against its own diffuse pass differs (ambient, specular).
    let o = strahl(&[
        "compare",
        &both.display().to_string(),
        &both.display().to_string(),
        "--reference-layer",
        "diffuse",
        "--json",
    ]);
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(report["all"]["max_abs"].as_f64().unwrap() > 0.0, "{report}");
}
