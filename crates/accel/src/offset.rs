//! Moving a secondary ray's origin off the surface it leaves.
//!
//! Wächter & Binder, "A Fast and Robust Method for Avoiding
//! Self-Intersection", Ray Tracing Gems (2019), ch. 6: far from the world
//! origin the point is pushed a fixed number of ulps per unit of normal
//! (so the offset grows with the coordinates' magnitude, as their rounding
//! error does); near the origin, where ulps get tiny, by a small fixed
//! distance instead.
use glam::{Vec3, Vec4};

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
    let offset_axis = |p: f32, n: f32| -> f32 {
        if p.abs() < ORIGIN {
            return p + FLOAT_SCALE * n;
        }
        // Adding to the bit pattern moves |p| by that many ulps; the sign
        // of p decides whether that moves p up or down.
        let of_i = (INT_SCALE * n) as i32;
        let bits = p.to_bits() as i32;
        f32::from_bits(if p < 0.0 { bits - of_i } else { bits + of_i } as u32)
    };
    Vec3::new(offset_axis(p.x, n.x), offset_axis(p.y, n.y), offset_axis(p.z, n.z))
}

/// [`offset_ray_origin_unit`] for four points at once: `p` and `n` as x,
/// y and z lanes (lane `k` of each is one point and its normal), the
/// result likewise. Every lane gets the one-point function's bits: the
/// same IEEE operations, and the same integer steps on the bit patterns
/// (`n` is unit length or zero, so `INT_SCALE · n` lies well inside `i32`
/// and truncating it in SIMD equals `as i32`).
#[inline]
#[must_use]
pub fn offset_ray_origin_unit4(p: [Vec4; 3], n: [Vec4; 3]) -> [Vec4; 3] {
    let zero_normal = n[0].cmpeq(Vec4::ZERO) & n[1].cmpeq(Vec4::ZERO) & n[2].cmpeq(Vec4::ZERO);
    let finite = p[0].is_finite_mask() & p[1].is_finite_mask() & p[2].is_finite_mask();
    let keep = zero_normal | !finite;
    let axis = |k: usize| Vec4::select(keep, p[k], offset_axis4(p[k], n[k]));
    [axis(0), axis(1), axis(2)]
}

/// One axis of [`offset_ray_origin_unit4`] (for finite `p`).
#[inline(always)]
fn offset_axis4(p: Vec4, n: Vec4) -> Vec4 {
    let fixed = p + Vec4::splat(FLOAT_SCALE) * n;
    let scaled = Vec4::splat(INT_SCALE) * n;
    #[cfg(target_arch = "x86_64")]
    let (up, down) = {
        use std::arch::x86_64::{_mm_add_epi32, _mm_castps_si128, _mm_castsi128_ps, _mm_cvttps_epi32, _mm_sub_epi32};
        // SAFETY: SSE2 is part of every x86-64 CPU (the baseline target
        // enables it), so these instructions exist.
        unsafe {
            let of_i = _mm_cvttps_epi32(scaled.into());
            let bits = _mm_castps_si128(p.into());
            (
                Vec4::from(_mm_castsi128_ps(_mm_add_epi32(bits, of_i))),
                Vec4::from(_mm_castsi128_ps(_mm_sub_epi32(bits, of_i))),
            )
        }
    };
    #[cfg(not(target_arch = "x86_64"))]
    let (up, down) = {
        let step =
            |k: usize, sign: i32| f32::from_bits((p[k].to_bits() as i32).wrapping_add(sign * scaled[k] as i32) as u32);
        (
            Vec4::new(step(0, 1), step(1, 1), step(2, 1), step(3, 1)),
            Vec4::new(step(0, -1), step(1, -1), step(2, -1), step(3, -1)),
        )
    };
    let ulps = Vec4::select(p.cmplt(Vec4::ZERO), down, up);
    Vec4::select(p.abs().cmplt(Vec4::splat(ORIGIN)), fixed, ulps)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four lanes at a time against the one-point function, bit for bit,
    /// over points near and far from the origin, either sign, at the
    /// `ORIGIN` bound, non-finite, and normals unit, zero and signed zero.
    #[test]
    fn four_lanes_give_the_one_point_bits() {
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
        let lanes = |v: &[Vec3]| {
            [
                Vec4::new(v[0].x, v[1].x, v[2].x, v[3].x),
                Vec4::new(v[0].y, v[1].y, v[2].y, v[3].y),
                Vec4::new(v[0].z, v[1].z, v[2].z, v[3].z),
            ]
        };
        for (g, (p, n)) in points.chunks_exact(4).zip(normals.chunks_exact(4)).enumerate() {
            let got = offset_ray_origin_unit4(lanes(p), lanes(n));
            for k in 0..4 {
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
