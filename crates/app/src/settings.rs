//! Parsed flags → a checked render job. Everything here is decided before
//! the scene is loaded, so a typo costs nothing.
use std::path::{Path, PathBuf};

use glam::Vec3;
use strahl_scene::{Camera, Projection};
use strahl_shade::TextureDecode;

use crate::output::{Output, OutputFormat, PngTransform};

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

/// Default image width (contract: "Default 800 wide").
pub const DEFAULT_WIDTH: u32 = 800;
/// Width / height used when neither `--height` nor the camera gives one.
pub const DEFAULT_ASPECT: f32 = 4.0 / 3.0;
/// Largest width or height accepted.
pub const MAX_SIDE: u32 = 65_535;

/// "r,g,b" with three finite, non-negative numbers.
pub fn parse_color(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [r, g, b] = parts.as_slice() else {
        return Err(format!("expected three numbers r,g,b, got {s:?}"));
    };
    let mut rgb = [0.0f32; 3];
    for (out, part) in rgb.iter_mut().zip([r, g, b]) {
        *out = part.parse::<f32>().map_err(|_| format!("{part:?} is not a number (expected r,g,b)"))?;
        if !out.is_finite() || *out < 0.0 {
            return Err(format!("{part:?} must be a finite number ≥ 0"));
        }
    }
    Ok(Vec3::from_array(rgb))
}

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
pub fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The image size from the flags and the camera: with only `--width` and a
/// camera aspectRatio, H = round(W / aspectRatio) (and W = round(H · aspect)
/// with only `--height`); otherwise 800 wide and a 4:3 aspect.
pub fn image_size(width: Option<u32>, height: Option<u32>, camera: &Camera) -> anyhow::Result<(u32, u32)> {
    let aspect = match camera.projection {
        Projection::Perspective { aspect_ratio: Some(a), .. } if a.is_finite() && a > 0.0 => a,
        _ => DEFAULT_ASPECT,
    };
    let (w, h) = match (width, height) {
        (Some(w), Some(h)) => (w, h),
        (Some(w), None) => (w, (w as f32 / aspect).round().max(1.0) as u32),
        (None, Some(h)) => ((h as f32 * aspect).round().max(1.0) as u32, h),
        (None, None) => (DEFAULT_WIDTH, (DEFAULT_WIDTH as f32 / aspect).round().max(1.0) as u32),
    };
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(usage(format!("image size {w}×{h} is larger than {MAX_SIDE} pixels on a side")));
    }
    Ok((w, h))
}

/// Bytes per pixel while rendering and writing: the RGBA float film plus
/// the largest encoding buffer (EXR float RGBA).
pub const BYTES_PER_PIXEL: u64 = 16 + 16;

/// Refuses an image whose buffers would not fit in `max_memory`: the
/// film and its encoding, plus each rendering thread's scratch (bounded,
/// whatever the width and sample count).
pub fn check_framebuffer(width: u32, height: u32, threads: usize, max_memory: u64) -> anyhow::Result<()> {
    let need =
        width as u64 * height as u64 * BYTES_PER_PIXEL + threads as u64 * strahl_shade::scratch_bytes_per_thread();
    if need > max_memory {
        return Err(usage(format!(
            "a {width}×{height} image would need about {} of memory, more than the limit of {} (--max-memory)",
            strahl_scene::human_bytes(need),
            strahl_scene::human_bytes(max_memory)
        )));
    }
    Ok(())
}

/// Options of the written files.
#[derive(Clone, Copy, Debug)]
pub struct WriteOptions {
    pub half: bool,
    pub png_transform: PngTransform,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TextureDecodeArg {
    Srgb,
    Raw,
}

impl From<TextureDecodeArg> for TextureDecode {
    fn from(a: TextureDecodeArg) -> Self {
        match a {
            TextureDecodeArg::Srgb => TextureDecode::Srgb,
            TextureDecodeArg::Raw => TextureDecode::Raw,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colors() {
        assert_eq!(parse_color("1,0.5, 0").unwrap(), Vec3::new(1.0, 0.5, 0.0));
        assert!(parse_color("red").is_err());
        assert!(parse_color("1,2").is_err());
        assert!(parse_color("1,2,3,4").is_err());
        assert!(parse_color("1,-2,3").is_err());
        assert!(parse_color("1,nan,3").is_err());
        assert!(parse_color("1,inf,3").is_err());
    }

    fn camera(aspect_ratio: Option<f32>) -> Camera {
        Camera {
            name: String::new(),
            world_from_camera: glam::Affine3A::IDENTITY,
            projection: Projection::Perspective { yfov: 0.7, aspect_ratio },
            automatic: false,
        }
    }

    #[test]
    fn size_rules() {
        assert_eq!(image_size(Some(320), None, &camera(Some(16.0 / 9.0))).unwrap(), (320, 180));
        assert_eq!(image_size(Some(320), Some(100), &camera(Some(16.0 / 9.0))).unwrap(), (320, 100));
        assert_eq!(image_size(None, None, &camera(None)).unwrap(), (800, 600));
        assert_eq!(image_size(None, None, &camera(Some(2.0))).unwrap(), (800, 400));
        assert_eq!(image_size(None, Some(100), &camera(Some(2.0))).unwrap(), (200, 100));
        assert!(image_size(Some(65_535), None, &camera(Some(0.5))).is_err());
    }

    #[test]
    fn thread_scratch_counts_against_the_limit() {
        let film = 100 * 100 * BYTES_PER_PIXEL;
        let per_thread = strahl_shade::scratch_bytes_per_thread();
        assert!(per_thread > 0 && per_thread < 1 << 20, "{per_thread}");
        assert!(check_framebuffer(100, 100, 4, film + 4 * per_thread).is_ok());
        assert!(check_framebuffer(100, 100, 4, film + 4 * per_thread - 1).is_err());
    }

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
