//! `strahl.Image`: a linear RGBA float image held as a NumPy array, saved
//! as EXR or PNG by strahl-image's writers, shown in a notebook as an sRGB
//! PNG.
use std::path::PathBuf;

use numpy::ndarray::Array3;
use numpy::{PyArray3, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use strahl_image::{ExrBand, ExrLayer, ExrOptions, ExrPrecision, PngTransform};
use strahl_shade::{Film, SETTINGS_ATTRIBUTE};

use crate::args;
use crate::errors::{RenderError, value_error, with_causes};

/// A rendered image: linear RGB and coverage (alpha), row 0 at the top.
#[pyclass(frozen, module = "strahl", name = "Image")]
pub struct PyImage {
    /// H × W × 4 float32, C-contiguous; the film's own buffer.
    array: Py<PyArray3<f32>>,
    /// The passes, in layer order.
    passes: Vec<PassArray>,
    /// The render's settings record for a float and a half EXR (none for
    /// an image made from an array).
    records: Option<[String; 2]>,
    /// Where the image sits in a taller one (a `tile=` band): the whole
    /// image's height and the band's first row.
    band: Option<(u32, u32)>,
}

/// A pass layer: its name, its channel names, H × W × C float32.
type PassArray = (String, &'static [&'static str], Py<PyArray3<f32>>);

/// An H × W × C array over `values` (no copy).
fn array3(py: Python<'_>, h: usize, w: usize, c: usize, values: Vec<f32>) -> PyResult<Py<PyArray3<f32>>> {
    let array = Array3::from_shape_vec((h, w, c), values)
        .map_err(|e| RenderError::new_err(format!("internal error: a film of the wrong size: {e}")))?;
    Ok(PyArray3::from_owned_array(py, array).unbind())
}

impl PyImage {
    /// Hands the film's pixels and passes to NumPy without copying them;
    /// `records` are the settings records (float, half) its EXRs carry.
    pub fn from_film(py: Python<'_>, film: Film, records: [String; 2], band: Option<(u32, u32)>) -> PyResult<PyImage> {
        let (w, h) = (film.width as usize, film.height as usize);
        let array = array3(py, h, w, 4, film.pixels.into_flattened())?;
        let passes = film
            .passes
            .into_iter()
            .map(|p| Ok((p.name, p.channels, array3(py, h, w, p.channels.len(), p.values)?)))
            .collect::<PyResult<_>>()?;
        Ok(PyImage { array, passes, records: Some(records), band })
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
        Ok(PyImage {
            array: PyArray3::from_owned_array(py, owned).unbind(),
            passes: Vec::new(),
            records: None,
            band: None,
        })
    }

    /// The names of the pass layers rendered (`Scene.render(aovs=...)`), in
    /// layer order: "diffuse", "light0", "depth", ...
    #[getter]
    fn aovs(&self) -> Vec<String> {
        self.passes.iter().map(|(name, _, _)| name.clone()).collect()
    }

    /// The pass layer `name` (one of `aovs`): an H × W × C float32 array
    /// (C = 3 for colors, normal and position, 1 for depth, 2 for uv),
    /// shared with this image. `KeyError` for a pass not rendered.
    fn aov(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyArray3<f32>>> {
        match self.passes.iter().find(|(n, _, _)| n == name) {
            Some((_, _, array)) => Ok(array.clone_ref(py)),
            None => Err(pyo3::exceptions::PyKeyError::new_err(format!(
                "{name:?}: this image has no such pass (it has: {})",
                if self.passes.is_empty() {
                    "none; render with aovs=[...]".to_string()
                } else {
                    self.aovs().join(", ")
                }
            ))),
        }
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
    /// with `half=True`, with the passes as LAYER.CHANNEL channels, the
    /// band's data window for a `tile=` render, and the render's settings
    /// record) or `.png` (8-bit RGB, the beauty only; `png_transform="srgb"`:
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
        if !exr && self.band.is_some() {
            return Err(value_error(format!(
                "{}: a tile band is saved as .exr (its data window is the band), for strahl merge",
                path.display()
            )));
        }
        let temp = strahl_image::atomic::TempFile::beside(&path);
        let passes = self
            .passes
            .iter()
            .map(|(name, channels, array)| Ok((name, *channels, array.bind(py).try_readonly()?)))
            .collect::<PyResult<Vec<_>>>()?;
        let pass_values: Vec<&[f32]> = passes
            .iter()
            .map(|(_, _, a)| a.as_slice())
            .collect::<Result<_, _>>()
            .map_err(|e| RenderError::new_err(format!("a pass array is not contiguous: {e}")))?;
        let layers: Vec<ExrLayer> = passes
            .iter()
            .zip(&pass_values)
            .map(|((name, channels, _), values)| ExrLayer { name: name.as_str(), channels, values })
            .collect();
        let written = self.with_pixels(py, |w, h, pixels| {
            let precision = if half { ExrPrecision::Half } else { ExrPrecision::Float };
            let options = ExrOptions {
                precision,
                band: self.band.map(|(display_height, first_row)| ExrBand { display_height, first_row }),
                text_attributes: match &self.records {
                    Some(records) => vec![(SETTINGS_ATTRIBUTE.to_string(), records[half as usize].clone())],
                    None => Vec::new(),
                },
            };
            let result = if exr {
                strahl_image::write_exr_layers(temp.path(), w, h, pixels, &layers, &options)
            } else {
                strahl_image::write_png(temp.path(), w, h, pixels, transform)
            };
            // The temporary file is removed on an error (when `temp` drops).
            result.map_err(|e| with_causes(e.as_ref()))
        })?;
        written
            .and_then(|()| temp.persist().map_err(|e| format!("cannot move the finished file into place: {e}")))
            .map_err(|e| RenderError::new_err(format!("{}: cannot write the image: {e}", path.display())))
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
