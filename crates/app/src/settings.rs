//! Parsed flags → a checked render job. Everything here is decided before
//! the scene is loaded, so a typo costs nothing.
use std::path::PathBuf;

use strahl_scene::Camera;

use crate::output::{Output, OutputFormat};
use strahl_image::PngTransform;

/// A command-line mistake: exit code 2.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

pub fn usage(message: impl Into<String>) -> anyhow::Error {
    UsageError(message.into()).into()
}

pub use strahl_shade::{MAX_SIDE, parse_color};

/// Checks every output path: a known extension and an existing directory.
pub fn check_outputs(paths: &[PathBuf]) -> anyhow::Result<Vec<Output>> {
    if paths.is_empty() {
        return Err(usage("no output file: give at least one -o FILE.exr or -o FILE.png"));
    }
    let mut outputs = Vec::with_capacity(paths.len());
    for path in paths {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let format = match ext.as_deref() {
            Some("exr") => OutputFormat::Exr,
            Some("png") => OutputFormat::Png,
            _ => {
                return Err(usage(format!(
                    "{}: unknown output format (the extension must be .exr or .png)",
                    path.display()
                )));
            }
        };
        let dir = parent_dir(path);
        if !dir.is_dir() {
            return Err(usage(format!("{}: the output directory {} does not exist", path.display(), dir.display())));
        }
        if path.is_dir() {
            return Err(usage(format!("{}: is a directory", path.display())));
        }
        if outputs.iter().any(|o: &Output| o.path == *path) {
            return Err(usage(format!("{}: given twice as an output", path.display())));
        }
        outputs.push(Output { path: path.clone(), format });
    }
    Ok(outputs)
}

/// The directory a file will be written into ("." for a bare file name).
pub use strahl_image::atomic::parent_dir;

/// The image size from the flags and the camera (see [`strahl_shade::image_size`]).
pub fn image_size(width: Option<u32>, height: Option<u32>, camera: &Camera) -> anyhow::Result<(u32, u32)> {
    strahl_shade::image_size(width, height, camera).map_err(usage)
}

/// Options of the written files.
#[derive(Clone, Copy, Debug)]
pub struct WriteOptions {
    pub half: bool,
    pub png_transform: PngTransform,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs() {
        let dir = std::env::temp_dir();
        assert!(check_outputs(&[dir.join("a.exr"), dir.join("b.PNG")]).is_ok());
        assert!(check_outputs(&[dir.join("a.jpg")]).is_err());
        assert!(check_outputs(&[dir.join("a")]).is_err());
        assert!(check_outputs(&[dir.join("no-such-dir-strahl/a.exr")]).is_err());
        assert!(check_outputs(&[dir.join("a.exr"), dir.join("a.exr")]).is_err());
        assert!(check_outputs(&[]).is_err());
    }
}
