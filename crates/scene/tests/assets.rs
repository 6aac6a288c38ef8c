//! Every `.gltf`/`.glb` of the real assets either loads or is refused with a
//! one-line error that names the file; none panics. The repository carries a
//! small set (`tests/assets/`, each with its SOURCE.txt), which is always
//! tested; the full `shared/assets` collection is tested too where a
//! checkout has it beside it (development machines and CI).
use std::path::{Path, PathBuf};

use strahl_scene::LoadOptions;

/// The repository's `tests/assets`, then `../../../shared/assets` from this
/// crate (the development checkout), else `../shared/assets` from the
/// repository root (CI), where present.
fn asset_dirs() -> Vec<PathBuf> {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shared = [crate_dir.join("../../../shared/assets"), crate_dir.join("../../shared/assets")]
        .into_iter()
        .find(|p| p.is_dir());
    std::iter::once(crate_dir.join("../../tests/assets")).chain(shared).collect()
}

fn scene_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            scene_files(&p, out);
        } else if matches!(p.extension().and_then(|e| e.to_str()), Some("gltf" | "glb")) {
            out.push(p);
        }
    }
}

#[test]
fn every_shared_asset_loads_or_is_refused_cleanly() {
    let mut files = Vec::new();
    for dir in asset_dirs() {
        let before = files.len();
        scene_files(&dir, &mut files);
        assert!(files.len() > before, "no glTF files under {}", dir.display());
    }
    let options = LoadOptions { headlight: true, ..Default::default() };
    let mut loaded = 0;
    for file in &files {
        // 7.66 M triangles: checked in release (benchmark, `strahl info`).
        if cfg!(debug_assertions) && file.to_string_lossy().contains("24_gpu_instancing") {
            eprintln!("note: skipping {} in a debug build", file.display());
            continue;
        }
        match std::panic::catch_unwind(|| strahl_scene::load(file, &options)) {
            Ok(Ok(scene)) => {
                loaded += 1;
                assert_eq!(scene.triangles().normals.len(), scene.positions().len());
                assert_eq!(scene.triangles().material_ids.len(), scene.positions().len());
                assert!(scene.triangles().material_ids.iter().all(|&m| (m as usize) < scene.materials().len()));
                assert!(scene.camera_index() < scene.cameras().len());
                for uvs in [&scene.triangles().base_uvs, &scene.triangles().emissive_uvs] {
                    assert!(uvs.is_empty() || uvs.len() == scene.positions().len());
                }
                assert!(
                    scene.triangles().colors.is_empty() || scene.triangles().colors.len() == scene.positions().len()
                );
                for n in scene.triangles().normals.iter().flatten() {
                    let len = n.length();
                    assert!(len == 0.0 || (len - 1.0).abs() < 1e-3, "{}: normal {n} not unit", file.display());
                }
            }
            Ok(Err(e)) => {
                let text = e.to_string();
                assert!(text.starts_with(&file.display().to_string()) && !text.contains('\n'), "{text}");
                eprintln!("refused: {text}");
            }
            Err(_) => panic!("{} panicked while loading", file.display()),
        }
    }
    eprintln!("{loaded} of {} assets loaded", files.len());
    assert!(loaded >= 9, "the repository's own assets all load");
}
