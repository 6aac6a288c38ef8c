//! Python arguments → the library's types, with the CLI's rules and
//! messages: `ValueError` for a value out of range, `TypeError` for a value
//! of the wrong kind.
use glam::Vec3;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use strahl_scene::{AnimationSelect, CameraSelect, LightUnits};
use strahl_shade::{Pass, TextureDecode, Tile};

use crate::errors::value_error;

/// `light_units=`: "photometric" or "raw".
pub fn light_units(s: &str) -> PyResult<LightUnits> {
    s.parse().map_err(|e| value_error(format!("light_units {e}")))
}

/// `texture_decode=`: "srgb" or "raw".
pub fn texture_decode(s: &str) -> PyResult<TextureDecode> {
    s.parse().map_err(|e| value_error(format!("texture_decode {e}")))
}

/// `png_transform=`: "srgb" or "linear".
pub fn png_transform(s: &str) -> PyResult<strahl_image::PngTransform> {
    s.parse().map_err(|e| value_error(format!("png_transform {e}")))
}

/// `max_memory=`: bytes as an int, or a size such as "512M" (as
/// `--max-memory`); `None`: three quarters of the machine's memory.
pub fn max_memory(value: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    let Some(value) = value else { return Ok(strahl_scene::default_max_memory()) };
    if let Ok(s) = value.extract::<String>() {
        return strahl_scene::parse_bytes(&s).map_err(|e| value_error(format!("max_memory: {e}")));
    }
    match value.extract::<i128>() {
        Ok(n) if n >= 1 && n <= u64::MAX as i128 => Ok(n as u64),
        Ok(n) => Err(value_error(format!("max_memory must be a positive number of bytes, not {n}"))),
        Err(_) => Err(PyTypeError::new_err("max_memory must be a number of bytes or a size such as '512M'")),
    }
}

/// `camera=`: an index into the scene's cameras, or a node/camera name (a
/// string of digits is an index, as for `--camera`).
pub fn camera(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<CameraSelect>> {
    let Some(value) = value else { return Ok(None) };
    if let Ok(s) = value.extract::<String>() {
        let Ok(camera) = s.parse::<CameraSelect>();
        return Ok(Some(camera));
    }
    match value.extract::<i64>() {
        Ok(i) if i >= 0 => Ok(Some(CameraSelect::Index(i as usize))),
        Ok(i) => Err(value_error(format!("camera index must be ≥ 0, not {i}"))),
        Err(_) => Err(PyTypeError::new_err("camera must be an index (int) or a camera/node name (str)")),
    }
}

/// An integer argument in `min..=max`.
pub fn in_range(name: &str, value: i64, min: i64, max: i64) -> PyResult<u32> {
    if value < min || value > max {
        return Err(value_error(format!("{name} must be in {min}..={max}, not {value}")));
    }
    Ok(value as u32)
}

/// `ambient=` / `background=`: three numbers (a tuple, list or array) or an
/// "r,g,b" string, linear RGB, each finite and ≥ 0; `None`: black.
pub fn color(name: &str, value: Option<&Bound<'_, PyAny>>) -> PyResult<Vec3> {
    let Some(value) = value else { return Ok(Vec3::ZERO) };
    if let Ok(s) = value.extract::<String>() {
        return strahl_shade::parse_color(&s).map_err(|e| value_error(format!("{name}: {e}")));
    }
    let Ok(rgb) = value.extract::<Vec<f32>>() else {
        return Err(PyTypeError::new_err(format!("{name} must be three numbers (r, g, b) or a string 'r,g,b'")));
    };
    let [r, g, b] = rgb[..] else {
        return Err(value_error(format!("{name}: expected three numbers r,g,b, got {}", rgb.len())));
    };
    strahl_shade::check_color([r, g, b]).map_err(|e| value_error(format!("{name}: {e}")))
}

/// `aovs=`: a list of pass names, or one comma-separated string (as
/// `--aov`); `None`: no passes.
pub fn passes(value: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Pass>> {
    let Some(value) = value.filter(|v| !v.is_none()) else { return Ok(Vec::new()) };
    let list = match value.extract::<String>() {
        Ok(s) => s,
        Err(_) => value
            .extract::<Vec<String>>()
            .map_err(|_| PyTypeError::new_err("aovs must be a list of pass names or a string 'a,b,...'"))?
            .join(","),
    };
    Pass::try_parse_list(&list).map_err(|e| value_error(format!("aovs: {e}")))
}

/// `tile=`: band K of N as "K/N" or (K, N) (as `--tile`); `None`: the
/// whole image.
pub fn tile(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Tile>> {
    let Some(value) = value.filter(|v| !v.is_none()) else { return Ok(None) };
    let text = match value.extract::<String>() {
        Ok(s) => s,
        Err(_) => match value.extract::<(i64, i64)>() {
            Ok((k, n)) => format!("{k}/{n}"),
            Err(_) => return Err(PyTypeError::new_err("tile must be 'K/N' or a pair (K, N)")),
        },
    };
    text.parse::<Tile>().map(Some).map_err(|e| value_error(format!("tile: {e}")))
}

/// `time=`: seconds, finite (as `--time`); `None`: nothing animated.
pub fn time(value: Option<f64>) -> PyResult<Option<f32>> {
    match value {
        Some(t) if !t.is_finite() => Err(value_error(format!("time: {t} is not a finite time in seconds"))),
        t => Ok(t.map(|t| t as f32)),
    }
}

/// `animation=`: an index into the file's animations or a name (a string of
/// digits is an index, as for `--animation`); it needs a `time`.
pub fn animation(value: Option<&Bound<'_, PyAny>>, has_time: bool) -> PyResult<Option<AnimationSelect>> {
    let Some(value) = value.filter(|v| !v.is_none()) else { return Ok(None) };
    strahl_scene::check_animation_time(true, has_time, "time=T").map_err(|e| value_error(format!("animation {e}")))?;
    if let Ok(s) = value.extract::<String>() {
        let Ok(animation) = s.parse::<AnimationSelect>();
        return Ok(Some(animation));
    }
    match value.extract::<i64>() {
        Ok(i) if i >= 0 => Ok(Some(AnimationSelect::Index(i as usize))),
        Ok(i) => Err(value_error(format!("animation index must be ≥ 0, not {i}"))),
        Err(_) => Err(PyTypeError::new_err("animation must be an index (int) or a name (str)")),
    }
}
