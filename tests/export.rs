//! `strahl export` checked with the real renderers: POV-Ray 3.7 (`povray`)
//! and Mitsuba 3 (Python `mitsuba`, variant scalar_rgb), installed by
//! scripts/install-povray.sh and scripts/install-mitsuba.sh. Where one is
//! missing the test fails under CI (env CI=true) and is skipped with a
//! printed reason elsewhere. Images and scenes are left under
//! target/tmp/export/<test>/.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{Value, json};
use strahl_compare::{LinearImage, Tolerance, compute_metrics, read_image, refcase_verdict};

const WIDTH: &str = "160";
const HEIGHT: &str = "120";

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("export").join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn strahl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strahl")).args(args).output().expect("strahl runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// False (after saying why) where `what` is missing outside CI; a panic in CI.
fn available(what: &str, check: &mut Command) -> bool {
    let ok = check.output().map(|o| o.status.success()).unwrap_or(false);
    if !ok {
        let why = format!("{what} is not installed (scripts/install-*.sh installs it)");
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("CI=true and {why}");
        }
        eprintln!("SKIPPED: {why}");
    }
    ok
}

fn has_povray() -> bool {
    available("POV-Ray (povray)", Command::new("povray").arg("--version"))
}

fn has_mitsuba() -> bool {
    available(
        "Mitsuba 3 (python3 -m pip install mitsuba)",
        Command::new("python3").args(["-c", "import mitsuba; mitsuba.set_variant('scalar_rgb')"]),
    )
}

/// `strahl export SCENE --to TARGET -o DIR/NAME.EXT` at 160 × 120 plus `extra`; asserts success.
fn export(scene: &Path, target: &str, main: &Path, extra: &[&str]) -> Output {
    let (s, m) = (scene.display().to_string(), main.display().to_string());
    let mut args = vec!["export", &s, "--to", target, "-o", &m, "--width", WIDTH, "--height", HEIGHT];
    args.extend(extra);
    let o = strahl(&args);
    assert!(o.status.success(), "strahl {args:?} failed: {}", stderr(&o));
    o
}

/// `povray NAME.ini` in the directory of `pov`; the EXR it wrote.
fn render_povray(pov: &Path) -> PathBuf {
    let dir = pov.parent().unwrap();
    let name = pov.file_stem().unwrap().to_str().unwrap();
    let o = Command::new("povray").arg(format!("{name}.ini")).current_dir(dir).output().expect("povray runs");
    assert!(o.status.success(), "povray {name}.ini failed: {}", stderr(&o));
    dir.join(format!("{name}.exr"))
}

/// tests/mitsuba_render.py: the scene's own sampler, film and integrator.
fn render_mitsuba(xml: &Path) -> PathBuf {
    let exr = xml.with_extension("exr");
    let o = Command::new("python3")
        .arg(repo().join("tests/mitsuba_render.py"))
        .arg(xml)
        .arg(&exr)
        .output()
        .expect("python3 runs");
    assert!(o.status.success(), "Mitsuba failed on {}: {}", xml.display(), stderr(&o));
    exr
}

fn render_strahl(scene: &Path, out: &Path) -> LinearImage {
    let (s, o) = (scene.display().to_string(), out.display().to_string());
    let r = strahl(&["render", &s, "-o", &o, "--width", WIDTH, "--height", HEIGHT, "--spp", "1", "--quiet"]);
    assert!(r.status.success(), "strahl render {s}: {}", stderr(&r));
    read_image(out).expect("strahl's render reads back")
}

/// Every reference case, exported with --strict (the cases use nothing
/// POV-Ray cannot express), rendered by POV-Ray and judged by the case's
/// rule against ref_oracle.exr (alpha included) and ref_povray.exr.
#[test]
fn refcases_through_povray_pass_their_tolerance() {
    if !has_povray() {
        return;
    }
    let cases = strahl_compare::refcases_dir();
    let mut names: Vec<String> = std::fs::read_dir(&cases)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("case.json").is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.len() >= 4, "the reference cases are there: {names:?}");
    let mut failures = vec![];
    for name in &names {
        let dir = scratch(&format!("refcase_{name}"));
        let case: Value = serde_json::from_str(&std::fs::read_to_string(cases.join(name).join("case.json")).unwrap())
            .expect("case.json is JSON");
        assert_eq!((case["render"]["width"].as_u64(), case["render"]["height"].as_u64()), (Some(160), Some(120)));
        let o = export(&cases.join(name).join("scene.gltf"), "povray", &dir.join("case.pov"), &["--strict"]);
        assert!(!stderr(&o).contains("warning"), "{name}: {}", stderr(&o));
        let image = read_image(&render_povray(&dir.join("case.pov"))).expect("POV-Ray's EXR reads");
        let oracle = read_image(&cases.join(name).join("ref_oracle.exr")).unwrap();
        for which in ["oracle", "povray"] {
            let reference = read_image(&cases.join(name).join(format!("ref_{which}.exr"))).unwrap();
            let tol: Tolerance = serde_json::from_value(case["tolerance"][which].clone()).unwrap();
            let v = refcase_verdict(&image, &reference, &tol, Some(&oracle)).unwrap();
            let m = compute_metrics(&image, &reference, None, 0.01, None);
            eprintln!(
                "{name} (POV-Ray) vs ref_{which}: bad {} (interior {}), rmse of good {:.2e}, max |err| {:.2e}, alpha mismatches {:?}",
                v.bad, v.bad_interior, v.rmse, m.max_abs, v.alpha_mismatch
            );
            if !v.passed {
                failures.push(format!("{name} vs ref_{which}: {}", v.failures.join("; ")));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// scenes/showcase.gltf made diffuse (specular and ambient 0 by extras) and
/// lit by one light of the given kind, beside a copy of its buffer.
fn diffuse_showcase(dir: &Path, light: &str) -> PathBuf {
    let mut g: Value = serde_json::from_str(&std::fs::read_to_string(repo().join("scenes/showcase.gltf")).unwrap())
        .expect("showcase is JSON");
    std::fs::copy(repo().join("scenes/showcase.bin"), dir.join("showcase.bin")).unwrap();
    for m in g["materials"].as_array_mut().unwrap() {
        m["extras"]["specular"] = json!([0, 0, 0]);
        m["extras"]["ambient"] = json!([0, 0, 0]);
    }
    let lights = g["extensions"]["KHR_lights_punctual"]["lights"].as_array_mut().unwrap();
    let keep = match light {
        // The showcase's own point and spot lights (inverse square).
        "point" => lights.iter().position(|l| l["name"] == "cool").unwrap(),
        "spot" => lights.iter().position(|l| l["name"] == "spot").unwrap(),
        // A sun where the spot light's node is (it points down at the scene).
        "sun" => {
            let spot = lights.iter().position(|l| l["name"] == "spot").unwrap();
            lights[spot] = json!({"name": "sun", "type": "directional", "color": [1.0, 0.95, 0.9], "intensity": 2000});
            spot
        }
        _ => unreachable!(),
    };
    for node in g["nodes"].as_array_mut().unwrap() {
        let uses = node["extensions"]["KHR_lights_punctual"]["light"].as_u64();
        if uses.is_some_and(|l| l as usize != keep) {
            node.as_object_mut().unwrap().remove("extensions");
        }
    }
    let path = dir.join(format!("diffuse_{light}.gltf"));
    std::fs::write(&path, serde_json::to_string(&g).unwrap()).unwrap();
    path
}

/// Diffuse scenes with one light each (point, spot, sun; the showcase's
/// bilinear checker texture is in view): Mitsuba at spp 1 against
/// `strahl render` at spp 1, pixel by pixel.
#[test]
fn diffuse_scenes_through_mitsuba_match_strahl() {
    if !has_mitsuba() {
        return;
    }
    // The refcase rule at POV-Ray's looseness: Mitsuba computes in float32
    // with its own shadow-ray offsets, so silhouettes and shadow edges may flip.
    let tol =
        Tolerance { abs: 0.002, rel: 0.002, rmse: 0.001, max_bad: 0.005, max_bad_interior: 0.0005, edge_jump: 0.02 };
    let mut failures = vec![];
    for light in ["point", "spot", "sun"] {
        let dir = scratch(&format!("mitsuba_{light}"));
        let scene = diffuse_showcase(&dir, light);
        let o = export(&scene, "mitsuba", &dir.join("scene.xml"), &["--strict"]);
        assert!(!stderr(&o).contains("warning"), "{light}: {}", stderr(&o));
        let image = read_image(&render_mitsuba(&dir.join("scene.xml"))).expect("Mitsuba's EXR reads");
        let reference = render_strahl(&scene, &dir.join("strahl.exr"));
        let lit = reference.rgb.iter().filter(|p| p.iter().any(|&c| c > 0.01)).count();
        assert!(lit > 19_200 / 10, "{light}: the scene is lit ({lit} pixels)");
        let v = refcase_verdict(&image, &reference, &tol, Some(&reference)).unwrap();
        let m = compute_metrics(&image, &reference, None, 0.01, None);
        eprintln!(
            "{light} (Mitsuba vs strahl): bad {} (interior {}), rmse of good {:.2e}, rmse {:.2e}, max |err| {:.2e}, alpha mismatches {:?}",
            v.bad, v.bad_interior, v.rmse, m.rmse, m.max_abs, v.alpha_mismatch
        );
        if !v.passed {
            failures.push(format!("{light}: {}", v.failures.join("; ")));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The showcase (specular, a textured specular material, mixed linAtt and
/// quadAtt on its warm light) with one coloured specular and one `range`
/// added: each is one warning; --strict refuses with exit 1 and writes nothing.
#[test]
fn what_a_target_cannot_express_is_a_warning_and_strict_refuses() {
    let dir = scratch("warnings");
    let mut g: Value =
        serde_json::from_str(&std::fs::read_to_string(repo().join("scenes/showcase.gltf")).unwrap()).unwrap();
    std::fs::copy(repo().join("scenes/showcase.bin"), dir.join("showcase.bin")).unwrap();
    g["materials"][1]["extras"] = json!({"specular": [0.5, 0.2, 0.1]});
    g["extensions"]["KHR_lights_punctual"]["lights"][1]["range"] = json!(20.0);
    g["materials"][0]["alphaMode"] = json!("BLEND");
    let blended = g["materials"][0]["name"].as_str().unwrap().to_owned();
    let scene = dir.join("scene.gltf");
    std::fs::write(&scene, serde_json::to_string(&g).unwrap()).unwrap();

    let out_dir = dir.join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    let err = stderr(&export(&scene, "povray", &out_dir.join("s.pov"), &[]));
    for what in [
        "\"flat_red\": coloured specular <0.5, 0.2, 0.1>",
        "\"checker\": textured specular material",
        "\"cool\": range 20",
        "\"warm\": attenuation with both linAtt 0.15 and quadAtt 1",
        &format!("\"{blended}\": alpha BLEND"),
    ] {
        assert_eq!(err.matches(what).count(), 1, "one warning for {what:?} in:\n{err}");
    }
    let err = stderr(&export(&scene, "mitsuba", &out_dir.join("s.xml"), &[]));
    let blend = format!("\"{blended}\": alpha BLEND");
    for what in ["Phong specular", "\"cool\": range", "\"warm\": attenuation", "ambient light", &blend] {
        assert!(err.contains(what), "Mitsuba warns about {what:?}:\n{err}");
    }

    for (target, ext) in [("povray", "pov"), ("mitsuba", "xml")] {
        let strict_dir = dir.join(format!("strict_{target}"));
        std::fs::create_dir_all(&strict_dir).unwrap();
        let (s, m) = (scene.display().to_string(), strict_dir.join(format!("s.{ext}")).display().to_string());
        let o = strahl(&["export", &s, "--to", target, "-o", &m, "--strict", "--width", WIDTH]);
        assert_eq!(o.status.code(), Some(1), "--strict refuses: {}", stderr(&o));
        assert!(stderr(&o).contains("--strict") && stderr(&o).contains("range"), "{}", stderr(&o));
        let left: Vec<_> = std::fs::read_dir(&strict_dir).unwrap().collect();
        assert!(left.is_empty(), "--strict wrote nothing, found {left:?}");
    }
}

/// A bad output name or a target/extension mismatch is a usage error.
#[test]
fn export_flags_are_checked() {
    let dir = scratch("flags");
    let scene = strahl_compare::refcases_dir().join("diffuse_triangle/scene.gltf").display().to_string();
    for (target, out) in [("povray", "s.xml"), ("mitsuba", "s.pov"), ("povray", "no/such/dir/s.pov")] {
        let o = strahl(&["export", &scene, "--to", target, "-o", &dir.join(out).display().to_string()]);
        assert_eq!(o.status.code(), Some(2), "{target} {out}: {}", stderr(&o));
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

/// A scene exported by Blender (`tests/assets/04_lights`, copied from
/// shared/assets/blender-exported) renders in both targets without error,
/// and POV-Ray's image is close to strahl's (its lights are spots, whose
/// falloff POV-Ray only approximates).
#[test]
fn a_blender_export_renders_in_both_targets() {
    let asset = repo().join("tests/assets/04_lights/04_lights.glb");
    let dir = scratch("blender");
    let reference = render_strahl(&asset, &dir.join("strahl.exr"));
    if has_povray() {
        export(&asset, "povray", &dir.join("lights.pov"), &[]);
        let image = read_image(&render_povray(&dir.join("lights.pov"))).unwrap();
        let m = compute_metrics(&image, &reference, None, 0.01, None);
        eprintln!("04_lights POV-Ray vs strahl: rmse {:.2e}, max |err| {:.2e}", m.rmse, m.max_abs);
        assert!(m.rmse < 0.01, "POV-Ray's image is strahl's up to the spot falloff: rmse {}", m.rmse);
    }
    if has_mitsuba() {
        export(&asset, "mitsuba", &dir.join("lights.xml"), &[]);
        let image = read_image(&render_mitsuba(&dir.join("lights.xml"))).unwrap();
        assert_eq!((image.width, image.height), (160, 120));
        assert!(image.rgb.iter().flatten().all(|c| c.is_finite()));
    }
}

/// tests/refcases/texture_nearest (texture coordinates −0.25 … 1.25) with
/// other samplers through both targets, against `strahl render`:
/// MIRRORED_REPEAT and CLAMP_TO_EDGE (POV-Ray: unrolled images; Mitsuba: its
/// own wrap modes, unrolled where s and t differ).
#[test]
fn texture_wrap_modes_match_strahl() {
    const REPEAT: u32 = 10497;
    const CLAMP: u32 = 33071;
    const MIRROR: u32 = 33648;
    const NEAREST: u32 = 9728;
    const LINEAR: u32 = 9729;
    let case: Value = serde_json::from_str(
        &std::fs::read_to_string(strahl_compare::refcases_dir().join("texture_nearest/scene.gltf")).unwrap(),
    )
    .unwrap();
    let tol =
        Tolerance { abs: 0.002, rel: 0.002, rmse: 0.001, max_bad: 0.005, max_bad_interior: 0.0005, edge_jump: 0.02 };
    let runs = [
        ("povray", MIRROR, MIRROR, NEAREST),
        ("povray", MIRROR, REPEAT, LINEAR),
        ("povray", CLAMP, CLAMP, LINEAR),
        ("povray", CLAMP, MIRROR, NEAREST),
        ("mitsuba", MIRROR, REPEAT, LINEAR),
        ("mitsuba", CLAMP, CLAMP, LINEAR),
        ("mitsuba", MIRROR, CLAMP, NEAREST),
    ];
    let mut failures = vec![];
    for (target, wrap_s, wrap_t, filter) in runs {
        if (target == "povray" && !has_povray()) || (target == "mitsuba" && !has_mitsuba()) {
            continue;
        }
        let dir = scratch(&format!("wrap_{target}_{wrap_s}_{wrap_t}_{filter}"));
        let mut g = case.clone();
        g["samplers"] = json!([{"magFilter": filter, "wrapS": wrap_s, "wrapT": wrap_t}]);
        if target == "mitsuba" {
            // Mitsuba has no ambient and only inverse-square point lights.
            g["materials"][0]["extras"]["ambient"] = json!([0, 0, 0]);
            for light in g["extensions"]["KHR_lights_punctual"]["lights"].as_array_mut().unwrap() {
                light.as_object_mut().unwrap().remove("extras");
                light["intensity"] = json!(683.0 * 20.0);
            }
        }
        let scene = dir.join("scene.gltf");
        std::fs::write(&scene, serde_json::to_string(&g).unwrap()).unwrap();
        let main = dir.join(if target == "povray" { "s.pov" } else { "s.xml" });
        let o = export(&scene, target, &main, &["--strict"]);
        assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
        let image = read_image(&if target == "povray" { render_povray(&main) } else { render_mitsuba(&main) }).unwrap();
        let reference = render_strahl(&scene, &dir.join("strahl.exr"));
        let v = refcase_verdict(&image, &reference, &tol, Some(&reference)).unwrap();
        let m = compute_metrics(&image, &reference, None, 0.01, None);
        eprintln!(
            "wrap s {wrap_s} t {wrap_t} filter {filter} ({target} vs strahl): bad {}, rmse {:.2e}, max |err| {:.2e}",
            v.bad, m.rmse, m.max_abs
        );
        if !v.passed {
            failures.push(format!("{target} wrap {wrap_s}/{wrap_t} filter {filter}: {}", v.failures.join("; ")));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `--frame` poses the scene before export: scenes/turntable.gltf (camera,
/// light, morph, skin and node animation; its gold's coloured specular made
/// grey so that POV-Ray expresses everything) at frame 12 through POV-Ray
/// is strahl's frame 12.
#[test]
fn an_animated_scene_exports_at_its_frame() {
    if !has_povray() {
        return;
    }
    let dir = scratch("frame");
    let mut g: Value =
        serde_json::from_str(&std::fs::read_to_string(repo().join("scenes/turntable.gltf")).unwrap()).unwrap();
    std::fs::copy(repo().join("scenes/turntable.bin"), dir.join("turntable.bin")).unwrap();
    for m in g["materials"].as_array_mut().unwrap() {
        m["extras"]["specular"] = json!([0.5, 0.5, 0.5]);
    }
    let scene = dir.join("turntable.gltf");
    std::fs::write(&scene, serde_json::to_string(&g).unwrap()).unwrap();
    let o = export(&scene, "povray", &dir.join("f12.pov"), &["--frame", "12", "--strict"]);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let image = read_image(&render_povray(&dir.join("f12.pov"))).unwrap();
    let (s, o) = (scene.display().to_string(), dir.join("strahl.exr").display().to_string());
    let r = strahl(&["render", &s, "-o", &o, "--width", WIDTH, "--height", HEIGHT, "--frame", "12", "--quiet"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let reference = read_image(&dir.join("strahl.exr")).unwrap();
    let rest = render_strahl(&scene, &dir.join("rest.exr"));
    let tol =
        Tolerance { abs: 0.002, rel: 0.002, rmse: 0.001, max_bad: 0.005, max_bad_interior: 0.0005, edge_jump: 0.02 };
    let v = refcase_verdict(&image, &reference, &tol, Some(&reference)).unwrap();
    let m = compute_metrics(&image, &reference, None, 0.01, None);
    let m_rest = compute_metrics(&image, &rest, None, 0.01, None);
    eprintln!(
        "turntable frame 12, POV-Ray vs strahl: bad {} (interior {}), rmse {:.2e}, max |err| {:.2e} (vs the rest pose: rmse {:.2e})",
        v.bad, v.bad_interior, m.rmse, m.max_abs, m_rest.rmse
    );
    assert!(m_rest.rmse > 0.01, "frame 12 is not the rest pose");
    assert!(v.passed, "{}", v.failures.join("; "));
}
