//! Reading back an EXR as [`write_exr_with`](crate::write_exr_with) writes
//! it: one part, channels R, G, B, A of one type, and a data window that is
//! a full-width band of the display window (a whole image is one band),
//! through [`read_exr_file`](crate::read_exr_file).
use std::path::Path;

use crate::ExrPrecision;
use crate::read_exr::{ExrSampleType, read_exr_from};

/// An image or band read back: `width × height` pixels, rows
/// `first_row .. first_row + height` of a `width × display_height` image.
#[derive(Clone, Debug, PartialEq)]
pub struct ExrBandImage {
    pub width: u32,
    pub height: u32,
    pub display_height: u32,
    pub first_row: u32,
    /// Linear RGBA, row-major, the band's top row first.
    pub pixels: Vec<[f32; 4]>,
    /// The other channels (passes), grouped by the prefix before their
    /// last dot, sorted by name.
    pub layers: Vec<ExrBandLayer>,
    pub precision: ExrPrecision,
    /// The header's text attributes (name, value), sorted by name.
    pub text_attributes: Vec<(String, String)>,
}

/// A layer of channels `name.CHANNEL` read back: `channels` in the file's
/// (sorted) order, their values interleaved per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct ExrBandLayer {
    pub name: String,
    pub channels: Vec<String>,
    pub values: Vec<f32>,
}

impl ExrBandImage {
    /// The text attribute `name`, if the header has one.
    #[must_use]
    pub fn text_attribute(&self, name: &str) -> Option<&str> {
        self.text_attributes.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }
}

/// Reads `path`; an error says what is not as strahl writes it (the caller
/// adds the file name).
///
/// # Panics
///
/// Never: the beauty channels it looks up are checked to be there first.
pub fn read_exr_band(path: &Path) -> Result<ExrBandImage, Box<dyn std::error::Error + Send + Sync>> {
    let file = std::io::BufReader::new(std::fs::File::open(path)?);
    read_exr_band_from(file)
}

/// [`read_exr_band`] from a reader (the fuzz target reads bytes in memory).
pub fn read_exr_band_from(
    mut reader: impl std::io::Read + std::io::Seek + Send,
) -> Result<ExrBandImage, Box<dyn std::error::Error + Send + Sync>> {
    check_plausible(&mut reader)?;
    let file = read_exr_from(reader)?;
    let [layer] = file.parts.as_slice() else {
        return Err(format!("holds {} parts, not one", file.parts.len()).into());
    };
    let (display, data) = (file.display_window, layer.data_window);
    if data.x != display.x || data.width != display.width {
        return Err("its data window is not as wide as its display window".into());
    }
    let first_row = data.y - display.y;
    if first_row < 0 || first_row as usize + data.height > display.height {
        return Err("its data window reaches outside its display window".into());
    }

    let names: Vec<&str> = layer.channels.iter().map(|c| c.name.as_str()).collect();
    let beauty: Vec<&str> = names.iter().copied().filter(|n| !n.contains('.')).collect();
    if beauty != ["A", "B", "G", "R"] {
        return Err(format!("has channels {}, not R, G, B, A (and LAYER.CHANNEL passes)", names.join(", ")).into());
    }
    let planes: Vec<(&[f32], ExrPrecision)> = layer
        .channels
        .iter()
        .map(|c| match c.sample_type {
            ExrSampleType::Float => Ok((c.values.as_slice(), ExrPrecision::Float)),
            ExrSampleType::Half => Ok((c.values.as_slice(), ExrPrecision::Half)),
            ExrSampleType::Uint => Err(format!("channel {} holds integers, not floats", c.name)),
        })
        .collect::<Result<_, _>>()?;
    let precision = planes[0].1;
    if planes.iter().any(|(_, p)| *p != precision) {
        return Err("its channels mix half and full floats".into());
    }
    let plane = |name: &str| planes[names.iter().position(|n| *n == name).expect("checked above")].0;
    let [a, b, g, r] = [plane("A"), plane("B"), plane("G"), plane("R")];
    let pixels = (0..r.len()).map(|i| [r[i], g[i], b[i], a[i]]).collect();
    let mut layers: Vec<ExrBandLayer> = Vec::new();
    for name in &names {
        let Some((layer_name, channel)) = name.rsplit_once('.') else { continue };
        match layers.iter_mut().find(|l| l.name == layer_name) {
            Some(l) => l.channels.push(channel.to_string()),
            None => layers.push(ExrBandLayer {
                name: layer_name.to_string(),
                channels: vec![channel.to_string()],
                values: Vec::new(),
            }),
        }
    }
    for layer in &mut layers {
        let columns: Vec<&[f32]> = layer.channels.iter().map(|c| plane(&format!("{}.{c}", layer.name))).collect();
        layer.values = (0..r.len()).flat_map(|i| columns.iter().map(move |col| col[i])).collect();
    }
    layers.sort_by(|x, y| x.name.cmp(&y.name));

    let mut text_attributes = layer.text_attributes.clone();
    text_attributes.sort();
    Ok(ExrBandImage {
        width: u32::try_from(data.width)?,
        height: u32::try_from(data.height)?,
        display_height: u32::try_from(display.height)?,
        first_row: first_row as u32,
        pixels,
        layers,
        precision,
        text_attributes,
    })
}

/// How much larger than its file an EXR's pixels may decode to: deflate's
/// limit is about 1032 : 1 (RLE's, which strahl writes, 64 : 1).
const MAX_EXPANSION: u64 = 2048;

/// Refuses, from the header alone, a file whose header claims more pixels
/// than its bytes can hold (a fuzz finding: a 853-byte file asked for a
/// 6 GB allocation): every chunk has an 8-byte entry in the file's offset
/// table, and the samples cannot decode to more than [`MAX_EXPANSION`]
/// times the file. Leaves the reader at the start.
fn check_plausible(
    reader: &mut (impl std::io::Read + std::io::Seek),
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    use std::io::SeekFrom;
    let len = reader.seek(SeekFrom::End(0))?;
    reader.seek(SeekFrom::Start(0))?;
    let meta = exr::meta::MetaData::read_from_buffered(&mut *reader, false)?;
    reader.seek(SeekFrom::Start(0))?;
    for h in &meta.headers {
        let samples = (h.layer_size.width() as u64)
            .saturating_mul(h.layer_size.height() as u64)
            .saturating_mul(h.channels.list.len() as u64);
        let bytes = samples.saturating_mul(4);
        if (h.chunk_count as u64).saturating_mul(8) > len || bytes > len.max(1 << 16).saturating_mul(MAX_EXPANSION) {
            return Err(format!(
                "its header claims {}×{} pixels in {} channel(s), more than its {len} bytes can hold",
                h.layer_size.width(),
                h.layer_size.height(),
                h.channels.list.len()
            )
            .into());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ExrBand, ExrOptions, write_exr, write_exr_with};

    #[test]
    fn a_band_reads_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("band.exr");
        let pixels: Vec<[f32; 4]> = (0..6).map(|i| [i as f32 * 0.1, -1.0, 1e-40, 0.5]).collect();
        let options = ExrOptions {
            precision: ExrPrecision::Float,
            band: Some(ExrBand { display_height: 7, first_row: 4 }),
            text_attributes: vec![("strahlSettings".into(), "{\"spp\":4,\"scene\":\"süß.gltf\"}".into())],
        };
        write_exr_with(&path, 2, 3, &pixels, &options).unwrap();
        let band = read_exr_band(&path).unwrap();
        assert_eq!((band.width, band.height, band.display_height, band.first_row), (2, 3, 7, 4));
        assert_eq!(band.pixels, pixels);
        assert_eq!(band.precision, ExrPrecision::Float);
        assert_eq!(band.text_attribute("strahlSettings"), Some("{\"spp\":4,\"scene\":\"süß.gltf\"}"));
    }

    #[test]
    fn half_and_whole_images_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("half.exr");
        write_exr(&path, 1, 2, &[[0.5, 0.25, 2.0, 1.0], [0.0, 1.0, 0.0, 0.0]], ExrPrecision::Half).unwrap();
        let image = read_exr_band(&path).unwrap();
        assert_eq!((image.height, image.display_height, image.first_row), (2, 2, 0));
        assert_eq!(image.precision, ExrPrecision::Half);
        assert_eq!(image.pixels[0], [0.5, 0.25, 2.0, 1.0]);
        assert!(image.text_attributes.is_empty());
    }

    #[test]
    fn a_file_that_is_not_exr_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.exr");
        std::fs::write(&path, b"not an exr").unwrap();
        assert!(read_exr_band(&path).is_err());
    }

    #[test]
    fn layers_read_back_beside_the_beauty() {
        use crate::{ExrLayer, write_exr_layers};
        let dir = tempfile::tempdir().unwrap();
        let pixels = [[1.0, 2.0, 3.0, 1.0], [4.0, 5.0, 6.0, 0.5]];
        let diffuse = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        let depth = [7.0, 8.0];
        let layers = [
            ExrLayer { name: "diffuse", channels: &["R", "G", "B"], values: &diffuse },
            ExrLayer { name: "depth", channels: &["Z"], values: &depth },
        ];
        for precision in [ExrPrecision::Float, ExrPrecision::Half] {
            let path = dir.path().join("layers.exr");
            let options = ExrOptions { precision, ..ExrOptions::default() };
            write_exr_layers(&path, 2, 1, &pixels, &layers, &options).unwrap();
            let image = read_exr_band(&path).unwrap();
            assert_eq!(image.pixels, pixels);
            let names: Vec<&str> = image.layers.iter().map(|l| l.name.as_str()).collect();
            assert_eq!(names, ["depth", "diffuse"]);
            assert_eq!(image.layers[0].values, depth);
            // The file stores channels sorted: B, G, R.
            assert_eq!(image.layers[1].channels, ["B", "G", "R"]);
            let back: Vec<f32> = image.layers[1].values.clone();
            let expect: Vec<f32> = [0.3f32, 0.2, 0.1, 0.6, 0.5, 0.4]
                .iter()
                .map(|&v| if precision == ExrPrecision::Half { half::f16::from_f32(v).to_f32() } else { v })
                .collect();
            assert_eq!(back, expect);
        }
        let bad = [ExrLayer { name: "depth", channels: &["Z"], values: &[1.0] }];
        let e = write_exr_layers(&dir.path().join("bad.exr"), 2, 1, &pixels, &bad, &ExrOptions::default());
        assert!(e.unwrap_err().to_string().contains("layer depth"));
    }

    #[test]
    fn no_layers_is_the_plain_file() {
        use crate::write_exr_layers;
        let dir = tempfile::tempdir().unwrap();
        let pixels = [[1.0, 2.0, 3.0, 1.0], [4.0, 5.0, 6.0, 0.5]];
        let (a, b) = (dir.path().join("a.exr"), dir.path().join("b.exr"));
        write_exr_with(&a, 2, 1, &pixels, &ExrOptions::default()).unwrap();
        write_exr_layers(&b, 2, 1, &pixels, &[], &ExrOptions::default()).unwrap();
        assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    }
}
