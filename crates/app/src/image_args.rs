//! Flags that choose the image strahl computes (size, sampling, ambient,
//! background, texture decode), shared by `render` and `export`: an
//! exported scene is made for exactly the image `render` would make.
use glam::Vec3;
use strahl_scene::Camera;
use strahl_shade::{Pass, RenderOptions, RenderSettings, TextureDecode, Tile};

use crate::scene_args::words;
use crate::settings;

#[derive(clap::Args, Debug, Clone)]
pub struct ImageArgs {
    /// Image width in pixels (default 800, or from --height and the camera's aspectRatio).
    #[arg(long, value_name = "W", value_parser = clap::value_parser!(u32).range(1..=settings::MAX_SIDE as i64))]
    pub width: Option<u32>,

    /// Image height in pixels (default: width / the camera's aspectRatio, else width · 3/4).
    #[arg(long, value_name = "H", value_parser = clap::value_parser!(u32).range(1..=settings::MAX_SIDE as i64))]
    pub height: Option<u32>,

    /// Samples per pixel: 1 traces the pixel center; N > 1 averages N stratified, jittered samples.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=65_536))]
    pub spp: u32,

    /// Global ambient intensity, linear RGB, added to the lights' ambient.
    #[arg(long, value_name = "R,G,B", value_parser = settings::parse_color, default_value = "0,0,0")]
    pub ambient: Vec3,

    /// Color of rays that hit nothing, linear RGB.
    #[arg(long, value_name = "R,G,B", value_parser = settings::parse_color, default_value = "0,0,0")]
    pub background: Vec3,

    /// How base color texels are decoded: srgb (glTF's rule) or raw (value / 255).
    #[arg(long, default_value_t = TextureDecode::Srgb, value_parser = words(TextureDecode::CHOICES))]
    pub texture_decode: TextureDecode,
}

impl ImageArgs {
    /// The request's options from these flags and the rest of render's
    /// (checked by `RenderRequest::new`).
    pub fn render_options(
        &self,
        tile: Option<Tile>,
        passes: &[Pass],
        threads: usize,
        max_memory: u64,
    ) -> RenderOptions {
        RenderOptions {
            width: self.width,
            height: self.height,
            spp: self.spp,
            ambient: self.ambient,
            background: self.background,
            texture_decode: self.texture_decode,
            tile,
            passes: passes.to_vec(),
            threads,
            max_memory,
        }
    }

    /// The checked settings for `camera` (the image size rules of
    /// [`settings::image_size`]).
    pub fn render_settings(&self, camera: &Camera) -> anyhow::Result<RenderSettings> {
        let (width, height) = settings::image_size(self.width, self.height, camera)?;
        Ok(RenderSettings {
            width,
            height,
            spp: self.spp,
            ambient: self.ambient,
            background: self.background,
            texture_decode: self.texture_decode,
        })
    }
}
