//! A render request, checked once: what the CLI's flags and Python's
//! keyword arguments both become before anything is allocated.
use std::ops::Range;

use glam::Vec3;

use crate::image_size::{check_framebuffer, image_size};
use crate::passes::{Pass, PassLayout};
use strahl_scene::Scene;

use crate::{RenderSettings, TextureDecode, check_color};

/// Largest samples-per-pixel count accepted.
pub const MAX_SPP: u32 = 65_536;

/// Band `index` of `count` equal bands of rows, top first (contract,
/// Tiles): rows ⌊K·H/N⌋ to ⌊(K+1)·H/N⌋ − 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub index: u32,
    pub count: u32,
}

impl std::fmt::Display for Tile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Tile {
    type Err = String;

    /// "K/N" with 0 ≤ K < N.
    fn from_str(s: &str) -> Result<Tile, String> {
        let (k, n) = s.split_once('/').ok_or_else(|| format!("expected K/N (e.g. 3/8), got {s:?}"))?;
        let number = |part: &str| {
            part.trim().parse::<u32>().map_err(|_| format!("{part:?} is not a whole number ≥ 0 (expected K/N)"))
        };
        let (index, count) = (number(k)?, number(n)?);
        if count == 0 {
            return Err("N must be at least 1 (K/N with 0 ≤ K < N)".to_string());
        }
        if index >= count {
            return Err(format!("K must be less than N (K/N with 0 ≤ K < N, got {index}/{count})"));
        }
        Ok(Tile { index, count })
    }
}

impl Tile {
    /// The rows of band K in an image `height` rows high; may be empty
    /// when N > height.
    #[must_use]
    pub fn rows(self, height: u32) -> Range<u32> {
        let edge = |k: u32| (k as u64 * height as u64 / self.count as u64) as u32;
        edge(self.index)..edge(self.index + 1)
    }
}

/// What a caller asks for, not yet checked: flags or keyword arguments as
/// given. [`RenderRequest::new`] checks it against a prepared scene.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width and height in pixels; `None`: from the other side and
    /// the camera's aspect ratio, else 800 wide and 4:3.
    pub width: Option<u32>,
    pub height: Option<u32>,
    /// Samples per pixel, 1 ..= [`MAX_SPP`].
    pub spp: u32,
    /// Global ambient intensity and background, linear RGB, finite, ≥ 0.
    pub ambient: Vec3,
    pub background: Vec3,
    pub texture_decode: TextureDecode,
    /// Only this band of rows (`None`: the whole image).
    pub tile: Option<Tile>,
    /// The passes to compute beside the beauty, any order.
    pub passes: Vec<Pass>,
    /// How many threads will render (each holds its scratch).
    pub threads: usize,
    /// Bytes the image buffers may take at most.
    pub max_memory: u64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: None,
            height: None,
            spp: 1,
            ambient: Vec3::ZERO,
            background: Vec3::ZERO,
            texture_decode: TextureDecode::Srgb,
            tile: None,
            passes: Vec::new(),
            threads: 1,
            max_memory: u64::MAX,
        }
    }
}

impl RenderOptions {
    /// Options for exactly `settings`' image (both sides given).
    #[must_use]
    pub fn from_settings(settings: &RenderSettings) -> RenderOptions {
        RenderOptions {
            width: Some(settings.width),
            height: Some(settings.height),
            spp: settings.spp,
            ambient: settings.ambient,
            background: settings.background,
            texture_decode: settings.texture_decode,
            ..RenderOptions::default()
        }
    }
}

/// Why a request was refused. Both say, in one line, what was asked and
/// what is wrong (naming the flag, as `--spp`, `--tile`, `--aov`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RequestError {
    /// A value out of range or a combination that cannot be rendered.
    Invalid(String),
    /// The image would need more memory than allowed.
    TooLarge(String),
}

impl std::fmt::Display for RequestError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RequestError::Invalid(m) | RequestError::TooLarge(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for RequestError {}

/// A checked request for one image of a prepared scene: every field is
/// within range, the band has rows, and the buffers fit the memory limit.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderRequest {
    settings: RenderSettings,
    tile: Option<Tile>,
    rows: Range<u32>,
    passes: Vec<Pass>,
    layout: PassLayout,
}

impl RenderRequest {
    /// Checks `options` for `scene` (its camera gives the aspect ratio, its
    /// lights the `lights` layers), before anything is built or allocated;
    /// the request then renders that scene's [`crate::Prepared`] (or the
    /// next frame's, with the same camera and lights).
    pub fn new(scene: &Scene, options: &RenderOptions) -> Result<RenderRequest, RequestError> {
        let invalid = |m: String| RequestError::Invalid(m);
        if !(1..=MAX_SPP).contains(&options.spp) {
            return Err(invalid(format!("--spp must be in 1..={MAX_SPP}, not {}", options.spp)));
        }
        for (name, side) in [("--width", options.width), ("--height", options.height)] {
            if side == Some(0) {
                return Err(invalid(format!("{name} must be at least 1")));
            }
        }
        check_color(options.ambient.to_array()).map_err(|e| invalid(format!("--ambient: {e}")))?;
        check_color(options.background.to_array()).map_err(|e| invalid(format!("--background: {e}")))?;
        let (width, height) = image_size(options.width, options.height, scene.active_camera()).map_err(invalid)?;
        let rows = match options.tile {
            None => 0..height,
            Some(tile) => {
                let rows = tile.rows(height);
                if rows.is_empty() {
                    return Err(invalid(format!(
                        "--tile {tile}: the image is {height} rows high, so band {} has no rows (use at most {height} tiles)",
                        tile.index
                    )));
                }
                rows
            }
        };
        let mut passes = options.passes.clone();
        passes.sort();
        if let Some(w) = passes.windows(2).find(|w| w[0] == w[1]) {
            return Err(invalid(format!("--aov: the pass {:?} is given twice", w[0].name())));
        }
        let layout = PassLayout::new(&passes, scene.lights().len());
        if passes.contains(&Pass::Uv) && !scene.keeps_texcoord0() {
            return Err(invalid(
                "--aov uv: the scene was loaded without its TEXCOORD_0 (LoadOptions::texcoord0)".to_string(),
            ));
        }
        check_framebuffer(width, rows.len() as u32, layout.channel_count(), options.threads.max(1), options.max_memory)
            .map_err(RequestError::TooLarge)?;
        let settings = RenderSettings {
            width,
            height,
            spp: options.spp,
            ambient: options.ambient,
            background: options.background,
            texture_decode: options.texture_decode,
        };
        Ok(RenderRequest { settings, tile: options.tile, rows, passes, layout })
    }

    /// The image: its whole size, sampling and colors.
    #[must_use]
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The rows rendered (all of them without a tile).
    #[must_use]
    pub fn rows(&self) -> Range<u32> {
        self.rows.clone()
    }

    #[must_use]
    pub fn tile(&self) -> Option<Tile> {
        self.tile
    }

    /// The passes asked for, in layer order.
    #[must_use]
    pub fn passes(&self) -> &[Pass] {
        &self.passes
    }

    /// The passes' layers (the `lights` pass expanded per light).
    #[must_use]
    pub fn pass_layout(&self) -> &PassLayout {
        &self.layout
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_parse() {
        assert_eq!("3/8".parse(), Ok(Tile { index: 3, count: 8 }));
        assert_eq!("0/1".parse(), Ok(Tile { index: 0, count: 1 }));
        for bad in ["8/8", "9/8", "0/0", "3", "a/8", "3/b", "-1/8", "3/8/2", ""] {
            assert!(bad.parse::<Tile>().is_err(), "{bad} accepted");
        }
    }

    #[test]
    fn bands_cover_every_row_once() {
        for (height, count) in [(48, 8), (17, 5), (7, 7), (1000, 3), (65_535, 977)] {
            let mut next = 0;
            for index in 0..count {
                let rows = Tile { index, count }.rows(height);
                assert_eq!(rows.start, next, "{index}/{count} of {height}");
                assert!(!rows.is_empty());
                next = rows.end;
            }
            assert_eq!(next, height);
        }
        assert_eq!(Tile { index: 2, count: 5 }.rows(17), 6..10);
    }
}
