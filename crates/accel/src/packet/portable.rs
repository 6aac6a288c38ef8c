//! The packet box tests in plain Rust, with the roundings of
//! `Node::intersect` (a multiply, then an add), so a ray's lane gives the
//! answer its single-ray test gives.
use super::RayHits;
use super::closest::for_each_bit;
use super::prep::{Lanes, PacketPrep};
use crate::layout::TriBlock;
use crate::node::{Node, T_SLACK};
use crate::watertight::intersect_lane;

/// The whole-packet interval test: the children (bit c) that some ray of
/// `p` may meet with `t ≤ t_max_ub` (the largest of the rays' enlarged
/// limits). A lower bound of every ray's entry distance and an upper
/// bound of every exit distance, each rounding step monotone, so a child
/// any ray's own test accepts is kept (see `super` for the argument).
#[allow(clippy::needless_range_loop)] // a indexes several arrays alike
pub(crate) fn cull<const W: usize>(node: &Node, p: &PacketPrep<W>, t_max_ub: f32) -> u8 {
    let e = node.spacing();
    let mut sn = [0.0f32; 3];
    let mut sf = [0.0f32; 3];
    let mut lo = [0.0f32; 3];
    let mut hi = [0.0f32; 3];
    for a in 0..3 {
        sn[a] = e[a] * p.inv_min[a];
        sf[a] = e[a] * p.inv_max[a];
        let (pn, pf) = if node.p[a] >= 0.0 { (p.inv_min[a], p.inv_max[a]) } else { (p.inv_max[a], p.inv_min[a]) };
        lo[a] = node.p[a] * pn + p.lo_min[a];
        hi[a] = node.p[a] * pf + p.hi_max[a];
    }
    let mut mask = 0u8;
    for c in 0..8 {
        if node.meta[c] == 0 {
            continue;
        }
        let mut t0 = 0.0f32;
        let mut t1 = t_max_ub;
        for a in 0..3 {
            let tn = node.q[p.near[a] as usize][c] as f32 * sn[a] + lo[a];
            let tf = node.q[p.far[a] as usize][c] as f32 * sf[a] + hi[a];
            t0 = if tn > t0 { tn } else { t0 };
            t1 = if tf < t1 { tf } else { t1 };
        }
        if t0 <= t1 * (1.0 + T_SLACK) {
            mask |= 1 << c;
        }
    }
    mask
}

/// For each child in `children`: the rays of `rays` (bit r) whose own box
/// test accepts it with limit `t_max[r]`, and the smallest entry distance
/// among them (`+∞` when none).
#[allow(clippy::needless_range_loop)] // a and r index several arrays alike
pub(crate) fn lanes<const W: usize>(
    node: &Node,
    p: &PacketPrep<W>,
    children: u8,
    rays: u32,
    t_max: &Lanes<W>,
) -> ([u32; 8], [f32; 8]) {
    let e = node.spacing();
    let mut s = [[0.0f32; W]; 3];
    let mut lo = [[0.0f32; W]; 3];
    let mut hi = [[0.0f32; W]; 3];
    for a in 0..3 {
        for r in 0..W {
            let inv = p.inv[a].0[r];
            s[a][r] = e[a] * inv;
            let pd = node.p[a] * inv;
            lo[a][r] = pd + p.lo[a].0[r];
            hi[a][r] = pd + p.hi[a].0[r];
        }
    }
    let mut hit = [0u32; 8];
    let mut near = [f32::INFINITY; 8];
    let mut kids = children;
    while kids != 0 {
        let c = kids.trailing_zeros() as usize;
        kids &= kids - 1;
        let mut todo = rays;
        while todo != 0 {
            let r = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            let mut t0 = 0.0f32;
            let mut t1 = t_max.0[r];
            for a in 0..3 {
                let tn = node.q[p.near[a] as usize][c] as f32 * s[a][r] + lo[a][r];
                let tf = node.q[p.far[a] as usize][c] as f32 * s[a][r] + hi[a][r];
                t0 = if tn > t0 { tn } else { t0 };
                t1 = if tf < t1 { tf } else { t1 };
            }
            if t0 <= t1 * (1.0 + T_SLACK) {
                hit[c] |= 1 << r;
                near[c] = near[c].min(t0);
            }
        }
    }
    (hit, near)
}

/// One triangle against the rays one by one, each through its own
/// `RayPrep` (the SIMD kernels' answer for rays of different
/// permutations, too).
#[inline(always)]
pub(crate) fn triangle<const W: usize>(
    block: &TriBlock,
    lane: usize,
    p: &PacketPrep<W>,
    rays: u32,
    t_max: &Lanes<W>,
) -> RayHits<W> {
    let mut out = RayHits::none();
    for_each_bit(rays, |r| {
        if let Some(h) = intersect_lane(block, lane, &p.ray(r), t_max.0[r]) {
            out.mask |= 1 << r;
            (out.t.0[r], out.u.0[r], out.v.0[r]) = (h.t, h.u, h.v);
        }
    });
    out
}
