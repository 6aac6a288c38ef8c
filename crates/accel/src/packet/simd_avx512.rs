//! Packets of 16 rays with AVX-512F: the fill, the per-ray box test and
//! the leaf test with the 16 rays in one 512-bit register, each lane doing
//! the steps of its AVX2 counterpart (`prep_x86.rs`, `simd_x86.rs`) with
//! the same IEEE operations in the same order, so every ray's answer is
//! still its single query's. The whole-packet interval test is the AVX2
//! one (it has the 8 children in the lanes, whatever the packet's width).
//!
//! Masks are AVX-512's own `__mmask16`, so no compare is turned into a
//! vector and back. Only AVX-512F instructions are used (bitwise float
//! operations go through the integer forms, which need no AVX-512DQ).
use std::arch::x86_64::*;

use glam::Vec3;

use super::prep::{Lanes, NoPacket, PacketPrep, TERM_LIMIT, WIDE, first_lanes, planes_of};
use super::simd_x86::{cull_avx2, reaching_avx2};
use super::{Entry, PacketKernel, RayHits, closest, occluded, portable};
use crate::Ray;
use crate::layout::TriBlock;
use crate::node::{B_SLACK, Node, T_SLACK};
use crate::simd_x86::Avx2;
use crate::traverse::{Kernel, Stack, Tree};
use crate::watertight::{LaneHit, RayPrep, edge_functions_f64};

/// Proof that this CPU has AVX-512F (and AVX2 and FMA): made only by
/// [`Avx512::detect`]. Single rays (a packet's ray that goes on alone)
/// take the AVX2 kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Avx512 {
    avx2: Avx2,
}

impl Avx512 {
    /// `Some` exactly when the CPU can run the 16-ray packets.
    pub(crate) fn detect() -> Option<Avx512> {
        let avx2 = Avx2::detect()?;
        is_x86_feature_detected!("avx512f").then_some(Avx512 { avx2 })
    }
}

impl Kernel for Avx512 {
    #[inline(always)]
    fn node(self, node: &Node, r: &RayPrep, t_max: f32) -> (u32, [f32; 8]) {
        Kernel::node(self.avx2, node, r, t_max)
    }
    #[inline(always)]
    fn closest(self, block: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> Option<(usize, LaneHit)> {
        Kernel::closest(self.avx2, block, lanes, r, t_max)
    }
    #[inline(always)]
    fn any(self, block: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> bool {
        Kernel::any(self.avx2, block, lanes, r, t_max)
    }
}

type Lanes16 = Lanes<WIDE>;

impl PacketKernel<WIDE> for Avx512 {
    #[inline(always)]
    fn fill(self, p: &mut PacketPrep<WIDE>, rays: &[Ray], corners: (Vec3, Vec3)) -> Result<(), NoPacket> {
        // SAFETY: `self` exists, so the CPU has AVX-512F, AVX2 and FMA.
        unsafe { fill_tf(p, rays, corners) }
    }
    #[inline(always)]
    fn cull(self, node: &Node, p: &PacketPrep<WIDE>, t_max_ub: f32) -> u8 {
        // SAFETY: as above (AVX2 and FMA).
        unsafe { cull_avx2(node, p, t_max_ub) }
    }
    #[inline(always)]
    fn reaching(self, rays: u32, dist: f32, grown: &Lanes16) -> (u32, f32) {
        // In two 8-ray halves.
        // SAFETY: as above (AVX2 and FMA).
        unsafe { reaching_avx2(rays, dist, grown) }
    }
    #[inline(always)]
    fn lanes(
        self,
        node: &Node,
        p: &PacketPrep<WIDE>,
        children: u8,
        rays: u32,
        t_max: &Lanes16,
    ) -> ([u32; 8], [f32; 8]) {
        // SAFETY: as above.
        unsafe { lanes_avx512(node, p, children, rays, t_max) }
    }
    #[inline(always)]
    fn triangle(
        self,
        block: &TriBlock,
        lane: usize,
        p: &PacketPrep<WIDE>,
        rays: u32,
        t_max: &Lanes16,
    ) -> RayHits<WIDE> {
        if !p.shared_k {
            return portable::triangle(block, lane, p, rays, t_max);
        }
        // SAFETY: as above.
        unsafe { triangle_avx512(block, lane, p, rays, t_max) }
    }
    fn closest_walk(
        self,
        tree: Tree,
        p: &PacketPrep<WIDE>,
        t_max: f32,
        stack: &mut Stack<Entry>,
        single: &mut Stack,
    ) -> [Option<(usize, LaneHit)>; WIDE] {
        // SAFETY: as above.
        unsafe { closest_tf(self, tree, p, t_max, stack, single) }
    }
    fn occluded_walk(
        self,
        tree: Tree,
        p: &PacketPrep<WIDE>,
        t_max: &[f32; WIDE],
        stack: &mut Stack<Entry>,
        single: &mut Stack,
    ) -> u32 {
        // SAFETY: as above.
        unsafe { occluded_tf(self, tree, p, t_max, stack, single) }
    }
}

#[target_feature(enable = "avx512f,avx2,fma")]
fn closest_tf(
    k: Avx512,
    tree: Tree,
    p: &PacketPrep<WIDE>,
    t_max: f32,
    stack: &mut Stack<Entry>,
    single: &mut Stack,
) -> [Option<(usize, LaneHit)>; WIDE] {
    closest::closest_packet(k, tree, p, t_max, stack, single)
}

#[target_feature(enable = "avx512f,avx2,fma")]
fn occluded_tf(
    k: Avx512,
    tree: Tree,
    p: &PacketPrep<WIDE>,
    t_max: &[f32; WIDE],
    stack: &mut Stack<Entry>,
    single: &mut Stack,
) -> u32 {
    occluded::occluded_packet(k, tree, p, t_max, stack, single)
}

/// `|v|` per lane.
///
/// # Safety
/// The CPU must have AVX-512F; so for every `unsafe fn` below.
#[inline(always)]
unsafe fn abs(v: __m512) -> __m512 {
    // SAFETY: AVX-512F per this function's contract.
    unsafe { _mm512_abs_ps(v) }
}

/// `v` with its sign bits flipped by `bits` (`-0.0` lanes flip).
#[inline(always)]
unsafe fn xor(v: __m512, bits: __m512) -> __m512 {
    // SAFETY: AVX-512F per the contract of `abs`.
    unsafe { _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(v), _mm512_castps_si512(bits))) }
}

/// `prep_x86::fill_tf` for 16 lanes: `RayPrep::new`'s steps lane-wise.
#[target_feature(enable = "avx512f,avx2,fma")]
fn fill_tf(p: &mut PacketPrep<WIDE>, rays: &[Ray], corners: (Vec3, Vec3)) -> Result<(), NoPacket> {
    debug_assert!(rays.len() <= WIDE);
    let n = rays.len().min(WIDE);
    let mut padded = [Ray { origin: Vec3::ZERO, direction: Vec3::ZERO }; WIDE];
    let r: &[Ray; WIDE] = match rays.try_into() {
        Ok(full) => full,
        Err(_) => {
            padded[..n].copy_from_slice(&rays[..n]);
            &padded
        }
    };
    // Component c of ray i is float 6i + c of the rays (`Ray` is
    // `repr(C)`, two `Vec3`s): the 96 floats in six registers, and per
    // component one two-register permute for each third of them, merged.
    let base = r.as_ptr() as *const f32;
    // SAFETY: the six loads read the 96 floats of `r`.
    let all: [__m512; 6] = std::array::from_fn(|k| unsafe { _mm512_loadu_ps(base.add(16 * k)) });
    let at = _mm512_setr_epi32(0, 6, 12, 18, 24, 30, 36, 42, 48, 54, 60, 66, 72, 78, 84, 90);
    let lane = |c: i32| {
        let i = _mm512_add_epi32(at, _mm512_set1_epi32(c));
        let idx = _mm512_and_si512(i, _mm512_set1_epi32(31));
        let second = _mm512_cmpge_epi32_mask(i, _mm512_set1_epi32(32));
        let third = _mm512_cmpge_epi32_mask(i, _mm512_set1_epi32(64));
        let a = _mm512_permutex2var_ps(all[0], idx, all[1]);
        let b = _mm512_permutex2var_ps(all[2], idx, all[3]);
        let c = _mm512_permutex2var_ps(all[4], idx, all[5]);
        _mm512_mask_blend_ps(third, _mm512_mask_blend_ps(second, a, b), c)
    };
    let (mut ox, mut oy, mut oz) = (lane(0), lane(1), lane(2));
    let (mut dx, mut dy, mut dz) = (lane(3), lane(4), lane(5));
    // SAFETY (for the helpers): this function enables AVX-512F.
    let (abs, xor) = (|v| unsafe { abs(v) }, |v, b| unsafe { xor(v, b) });
    let zero = _mm512_setzero_ps();
    let sign = _mm512_set1_ps(-0.0);
    let finite = |v: __m512| _mm512_cmp_ps_mask::<_CMP_LT_OQ>(abs(v), _mm512_set1_ps(f32::INFINITY));

    let ok = finite(ox) & finite(oy) & finite(oz) & finite(dx) & finite(dy) & finite(dz);
    let nonzero = _mm512_cmp_ps_mask::<_CMP_NEQ_OQ>(dx, zero)
        | _mm512_cmp_ps_mask::<_CMP_NEQ_OQ>(dy, zero)
        | _mm512_cmp_ps_mask::<_CMP_NEQ_OQ>(dz, zero);
    let valid = u32::from(ok & nonzero) & first_lanes(n);
    if valid == 0 {
        return Err(NoPacket::Empty);
    }
    let first = valid.trailing_zeros();
    let sign_bits = _mm512_set1_epi32(i32::MIN);
    let signs = [dx, dy, dz].map(|v| u32::from(_mm512_test_epi32_mask(_mm512_castps_si512(v), sign_bits)));
    for s in signs {
        let want = if s & (1 << first) != 0 { valid } else { 0 };
        if (s & valid) != want {
            return Err(NoPacket::Incoherent);
        }
    }
    let keep = valid as __mmask16;
    let idx = _mm512_set1_epi32(first as i32);
    let fill = |v: __m512| _mm512_mask_blend_ps(keep, _mm512_permutexvar_ps(idx, v), v);
    (ox, oy, oz, dx, dy, dz) = (fill(ox), fill(oy), fill(oz), fill(dx), fill(dy), fill(dz));

    let (ax, ay, az) = (abs(dx), abs(dy), abs(dz));
    let kz0 = _mm512_cmp_ps_mask::<_CMP_GE_OQ>(ax, ay) & _mm512_cmp_ps_mask::<_CMP_GE_OQ>(ax, az);
    let kz1 = !kz0 & _mm512_cmp_ps_mask::<_CMP_GE_OQ>(ay, az);
    let pick = |x, y, z| _mm512_mask_blend_ps(kz0, _mm512_mask_blend_ps(kz1, z, y), x);
    let dkz = pick(dx, dy, dz);
    let dkx0 = pick(dy, dz, dx);
    let dky0 = pick(dz, dx, dy);
    let flip = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(dkz, zero);
    let dkx = _mm512_mask_blend_ps(flip, dkx0, dky0);
    let dky = _mm512_mask_blend_ps(flip, dky0, dkx0);
    let shear = [_mm512_div_ps(dkx, dkz), _mm512_div_ps(dky, dkz), _mm512_div_ps(_mm512_set1_ps(1.0), dkz)];

    let max_abs = _mm512_max_ps(ax, _mm512_max_ps(ay, az));
    let tiny = _mm512_mul_ps(max_abs, _mm512_set1_ps(f32::from_bits((127 - 40) << 23)));
    let (c0, c1) = (corners.0.to_array(), corners.1.to_array());
    let mut inv = [zero; 3];
    let mut lo = [zero; 3];
    let mut hi = [zero; 3];
    for (a, (&o, &d)) in [ox, oy, oz].iter().zip(&[dx, dy, dz]).enumerate() {
        let small = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(abs(d), tiny);
        // tiny with d's sign: tiny ≥ 0, so `|` of the sign bit is the
        // AVX2 path's `or(tiny, and(d, sign))`.
        let d_sign = _mm512_and_si512(_mm512_castps_si512(d), sign_bits);
        let signed_tiny = _mm512_castsi512_ps(_mm512_or_si512(_mm512_castps_si512(tiny), d_sign));
        let clamped = _mm512_mask_blend_ps(small, d, signed_tiny);
        let iv = _mm512_div_ps(_mm512_set1_ps(1.0), clamped);
        let m = _mm512_mul_ps(o, iv);
        let reach = _mm512_mul_ps(
            _mm512_max_ps(abs(_mm512_sub_ps(_mm512_set1_ps(c0[a]), o)), abs(_mm512_sub_ps(_mm512_set1_ps(c1[a]), o))),
            abs(iv),
        );
        let slack = _mm512_mul_ps(_mm512_add_ps(abs(m), reach), _mm512_set1_ps(B_SLACK));
        let neg_m = xor(m, sign);
        inv[a] = iv;
        lo[a] = _mm512_sub_ps(neg_m, slack);
        hi[a] = _mm512_add_ps(neg_m, slack);
    }

    let limit = _mm512_set1_ps(TERM_LIMIT);
    let mut small: __mmask16 = 0xffff;
    for v in inv.iter().chain(&lo).chain(&hi) {
        small &= _mm512_cmp_ps_mask::<_CMP_LT_OQ>(abs(*v), limit);
    }
    if small != 0xffff {
        return Err(NoPacket::Incoherent);
    }

    let store = |to: &mut Lanes16, v: __m512| {
        // SAFETY: writes the 16 floats of `to`, 64-byte aligned (`Lanes`).
        unsafe { _mm512_store_ps(to.0.as_mut_ptr(), v) };
    };
    for (a, o) in [ox, oy, oz].into_iter().enumerate() {
        store(&mut p.org[a], o);
        store(&mut p.inv[a], inv[a]);
        store(&mut p.lo[a], lo[a]);
        store(&mut p.hi[a], hi[a]);
        store(&mut p.shear[a], shear[a]);
    }
    p.set_permutations(u32::from(kz0), u32::from(kz1), u32::from(flip));
    (p.near, p.far) = planes_of(signs, first);
    for a in 0..3 {
        p.inv_min[a] = _mm512_reduce_min_ps(inv[a]);
        p.inv_max[a] = _mm512_reduce_max_ps(inv[a]);
        p.lo_min[a] = _mm512_reduce_min_ps(lo[a]);
        p.hi_max[a] = _mm512_reduce_max_ps(hi[a]);
    }
    for v in [&mut p.inv_min, &mut p.inv_max, &mut p.lo_min, &mut p.hi_max] {
        v[3] = 0.0;
    }
    p.valid = valid;
    Ok(())
}

/// `simd_x86::lanes_avx2` with 16 rays in the lanes.
#[allow(clippy::needless_range_loop)] // a indexes several arrays alike
#[inline(always)]
unsafe fn lanes_avx512(
    n: &Node,
    p: &PacketPrep<WIDE>,
    children: u8,
    rays: u32,
    t_max: &Lanes16,
) -> ([u32; 8], [f32; 8]) {
    // SAFETY: AVX-512F and FMA per the contract of `abs`; the aligned
    // loads read `Lanes` values (`align(64)`).
    unsafe {
        let e = n.spacing();
        let mut s = [_mm512_setzero_ps(); 3];
        let mut lo = [_mm512_setzero_ps(); 3];
        let mut hi = [_mm512_setzero_ps(); 3];
        for a in 0..3 {
            let inv = _mm512_load_ps(p.inv[a].0.as_ptr());
            s[a] = _mm512_mul_ps(_mm512_set1_ps(e[a]), inv);
            let pa = _mm512_set1_ps(n.p[a]);
            lo[a] = _mm512_fmadd_ps(pa, inv, _mm512_load_ps(p.lo[a].0.as_ptr()));
            hi[a] = _mm512_fmadd_ps(pa, inv, _mm512_load_ps(p.hi[a].0.as_ptr()));
        }
        let tm = _mm512_load_ps(t_max.0.as_ptr());
        let in_rays = rays as __mmask16;
        let grow = _mm512_set1_ps(1.0 + T_SLACK);
        let mut hit = [0u32; 8];
        let mut near = [f32::INFINITY; 8];
        let mut kids = children;
        while kids != 0 {
            let c = kids.trailing_zeros() as usize;
            kids &= kids - 1;
            let mut t0 = _mm512_setzero_ps();
            let mut t1 = tm;
            for a in 0..3 {
                let qn = _mm512_set1_ps(n.q[p.near[a] as usize][c] as f32);
                let qf = _mm512_set1_ps(n.q[p.far[a] as usize][c] as f32);
                t0 = _mm512_max_ps(_mm512_fmadd_ps(qn, s[a], lo[a]), t0);
                t1 = _mm512_min_ps(_mm512_fmadd_ps(qf, s[a], hi[a]), t1);
            }
            let m = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(in_rays, t0, _mm512_mul_ps(t1, grow));
            if m != 0 {
                hit[c] = u32::from(m);
                near[c] = _mm512_mask_reduce_min_ps(m, t0);
            }
        }
        (hit, near)
    }
}

/// `simd_x86::triangle_avx2` with 16 rays in the lanes: the steps of
/// `watertight::intersect_lane` in the same order, no fused multiply-add.
#[target_feature(enable = "avx512f,avx2,fma")]
#[inline]
unsafe fn triangle_avx512(
    b: &TriBlock,
    lane: usize,
    p: &PacketPrep<WIDE>,
    rays: u32,
    t_max: &Lanes16,
) -> RayHits<WIDE> {
    // SAFETY: AVX-512F per this function's features; the aligned loads
    // read `Lanes` values (`align(64)`), the stores write them.
    unsafe {
        let [kx, ky, kz] = p.k.map(usize::from);
        let ld = |l: &Lanes16| _mm512_load_ps(l.0.as_ptr());
        let (ox, oy, oz) = (ld(&p.org[kx]), ld(&p.org[ky]), ld(&p.org[kz]));
        let (sx, sy, sz) = (ld(&p.shear[0]), ld(&p.shear[1]), ld(&p.shear[2]));
        let vtx = |v: usize| {
            let az = _mm512_sub_ps(_mm512_set1_ps(b.v[v][kz][lane]), oz);
            let ax = _mm512_sub_ps(_mm512_sub_ps(_mm512_set1_ps(b.v[v][kx][lane]), ox), _mm512_mul_ps(sx, az));
            let ay = _mm512_sub_ps(_mm512_sub_ps(_mm512_set1_ps(b.v[v][ky][lane]), oy), _mm512_mul_ps(sy, az));
            (ax, ay, az)
        };
        let (ax, ay, az) = vtx(0);
        let (bx, by, bz) = vtx(1);
        let (cx, cy, cz) = vtx(2);
        let mut u = _mm512_sub_ps(_mm512_mul_ps(cx, by), _mm512_mul_ps(cy, bx));
        let mut v = _mm512_sub_ps(_mm512_mul_ps(ax, cy), _mm512_mul_ps(ay, cx));
        let mut w = _mm512_sub_ps(_mm512_mul_ps(bx, ay), _mm512_mul_ps(by, ax));

        let zero = _mm512_setzero_ps();
        let eq0 = |x| _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(x, zero);
        let redo = u32::from(eq0(u) | eq0(v) | eq0(w)) & rays;
        if redo != 0 {
            let st = |x| {
                let mut a = Lanes16::default();
                _mm512_store_ps(a.0.as_mut_ptr(), x);
                a
            };
            let (mut uu, mut vv, mut ww) = (st(u), st(v), st(w));
            let (pax, pay, pbx, pby, pcx, pcy) = (st(ax), st(ay), st(bx), st(by), st(cx), st(cy));
            closest::for_each_bit(redo, |l| {
                let e = edge_functions_f64(pax.0[l], pay.0[l], pbx.0[l], pby.0[l], pcx.0[l], pcy.0[l]);
                (uu.0[l], vv.0[l], ww.0[l]) = (e[0], e[1], e[2]);
            });
            (u, v, w) = (ld(&uu), ld(&vv), ld(&ww));
        }
        let lt0 = |x| _mm512_cmp_ps_mask::<_CMP_LT_OQ>(x, zero);
        let gt0 = |x| _mm512_cmp_ps_mask::<_CMP_GT_OQ>(x, zero);
        let neg = lt0(u) | lt0(v) | lt0(w);
        let pos = gt0(u) | gt0(v) | gt0(w);
        let inside = !u32::from(neg & pos) & rays;
        let mut out = RayHits::none();
        if inside == 0 {
            return out;
        }
        let det = _mm512_add_ps(_mm512_add_ps(u, v), w);
        let t_scaled = _mm512_add_ps(
            _mm512_add_ps(_mm512_mul_ps(u, _mm512_mul_ps(sz, az)), _mm512_mul_ps(v, _mm512_mul_ps(sz, bz))),
            _mm512_mul_ps(w, _mm512_mul_ps(sz, cz)),
        );
        let t = _mm512_div_ps(t_scaled, det);
        let in_range = gt0(t) & _mm512_cmp_ps_mask::<_CMP_LT_OQ>(t, ld(t_max));
        out.mask = u32::from(in_range) & inside;
        if out.mask != 0 {
            _mm512_store_ps(out.t.0.as_mut_ptr(), t);
            _mm512_store_ps(out.u.0.as_mut_ptr(), _mm512_div_ps(v, det));
            _mm512_store_ps(out.v.0.as_mut_ptr(), _mm512_div_ps(w, det));
        }
        out
    }
}
