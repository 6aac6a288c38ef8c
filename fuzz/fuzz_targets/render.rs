//! Bytes → scene → BVH → a tiny render: nothing may panic, and every pixel
//! of an image that was made must be finite.
#![no_main]
use std::path::Path;

use libfuzzer_sys::fuzz_target;
use strahl_scene::{load_bytes, LoadOptions};
use strahl_shade::{build_accel, render, RenderSettings};

fuzz_target!(|data: &[u8]| {
    let options = LoadOptions { headlight: true, max_memory: Some(256 << 20), ..LoadOptions::default() };
    let Ok(scene) = load_bytes(data, Path::new("fuzz.gltf"), Path::new("/nonexistent-strahl-fuzz"), &options) else {
        return;
    };
    let bvh = build_accel(&scene);
    let settings = RenderSettings { width: 8, height: 6, spp: 2, ..RenderSettings::default() };
    let (film, _) = render(&scene, &bvh, &settings, &|_, _| {});
    assert!(film.pixels.iter().flatten().all(|v| v.is_finite()), "non-finite pixel");
});
