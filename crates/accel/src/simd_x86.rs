//! AVX2 + FMA versions of the box and triangle tests (x86-64, chosen at
//! run time). The box test handles all 8 children in one 256-bit pass;
//! the triangle test 4 triangles (one block) in 128-bit lanes, doing the
//! exact steps of `watertight::intersect_lane` so the answers are
//! bit-equal to the portable path.
//!
//! Soundness is a type: an [`Avx2`] value can only be made by
//! [`Avx2::detect`], which checks the CPU, so holding one proves that the
//! AVX2 and FMA instructions exist. Every safe method takes one; the
//! `unsafe` helpers below require the same of their caller.
//!
//! The helpers are `#[inline(always)]` without `target_feature`; the
//! traversals are entered through the `target_feature` functions at the
//! end of this file, into which they are inlined, which is where their
//! intrinsics get compiled as single instructions.
use std::arch::x86_64::*;

use crate::layout::TriBlock;
use crate::node::{Node, T_SLACK};
use crate::traverse::{self, Kernel, Stack, Tree};
use crate::watertight::{LaneHit, RayPrep, edge_functions_f64};

/// Proof that this CPU has AVX2 and FMA: made only by [`Avx2::detect`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Avx2 {
    _detected: (),
}

impl Avx2 {
    /// `Some` exactly when the CPU can run the AVX2 path.
    pub(crate) fn detect() -> Option<Avx2> {
        (is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")).then_some(Avx2 { _detected: () })
    }

    /// Closest hit through the AVX2 kernel.
    pub(crate) fn closest(self, tree: Tree, r: &RayPrep, t_max: f32, stack: &mut Stack) -> Option<(usize, LaneHit)> {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { closest_tf(self, tree, r, t_max, stack) }
    }

    /// Two closest hits, interleaved, through the AVX2 kernel.
    pub(crate) fn closest_pair(
        self,
        tree: Tree,
        r: [&RayPrep; 2],
        t_max: f32,
        sa: &mut Stack,
        sb: &mut Stack,
    ) -> [Option<(usize, LaneHit)>; 2] {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { closest_pair_tf(self, tree, r, t_max, sa, sb) }
    }

    /// Occlusion through the AVX2 kernel.
    pub(crate) fn occluded(self, tree: Tree, r: &RayPrep, t_max: f32, stack: &mut Stack) -> bool {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { occluded_tf(self, tree, r, t_max, stack) }
    }
}

impl Kernel for Avx2 {
    #[inline(always)]
    fn node(self, node: &Node, r: &RayPrep, t_max: f32) -> (u32, [f32; 8]) {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { node_avx2(node, r, t_max) }
    }
    #[inline(always)]
    fn closest(self, block: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> Option<(usize, LaneHit)> {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        let h = unsafe { block_avx2(block, lanes, r, t_max) };
        if h.mask == 0 {
            return None;
        }
        // Smallest t, lowest lane on ties (as the scalar loop does).
        let mut lane = h.mask.trailing_zeros() as usize;
        let mut rest = h.mask & (h.mask - 1);
        while rest != 0 {
            let l = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            if h.t[l] < h.t[lane] {
                lane = l;
            }
        }
        Some((lane, LaneHit { t: h.t[lane], u: h.v[lane] / h.det[lane], v: h.w[lane] / h.det[lane] }))
    }
    #[inline(always)]
    fn any(self, block: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> bool {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { block_avx2(block, lanes, r, t_max).mask != 0 }
    }
}

#[target_feature(enable = "avx2,fma")]
fn closest_tf(k: Avx2, tree: Tree, r: &RayPrep, t_max: f32, stack: &mut Stack) -> Option<(usize, LaneHit)> {
    traverse::closest_near_first(k, tree, r, t_max, stack)
}

#[target_feature(enable = "avx2,fma")]
fn closest_pair_tf(
    k: Avx2,
    tree: Tree,
    r: [&RayPrep; 2],
    t_max: f32,
    sa: &mut Stack,
    sb: &mut Stack,
) -> [Option<(usize, LaneHit)>; 2] {
    traverse::closest_near_first_pair(k, tree, r, t_max, sa, sb)
}

#[target_feature(enable = "avx2,fma")]
fn occluded_tf(k: Avx2, tree: Tree, r: &RayPrep, t_max: f32, stack: &mut Stack) -> bool {
    traverse::occluded(k, tree, r, t_max, stack)
}

/// 8 quantized planes as floats.
///
/// # Safety
/// The CPU must have AVX2 and FMA (the caller holds an [`Avx2`]); so for
/// every `unsafe fn` below.
#[inline(always)]
unsafe fn planes(q: &[u8; 8]) -> __m256 {
    // SAFETY: AVX2 per this function's contract; the load reads the 8
    // bytes of `q`.
    unsafe { _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64(q.as_ptr() as *const __m128i))) }
}

/// `Node::ray_terms` for all three axes at once: `(s, lo, hi)` in lanes
/// 0..3 (lane 3 is junk). Fused multiply-adds: one rounding fewer than the
/// portable path, inside the same slack.
#[inline(always)]
unsafe fn ray_terms_sse(n: &Node, r: &RayPrep) -> (__m128, __m128, __m128) {
    // SAFETY: AVX2/FMA per the contract of `planes`; the aligned loads
    // read 16-byte aligned fields (`Node` is `align(16)` with `p` first,
    // `Lanes4` is `align(16)`).
    unsafe {
        // p.x, p.y, p.z and (junk) the e/imask bytes: the node's first 16
        // bytes, read through a pointer to the whole node.
        let p = _mm_load_ps((n as *const Node).cast::<f32>());
        // e[0..3] (and imask) widened to u32, shifted into f32 exponents.
        let e_bytes = _mm_cvtsi32_si128(i32::from_le_bytes([n.e[0], n.e[1], n.e[2], 0]));
        let e = _mm_castsi128_ps(_mm_slli_epi32::<23>(_mm_cvtepu8_epi32(e_bytes)));
        let inv = _mm_load_ps(r.inv4.0.as_ptr());
        let s = _mm_mul_ps(e, inv);
        let lo = _mm_fmadd_ps(p, inv, _mm_load_ps(r.lo4.0.as_ptr()));
        let hi = _mm_fmadd_ps(p, inv, _mm_load_ps(r.hi4.0.as_ptr()));
        (s, lo, hi)
    }
}

/// One axis of the 8-child slab test: updates the `t0`/`t1` accumulators.
#[inline(always)]
unsafe fn slab<const A: i32>(n: &Node, r: &RayPrep, terms: (__m128, __m128, __m128), t0: &mut __m256, t1: &mut __m256) {
    // SAFETY: AVX2/FMA per the contract of `planes`; register operations only.
    unsafe {
        let (s, lo, hi) = terms;
        let pick = |x: __m128| _mm256_broadcastss_ps(_mm_permute_ps::<A>(x));
        let a = A as usize & 3;
        let sa = pick(s);
        let tn = _mm256_fmadd_ps(planes(&n.q[r.near[a] as usize]), sa, pick(lo));
        let tf = _mm256_fmadd_ps(planes(&n.q[r.far[a] as usize]), sa, pick(hi));
        // Candidate first: a NaN candidate leaves the accumulator.
        *t0 = _mm256_max_ps(tn, *t0);
        *t1 = _mm256_min_ps(tf, *t1);
    }
}

/// `Node::intersect`, all 8 children at once (same bounds, FMA rounding).
#[inline(always)]
unsafe fn node_avx2(n: &Node, r: &RayPrep, t_max: f32) -> (u32, [f32; 8]) {
    // SAFETY: AVX2/FMA per the contract of `planes`; the store writes the
    // 8 floats of `near`.
    unsafe {
        let terms = ray_terms_sse(n, r);
        let mut t0 = _mm256_setzero_ps();
        let mut t1 = _mm256_set1_ps(t_max);
        // _mm_permute_ps immediates selecting lane 0, 1, 2.
        slab::<0b00_00_00_00>(n, r, terms, &mut t0, &mut t1);
        slab::<0b01_01_01_01>(n, r, terms, &mut t0, &mut t1);
        slab::<0b10_10_10_10>(n, r, terms, &mut t0, &mut t1);
        let hit = _mm256_cmp_ps::<_CMP_LE_OQ>(t0, _mm256_mul_ps(t1, _mm256_set1_ps(1.0 + T_SLACK)));
        let mut near = [0.0f32; 8];
        _mm256_storeu_ps(near.as_mut_ptr(), t0);
        (child_bits_masked(n, _mm256_castps_si256(hit)), near)
    }
}

/// `Node::child_bits` of every child, OR-ed over the children whose lane
/// in `hit` is set, without a branch per child. (Empty children have
/// `meta = 0` and add nothing.)
#[inline(always)]
unsafe fn child_bits_masked(n: &Node, hit: __m256i) -> u32 {
    // SAFETY: AVX2 per the contract of `planes`; the load reads the 8
    // bytes of `meta`.
    unsafe {
        let meta = _mm256_cvtepu8_epi32(_mm_loadl_epi64(n.meta.as_ptr() as *const __m128i));
        let shift = _mm256_and_si256(meta, _mm256_set1_epi32(31));
        let count = _mm256_and_si256(_mm256_srli_epi32::<5>(meta), _mm256_set1_epi32(7));
        let bits = _mm256_and_si256(_mm256_sllv_epi32(count, shift), hit);
        let x = _mm_or_si128(_mm256_castsi256_si128(bits), _mm256_extracti128_si256::<1>(bits));
        let x = _mm_or_si128(x, _mm_shuffle_epi32::<0b01_00_11_10>(x));
        let x = _mm_or_si128(x, _mm_shuffle_epi32::<0b10_11_00_01>(x));
        _mm_cvtsi128_si32(x) as u32
    }
}

/// Per-lane results of a block test; `mask` has the lanes that hit.
struct BlockHits {
    mask: u32,
    t: [f32; 4],
    v: [f32; 4],
    w: [f32; 4],
    det: [f32; 4],
}

/// `watertight::intersect_lane` on the 4 lanes of `b` (only those in `lanes`
/// can hit).
#[inline(always)]
unsafe fn block_avx2(b: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> BlockHits {
    // SAFETY: AVX2/FMA per the contract of `planes`; the aligned loads
    // read rows of 4 floats of `TriBlock` (`align(16)`, rows of 16 bytes);
    // the unaligned stores and loads stay inside local `[f32; 4]` arrays.
    unsafe {
        let [kx, ky, kz] = r.k.map(usize::from);
        let (ox, oy, oz) = (_mm_set1_ps(r.org[kx]), _mm_set1_ps(r.org[ky]), _mm_set1_ps(r.org[kz]));
        let (sx, sy, sz) = (_mm_set1_ps(r.shear[0]), _mm_set1_ps(r.shear[1]), _mm_set1_ps(r.shear[2]));
        let vtx = |v: usize| {
            let az = _mm_sub_ps(_mm_load_ps(b.v[v][kz].as_ptr()), oz);
            let ax = _mm_sub_ps(_mm_sub_ps(_mm_load_ps(b.v[v][kx].as_ptr()), ox), _mm_mul_ps(sx, az));
            let ay = _mm_sub_ps(_mm_sub_ps(_mm_load_ps(b.v[v][ky].as_ptr()), oy), _mm_mul_ps(sy, az));
            (ax, ay, az)
        };
        let (ax, ay, az) = vtx(0);
        let (bx, by, bz) = vtx(1);
        let (cx, cy, cz) = vtx(2);

        let mut u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
        let mut v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
        let mut w = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));

        let zero = _mm_setzero_ps();
        let on_edge = _mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero)), _mm_cmpeq_ps(w, zero));
        let redo = _mm_movemask_ps(on_edge) as u32 & lanes;
        if redo != 0 {
            let mut uvw = [[0f32; 4]; 3];
            _mm_storeu_ps(uvw[0].as_mut_ptr(), u);
            _mm_storeu_ps(uvw[1].as_mut_ptr(), v);
            _mm_storeu_ps(uvw[2].as_mut_ptr(), w);
            let lane = |x: __m128, l: usize| {
                let mut a = [0f32; 4];
                _mm_storeu_ps(a.as_mut_ptr(), x);
                a[l]
            };
            let mut bits = redo;
            while bits != 0 {
                let l = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let e =
                    edge_functions_f64(lane(ax, l), lane(ay, l), lane(bx, l), lane(by, l), lane(cx, l), lane(cy, l));
                for i in 0..3 {
                    uvw[i][l] = e[i];
                }
            }
            u = _mm_loadu_ps(uvw[0].as_ptr());
            v = _mm_loadu_ps(uvw[1].as_ptr());
            w = _mm_loadu_ps(uvw[2].as_ptr());
        }

        let neg = _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(u, zero), _mm_cmplt_ps(v, zero)), _mm_cmplt_ps(w, zero));
        let pos = _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(u, zero), _mm_cmpgt_ps(v, zero)), _mm_cmpgt_ps(w, zero));
        let inside = (!_mm_movemask_ps(_mm_and_ps(neg, pos)) as u32) & lanes;
        let mut out = BlockHits { mask: 0, t: [0.0; 4], v: [0.0; 4], w: [0.0; 4], det: [0.0; 4] };
        if inside == 0 {
            return out;
        }
        let det = _mm_add_ps(_mm_add_ps(u, v), w);
        let t_scaled = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(u, _mm_mul_ps(sz, az)), _mm_mul_ps(v, _mm_mul_ps(sz, bz))),
            _mm_mul_ps(w, _mm_mul_ps(sz, cz)),
        );
        // det = 0 gives t = ±inf or NaN, which the range test rejects.
        let t = _mm_div_ps(t_scaled, det);
        let in_range = _mm_and_ps(_mm_cmpgt_ps(t, zero), _mm_cmplt_ps(t, _mm_set1_ps(t_max)));
        out.mask = _mm_movemask_ps(in_range) as u32 & inside;
        if out.mask != 0 {
            _mm_storeu_ps(out.t.as_mut_ptr(), t);
            _mm_storeu_ps(out.v.as_mut_ptr(), v);
            _mm_storeu_ps(out.w.as_mut_ptr(), w);
            _mm_storeu_ps(out.det.as_mut_ptr(), det);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simd_box_test_is_conservative() {
        let Some(k) = Avx2::detect() else {
            return;
        };
        let n = crate::node::tests::check_conservative(|n, r, t| k.node(n, r, t).0);
        assert!(n > 10_000);
    }
}
