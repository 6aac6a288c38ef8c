//! Load time of the large shared assets: the Stanford dragon (871k
//! triangles, no textures) and ToyCar (textures, KHR_texture_transform).
//! Files that are absent (a clone without `../shared/assets`) are skipped.
//!
//! `cargo bench -p strahl-scene --bench load`
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use strahl_scene::LoadOptions;

fn assets_dir() -> Option<PathBuf> {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    [crate_dir.join("../../../shared/assets"), crate_dir.join("../../shared/assets")].into_iter().find(|p| p.is_dir())
}

fn load(c: &mut Criterion) {
    let Some(dir) = assets_dir() else {
        eprintln!("note: shared/assets not found; nothing to benchmark");
        return;
    };
    let mut group = c.benchmark_group("load");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    let options = LoadOptions { headlight: true, ..Default::default() };
    for (name, file) in [
        ("dragon_vrip", "large/stanford-dragon/dragon_vrip.glb"),
        ("ToyCar", "khronos/ToyCar/glTF/ToyCar.gltf"),
        ("gpu_instancing_7.66M", "blender-found/blender-io-roundtrip-24_gpu_instancing/24_gpu_instancing.gltf"),
    ] {
        let path = dir.join(file);
        if !path.is_file() {
            eprintln!("note: {} is absent; skipped", path.display());
            continue;
        }
        group.bench_function(name, |b| {
            b.iter(|| black_box(strahl_scene::load(&path, &options).expect("the asset loads")))
        });
    }
    group.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
