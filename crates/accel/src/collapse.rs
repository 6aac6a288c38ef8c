//! Binary BVH → 8-wide nodes and triangle slots, in parallel.
//!
//! The wide tree is chosen by the dynamic programme of Ylitie, Karras and
//! Laine (HPG 2017, §3.1), as obvhs' converter does: for every binary node
//! `n` and every `i` in 0..7, the SAH cost of representing `n`'s subtree
//! as at most `i + 1` children of a wide node (a leaf of ≤ 3 triangles, a
//! wide inner node, or a split among both binary children). Three
//! parallel passes: the
//! programme (bottom-up), the size of every wide subtree (nodes, slots),
//! then the nodes and slots themselves (top-down, each subtree into its
//! own pre-sized region): each node's inner children are consecutive, and
//! each node's leaf triangles start on a whole block of slots.
//!
//! The passes recurse once per binary level; `build.rs` runs them
//! single-threaded on a big stack when the binary tree is very deep.
use std::sync::atomic::{AtomicBool, Ordering};

use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;

use crate::layout::LANES;
use crate::node::Node;
use crate::quantize::requantize;

/// SAH cost of testing one triangle, relative to one box test.
const PRIM_COST: f32 = 0.3;
/// Largest leaf (the CWBVH meta byte counts up to 3 in unary).
const MAX_LEAF: u32 = 3;
/// Binary levels near the root at which work is forked onto the pool
/// (2^12 tasks are plenty for any core count; below, forking costs more
/// than it gains).
const FORK_LEVELS: u32 = 12;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Kind {
    #[default]
    Leaf,
    Inner,
    /// Split the slots between the two binary children.
    Split,
}

/// One decision of the programme: what to do with a subtree given a
/// budget of slots (index i: at most i + 1 slots), and for `Split` (and for
/// `Inner`: the split of the new node's own 8 slots) the budgets of the
/// left and right child. Packed in a byte: kind in bits 6..8, left in 3..6,
/// right in 0..3.
#[derive(Clone, Copy, Debug, Default)]
struct Choice(u8);

impl Choice {
    fn new(kind: Kind, left: u8, right: u8) -> Choice {
        Choice(((kind as u8) << 6) | (left << 3) | right)
    }
    fn kind(self) -> Kind {
        match self.0 >> 6 {
            0 => Kind::Leaf,
            1 => Kind::Inner,
            _ => Kind::Split,
        }
    }
    fn left(self) -> usize {
        ((self.0 >> 3) & 7) as usize
    }
    fn right(self) -> usize {
        (self.0 & 7) as usize
    }
}

/// The wide tree: nodes (boxes quantized) and, per triangle slot, the
/// binary BVH primitive index (`u32::MAX` for padding).
pub(crate) struct Wide {
    pub nodes: Vec<Node>,
    pub slots: Vec<u32>,
}

/// Up to 8 binary node indices, without allocating.
#[derive(Default)]
struct Kids {
    len: usize,
    ids: [usize; 8],
}

impl Kids {
    fn push(&mut self, n: usize) {
        self.ids[self.len] = n;
        self.len += 1;
    }
    fn as_slice(&self) -> &[usize] {
        &self.ids[..self.len]
    }
}

/// A slice that tasks write to at disjoint indices.
struct Disjoint<T>(*mut T, usize);
// SAFETY: sharing the pointer between tasks is sound because `write`'s
// contract gives every index one writer and no reader until all writers
// are done; the values moved across threads are `Send`.
unsafe impl<T: Send> Sync for Disjoint<T> {}
// SAFETY: as for `Sync`: the slice it points into outlives every task
// (the caller joins them before reading), and `T: Send`.
unsafe impl<T: Send> Send for Disjoint<T> {}
impl<T> Disjoint<T> {
    /// # Safety
    /// Each index is written by one task only, and read only after all
    /// writers have finished.
    unsafe fn write(&self, i: usize, v: T) {
        assert!(i < self.1);
        // SAFETY: i is in bounds (checked above), and the caller guarantees
        // that no other task writes or reads index i meanwhile.
        unsafe { self.0.add(i).write(v) }
    }
}

struct Collapser<'a> {
    bvh2: &'a Bvh2,
    parallel: bool,
    /// With `parallel`: binary levels the recursion may go down (pool
    /// threads have small stacks); deeper trees set `too_deep`.
    max_level: u32,
    too_deep: AtomicBool,
}

impl Collapser<'_> {
    fn fork(&self, level: u32) -> bool {
        self.parallel && level < FORK_LEVELS
    }

    /// Fills `choices[n]` for the subtree at `n` (`level` binary levels
    /// below the root); returns the subtree's costs per budget and its
    /// triangle count.
    fn cost(&self, n: usize, level: u32, choices: &Disjoint<[Choice; 7]>) -> ([f32; 7], u32) {
        let node = &self.bvh2.nodes[n];
        let area = node.aabb().half_area();
        if level > self.max_level {
            self.too_deep.store(true, Ordering::Relaxed);
            return ([0.0; 7], 1);
        }
        if node.is_leaf() {
            debug_assert_eq!(node.prim_count, 1);
            // SAFETY: only this call writes index n.
            unsafe { choices.write(n, [Choice::new(Kind::Leaf, 0, 0); 7]) };
            return ([area * PRIM_COST; 7], 1);
        }
        let (l, r) = (node.first_index as usize, node.first_index as usize + 1);
        let ((cl, nl), (cr, nr)) = if self.fork(level) {
            rayon::join(|| self.cost(l, level + 1, choices), || self.cost(r, level + 1, choices))
        } else {
            (self.cost(l, level + 1, choices), self.cost(r, level + 1, choices))
        };
        let count = nl + nr;

        let mut cost = [0.0f32; 7];
        let mut choice = [Choice::default(); 7];
        // Budget 0 (one slot): a leaf, or a wide node whose 8 slots are
        // split between the binary children.
        let mut split = (f32::INFINITY, 0, 0);
        for k in 0..7 {
            let c = cl[k] + cr[6 - k];
            if c < split.0 {
                split = (c, k as u8, 6 - k as u8);
            }
        }
        let leaf = if count <= MAX_LEAF { count as f32 * area * PRIM_COST } else { f32::INFINITY };
        let inner = split.0 + area;
        cost[0] = leaf.min(inner);
        choice[0] = Choice::new(if leaf < inner { Kind::Leaf } else { Kind::Inner }, split.1, split.2);
        // Budget i ≥ 1 (up to i + 1 slots): as with fewer, or split.
        for i in 1..7 {
            cost[i] = cost[i - 1];
            choice[i] = choice[i - 1];
            for k in 0..i {
                let c = cl[k] + cr[i - k - 1];
                if c < cost[i] {
                    cost[i] = c;
                    choice[i] = Choice::new(Kind::Split, k as u8, (i - k - 1) as u8);
                }
            }
        }
        // SAFETY: only this call writes index n.
        unsafe { choices.write(n, choice) };
        (cost, count)
    }

    /// The (up to 8) binary nodes that become children of the wide node at
    /// `n`, distributing `n`'s slots as `choices` decided.
    fn children(&self, n: usize, budget: usize, choices: &[[Choice; 7]], out: &mut Kids) {
        let node = &self.bvh2.nodes[n];
        if node.is_leaf() {
            out.push(n);
            return;
        }
        let c = choices[n][budget];
        for (child, b) in [(node.first_index as usize, c.left()), (node.first_index as usize + 1, c.right())] {
            if choices[child][b].kind() == Kind::Split {
                self.children(child, b, choices, out);
            } else {
                out.push(child);
            }
        }
    }

    fn is_inner_child(&self, n: usize, choices: &[[Choice; 7]]) -> bool {
        !self.bvh2.nodes[n].is_leaf() && choices[n][0].kind() == Kind::Inner
    }

    /// Binary primitive indices under `n` (a leaf child: at most 3) into
    /// `out`; returns how many.
    fn prims(&self, n: usize, out: &mut [u32; 3], len: usize) -> usize {
        let node = &self.bvh2.nodes[n];
        if node.is_leaf() {
            out[len] = self.bvh2.primitive_indices[node.first_index as usize];
            len + 1
        } else {
            let len = self.prims(node.first_index as usize, out, len);
            self.prims(node.first_index as usize + 1, out, len)
        }
    }

    /// Children of the wide node at `n`, in the slots in the order the
    /// programme found them. (No octant ordering as in the paper: the
    /// closest-hit traversal sorts children by distance itself, and for
    /// shadow rays the order made no measurable difference, while the
    /// assignment cost ~7% of the build.)
    fn slotted_children(&self, n: usize, choices: &[[Choice; 7]]) -> [Option<usize>; 8] {
        let mut kids = Kids::default();
        self.children(n, 0, choices, &mut kids);
        let mut slots = [None; 8];
        for (slot, &k) in slots.iter_mut().zip(kids.as_slice()) {
            *slot = Some(k);
        }
        slots
    }

    /// Wide nodes and triangle slots in the subtree of the wide node at `n`.
    fn measure(&self, n: usize, level: u32, choices: &[[Choice; 7]], sizes: &Disjoint<(u32, u32)>) -> (u32, u32) {
        let mut kids = Kids::default();
        self.children(n, 0, choices, &mut kids);
        let mut own = 0;
        let mut inner = Kids::default();
        for &k in kids.as_slice() {
            if self.is_inner_child(k, choices) {
                inner.push(k);
            } else {
                own += self.prims(k, &mut [0; 3], 0) as u32;
            }
        }
        let (mut nodes, mut slots) = (1, own.div_ceil(LANES as u32) * LANES as u32);
        let mut add = |(a, b): (u32, u32)| {
            nodes += a;
            slots += b;
        };
        // One wide level is about three binary ones.
        if self.fork(3 * level) {
            use rayon::prelude::*;
            let sub: Vec<(u32, u32)> =
                inner.as_slice().par_iter().map(|&k| self.measure(k, level + 1, choices, sizes)).collect();
            sub.into_iter().for_each(&mut add);
        } else {
            inner.as_slice().iter().for_each(|&k| add(self.measure(k, level + 1, choices, sizes)));
        }
        // SAFETY: only the call for wide node n writes index n.
        unsafe { sizes.write(n, (nodes, slots)) };
        (nodes, slots)
    }

    /// Writes the wide node at `n` into `me` (its index is `me_index`), its
    /// descendants into `desc` (starting at index `desc_base`), and its
    /// subtree's triangle slots into `slots` (starting at `slot_base`).
    #[allow(clippy::too_many_arguments)]
    fn emit(
        &self,
        n: usize,
        level: u32,
        me: &mut Node,
        desc: &mut [Node],
        desc_base: u32,
        slots: &mut [u32],
        slot_base: u32,
        choices: &[[Choice; 7]],
        sizes: &[(u32, u32)],
    ) {
        let kids = self.slotted_children(n, choices);
        let mut node = Node { child_base: desc_base, slot_base, ..Default::default() };
        let mut child_boxes = [Aabb::empty(); 8];
        let mut inner = Kids::default();
        let mut offset = 0u32;
        for (s, k) in kids.iter().enumerate() {
            let Some(k) = *k else { continue };
            child_boxes[s] = *self.bvh2.nodes[k].aabb();
            if self.is_inner_child(k, choices) {
                node.imask |= 1 << s;
                node.meta[s] = 0b0010_0000 | (24 + s as u8);
                inner.push(k);
            } else {
                let mut p = [0; 3];
                let len = self.prims(k, &mut p, 0);
                node.meta[s] = offset as u8 | ([0, 0b0010_0000, 0b0110_0000, 0b1110_0000][len]);
                slots[offset as usize..offset as usize + len].copy_from_slice(&p[..len]);
                offset += len as u32;
            }
        }
        requantize(&mut node, self.bvh2.nodes[n].aabb(), &child_boxes);
        *me = node;

        let own_slots = offset.div_ceil(LANES as u32) * LANES as u32;
        let inner = inner.as_slice();
        let (children, mut rest) = desc.split_at_mut(inner.len());
        let (_, mut slot_rest) = slots.split_at_mut(own_slots as usize);
        let mut next_desc = desc_base + inner.len() as u32;
        let mut next_slot = slot_base + own_slots;
        let mut jobs = Vec::with_capacity(inner.len());
        for (&k, child) in inner.iter().zip(children.iter_mut()) {
            let (nodes, nslots) = sizes[k];
            let (d, r) = std::mem::take(&mut rest).split_at_mut(nodes as usize - 1);
            let (sl, sr) = std::mem::take(&mut slot_rest).split_at_mut(nslots as usize);
            jobs.push((k, child, d, next_desc, sl, next_slot));
            rest = r;
            slot_rest = sr;
            next_desc += nodes - 1;
            next_slot += nslots;
        }
        let run = |(k, child, d, db, sl, sb): (usize, &mut Node, &mut [Node], u32, &mut [u32], u32)| {
            self.emit(k, level + 1, child, d, db, sl, sb, choices, sizes)
        };
        if self.fork(3 * level) {
            use rayon::prelude::*;
            jobs.into_par_iter().for_each(run);
        } else {
            jobs.into_iter().for_each(run);
        }
    }
}

/// Collapses `bvh2` (PLOC output: one primitive per binary leaf) into the
/// wide tree on the current rayon pool; `None` if the binary tree is
/// deeper than `max_level` levels (then use [`collapse_serial`] on a
/// thread with a big stack).
pub(crate) fn collapse(bvh2: &Bvh2, max_level: u32) -> Option<Wide> {
    run(Collapser { bvh2, parallel: true, max_level, too_deep: AtomicBool::new(false) })
}

/// [`collapse`] on the calling thread, however deep the tree: the stack
/// must have room for its depth.
pub(crate) fn collapse_serial(bvh2: &Bvh2) -> Wide {
    let c = Collapser { bvh2, parallel: false, max_level: u32::MAX, too_deep: AtomicBool::new(false) };
    run(c).expect("no depth limit")
}

fn run(c: Collapser) -> Option<Wide> {
    let bvh2 = c.bvh2;
    let n = bvh2.nodes.len();
    let mut choices = vec![[Choice::default(); 7]; n];
    c.cost(0, 0, &Disjoint(choices.as_mut_ptr(), n));
    if c.too_deep.load(Ordering::Relaxed) {
        return None;
    }
    let mut sizes = vec![(0u32, 0u32); n];
    let (nodes, slots) = c.measure(0, 0, &choices, &Disjoint(sizes.as_mut_ptr(), n));
    let mut out_nodes = vec![Node::default(); nodes as usize];
    let mut out_slots = vec![u32::MAX; slots as usize];
    let (root, desc) = out_nodes.split_first_mut().expect("at least the root");
    c.emit(0, 0, root, desc, 1, &mut out_slots, 0, &choices, &sizes);
    Some(Wide { nodes: out_nodes, slots: out_slots })
}
