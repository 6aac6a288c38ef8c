//! Why a file could not be loaded.
use std::path::PathBuf;

/// Why a file could not be loaded. Every message is one line that names the
/// file and what is wrong with it.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The scene file itself could not be read. (The I/O error is part of
    /// the message, not a `source()`, so that error chains print it once.)
    #[error("{path}: cannot read the file: {error}")]
    Io { path: PathBuf, error: std::io::Error },
    /// The file lists an extension in `extensionsRequired` that strahl
    /// cannot render.
    #[error("{path}: requires the glTF extension {extension}, which strahl does not support")]
    UnsupportedExtension { path: PathBuf, extension: String },
    /// The scene would need more memory than `LoadOptions::max_memory`
    /// allows (refused before its geometry is decoded).
    #[error("{path}: {message}")]
    OverMemoryLimit { path: PathBuf, message: String },
    /// Anything else: malformed data, a missing buffer or image, a value out
    /// of range, a camera that does not exist.
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
}

impl LoadError {
    /// The scene file the error is about.
    #[must_use]
    pub fn path(&self) -> &std::path::Path {
        match self {
            LoadError::Io { path, .. }
            | LoadError::UnsupportedExtension { path, .. }
            | LoadError::OverMemoryLimit { path, .. }
            | LoadError::Invalid { path, .. } => path,
        }
    }

    /// An [`LoadError::Invalid`] whose message is flattened to one line.
    pub(crate) fn invalid(path: &std::path::Path, message: impl Into<String>) -> Self {
        LoadError::Invalid { path: path.to_owned(), message: one_line(&message.into()) }
    }
}

/// Messages from other crates (serde, image) may span lines; ours never do.
pub(crate) fn one_line(s: &str) -> String {
    if s.contains(['\n', '\r']) {
        s.split(['\n', '\r']).map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ")
    } else {
        s.to_owned()
    }
}
