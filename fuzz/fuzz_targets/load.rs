//! Bytes → scene: the loader must return Ok or Err, never panic, hang or
//! allocate without bound.
#![no_main]
use std::path::Path;

use libfuzzer_sys::fuzz_target;
use strahl_scene::{load_bytes, LoadOptions};

fuzz_target!(|data: &[u8]| {
    let options = LoadOptions { headlight: true, max_memory: Some(256 << 20), ..LoadOptions::default() };
    // No external files: URIs resolve into a directory that does not exist.
    let _ = load_bytes(data, Path::new("fuzz.gltf"), Path::new("/nonexistent-strahl-fuzz"), &options);
});
