//! Moving a secondary ray's origin off the surface it leaves.
//!
//! Wächter & Binder, "A Fast and Robust Method for Avoiding
//! Self-Intersection", Ray Tracing Gems (2019), ch. 6: far from the world
//! origin the point is pushed a fixed number of ulps per unit of normal
//! (so the offset grows with the coordinates' magnitude, as their rounding
//! error does); near the origin, where ulps get tiny, by a small fixed
//! distance instead.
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

#[cfg(test)]
mod tests {
    use super::*;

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
