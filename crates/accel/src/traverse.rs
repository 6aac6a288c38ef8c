//! Stack traversals of the 8-wide tree, written against a [`Kernel`] so
//! the same loops run with the portable tests or, compiled with AVX2
//! enabled, the SIMD ones.
//!
//! Closest hit ([`closest_near_first`]): children in order of entry
//! distance, one stack entry per deferred child (see its doc).
//!
//! Occlusion ([`occluded`]): the CWBVH group traversal (Ylitie et al.
//! 2017, as in obvhs' `traverse!`), which suits an any-hit query. State: a
//! *node group* (first child node index, and in the high byte the children
//! still to visit, one bit per slot, with the node's `imask` in the low
//! byte) and a *triangle group* (first slot, 24 bits of slots to test).
//! Each descent pushes at most one node group.
//!
//! The caller passes a stack of [`stack_need`] entries for the tree's
//! depth (checked: an overflow panics, never corrupts).
use std::mem::MaybeUninit;

use crate::layout::{LANES, TriBlock};
use crate::node::Node;
use crate::watertight::{self, LaneHit, RayPrep};

/// Box tests use the current closest `t` enlarged by this factor, so a
/// triangle whose rounded `t` is just below it is never culled.
pub(crate) const TMAX_GROW: f32 = 1.0 + 1.0 / 65536.0;

/// The ray–box and ray–triangle tests the traversal is built from. A
/// kernel is a value: for the AVX2 one, the proof that the CPU has it.
pub(crate) trait Kernel: Copy {
    /// Traversal hit mask of `node`'s children (see `Node::child_bits`)
    /// and each child's entry distance (meaningful for the hit ones).
    fn node(self, node: &Node, r: &RayPrep, t_max: f32) -> (u32, [f32; 8]);
    /// Closest hit with 0 < t < `t_max` among the lanes in `lanes`; ties
    /// go to the lowest lane.
    fn closest(self, block: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> Option<(usize, LaneHit)>;
    /// Whether any lane in `lanes` is hit with 0 < t < `t_max`.
    fn any(self, block: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> bool;
}

/// Plain Rust tests: `Node::intersect` and the scalar watertight test.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Portable;

impl Kernel for Portable {
    #[inline(always)]
    fn node(self, node: &Node, r: &RayPrep, t_max: f32) -> (u32, [f32; 8]) {
        node.intersect(r, t_max)
    }
    #[inline(always)]
    fn closest(self, block: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> Option<(usize, LaneHit)> {
        watertight::closest_in_block(block, lanes, r, t_max)
    }
    #[inline(always)]
    fn any(self, block: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> bool {
        watertight::any_in_block(block, lanes, r, t_max)
    }
}

/// The closest-hit order: smaller `t` first, then the lower triangle
/// slot. It does not depend on the order in which triangles are met, so
/// every traversal (single ray, pair, packet) gives the same answer.
#[inline(always)]
pub(crate) fn nearer(t: f32, slot: usize, best: &Option<(usize, LaneHit)>) -> bool {
    match best {
        None => true,
        Some((s, h)) => t < h.t || (t == h.t && slot < *s),
    }
}

/// The `t_max` to give a block test so that a hit at exactly the current
/// best `t` is still reported (its slot may be lower). Where there is a
/// best hit, `t_max` is its `t`.
#[inline(always)]
pub(crate) fn block_limit(t_max: f32, best: &Option<(usize, LaneHit)>) -> f32 {
    if best.is_some() { above_hit(t_max) } else { t_max }
}

/// The next float above a hit's `t`: `t.next_up()` for the only values a
/// hit has (positive and finite, `0 < t < t_max`), without its checks
/// for the others (it runs at every hit of a packet).
#[inline(always)]
pub(crate) fn above_hit(t: f32) -> f32 {
    debug_assert!(t > 0.0 && t.is_finite(), "a hit's t is positive and finite: {t}");
    f32::from_bits(t.to_bits() + 1)
}

/// The parts of a BVH the traversal reads.
#[derive(Clone, Copy)]
pub(crate) struct Tree<'a> {
    pub nodes: &'a [Node],
    pub blocks: &'a [TriBlock],
}

/// A traversal stack over caller-provided, uninitialised storage.
pub(crate) struct Stack<'a, T: Copy = u64> {
    buf: &'a mut [MaybeUninit<T>],
    len: usize,
}

impl<'a, T: Copy> Stack<'a, T> {
    pub fn new(buf: &'a mut [MaybeUninit<T>]) -> Self {
        Stack { buf, len: 0 }
    }
    #[inline(always)]
    pub(crate) fn push(&mut self, v: T) {
        // Bounds-checked: the build sizes the stack from the tree depth, so
        // this cannot fail, but if it ever did it must not go unnoticed.
        self.buf[self.len].write(v);
        self.len += 1;
    }
    #[inline(always)]
    pub(crate) fn pop(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: entries below `len` were written by `push`.
        Some(unsafe { self.buf[self.len].assume_init() })
    }
}

#[inline(always)]
fn pack(base: u32, mask: u32) -> u64 {
    ((base as u64) << 32) | mask as u64
}

/// Walks the tree, calling `leaf(block index, lanes, t_max)` for each
/// block with candidate triangles; `leaf` returns the new `t_max` (or
/// `None` to stop at once). Returns after the tree is exhausted.
#[inline(always)]
fn walk<K: Kernel>(
    k: K,
    tree: Tree,
    start: u32,
    r: &RayPrep,
    mut t_max: f32,
    stack: &mut Stack,
    mut leaf: impl FnMut(usize, u32, f32) -> Option<f32>,
) {
    if tree.nodes.is_empty() {
        return;
    }
    // The start node as the only child of a virtual parent.
    let (mut group_base, mut group_mask) = (start, 0x8000_0000u32);
    let (mut slot_base, mut slot_mask) = (0u32, 0u32);
    loop {
        while slot_mask != 0 {
            let block = slot_mask.trailing_zeros() / LANES as u32;
            let shift = block * LANES as u32;
            let lanes = (slot_mask >> shift) & ((1 << LANES) - 1);
            slot_mask &= !(((1 << LANES) - 1) << shift);
            match leaf((slot_base / LANES as u32 + block) as usize, lanes, t_max) {
                Some(t) => t_max = t,
                None => return,
            }
        }
        if group_mask & 0xff00_0000 != 0 {
            let bit = 31 - group_mask.leading_zeros();
            group_mask &= !(1 << bit);
            if group_mask & 0xff00_0000 != 0 {
                stack.push(pack(group_base, group_mask));
            }
            let slot = bit - 24;
            // Inner children are stored in slot order: count those before.
            let rel = (group_mask & 0xff & ((1 << slot) - 1)).count_ones();
            let node = &tree.nodes[(group_base + rel) as usize];
            let (hits, _) = k.node(node, r, t_max * TMAX_GROW);
            group_base = node.child_base;
            group_mask = (hits & 0xff00_0000) | node.imask as u32;
            slot_base = node.slot_base;
            slot_mask = hits & 0x00ff_ffff;
        } else {
            group_mask = 0;
        }
        if slot_mask == 0 && group_mask & 0xff00_0000 == 0 {
            match stack.pop() {
                Some(g) => (group_base, group_mask) = ((g >> 32) as u32, g as u32),
                None => return,
            }
        }
    }
}

/// Stack entries a query may need on a tree `depth` wide levels deep: the
/// nearest-first traversal pushes up to 7 children per level (the group
/// traversal of [`occluded`] one group).
pub(crate) fn stack_need(depth: usize) -> usize {
    7 * depth.saturating_sub(1)
}

/// Closest hit with 0 < t < `t_max`: the triangle slot and the hit.
///
/// Nearest first, as CPU traversals do (Embree; Wald et al., "Embree: A
/// Kernel Framework for Efficient CPU Ray Tracing", 2014): a node's leaf
/// triangles are tested at once; its inner children that the ray meets
/// are visited in order of entry distance, the others pushed with that
/// distance, and a popped child that now lies beyond the closest hit is
/// dropped without loading it.
#[inline(always)]
pub(crate) fn closest_near_first<K: Kernel>(
    k: K,
    tree: Tree,
    r: &RayPrep,
    t_max: f32,
    stack: &mut Stack,
) -> Option<(usize, LaneHit)> {
    let mut walk = NearFirst::new(tree, t_max);
    while walk.step(k, tree, r, stack) {}
    walk.best
}

/// Continues a closest-hit search below node `start` for one ray whose
/// best hit so far is `best` (with `t_max` its `t`, or the query's limit):
/// the single-ray fallback of a packet that has thinned out. Returns the
/// best hit over `best` and the subtree.
#[inline(always)]
pub(crate) fn closest_below<K: Kernel>(
    k: K,
    tree: Tree,
    start: u32,
    r: &RayPrep,
    t_max: f32,
    best: Option<(usize, LaneHit)>,
    stack: &mut Stack,
) -> Option<(usize, LaneHit)> {
    let mut walk = NearFirst { index: start, t_max, best, live: true };
    while walk.step(k, tree, r, stack) {}
    walk.best
}

/// [`closest_near_first`] for two rays, their walks interleaved step by
/// step: each step is a chain of dependent loads and tests, and two
/// independent chains keep the core busy where one leaves it waiting.
/// The answers are those of two separate calls.
#[inline(always)]
pub(crate) fn closest_near_first_pair<K: Kernel>(
    k: K,
    tree: Tree,
    r: [&RayPrep; 2],
    t_max: f32,
    sa: &mut Stack,
    sb: &mut Stack,
) -> [Option<(usize, LaneHit)>; 2] {
    let (mut a, mut b) = (NearFirst::new(tree, t_max), NearFirst::new(tree, t_max));
    let (mut live_a, mut live_b) = (true, true);
    while live_a && live_b {
        live_a = a.step(k, tree, r[0], sa);
        live_b = b.step(k, tree, r[1], sb);
    }
    while live_a {
        live_a = a.step(k, tree, r[0], sa);
    }
    while live_b {
        live_b = b.step(k, tree, r[1], sb);
    }
    [a.best, b.best]
}

/// The state of one nearest-first walk between node visits.
struct NearFirst {
    /// The node visited next.
    index: u32,
    t_max: f32,
    best: Option<(usize, LaneHit)>,
    /// False for an empty tree.
    live: bool,
}

impl NearFirst {
    #[inline(always)]
    fn new(tree: Tree, t_max: f32) -> NearFirst {
        NearFirst { index: 0, t_max, best: None, live: !tree.nodes.is_empty() }
    }

    /// Visits one node and picks the next; false once the walk is over.
    #[inline(always)]
    fn step<K: Kernel>(&mut self, k: K, tree: Tree, r: &RayPrep, stack: &mut Stack) -> bool {
        self.step_with(k, tree, r, stack, &mut |block, lanes, limit| k.closest(&tree.blocks[block], lanes, r, limit))
    }

    /// [`NearFirst::step`] with the leaf test given: `leaf(block, lanes,
    /// limit)` answers the closest hit it accepts among those lanes.
    #[inline(always)]
    fn step_with<K: Kernel>(
        &mut self,
        k: K,
        tree: Tree,
        r: &RayPrep,
        stack: &mut Stack,
        leaf: &mut impl FnMut(usize, u32, f32) -> Option<(usize, LaneHit)>,
    ) -> bool {
        if !self.live {
            return false;
        }
        let node = &tree.nodes[self.index as usize];
        let (hits, near) = k.node(node, r, self.t_max * TMAX_GROW);
        let mut slot_mask = hits & 0x00ff_ffff;
        while slot_mask != 0 {
            let block = slot_mask.trailing_zeros() / LANES as u32;
            let shift = block * LANES as u32;
            let lanes = (slot_mask >> shift) & ((1 << LANES) - 1);
            slot_mask &= !(((1 << LANES) - 1) << shift);
            let block = (node.slot_base / LANES as u32 + block) as usize;
            let limit = block_limit(self.t_max, &self.best);
            if let Some((lane, h)) = leaf(block, lanes, limit)
                && nearer(h.t, block * LANES + lane, &self.best)
            {
                self.best = Some((block * LANES + lane, h));
                self.t_max = h.t;
            }
        }
        // The box test's acceptance bound for the current t_max: a child
        // entered beyond it cannot hold a nearer hit.
        let cull = self.t_max * TMAX_GROW * (1.0 + crate::node::T_SLACK);
        let mut inner = (hits >> 24) as u8;
        let mut kids = [(0.0f32, 0u32); 8];
        let mut n = 0;
        while inner != 0 {
            let c = inner.trailing_zeros();
            inner &= inner - 1;
            if near[c as usize] <= cull {
                let rank = (node.imask as u32 & ((1 << c) - 1)).count_ones();
                kids[n] = (near[c as usize], node.child_base + rank);
                n += 1;
            }
        }
        if n > 1 {
            // Insertion sort, nearest first (n ≤ 8); equal distances keep
            // slot order, so the walk is the same on every run.
            for i in 1..n {
                let k = kids[i];
                let mut j = i;
                while j > 0 && kids[j - 1].0 > k.0 {
                    kids[j] = kids[j - 1];
                    j -= 1;
                }
                kids[j] = k;
            }
            for &(d, i) in kids[1..n].iter().rev() {
                stack.push(pack(d.to_bits(), i));
            }
        }
        if n > 0 {
            self.index = kids[0].1;
            return true;
        }
        loop {
            let Some(e) = stack.pop() else {
                self.live = false;
                return false;
            };
            // Entry distances are ≥ 0, so their bits order like the floats.
            let d = f32::from_bits((e >> 32) as u32);
            if d <= cull {
                self.index = e as u32;
                return true;
            }
        }
    }
}

/// Whether anything is hit with 0 < t < `t_max`; stops at the first hit.
#[inline(always)]
pub(crate) fn occluded<K: Kernel>(k: K, tree: Tree, r: &RayPrep, t_max: f32, stack: &mut Stack) -> bool {
    occluded_below(k, tree, 0, r, t_max, stack)
}

/// [`occluded`] restricted to the subtree of node `start` (the single-ray
/// fallback of a thinned-out packet).
#[inline(always)]
pub(crate) fn occluded_below<K: Kernel>(
    k: K,
    tree: Tree,
    start: u32,
    r: &RayPrep,
    t_max: f32,
    stack: &mut Stack,
) -> bool {
    let mut hit = false;
    walk(k, tree, start, r, t_max, stack, |block, lanes, t| {
        if k.any(&tree.blocks[block], lanes, r, t) {
            hit = true;
            None
        } else {
            Some(t)
        }
    });
    hit
}

/// [`closest_near_first`] that asks `accept(slot, hit)` about every
/// candidate hit on a lane flagged in `flags` (one 4-bit lane mask per
/// block) and skips the rejected ones: the nearest accepted hit. Unflagged
/// lanes are never asked about. `accept` may be called for hits that a
/// nearer one later replaces, at most once per slot.
#[inline(always)]
pub(crate) fn closest_filtered<K: Kernel>(
    k: K,
    tree: Tree,
    flags: &[u8],
    r: &RayPrep,
    t_max: f32,
    stack: &mut Stack,
    accept: &mut impl FnMut(usize, LaneHit) -> bool,
) -> Option<(usize, LaneHit)> {
    let mut walk = NearFirst::new(tree, t_max);
    let mut leaf = |block: usize, lanes: u32, t: f32| {
        let b = &tree.blocks[block];
        let flagged = flags[block] as u32 & lanes;
        if flagged == 0 {
            return k.closest(b, lanes, r, t);
        }
        let mut lanes = lanes;
        while lanes != 0 {
            let (lane, h) = k.closest(b, lanes, r, t)?;
            if flagged & (1 << lane) == 0 || accept(block * LANES + lane, h) {
                return Some((lane, h));
            }
            lanes &= !(1 << lane);
        }
        None
    };
    while walk.step_with(k, tree, r, stack, &mut leaf) {}
    walk.best
}

/// [`occluded`] that asks `blocks(slot, hit)` about every hit with
/// 0 < t < `t_max` on a lane flagged in `flags`, in no particular order,
/// each slot at most once; an unflagged hit, or a flagged one it answers
/// `true` for, ends the walk as occluded.
#[inline(always)]
pub(crate) fn occluded_filtered<K: Kernel>(
    k: K,
    tree: Tree,
    flags: &[u8],
    r: &RayPrep,
    t_max: f32,
    stack: &mut Stack,
    blocks: &mut impl FnMut(usize, LaneHit) -> bool,
) -> bool {
    let mut hit = false;
    walk(k, tree, 0, r, t_max, stack, |block, lanes, t| {
        let b = &tree.blocks[block];
        let flagged = flags[block] as u32 & lanes;
        let opaque = lanes & !flagged;
        if opaque != 0 && k.any(b, opaque, r, t) {
            hit = true;
            return None;
        }
        let mut rest = flagged;
        while rest != 0 {
            let Some((lane, h)) = k.closest(b, rest, r, t) else { break };
            rest &= !(1 << lane);
            if blocks(block * LANES + lane, h) {
                hit = true;
                return None;
            }
        }
        Some(t)
    });
    hit
}

#[cfg(test)]
mod tests {
    /// `above_hit` is `next_up` for every positive finite float: random
    /// bit patterns, and the ends (the smallest subnormal, the last
    /// subnormal, the smallest normal, the largest finite, which goes to
    /// infinity).
    #[test]
    fn above_hit_is_next_up_for_hits() {
        let mut rng = fastrand::Rng::with_seed(5);
        let ends = [f32::from_bits(1), f32::from_bits(0x007f_ffff), f32::MIN_POSITIVE, f32::MAX, 1.0];
        let random = (0..100_000).map(|_| f32::from_bits(rng.u32(1..f32::INFINITY.to_bits())));
        for t in ends.into_iter().chain(random) {
            assert_eq!(super::above_hit(t).to_bits(), t.next_up().to_bits(), "{t:e}");
        }
    }
}
