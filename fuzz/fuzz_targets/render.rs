//! Bytes → scene → BVH → a tiny render: nothing may panic, and every pixel
//! of an image that was made must be finite.
#![no_main]
use std::path::Path;

use libfuzzer_sys::fuzz_target;
use strahl_scene::{load_bytes, LoadOptions};
use std::sync::atomic::AtomicBool;
use strahl_shade::{render, Pass, Prepared, RenderOptions, RenderRequest};

fuzz_target!(|data: &[u8]| {
    let options = LoadOptions { headlight: true, max_memory: Some(256 << 20), texcoord0: true, ..LoadOptions::default() };
    let Ok(scene) = load_bytes(data, Path::new("fuzz.gltf"), Path::new("/nonexistent-strahl-fuzz"), &options) else {
        return;
    };
    let prepared = Prepared::new(scene);
    let options =
        RenderOptions { width: Some(8), height: Some(6), spp: 2, passes: Pass::ALL.to_vec(), ..RenderOptions::default() };
    let Ok(request) = RenderRequest::new(prepared.scene(), &options) else { return };
    let film = render(&prepared, &request, &|_, _| {}, &AtomicBool::new(false)).expect("never cancelled").film;
    assert!(film.pixels.iter().flatten().all(|v| v.is_finite()), "non-finite pixel");
});
