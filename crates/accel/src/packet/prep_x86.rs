//! The packet fill ([`PacketKernel::fill`](super::PacketKernel::fill))
//! with AVX2: the rays' `RayPrep` terms computed lane-wise, one ray per
//! lane, 8 lanes at a time (packets of 8 or 16 rays), straight into the
//! packet.
//!
//! Each lane does the steps of `RayPrep::new` in the same order with the
//! same IEEE operations (select, divide, multiply, add, max; no fused
//! multiply-add), so every term is bit for bit the single query's; a test
//! checks the two against each other on rays that probe every branch.
use std::arch::x86_64::*;

use glam::Vec3;

use super::prep::{Lanes, NoPacket, PacketPrep, TERM_LIMIT, first_lanes, planes_of};
use crate::Ray;
use crate::node::B_SLACK;
use crate::simd_x86::Avx2;

impl Avx2 {
    /// The packet fill through AVX2, 8 lanes at a time (`W` is 8 or 16).
    pub(crate) fn fill_packet<const W: usize>(
        self,
        p: &mut PacketPrep<W>,
        rays: &[Ray],
        corners: (Vec3, Vec3),
    ) -> Result<(), NoPacket> {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { fill_tf(p, rays, corners) }
    }
}

/// Most 8-lane halves a packet has (16 rays).
const HALVES: usize = 2;

#[target_feature(enable = "avx2,fma")]
fn fill_tf<const W: usize>(p: &mut PacketPrep<W>, rays: &[Ray], corners: (Vec3, Vec3)) -> Result<(), NoPacket> {
    const { assert!(W == 8 || W == 16) };
    debug_assert!(rays.len() <= W);
    let n = rays.len().min(W);
    // Lane i holds ray i; a short group is padded with zero rays (which
    // `valid` masks off) so that the lanes load without a branch.
    let mut padded = [Ray { origin: Vec3::ZERO, direction: Vec3::ZERO }; W];
    let r: &[Ray; W] = match rays.try_into() {
        Ok(full) => full,
        Err(_) => {
            padded[..n].copy_from_slice(&rays[..n]);
            &padded
        }
    };
    let zero = _mm256_setzero_ps();
    let sign = _mm256_set1_ps(-0.0);
    let abs = |v: __m256| _mm256_andnot_ps(sign, v);
    let finite = |v: __m256| _mm256_cmp_ps::<_CMP_LT_OQ>(abs(v), _mm256_set1_ps(f32::INFINITY));
    let bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    let lanes_of =
        |m: u32| _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(m as i32), bits), bits));
    let halves = W / 8;

    // Per half: origins and directions, one ray per lane (x, y, z, then
    // the direction's); RayPrep::new's refusals (non-finite origin or
    // direction, zero direction) give `valid`, the sign bits `signs`.
    let mut od = [[zero; 6]; HALVES];
    let mut valid = 0u32;
    let mut signs = [0u32; 3];
    for (h, v) in od.iter_mut().enumerate().take(halves) {
        let eight: &[Ray; 8] = r[8 * h..8 * h + 8].try_into().expect("8 rays");
        // SAFETY: AVX2 (this function's target features).
        *v = unsafe { transpose(eight) };
        let [ox, oy, oz, dx, dy, dz] = *v;
        let ok = _mm256_and_ps(
            _mm256_and_ps(_mm256_and_ps(finite(ox), finite(oy)), _mm256_and_ps(finite(oz), finite(dx))),
            _mm256_and_ps(finite(dy), finite(dz)),
        );
        let nonzero = _mm256_or_ps(
            _mm256_or_ps(_mm256_cmp_ps::<_CMP_NEQ_OQ>(dx, zero), _mm256_cmp_ps::<_CMP_NEQ_OQ>(dy, zero)),
            _mm256_cmp_ps::<_CMP_NEQ_OQ>(dz, zero),
        );
        valid |= (_mm256_movemask_ps(_mm256_and_ps(ok, nonzero)) as u32) << (8 * h);
        for (s, d) in signs.iter_mut().zip([dx, dy, dz]) {
            *s |= (_mm256_movemask_ps(d) as u32) << (8 * h);
        }
    }
    let valid = valid & first_lanes(n);
    if valid == 0 {
        return Err(NoPacket::Empty);
    }
    // The near planes follow the direction signs: every valid ray's must
    // be the first's.
    let first = valid.trailing_zeros();
    for s in signs {
        let want = if s & (1 << first) != 0 { valid } else { 0 };
        if (s & valid) != want {
            return Err(NoPacket::Incoherent);
        }
    }
    // Lanes without a valid ray take the first valid one's.
    if valid != first_lanes(W) {
        let idx = _mm256_set1_epi32((first % 8) as i32);
        let at = |v: &[__m256; 6], c: usize| _mm256_permutevar8x32_ps(v[c], idx);
        let src: [__m256; 6] = std::array::from_fn(|c| if first < 8 { at(&od[0], c) } else { at(&od[1], c) });
        for (h, v) in od.iter_mut().enumerate().take(halves) {
            let keep = lanes_of(valid >> (8 * h));
            for (x, &s) in v.iter_mut().zip(&src) {
                *x = _mm256_blendv_ps(s, *x, keep);
            }
        }
    }

    let (c0, c1) = (corners.0.to_array(), corners.1.to_array());
    let limit = _mm256_set1_ps(TERM_LIMIT);
    let (mut kz0m, mut kz1m, mut flipm) = (0u32, 0u32, 0u32);
    let mut inv_min = [_mm256_set1_ps(f32::INFINITY); 3];
    let mut inv_max = [_mm256_set1_ps(f32::NEG_INFINITY); 3];
    let mut lo_min = inv_min;
    let mut hi_max = inv_max;
    for (h, &[ox, oy, oz, dx, dy, dz]) in od.iter().enumerate().take(halves) {
        // The permuted axes: kz where |d| is largest (ties to the lower
        // axis, as `RayPrep::new`), kx and ky swapped when d[kz] < 0.
        let (ax, ay, az) = (abs(dx), abs(dy), abs(dz));
        let kz0 = _mm256_and_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(ax, ay), _mm256_cmp_ps::<_CMP_GE_OQ>(ax, az));
        let kz1 = _mm256_andnot_ps(kz0, _mm256_cmp_ps::<_CMP_GE_OQ>(ay, az));
        let pick = |x: __m256, y: __m256, z: __m256| _mm256_blendv_ps(_mm256_blendv_ps(z, y, kz1), x, kz0);
        let dkz = pick(dx, dy, dz);
        let dkx0 = pick(dy, dz, dx);
        let dky0 = pick(dz, dx, dy);
        let flip = _mm256_cmp_ps::<_CMP_LT_OQ>(dkz, zero);
        let dkx = _mm256_blendv_ps(dkx0, dky0, flip);
        let dky = _mm256_blendv_ps(dky0, dkx0, flip);

        // Box-test terms (see `RayPrep::new` and `node.rs`).
        let max_abs = _mm256_max_ps(ax, _mm256_max_ps(ay, az));
        let tiny = _mm256_mul_ps(max_abs, _mm256_set1_ps(f32::from_bits((127 - 40) << 23)));
        let mut inv = [zero; 3];
        let mut lo = [zero; 3];
        let mut hi = [zero; 3];
        for (a, (&o, &d)) in [ox, oy, oz].iter().zip(&[dx, dy, dz]).enumerate() {
            let small = _mm256_cmp_ps::<_CMP_LT_OQ>(abs(d), tiny);
            let clamped = _mm256_blendv_ps(d, _mm256_or_ps(tiny, _mm256_and_ps(d, sign)), small);
            let iv = _mm256_div_ps(_mm256_set1_ps(1.0), clamped);
            let m = _mm256_mul_ps(o, iv);
            let reach = _mm256_mul_ps(
                _mm256_max_ps(
                    abs(_mm256_sub_ps(_mm256_set1_ps(c0[a]), o)),
                    abs(_mm256_sub_ps(_mm256_set1_ps(c1[a]), o)),
                ),
                abs(iv),
            );
            let slack = _mm256_mul_ps(_mm256_add_ps(abs(m), reach), _mm256_set1_ps(B_SLACK));
            let neg_m = _mm256_xor_ps(m, sign);
            inv[a] = iv;
            lo[a] = _mm256_sub_ps(neg_m, slack);
            hi[a] = _mm256_add_ps(neg_m, slack);
        }

        // 1 / d[kz] is `inv` of axis kz: |d[kz]| is the largest component,
        // so the tiny clamp never applies there, and the division is the
        // same.
        let shear = [_mm256_div_ps(dkx, dkz), _mm256_div_ps(dky, dkz), pick(inv[0], inv[1], inv[2])];

        // Packets need every term well inside f32 (see `TERM_LIMIT`).
        let mut small = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
        for v in inv.iter().chain(&lo).chain(&hi) {
            small = _mm256_and_ps(small, _mm256_cmp_ps::<_CMP_LT_OQ>(abs(*v), limit));
        }
        if _mm256_movemask_ps(small) != 0xff {
            return Err(NoPacket::Incoherent);
        }

        let store = |to: &mut Lanes<W>, v: __m256| {
            // SAFETY: writes floats 8h..8h + 8 of `to` (h < W / 8),
            // 32-byte aligned (`Lanes` is 64-byte aligned).
            unsafe { _mm256_store_ps(to.0.as_mut_ptr().add(8 * h), v) };
        };
        for (a, o) in [ox, oy, oz].into_iter().enumerate() {
            store(&mut p.org[a], o);
            store(&mut p.inv[a], inv[a]);
            store(&mut p.lo[a], lo[a]);
            store(&mut p.hi[a], hi[a]);
            store(&mut p.shear[a], shear[a]);
            inv_min[a] = _mm256_min_ps(inv_min[a], inv[a]);
            inv_max[a] = _mm256_max_ps(inv_max[a], inv[a]);
            lo_min[a] = _mm256_min_ps(lo_min[a], lo[a]);
            hi_max[a] = _mm256_max_ps(hi_max[a], hi[a]);
        }
        kz0m |= (_mm256_movemask_ps(kz0) as u32) << (8 * h);
        kz1m |= (_mm256_movemask_ps(kz1) as u32) << (8 * h);
        flipm |= (_mm256_movemask_ps(flip) as u32) << (8 * h);
    }
    p.set_permutations(kz0m, kz1m, flipm);
    (p.near, p.far) = planes_of(signs, first);
    let hmin = |v: __m256| {
        let m = _mm_min_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let m = _mm_min_ps(m, _mm_movehl_ps(m, m));
        _mm_cvtss_f32(_mm_min_ss(m, _mm_shuffle_ps::<0b01>(m, m)))
    };
    let hmax = |v: __m256| {
        let m = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let m = _mm_max_ps(m, _mm_movehl_ps(m, m));
        _mm_cvtss_f32(_mm_max_ss(m, _mm_shuffle_ps::<0b01>(m, m)))
    };
    for a in 0..3 {
        p.inv_min[a] = hmin(inv_min[a]);
        p.inv_max[a] = hmax(inv_max[a]);
        p.lo_min[a] = hmin(lo_min[a]);
        p.hi_max[a] = hmax(hi_max[a]);
    }
    for v in [&mut p.inv_min, &mut p.inv_max, &mut p.lo_min, &mut p.hi_max] {
        v[3] = 0.0;
    }
    p.valid = valid;
    Ok(())
}

/// 8 rays (`repr(C)`: six floats each, origin first) as lanes: origin x,
/// y, z, then direction x, y, z, ray i in lane i. Two 4-float loads per
/// ray (floats 0–3 and 2–5) and 4×4 transposes in the register halves
/// (rays 0–3 in the low half, 4–7 in the high), instead of 48 inserts.
///
/// # Safety
/// The CPU must have AVX.
#[inline(always)]
unsafe fn transpose(r: &[Ray; 8]) -> [__m256; 6] {
    const _: () = assert!(size_of::<Ray>() == 24);
    let f = r.as_ptr() as *const f32;
    // SAFETY: AVX per the contract; every load reads 4 of the 48 floats
    // of `r` (the last, floats 44–47).
    unsafe {
        let pair = |i: usize, at: usize| _mm256_loadu2_m128(f.add(6 * (i + 4) + at), f.add(6 * i + at));
        let (a0, a1, a2, a3) = (pair(0, 0), pair(1, 0), pair(2, 0), pair(3, 0));
        let (b0, b1, b2, b3) = (pair(0, 2), pair(1, 2), pair(2, 2), pair(3, 2));
        let (t0, t1) = (_mm256_unpacklo_ps(a0, a1), _mm256_unpacklo_ps(a2, a3));
        let (t2, t3) = (_mm256_unpackhi_ps(a0, a1), _mm256_unpackhi_ps(a2, a3));
        let (u2, u3) = (_mm256_unpackhi_ps(b0, b1), _mm256_unpackhi_ps(b2, b3));
        [
            _mm256_shuffle_ps::<0x44>(t0, t1),
            _mm256_shuffle_ps::<0xee>(t0, t1),
            _mm256_shuffle_ps::<0x44>(t2, t3),
            _mm256_shuffle_ps::<0xee>(t2, t3),
            _mm256_shuffle_ps::<0x44>(u2, u3),
            _mm256_shuffle_ps::<0xee>(u2, u3),
        ]
    }
}
