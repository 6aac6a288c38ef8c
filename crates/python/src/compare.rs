//! `strahl.compare`: `strahl compare --json` as a dict, for files or
//! images in memory.
use std::path::PathBuf;

use numpy::{PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use strahl_compare::{
    Bound as MetricBound, CompareOptions, CompareReport, DiffOptions, FlipParams, LinearImage, ReadOptions,
    compare_files_with_images, read_image_with,
};

use crate::errors::{from_compare, value_error};
use crate::image::PyImage;

/// One side of a comparison.
enum Input {
    File(PathBuf),
    /// An `Image` or an H × W × 3|4 array.
    Pixels(LinearImage),
}

/// The options of `compare`, as Python passed them.
pub struct CompareArgs<'a, 'py> {
    pub threshold: f64,
    pub ignore_edges: i64,
    pub exposure: Option<f32>,
    pub flip: bool,
    pub fail_above: Option<&'a Bound<'py, PyAny>>,
    pub test_layer: Option<String>,
    pub reference_layer: Option<String>,
    pub diff: Option<PathBuf>,
}

pub fn compare(
    py: Python<'_>,
    test: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    a: CompareArgs,
) -> PyResult<Py<PyAny>> {
    if a.ignore_edges < 0 {
        return Err(value_error(format!("ignore_edges must be ≥ 0, not {}", a.ignore_edges)));
    }
    let options = CompareOptions {
        threshold: a.threshold,
        ignore_edges: a.ignore_edges as usize,
        exposure: a.exposure,
        flip: a.flip.then(FlipParams::default),
        bounds: bounds(a.fail_above)?,
        test_layer: a.test_layer,
        reference_layer: a.reference_layer,
    };
    let test = input(py, test, "test")?;
    let reference = input(py, reference, "reference")?;
    let diff = a.diff;
    let report = py.detach(move || -> Result<CompareReport, strahl_compare::CompareError> {
        let (report, test, reference) = match (test, reference) {
            (Input::File(t), Input::File(r)) => compare_files_with_images(&t, &r, &options)?,
            (t, r) => {
                let (t_image, t_path, t_info) = read(t, &options.test_layer)?;
                let (r_image, r_path, r_info) = read(r, &options.reference_layer)?;
                let mut report = strahl_compare::compare(&t_image, &r_image, &options)?;
                (report.test.path, report.test.source) = (t_path, t_info);
                (report.reference.path, report.reference.source) = (r_path, r_info);
                (report, t_image, r_image)
            }
        };
        if let Some(path) = &diff {
            let diff = DiffOptions::for_comparison(&reference, &options);
            strahl_compare::write_diff_png_with(&test, &reference, path, &diff)?;
        }
        Ok(report)
    });
    let report = report.map_err(from_compare)?;
    let text = serde_json::to_string(&report).map_err(|e| value_error(format!("cannot write the report: {e}")))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// A file is read as `strahl compare` reads it; pixels are used as given.
fn read(
    input: Input,
    layer: &Option<String>,
) -> Result<(LinearImage, Option<String>, Option<strahl_compare::SourceInfo>), strahl_compare::CompareError> {
    match input {
        Input::File(path) => {
            let (image, info) = read_image_with(&path, &ReadOptions { layer: layer.clone() })?;
            Ok((image, Some(path.display().to_string()), Some(info)))
        }
        Input::Pixels(image) => Ok((image, None, None)),
    }
}

/// A path (str or os.PathLike), an `Image`, or a float32 array of shape
/// (H, W, 3) or (H, W, 4) (linear RGB[A]).
fn input(py: Python<'_>, value: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Input> {
    if let Ok(image) = value.cast::<PyImage>() {
        return pixels(image.get().pixels(py).as_any(), name);
    }
    if let Ok(path) = value.extract::<PathBuf>() {
        return Ok(Input::File(path));
    }
    pixels(value, name)
}

fn pixels(value: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Input> {
    let array: PyReadonlyArray3<f32> = value.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{name} must be a path, a strahl.Image or a float32 array of shape (height, width, 3 or 4)"
        ))
    })?;
    let shape = array.shape();
    let (h, w, c) = (shape[0], shape[1], shape[2]);
    if !(c == 3 || c == 4) {
        return Err(value_error(format!("{name}: an array of shape ({h}, {w}, {c}); expected 3 or 4 channels")));
    }
    let view = array.as_array();
    let mut rgb = Vec::with_capacity(h * w);
    let mut alpha = (c == 4).then(|| Vec::with_capacity(h * w));
    for y in 0..h {
        for x in 0..w {
            rgb.push([view[[y, x, 0]], view[[y, x, 1]], view[[y, x, 2]]]);
            if let Some(a) = &mut alpha {
                a.push(view[[y, x, 3]]);
            }
        }
    }
    Ok(Input::Pixels(LinearImage { width: w, height: h, rgb, alpha }))
}

/// `fail_above=`: "METRIC=VALUE", a list of them, or a dict {METRIC: VALUE}.
fn bounds(value: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<MetricBound>> {
    let Some(value) = value.filter(|v| !v.is_none()) else { return Ok(Vec::new()) };
    let specs: Vec<String> = if let Ok(s) = value.extract::<String>() {
        vec![s]
    } else if let Ok(d) = value.cast::<pyo3::types::PyDict>() {
        let mut specs = Vec::new();
        for (k, v) in d.iter() {
            specs.push(format!("{}={}", k.extract::<String>()?, v.extract::<f64>()?));
        }
        specs
    } else if let Ok(list) = value.extract::<Vec<String>>() {
        list
    } else {
        return Err(PyTypeError::new_err(
            "fail_above must be 'METRIC=VALUE', a list of them, or a dict {METRIC: VALUE}",
        ));
    };
    specs.iter().map(|s| s.parse::<MetricBound>().map_err(from_compare)).collect()
}
