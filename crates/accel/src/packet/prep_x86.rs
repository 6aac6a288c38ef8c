//! The packet fill ([`PacketKernel::fill`](super::PacketKernel::fill))
//! with AVX2: the 8 rays' `RayPrep` terms computed lane-wise, one ray per
//! lane, straight into the packet.
//!
//! Each lane does the steps of `RayPrep::new` in the same order with the
//! same IEEE operations (select, divide, multiply, add, max; no fused
//! multiply-add), so every term is bit for bit the single query's; a test
//! checks the two against each other on rays that probe every branch.
use std::arch::x86_64::*;

use glam::Vec3;

use super::prep::{Lanes8, NoPacket, PacketPrep, TERM_LIMIT, WIDTH, first_lanes, planes_of};
use crate::Ray;
use crate::node::B_SLACK;
use crate::simd_x86::Avx2;

impl Avx2 {
    /// The packet fill through AVX2.
    pub(crate) fn fill_packet(
        self,
        p: &mut PacketPrep<WIDTH>,
        rays: &[Ray],
        corners: (Vec3, Vec3),
    ) -> Result<(), NoPacket> {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { fill_tf(p, rays, corners) }
    }
}

#[target_feature(enable = "avx2,fma")]
fn fill_tf(p: &mut PacketPrep<WIDTH>, rays: &[Ray], corners: (Vec3, Vec3)) -> Result<(), NoPacket> {
    debug_assert!(rays.len() <= WIDTH);
    let n = rays.len().min(WIDTH);
    // Lane i holds ray i; a short group is padded with zero rays (which
    // `valid` masks off) so that the lanes load without a branch.
    let mut padded = [Ray { origin: Vec3::ZERO, direction: Vec3::ZERO }; WIDTH];
    let r: &[Ray; WIDTH] = match rays.try_into() {
        Ok(full) => full,
        Err(_) => {
            padded[..n].copy_from_slice(&rays[..n]);
            &padded
        }
    };
    let lane = |f: fn(&Ray) -> f32| {
        _mm256_setr_ps(f(&r[0]), f(&r[1]), f(&r[2]), f(&r[3]), f(&r[4]), f(&r[5]), f(&r[6]), f(&r[7]))
    };
    let (mut ox, mut oy, mut oz) = (lane(|r| r.origin.x), lane(|r| r.origin.y), lane(|r| r.origin.z));
    let (mut dx, mut dy, mut dz) = (lane(|r| r.direction.x), lane(|r| r.direction.y), lane(|r| r.direction.z));
    let zero = _mm256_setzero_ps();
    let sign = _mm256_set1_ps(-0.0);
    let abs = |v: __m256| _mm256_andnot_ps(sign, v);
    let finite = |v: __m256| _mm256_cmp_ps::<_CMP_LT_OQ>(abs(v), _mm256_set1_ps(f32::INFINITY));

    // RayPrep::new's refusals: non-finite origin or direction, zero direction.
    let ok = _mm256_and_ps(
        _mm256_and_ps(_mm256_and_ps(finite(ox), finite(oy)), _mm256_and_ps(finite(oz), finite(dx))),
        _mm256_and_ps(finite(dy), finite(dz)),
    );
    let nonzero = _mm256_or_ps(
        _mm256_or_ps(_mm256_cmp_ps::<_CMP_NEQ_OQ>(dx, zero), _mm256_cmp_ps::<_CMP_NEQ_OQ>(dy, zero)),
        _mm256_cmp_ps::<_CMP_NEQ_OQ>(dz, zero),
    );
    let valid = (_mm256_movemask_ps(_mm256_and_ps(ok, nonzero)) as u32) & first_lanes(n);
    if valid == 0 {
        return Err(NoPacket::Empty);
    }
    // The near planes follow the direction signs: every valid ray's must
    // be the first's.
    let first = valid.trailing_zeros();
    let signs = [dx, dy, dz].map(|v| _mm256_movemask_ps(v) as u32);
    for s in signs {
        let want = if s & (1 << first) != 0 { valid } else { 0 };
        if (s & valid) != want {
            return Err(NoPacket::Incoherent);
        }
    }
    // Lanes without a valid ray take the first valid one's.
    let keep = _mm256_castsi256_ps(_mm256_cmpeq_epi32(
        _mm256_and_si256(_mm256_set1_epi32(valid as i32), _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128)),
        _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128),
    ));
    let idx = _mm256_set1_epi32(first as i32);
    let fill = |v: __m256| _mm256_blendv_ps(_mm256_permutevar8x32_ps(v, idx), v, keep);
    (ox, oy, oz, dx, dy, dz) = (fill(ox), fill(oy), fill(oz), fill(dx), fill(dy), fill(dz));

    // The permuted axes: kz where |d| is largest (ties to the lower axis,
    // as `RayPrep::new`), kx and ky swapped when d[kz] < 0.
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
    let (c0, c1) = (corners.0.to_array(), corners.1.to_array());
    let mut inv = [zero; 3];
    let mut lo = [zero; 3];
    let mut hi = [zero; 3];
    for (a, (&o, &d)) in [ox, oy, oz].iter().zip(&[dx, dy, dz]).enumerate() {
        let small = _mm256_cmp_ps::<_CMP_LT_OQ>(abs(d), tiny);
        let clamped = _mm256_blendv_ps(d, _mm256_or_ps(tiny, _mm256_and_ps(d, sign)), small);
        let iv = _mm256_div_ps(_mm256_set1_ps(1.0), clamped);
        let m = _mm256_mul_ps(o, iv);
        let reach = _mm256_mul_ps(
            _mm256_max_ps(abs(_mm256_sub_ps(_mm256_set1_ps(c0[a]), o)), abs(_mm256_sub_ps(_mm256_set1_ps(c1[a]), o))),
            abs(iv),
        );
        let slack = _mm256_mul_ps(_mm256_add_ps(abs(m), reach), _mm256_set1_ps(B_SLACK));
        let neg_m = _mm256_xor_ps(m, sign);
        inv[a] = iv;
        lo[a] = _mm256_sub_ps(neg_m, slack);
        hi[a] = _mm256_add_ps(neg_m, slack);
    }

    // 1 / d[kz] is `inv` of axis kz: |d[kz]| is the largest component, so
    // the tiny clamp never applies there, and the division is the same.
    let shear = [_mm256_div_ps(dkx, dkz), _mm256_div_ps(dky, dkz), pick(inv[0], inv[1], inv[2])];

    // Packets need every term well inside f32 (see `TERM_LIMIT`).
    let limit = _mm256_set1_ps(TERM_LIMIT);
    let mut small = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
    for v in inv.iter().chain(&lo).chain(&hi) {
        small = _mm256_and_ps(small, _mm256_cmp_ps::<_CMP_LT_OQ>(abs(*v), limit));
    }
    if _mm256_movemask_ps(small) != 0xff {
        return Err(NoPacket::Incoherent);
    }

    let store = |to: &mut Lanes8, v: __m256| {
        // SAFETY: writes the 8 floats of `to`, 32-byte aligned (`Lanes8`).
        unsafe { _mm256_store_ps(to.0.as_mut_ptr(), v) };
    };
    for (a, o) in [ox, oy, oz].into_iter().enumerate() {
        store(&mut p.org[a], o);
        store(&mut p.inv[a], inv[a]);
        store(&mut p.lo[a], lo[a]);
        store(&mut p.hi[a], hi[a]);
        store(&mut p.shear[a], shear[a]);
    }
    let kz0m = _mm256_movemask_ps(kz0) as u32;
    let kz1m = _mm256_movemask_ps(kz1) as u32;
    let flipm = _mm256_movemask_ps(flip) as u32;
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
        p.inv_min[a] = hmin(inv[a]);
        p.inv_max[a] = hmax(inv[a]);
        p.lo_min[a] = hmin(lo[a]);
        p.hi_max[a] = hmax(hi[a]);
    }
    for v in [&mut p.inv_min, &mut p.inv_max, &mut p.lo_min, &mut p.hi_max] {
        v[3] = 0.0;
    }
    p.valid = valid;
    Ok(())
}
