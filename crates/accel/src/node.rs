//! The 8-wide compressed BVH node and its portable ray–box test.
//!
//! The layout is obvhs' `CwBvhNode` (Ylitie, Karras, Laine, "Efficient
//! Incoherent Ray Traversal on GPUs Through Compressed Wide BVHs", HPG
//! 2017), 80 bytes: child boxes are 8-bit offsets on a grid of spacing
//! `2^e` per axis starting at `p`. Child box `c` on axis `a` is
//! `[p[a] + q[2a][c]·2^e[a], p[a] + q[2a+1][c]·2^e[a]]`, evaluated exactly;
//! `quantize.rs` makes sure that box contains everything below the child.
//!
//! ## The box test and its rounding
//! With `s = 2^e / d` and `b = (p − o) / d`, a box plane's ray distance is
//! `t = q·s + b`. `s` is exact (a power-of-two scaling of `1/d`). `b` is
//! not computed per node as `(p − o)/d` but as `p·(1/d) + c` with the
//! per-ray constants `c = −o·(1/d) ∓ slack` (`RayPrep::lo4`/`hi4`): one
//! multiply-add on the node's critical path instead of five operations.
//! Its rounding is absolute, at most a few ulps of `|o/d| + R`, where `R`
//! bounds `|(p − o)/d|` over every node corner `p` (from the tree's root
//! box); `slack = B_SLACK·(|o/d| + R)` covers it several times over, and
//! the rounding of `q·s` (at most an ulp of `|t| + R`). The final
//! multiply-add costs at most ~1 ulp of `|t|`, and rounding `1/d` only
//! scales every `t` of that axis by the same (1 ± ulp) factor: accepting
//! `tmin ≤ tmax·(1 + T_SLACK)` covers both. So the test can only add
//! boxes, never drop one the ray really meets. There is no minimum `t`:
//! any box reaching `t ≥ 0` counts.
//!
//! NaN (only from overflow with absurd coordinates) is ignored by putting
//! the candidate first in each min/max, which keeps the test conservative.
use crate::watertight::RayPrep;

/// Slab widening, in units of |o/d| + R (≈ 16 ulps; see module doc).
pub(crate) const B_SLACK: f32 = 16.0 * f32::EPSILON;
/// Relative slack on the far distance (≈ 16 ulps).
pub(crate) const T_SLACK: f32 = 16.0 * f32::EPSILON;

/// An 8-wide compressed BVH node (80 bytes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(16))]
pub(crate) struct Node {
    /// Minimum corner of the node's box, world space.
    pub p: [f32; 3],
    /// Per axis, the biased exponent of the grid spacing: spacing is
    /// `f32::from_bits(e << 23)`.
    pub e: [u8; 3],
    /// Bit c set: child c is an inner node.
    pub imask: u8,
    /// Index of the first inner child in `Bvh::nodes`; inner children are
    /// consecutive, in slot order.
    pub child_base: u32,
    /// First triangle slot of this node's leaves (a multiple of
    /// `layout::LANES`).
    pub slot_base: u32,
    /// Per child: 0 = empty. Leaf: high 3 bits the triangle count in
    /// unary, low 5 bits its first slot relative to `slot_base`. Inner:
    /// `0b001_00000 | (24 + c)`.
    pub meta: [u8; 8],
    /// Quantized child bounds: min x, max x, min y, max y, min z, max z.
    pub q: [[u8; 8]; 6],
}

const _: () = assert!(size_of::<Node>() == 80);

impl Node {
    /// Grid spacing per axis.
    #[inline(always)]
    pub fn spacing(&self) -> [f32; 3] {
        self.e.map(|e| f32::from_bits((e as u32) << 23))
    }

    /// The traversal mask for one child the ray meets: an inner child sets
    /// bit `24 + c`; a leaf sets its triangles' slot bits in the low 24.
    #[inline(always)]
    pub fn child_bits(&self, c: usize) -> u32 {
        let meta = self.meta[c] as u32;
        ((meta >> 5) & 7) << (meta & 31)
    }

    /// Per axis `(s, lo, hi)` for the box test, `lo ≤ b ≤ hi` (see
    /// module doc).
    #[inline(always)]
    pub fn ray_terms(&self, r: &RayPrep) -> ([f32; 3], [f32; 3], [f32; 3]) {
        let e = self.spacing();
        let mut s = [0.0; 3];
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        for a in 0..3 {
            s[a] = e[a] * r.inv[a];
            let pd = self.p[a] * r.inv[a];
            lo[a] = pd + r.lo4.0[a];
            hi[a] = pd + r.hi4.0[a];
        }
        (s, lo, hi)
    }

    /// Portable ray–box test of all children: the traversal hit mask (see
    /// [`Node::child_bits`]) of children whose box meets the ray for some
    /// `0 ≤ t ≤ t_max` (plus slack).
    /// Also each child's entry distance (the slab test's `t0`; meaningful
    /// for the children that are hit).
    #[allow(clippy::needless_range_loop)] // c indexes meta, q and near alike
    pub fn intersect(&self, r: &RayPrep, t_max: f32) -> (u32, [f32; 8]) {
        let (s, lo, hi) = self.ray_terms(r);
        let mut mask = 0;
        let mut near = [0.0f32; 8];
        for c in 0..8 {
            if self.meta[c] == 0 {
                continue;
            }
            let mut t0 = 0.0f32;
            let mut t1 = t_max;
            for a in 0..3 {
                let tn = self.q[r.near[a] as usize][c] as f32 * s[a] + lo[a];
                let tf = self.q[r.far[a] as usize][c] as f32 * s[a] + hi[a];
                t0 = if tn > t0 { tn } else { t0 };
                t1 = if tf < t1 { tf } else { t1 };
            }
            near[c] = t0;
            if t0 <= t1 * (1.0 + T_SLACK) {
                mask |= self.child_bits(c);
            }
        }
        (mask, near)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use glam::{DVec3, Vec3};

    /// A node with random child boxes on a random grid.
    pub(crate) fn random_node(rng: &mut fastrand::Rng) -> Node {
        let mut n = Node::default();
        let scale = 10f32.powi(rng.i32(-2..4));
        for a in 0..3 {
            n.p[a] = (rng.f32() - 0.5) * scale * 4.0;
            n.e[a] = (127 + rng.i32(-8..2) + scale.log2() as i32 - 6) as u8;
        }
        for c in 0..8 {
            if rng.u32(0..8) == 0 {
                continue;
            }
            n.meta[c] = 0b0010_0000 | c as u8;
            for a in 0..3 {
                let (x, y) = (rng.u8(..), rng.u8(..));
                n.q[2 * a][c] = x.min(y);
                n.q[2 * a + 1][c] = x.max(y);
            }
        }
        n
    }

    /// Child `c`'s box in exact (f64) arithmetic.
    pub(crate) fn exact_box(n: &Node, c: usize) -> (DVec3, DVec3) {
        let e = n.spacing();
        let f = |a: usize, i: usize| n.p[a] as f64 + n.q[2 * a + i][c] as f64 * e[a] as f64;
        (DVec3::new(f(0, 0), f(1, 0), f(2, 0)), DVec3::new(f(0, 1), f(1, 1), f(2, 1)))
    }

    /// Whether the ray meets the box for some 0 ≤ t ≤ t_max by a clear
    /// margin, in f64 (far more precise than the f32 test).
    fn clearly_hits(lo: DVec3, hi: DVec3, o: Vec3, d: Vec3, t_max: f32) -> bool {
        let (mut t0, mut t1) = (0.0f64, t_max as f64);
        for a in 0..3 {
            let (o, d) = (o[a] as f64, d[a] as f64);
            if d == 0.0 {
                if o < lo[a] || o > hi[a] {
                    return false;
                }
                continue;
            }
            let (ta, tb) = ((lo[a] - o) / d, (hi[a] - o) / d);
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
        }
        t0 + 1e-12 * t0.abs().max(1e-30) < t1 - 1e-12 * t1.abs()
    }

    /// Rays aimed at corners, edges and faces of child boxes: every child
    /// the ray meets in exact arithmetic must be reported.
    pub(crate) fn check_conservative(test: impl Fn(&Node, &RayPrep, f32) -> u32) -> usize {
        let mut rng = fastrand::Rng::with_seed(11);
        let mut grazing = 0;
        for _ in 0..40_000 {
            let n = random_node(&mut rng);
            let c = rng.usize(0..8);
            if n.meta[c] == 0 {
                continue;
            }
            let (lo, hi) = exact_box(&n, c);
            // A point on the box's boundary: each axis at a plane or inside.
            let target = DVec3::from_array(std::array::from_fn(|a| match rng.u32(0..3) {
                0 => lo[a],
                1 => hi[a],
                _ => lo[a] + (hi[a] - lo[a]) * rng.f64(),
            }));
            let size = (hi - lo).max_element().max(1e-3);
            let o = (target
                + DVec3::new(rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() - 0.5) * size * 20f64.powi(rng.i32(0..3)))
            .as_vec3();
            let d = ((target - o.as_dvec3()) * 10f64.powi(rng.i32(-3..3))).as_vec3();
            let t_max = if rng.bool() { f32::INFINITY } else { 10f32.powi(rng.i32(-3..3)) };
            let p = Vec3::from(n.p);
            let Some(r) = RayPrep::new(o, d, (p, p)) else {
                continue;
            };
            for k in 0..8 {
                if n.meta[k] == 0 {
                    continue;
                }
                let (lo, hi) = exact_box(&n, k);
                if clearly_hits(lo, hi, o, d, t_max) {
                    grazing += 1;
                    assert_ne!(test(&n, &r, t_max) & n.child_bits(k), 0, "{n:?} child {k} o {o} d {d} t_max {t_max}");
                }
            }
        }
        grazing
    }

    #[test]
    fn portable_box_test_is_conservative() {
        assert!(check_conservative(|n, r, t| n.intersect(r, t).0) > 10_000);
    }
}
