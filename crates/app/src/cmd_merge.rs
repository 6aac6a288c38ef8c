//! `strahl merge BAND.exr … -o OUT.exr`: joins the bands of `render --tile`
//! into the whole image (contract, Tiles). The bands must be of one image,
//! rendered with the same settings, and cover it exactly once; the result
//! is the single render's file, bit for bit.
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, anyhow, bail};
use strahl_image::{ExrBandImage, ExrLayer, ExrOptions, read_exr_band};

use crate::interrupt::TempFile;
use crate::output::OutputFormat;
use crate::settings::{self, usage};
use strahl_shade::{SETTINGS_ATTRIBUTE, record_differences as differences};

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The bands written by `strahl render --tile K/N ... -o BAND.exr`, in any order.
    #[arg(value_name = "BAND.exr", required = true)]
    pub bands: Vec<PathBuf>,

    /// The whole image (.exr).
    #[arg(short = 'o', long = "output", value_name = "OUT.exr", required = true)]
    pub output: PathBuf,
}

/// A band as read, with its file and its settings record.
struct Band {
    path: PathBuf,
    image: ExrBandImage,
    settings: String,
}

impl Band {
    fn name(&self) -> String {
        self.path.display().to_string()
    }
}

pub fn run(args: &MergeArgs) -> anyhow::Result<ExitCode> {
    let [output] = settings::check_outputs(std::slice::from_ref(&args.output))?.try_into().expect("one output");
    if output.format != OutputFormat::Exr {
        return Err(usage(format!("{}: merge writes EXR only (the extension must be .exr)", output.path.display())));
    }
    crate::interrupt::install();
    let mut bands = Vec::with_capacity(args.bands.len());
    for path in &args.bands {
        let image = read_exr_band(path).map_err(|e| anyhow!("{}: not a band strahl can merge: {e}", path.display()))?;
        let settings = image
            .text_attribute(SETTINGS_ATTRIBUTE)
            .ok_or_else(|| {
                anyhow!(
                    "{}: its header has no {SETTINGS_ATTRIBUTE} attribute (not written by strahl render)",
                    path.display()
                )
            })?
            .to_string();
        bands.push(Band { path: path.clone(), image, settings });
    }
    check_same_image(&bands)?;
    bands.sort_by_key(|b| b.image.first_row);
    check_cover(&bands)?;

    let first = &bands[0].image;
    let (width, height) = (first.width, first.display_height);
    let pixels: Vec<[f32; 4]> = bands.iter().flat_map(|b| b.image.pixels.iter().copied()).collect();
    let options = ExrOptions {
        precision: first.precision,
        band: None,
        text_attributes: vec![(SETTINGS_ATTRIBUTE.to_string(), bands[0].settings.clone())],
    };
    // The passes, band after band (the same layers in every band: checked).
    let layers: Vec<(String, Vec<&str>, Vec<f32>)> = first
        .layers
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let values = bands.iter().flat_map(|b| b.image.layers[k].values.iter().copied()).collect();
            (l.name.clone(), l.channels.iter().map(String::as_str).collect(), values)
        })
        .collect();
    let exr_layers: Vec<ExrLayer> =
        layers.iter().map(|(name, channels, values)| ExrLayer { name, channels, values }).collect();
    let temp = TempFile::beside(&output.path);
    strahl_image::write_exr_layers(temp.path(), width, height, &pixels, &exr_layers, &options)
        .map_err(|e| anyhow!("{e}"))
        .and_then(|()| temp.persist().context("cannot move the finished file into place"))
        .with_context(|| format!("{}: cannot write the image", output.path.display()))?;
    Ok(ExitCode::SUCCESS)
}

/// Every band is of an image of the first band's size, precision and settings.
fn check_same_image(bands: &[Band]) -> anyhow::Result<()> {
    let first = &bands[0];
    let (w, h) = (first.image.width, first.image.display_height);
    for band in &bands[1..] {
        let (bw, bh) = (band.image.width, band.image.display_height);
        if (bw, bh) != (w, h) {
            bail!("{} is a band of a {w}×{h} image, {} of a {bw}×{bh} image", first.name(), band.name());
        }
        let differ = differences(&first.settings, &band.settings);
        if !differ.is_empty() {
            bail!("{} and {} were rendered with different settings: {}", first.name(), band.name(), differ.join("; "));
        }
        if band.image.precision != first.image.precision {
            bail!("{} and {} store different float precisions", first.name(), band.name());
        }
        let layout = |b: &Band| -> Vec<(String, Vec<String>)> {
            b.image.layers.iter().map(|l| (l.name.clone(), l.channels.clone())).collect()
        };
        if layout(band) != layout(first) {
            let names = |b: &Band| b.image.layers.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", ");
            bail!(
                "{} and {} hold different passes: [{}] and [{}]",
                first.name(),
                band.name(),
                names(first),
                names(band)
            );
        }
    }
    Ok(())
}

/// Sorted by first row, the bands cover rows 0..height exactly once.
fn check_cover(bands: &[Band]) -> anyhow::Result<()> {
    let height = bands[0].image.display_height;
    let mut next = 0u32;
    let mut previous: Option<&Band> = None;
    for band in bands {
        let (start, end) = (band.image.first_row, band.image.first_row + band.image.height);
        if start > next {
            let where_ = match previous {
                Some(p) => format!("between {} and {}", p.name(), band.name()),
                None => format!("above {}", band.name()),
            };
            bail!("{}: no band holds them ({where_})", rows_text(next, start));
        }
        if start < next {
            let p = previous.expect("a band before this one ends past its start");
            bail!("{} and {} both hold {}", p.name(), band.name(), rows_text(start, next.min(end)));
        }
        next = end;
        previous = Some(band);
    }
    if next < height {
        let last = previous.expect("at least one band");
        bail!(
            "{}: no band holds them (below {}; the image is {height} rows high)",
            rows_text(next, height),
            last.name()
        );
    }
    Ok(())
}

/// "row 5" or "rows 5–9" for rows start..end.
fn rows_text(start: u32, end: u32) -> String {
    if end - start == 1 { format!("row {start}") } else { format!("rows {start}–{}", end - 1) }
}
