//! The image size a render gets from the requested width/height and the
//! camera, and the memory check of its framebuffer — decided before any
//! pixel is allocated (the CLI and the Python package share them).
use strahl_scene::{Camera, Projection};

/// Default image width (contract: "Default 800 wide").
pub const DEFAULT_WIDTH: u32 = 800;
/// Width / height used when neither a height nor the camera gives one.
pub const DEFAULT_ASPECT: f32 = 4.0 / 3.0;
/// Largest width or height accepted.
pub const MAX_SIDE: u32 = 65_535;

/// Bytes per pixel while rendering and writing: the RGBA float film plus
/// the largest encoding buffer (EXR float RGBA).
pub const BYTES_PER_PIXEL: u64 = 16 + 16;

/// Bytes per pixel for each pass channel: the interleaved film, its layer
/// image, and one plane while the EXR is written.
pub const BYTES_PER_PASS_CHANNEL: u64 = 4 + 4 + 4;

/// The image size from the requested sides and the camera: with only a
/// width and a camera aspectRatio, H = round(W / aspectRatio) (and
/// W = round(H · aspect) with only a height); otherwise 800 wide and a 4:3
/// aspect. Errs (a one-line message) when a side would exceed [`MAX_SIDE`].
pub fn image_size(width: Option<u32>, height: Option<u32>, camera: &Camera) -> Result<(u32, u32), String> {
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
        return Err(format!("image size {w}×{h} is larger than {MAX_SIDE} pixels on a side"));
    }
    Ok((w, h))
}

/// Refuses (a one-line message) an image whose buffers ([`BYTES_PER_PIXEL`]
/// each pixel, and [`BYTES_PER_PASS_CHANNEL`] for each of `pass_channels`
/// pass channels) plus each of `threads` rendering threads' scratch
/// ([`crate::scratch_bytes_per_thread`]) would not fit in `max_memory` bytes.
pub fn check_framebuffer(
    width: u32,
    height: u32,
    pass_channels: usize,
    threads: usize,
    max_memory: u64,
) -> Result<(), String> {
    let per_pixel = BYTES_PER_PIXEL + pass_channels as u64 * BYTES_PER_PASS_CHANNEL;
    let need = (width as u64 * height as u64).saturating_mul(per_pixel)
        + threads as u64 * crate::scratch_bytes_per_thread(pass_channels);
    if need > max_memory {
        return Err(format!(
            "a {width}×{height} image would need about {} of memory, more than the limit of {} (--max-memory)",
            strahl_scene::human_bytes(need),
            strahl_scene::human_bytes(max_memory)
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn framebuffer_limit() {
        let film = 100 * 100 * BYTES_PER_PIXEL;
        let per_thread = crate::scratch_bytes_per_thread(0);
        assert!(per_thread > 0 && per_thread < 1 << 20, "{per_thread}");
        assert!(check_framebuffer(100, 100, 0, 4, film + 4 * per_thread).is_ok());
        let e = check_framebuffer(100, 100, 0, 4, film + 4 * per_thread - 1).unwrap_err();
        assert!(e.contains("100×100") && e.contains("--max-memory"), "{e}");
        // Passes count: 15 channels do not fit where the beauty alone does.
        assert!(check_framebuffer(100, 100, 15, 4, film + 4 * per_thread).is_err());
        let with_passes = 100 * 100 * (BYTES_PER_PIXEL + 15 * BYTES_PER_PASS_CHANNEL);
        assert!(check_framebuffer(100, 100, 15, 4, with_passes + 4 * crate::scratch_bytes_per_thread(15)).is_ok());
    }
}
