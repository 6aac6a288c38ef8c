//! Reading any EXR file (every part, channel and text attribute, samples as
//! `f32`): the one EXR reader, under [`read_exr_band`](crate::read_exr_band)
//! (strahl's own files) and compare's layer choice (anyone's files).
use std::path::Path;

use exr::prelude::{AttributeValue, FlatSamples, ReadChannels, ReadLayers};

/// An EXR file's parts, at their largest resolution level.
#[derive(Clone, Debug, PartialEq)]
pub struct ExrFile {
    pub display_window: ExrWindow,
    pub parts: Vec<ExrPart>,
}

/// A rectangle of pixels in the file's coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExrWindow {
    pub x: i32,
    pub y: i32,
    pub width: usize,
    pub height: usize,
}

/// One part (layer) of an EXR file.
#[derive(Clone, Debug, PartialEq)]
pub struct ExrPart {
    /// The part's `name` attribute, if it has one.
    pub name: Option<String>,
    pub data_window: ExrWindow,
    /// In the file's order (sorted by name).
    pub channels: Vec<ExrChannel>,
    /// The text attributes of the file's header and of this part's
    /// (name, value), in the file's order.
    pub text_attributes: Vec<(String, String)>,
}

/// One channel: its samples, row-major, as `f32` whatever their type.
#[derive(Clone, Debug, PartialEq)]
pub struct ExrChannel {
    pub name: String,
    /// (x, y) subsampling; (1, 1) for one sample per pixel.
    pub sampling: (usize, usize),
    pub sample_type: ExrSampleType,
    pub values: Vec<f32>,
}

/// How a channel's samples are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExrSampleType {
    Half,
    Float,
    Uint,
}

impl ExrSampleType {
    /// "half", "float" or "uint".
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ExrSampleType::Half => "half",
            ExrSampleType::Float => "float",
            ExrSampleType::Uint => "uint",
        }
    }
}

/// Reads every part of `path` (no deep data), at its largest resolution
/// level.
pub fn read_exr_file(path: &Path) -> Result<ExrFile, exr::error::Error> {
    read_exr_from(std::io::BufReader::new(std::fs::File::open(path)?))
}

/// [`read_exr_file`] from a reader (the band reader's fuzz target reads
/// bytes in memory).
pub fn read_exr_from(reader: impl std::io::Read + std::io::Seek + Send) -> Result<ExrFile, exr::error::Error> {
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_buffered(reader)?;
    let text = |attributes: &exr::meta::attribute::Text, value: &AttributeValue| match value {
        AttributeValue::Text(t) => Some((attributes.to_string(), String::from_utf8_lossy(t.bytes()).into_owned())),
        _ => None,
    };
    let header_text: Vec<(String, String)> =
        image.attributes.other.iter().filter_map(|(name, value)| text(name, value)).collect();
    let display = image.attributes.display_window;
    let parts = image
        .layer_data
        .into_iter()
        .map(|layer| ExrPart {
            name: layer.attributes.layer_name.as_ref().map(|t| t.to_string()),
            data_window: ExrWindow {
                x: layer.attributes.layer_position.x(),
                y: layer.attributes.layer_position.y(),
                width: layer.size.width(),
                height: layer.size.height(),
            },
            text_attributes: header_text
                .iter()
                .cloned()
                .chain(layer.attributes.other.iter().filter_map(|(name, value)| text(name, value)))
                .collect(),
            channels: layer
                .channel_data
                .list
                .into_iter()
                .map(|c| {
                    let (sample_type, values) = match c.sample_data {
                        FlatSamples::F16(v) => (ExrSampleType::Half, v.iter().map(|h| h.to_f32()).collect()),
                        FlatSamples::F32(v) => (ExrSampleType::Float, v),
                        FlatSamples::U32(v) => (ExrSampleType::Uint, v.iter().map(|&u| u as f32).collect()),
                    };
                    ExrChannel { name: c.name.to_string(), sampling: (c.sampling.0, c.sampling.1), sample_type, values }
                })
                .collect(),
        })
        .collect();
    Ok(ExrFile {
        display_window: ExrWindow {
            x: display.position.x(),
            y: display.position.y(),
            width: display.size.width(),
            height: display.size.height(),
        },
        parts,
    })
}
