//! `strahl.load` and `strahl.Scene`: a loaded scene with its BVH, ready to
//! render any number of times (from any number of Python threads).
use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;
use strahl_scene::LoadOptions;
use strahl_shade::{Prepared, RenderOptions, RenderRequest, RequestError, TextureDecode};

use crate::image::PyImage;
use crate::{args, errors, render};

/// What a render needs, shared read-only by every render of the scene.
pub struct Loaded {
    pub path: PathBuf,
    /// The options it was loaded with (recorded in saved EXRs).
    pub options: LoadOptions,
    pub prepared: Prepared,
    /// The image memory limit (`max_memory=` of `load`).
    pub max_memory: u64,
    /// `texture_decode=` of `load`: the default of every render.
    pub texture_decode: TextureDecode,
}

/// The options of `load`, as Python passed them.
pub struct LoadArgs<'a, 'py> {
    pub scene: Option<i64>,
    pub camera: Option<&'a Bound<'py, PyAny>>,
    pub light_units: &'a str,
    pub headlight: bool,
    pub texture_decode: &'a str,
    pub max_memory: Option<&'a Bound<'py, PyAny>>,
    pub time: Option<f64>,
    pub animation: Option<&'a Bound<'py, PyAny>>,
    pub allow_paths: Vec<PathBuf>,
}

/// Checks the options, then loads the file and builds its BVH with the GIL
/// released.
pub fn load(py: Python<'_>, path: PathBuf, a: &LoadArgs) -> PyResult<PyScene> {
    let scene_index = match a.scene {
        Some(i) if i < 0 => return Err(errors::value_error(format!("scene must be ≥ 0, not {i}"))),
        s => s.map(|i| i as usize),
    };
    let max_memory = args::max_memory(a.max_memory)?;
    let options = LoadOptions {
        scene: scene_index,
        camera: args::camera(a.camera)?,
        light_units: args::light_units(a.light_units)?,
        headlight: a.headlight,
        max_memory: Some(max_memory),
        allow_paths: a.allow_paths.clone(),
        time: args::time(a.time)?,
        animation: args::animation(a.animation, a.time.is_some())?,
        // Kept so that any render may ask for the uv pass.
        texcoord0: true,
    };
    let texture_decode = args::texture_decode(a.texture_decode)?;
    let loaded = py.detach(|| {
        let prepared = Prepared::new(strahl_scene::load(&path, &options)?);
        Ok::<_, strahl_scene::LoadError>(Loaded { path, options, prepared, max_memory, texture_decode })
    });
    Ok(PyScene { inner: Arc::new(loaded.map_err(errors::from_load)?) })
}

/// A loaded glTF scene (world space, linear RGB) and its BVH. Made by
/// `strahl.load`.
#[pyclass(frozen, module = "strahl", name = "Scene")]
pub struct PyScene {
    inner: Arc<Loaded>,
}

impl PyScene {
    pub fn loaded(&self) -> &Loaded {
        &self.inner
    }
}

#[pymethods]
impl PyScene {
    /// What loading noticed but did not stop for, in order (the CLI prints
    /// them as "strahl: warning: ...").
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.prepared.scene().warnings().to_vec()
    }

    /// Number of triangles (every instance counted).
    #[getter]
    fn triangle_count(&self) -> usize {
        self.inner.prepared.scene().triangle_count()
    }

    /// What was loaded: counts, the mapped lights and materials, the
    /// cameras and the warnings — the same content as `strahl info --json`.
    fn info(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let summary = strahl_scene::summary(self.inner.prepared.scene());
        let text = serde_json::to_string(&summary)
            .map_err(|e| errors::RenderError::new_err(format!("cannot write the summary as JSON: {e}")))?;
        Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
    }

    /// Renders through the scene's camera (chosen by `load(camera=...)`)
    /// into a new `Image`. The GIL is released while rendering; Ctrl-C
    /// (KeyboardInterrupt) stops the render within a fraction of a second.
    /// Same bits as `strahl render` with the same options, for any `threads`.
    ///
    /// `aovs` names passes to compute beside the beauty (a list of names
    /// from "ambient", "diffuse", "specular", "emission", "shadowed",
    /// "lights", "normal", "depth", "position", "uv", or "all"), read with
    /// `Image.aov(name)`; `tile` renders only band K of N ("K/N" or
    /// (K, N)), as `strahl render --tile`, for `strahl merge`.
    #[pyo3(signature = (*, width=None, height=None, spp=1, ambient=None, background=None, texture_decode=None, threads=None, time=None, progress=None, aovs=None, tile=None))]
    #[allow(clippy::too_many_arguments)]
    fn render(
        &self,
        py: Python<'_>,
        width: Option<i64>,
        height: Option<i64>,
        spp: i64,
        ambient: Option<&Bound<'_, PyAny>>,
        background: Option<&Bound<'_, PyAny>>,
        texture_decode: Option<&str>,
        threads: Option<i64>,
        time: Option<&Bound<'_, PyAny>>,
        progress: Option<&Bound<'_, PyAny>>,
        aovs: Option<&Bound<'_, PyAny>>,
        tile: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyImage> {
        let a =
            RenderArgs { width, height, spp, ambient, background, texture_decode, threads, time, progress, aovs, tile };
        render_scene(py, &self.inner, &a)
    }

    fn __repr__(&self) -> String {
        let s = self.inner.prepared.scene();
        format!(
            "<strahl.Scene {:?}: {} triangles, {} lights, {} cameras>",
            self.inner.path.display().to_string(),
            s.triangle_count(),
            s.lights().len(),
            s.cameras().len()
        )
    }
}

/// The options of a render, as Python passed them.
pub struct RenderArgs<'a, 'py> {
    pub width: Option<i64>,
    pub height: Option<i64>,
    pub spp: i64,
    pub ambient: Option<&'a Bound<'py, PyAny>>,
    pub background: Option<&'a Bound<'py, PyAny>>,
    pub texture_decode: Option<&'a str>,
    pub threads: Option<i64>,
    pub time: Option<&'a Bound<'py, PyAny>>,
    pub progress: Option<&'a Bound<'py, PyAny>>,
    pub aovs: Option<&'a Bound<'py, PyAny>>,
    pub tile: Option<&'a Bound<'py, PyAny>>,
}

/// Checks every option (the CLI's ranges), the image size and its memory,
/// then renders.
pub fn render_scene(py: Python<'_>, loaded: &Loaded, a: &RenderArgs) -> PyResult<PyImage> {
    let max_side = strahl_shade::MAX_SIDE as i64;
    let width = a.width.map(|w| args::in_range("width", w, 1, max_side)).transpose()?;
    let height = a.height.map(|h| args::in_range("height", h, 1, max_side)).transpose()?;
    let spp = args::in_range("spp", a.spp, 1, 65_536)?;
    let threads = a.threads.map(|n| args::in_range("threads", n, 1, u16::MAX as i64)).transpose()?;
    let ambient = args::color("ambient", a.ambient)?;
    let background = args::color("background", a.background)?;
    let texture_decode = a.texture_decode.map(args::texture_decode).transpose()?.unwrap_or(loaded.texture_decode);
    if a.time.is_some_and(|t| !t.is_none()) {
        return Err(errors::value_error(
            "time: the animation time is chosen when loading: strahl.load(path, time=T) or strahl.render(path, time=T)",
        ));
    }
    if let Some(p) = a.progress.filter(|p| !p.is_none() && !p.is_callable()) {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "progress must be a callable taking the fraction done, not {}",
            p.get_type().name()?
        )));
    }
    let options = RenderOptions {
        width,
        height,
        spp,
        ambient,
        background,
        texture_decode,
        tile: args::tile(a.tile)?,
        passes: args::passes(a.aovs)?,
        threads: threads.map_or_else(rayon::current_num_threads, |n| n as usize),
        max_memory: loaded.max_memory,
    };
    let request = RenderRequest::new(loaded.prepared.scene(), &options).map_err(|e| match e {
        RequestError::TooLarge(m) => pyo3::exceptions::PyMemoryError::new_err(m),
        RequestError::Invalid(m) => errors::value_error(m),
    })?;
    let progress = a.progress.filter(|p| !p.is_none());
    let film = render::render_interruptible(py, loaded, &request, threads.map(|n| n as usize), progress)?;
    let record = |half| strahl_shade::settings_record(&loaded.path, &loaded.options, &request, half);
    let band = request.tile().map(|_| (request.settings().height, request.rows().start));
    PyImage::from_film(py, film, [record(false), record(true)], band)
}
