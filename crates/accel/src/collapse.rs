//! Binary BVH → 8-wide nodes and triangle slots, in parallel.
//!
//! The wide tree is chosen by the dynamic programme of Ylitie, Karras and
//! Laine (HPG 2017, §3.1), as obvhs' converter does: for every binary node
//! `n` and every `i` in 0..7, the SAH cost of representing `n`'s subtree
//! as at most `i + 1` children of a wide node (a leaf of ≤ 3 triangles, a
//! wide inner node, or a split among both binary children). Two parallel
//! passes: the programme (bottom-up), then the nodes and slots (top-down,
//! depth first, appended as they are made): each node's inner children are
//! consecutive, followed by their subtrees in slot order, and each node's
//! leaf triangles start on a whole block of slots. Near the root the
//! children's subtrees are made by parallel tasks into regions of their
//! own, appended in slot order afterwards, so the layout is the same for
//! any number of threads.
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
/// Binary levels near the root at which the programme is forked onto the
/// pool (2^12 tasks are plenty for any core count; below, forking costs
/// more than it gains).
const FORK_LEVELS: u32 = 12;
/// Wide levels near the root whose children are emitted in parallel (up
/// to 64 tasks): each task's nodes are copied once more per level.
const FORK_WIDE_LEVELS: u32 = 2;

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

    /// Whether the children of a wide node `level` wide levels below the
    /// root are emitted as parallel tasks.
    fn fork_wide(&self, level: u32) -> bool {
        self.parallel && level < FORK_WIDE_LEVELS && rayon::current_num_threads() > 1
    }

    /// Writes the wide node at binary node `n` into `out.nodes[me]` and
    /// appends its subtree: its leaf triangles' slots (padded to a whole
    /// block), a block for its inner children, then each inner child's
    /// subtree in slot order.
    fn emit(&self, n: usize, level: u32, me: usize, out: &mut Region, choices: &[[Choice; 7]]) {
        let kids = self.slotted_children(n, choices);
        let slot_base = out.slots.len();
        let mut node = Node { child_base: out.nodes.len() as u32, slot_base: slot_base as u32, ..Default::default() };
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
                out.slots.extend_from_slice(&p[..len]);
                offset += len as u32;
            }
        }
        out.slots.resize(slot_base + offset.div_ceil(LANES as u32) as usize * LANES, u32::MAX);
        requantize(&mut node, self.bvh2.nodes[n].aabb(), &child_boxes);
        out.nodes[me] = node;

        let inner = inner.as_slice();
        let first = out.nodes.len();
        out.nodes.resize(first + inner.len(), Node::default());
        if self.fork_wide(level) {
            use rayon::prelude::*;
            // Each child's subtree in a region of its own (its node first),
            // then appended in order: the layout of the serial walk.
            let regions: Vec<Region> = inner
                .par_iter()
                .map(|&k| {
                    let mut r = Region { nodes: vec![Node::default()], slots: Vec::new() };
                    self.emit(k, level + 1, 0, &mut r, choices);
                    r
                })
                .collect();
            for (i, r) in regions.into_iter().enumerate() {
                // Region index j ≥ 1 lands at out.nodes.len() + j − 1.
                let (nb, sb) = (out.nodes.len() as u32 - 1, out.slots.len() as u32);
                let mut moved =
                    r.nodes.iter().map(|x| Node { child_base: x.child_base + nb, slot_base: x.slot_base + sb, ..*x });
                out.nodes[first + i] = moved.next().expect("the child's own node");
                out.nodes.extend(moved);
                out.slots.extend_from_slice(&r.slots);
            }
        } else {
            for (i, &k) in inner.iter().enumerate() {
                self.emit(k, level + 1, first + i, out, choices);
            }
        }
    }
}

/// Wide nodes and triangle slots as laid out so far; `child_base` and
/// `slot_base` count from the start of these vectors.
struct Region {
    nodes: Vec<Node>,
    slots: Vec<u32>,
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
    // Room for a wide node per 4 triangles and 3 slots per 2, more than
    // trees take (the dragon: 1 per 8, 7 per 6); untouched room costs nothing.
    let tris = n.div_ceil(2);
    let mut out = Region { nodes: Vec::with_capacity(tris / 4 + 1), slots: Vec::with_capacity(tris * 3 / 2 + LANES) };
    out.nodes.push(Node::default());
    c.emit(0, 0, 0, &mut out, &choices);
    Some(Wide { nodes: out.nodes, slots: out.slots })
}
