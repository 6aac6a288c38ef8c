//! # strahl (Python)
//!
//! The Python module `strahl`: load a glTF 2.0 scene, render it into a
//! NumPy array (linear RGBA float32), save it as EXR/PNG, show it in a
//! notebook, compare images. A thin layer over strahl-scene, -accel,
//! -shade, -compare and -image: no rendering logic of its own, so an image
//! rendered here has the same bits as `strahl render` with the same
//! options. Built with maturin (see pyproject.toml); the stub `strahl.pyi`
//! documents the API for type checkers.
mod args;
mod compare;
mod errors;
mod image;
mod render;
mod scene;

use std::path::PathBuf;

use pyo3::prelude::*;

use crate::image::PyImage;
use crate::scene::{LoadArgs, PyScene, RenderArgs};

/// Loads a glTF 2.0 file (.gltf or .glb) and builds its BVH.
#[pyfunction]
#[pyo3(signature = (path, *, scene=None, camera=None, light_units="photometric", headlight=true, texture_decode="srgb", max_memory=None, time=None, animation=None, allow_paths=Vec::new()))]
#[allow(clippy::too_many_arguments)]
fn load(
    py: Python<'_>,
    path: PathBuf,
    scene: Option<i64>,
    camera: Option<&Bound<'_, PyAny>>,
    light_units: &str,
    headlight: bool,
    texture_decode: &str,
    max_memory: Option<&Bound<'_, PyAny>>,
    time: Option<f64>,
    animation: Option<&Bound<'_, PyAny>>,
    allow_paths: Vec<PathBuf>,
) -> PyResult<PyScene> {
    let a =
        LoadArgs { scene, camera, light_units, headlight, texture_decode, max_memory, time, animation, allow_paths };
    scene::load(py, path, &a)
}

/// `load(path, ...)` then `Scene.render(...)`, in one call.
#[pyfunction]
#[pyo3(name = "render", signature = (path, *, scene=None, camera=None, light_units="photometric", headlight=true, texture_decode="srgb", max_memory=None, time=None, animation=None, allow_paths=Vec::new(), width=None, height=None, spp=1, ambient=None, background=None, threads=None, progress=None, aovs=None, tile=None))]
#[allow(clippy::too_many_arguments)]
fn render_file(
    py: Python<'_>,
    path: PathBuf,
    scene: Option<i64>,
    camera: Option<&Bound<'_, PyAny>>,
    light_units: &str,
    headlight: bool,
    texture_decode: &str,
    max_memory: Option<&Bound<'_, PyAny>>,
    time: Option<f64>,
    animation: Option<&Bound<'_, PyAny>>,
    allow_paths: Vec<PathBuf>,
    width: Option<i64>,
    height: Option<i64>,
    spp: i64,
    ambient: Option<&Bound<'_, PyAny>>,
    background: Option<&Bound<'_, PyAny>>,
    threads: Option<i64>,
    progress: Option<&Bound<'_, PyAny>>,
    aovs: Option<&Bound<'_, PyAny>>,
    tile: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyImage> {
    let a =
        LoadArgs { scene, camera, light_units, headlight, texture_decode, max_memory, time, animation, allow_paths };
    let loaded = scene::load(py, path, &a)?;
    let a = RenderArgs {
        width,
        height,
        spp,
        ambient,
        background,
        texture_decode: None,
        threads,
        time: None,
        progress,
        aovs,
        tile,
    };
    scene::render_scene(py, loaded.loaded(), &a)
}

/// Compares TEST with REFERENCE: `strahl compare --json` as a dict.
#[pyfunction]
#[pyo3(name = "compare", signature = (test, reference, *, threshold=0.01, ignore_edges=0, exposure=None, flip=true, fail_above=None, test_layer=None, reference_layer=None, diff=None))]
#[allow(clippy::too_many_arguments)]
fn compare_images(
    py: Python<'_>,
    test: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    threshold: f64,
    ignore_edges: i64,
    exposure: Option<f32>,
    flip: bool,
    fail_above: Option<&Bound<'_, PyAny>>,
    test_layer: Option<String>,
    reference_layer: Option<String>,
    diff: Option<PathBuf>,
) -> PyResult<Py<PyAny>> {
    let a =
        compare::CompareArgs { threshold, ignore_edges, exposure, flip, fail_above, test_layer, reference_layer, diff };
    compare::compare(py, test, reference, a)
}

#[pymodule]
fn strahl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(render_file, m)?)?;
    m.add_function(wrap_pyfunction!(compare_images, m)?)?;
    m.add_class::<PyScene>()?;
    m.add_class::<PyImage>()?;
    m.add("LoadError", py.get_type::<errors::LoadError>())?;
    m.add("RenderError", py.get_type::<errors::RenderError>())?;
    Ok(())
}
