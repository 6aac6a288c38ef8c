//! Moving a secondary ray's origin off the surface it leaves.
//!
//! Wächter & Binder, "A Fast and Robust Method for Avoiding
//! Self-Intersection", Ray Tracing Gems (2019), ch. 6: far from the world
//! origin the point is pushed a fixed number of ulps per unit of normal
//! (so the offset grows with the coordinates' magnitude, as their rounding
//! error does); near the origin, where ulps get tiny, by a small fixed
//! distance instead.
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::{
    __m256, _CMP_EQ_OQ, _CMP_LT_OQ, _mm256_add_epi32, _mm256_add_ps, _mm256_and_ps, _mm256_andnot_ps, _mm256_blendv_ps,
    _mm256_castps_si256, _mm256_castsi256_ps, _mm256_cmp_ps, _mm256_cvttps_epi32, _mm256_mul_ps, _mm256_or_ps,
    _mm256_set1_epi32, _mm256_set1_ps, _mm256_setzero_ps, _mm256_sub_epi32,
};

use glam::Vec3;

/// Below this magnitude a coordinate is offset by a fixed distance.
const ORIGIN: f32 = 1.0 / 32.0;
/// The fixed distance, in world units per unit of normal, near the origin.
const FLOAT_SCALE: f32 = 1.0 / 65536.0;
/// The offset in ulps per unit of normal elsewhere.
const INT_SCALE: f32 = 256.0;

/// Moves `p` (world space, on a surface) off that surface toward the side
/// the geometric normal `n` points to, so that a ray leaving it toward the
/// `n` side does not hit the surface it starts on. `n` may have any length;
/// a zero or non-finite `n` (or a non-finite `p`) returns `p` unchanged.
///
/// The offset is about 256 ulps of each coordinate (at least 1/65536 world
/// units near the origin): enough for points computed in `f32` from a hit
/// (`origin + t·direction` or barycentric interpolation), and small enough
/// not to jump over real geometry further away than that.
#[inline]
#[must_use]
pub fn offset_ray_origin(p: Vec3, n: Vec3) -> Vec3 {
    offset_ray_origin_unit(p, n.normalize_or_zero())
}

/// [`offset_ray_origin`] for a normal already through
/// `Vec3::normalize_or_zero` (unit length, or zero), for callers that
/// normalize several normals at once: the same bits as
/// `offset_ray_origin(p, n)` for the `n` that was normalized.
#[inline]
#[must_use]
pub fn offset_ray_origin_unit(p: Vec3, n: Vec3) -> Vec3 {
    if n == Vec3::ZERO || !p.is_finite() {
        return p;
    }
    Vec3::new(offset_axis(p.x, n.x), offset_axis(p.y, n.y), offset_axis(p.z, n.z))
}

/// [`offset_ray_origin_unit`] for eight points at once, in AVX lanes: `p`
/// and `n` as x, y and z lanes (lane `k` of each is one point and its
/// normal), the result likewise. Every lane gets the one-point function's
/// bits: the same IEEE operations, and the same integer steps on the bit
/// patterns (`n` is unit length or zero, so `INT_SCALE · n` lies well
/// inside `i32` and truncating it in SIMD equals `as i32`).
///
/// # Safety
/// The CPU must have AVX2. (Code compiled for AVX2 calls it without
/// `unsafe`: there the compiler knows.)
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
#[must_use]
pub fn offset_ray_origin_unit_avx2(p: [__m256; 3], n: [__m256; 3]) -> [__m256; 3] {
    let zero = _mm256_setzero_ps();
    let zero_normal = _mm256_and_ps(
        _mm256_and_ps(_mm256_cmp_ps::<_CMP_EQ_OQ>(n[0], zero), _mm256_cmp_ps::<_CMP_EQ_OQ>(n[1], zero)),
        _mm256_cmp_ps::<_CMP_EQ_OQ>(n[2], zero),
    );
    let magnitude = |v: __m256| _mm256_and_ps(v, _mm256_castsi256_ps(_mm256_set1_epi32(i32::MAX)));
    let finite = |v: __m256| _mm256_cmp_ps::<_CMP_LT_OQ>(magnitude(v), _mm256_set1_ps(f32::INFINITY));
    let all_finite = _mm256_and_ps(_mm256_and_ps(finite(p[0]), finite(p[1])), finite(p[2]));
    // keep = zero_normal | !all_finite
    let keep = _mm256_or_ps(zero_normal, _mm256_andnot_ps(all_finite, _mm256_castsi256_ps(_mm256_set1_epi32(-1))));
    let axis = |p: __m256, n: __m256| {
        let fixed = _mm256_add_ps(p, _mm256_mul_ps(_mm256_set1_ps(FLOAT_SCALE), n));
        let of_i = _mm256_cvttps_epi32(_mm256_mul_ps(_mm256_set1_ps(INT_SCALE), n));
        let bits = _mm256_castps_si256(p);
        let up = _mm256_castsi256_ps(_mm256_add_epi32(bits, of_i));
        let down = _mm256_castsi256_ps(_mm256_sub_epi32(bits, of_i));
        let ulps = _mm256_blendv_ps(up, down, _mm256_cmp_ps::<_CMP_LT_OQ>(p, zero));
        let near = _mm256_cmp_ps::<_CMP_LT_OQ>(magnitude(p), _mm256_set1_ps(ORIGIN));
        _mm256_blendv_ps(_mm256_blendv_ps(ulps, fixed, near), p, keep)
    };
    [axis(p[0], n[0]), axis(p[1], n[1]), axis(p[2], n[2])]
}

/// One coordinate of [`offset_ray_origin_unit`] (for finite `p`).
#[inline(always)]
fn offset_axis(p: f32, n: f32) -> f32 {
    if p.abs() < ORIGIN {
        return p + FLOAT_SCALE * n;
    }
    // Adding to the bit pattern moves |p| by that many ulps; the sign of p
    // decides whether that moves p up or down.
    let of_i = (INT_SCALE * n) as i32;
    let bits = p.to_bits() as i32;
    f32::from_bits(if p < 0.0 { bits - of_i } else { bits + of_i } as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eight AVX2 lanes at a time against the one-point function, bit for bit,
    /// over points near and far from the origin, either sign, at the
    /// `ORIGIN` bound, non-finite, and normals unit, zero and signed zero.
    #[test]
    fn lanes_give_the_one_point_bits() {
        let mut rng = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 40) as f32 / (1u64 << 24) as f32
        };
        let coords = [
            0.0,
            -0.0,
            ORIGIN,
            -ORIGIN,
            ORIGIN * (1.0 - f32::EPSILON),
            1e-30,
            -1e-30,
            1.0,
            -1.0,
            3.5e5,
            -7e6,
            3e38,
            f32::MAX,
            f32::MIN_POSITIVE,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        let mut points = vec![];
        for &a in &coords {
            for &b in &coords {
                points.push(Vec3::new(a, b, 0.25));
            }
        }
        for _ in 0..20_000 {
            let scale = [1e-3, 0.05, 1.0, 100.0, 1e6][(next() * 5.0) as usize % 5];
            points.push(Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * scale);
        }
        let mut normals = vec![Vec3::ZERO, -Vec3::ZERO, Vec3::X, -Vec3::Y, Vec3::new(0.0, -0.0, 1.0)];
        while normals.len() < points.len() {
            normals.push(Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize_or_zero());
        }
        #[cfg(target_arch = "x86_64")]
        if is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2.
            unsafe { check_avx2(&points, &normals) };
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn check_avx2(points: &[Vec3], normals: &[Vec3]) {
        use std::arch::x86_64::{_mm256_loadu_ps, _mm256_storeu_ps};
        let lanes = |v: &[Vec3]| -> [__m256; 3] {
            std::array::from_fn(|a| {
                let x: [f32; 8] = std::array::from_fn(|k| v[k][a]);
                // SAFETY: `x` holds 8 floats.
                unsafe { _mm256_loadu_ps(x.as_ptr()) }
            })
        };
        for (g, (p, n)) in points.chunks_exact(8).zip(normals.chunks_exact(8)).enumerate() {
            let got = offset_ray_origin_unit_avx2(lanes(p), lanes(n)).map(|v| {
                let mut x = [0.0f32; 8];
                // SAFETY: `x` holds 8 floats.
                unsafe { _mm256_storeu_ps(x.as_mut_ptr(), v) };
                x
            });
            for k in 0..8 {
                let want = offset_ray_origin_unit(p[k], n[k]);
                let got = Vec3::new(got[0][k], got[1][k], got[2][k]);
                let same = want.to_array().iter().zip(got.to_array()).all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "group {g} lane {k}: p {} n {}: {want} against {got}", p[k], n[k]);
            }
        }
    }

    #[test]
    fn moves_toward_normal_side() {
        for p in [Vec3::new(0.0, 0.0, 0.0), Vec3::new(-3.0, 100.0, 0.01), Vec3::new(1e6, -1e6, 5.0)] {
            for n in [Vec3::X, -Vec3::Y, Vec3::new(1.0, 2.0, -3.0)] {
                let q = offset_ray_origin(p, n * 7.0);
                assert!((q - p).dot(n) > 0.0, "{p} {n} -> {q}");
            }
        }
    }

    #[test]
    fn grows_with_magnitude() {
        let small = offset_ray_origin(Vec3::new(1.0, 1.0, 1.0), Vec3::Z).z - 1.0;
        let big = offset_ray_origin(Vec3::new(1.0, 1.0, 1000.0), Vec3::Z).z - 1000.0;
        assert!(big > 500.0 * small, "{small} {big}");
    }

    #[test]
    fn degenerate_normal_keeps_point() {
        let p = Vec3::new(1.0, 2.0, 3.0);
        assert_eq!(offset_ray_origin(p, Vec3::ZERO), p);
        assert_eq!(offset_ray_origin(p, Vec3::NAN), p);
    }
}
