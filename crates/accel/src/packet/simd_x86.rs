//! The packet box tests with AVX2 and FMA, with the roundings of the
//! single-ray AVX2 test (`simd_x86::node_avx2`: `s = e·(1/d)`, then
//! `fma(p, 1/d, c)`, then `fma(q, s, ·)`), so a ray's lane gives the
//! answer its single-ray test gives. The interval test has the 8 children
//! in the lanes, the per-ray test the rays, 8 at a time (packets of 8 or
//! 16 rays).
use std::arch::x86_64::*;

use glam::Vec3;

use super::prep::{Lanes, Lanes8, NoPacket, PacketPrep};
use super::{Entry, PacketKernel, RayHits, closest, occluded, portable};
use crate::Ray;
use crate::layout::TriBlock;
use crate::node::{Node, T_SLACK};
use crate::simd_x86::Avx2;
use crate::traverse::{Stack, Tree};
use crate::watertight::{LaneHit, edge_functions_f64};

/// The AVX2 kernels for packets of `W` rays (8: one register per term;
/// 16: two 8-lane halves; the fill accepts no other width). The walks and
/// every test are the same code for both widths.
impl<const W: usize> PacketKernel<W> for Avx2 {
    #[inline(always)]
    fn fill(self, p: &mut PacketPrep<W>, rays: &[Ray], corners: (Vec3, Vec3)) -> Result<(), NoPacket> {
        self.fill_packet(p, rays, corners)
    }
    #[inline(always)]
    fn cull(self, node: &Node, p: &PacketPrep<W>, t_max_ub: f32) -> u8 {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { cull_avx2(node, p, t_max_ub) }
    }
    #[inline(always)]
    fn reaching(self, rays: u32, dist: f32, grown: &Lanes<W>) -> (u32, f32) {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { reaching_avx2(rays, dist, grown) }
    }
    #[inline(always)]
    fn lanes(self, node: &Node, p: &PacketPrep<W>, children: u8, rays: u32, t_max: &Lanes<W>) -> ([u32; 8], [f32; 8]) {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { lanes_avx2(node, p, children, rays, t_max) }
    }
    #[inline(always)]
    fn triangle(self, block: &TriBlock, lane: usize, p: &PacketPrep<W>, rays: u32, t_max: &Lanes<W>) -> RayHits<W> {
        if !p.shared_k {
            return portable::triangle(block, lane, p, rays, t_max);
        }
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { triangle_avx2(block, lane, p, rays, t_max) }
    }
    fn closest_walk(
        self,
        tree: Tree,
        p: &PacketPrep<W>,
        t_max: f32,
        stack: &mut Stack<Entry>,
        single: &mut Stack,
    ) -> [Option<(usize, LaneHit)>; W] {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { closest_tf(self, tree, p, t_max, stack, single) }
    }
    fn occluded_walk(
        self,
        tree: Tree,
        p: &PacketPrep<W>,
        t_max: &[f32; W],
        stack: &mut Stack<Entry>,
        single: &mut Stack,
    ) -> u32 {
        // SAFETY: `self` exists, so the CPU has AVX2 and FMA.
        unsafe { occluded_tf(self, tree, p, t_max, stack, single) }
    }
}

#[target_feature(enable = "avx2,fma")]
fn closest_tf<const W: usize>(
    k: Avx2,
    tree: Tree,
    p: &PacketPrep<W>,
    t_max: f32,
    stack: &mut Stack<Entry>,
    single: &mut Stack,
) -> [Option<(usize, LaneHit)>; W]
where
    Avx2: PacketKernel<W>,
{
    closest::closest_packet(k, tree, p, t_max, stack, single)
}

#[target_feature(enable = "avx2,fma")]
fn occluded_tf<const W: usize>(
    k: Avx2,
    tree: Tree,
    p: &PacketPrep<W>,
    t_max: &[f32; W],
    stack: &mut Stack<Entry>,
    single: &mut Stack,
) -> u32
where
    Avx2: PacketKernel<W>,
{
    occluded::occluded_packet(k, tree, p, t_max, stack, single)
}

/// The children's quantized planes `q` as 8 floats.
///
/// # Safety
/// The CPU must have AVX2 and FMA; so for every `unsafe fn` below.
#[inline(always)]
unsafe fn planes(q: &[u8; 8]) -> __m256 {
    // SAFETY: AVX2 per this function's contract; the load reads the 8
    // bytes of `q`.
    unsafe { _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64(q.as_ptr() as *const __m128i))) }
}

/// `portable::cull` with FMA roundings: children in lanes.
#[allow(clippy::needless_range_loop)] // a indexes several arrays alike
#[inline(always)]
pub(crate) unsafe fn cull_avx2<const W: usize>(n: &Node, p: &PacketPrep<W>, t_max_ub: f32) -> u8 {
    // SAFETY: AVX2/FMA per the contract of `planes`; the only memory
    // read through pointers is the 8 bytes of `meta` and of each `q` row.
    unsafe {
        let e = n.spacing();
        let mut t0 = _mm256_setzero_ps();
        let mut t1 = _mm256_set1_ps(t_max_ub);
        for a in 0..3 {
            let (imin, imax) = (p.inv_min[a], p.inv_max[a]);
            let sn = _mm256_set1_ps(e[a] * imin);
            let sf = _mm256_set1_ps(e[a] * imax);
            let pa = n.p[a];
            let (pn, pf) = if pa >= 0.0 { (imin, imax) } else { (imax, imin) };
            // Scalar FMAs: the same single rounding as the lane test.
            let lo = _mm_cvtss_f32(_mm_fmadd_ss(_mm_set_ss(pa), _mm_set_ss(pn), _mm_set_ss(p.lo_min[a])));
            let hi = _mm_cvtss_f32(_mm_fmadd_ss(_mm_set_ss(pa), _mm_set_ss(pf), _mm_set_ss(p.hi_max[a])));
            let tn = _mm256_fmadd_ps(planes(&n.q[p.near[a] as usize]), sn, _mm256_set1_ps(lo));
            let tf = _mm256_fmadd_ps(planes(&n.q[p.far[a] as usize]), sf, _mm256_set1_ps(hi));
            t0 = _mm256_max_ps(tn, t0);
            t1 = _mm256_min_ps(tf, t1);
        }
        let hit = _mm256_cmp_ps::<_CMP_LE_OQ>(t0, _mm256_mul_ps(t1, _mm256_set1_ps(1.0 + T_SLACK)));
        let full = _mm256_cvtepu8_epi32(_mm_loadl_epi64(n.meta.as_ptr() as *const __m128i));
        let present = _mm256_cmpgt_epi32(full, _mm256_setzero_si256());
        (_mm256_movemask_ps(_mm256_and_ps(hit, _mm256_castsi256_ps(present))) as u32) as u8
    }
}

/// `closest::reaching` for `W` rays (8 or 16; bits 0..W of `rays`) in
/// lanes, 8 at a time: the same product and comparison per ray. The
/// largest limit is a maximum over values that are not NaN (a NaN limit
/// reaches nothing), so the order of the lanes' maxima does not change it.
/// For an entry distance `dist ≥ 0` (the walks' only ones: the root's 0
/// and the lane tests' entry distances, which start at 0) every reaching
/// limit is ≥ 0 too, so the lanes that do not reach may count as 0, the
/// scalar loop's start.
#[inline(always)]
pub(crate) unsafe fn reaching_avx2<const W: usize>(rays: u32, dist: f32, grown: &Lanes<W>) -> (u32, f32) {
    // SAFETY: AVX2 per the contract of `planes`; the loads read floats
    // 8h..8h + 8 of `grown` (h < W / 8; 32-byte aligned).
    unsafe {
        let bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        let (d, grow) = (_mm256_set1_ps(dist), _mm256_set1_ps(1.0 + T_SLACK));
        let mut m = 0u32;
        let mut v = _mm256_setzero_ps();
        for h in 0..W / 8 {
            let g = _mm256_load_ps(grown.0.as_ptr().add(8 * h));
            let half = _mm256_set1_epi32((rays >> (8 * h)) as i32);
            let in_rays = _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(half, bit), bit));
            let ok = _mm256_and_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(d, _mm256_mul_ps(g, grow)), in_rays);
            m |= (_mm256_movemask_ps(ok) as u32) << (8 * h);
            v = _mm256_max_ps(v, _mm256_and_ps(ok, g));
        }
        let v = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let v = _mm_max_ps(v, _mm_movehl_ps(v, v));
        let v = _mm_max_ss(v, _mm_shuffle_ps::<0b01>(v, v));
        (m, _mm_cvtss_f32(v))
    }
}

/// `portable::lanes` with FMA roundings: rays in lanes, 8 at a time.
#[allow(clippy::needless_range_loop)] // a indexes several arrays alike
#[inline(always)]
unsafe fn lanes_avx2<const W: usize>(
    n: &Node,
    p: &PacketPrep<W>,
    children: u8,
    rays: u32,
    t_max: &Lanes<W>,
) -> ([u32; 8], [f32; 8]) {
    // SAFETY: AVX2/FMA per the contract of `planes`; the aligned loads
    // read floats 8h..8h + 8 (h < W / 8) of `Lanes` values (`align(64)`).
    unsafe {
        let e = n.spacing();
        // Lane r set where bit r of the half's rays is.
        let bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        let grow = _mm256_set1_ps(1.0 + T_SLACK);
        // The children's near and far planes per axis as floats, one
        // broadcast each below.
        let mut q = [Lanes8::default(); 6];
        for a in 0..3 {
            _mm256_store_ps(q[a].0.as_mut_ptr(), planes(&n.q[p.near[a] as usize]));
            _mm256_store_ps(q[3 + a].0.as_mut_ptr(), planes(&n.q[p.far[a] as usize]));
        }
        let mut hit = [0u32; 8];
        let mut near = [f32::INFINITY; 8];
        for h in 0..W / 8 {
            let half = (rays >> (8 * h)) & 0xff;
            if half == 0 {
                continue;
            }
            let ld = |l: &Lanes<W>| _mm256_load_ps(l.0.as_ptr().add(8 * h));
            let mut s = [_mm256_setzero_ps(); 3];
            let mut lo = [_mm256_setzero_ps(); 3];
            let mut hi = [_mm256_setzero_ps(); 3];
            for a in 0..3 {
                let inv = ld(&p.inv[a]);
                s[a] = _mm256_mul_ps(_mm256_set1_ps(e[a]), inv);
                let pa = _mm256_set1_ps(n.p[a]);
                lo[a] = _mm256_fmadd_ps(pa, inv, ld(&p.lo[a]));
                hi[a] = _mm256_fmadd_ps(pa, inv, ld(&p.hi[a]));
            }
            let tm = ld(t_max);
            let in_rays =
                _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(half as i32), bit), bit));
            let mut kids = children;
            while kids != 0 {
                let c = kids.trailing_zeros() as usize;
                kids &= kids - 1;
                let mut t0 = _mm256_setzero_ps();
                let mut t1 = tm;
                for a in 0..3 {
                    let qn = _mm256_broadcast_ss(&q[a].0[c]);
                    let qf = _mm256_broadcast_ss(&q[3 + a].0[c]);
                    t0 = _mm256_max_ps(_mm256_fmadd_ps(qn, s[a], lo[a]), t0);
                    t1 = _mm256_min_ps(_mm256_fmadd_ps(qf, s[a], hi[a]), t1);
                }
                let ok = _mm256_and_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t0, _mm256_mul_ps(t1, grow)), in_rays);
                let m = _mm256_movemask_ps(ok) as u32;
                if m != 0 {
                    hit[c] |= m << (8 * h);
                    // The smallest entry distance over the rays that hit.
                    let d = _mm256_blendv_ps(_mm256_set1_ps(f32::INFINITY), t0, ok);
                    let d = _mm_min_ps(_mm256_castps256_ps128(d), _mm256_extractf128_ps::<1>(d));
                    let d = _mm_min_ps(d, _mm_movehl_ps(d, d));
                    let d = _mm_min_ss(d, _mm_shuffle_ps::<0b01>(d, d));
                    near[c] = near[c].min(_mm_cvtss_f32(d));
                }
            }
        }
        (hit, near)
    }
}

/// `watertight::intersect_lane` of one triangle for the rays in the
/// lanes (8 at a time), all with the permutation `p.k`: the same steps in
/// the same order (no fused multiply-add), so each lane's answer is its
/// ray's. (`target_feature` rather than `inline(always)`: its closures
/// then compile with AVX2 too, and it still inlines into the traversals.)
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn triangle_avx2<const W: usize>(
    b: &TriBlock,
    lane: usize,
    p: &PacketPrep<W>,
    rays: u32,
    t_max: &Lanes<W>,
) -> RayHits<W> {
    // SAFETY: AVX2/FMA per the contract of `planes`; the aligned loads and
    // stores touch floats 8h..8h + 8 (h < W / 8) of `Lanes` values
    // (`align(64)`) or all 8 of local `Lanes8`.
    unsafe {
        let [kx, ky, kz] = p.k.map(usize::from);
        let corner = |v: usize| [kx, ky, kz].map(|a| _mm256_set1_ps(b.v[v][a][lane]));
        let zero = _mm256_setzero_ps();
        let mut out = RayHits::none();
        for h in 0..W / 8 {
            let half = (rays >> (8 * h)) & 0xff;
            if half == 0 {
                continue;
            }
            let ld = |l: &Lanes<W>| _mm256_load_ps(l.0.as_ptr().add(8 * h));
            let (ox, oy, oz) = (ld(&p.org[kx]), ld(&p.org[ky]), ld(&p.org[kz]));
            let (sx, sy, sz) = (ld(&p.shear[0]), ld(&p.shear[1]), ld(&p.shear[2]));
            let vtx = |[x, y, z]: [__m256; 3]| {
                let az = _mm256_sub_ps(z, oz);
                let ax = _mm256_sub_ps(_mm256_sub_ps(x, ox), _mm256_mul_ps(sx, az));
                let ay = _mm256_sub_ps(_mm256_sub_ps(y, oy), _mm256_mul_ps(sy, az));
                (ax, ay, az)
            };
            let (ax, ay, az) = vtx(corner(0));
            let (bx, by, bz) = vtx(corner(1));
            let (cx, cy, cz) = vtx(corner(2));
            let mut u = _mm256_sub_ps(_mm256_mul_ps(cx, by), _mm256_mul_ps(cy, bx));
            let mut v = _mm256_sub_ps(_mm256_mul_ps(ax, cy), _mm256_mul_ps(ay, cx));
            let mut w = _mm256_sub_ps(_mm256_mul_ps(bx, ay), _mm256_mul_ps(by, ax));

            let eq0 = |x: __m256| _mm256_cmp_ps::<_CMP_EQ_OQ>(x, zero);
            let on_edge = _mm256_or_ps(_mm256_or_ps(eq0(u), eq0(v)), eq0(w));
            let redo = (_mm256_movemask_ps(on_edge) as u32) & half;
            if redo != 0 {
                let st = |x: __m256| {
                    let mut a = Lanes8::default();
                    _mm256_store_ps(a.0.as_mut_ptr(), x);
                    a
                };
                let (mut uu, mut vv, mut ww) = (st(u), st(v), st(w));
                let (pax, pay, pbx, pby, pcx, pcy) = (st(ax), st(ay), st(bx), st(by), st(cx), st(cy));
                super::closest::for_each_bit(redo, |l| {
                    let e = edge_functions_f64(pax.0[l], pay.0[l], pbx.0[l], pby.0[l], pcx.0[l], pcy.0[l]);
                    (uu.0[l], vv.0[l], ww.0[l]) = (e[0], e[1], e[2]);
                });
                let ld8 = |l: &Lanes8| _mm256_load_ps(l.0.as_ptr());
                (u, v, w) = (ld8(&uu), ld8(&vv), ld8(&ww));
            }
            let lt0 = |x: __m256| _mm256_cmp_ps::<_CMP_LT_OQ>(x, zero);
            let gt0 = |x: __m256| _mm256_cmp_ps::<_CMP_GT_OQ>(x, zero);
            let neg = _mm256_or_ps(_mm256_or_ps(lt0(u), lt0(v)), lt0(w));
            let pos = _mm256_or_ps(_mm256_or_ps(gt0(u), gt0(v)), gt0(w));
            let inside = !(_mm256_movemask_ps(_mm256_and_ps(neg, pos)) as u32) & half;
            if inside == 0 {
                continue;
            }
            let det = _mm256_add_ps(_mm256_add_ps(u, v), w);
            let t_scaled = _mm256_add_ps(
                _mm256_add_ps(_mm256_mul_ps(u, _mm256_mul_ps(sz, az)), _mm256_mul_ps(v, _mm256_mul_ps(sz, bz))),
                _mm256_mul_ps(w, _mm256_mul_ps(sz, cz)),
            );
            // det = 0 gives t = ±inf or NaN, which the range test rejects.
            let t = _mm256_div_ps(t_scaled, det);
            let in_range = _mm256_and_ps(gt0(t), _mm256_cmp_ps::<_CMP_LT_OQ>(t, ld(t_max)));
            let mask = (_mm256_movemask_ps(in_range) as u32) & inside;
            if mask != 0 {
                out.mask |= mask << (8 * h);
                let st = |l: &mut Lanes<W>, x: __m256| _mm256_store_ps(l.0.as_mut_ptr().add(8 * h), x);
                st(&mut out.t, t);
                st(&mut out.u, _mm256_div_ps(v, det));
                st(&mut out.v, _mm256_div_ps(w, det));
            }
        }
        out
    }
}
