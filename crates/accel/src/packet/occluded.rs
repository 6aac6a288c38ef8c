//! Shadow rays of a packet: one walk of the tree for up to 8 rays, each
//! ray leaving the packet at its first blocker. The same box tests as
//! [`super::closest`]; no ordering (any hit ends a ray). One ray left
//! continues alone (the single-ray walk of that subtree).
//!
//! Each ray's answer is its single query's: the box tests keep at least
//! what the single walk keeps, and the triangle tests are the same calls
//! with the same limit.
use super::closest::for_each_bit;
use super::prep::{Lanes8, PacketPrep, WIDTH};
use super::{Entry, PacketKernel};
use crate::layout::LANES;
use crate::traverse::{Stack, TMAX_GROW, Tree, occluded_below};

/// Bit r set: ray r is blocked with 0 < t < `t_max[r]`. Rays with
/// `t_max[r]` ≤ 0 or NaN are never blocked.
#[inline(always)]
pub(crate) fn occluded_packet<K: PacketKernel>(
    k: K,
    tree: Tree,
    p: &PacketPrep,
    t_max: &[f32; WIDTH],
    stack: &mut Stack<Entry>,
    single: &mut Stack,
) -> u8 {
    let mut live = 0u8;
    for_each_bit(p.valid, |r| {
        if t_max[r] > 0.0 {
            live |= 1 << r;
        }
    });
    if tree.nodes.is_empty() || live == 0 {
        return 0;
    }
    let grown = Lanes8(t_max.map(|t| t * TMAX_GROW));
    let mut blocked = 0u8;
    stack.push(Entry { node: 0, rays: live, dist: 0.0 });
    while let Some(e) = stack.pop() {
        let rays = e.rays & !blocked;
        if rays == 0 {
            continue;
        }
        if rays.count_ones() == 1 {
            let r = rays.trailing_zeros() as usize;
            if occluded_below(k, tree, e.node, &p.rays[r], t_max[r], single) {
                blocked |= 1 << r;
            }
            continue;
        }
        let mut ub = 0.0f32;
        for_each_bit(rays, |r| ub = ub.max(grown.0[r]));
        let node = &tree.nodes[e.node as usize];
        let children = k.cull(node, p, ub);
        if children == 0 {
            continue;
        }
        let (hit, near) = k.lanes(node, p, children, rays, &grown);
        let mut slots = [0u32; WIDTH];
        for_each_bit(children & !node.imask, |c| {
            let bits = node.child_bits(c);
            for_each_bit(hit[c], |r| slots[r] |= bits);
        });
        for_each_bit(rays, |r| {
            let mut slot_mask = slots[r];
            while slot_mask != 0 {
                let block = slot_mask.trailing_zeros() / LANES as u32;
                let shift = block * LANES as u32;
                let lanes = (slot_mask >> shift) & ((1 << LANES) - 1);
                slot_mask &= !(((1 << LANES) - 1) << shift);
                let block = (node.slot_base / LANES as u32 + block) as usize;
                if k.any(&tree.blocks[block], lanes, &p.rays[r], t_max[r]) {
                    blocked |= 1 << r;
                    break;
                }
            }
        });
        if blocked == live {
            break;
        }
        for_each_bit(children & node.imask, |c| {
            let rays = hit[c] & !blocked;
            if rays != 0 {
                let rank = (node.imask as u32 & ((1 << c) - 1)).count_ones();
                stack.push(Entry { node: node.child_base + rank, rays, dist: near[c] });
            }
        });
    }
    blocked
}
