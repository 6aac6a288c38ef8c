//! Writing a film to EXR and PNG (encoded by strahl-image), each through a
//! temporary file and a rename so that a failed or interrupted write leaves nothing behind.
use std::path::PathBuf;

use anyhow::Context;
use strahl_image::{ExrBand, ExrLayer, ExrOptions, ExrPrecision};
use strahl_shade::Film;

use crate::interrupt::TempFile;
use crate::settings::WriteOptions;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    Exr,
    Png,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Output {
    pub path: PathBuf,
    pub format: OutputFormat,
}

/// What an EXR header says beyond the pixels: the band the film is of the
/// whole image (`None`: the film is the whole image), and text attributes.
#[derive(Clone, Debug, Default)]
pub struct ExrHeader {
    pub band: Option<ExrBand>,
    pub text_attributes: Vec<(String, String)>,
}

/// Writes `film` to `output`, with `exr` in the header where it is an EXR;
/// an EXR carries the film's passes, a PNG the beauty only.
pub fn write(film: &Film, output: &Output, options: &WriteOptions, exr: &ExrHeader) -> anyhow::Result<()> {
    let temp = TempFile::beside(&output.path);
    let (w, h, pixels) = (film.width, film.height, &film.pixels[..]);
    match output.format {
        OutputFormat::Exr => {
            let precision = if options.half { ExrPrecision::Half } else { ExrPrecision::Float };
            let exr_options = ExrOptions { precision, band: exr.band, text_attributes: exr.text_attributes.clone() };
            let layers: Vec<ExrLayer> = film
                .passes
                .iter()
                .map(|p| ExrLayer { name: &p.name, channels: p.channels, values: &p.values })
                .collect();
            strahl_image::write_exr_layers(temp.path(), w, h, pixels, &layers, &exr_options)
        }
        OutputFormat::Png => strahl_image::write_png(temp.path(), w, h, pixels, options.png_transform),
    }
    // The message alone: its source is the same I/O error, said again.
    .map_err(|e| anyhow::anyhow!("{e}"))
    .and_then(|()| temp.persist().context("cannot move the finished file into place"))
    .with_context(|| format!("{}: cannot write the image", output.path.display()))
}
