//! Closest hits of a packet: one walk of the tree for up to `W` rays.
//!
//! A stack entry is a node, the rays that entered it and the smallest of
//! their entry distances. At a node: the whole-packet interval test first
//! (most children are missed by every ray and cost nothing more), then
//! each remaining child against every ray of the entry; each leaf
//! triangle is tested against all the rays that reached it at once
//! ([`PacketKernel::triangle`]: one triangle, the rays in SIMD lanes, each
//! with its own steps), in slot order; inner children are
//! pushed nearest last. A popped entry drops the rays whose best hit is
//! already nearer than the entry distance; one ray left continues alone
//! (the single-ray walk of that subtree).
//!
//! Every ray's answer is the one of its single query: the box tests can
//! only keep more than the single walk keeps, the triangle tests are the
//! same steps per ray, and [`nearer`] does not depend on the order of the
//! visits.
use super::prep::{Lanes, PacketPrep};
use super::{Entry, PacketKernel};
use crate::layout::LANES;
use crate::node::T_SLACK;
use crate::traverse::{Stack, TMAX_GROW, Tree, above_hit, closest_below, nearer};
use crate::watertight::LaneHit;

#[inline(always)]
pub(crate) fn closest_packet<const W: usize, K: PacketKernel<W>>(
    k: K,
    tree: Tree,
    p: &PacketPrep<W>,
    t_max: f32,
    stack: &mut Stack<Entry>,
    single: &mut Stack,
) -> [Option<(usize, LaneHit)>; W] {
    let mut best: [Option<(usize, LaneHit)>; W] = [None; W];
    // Per ray: the current limit (its best t, or the query's t_max), the
    // box tests' enlarged limit and the triangle tests' limit.
    let mut limit = [t_max; W];
    let mut grown = Lanes([t_max * TMAX_GROW; W]);
    let mut lim = Lanes([t_max; W]);
    if tree.nodes.is_empty() || p.valid == 0 {
        return best;
    }
    stack.push(Entry { node: 0, rays: p.valid, dist: 0.0 });
    while let Some(e) = stack.pop() {
        let (rays, ub) = k.reaching(e.rays, e.dist, &grown);
        if rays == 0 {
            continue;
        }
        if rays.count_ones() == 1 {
            let r = rays.trailing_zeros() as usize;
            best[r] = closest_below(k, tree, e.node, &p.ray(r), limit[r], best[r], single);
            if let Some((_, h)) = best[r] {
                limit[r] = h.t;
                grown.0[r] = h.t * TMAX_GROW;
                lim.0[r] = above_hit(h.t);
            }
            continue;
        }
        let node = &tree.nodes[e.node as usize];
        let children = k.cull(node, p, ub);
        if children == 0 {
            continue;
        }
        let (hit, near) = k.lanes(node, p, children, rays, &grown);

        // Leaves: per triangle slot the rays whose test accepted its child,
        // then each triangle against all of them at once, in slot order.
        let mut slot_rays = [0u32; 24];
        let mut slots = 0u32;
        for_each_bit(u32::from(children & !node.imask), |c| {
            if hit[c] != 0 {
                let bits = node.child_bits(c);
                slots |= bits;
                for_each_slot(bits, |s| slot_rays[s] |= hit[c]);
            }
        });
        if slots != 0 {
            for_each_slot(slots, |s| {
                let slot = node.slot_base as usize + s;
                let (block, lane) = (slot / LANES, slot % LANES);
                let h = k.triangle(&tree.blocks[block], lane, p, slot_rays[s], &lim);
                for_each_bit(h.mask, |r| {
                    let t = h.t.0[r];
                    if nearer(t, slot, &best[r]) {
                        best[r] = Some((slot, LaneHit { t, u: h.u.0[r], v: h.v.0[r] }));
                        limit[r] = t;
                        grown.0[r] = t * TMAX_GROW;
                        lim.0[r] = above_hit(t);
                    }
                });
            });
        }

        // Inner children, farthest pushed first so the nearest is next.
        let mut kids = [(0.0f32, 0u32, 0u32); 8];
        let mut n = 0;
        for_each_bit(u32::from(children & node.imask), |c| {
            if hit[c] != 0 {
                let rank = (node.imask as u32 & ((1 << c) - 1)).count_ones();
                kids[n] = (near[c], node.child_base + rank, hit[c]);
                n += 1;
            }
        });
        // Insertion sort, farthest first (n ≤ 8).
        for i in 1..n {
            let x = kids[i];
            let mut j = i;
            while j > 0 && kids[j - 1].0 < x.0 {
                kids[j] = kids[j - 1];
                j -= 1;
            }
            kids[j] = x;
        }
        for &(dist, node, rays) in &kids[..n] {
            stack.push(Entry { node, rays, dist });
        }
    }
    best
}

/// The rays of `rays` whose enlarged limit (`grown`, with the box tests'
/// slack) reaches an entry at distance `dist`, and the largest of their
/// limits (0 when none): the portable [`PacketKernel::reaching`], and the
/// definition the SIMD kernels match. Branch-free over the lanes.
#[inline(always)]
pub(crate) fn reaching<const W: usize>(rays: u32, dist: f32, grown: &Lanes<W>) -> (u32, f32) {
    let mut m = 0u32;
    let mut ub = 0.0f32;
    for r in 0..W {
        let g = grown.0[r];
        let ok = ((rays >> r) & 1 != 0) & (dist <= g * (1.0 + T_SLACK));
        m |= u32::from(ok) << r;
        ub = if ok { ub.max(g) } else { ub };
    }
    (m, ub)
}

/// Calls `f` with the index of each set bit of a node's slot mask (the
/// low 24 bits), lowest first.
#[inline(always)]
pub(crate) fn for_each_slot(bits: u32, mut f: impl FnMut(usize)) {
    let mut b = bits & 0x00ff_ffff;
    while b != 0 {
        f(b.trailing_zeros() as usize);
        b &= b - 1;
    }
}

/// Calls `f` with the index of each set bit of `bits`, lowest first.
#[inline(always)]
pub(crate) fn for_each_bit(bits: u32, mut f: impl FnMut(usize)) {
    let mut b = bits;
    while b != 0 {
        f(b.trailing_zeros() as usize);
        b &= b - 1;
    }
}
