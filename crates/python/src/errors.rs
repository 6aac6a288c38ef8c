//! strahl's errors as Python exceptions, with the CLI's messages.
use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::{PyMemoryError, PyOSError, PyRuntimeError, PyValueError};

create_exception!(
    strahl,
    LoadError,
    PyValueError,
    "A scene file could not be read or is not a valid glTF 2.0 scene (the message names the file and what is wrong)."
);
create_exception!(
    strahl,
    RenderError,
    PyRuntimeError,
    "A render or the writing of its image failed (e.g. the image file could not be written)."
);

/// A scene that could not be loaded: `MemoryError` for the memory limit,
/// `LoadError` for everything else.
pub fn from_load(e: strahl_scene::LoadError) -> PyErr {
    match e {
        strahl_scene::LoadError::OverMemoryLimit { .. } => PyMemoryError::new_err(e.to_string()),
        _ => LoadError::new_err(e.to_string()),
    }
}

/// A comparison that failed: `OSError` when a file could not be read or
/// written, `ValueError` for anything else (format, size, arguments).
pub fn from_compare(e: strahl_compare::CompareError) -> PyErr {
    let message = with_causes(&e);
    match e {
        strahl_compare::CompareError::Io { .. } => PyOSError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// The error and its chain of causes on one line ("a: b: c"), as the CLI
/// prints them.
pub fn with_causes(e: &dyn std::error::Error) -> String {
    let mut message = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        message.push_str(": ");
        message.push_str(&c.to_string());
        cause = c.source();
    }
    message
}

pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}
