//! glTF → [`Scene`]. (To be implemented: issue 2.)
use std::path::{Path, PathBuf};

use crate::{LightUnits, Scene};

/// What to load from a file.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// `--scene N`; `None`: the file's default scene, else scene 0.
    pub scene: Option<usize>,
    /// `--camera NAME|INDEX`; `None`: the first camera node, depth first.
    pub camera: Option<CameraSelect>,
    pub light_units: LightUnits,
    /// Add the headlight when the scene has no light (`--no-headlight` clears it).
    pub headlight: bool,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CameraSelect {
    Index(usize),
    Name(String),
}

/// Why a file could not be loaded. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
}

/// Loads the scene that `options` selects from a `.gltf` or `.glb` file.
pub fn load(path: &Path, options: &LoadOptions) -> Result<Scene, LoadError> {
    let _ = options;
    Err(LoadError::Invalid { path: path.to_owned(), message: "loader not implemented yet".into() })
}
