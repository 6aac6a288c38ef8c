//! EXR input: every part (layer) and every dotted channel prefix (Blender's
//! `ViewLayer.Combined.R`, Mitsuba's AOVs) is a candidate layer; one is chosen.

use std::path::Path;

use strahl_image::{ExrChannel, ExrFile};

use crate::read::{ReadOptions, SourceFormat, SourceInfo};
use crate::{CompareError, LinearImage};

/// The channels of one part that share a prefix.
struct Group<'a> {
    /// Part name and channel prefix joined by '.', "" for an unnamed default layer.
    name: String,
    /// True when the prefix is empty and the file has a single part.
    is_default: bool,
    size: (usize, usize),
    /// (last dotted component of the channel name, channel)
    channels: Vec<(String, &'a ExrChannel)>,
}

impl Group<'_> {
    fn find(&self, base: &str) -> Option<&ExrChannel> {
        // Exact case first: a file could hold both "r" and "R".
        self.channels
            .iter()
            .find(|(b, _)| b == base)
            .or_else(|| self.channels.iter().find(|(b, _)| b.eq_ignore_ascii_case(base)))
            .map(|(_, c)| *c)
    }

    fn has_rgb(&self) -> bool {
        self.find("R").is_some() && self.find("G").is_some() && self.find("B").is_some()
    }

    fn has_y_only(&self) -> bool {
        !self.has_rgb() && self.find("Y").is_some()
    }

    fn display_name(&self) -> String {
        if self.name.is_empty() { "(default)".to_string() } else { self.name.clone() }
    }
}

pub(crate) fn read_exr(path: &Path, options: &ReadOptions) -> Result<(LinearImage, SourceInfo), CompareError> {
    let file: ExrFile =
        strahl_image::read_exr_file(path).map_err(|source| CompareError::Exr { path: path.to_path_buf(), source })?;

    let single_part = file.parts.len() == 1;
    let mut groups: Vec<Group> = Vec::new();
    for layer in &file.parts {
        let part_name = layer.name.clone().unwrap_or_default();
        for channel in &layer.channels {
            let full = channel.name.clone();
            let (prefix, base) = match full.rfind('.') {
                Some(i) => (full[..i].to_string(), full[i + 1..].to_string()),
                None => (String::new(), full.clone()),
            };
            let name = [part_name.as_str(), prefix.as_str()]
                .iter()
                .filter(|s| !s.is_empty())
                .copied()
                .collect::<Vec<_>>()
                .join(".");
            let is_default = prefix.is_empty() && single_part;
            let size = (layer.data_window.width, layer.data_window.height);
            match groups.iter_mut().find(|g| g.name == name && g.size == size && g.is_default == is_default) {
                Some(g) => g.channels.push((base, channel)),
                None => groups.push(Group { name, is_default, size, channels: vec![(base, channel)] }),
            }
        }
    }

    let colour_layers: Vec<String> =
        groups.iter().filter(|g| g.has_rgb() || g.has_y_only()).map(Group::display_name).collect();
    let chosen = choose_group(path, &groups, options, &colour_layers)?;
    let group = &groups[chosen];
    let (image, channels) = extract(path, group)?;
    let info = SourceInfo {
        format: SourceFormat::Exr,
        layer: if group.name.is_empty() { None } else { Some(group.name.clone()) },
        channels,
        layers: colour_layers,
    };
    Ok((image, info))
}

/// Index of the group to use; see `read_image_with` for the rule.
fn choose_group(
    path: &Path,
    groups: &[Group],
    options: &ReadOptions,
    colour_layers: &[String],
) -> Result<usize, CompareError> {
    if let Some(wanted) = &options.layer {
        let by_name = |exact: bool| {
            groups.iter().position(|g| {
                let n = g.display_name();
                if exact { n == *wanted || g.name == *wanted } else { n.eq_ignore_ascii_case(wanted) }
            })
        };
        return by_name(true).or_else(|| by_name(false)).ok_or_else(|| CompareError::NoSuchLayer {
            path: path.to_path_buf(),
            layer: wanted.clone(),
            available: colour_layers.to_vec(),
        });
    }

    let usable = |g: &Group| g.has_rgb() || g.has_y_only();
    if let Some(i) = groups.iter().position(|g| g.is_default && usable(g)) {
        return Ok(i);
    }
    let beauty: Vec<usize> = (0..groups.len())
        .filter(|&i| {
            usable(&groups[i])
                && groups[i]
                    .name
                    .split('.')
                    .any(|part| part.eq_ignore_ascii_case("beauty") || part.eq_ignore_ascii_case("combined"))
        })
        .collect();
    match beauty.len() {
        1 => return Ok(beauty[0]),
        0 => {}
        _ => {
            return Err(CompareError::AmbiguousLayers {
                path: path.to_path_buf(),
                layers: beauty.iter().map(|&i| groups[i].display_name()).collect(),
            });
        }
    }
    if let Some(i) = groups.iter().position(Group::has_rgb) {
        return Ok(i);
    }
    let grey: Vec<usize> = (0..groups.len()).filter(|&i| groups[i].has_y_only()).collect();
    match grey.len() {
        1 => Ok(grey[0]),
        0 => {
            let all: Vec<String> = groups
                .iter()
                .flat_map(|g| {
                    g.channels.iter().map(
                        move |(b, _)| {
                            if g.name.is_empty() { b.clone() } else { format!("{}.{b}", g.name) }
                        },
                    )
                })
                .collect();
            Err(CompareError::MissingChannels {
                path: path.to_path_buf(),
                what: format!("no layer has R, G and B (or Y) channels; channels: {}", all.join(", ")),
            })
        }
        _ => Err(CompareError::AmbiguousLayers {
            path: path.to_path_buf(),
            layers: grey.iter().map(|&i| groups[i].display_name()).collect(),
        }),
    }
}

/// The pixels of a group, and the channel descriptions for [`SourceInfo`].
fn extract(path: &Path, group: &Group) -> Result<(LinearImage, Vec<String>), CompareError> {
    let (width, height) = group.size;
    let n = width * height;
    let mut described = Vec::new();
    let mut take = |base: &str| -> Result<Option<Vec<f32>>, CompareError> {
        let Some(channel) = group.find(base) else {
            return Ok(None);
        };
        if channel.sampling.0 != 1 || channel.sampling.1 != 1 {
            return Err(CompareError::Unsupported {
                path: path.to_path_buf(),
                what: format!("channel {} is subsampled ({}x{})", channel.name, channel.sampling.0, channel.sampling.1),
            });
        }
        let (values, kind): (Vec<f32>, &str) = (channel.values.clone(), channel.sample_type.name());
        if values.len() != n {
            return Err(CompareError::Unsupported {
                path: path.to_path_buf(),
                what: format!("channel {} holds {} samples for {width}x{height} pixels", channel.name, values.len()),
            });
        }
        described.push(format!("{}:{kind}", channel.name));
        Ok(Some(values))
    };

    let rgb: Vec<[f32; 3]> = if group.has_rgb() {
        let r = take("R")?.unwrap_or_default();
        let g = take("G")?.unwrap_or_default();
        let b = take("B")?.unwrap_or_default();
        (0..n).map(|i| [r[i], g[i], b[i]]).collect()
    } else if let Some(y) = take("Y")? {
        y.iter().map(|&v| [v, v, v]).collect()
    } else {
        let present: Vec<&str> = group.channels.iter().map(|(b, _)| b.as_str()).collect();
        return Err(CompareError::MissingChannels {
            path: path.to_path_buf(),
            what: format!(
                "layer {} has channels {} but not all of R, G, B (nor Y)",
                group.display_name(),
                present.join(", ")
            ),
        });
    };
    let alpha = take("A")?;
    Ok((LinearImage { width, height, rgb, alpha }, described))
}
