//! Sample positions inside a pixel, seeded from the pixel's coordinates so
//! that the image does not depend on which thread renders which pixel.

/// Calls `f(u, v)` for each of the `spp` sample offsets of pixel (i, j),
/// (u, v) ∈ [0, 1)². One sample is the pixel center; N > 1 samples are
/// stratified on an m × (N/m) grid (m the largest divisor of N not above
/// √N) and jittered inside their cell.
pub fn pixel_samples(i: u32, j: u32, spp: u32, mut f: impl FnMut(f32, f32)) {
    if spp <= 1 {
        f(0.5, 0.5);
        return;
    }
    let (rows, cols) = strata(spp);
    let mut rng = PixelRng::new(i, j);
    for s in 0..spp {
        let (cx, cy) = (s % cols, s / cols);
        let u = (cx as f32 + rng.next_f32()) / cols as f32;
        let v = (cy as f32 + rng.next_f32()) / rows as f32;
        // Rounding can land exactly on 1.0; keep the sample inside the pixel.
        f(u.min(ONE_BELOW_ONE), v.min(ONE_BELOW_ONE));
    }
}

/// [`pixel_samples`] one sample at a time, in any order: sample `s` of a
/// pixel is the `s`-th offset `pixel_samples` gives (the generator is
/// counter-based, so it can start at any sample).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PixelSampler {
    spp: u32,
    rows: u32,
    cols: u32,
    /// 1 / cols and 1 / rows where both are powers of two: then a multiply
    /// gives the divide's bits (both round the same real number), at a
    /// fraction of its cost.
    inverse: Option<(f32, f32)>,
}

impl PixelSampler {
    pub fn new(spp: u32) -> Self {
        let (rows, cols) = if spp <= 1 { (1, 1) } else { strata(spp) };
        let inverse =
            (rows.is_power_of_two() && cols.is_power_of_two()).then(|| (1.0 / cols as f32, 1.0 / rows as f32));
        PixelSampler { spp, rows, cols, inverse }
    }

    /// Offset (u, v) ∈ [0, 1)² of sample `s` of pixel (i, j).
    #[inline]
    pub fn offset(&self, i: u32, j: u32, s: u32) -> (f32, f32) {
        let mut rng = PixelRng::at(i, j, s);
        self.offset_in_cell(&mut rng, s % self.cols, s / self.cols)
    }

    /// The offset of the sample whose numbers `rng` gives next, in
    /// stratum column `cx`, row `cy`.
    #[inline(always)]
    fn offset_in_cell(&self, rng: &mut PixelRng, cx: u32, cy: u32) -> (f32, f32) {
        if self.spp <= 1 {
            return (0.5, 0.5);
        }
        let (x, y) = (cx as f32 + rng.next_f32(), cy as f32 + rng.next_f32());
        let (u, v) = match self.inverse {
            Some((over_cols, over_rows)) => (x * over_cols, y * over_rows),
            None => (x / self.cols as f32, y / self.rows as f32),
        };
        (u.min(ONE_BELOW_ONE), v.min(ONE_BELOW_ONE))
    }

    /// A cursor at sample `k` of row `j` (sample `k % spp` of pixel column
    /// `k / spp`), for [`PixelSampler::next`].
    pub fn cursor(&self, k: usize, j: u32) -> SampleCursor {
        let spp = self.spp.max(1) as usize;
        let (i, s) = ((k / spp) as u32, (k % spp) as u32);
        SampleCursor { i, j, s, cx: s % self.cols, cy: s / self.cols, rng: PixelRng::at(i, j, s) }
    }

    /// The cursor's pixel column and its sample's [`PixelSampler::offset`];
    /// the cursor moves on to the next sample of the row (no division per
    /// sample, and the generator seeded once per pixel).
    #[inline(always)]
    pub fn next(&self, c: &mut SampleCursor) -> (u32, f32, f32) {
        let (u, v) = self.offset_in_cell(&mut c.rng, c.cx, c.cy);
        let i = c.i;
        c.s += 1;
        c.cx += 1;
        if c.cx == self.cols {
            (c.cx, c.cy) = (0, c.cy + 1);
        }
        if c.s >= self.spp {
            *c = SampleCursor { i: i + 1, j: c.j, s: 0, cx: 0, cy: 0, rng: PixelRng::new(i + 1, c.j) };
        }
        (i, u, v)
    }
}

/// Where [`PixelSampler::next`] is in row `j`: pixel column `i`, its
/// sample `s`, that sample's stratum (column `cx`, row `cy`) and the
/// generator at that sample's numbers.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SampleCursor {
    i: u32,
    j: u32,
    s: u32,
    cx: u32,
    cy: u32,
    rng: PixelRng,
}

/// The stratification grid for `spp` samples: rows × cols = spp, rows the
/// largest divisor of spp not above √spp.
fn strata(spp: u32) -> (u32, u32) {
    let rows = (1..=spp.isqrt()).rev().find(|m| spp.is_multiple_of(*m)).unwrap_or(1);
    (rows, spp / rows)
}

const ONE_BELOW_ONE: f32 = 1.0 - f32::EPSILON / 2.0;

const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// A small counter-based generator (SplitMix64) keyed by the pixel.
#[derive(Clone, Copy, Debug)]
struct PixelRng(u64);

impl PixelRng {
    fn new(i: u32, j: u32) -> Self {
        PixelRng(((j as u64) << 32 | i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03)
    }

    /// Pixel (i, j)'s generator at sample `s`'s numbers (two per sample).
    fn at(i: u32, j: u32, s: u32) -> Self {
        let mut rng = PixelRng::new(i, j);
        rng.skip(2 * s as u64);
        rng
    }

    /// Moves past `n` numbers.
    fn skip(&mut self, n: u64) {
        self.0 = self.0.wrapping_add(GAMMA.wrapping_mul(n));
    }

    fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(GAMMA);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sample_is_the_center() {
        let mut got = vec![];
        pixel_samples(3, 9, 1, |u, v| got.push((u, v)));
        assert_eq!(got, vec![(0.5, 0.5)]);
    }

    #[test]
    fn samples_are_stratified_and_reproducible() {
        for spp in [2, 3, 4, 6, 9, 16, 7] {
            let mut a = vec![];
            pixel_samples(10, 20, spp, |u, v| a.push((u, v)));
            let mut b = vec![];
            pixel_samples(10, 20, spp, |u, v| b.push((u, v)));
            assert_eq!(a, b);
            assert_eq!(a.len(), spp as usize);
            let (rows, cols) = strata(spp);
            let mut cells: Vec<_> =
                a.iter().map(|(u, v)| ((u * cols as f32) as u32, (v * rows as f32) as u32)).collect();
            cells.sort();
            cells.dedup();
            assert_eq!(cells.len(), spp as usize, "every stratum gets one sample (spp {spp})");
            assert!(rows * rows <= spp && rows * cols == spp);
            assert!(a.iter().all(|&(u, v)| (0.0..1.0).contains(&u) && (0.0..1.0).contains(&v)));
        }
    }

    #[test]
    fn one_sample_at_a_time_equals_the_sequence() {
        // Powers of two (the sampler multiplies by 1 / cols) and not (it
        // divides), against `pixel_samples`, which always divides.
        for spp in [0, 1, 2, 3, 4, 8, 16, 17, 32, 64, 4096] {
            let sampler = PixelSampler::new(spp);
            for (i, j) in [(77, 5), (0, 0), (1919, 1079), (123_456, 7)] {
                let mut s = 0;
                pixel_samples(i, j, spp, |u, v| {
                    let (a, b) = sampler.offset(i, j, s);
                    assert_eq!((a.to_bits(), b.to_bits()), (u.to_bits(), v.to_bits()), "spp {spp} sample {s}");
                    s += 1;
                });
            }
        }
    }

    #[test]
    fn a_cursor_walks_the_row_as_offset_does() {
        for spp in [0, 1, 2, 3, 6, 16, 17] {
            let sampler = PixelSampler::new(spp);
            let per_pixel = spp.max(1) as usize;
            for start in [0, 1, per_pixel - 1, per_pixel, 5 * per_pixel + 2] {
                let mut cursor = sampler.cursor(start, 9);
                for k in start..start + 4 * per_pixel + 3 {
                    let (i, u, v) = sampler.next(&mut cursor);
                    let (want_i, s) = ((k / per_pixel) as u32, (k % per_pixel) as u32);
                    let (a, b) = sampler.offset(want_i, 9, s);
                    assert_eq!(i, want_i, "spp {spp} start {start} sample {k}");
                    assert_eq!((u.to_bits(), v.to_bits()), (a.to_bits(), b.to_bits()), "spp {spp} sample {k}");
                }
            }
        }
    }

    #[test]
    fn neighbouring_pixels_differ() {
        let mut a = vec![];
        pixel_samples(0, 0, 4, |u, v| a.push((u, v)));
        let mut b = vec![];
        pixel_samples(1, 0, 4, |u, v| b.push((u, v)));
        assert_ne!(a, b);
    }
}
