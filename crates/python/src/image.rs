//! `strahl.Image`: a linear RGBA float image held as a NumPy array, saved
//! as EXR or PNG by strahl-image's writers, shown in a notebook as an sRGB
//! PNG.
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use numpy::ndarray::Array3;
use numpy::{PyArray3, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use strahl_image::{ExrPrecision, PngTransform};
use strahl_shade::Film;

use crate::args;
use crate::errors::{RenderError, value_error, with_causes};

/// A rendered image: linear RGB and coverage (alpha), row 0 at the top.
#[pyclass(frozen, module = "strahl", name = "Image")]
pub struct PyImage {
    /// H × W × 4 float32, C-contiguous; the film's own buffer.
    array: Py<PyArray3<f32>>,
}

impl PyImage {
    /// Hands the film's pixels to NumPy without copying them.
    pub fn from_film(py: Python<'_>, film: Film) -> PyResult<PyImage> {
        let (w, h) = (film.width as usize, film.height as usize);
        let flat: Vec<f32> = film.pixels.into_flattened();
        let array = Array3::from_shape_vec((h, w, 4), flat)
            .map_err(|e| RenderError::new_err(format!("internal error: a film of the wrong size: {e}")))?;
        Ok(PyImage { array: PyArray3::from_owned_array(py, array).unbind() })
    }

    /// The H × W × 4 array.
    pub fn pixels<'py>(&self, py: Python<'py>) -> &Bound<'py, PyArray3<f32>> {
        self.array.bind(py)
    }

    /// The pixels as the image writers take them.
    fn with_pixels<T>(&self, py: Python<'_>, f: impl FnOnce(u32, u32, &[[f32; 4]]) -> T) -> PyResult<T> {
        let array = self.array.bind(py).try_readonly().map_err(|e| RenderError::new_err(e.to_string()))?;
        let shape = array.shape();
        let (h, w) = (shape[0] as u32, shape[1] as u32);
        let flat = array.as_slice().map_err(|e| RenderError::new_err(e.to_string()))?;
        let pixels: &[[f32; 4]] =
            bytemuck::try_cast_slice(flat).map_err(|e| RenderError::new_err(format!("internal error: {e}")))?;
        Ok(f(w, h, pixels))
    }
}

#[pymethods]
impl PyImage {
    /// An image from an H × W × 4 array of linear RGBA (copied, as float32).
    #[new]
    fn new(py: Python<'_>, array: &Bound<'_, PyAny>) -> PyResult<PyImage> {
        let array: PyReadonlyArray3<f32> = array.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err("Image() takes a float32 NumPy array of shape (height, width, 4)")
        })?;
        let view = array.as_array();
        let (h, w, c) = view.dim();
        if c != 4 || h == 0 || w == 0 {
            return Err(value_error(format!("Image() needs shape (height, width, 4), not ({h}, {w}, {c})")));
        }
        let owned = Array3::from_shape_vec((h, w, 4), view.iter().copied().collect())
            .map_err(|e| value_error(e.to_string()))?;
        Ok(PyImage { array: PyArray3::from_owned_array(py, owned).unbind() })
    }

    /// The pixels: an H × W × 4 float32 array (linear RGB, alpha = the
    /// covered fraction of each pixel), C-contiguous, shared with this
    /// image (not a copy: writing to it changes what `save` writes).
    #[getter]
    fn array(&self, py: Python<'_>) -> Py<PyArray3<f32>> {
        self.array.clone_ref(py)
    }

    #[getter]
    fn width(&self, py: Python<'_>) -> usize {
        self.array.bind(py).shape()[1]
    }

    #[getter]
    fn height(&self, py: Python<'_>) -> usize {
        self.array.bind(py).shape()[0]
    }

    /// Writes the image as `.exr` (linear RGBA, 32-bit float, or 16-bit
    /// with `half=True`) or `.png` (8-bit RGB; `png_transform="srgb"`:
    /// clamp, then the sRGB curve; `"linear"`: round(clamp(I)·255)) — the
    /// same bytes as `strahl render -o`. Written to a temporary file beside
    /// it and renamed, so a failed write leaves nothing behind.
    #[pyo3(signature = (path, *, half=false, png_transform="srgb"))]
    fn save(&self, py: Python<'_>, path: PathBuf, half: bool, png_transform: &str) -> PyResult<()> {
        let transform = args::png_transform(png_transform)?;
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let exr = match ext.as_deref() {
            Some("exr") => true,
            Some("png") => false,
            _ => {
                return Err(value_error(format!(
                    "{}: unknown output format (the extension must be .exr or .png)",
                    path.display()
                )));
            }
        };
        let temp = temporary_beside(&path);
        let written = self.with_pixels(py, |w, h, pixels| {
            let precision = if half { ExrPrecision::Half } else { ExrPrecision::Float };
            let result = if exr {
                strahl_image::write_exr(&temp, w, h, pixels, precision)
            } else {
                strahl_image::write_png(&temp, w, h, pixels, transform)
            };
            result.map_err(|e| with_causes(e.as_ref())).and_then(|()| {
                std::fs::rename(&temp, &path).map_err(|e| format!("cannot move the finished file into place: {e}"))
            })
        })?;
        written.map_err(|e| {
            let _ = std::fs::remove_file(&temp);
            RenderError::new_err(format!("{}: cannot write the image: {e}", path.display()))
        })
    }

    /// The image as PNG bytes (sRGB), for notebooks.
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let png = self.with_pixels(py, |w, h, pixels| strahl_image::encode_png(w, h, pixels, PngTransform::Srgb))?;
        let png =
            png.map_err(|e| RenderError::new_err(format!("cannot encode the PNG: {}", with_causes(e.as_ref()))))?;
        Ok(PyBytes::new(py, &png))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!("<strahl.Image {}×{} linear RGBA float32>", self.width(py), self.height(py))
    }
}

/// A unique temporary name in the same directory (so the rename is atomic);
/// unique per process and call, so that two threads saving to one path do
/// not write into each other's file.
fn temporary_beside(target: &Path) -> PathBuf {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    dir.join(format!(".{name}.strahl-tmp-{}-{n}", std::process::id()))
}
