//! Conservative quantization of child boxes.
//!
//! Quantizing in `f32` (`floor((min − p) / 2^e)`, `e` from `log2`, as
//! obvhs' converter does) can land a plane an ulp inside the box it should
//! contain. Here each node's grid is chosen in `f64` from the exact child
//! boxes and each plane is checked: the decoded child box `p + q·2^e`
//! (exact arithmetic) always contains the child's content, so the ray–box
//! test in `node.rs` only has to bound its own rounding.
use obvhs::aabb::Aabb;

use crate::node::Node;

/// Relative margin for the `f64` checks, far above `f64` rounding
/// (2^-53) and far below `f32` spacing (2^-24).
const MARGIN: f64 = 1.0 / (1u64 << 50) as f64;

/// One node's grid: `p` is the node box's minimum (an `f32`, so `q = 0`
/// is exact); the spacing exponent `k` is the smallest that lets
/// `p + 255·2^k` reach the box's maximum.
struct Grid {
    p: f64,
    spacing: f64,
    /// 1 / spacing (exact: a power of two).
    inv: f64,
}

/// 2^k as an `f64`, exactly (k within ±1022).
fn pow2(k: i32) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

impl Grid {
    #[inline(always)]
    fn new(p: f32, max: f32) -> (Grid, u8) {
        let p = p as f64;
        let max = max as f64;
        let reaches = |k: i32| p + 255.0 * pow2(k) >= max + max.abs() * MARGIN;
        // Start from the exponent of ext / 255 (within one of the answer).
        let ext = (max - p) / 255.0;
        let mut k = if ext > 0.0 { ((ext.to_bits() >> 52) as i32 - 1023).clamp(-126, 127) } else { -126 };
        while k > -126 && reaches(k - 1) {
            k -= 1;
        }
        while !reaches(k) {
            k += 1;
        }
        assert!(k <= 127, "node box too large to quantize: {p} .. {max}");
        (Grid { p, spacing: pow2(k), inv: pow2(-k) }, (k + 127) as u8)
    }

    fn plane(&self, q: u32) -> f64 {
        self.p + q as f64 * self.spacing
    }

    /// Largest q whose plane is at or below `x`.
    fn floor(&self, x: f32) -> u8 {
        let x = x as f64;
        // Truncation is floor here: the value is ≥ 0 once clamped.
        let mut q = ((x - self.p) * self.inv).clamp(0.0, 255.0) as u32;
        while q > 0 && self.plane(q) > x - x.abs() * MARGIN {
            q -= 1;
        }
        q as u8
    }

    /// Smallest q whose plane is at or above `x`.
    fn ceil(&self, x: f32) -> u8 {
        let x = x as f64;
        if x <= self.p {
            return 0;
        }
        let mut q = (((x - self.p) * self.inv).clamp(0.0, 254.0) as u32).max(1);
        while q < 255 && self.plane(q) < x + x.abs() * MARGIN {
            q += 1;
        }
        debug_assert!(self.plane(q) >= x);
        q as u8
    }
}

/// Re-quantizes `node` (whose own exact box is `bounds`) so that child
/// `c`'s decoded box contains `child_bounds[c]` (ignored for empty
/// children). Keeps the child order, kinds and indices.
pub(crate) fn requantize(node: &mut Node, bounds: &Aabb, child_bounds: &[Aabb; 8]) {
    #[cfg(target_arch = "x86_64")]
    if crate::simd_x86::Avx2::detect().is_some() {
        // SAFETY: the CPU has AVX2 (just detected).
        return unsafe { requantize_avx2(node, bounds, child_bounds) };
    }
    requantize_with(node, bounds, child_bounds);
}

/// [`requantize`] with the 8-lane loops in AVX2 (4 `f64` lanes instead of
/// 2): the same operations, so the same planes (Rust never fuses a
/// multiply and an add on its own).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn requantize_avx2(node: &mut Node, bounds: &Aabb, child_bounds: &[Aabb; 8]) {
    requantize_with(node, bounds, child_bounds);
}

#[inline(always)]
fn requantize_with(node: &mut Node, bounds: &Aabb, child_bounds: &[Aabb; 8]) {
    for a in 0..3 {
        let (grid, e) = Grid::new(bounds.min[a], bounds.max[a]);
        node.p[a] = bounds.min[a];
        node.e[a] = e;
        let lo = grid.floor8(&child_bounds.map(|b| b.min[a]));
        let hi = grid.ceil8(&child_bounds.map(|b| b.max[a]));
        for c in 0..8 {
            let occupied = node.meta[c] != 0;
            node.q[2 * a][c] = if occupied { lo[c] } else { 0 };
            node.q[2 * a + 1][c] = if occupied { hi[c] } else { 0 };
        }
    }
}

impl Grid {
    /// [`Grid::floor`] of 8 values: a closed-form guess for all lanes at
    /// once (straight-line code the compiler vectorizes), checked exactly;
    /// the rare lane whose guess fails the check takes the scalar search.
    #[inline(always)]
    fn floor8(&self, xs: &[f32; 8]) -> [u8; 8] {
        let mut q = [0i32; 8];
        let mut ok = true;
        for c in 0..8 {
            let x = xs[c] as f64;
            let target = x - x.abs() * MARGIN;
            // In 0..=255: truncation is floor, and i32 converts in SIMD.
            q[c] = ((target - self.p) * self.inv).clamp(0.0, 255.0) as i32;
            ok &= q[c] == 0 || self.p + q[c] as f64 * self.spacing <= target;
        }
        if ok { q.map(|q| q as u8) } else { xs.map(|x| self.floor(x)) }
    }

    /// [`Grid::ceil`] of 8 values, as [`Grid::floor8`].
    #[inline(always)]
    fn ceil8(&self, xs: &[f32; 8]) -> [u8; 8] {
        let mut q = [0i32; 8];
        let mut ok = true;
        for c in 0..8 {
            let x = xs[c] as f64;
            let target = x + x.abs() * MARGIN;
            let y = ((target - self.p) * self.inv).clamp(0.0, 255.0);
            let t = y as i32;
            let up = (t as f64) < y;
            q[c] = if x <= self.p { 0 } else { (t + up as i32).max(1) };
            ok &= x <= self.p || q[c] == 255 || self.p + q[c] as f64 * self.spacing >= target;
        }
        if ok { q.map(|q| q as u8) } else { xs.map(|x| self.ceil(x)) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Flat boxes (zero extent on an axis, as for an axis-aligned floor)
    /// take the exact search in `floor8` / `ceil8`.
    #[test]
    fn flat_boxes_are_contained() {
        for x in [0.0f32, 1.0, -3.5, 1e-30, 7e20, -123.456] {
            let (grid, _) = Grid::new(x, x);
            let lo = grid.floor8(&[x; 8]);
            let hi = grid.ceil8(&[x; 8]);
            for c in 0..8 {
                assert!(grid.plane(lo[c] as u32) <= x as f64);
                assert!(grid.plane(hi[c] as u32) >= x as f64);
            }
        }
    }

    #[test]
    fn planes_contain_the_boxes() {
        let mut rng = fastrand::Rng::with_seed(7);
        for _ in 0..20_000 {
            let scale = 10f32.powi(rng.i32(-6..6));
            let off = (rng.f32() - 0.5) * 10f32.powi(rng.i32(-3..6));
            let mut v = [0.0f32; 4].map(|_| off + (rng.f32() - 0.5) * scale);
            v.sort_by(f32::total_cmp);
            let (grid, e) = Grid::new(v[0], v[3]);
            assert_eq!(2f64.powi(e as i32 - 127), grid.spacing);
            assert!(
                e == 1 || grid.p + 127.5 * grid.spacing < v[3] as f64 + (v[3] as f64).abs() * MARGIN,
                "spacing not minimal"
            );
            let lo = grid.floor(v[1]);
            let hi = grid.ceil(v[2]);
            assert!(grid.plane(lo as u32) <= v[1] as f64, "{v:?}");
            assert!(grid.plane(hi as u32) >= v[2] as f64, "{v:?}");
            assert!(grid.plane(255) >= v[3] as f64);
            assert!(lo <= hi);
            // The 8-lane versions: as safe, and at most one step looser.
            let lo8 = grid.floor8(&[v[1]; 8]);
            let hi8 = grid.ceil8(&[v[2]; 8]);
            for c in 0..8 {
                assert!(grid.plane(lo8[c] as u32) <= v[1] as f64, "{v:?}");
                assert!(grid.plane(hi8[c] as u32) >= v[2] as f64, "{v:?}");
                assert!(lo8[c] + 1 >= lo && hi8[c] <= hi.saturating_add(1), "{v:?}");
            }
        }
    }
}
