//! Eight hits at once in AVX lanes: `f32` lanes and vectors of them, with
//! exactly the operations, in the order, that glam's `Vec3` methods use,
//! so that each lane gets the scalar code's bits (every step is one IEEE
//! operation, rounded the same in a lane as alone; nothing is fused).
//!
//! Eight lanes, because the frames, the light loop and the camera rays are
//! bound by divides and square roots, and on the CPUs measured a 256-bit
//! divide or square root costs what a 128-bit one does. Written with the
//! AVX intrinsics: left to the autovectorizer, the same arithmetic on
//! `[f32; 8]` came out partly scalar.
//!
//! An [`F8`] or [`M8`] is made only by functions compiled for AVX2 and
//! FMA, which can run only on a CPU that has them (their callers prove it
//! with `row::Avx2Rows`); so where one exists, its operators may use AVX.
use std::arch::x86_64::{
    __m256, _CMP_EQ_OQ, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _mm256_add_ps, _mm256_and_ps, _mm256_andnot_ps,
    _mm256_blendv_ps, _mm256_castsi256_ps, _mm256_cmp_ps, _mm256_div_ps, _mm256_loadu_ps, _mm256_movemask_ps,
    _mm256_mul_ps, _mm256_or_ps, _mm256_set1_epi32, _mm256_set1_ps, _mm256_sqrt_ps, _mm256_storeu_ps, _mm256_sub_ps,
    _mm256_xor_ps,
};
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use glam::Vec3;

/// Hits per lane group.
pub(crate) const WIDTH: usize = 8;

/// One `f32` per hit.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F8(__m256);

/// One flag per hit: all bits set, or none (a vector compare's result).
#[derive(Clone, Copy, Debug)]
pub(crate) struct M8(__m256);

// The operators below use AVX without a `target_feature` of their own (an
// operator cannot have one): their operands exist, so the CPU has AVX (see
// the module docs). They are always inlined into the AVX2 functions that
// use them, where the intrinsics inline too.
macro_rules! binary {
    ($trait:ident, $method:ident, $intrinsic:ident) => {
        impl $trait for F8 {
            type Output = F8;
            #[inline(always)]
            fn $method(self, o: F8) -> F8 {
                // SAFETY: an `F8` exists, so the CPU has AVX.
                F8(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    };
}

binary!(Add, add, _mm256_add_ps);
binary!(Sub, sub, _mm256_sub_ps);
binary!(Mul, mul, _mm256_mul_ps);
binary!(Div, div, _mm256_div_ps);

impl Neg for F8 {
    type Output = F8;
    /// The sign bit flipped, as `-x` does.
    #[inline(always)]
    fn neg(self) -> F8 {
        // SAFETY: an `F8` exists, so the CPU has AVX.
        F8(unsafe { _mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)) })
    }
}

impl F8 {
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub fn splat(x: f32) -> F8 {
        F8(_mm256_set1_ps(x))
    }

    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub fn from_array(a: [f32; WIDTH]) -> F8 {
        // SAFETY: `a` holds WIDTH floats.
        F8(unsafe { _mm256_loadu_ps(a.as_ptr()) })
    }

    /// Lane `k` is `f(k)`.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub fn from_fn(f: impl FnMut(usize) -> f32) -> F8 {
        F8::from_array(std::array::from_fn(f))
    }

    /// The first [`WIDTH`] entries of `s`.
    ///
    /// # Panics
    /// If `s` is shorter.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub fn load(s: &[f32]) -> F8 {
        let s = &s[..WIDTH];
        // SAFETY: `s` holds WIDTH floats.
        F8(unsafe { _mm256_loadu_ps(s.as_ptr()) })
    }

    /// Into the first [`WIDTH`] entries of `s`.
    ///
    /// # Panics
    /// If `s` is shorter.
    #[inline(always)]
    pub fn store(self, s: &mut [f32]) {
        let s = &mut s[..WIDTH];
        // SAFETY: `s` holds WIDTH floats; an `F8` exists, so the CPU has AVX.
        unsafe { _mm256_storeu_ps(s.as_mut_ptr(), self.0) }
    }

    #[inline(always)]
    pub fn to_array(self) -> [f32; WIDTH] {
        let mut a = [0.0; WIDTH];
        self.store(&mut a);
        a
    }

    /// The raw vector, for AVX code elsewhere.
    #[inline(always)]
    pub fn raw(self) -> __m256 {
        self.0
    }

    /// Wraps a vector that AVX code made.
    #[inline(always)]
    pub fn from_raw(v: __m256) -> F8 {
        F8(v)
    }

    /// √x per lane, correctly rounded as `f32::sqrt`.
    #[inline(always)]
    pub fn sqrt(self) -> F8 {
        // SAFETY: an `F8` exists, so the CPU has AVX.
        F8(unsafe { _mm256_sqrt_ps(self.0) })
    }

    /// `a < b` and the like: false where either is NaN (the ordered,
    /// quiet compares, as Rust's operators).
    #[inline(always)]
    fn compare<const OP: i32>(self, o: F8) -> M8 {
        // SAFETY: an `F8` exists, so the CPU has AVX.
        M8(unsafe { _mm256_cmp_ps::<OP>(self.0, o.0) })
    }

    #[inline(always)]
    pub fn cmpeq(self, o: F8) -> M8 {
        self.compare::<_CMP_EQ_OQ>(o)
    }

    #[inline(always)]
    pub fn cmplt(self, o: F8) -> M8 {
        self.compare::<_CMP_LT_OQ>(o)
    }

    #[inline(always)]
    pub fn cmple(self, o: F8) -> M8 {
        self.compare::<_CMP_LE_OQ>(o)
    }

    #[inline(always)]
    pub fn cmpgt(self, o: F8) -> M8 {
        self.compare::<_CMP_GT_OQ>(o)
    }

    #[inline(always)]
    pub fn cmpge(self, o: F8) -> M8 {
        self.compare::<_CMP_GE_OQ>(o)
    }

    /// `f32::is_finite` per lane: |x| < ∞.
    #[inline(always)]
    pub fn is_finite_mask(self) -> M8 {
        // SAFETY: an `F8` exists, so the CPU has AVX (and AVX2, which made it).
        let magnitude = F8(unsafe { _mm256_and_ps(self.0, _mm256_castsi256_ps(_mm256_set1_epi32(i32::MAX))) });
        // SAFETY: as above.
        magnitude.cmplt(F8(unsafe { _mm256_set1_ps(f32::INFINITY) }))
    }

    /// `yes` where `mask`, else `no`.
    #[inline(always)]
    pub fn select(mask: M8, yes: F8, no: F8) -> F8 {
        // SAFETY: an `M8` exists, so the CPU has AVX.
        F8(unsafe { _mm256_blendv_ps(no.0, yes.0, mask.0) })
    }

    /// `self` where `mask`, else 0.
    #[inline(always)]
    pub fn or_zero(self, mask: M8) -> F8 {
        // SAFETY: an `F8` exists, so the CPU has AVX.
        F8(unsafe { _mm256_and_ps(mask.0, self.0) })
    }
}

impl M8 {
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub fn all() -> M8 {
        M8(_mm256_castsi256_ps(_mm256_set1_epi32(-1)))
    }

    /// Lane `k`'s flag.
    #[inline(always)]
    pub fn test(self, k: usize) -> bool {
        // SAFETY: an `M8` exists, so the CPU has AVX.
        (unsafe { _mm256_movemask_ps(self.0) } >> k) & 1 == 1
    }
}

impl BitAnd for M8 {
    type Output = M8;
    #[inline(always)]
    fn bitand(self, o: M8) -> M8 {
        // SAFETY: an `M8` exists, so the CPU has AVX.
        M8(unsafe { _mm256_and_ps(self.0, o.0) })
    }
}

impl BitOr for M8 {
    type Output = M8;
    #[inline(always)]
    fn bitor(self, o: M8) -> M8 {
        // SAFETY: an `M8` exists, so the CPU has AVX.
        M8(unsafe { _mm256_or_ps(self.0, o.0) })
    }
}

impl Not for M8 {
    type Output = M8;
    #[inline(always)]
    fn not(self) -> M8 {
        // SAFETY: an `M8` exists, so the CPU has AVX (and AVX2, which made it).
        M8(unsafe { _mm256_andnot_ps(self.0, _mm256_castsi256_ps(_mm256_set1_epi32(-1))) })
    }
}

/// A vector per hit: x, y and z in lanes.
#[derive(Clone, Copy)]
pub(crate) struct V3 {
    pub x: F8,
    pub y: F8,
    pub z: F8,
}

impl V3 {
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub fn splat(v: Vec3) -> V3 {
        V3 { x: F8::splat(v.x), y: F8::splat(v.y), z: F8::splat(v.z) }
    }

    /// Lane `k` is `f(k)`.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub fn from_fn(f: impl FnMut(usize) -> Vec3) -> V3 {
        let v: [Vec3; WIDTH] = std::array::from_fn(f);
        V3 { x: F8::from_fn(|k| v[k].x), y: F8::from_fn(|k| v[k].y), z: F8::from_fn(|k| v[k].z) }
    }

    /// The lanes' vectors.
    #[cfg(test)]
    pub fn to_vecs(self) -> [Vec3; WIDTH] {
        let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
        std::array::from_fn(|k| Vec3::new(x[k], y[k], z[k]))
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
    pub fn scale(self, k: F8) -> V3 {
        V3 { x: self.x * k, y: self.y * k, z: self.z * k }
    }

    /// Each component over the lane's `k` (glam's `Vec3 / f32`).
    #[inline(always)]
    pub fn div(self, k: F8) -> V3 {
        V3 { x: self.x / k, y: self.y / k, z: self.z / k }
    }

    #[inline(always)]
    pub fn neg(self) -> V3 {
        V3 { x: -self.x, y: -self.y, z: -self.z }
    }

    /// `Vec3::dot`: (x·x′ + y·y′) + z·z′.
    #[inline(always)]
    pub fn dot(self, o: V3) -> F8 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// `Vec3::cross`.
    #[inline(always)]
    pub fn cross(self, o: V3) -> V3 {
        V3 { x: self.y * o.z - o.y * self.z, y: self.z * o.x - o.z * self.x, z: self.x * o.y - o.x * self.y }
    }

    /// `Vec3::length`.
    #[inline(always)]
    pub fn length(self) -> F8 {
        self.dot(self).sqrt()
    }

    /// `Vec3::normalize`: times 1 / length.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub fn normalize(self) -> V3 {
        self.scale(F8::splat(1.0) / self.length())
    }

    /// `Vec3::normalize_or_zero`: zero where 1 / length is not finite and
    /// positive.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub fn normalize_or_zero(self) -> V3 {
        let rcp = F8::splat(1.0) / self.length();
        let ok = rcp.is_finite_mask() & rcp.cmpgt(F8::splat(0.0));
        let v = self.scale(rcp);
        V3 { x: v.x.or_zero(ok), y: v.y.or_zero(ok), z: v.z.or_zero(ok) }
    }

    /// Lanes where all three components are 0 (`Vec3 == Vec3::ZERO`).
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub fn is_zero(self) -> M8 {
        let zero = F8::splat(0.0);
        self.x.cmpeq(zero) & self.y.cmpeq(zero) & self.z.cmpeq(zero)
    }

    /// `yes` where `mask`, else `no`.
    #[inline(always)]
    pub fn select(mask: M8, yes: V3, no: V3) -> V3 {
        V3 { x: F8::select(mask, yes.x, no.x), y: F8::select(mask, yes.y, no.y), z: F8::select(mask, yes.z, no.z) }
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
        let Some(cpu) = crate::row::Avx2Rows::detect() else {
            eprintln!("no AVX2 and FMA on this CPU: the lanes are never used here");
            return;
        };
        // SAFETY: `cpu` exists, so the CPU has AVX2 and FMA.
        unsafe { check_lanes(cpu) }
    }

    #[target_feature(enable = "avx2,fma")]
    fn check_lanes(_: crate::row::Avx2Rows) {
        let v = vectors();
        for (k, w) in v.chunks_exact(2 * WIDTH).enumerate() {
            let (a, b) = w.split_at(WIDTH);
            let (la, lb) = (V3::from_fn(|i| a[i]), V3::from_fn(|i| b[i]));
            let unit = la.normalize_or_zero();
            let picked = F8::select(la.x.cmplt(lb.x), la.y, lb.y).to_array();
            for i in 0..WIDTH {
                let (x, y) = (a[i], b[i]);
                let ctx = format!("group {k} lane {i}: {x} {y}");
                assert!(same(la.to_vecs()[i], x), "{ctx}");
                assert!(same(unit.to_vecs()[i], x.normalize_or_zero()), "{ctx}");
                assert_eq!(unit.is_zero().test(i), x.normalize_or_zero() == Vec3::ZERO, "{ctx}");
                assert!(same(la.normalize().to_vecs()[i], x * (1.0 / x.length())), "{ctx}");
                assert!(same_f32(la.dot(lb).to_array()[i], x.dot(y)), "{ctx}");
                assert!(same(la.cross(lb).to_vecs()[i], x.cross(y)), "{ctx}");
                assert!(same(la.scale(lb.x).to_vecs()[i], x * y.x), "{ctx}");
                assert!(same(la.div(lb.y).to_vecs()[i], x / y.y), "{ctx}");
                assert!(same(la.add(lb).to_vecs()[i], x + y) && same(la.sub(lb).to_vecs()[i], x - y), "{ctx}");
                assert!(same(la.neg().to_vecs()[i], -x), "{ctx}");
                assert_eq!(la.is_zero().test(i), x == Vec3::ZERO, "{ctx}");
                assert!(same_f32(la.x.sqrt().to_array()[i], x.x.sqrt()), "{ctx}");
                let (p, q) = (x.x, y.x);
                assert_eq!(la.x.cmplt(lb.x).test(i), p < q, "{ctx}");
                assert_eq!(la.x.cmple(lb.x).test(i), p <= q, "{ctx}");
                assert_eq!((!la.x.cmple(lb.x)).test(i), p > q || p.is_nan() || q.is_nan(), "{ctx}");
                assert_eq!(la.x.cmpgt(lb.x).test(i), p > q, "{ctx}");
                assert_eq!(la.x.cmpge(lb.x).test(i), p >= q, "{ctx}");
                assert_eq!(la.x.cmpeq(lb.x).test(i), p == q, "{ctx}");
                assert_eq!((la.x.cmpeq(lb.x) | la.x.cmpgt(lb.x)).test(i), p >= q, "{ctx}");
                assert_eq!(la.x.is_finite_mask().test(i), p.is_finite(), "{ctx}");
                assert!(M8::all().test(i), "{ctx}");
                assert_eq!(picked[i].to_bits(), if p < q { x.y } else { y.y }.to_bits(), "{ctx}");
            }
        }
    }
}
