//! Issue 23 through the command line: hostile v2 data is a warned fallback
//! (exit 0, a `warning` line naming the element and what was done) or one
//! clear error line naming the file and the value (exit 1, no output and
//! no temporary file); a negative numeric flag is refused by name (exit 2).
#[path = "../fuzz/harness.rs"]
mod harness;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use harness::Doc;
use serde_json::{Value, json};

fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hardening").join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn strahl(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strahl")).current_dir(dir).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The files in `dir` other than the scene.
fn written(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "scene.gltf")
        .collect();
    v.sort();
    v
}

/// A quad on node 0 (translation (0.1, 0, 0)) with one morph target, and
/// `edit` applied to the document.
fn scene(edit: impl FnOnce(&mut Doc, usize)) -> Vec<u8> {
    let mut d = Doc::new();
    let mut prim = d.quad();
    let t = d.floats(&[0.0, 0.0, 0.5].repeat(4), "VEC3", 4);
    prim["targets"] = json!([{ "POSITION": t }]);
    let mesh = d.mesh(prim);
    let node = d.node(json!({ "mesh": mesh, "translation": [0.1, 0, 0] }));
    d.root(node);
    edit(&mut d, node);
    d.gltf()
}

fn animate(d: &mut Doc, node: usize, path: &str, values: &[f32], ty: &str) {
    let input = d.floats(&[0.0, 1.0], "SCALAR", 2);
    let output = d.floats(values, ty, 2);
    d.json["animations"] = json!([{ "name": "anim", "samplers": [{ "input": input, "output": output }],
        "channels": [{ "sampler": 0, "target": { "node": node, "path": path } }] }]);
}

/// Writes `gltf` into a fresh directory for `test` and renders it small
/// to `out.exr` with `args`: the directory, the process output, its stderr.
fn render_small(test: &str, gltf: &[u8], args: &[&str]) -> (PathBuf, Output, String) {
    let dir = scratch(test);
    std::fs::write(dir.join("scene.gltf"), gltf).unwrap();
    let mut all = vec!["render", "scene.gltf", "--width", "16", "--height", "12", "-o", "out.exr"];
    all.extend_from_slice(args);
    let o = strahl(&dir, &all);
    let e = stderr(&o);
    (dir, o, e)
}

/// Renders `gltf` with `args`; checks exit 0, a warning line holding every
/// needle, and a written image (nothing else).
fn expect_warning(test: &str, gltf: &[u8], args: &[&str], needles: &[&str]) {
    let (dir, o, e) = render_small(test, gltf, args);
    assert_eq!(o.status.code(), Some(0), "{test}: {e}");
    assert!(
        e.lines().any(|l| l.contains("warning") && needles.iter().all(|n| l.contains(n))),
        "{test}: no warning with {needles:?}:\n{e}"
    );
    assert_eq!(written(&dir), ["out.exr"], "{test}");
}

/// Renders `gltf` with `args`; checks exit 1, one stderr line naming the
/// file and holding every needle, and that nothing was written.
fn expect_error(test: &str, gltf: &[u8], args: &[&str], needles: &[&str]) {
    let (dir, o, e) = render_small(test, gltf, args);
    assert_eq!(o.status.code(), Some(1), "{test}: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{test}: {e}");
    assert!(e.contains("scene.gltf"), "{test}: the error does not name the file: {e}");
    for n in needles {
        assert!(e.contains(n), "{test}: the error does not say {n:?}: {e}");
    }
    assert!(written(&dir).is_empty(), "{test}: left {:?}", written(&dir));
}

#[test]
fn non_finite_keyframes_are_warned_and_not_applied() {
    for (path, values, ty) in [
        ("translation", vec![0.0, 0.0, 0.0, f32::NAN, 0.0, 0.0], "VEC3"),
        ("rotation", vec![0.0, 0.0, 0.0, 1.0, f32::INFINITY, 0.0, 0.0, 1.0], "VEC4"),
        ("scale", vec![1.0, 1.0, 1.0, 1.0, f32::NEG_INFINITY, 1.0], "VEC3"),
        ("weights", vec![0.0, f32::NAN], "SCALAR"),
    ] {
        let gltf = scene(|d, node| animate(d, node, path, &values, ty));
        expect_warning(
            &format!("nan_{path}"),
            &gltf,
            &["--time", "0.5"],
            &[
                "animation 0 'anim' sampler 0",
                &format!("node 0 {path}"),
                "keyframe 1",
                "not a finite number",
                "not applied",
            ],
        );
    }
}

#[test]
fn a_zero_length_rotation_keyframe_is_warned() {
    let gltf = scene(|d, node| animate(d, node, "rotation", &[0.0; 8], "VEC4"));
    expect_warning("zero_rotation", &gltf, &["--frame", "12"], &["node 0 rotation", "zero length", "identity"]);
}

#[test]
fn morph_weights_beyond_f32_or_huge_are_warned() {
    let weights = |w: Value| scene(move |d, node| d.json["nodes"][node]["weights"] = w);
    expect_warning("weight_1e39", &weights(json!([1e39])), &[], &["node 0", "morph weight 0 is inf", "taken as 0"]);
    expect_warning(
        "weight_1e30",
        &weights(json!([1e30])),
        &[],
        &["node 0", "morph weight 0 is 1e30", "clamped to 1000"],
    );
}

#[test]
fn a_negative_alpha_cutoff_is_warned() {
    let gltf = scene(|d, _| {
        d.json["materials"] = json!([{ "name": "leaf", "alphaMode": "MASK", "alphaCutoff": -0.25 }]);
        d.json["meshes"][0]["primitives"][0]["material"] = json!(0);
    });
    expect_warning("alpha_cutoff", &gltf, &[], &["material 0 'leaf'", "alphaCutoff -0.25 is negative", "taken as 0"]);
}

#[test]
fn indices_out_of_range_name_the_value_and_the_count() {
    let gltf = scene(|d, node| {
        animate(d, node, "translation", &[0.0; 6], "VEC3");
        d.json["animations"][0]["channels"][0]["sampler"] = json!(5);
    });
    expect_error("sampler_5", &gltf, &["--time", "0"], &["sampler 5 does not exist, the animation has 1"]);
    let gltf = scene(|d, node| {
        d.json["nodes"][node]["skin"] = json!(0);
        d.json["skins"] = json!([{ "joints": [0, 7] }]);
    });
    expect_error("joint_7", &gltf, &[], &["skins[0].joints[1]", "joint node 7 does not exist, the file has 3"]);
}

#[test]
fn huge_keyframe_and_morph_counts_are_refused_with_the_estimate() {
    // Keyframe accessors that claim 100 million keys over an 8-byte buffer.
    let keys = scene(|d, node| {
        animate(d, node, "translation", &[0.0; 6], "VEC3");
        for key in ["input", "output"] {
            let a = d.json["animations"][0]["samplers"][0][key].as_u64().unwrap() as usize;
            d.json["accessors"][a]["count"] = json!(100_000_000);
        }
    });
    expect_error("huge_keys", &keys, &["--time", "0", "--max-memory", "64M"], &["animation keys", "--max-memory"]);
    // Without a limit that small, the claim is not backed by the buffer.
    expect_error("huge_keys_no_limit", &keys, &["--time", "0"], &["100000000 elements", "reaches past the end"]);
    // A thousand morph targets on a mesh whose POSITION claims 10 million
    // vertices.
    let morphs = scene(|d, _| {
        let t = d.json["meshes"][0]["primitives"][0]["targets"][0].clone();
        d.json["meshes"][0]["primitives"][0]["targets"] = Value::from(vec![t; 1000]);
        let p = d.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"].as_u64().unwrap() as usize;
        d.json["accessors"][p]["count"] = json!(10_000_000);
    });
    expect_error("huge_morphs", &morphs, &["--max-memory", "1G"], &["morph targets", "--max-memory"]);
}

#[test]
fn an_alpha_texture_over_the_memory_limit_is_refused() {
    // A 4096 × 4096 RGBA PNG claimed by its header: 64 MiB of texels.
    let gltf = scene(|d, _| {
        let png = harness::png_header(4096, 4096, 6);
        let view = d.view(&png);
        d.json["images"] = json!([{ "bufferView": view, "mimeType": "image/png" }]);
        d.json["textures"] = json!([{ "source": 0 }]);
        d.json["materials"] =
            json!([{ "alphaMode": "BLEND", "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }]);
        d.json["meshes"][0]["primitives"][0]["material"] = json!(0);
    });
    expect_error("alpha_texture", &gltf, &["--max-memory", "32M"], &["image 0", "4096×4096", "--max-memory"]);
}

/// Every numeric flag of every subcommand, given a negative value.
#[test]
fn negative_numeric_flags_are_refused_by_name() {
    let dir = scratch("negative_flags");
    std::fs::write(dir.join("scene.gltf"), scene(|_, _| {})).unwrap();
    let render = ["render", "scene.gltf", "-o", "out.exr"];
    let info = ["info", "scene.gltf"];
    let export = ["export", "scene.gltf", "--to", "povray", "-o", "out.pov"];
    let farm = ["farm", "slurm", "scene.gltf", "-o", "out_#.exr", "--frames", "1-2"];
    let compare = ["compare", "a.exr", "b.exr"];
    let positive = "must be positive";
    let non_negative = "must not be negative";
    let table: Vec<(&[&str], &str, &str, &str)> = vec![
        (&render, "--fps", "-24", positive),
        (&render, "--tile", "-1/4", non_negative),
        (&render, "--width", "-640", positive),
        (&render, "--height", "-1", positive),
        (&render, "--spp", "-4", positive),
        (&render, "--threads", "-2", positive),
        (&render, "--max-memory", "-1G", positive),
        (&render, "--scene", "-1", non_negative),
        (&render, "--frame", "-3", non_negative),
        (&render, "--frames", "-3-5", non_negative),
        (&info, "--frame", "-1", non_negative),
        (&info, "--fps", "-30", positive),
        (&info, "--scene", "-2", non_negative),
        (&export, "--width", "-5", positive),
        (&export, "--spp", "-1", positive),
        (&export, "--fps", "-2.5", positive),
        (&farm, "--tiles", "-4", positive),
        (&farm, "--max-parallel", "-8", positive),
        (&farm, "--width", "-5", positive),
        (&compare, "--ignore-edges", "-1", non_negative),
        (&compare, "--threshold", "-0.5", positive),
        (&render, "--camera", "-1", "must be a name or an index >= 0"),
        (&render, "--animation", "-2", "must be a name or an index >= 0"),
    ];
    for (command, flag, value, rule) in table {
        let mut args = command.to_vec();
        args.extend([flag, value]);
        let o = strahl(&dir, &args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert_eq!(e.trim_end(), format!("strahl: `{flag}` {rule} (got {value})"), "{args:?}");
        assert_eq!(written(&dir), Vec::<String>::new(), "{args:?}");
    }
    // Flags that take negative values still do.
    let o = strahl(&dir, &["render", "scene.gltf", "--width", "8", "--time", "-1", "-o", "out.exr"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
