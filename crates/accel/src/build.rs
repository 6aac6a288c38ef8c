//! Building the BVH: valid triangles' boxes (pre-split for `High`), the
//! binary tree by obvhs' PLOC and reinsertion, the collapse to 8-wide
//! nodes, and the triangle blocks.
use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::PlocBuilder;
use obvhs::splits::split_aabbs_preset;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

use crate::collapse::Wide;
use crate::layout::{LANES, TriBlock};
use crate::preset::BuildQuality;
use crate::traverse;
use crate::tree::{Bvh, Kernel};

/// Binary trees deeper than this are collapsed single-threaded on a
/// thread with a stack big enough for the recursion.
const DEEP_BVH2: usize = 1_000;

/// The largest |coordinate| a triangle (or an instance's box) may have to
/// be in a tree: PLOC merges by surface area in `f32`, and the area of a box
/// about 2e19 wide overflows, which breaks its pairing (a panic, found by
/// fuzzing). Beyond it a triangle is treated as non-finite: never hit.
pub const MAX_COORDINATE: f32 = 1e18;

/// Whether a triangle can ever be hit: vertices within
/// ±[`MAX_COORDINATE`] and non-zero area (checked in `f64`, where the cross
/// product of `f32` edges is exact enough to be zero only for truly
/// collinear vertices).
pub(crate) fn is_valid(t: &[Vec3; 3]) -> bool {
    let inside = |p: Vec3| p.abs().max_element() <= MAX_COORDINATE;
    if !(inside(t[0]) && inside(t[1]) && inside(t[2])) {
        return false;
    }
    let n = (t[1].as_dvec3() - t[0].as_dvec3()).cross(t[2].as_dvec3() - t[0].as_dvec3());
    n != glam::DVec3::ZERO && n.is_finite()
}

fn tri_aabb(t: &[Vec3; 3]) -> Aabb {
    let (a, b, c) = (Vec3A::from(t[0]), Vec3A::from(t[1]), Vec3A::from(t[2]));
    Aabb::new(a.min(b).min(c), a.max(b).max(c))
}

/// Longest root-to-leaf path of a binary BVH, without recursion.
fn bvh2_depth(bvh2: &Bvh2) -> usize {
    if bvh2.nodes.is_empty() {
        return 0;
    }
    let mut depth = vec![0u32; bvh2.nodes.len()];
    depth[0] = 1;
    let mut max = 1;
    let mut todo = vec![0usize];
    while let Some(i) = todo.pop() {
        let n = &bvh2.nodes[i];
        max = max.max(depth[i]);
        if !n.is_leaf() {
            for c in [n.first_index as usize, n.first_index as usize + 1] {
                depth[c] = depth[i] + 1;
                todo.push(c);
            }
        }
    }
    max as usize
}

/// The wide tree for `bvh2` (see `collapse.rs`). Its passes recurse once
/// per binary level: trees deeper than `DEEP_BVH2` run single-threaded on
/// a thread with a big enough stack.
fn collapse(bvh2: &Bvh2) -> Wide {
    if let Some(wide) = crate::collapse::collapse(bvh2, DEEP_BVH2 as u32) {
        return wide;
    }
    let depth = bvh2_depth(bvh2);
    std::thread::scope(|s| {
        std::thread::Builder::new()
            .stack_size(depth * 2048 + (1 << 20))
            .spawn_scoped(s, || crate::collapse::collapse_serial(bvh2))
            .expect("spawn BVH collapse thread")
            .join()
            .expect("BVH collapse panicked")
    })
}
impl Bvh {
    /// Builds over `triangles` (world space) with [`BuildQuality::Balanced`].
    /// Degenerate (zero-area) or non-finite triangles keep their index but
    /// are never hit; an empty slice gives a BVH every query misses.
    pub fn build(triangles: &[[Vec3; 3]]) -> Bvh {
        Bvh::build_with(triangles, BuildQuality::default())
    }

    /// Builds with the given preset. Parallel on the current rayon pool.
    pub fn build_with(triangles: &[[Vec3; 3]], quality: BuildQuality) -> Bvh {
        Bvh::build_flagged(triangles, quality, &[])
    }

    /// Builds with `non_opaque[i]` marking triangle `i` as one whose hits
    /// the filtered queries ([`Bvh::closest_hit_filtered`],
    /// [`Bvh::occluded_filtered`]) ask about; `non_opaque` is empty (none
    /// flagged) or one entry per triangle. Flagged triangles are never
    /// pre-split ([`BuildQuality::High`] splits only the others), so each
    /// sits in exactly one leaf slot and a filter sees each hit once.
    ///
    /// # Panics
    ///
    /// With `u32::MAX` triangles or more, or a `non_opaque` that is neither
    /// empty nor one flag per triangle.
    pub fn build_flagged(triangles: &[[Vec3; 3]], quality: BuildQuality, non_opaque: &[bool]) -> Bvh {
        assert!(triangles.len() < u32::MAX as usize, "too many triangles");
        assert!(non_opaque.is_empty() || non_opaque.len() == triangles.len(), "one flag per triangle");
        let flagged = |i: u32| non_opaque.get(i as usize).copied().unwrap_or(false);
        let params = quality.params();
        let valid: Vec<u32> =
            (0..triangles.len() as u32).into_par_iter().filter(|&i| is_valid(&triangles[i as usize])).collect();
        let mut bvh = Bvh {
            nodes: Vec::new(),
            blocks: Vec::new(),
            ids: Vec::new(),
            flags: Vec::new(),
            stack_need: 0,
            corners: (Vec3::ZERO, Vec3::ZERO),
            packets_ok: false,
            kernel: Kernel::detect(),
            #[cfg(target_arch = "x86_64")]
            wide: crate::packet::Avx512::detect(),
            narrow: false,
            input_triangles: triangles.len(),
            triangles: valid.len(),
            references: 0,
            max_depth: 0,
            #[cfg(test)]
            force_deep_stack: false,
        };
        if valid.is_empty() {
            return bvh;
        }

        // One box per triangle, or several per large triangle when
        // pre-splitting; `owner[box]` is the box's index into `valid`.
        let mut boxes: Vec<Aabb> = valid.par_iter().map(|&i| tri_aabb(&triangles[i as usize])).collect();
        let mut owner: Vec<u32> = (0..valid.len() as u32).collect();
        // Flagged triangles are kept whole: set aside before the split.
        let mut kept: (Vec<Aabb>, Vec<u32>) = (Vec::new(), Vec::new());
        if params.pre_split && non_opaque.contains(&true) {
            let (mut split_boxes, mut split_owner) = (Vec::with_capacity(boxes.len()), Vec::with_capacity(boxes.len()));
            for (b, o) in boxes.into_iter().zip(owner) {
                if flagged(valid[o as usize]) {
                    kept.0.push(b);
                    kept.1.push(o);
                } else {
                    split_boxes.push(b);
                    split_owner.push(o);
                }
            }
            (boxes, owner) = (split_boxes, split_owner);
        }
        if params.pre_split && !boxes.is_empty() {
            let tris: Vec<Triangle> = valid
                .iter()
                .map(|&i| {
                    let [v0, v1, v2] = triangles[i as usize].map(Vec3A::from);
                    Triangle { v0, v1, v2 }
                })
                .collect();
            let (mut sum, mut largest) = (0.0f32, 0.0f32);
            for b in &boxes {
                sum += b.half_area();
                largest = largest.max(b.half_area());
            }
            let average = sum / boxes.len() as f32;
            split_aabbs_preset(&mut boxes, &mut owner, &tris, average, largest);
            // Clipped pieces are computed in f32: pad them a few ulps so
            // together they still cover the whole triangle.
            boxes.par_iter_mut().for_each(|b| {
                let pad = b.min.abs().max(b.max.abs()).max_element() * (4.0 * f32::EPSILON);
                b.min -= pad;
                b.max += pad;
            });
        }
        boxes.append(&mut kept.0);
        owner.append(&mut kept.1);
        bvh.references = boxes.len();

        let indices: Vec<u32> = (0..boxes.len() as u32).collect();
        let mut bvh2 = PlocBuilder::with_capacity(boxes.len()).build(
            params.search,
            &boxes,
            indices,
            params.sort,
            params.search_depth_threshold,
        );
        ReinsertionOptimizer::default().run(&mut bvh2, params.reinsertion, None);

        let wide = collapse(&bvh2);
        drop(bvh2);

        bvh.lay_out(wide, &owner, &valid, triangles);
        if non_opaque.contains(&true) {
            bvh.flags = bvh
                .ids
                .chunks_exact(LANES)
                .map(|ids| {
                    ids.iter()
                        .enumerate()
                        .fold(0u8, |m, (lane, &id)| m | ((id != u32::MAX && flagged(id)) as u8) << lane)
                })
                .collect();
        }
        bvh
    }

    /// Fills the triangle blocks from the wide tree's slots.
    fn lay_out(&mut self, wide: Wide, owner: &[u32], valid: &[u32], triangles: &[[Vec3; 3]]) {
        // Slot → binary primitive (a box) → its index into `valid` → input id.
        let tri_of = |prim: u32| valid[owner[prim as usize] as usize];
        // Slots run in tree order, triangles in the file's: nearly every
        // copy misses the cache, so the triangle `AHEAD` slots on is fetched
        // meanwhile.
        const AHEAD: usize = 16;
        const CHUNK: usize = 256;
        let slots = &wide.slots;
        let mut blocks = vec![TriBlock::default(); slots.len() / LANES];
        let mut ids = vec![u32::MAX; slots.len()];
        blocks.par_chunks_mut(CHUNK).zip(ids.par_chunks_mut(CHUNK * LANES)).enumerate().for_each(
            |(chunk, (blocks, ids))| {
                let first = chunk * CHUNK * LANES;
                for (i, id) in ids.iter_mut().enumerate() {
                    #[cfg(target_arch = "x86_64")]
                    if let Some(&next) = slots.get(first + i + AHEAD).filter(|&&p| p != u32::MAX) {
                        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
                        let at = &triangles[tri_of(next) as usize] as *const [Vec3; 3] as *const i8;
                        // SAFETY: SSE is part of x86-64; a prefetch never faults.
                        unsafe { _mm_prefetch::<_MM_HINT_T0>(at) };
                    }
                    let prim = slots[first + i];
                    if prim != u32::MAX {
                        *id = tri_of(prim);
                        blocks[i / LANES].set(i % LANES, &triangles[*id as usize]);
                    }
                }
            },
        );
        self.nodes = wide.nodes;
        self.blocks = blocks;
        self.ids = ids;
        self.max_depth = self.depth();
        self.stack_need = traverse::stack_need(self.max_depth);
        let max_exponent = self.nodes.par_iter().map(|n| n.e[0].max(n.e[1]).max(n.e[2])).max().unwrap_or(0);
        self.packets_ok = crate::packet::spacing_allows_packets(max_exponent);
        if let Some(root) = self.nodes.first() {
            let p = Vec3::from(root.p);
            self.corners = (p, p + Vec3::from(root.spacing()) * 255.0);
        }
    }

    /// Levels on the longest root-to-leaf path, without recursion.
    fn depth(&self) -> usize {
        let mut max = 0;
        let mut todo = vec![(0usize, 1usize)];
        while let Some((i, d)) = todo.pop() {
            max = max.max(d);
            let n = &self.nodes[i];
            for k in 0..n.imask.count_ones() as usize {
                todo.push((n.child_base as usize + k, d + 1));
            }
        }
        max
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use obvhs::bvh2::node::Bvh2Node;

    /// The wide tree's layout does not depend on the thread count: one
    /// thread walks serially, more emit the top levels' subtrees as
    /// parallel regions appended in the same order.
    #[test]
    fn layout_is_the_same_for_any_thread_count() {
        let mut rng = fastrand::Rng::with_seed(5);
        let tris: Vec<[Vec3; 3]> = (0..20_000)
            .map(|_| {
                let c = Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 10.0;
                [c, c + Vec3::new(rng.f32(), 0.0, rng.f32()) * 0.3, c + Vec3::new(0.0, rng.f32(), rng.f32()) * 0.3]
            })
            .collect();
        let build = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            pool.install(|| Bvh::build(&tris))
        };
        let one = build(1);
        assert!(one.nodes.len() > 1_000);
        for threads in [2, 3, 8] {
            let other = build(threads);
            assert!(one.nodes == other.nodes, "nodes differ with {threads} threads");
            assert_eq!(one.ids, other.ids, "slots differ with {threads} threads");
        }
    }

    /// A binary tree that is one long chain (each inner node has a leaf and
    /// the rest of the chain): the conversion must not overflow the stack.
    #[test]
    fn collapses_a_chain_deeper_than_the_stack() {
        let n = 100_000u32;
        let mut nodes = vec![Bvh2Node::default(); 2 * n as usize - 1];
        let leaf = |k: u32| Aabb::new(Vec3A::new(k as f32, 0.0, 0.0), Vec3A::new(k as f32 + 0.5, 1.0, 1.0));
        // Inner node j at 2j has children 2j+1 (leaf j) and 2j+2.
        let last = 2 * (n as usize - 1);
        nodes[last] = Bvh2Node::new(leaf(n - 1), 1, n - 1);
        for j in (0..n as usize - 1).rev() {
            nodes[2 * j + 1] = Bvh2Node::new(leaf(j as u32), 1, j as u32);
            let b = leaf(j as u32).union(nodes[2 * j + 2].aabb());
            nodes[2 * j] = Bvh2Node::new(b, 0, 2 * j as u32 + 1);
        }
        let bvh2 = Bvh2 { nodes, primitive_indices: (0..n).collect(), ..Default::default() };
        assert_eq!(bvh2_depth(&bvh2), n as usize);
        let wide = collapse(&bvh2);
        let mut prims: Vec<u32> = wide.slots.iter().copied().filter(|&p| p != u32::MAX).collect();
        prims.sort_unstable();
        assert_eq!(prims, (0..n).collect::<Vec<_>>());
    }
}
