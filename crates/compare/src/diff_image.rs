//! The false-colour error image: per pixel the largest |TEST − REFERENCE| over
//! R, G, B on a logarithmic scale of four decades, with a labelled colour bar
//! below the image.

use std::path::Path;

use image::ImageEncoder;

use crate::glyphs::{draw_text, text_height, text_width};
use crate::linear::{check_same_size, max_channel_diff};
use crate::write::write_atomically;
use crate::{CompareError, LinearImage};

/// How the error image is drawn.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DiffOptions {
    /// Exposure in stops, as in an image viewer: the scale's top (brightest
    /// colour) is an error of 2^−EV; 0 puts it at 1.0, display white.
    pub exposure: f32,
    /// Pixels drawn grey because the comparison left them out (`--ignore-edges`).
    pub ignored: Option<Vec<bool>>,
}

impl DiffOptions {
    /// The error image of a comparison made with `options` against
    /// `reference`: its exposure (0 without one), and the edge band it left
    /// out greyed (`--diff` and `strahl.compare(diff=...)`, and the report).
    #[must_use]
    pub fn for_comparison(reference: &LinearImage, options: &crate::CompareOptions) -> DiffOptions {
        DiffOptions {
            exposure: options.exposure.unwrap_or(0.0),
            ignored: (options.ignore_edges > 0).then(|| crate::edge_band(reference, options.ignore_edges)),
        }
    }
}

/// Decades the colour scale spans below its top.
pub const DECADES: f32 = 4.0;

/// An 8-bit sRGB image, row-major, 3 bytes per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Rgb8Image {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u8>,
}

impl Rgb8Image {
    fn new(width: usize, height: usize, fill: [u8; 3]) -> Self {
        Rgb8Image { width, height, data: fill.iter().copied().cycle().take(width * height * 3).collect() }
    }

    fn set(&mut self, x: usize, y: usize, c: [u8; 3]) {
        if x < self.width && y < self.height {
            let i = 3 * (y * self.width + x);
            self.data[i..i + 3].copy_from_slice(&c);
        }
    }

    /// The colour at (x, y).
    #[must_use]
    pub fn get(&self, x: usize, y: usize) -> [u8; 3] {
        let i = 3 * (y * self.width + x);
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }
}

/// Colour of a NaN error (either image NaN there).
pub const NAN_COLOUR: [u8; 3] = [0, 255, 255];
/// Colour of a pixel left out of the comparison.
pub const IGNORED_COLOUR: [u8; 3] = [72, 72, 72];
const BACKGROUND: [u8; 3] = [24, 24, 24];
const TEXT: [u8; 3] = [230, 230, 230];

/// Writes the error image (see the module doc) as PNG, via a temporary file.
pub fn write_diff_png(test: &LinearImage, reference: &LinearImage, path: &Path) -> Result<(), CompareError> {
    write_diff_png_with(test, reference, path, &DiffOptions::default())
}

/// [`write_diff_png`] with an exposure and a mask of ignored pixels.
pub fn write_diff_png_with(
    test: &LinearImage,
    reference: &LinearImage,
    path: &Path,
    options: &DiffOptions,
) -> Result<(), CompareError> {
    let img = diff_image(test, reference, options)?;
    write_atomically(path, |w| {
        image::codecs::png::PngEncoder::new(w)
            .write_image(&img.data, img.width as u32, img.height as u32, image::ExtendedColorType::Rgb8)
            .map_err(|source| CompareError::Image { path: path.to_path_buf(), action: "encode the PNG", source })
    })
}

/// The error image in memory: the image area on top (same size as the inputs),
/// the colour bar below it.
pub fn diff_image(
    test: &LinearImage,
    reference: &LinearImage,
    options: &DiffOptions,
) -> Result<Rgb8Image, CompareError> {
    check_same_size(test, reference, "test", "reference")?;
    let (w, h) = (test.width, test.height);
    let top = (-options.exposure).exp2().log10(); // log10 of the error shown brightest
    let bottom = top - DECADES;

    let scale = if w >= 480 { 2 } else { 1 };
    let canvas_w = w.max(160 * scale);
    let bar_h = 10 * scale;
    let (gap, tick) = (4 * scale, 3 * scale);
    let canvas_h = h + gap + bar_h + tick + 1 + text_height(scale) + gap;
    let mut out = Rgb8Image::new(canvas_w, canvas_h, BACKGROUND);

    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let colour = if options.ignored.as_ref().is_some_and(|m| m[i]) {
                IGNORED_COLOUR
            } else {
                let e = max_channel_diff(test.rgb[i], reference.rgb[i]);
                if e.is_nan() { NAN_COLOUR } else { colour_map(position(e, bottom)) }
            };
            out.set(x, y, colour);
        }
    }

    // The bar runs from `bottom` (left) to `top` (right) with a margin.
    let margin = 8 * scale;
    let (bar_x0, bar_x1) = (margin, canvas_w - margin);
    let bar_y = h + gap;
    let span = (bar_x1 - bar_x0 - 1) as f32;
    for x in bar_x0..bar_x1 {
        let c = colour_map((x - bar_x0) as f32 / span);
        for y in bar_y..bar_y + bar_h {
            out.set(x, y, c);
        }
    }
    // Ticks and labels at every decade inside the range.
    let label_y = bar_y + bar_h + tick + 1;
    let mut last_label_end = 0usize;
    let mut d = bottom.ceil() as i32;
    while d as f32 <= top + 1e-4 {
        let x = bar_x0 + (((d as f32 - bottom) / DECADES) * span).round() as usize;
        for y in bar_y + bar_h..bar_y + bar_h + tick {
            out.set(x, y, TEXT);
        }
        let label = if d == 0 { "1".to_string() } else { format!("1e{d}") };
        let tw = text_width(&label, scale);
        let lx = x.saturating_sub(tw / 2).min(canvas_w.saturating_sub(tw));
        if lx >= last_label_end {
            draw_text(&label, lx, label_y, scale, |px, py| out.set(px, py, TEXT));
            last_label_end = lx + tw + 2 * scale;
        }
        d += 1;
    }
    Ok(out)
}

/// Position in [0, 1] of error `e` on the scale starting at 10^bottom.
fn position(e: f32, bottom: f32) -> f32 {
    if e <= 0.0 {
        return 0.0;
    }
    ((e.log10() - bottom) / DECADES).clamp(0.0, 1.0)
}

/// A dark-to-bright ramp (black, purple, red, orange, pale yellow): brightness
/// grows with the error, so it reads in greyscale too.
pub(crate) fn colour_map(t: f32) -> [u8; 3] {
    const STOPS: [(f32, [f32; 3]); 8] = [
        (0.00, [0.0, 0.0, 4.0]),
        (0.15, [40.0, 11.0, 84.0]),
        (0.30, [101.0, 21.0, 110.0]),
        (0.45, [159.0, 42.0, 99.0]),
        (0.60, [212.0, 72.0, 66.0]),
        (0.75, [245.0, 125.0, 21.0]),
        (0.90, [250.0, 193.0, 39.0]),
        (1.00, [252.0, 255.0, 164.0]),
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let k = STOPS.iter().position(|s| s.0 >= t).unwrap_or(STOPS.len() - 1).max(1);
    let (t0, c0) = STOPS[k - 1];
    let (t1, c1) = STOPS[k];
    let f = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    [0, 1, 2].map(|c| (c0[c] + f * (c1[c] - c0[c])).round() as u8)
}
