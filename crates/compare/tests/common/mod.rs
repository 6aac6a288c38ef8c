//! Helpers shared by the test files: a seeded generator, synthetic images,
//! EXR writers and the location of the shared reference cases.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use exr::prelude::*;
use strahl_compare::LinearImage;

/// SplitMix64: a small, seeded, reproducible generator.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// A constant image.
pub fn constant(w: usize, h: usize, c: [f32; 3]) -> LinearImage {
    LinearImage::from_fn(w, h, |_, _| c)
}

/// A smooth colourful image with distinct values per pixel.
pub fn gradient(w: usize, h: usize) -> LinearImage {
    LinearImage::from_fn(w, h, |x, y| {
        [0.1 + 0.8 * x as f32 / w as f32, 0.1 + 0.8 * y as f32 / h as f32, 0.3 + 0.2 * ((x + 2 * y) % 5) as f32]
    })
}

/// Writes channels (name, samples) as one EXR layer.
pub fn write_exr_channels(path: &Path, w: usize, h: usize, channels: Vec<(&str, FlatSamples)>, blocks: Blocks) {
    let list: Vec<AnyChannel<FlatSamples>> = channels.into_iter().map(|(n, s)| AnyChannel::new(n, s)).collect();
    let layer = Layer::new(
        (w, h),
        LayerAttributes::default(),
        Encoding { compression: Compression::ZIP16, blocks, line_order: LineOrder::Increasing },
        AnyChannels::sort(SmallVec::from_vec(list)),
    );
    Image::from_layer(layer).write().to_file(path).unwrap();
}

/// The samples of one channel of an image, as f32 or f16.
pub fn samples(img: &LinearImage, channel: usize, half: bool) -> FlatSamples {
    let v: Vec<f32> = img.rgb.iter().map(|p| p[channel]).collect();
    if half { FlatSamples::F16(v.into_iter().map(f16::from_f32).collect()) } else { FlatSamples::F32(v) }
}

/// The reference cases: the repository's copy in `tests/refcases/` (or the
/// folder `STRAHL_REFCASES` names, e.g. a newer `shared/refcases`).
pub fn refcases_dir() -> PathBuf {
    strahl_compare::refcases_dir()
}
