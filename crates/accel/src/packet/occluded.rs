//! Shadow rays of a packet: one walk of the tree for up to `W` rays, each
//! ray leaving the packet at its first blocker. The same box tests as
//! [`super::closest`]; no ordering (any hit ends a ray). One ray left
//! continues alone (the single-ray walk of that subtree).
//!
//! Each ray's answer is its single query's: the box tests keep at least
//! what the single walk keeps, and each triangle is tested against the
//! packet's rays with each ray's own steps and limit
//! ([`PacketKernel::triangle`]).
use super::closest::{for_each_bit, for_each_slot};
use super::prep::{Lanes, PacketPrep};
use super::{Entry, PacketKernel};
use crate::layout::LANES;
use crate::traverse::{Stack, TMAX_GROW, Tree, occluded_below};

/// Bit r set: ray r is blocked with 0 < t < `t_max[r]`. Rays with
/// `t_max[r]` ≤ 0 or NaN are never blocked.
#[inline(always)]
pub(crate) fn occluded_packet<const W: usize, K: PacketKernel<W>>(
    k: K,
    tree: Tree,
    p: &PacketPrep<W>,
    t_max: &[f32; W],
    stack: &mut Stack<Entry>,
    single: &mut Stack,
) -> u32 {
    let mut live = 0u32;
    for (r, &t) in t_max.iter().enumerate() {
        live |= u32::from(t > 0.0) << r;
    }
    live &= p.valid;
    if tree.nodes.is_empty() || live == 0 {
        return 0;
    }
    let grown = Lanes(t_max.map(|t| t * TMAX_GROW));
    let limits = Lanes(*t_max);
    let mut blocked = 0u32;
    stack.push(Entry { node: 0, rays: live, dist: 0.0 });
    while let Some(e) = stack.pop() {
        let rays = e.rays & !blocked;
        if rays == 0 {
            continue;
        }
        if rays.count_ones() == 1 {
            let r = rays.trailing_zeros() as usize;
            if occluded_below(k, tree, e.node, &p.ray(r), t_max[r], single) {
                blocked |= 1 << r;
            }
            continue;
        }
        // Every ray of the entry reaches it (its own test accepted it).
        let (_, ub) = k.reaching(rays, 0.0, &grown);
        let node = &tree.nodes[e.node as usize];
        let children = k.cull(node, p, ub);
        if children == 0 {
            continue;
        }
        let (hit, near) = k.lanes(node, p, children, rays, &grown);
        // Leaves: each triangle against all the rays whose test accepted
        // its child and that are not blocked yet.
        let mut slot_rays = [0u32; 24];
        let mut slots = 0u32;
        for_each_bit(u32::from(children & !node.imask), |c| {
            if hit[c] != 0 {
                let bits = node.child_bits(c);
                slots |= bits;
                for_each_slot(bits, |s| slot_rays[s] |= hit[c]);
            }
        });
        let mut left = slots & 0x00ff_ffff;
        while left != 0 {
            let s = left.trailing_zeros() as usize;
            left &= left - 1;
            let rays = slot_rays[s] & !blocked;
            if rays == 0 {
                continue;
            }
            let slot = node.slot_base as usize + s;
            blocked |= k.triangle(&tree.blocks[slot / LANES], slot % LANES, p, rays, &limits).mask;
            if blocked == live {
                break;
            }
        }
        if blocked == live {
            break;
        }
        for_each_bit(u32::from(children & node.imask), |c| {
            let rays = hit[c] & !blocked;
            if rays != 0 {
                let rank = (node.imask as u32 & ((1 << c) - 1)).count_ones();
                stack.push(Entry { node: node.child_base + rank, rays, dist: near[c] });
            }
        });
    }
    blocked
}
