//! Four hits at once: `f32` lanes (glam's `Vec4`, SSE on x86-64) and
//! vectors of them, with exactly the operations, in the order, that glam's
//! `Vec3` methods use, so that each lane gets the scalar code's bits
//! (every step is one IEEE operation, rounded the same in a lane as alone).
use glam::{BVec4A, Vec3, Vec4};

/// Hits per lane group.
pub(crate) const WIDTH: usize = 4;

/// One `f32` per hit.
pub(crate) type F4 = Vec4;
/// One flag per hit.
pub(crate) type M4 = BVec4A;

/// √x per lane, correctly rounded as `f32::sqrt`.
#[inline(always)]
pub(crate) fn sqrt(x: F4) -> F4 {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: SSE is part of every x86-64 CPU (the baseline target
        // enables it), so the instruction exists.
        F4::from(unsafe { std::arch::x86_64::_mm_sqrt_ps(x.into()) })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        x.sqrt()
    }
}

/// A vector per hit: x, y and z in lanes.
#[derive(Clone, Copy)]
pub(crate) struct V3 {
    pub x: F4,
    pub y: F4,
    pub z: F4,
}

impl V3 {
    pub const ZERO: V3 = V3 { x: F4::ZERO, y: F4::ZERO, z: F4::ZERO };

    #[inline(always)]
    pub fn splat(v: Vec3) -> V3 {
        V3 { x: F4::splat(v.x), y: F4::splat(v.y), z: F4::splat(v.z) }
    }

    /// Lane `k`'s vector.
    #[inline(always)]
    pub fn lane(self, k: usize) -> Vec3 {
        Vec3::new(self.x[k], self.y[k], self.z[k])
    }

    #[inline(always)]
    pub fn add(self, o: V3) -> V3 {
        V3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }

    #[inline(always)]
    pub fn sub(self, o: V3) -> V3 {
        V3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }

    /// Each component times the lane's `k` (glam's `Vec3 * f32`).
    #[inline(always)]
    pub fn scale(self, k: F4) -> V3 {
        V3 { x: self.x * k, y: self.y * k, z: self.z * k }
    }

    /// Each component over the lane's `k` (glam's `Vec3 / f32`).
    #[inline(always)]
    pub fn div(self, k: F4) -> V3 {
        V3 { x: self.x / k, y: self.y / k, z: self.z / k }
    }

    #[inline(always)]
    pub fn neg(self) -> V3 {
        V3 { x: -self.x, y: -self.y, z: -self.z }
    }

    /// `Vec3::dot`: (x·x′ + y·y′) + z·z′.
    #[inline(always)]
    pub fn dot(self, o: V3) -> F4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// `Vec3::cross`.
    #[inline(always)]
    pub fn cross(self, o: V3) -> V3 {
        V3 { x: self.y * o.z - o.y * self.z, y: self.z * o.x - o.z * self.x, z: self.x * o.y - o.x * self.y }
    }

    /// `Vec3::length`.
    #[inline(always)]
    pub fn length(self) -> F4 {
        sqrt(self.dot(self))
    }

    /// `Vec3::normalize`: times 1 / length.
    #[inline(always)]
    pub fn normalize(self) -> V3 {
        self.scale(F4::ONE / self.length())
    }

    /// `Vec3::normalize_or_zero`: zero where 1 / length is not finite and
    /// positive.
    #[inline(always)]
    pub fn normalize_or_zero(self) -> V3 {
        let rcp = F4::ONE / self.length();
        let ok = rcp.is_finite_mask() & rcp.cmpgt(F4::ZERO);
        V3::select(ok, self.scale(rcp), V3::ZERO)
    }

    /// Lanes where all three components are 0 (`Vec3 == Vec3::ZERO`).
    #[inline(always)]
    pub fn is_zero(self) -> M4 {
        self.x.cmpeq(F4::ZERO) & self.y.cmpeq(F4::ZERO) & self.z.cmpeq(F4::ZERO)
    }

    /// `yes` where `mask`, else `no`.
    #[inline(always)]
    pub fn select(mask: M4, yes: V3, no: V3) -> V3 {
        V3 { x: F4::select(mask, yes.x, no.x), y: F4::select(mask, yes.y, no.y), z: F4::select(mask, yes.z, no.z) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Vectors that stress rounding and the zero and non-finite cases.
    fn vectors() -> Vec<Vec3> {
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            f32::from_bits((rng >> 32) as u32)
        };
        let specials = [0.0, -0.0, 1e-40, -1e-40, 1e-20, 1e20, 3e38, f32::INFINITY, f32::NAN, 1.0, -0.5];
        let mut v: Vec<Vec3> =
            specials.iter().flat_map(|&a| specials.iter().map(move |&b| Vec3::new(a, b, 0.25))).collect();
        for _ in 0..4000 {
            let (x, y, z) = (next(), next(), next());
            // Raw bit patterns, and the same scaled into an ordinary range.
            v.push(Vec3::new(x, y, z));
            v.push(Vec3::new(x.fract(), (y * 1e-30).fract() - 0.5, z.signum() * 0.7));
        }
        v
    }

    /// The same bits, except that any NaN equals any NaN: Rust leaves a
    /// NaN result's payload unspecified, and LLVM may swap the operands of
    /// `a + b` (whose NaN x86 keeps), so the payload changes with the
    /// optimization level (release builds gave another one here).
    fn same_f32(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    fn same(a: Vec3, b: Vec3) -> bool {
        a.to_array().into_iter().zip(b.to_array()).all(|(a, b)| same_f32(a, b))
    }

    #[test]
    fn lanes_give_glams_bits() {
        let v = vectors();
        for (k, w) in v.chunks_exact(8).enumerate() {
            let (a, b) = (&w[..4], &w[4..]);
            let lanes = |s: &[Vec3]| V3 {
                x: F4::new(s[0].x, s[1].x, s[2].x, s[3].x),
                y: F4::new(s[0].y, s[1].y, s[2].y, s[3].y),
                z: F4::new(s[0].z, s[1].z, s[2].z, s[3].z),
            };
            let (la, lb) = (lanes(a), lanes(b));
            for i in 0..WIDTH {
                let (x, y) = (a[i], b[i]);
                let ctx = format!("group {k} lane {i}: {x} {y}");
                assert!(same(la.normalize_or_zero().lane(i), x.normalize_or_zero()), "{ctx}");
                assert!(same(la.normalize().lane(i), x * (1.0 / x.length())), "{ctx}");
                assert!(same_f32(la.dot(lb)[i], x.dot(y)), "{ctx}");
                assert!(same(la.cross(lb).lane(i), x.cross(y)), "{ctx}");
                assert!(same(la.scale(lb.x).lane(i), x * y.x), "{ctx}");
                assert!(same(la.div(lb.y).lane(i), x / y.y), "{ctx}");
                assert_eq!(la.is_zero().test(i), x == Vec3::ZERO, "{ctx}");
                assert!(same_f32(sqrt(la.x)[i], x.x.sqrt()), "{ctx}");
            }
        }
    }
}
