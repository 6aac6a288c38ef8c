//! `strahl compare --report`: the HTML page opened in a real browser.
//!
//! Each test writes its own EXR images, runs the built `strahl`, and opens
//! the report in headless Chromium through tests/report/drive.mjs
//! (playwright-core; both installed by scripts/install-chromium.sh). The
//! driver only records; the judgements are here: the page's numbers are
//! `--json`'s, `valueAt` gives the EXR's pixels to half precision, nothing is
//! requested and nothing is logged as an error, zoom, pan, flip, exposure and
//! the readout do what they say, a 1920×1080 report stays under 40 MB. A
//! missing browser fails the tests, in CI and out of it: they never pass
//! without having looked. The browser is stopped by process group, whatever
//! way a test ends.
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

mod cli_common;
use cli_common::{stderr, strahl};

fn scratch(test: &str) -> PathBuf {
    cli_common::scratch("report", test)
}

// ---- images ----------------------------------------------------------------

/// A small deterministic generator: the same "noise" on every run.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
}

/// A float RGB EXR whose pixel (x, y) is `f(x, y)`.
fn write_exr(path: &Path, w: usize, h: usize, f: impl Fn(usize, usize) -> [f32; 3] + Sync) {
    exr::prelude::write_rgb_file(path, w, h, |x, y| {
        let [r, g, b] = f(x, y);
        (r, g, b)
    })
    .unwrap();
}

/// The pixels of an EXR as the `exr` crate reads them: (width, rgb).
fn read_exr(path: &Path) -> (usize, Vec<[f32; 3]>) {
    let image = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |size, _| (size.width(), vec![[0.0f32; 3]; size.width() * size.height()]),
        |(w, px): &mut (usize, Vec<[f32; 3]>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * *w + pos.x()] = [r, g, b];
        },
    )
    .unwrap();
    image.layer_data.channel_data.pixels
}

/// A shaded scene-like reference (a lit sphere on a floor, a bright
/// highlight, dark corners) and a noisy test image of it (1 spp-like noise),
/// both linear HDR.
fn scene_pair(w: usize, h: usize) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let mut reference = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let (u, v) = ((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let (dx, dy) = ((u - 0.5) * w as f32 / h as f32, v - 0.45);
            let r2 = dx * dx + dy * dy;
            let c = if r2 < 0.09 {
                let nz = (1.0 - r2 / 0.09).sqrt();
                let diffuse = (0.3 * -dx / 0.3 + 0.5 * -dy / 0.3 + 0.8 * nz).max(0.0);
                let spec = diffuse.powi(40) * 6.0;
                [0.8 * diffuse + spec, 0.3 * diffuse + spec, 0.1 * diffuse + spec]
            } else if v > 0.7 {
                let checker = ((u * 12.0) as i32 + (v * 12.0) as i32) % 2;
                let k = if checker == 0 { 0.6 } else { 0.15 };
                [k * v, k * v, k * v * 1.1]
            } else {
                [0.02 + 0.05 * u, 0.03, 0.08 * (1.0 - v)]
            };
            reference.push(c);
        }
    }
    let mut rng = Lcg(7);
    let test = reference.iter().map(|p| p.map(|c| c * (0.5 + rng.next()))).collect();
    (test, reference)
}

// ---- the browser -----------------------------------------------------------

/// The tools the browser tests need, or a panic that says how to get them.
struct Tools {
    chromium: PathBuf,
    node_dir: PathBuf,
}

fn tools() -> Tools {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let chromium =
        std::env::var_os("STRAHL_CHROMIUM").map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from);
    // CARGO_TARGET_TMPDIR is <target>/tmp; the install script puts npm packages in <target>/node.
    let node_dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("../node");
    let mut missing = Vec::new();
    if !chromium.is_file() {
        missing.push(format!("Chromium ({})", chromium.display()));
    }
    if Command::new("node").arg("--version").output().map_or(true, |o| !o.status.success()) {
        missing.push("node".to_string());
    }
    if !node_dir.join("node_modules/playwright-core/package.json").is_file() {
        missing.push(format!("playwright-core (in {})", node_dir.display()));
    }
    // Missing tools fail the test everywhere (CI=true or not): a browser test
    // that cannot start a browser has not passed.
    assert!(
        missing.is_empty(),
        "the report tests need {}: run {}/scripts/install-chromium.sh (CI={})",
        missing.join(", "),
        root.display(),
        std::env::var("CI").unwrap_or_default()
    );
    Tools { chromium, node_dir }
}

/// The browser's processes: those of process group `pgid` (Playwright
/// starts Chromium as the leader of a group of its own, and its helpers stay
/// in it), and those whose command line names `marker` (the crash handlers,
/// which leave the group, name their database in the XDG_CONFIG_HOME the
/// driver was given). No other process matches either.
fn browser_processes(pgid: Option<u32>, marker: &Path) -> Vec<u32> {
    let marker = marker.display().to_string();
    let mut pids = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else { continue };
        let Ok(stat) = std::fs::read_to_string(entry.path().join("stat")) else { continue };
        // Fields after the command name (which may hold spaces): state ppid pgrp …
        let rest = &stat[stat.rfind(')').map_or(0, |i| i + 2)..];
        let pgrp = rest.split(' ').nth(2).and_then(|g| g.parse::<u32>().ok());
        let cmdline = std::fs::read(entry.path().join("cmdline")).unwrap_or_default();
        let named = String::from_utf8_lossy(&cmdline).contains(&marker);
        if (pgid.is_some() && pgrp == pgid) || named {
            pids.push(pid);
        }
    }
    pids
}

/// One run of the driver. Dropping it stops the driver and then every
/// process of its browser (see [`browser_processes`]), so a failed assertion
/// or a timeout leaves nothing running; it touches no process it did not start.
struct DriverRun {
    node: Child,
    pid_file: PathBuf,
    /// The driver's XDG_CONFIG_HOME.
    marker: PathBuf,
}

impl DriverRun {
    fn browser_pid(&self) -> Option<u32> {
        std::fs::read_to_string(&self.pid_file).ok()?.trim().parse().ok()
    }

    fn processes(&self) -> Vec<u32> {
        browser_processes(self.browser_pid(), &self.marker)
    }
}

impl Drop for DriverRun {
    fn drop(&mut self) {
        if self.node.try_wait().ok().flatten().is_none() {
            // SIGTERM lets Playwright close its browser; SIGKILL if it does not go.
            let _ = Command::new("kill").args(["-TERM", &self.node.id().to_string()]).status();
            let deadline = Instant::now() + Duration::from_secs(5);
            while self.node.try_wait().ok().flatten().is_none() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = self.node.kill();
            let _ = self.node.wait();
        }
        let pids: Vec<String> = self.processes().iter().map(u32::to_string).collect();
        if !pids.is_empty() {
            let _ = Command::new("kill").arg("-KILL").args(&pids).status();
        }
    }
}

/// Opens `report` in headless Chromium, reads `pixels` through `valueAt`,
/// exercises the controls; the driver's record, as JSON.
/// `loads`: how many times to load the page (each load's time to ready is
/// in `readyMs`).
fn drive(report: &Path, pixels: &[[usize; 2]], dir: &Path, viewport: [u32; 2], loads: usize) -> Value {
    let tools = tools();
    let config = json!({
        "report": report.canonicalize().unwrap(),
        "out": dir.join("driver.json"),
        "screenshot": dir.join("page.png"),
        "zoomShot": dir.join("zoomed.png"),
        "pixels": pixels,
        "loads": loads,
        "nodeDir": tools.node_dir.canonicalize().unwrap(),
        "chromium": tools.chromium,
        "pidFile": dir.join("browser.pid"),
        "viewport": {"width": viewport[0], "height": viewport[1]},
    });
    let config_path = dir.join("driver-config.json");
    std::fs::write(&config_path, config.to_string()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/report/drive.mjs");
    let log = |name: &str| std::fs::File::create(dir.join(name)).unwrap();
    // Chromium keeps its crash database in XDG_CONFIG_HOME: one of the test's own.
    let home = dir.join("browser-config");
    std::fs::create_dir_all(&home).unwrap();
    let node = Command::new("node")
        .arg(&script)
        .arg(&config_path)
        .env("XDG_CONFIG_HOME", &home)
        .env("XDG_CACHE_HOME", &home)
        .stdin(Stdio::null())
        .stdout(log("driver.stdout"))
        .stderr(log("driver.stderr"))
        .spawn()
        .expect("node starts");
    let mut run = DriverRun { node, pid_file: dir.join("browser.pid"), marker: home.canonicalize().unwrap() };
    let deadline = Instant::now() + Duration::from_secs(240);
    let status = loop {
        if let Some(status) = run.node.try_wait().unwrap() {
            break status;
        }
        assert!(Instant::now() < deadline, "the driver did not finish in 240 s");
        std::thread::sleep(Duration::from_millis(100));
    };
    let driver_log = std::fs::read_to_string(dir.join("driver.stderr")).unwrap_or_default();
    let record: Value = std::fs::read_to_string(dir.join("driver.json"))
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok())
        .unwrap_or_else(|| panic!("the driver wrote no record ({status}): {driver_log}"));
    assert!(record["error"].is_null(), "the driver failed: {}\n{driver_log}", record["error"]);
    assert!(status.success(), "driver: {status}: {driver_log}");

    // The browser it started is gone, helpers and all.
    let pgid = run.browser_pid().expect("the driver recorded the browser's pid");
    assert_eq!(record["browserPid"].as_u64(), Some(u64::from(pgid)));
    let deadline = Instant::now() + Duration::from_secs(10);
    while !run.processes().is_empty() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(run.processes().is_empty(), "browser processes left: {:?}", run.processes());
    record
}

// ---- checks ----------------------------------------------------------------

/// The field of `json` at a dotted path ("scale_fit.all.rmse").
fn at<'a>(json: &'a Value, path: &str) -> &'a Value {
    path.split('.').fold(json, |v, key| &v[key])
}

/// `got` is `want` to half-float precision: 11 significant bits (an absolute
/// 2^-25 for half's subnormals).
fn assert_half_precise(got: &Value, want: [f32; 3], what: &str) {
    let got: Vec<f64> =
        got.as_array().unwrap_or_else(|| panic!("{what}: {got}")).iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(got.len(), 3, "{what}");
    for c in 0..3 {
        let want = f64::from(want[c]);
        let tolerance = want.abs() * 2f64.powi(-11) + 2f64.powi(-25);
        assert!((got[c] - want).abs() <= tolerance, "{what} channel {c}: page {} vs EXR {want}", got[c]);
    }
}

/// The screenshot is an image of something: many colours, dark and bright.
fn assert_not_blank(png: &Path, size: [u32; 2]) {
    let img = image::open(png).unwrap().to_rgb8();
    assert_eq!([img.width(), img.height()], size, "{}", png.display());
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 200, "{}: only {} colours", png.display(), colours.len());
    let luma = |c: &[u8; 3]| u32::from(c[0]) + u32::from(c[1]) + u32::from(c[2]);
    assert!(colours.iter().any(|c| luma(c) < 60) && colours.iter().any(|c| luma(c) > 600), "{}", png.display());
}

/// Share of horizontally adjacent pixels that differ: about 1/zoom when each
/// image pixel is a flat square (nearest neighbour), near 1 when smoothed.
fn changing_neighbours(png: &Path) -> f64 {
    let img = image::open(png).unwrap().to_rgb8();
    let (mut changes, mut pairs) = (0usize, 0usize);
    for y in 0..img.height() {
        for x in 1..img.width() {
            pairs += 1;
            changes += usize::from(img.get_pixel(x, y) != img.get_pixel(x - 1, y));
        }
    }
    changes as f64 / pairs as f64
}

fn canvases(record: &Value, step: &str) -> Vec<Value> {
    record[step]["canvases"].as_array().unwrap_or_else(|| panic!("{step}: {record}")).clone()
}

/// Every view has the same transform (zoom and pan are synchronised); it is returned.
fn common_transform(record: &Value, step: &str) -> String {
    let c = canvases(record, step);
    let t = c[0]["transform"].as_str().unwrap().to_string();
    for (i, v) in c.iter().enumerate() {
        assert_eq!(v["transform"].as_str(), Some(t.as_str()), "{step}: view {i} out of step");
    }
    t
}

// ---- tests -----------------------------------------------------------------

/// The page in Chromium: the numbers, the pixels, the controls, no request
/// and no console error.
#[test]
fn report_opens_in_chromium() {
    let dir = scratch("chromium");
    let (w, h) = (96, 64);
    let (test_px, ref_px) = scene_pair(w, h);
    let (test, reference) = (dir.join("test.exr"), dir.join("reference.exr"));
    write_exr(&test, w, h, |x, y| test_px[y * w + x]);
    // A few values half floats find hard: tiny, huge, negative.
    write_exr(&reference, w, h, |x, y| match (x, y) {
        (0, 0) => [1.0e-6, 3.0e-7, 0.0],
        (1, 0) => [60000.0, 1234.5678, 0.333_333_34],
        (2, 0) => [-0.25, 1.0e-3, 2.5],
        _ => ref_px[y * w + x],
    });
    let report = dir.join("report.html");
    let (t, r, o) = (test.display().to_string(), reference.display().to_string(), report.display().to_string());

    let plain = strahl(&["compare", &t, &r, "--json"]);
    assert_eq!(plain.status.code(), Some(0), "{}", stderr(&plain));
    let expected: Value = serde_json::from_slice(&plain.stdout).unwrap();
    let text = strahl(&["compare", &t, &r, "--report", &o]);
    assert_eq!(text.status.code(), Some(0), "{}", stderr(&text));
    assert!(String::from_utf8_lossy(&text.stdout).contains(&format!("report     {o}")));
    let with_json = strahl(&["compare", &t, &r, "--json", "--report", &o]);
    assert_eq!(with_json.status.code(), Some(0), "{}", stderr(&with_json));
    let json_out: Value = serde_json::from_slice(&with_json.stdout).unwrap();
    assert_eq!(json_out, expected, "--report leaves the numbers alone");

    // Self-contained: no URL of another origin anywhere in the page.
    let html = std::fs::read_to_string(&report).unwrap();
    for needle in ["http://", "https://", "src=", "@import", "url("] {
        assert!(!html.contains(needle), "the page holds {needle:?}");
    }

    let pixels = [[0, 0], [1, 0], [2, 0], [47, 30], [95, 63], [10, 50], [60, 5]];
    let viewport = [1280, 800];
    let record = drive(&report, &pixels, &dir, viewport, 1);

    assert_eq!(record["consoleErrors"], json!([]), "console errors");
    let url = format!("file://{}", report.canonicalize().unwrap().display());
    let requests = record["requests"].as_array().unwrap();
    assert!(!requests.is_empty(), "the driver sees requests (the page's own)");
    assert!(requests.iter().all(|u| u.as_str() == Some(url.as_str())), "requests other than the page: {requests:?}");
    assert!(record["readyMs"][0].as_f64().is_some_and(|ms| ms > 0.0), "ready: {}", record["readyMs"]);

    // The numbers: the --json object, and the table shows it.
    assert_eq!(record["metrics"], expected, "window.strahlReport.metrics is --json");
    let table = record["table"].as_array().unwrap();
    assert_eq!(table.len(), 10 * 2, "ten rows, columns all pixels and after fit: {table:?}");
    for cell in table {
        let key = cell["key"].as_str().unwrap();
        let value: Value = serde_json::from_str(cell["value"].as_str().unwrap()).unwrap();
        assert_eq!(&value, at(&expected, key), "table cell {key}");
    }
    for key in ["all.rmse", "all.flip", "scale_fit.all.mse", "all.max_abs_at"] {
        assert!(table.iter().any(|c| c["key"] == key), "{key} in the table");
    }
    let k = expected["scale_fit"]["k"].as_f64().unwrap();
    let scale_fit = record["scaleFitText"].as_str().unwrap();
    assert!(scale_fit.contains(&format!("k = {k:.6}")), "{scale_fit}");
    let flip_mean = expected["all"]["flip"].as_f64().unwrap();
    assert!(flip_mean > 0.0);
    assert!(record["flipCaption"].as_str().unwrap().contains(&format!("{flip_mean:.5}")), "{}", record["flipCaption"]);

    // The pixels, against the EXR files compared.
    let (test_exr, ref_exr) = (read_exr(&test).1, read_exr(&reference).1);
    for (p, got) in pixels.iter().zip(record["values"].as_array().unwrap()) {
        let i = p[1] * w + p[0];
        assert_half_precise(&got["test"], test_exr[i], &format!("test at {p:?}"));
        assert_half_precise(&got["reference"], ref_exr[i], &format!("reference at {p:?}"));
    }
    assert_eq!(record["valueAtOutside"], "RangeError");

    assert_not_blank(&dir.join("page.png"), viewport);

    // Zoom: setZoom sets it, in every view, with square pixels.
    let zoom0 = record["initial"]["zoom"].as_f64().unwrap();
    assert_eq!(record["afterSetZoom"]["zoom"].as_f64(), Some(8.0));
    assert_ne!(zoom0, 8.0);
    let t0 = common_transform(&record, "initial");
    let t8 = common_transform(&record, "afterSetZoom");
    assert_ne!(t0, t8);
    assert!(t8.contains("scale(8)"), "{t8}");
    for c in canvases(&record, "afterSetZoom") {
        assert_eq!(c["rendering"], "pixelated");
    }
    let changes = changing_neighbours(&dir.join("zoomed.png"));
    assert!(changes < 0.2, "magnified 8×, {changes:.3} of neighbouring screen pixels differ: smoothed, not nearest");
    // The wheel zooms out, a drag pans, the views stay in step.
    let zoom_wheel = record["afterWheel"]["zoom"].as_f64().unwrap();
    assert!(zoom_wheel < 8.0, "wheel: {zoom_wheel}");
    let t_wheel = common_transform(&record, "afterWheel");
    let t_drag = common_transform(&record, "afterDrag");
    assert_eq!(record["afterDrag"]["zoom"].as_f64(), Some(zoom_wheel));
    assert_ne!(t_wheel, t_drag, "the drag moved the views");

    // The readout names a pixel and shows its values.
    let readout = &record["readout"];
    let pixel = readout["pixel"].as_str().unwrap();
    let coords: Vec<usize> = pixel
        .trim_start_matches("pixel (")
        .trim_end_matches(')')
        .split(", ")
        .map(|v| v.parse().unwrap_or_else(|_| panic!("{pixel}")))
        .collect();
    let i = coords[1] * w + coords[0];
    let rows = readout["rows"].as_array().unwrap();
    for (row, want) in [(0, test_exr[i]), (1, ref_exr[i])] {
        for c in 0..3 {
            let shown: f64 = rows[row][c].as_str().unwrap().parse().unwrap();
            let want = f64::from(want[c]);
            assert!((shown - want).abs() <= 1e-3 * want.abs() + 1e-6, "readout {row} {c}: {shown} vs {want}");
        }
    }
    let diff_shown: f64 = rows[2][0].as_str().unwrap().parse().unwrap();
    let diff_want = f64::from(test_exr[i][0] - ref_exr[i][0]);
    assert!((diff_shown - diff_want).abs() <= 2e-3 * diff_want.abs() + 1e-5, "{diff_shown} vs {diff_want}");

    // F shows the reference in the test view, and F again the test.
    let hash = |step: &str, view: usize| canvases(&record, step)[view]["hash"].clone();
    assert_ne!(hash("initial", 0), hash("initial", 1), "test and reference differ");
    assert!(record["afterFlip"]["caption"].as_str().unwrap().contains("reference"));
    assert_eq!(hash("afterFlip", 0), hash("initial", 1), "flipped: the test view shows the reference");
    assert_eq!(hash("afterFlipBack", 0), hash("initial", 0));
    // ] ] is one stop brighter; S shows linear values (darker than sRGB).
    let sum = |step: &str, view: usize| canvases(&record, step)[view]["sum"].as_f64().unwrap();
    assert!(record["afterExposure"]["state"].as_str().unwrap().starts_with("+1.0 EV"));
    assert!(record["afterLinear"]["state"].as_str().unwrap().contains("linear"));
    for view in [0, 1] {
        assert!(sum("afterExposure", view) > sum("initial", view), "view {view} brighter");
        assert!(sum("afterLinear", view) < sum("afterExposure", view), "view {view} linear");
    }
    // The diff and FLIP views do not follow the exposure.
    for view in [2, 3] {
        assert_eq!(hash("afterLinear", view), hash("initial", view));
        assert!(sum("initial", view) > 0.0, "view {view} is drawn");
    }
}

/// A 1920×1080 report: at most 40 MB and exact pixels at the corners. The
/// time until it is interactive is printed, not asserted: a timing on a
/// shared machine is a measurement, not a test (the figure is in the README).
#[test]
fn report_of_1080p_is_small_and_quick() {
    let dir = scratch("1080p");
    let (w, h) = (1920, 1080);
    let (test_px, ref_px) = scene_pair(w, h);
    let (test, reference) = (dir.join("test.exr"), dir.join("reference.exr"));
    write_exr(&test, w, h, |x, y| test_px[y * w + x]);
    write_exr(&reference, w, h, |x, y| ref_px[y * w + x]);
    let report = dir.join("report.html");
    let o = strahl(&[
        "compare",
        &test.display().to_string(),
        &reference.display().to_string(),
        "--report",
        &report.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let size = std::fs::metadata(&report).unwrap().len();
    println!("1920x1080 report: {size} bytes ({:.1} MB)", size as f64 / 1e6);
    assert!(size <= 40_000_000, "{size} bytes");

    let pixels = [[0, 0], [w - 1, 0], [0, h - 1], [w - 1, h - 1], [960, 486], [1234, 987]];
    // Five loads: the fastest is the page's own time, the others add what
    // else the machine was doing.
    let record = drive(&report, &pixels, &dir, [1600, 900], 5);
    assert_eq!(record["consoleErrors"], json!([]));
    let ready: Vec<f64> = record["readyMs"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let fastest = ready.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "1920x1080 report: ready {ready:.0?} ms after navigation (this machine, under its load); steps {}",
        record["timings"]
    );
    assert!(fastest.is_finite() && fastest > 0.0, "the page reported when it was ready: {ready:?}");
    for (p, got) in pixels.iter().zip(record["values"].as_array().unwrap()) {
        let i = p[1] * w + p[0];
        assert_half_precise(&got["test"], test_px[i], &format!("test at {p:?}"));
        assert_half_precise(&got["reference"], ref_px[i], &format!("reference at {p:?}"));
    }
    assert_not_blank(&dir.join("page.png"), [1600, 900]);
}

/// Bad requests: a report in a missing folder is refused before any work
/// (exit 2, naming it); images of different sizes are the usual error and
/// leave no report.
#[test]
fn report_errors() {
    let dir = scratch("errors");
    let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
    write_exr(&a, 8, 6, |x, y| [x as f32, y as f32, 1.0]);
    write_exr(&b, 8, 7, |x, y| [x as f32, y as f32, 1.0]);
    let (a, b) = (a.display().to_string(), b.display().to_string());

    // The folder is checked first: even a missing TEST is not what it reports.
    let missing = dir.join("no/such/folder/report.html").display().to_string();
    for test in [a.as_str(), "/no/such/test.exr"] {
        let o = strahl(&["compare", test, &a, "--report", &missing]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(&missing) && err.contains("does not exist"), "{err}");
        assert!(!err.contains("test.exr"), "checked before reading: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
    }
    let o = strahl(&["compare", &a, &a, "--report", &dir.display().to_string()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is a directory"), "{}", stderr(&o));

    let report = dir.join("sizes.html");
    let without = strahl(&["compare", &a, &b]);
    let with = strahl(&["compare", &a, &b, "--report", &report.display().to_string()]);
    assert_eq!(with.status.code(), Some(2));
    assert_eq!(with.status.code(), without.status.code());
    assert_eq!(stderr(&with), stderr(&without), "the same error as without --report");
    assert!(stderr(&with).contains("sizes differ"), "{}", stderr(&with));
    let mut left: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    left.sort();
    assert_eq!(left, ["a.exr", "b.exr"], "no report and no temporary file");
}
