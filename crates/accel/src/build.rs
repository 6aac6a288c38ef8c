//! Building the BVH and answering queries on it.
use std::cell::RefCell;
use std::mem::MaybeUninit;

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};
use obvhs::splits::split_aabbs_preset;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

use crate::collapse::Wide;
use crate::layout::{LANES, TriBlock};
use crate::node::Node;
use crate::traverse::{self, Portable, Stack, Tree};
use crate::watertight::{LaneHit, RayPrep};
use crate::{Hit, Ray};

/// Stack entries kept on the call stack; deeper trees use a per-thread
/// buffer (allocated once per thread, not per ray).
const INLINE_STACK: usize = 128;

/// Binary trees deeper than this are collapsed single-threaded on a
/// thread with a stack big enough for the recursion.
const DEEP_BVH2: usize = 1_000;

thread_local! {
    static DEEP_STACK: RefCell<Vec<MaybeUninit<u64>>> = const { RefCell::new(Vec::new()) };
}

/// Build presets: how much time to spend for faster queries later.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BuildQuality {
    /// PLOC with the smallest search radius, no reinsertion: the fastest
    /// build, trees about 15–20% slower to trace than `Balanced`.
    Fast,
    /// PLOC with a search radius of 2 and a little reinsertion: within
    /// ~5% of `High` in ray speed (on a 1M-triangle heightfield) for
    /// about 60% of its build time.
    #[default]
    Balanced,
    /// Large triangles pre-split into several boxes, PLOC search radius
    /// 14, more reinsertion, 128-bit Morton codes.
    High,
}

impl BuildQuality {
    /// All presets, for tests and benchmarks.
    pub const ALL: [BuildQuality; 3] = [BuildQuality::Fast, BuildQuality::Balanced, BuildQuality::High];

    fn params(self) -> Params {
        match self {
            BuildQuality::Fast => Params {
                pre_split: false,
                search: PlocSearchDistance::Minimum,
                search_depth_threshold: 0,
                reinsertion: 0.0,
                sort: SortPrecision::U64,
            },
            BuildQuality::Balanced => Params {
                pre_split: false,
                search: PlocSearchDistance::VeryLow,
                search_depth_threshold: 0,
                reinsertion: 0.02,
                sort: SortPrecision::U64,
            },
            BuildQuality::High => Params {
                pre_split: true,
                search: PlocSearchDistance::Medium,
                search_depth_threshold: 2,
                reinsertion: 0.1,
                sort: SortPrecision::U128,
            },
        }
    }
}

struct Params {
    pre_split: bool,
    search: PlocSearchDistance,
    search_depth_threshold: usize,
    reinsertion: f32,
    sort: SortPrecision,
}

/// Which box and triangle tests the queries run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kernel {
    Portable,
    /// Holds the proof that the CPU has AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    Avx2(crate::simd_x86::Avx2),
}

impl Kernel {
    fn detect() -> Kernel {
        #[cfg(target_arch = "x86_64")]
        if let Some(k) = crate::simd_x86::Avx2::detect() {
            return Kernel::Avx2(k);
        }
        Kernel::Portable
    }
}

/// What a filtered occlusion query's judge says about one hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnyHit {
    /// The hit blocks the ray: the query answers occluded at once.
    Block,
    /// The ray goes on past it.
    Pass,
}

/// Sizes and shape of a built BVH.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BvhStats {
    /// Triangles given to the build.
    pub input_triangles: usize,
    /// Of those, the ones that can be hit (finite, non-zero area).
    pub triangles: usize,
    /// Triangle references in leaves (more than `triangles` when large
    /// triangles were split across leaves).
    pub references: usize,
    /// Triangle slots including padding to whole blocks.
    pub slots: usize,
    /// 8-wide nodes.
    pub nodes: usize,
    /// Levels of 8-wide nodes on the longest root-to-leaf path.
    pub max_depth: usize,
    /// Bytes held by the BVH (nodes, triangle blocks, id map).
    pub memory_bytes: usize,
    /// Whether queries run on the AVX2 path.
    pub simd: bool,
}

/// A BVH over world-space triangles. Build once, query from any number of
/// threads.
pub struct Bvh {
    pub(crate) nodes: Vec<Node>,
    blocks: Vec<TriBlock>,
    /// Input triangle index per slot (`u32::MAX` for padding).
    ids: Vec<u32>,
    /// Per block, the lanes holding a triangle the caller flagged
    /// non-opaque (bit `lane`); empty when none was flagged.
    flags: Vec<u8>,
    /// Stack entries a query may need (`traverse::stack_need` of the depth).
    pub(crate) stack_need: usize,
    /// A box holding every node's corner `p` (the root's decoded box), for
    /// the box test's slack.
    pub(crate) corners: (Vec3, Vec3),
    /// Whether every node's grid spacing allows packet queries (see
    /// `packet/prep.rs`).
    pub(crate) packets_ok: bool,
    /// Tests: take the per-thread stack path even for shallow trees.
    #[cfg(test)]
    force_deep_stack: bool,
    pub(crate) kernel: Kernel,
    input_triangles: usize,
    triangles: usize,
    references: usize,
    max_depth: usize,
}

impl std::fmt::Debug for Bvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bvh").field("stats", &self.stats()).finish()
    }
}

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

    /// Whether any triangle was flagged non-opaque at the build.
    pub fn has_flagged(&self) -> bool {
        !self.flags.is_empty()
    }

    /// Fills the triangle blocks from the wide tree's slots.
    fn lay_out(&mut self, wide: Wide, owner: &[u32], valid: &[u32], triangles: &[[Vec3; 3]]) {
        // Slot → binary primitive (a box) → its index into `valid` → input id.
        let tri_of = |prim: u32| valid[owner[prim as usize] as usize];
        let (blocks, ids): (Vec<TriBlock>, Vec<[u32; LANES]>) = wide
            .slots
            .par_chunks(LANES)
            .map(|prims| {
                let mut block = TriBlock::default();
                let mut ids = [u32::MAX; LANES];
                for (lane, &prim) in prims.iter().enumerate() {
                    if prim != u32::MAX {
                        let id = tri_of(prim);
                        block.set(lane, &triangles[id as usize]);
                        ids[lane] = id;
                    }
                }
                (block, ids)
            })
            .unzip();
        self.nodes = wide.nodes;
        self.blocks = blocks;
        self.ids = ids.into_iter().flatten().collect();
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

    /// Sizes, depth and memory of this BVH.
    pub fn stats(&self) -> BvhStats {
        BvhStats {
            input_triangles: self.input_triangles,
            triangles: self.triangles,
            references: self.references,
            slots: self.ids.len(),
            nodes: self.nodes.len(),
            max_depth: self.max_depth,
            memory_bytes: self.memory_bytes(),
            simd: self.kernel != Kernel::Portable,
        }
    }

    /// Bytes held by the BVH: nodes, triangle blocks (it keeps its own
    /// copy of the triangles) and the slot-to-triangle map.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<Node>()
            + self.blocks.len() * size_of::<TriBlock>()
            + self.ids.len() * size_of::<u32>()
            + self.flags.len()
    }

    /// Uses the portable (non-SIMD) kernel from now on. Answers stay the
    /// same (bit for bit for the hit `t`, `u`, `v`); for tests and
    /// benchmarks.
    #[doc(hidden)]
    pub fn force_portable_kernel(&mut self) {
        self.kernel = Kernel::Portable;
    }

    /// Tests: run queries on the per-thread stack path with exactly `need`
    /// entries.
    #[cfg(test)]
    pub(crate) fn force_deep_stack(&mut self, need: usize) {
        self.force_deep_stack = true;
        self.stack_need = need;
    }

    pub(crate) fn tree(&self) -> Tree<'_> {
        Tree { nodes: &self.nodes, blocks: &self.blocks }
    }

    /// Whether queries keep their stack on the call stack (else the
    /// per-thread buffer).
    #[inline(always)]
    pub(crate) fn inline_stack_suffices(&self) -> bool {
        #[cfg(test)]
        return self.stack_need <= INLINE_STACK && !self.force_deep_stack;
        #[cfg(not(test))]
        return self.stack_need <= INLINE_STACK;
    }

    /// Runs `f` with a traversal stack deep enough for this tree.
    #[inline(always)]
    fn with_stack<R>(&self, f: impl FnOnce(&mut Stack) -> R) -> R {
        self.with_stack_buf(|buf| f(&mut Stack::new(buf)))
    }

    /// Runs `f` with storage for a traversal stack deep enough for this
    /// tree: on the call stack, or the per-thread buffer for deep trees.
    #[inline(always)]
    pub(crate) fn with_stack_buf<R>(&self, f: impl FnOnce(&mut [MaybeUninit<u64>]) -> R) -> R {
        if self.inline_stack_suffices() {
            let mut buf = [const { MaybeUninit::uninit() }; INLINE_STACK];
            f(&mut buf)
        } else {
            DEEP_STACK.with_borrow_mut(|buf| {
                if buf.len() < self.stack_need {
                    buf.resize(self.stack_need, MaybeUninit::uninit());
                }
                // Exactly the size the tree needs: tests rely on that.
                f(&mut buf[..self.stack_need])
            })
        }
    }

    /// [`Bvh::with_stack`] with two stacks.
    #[inline(always)]
    fn with_two_stacks<R>(&self, f: impl FnOnce(&mut Stack, &mut Stack) -> R) -> R {
        if self.inline_stack_suffices() {
            let mut a = [const { MaybeUninit::uninit() }; INLINE_STACK];
            let mut b = [const { MaybeUninit::uninit() }; INLINE_STACK];
            f(&mut Stack::new(&mut a), &mut Stack::new(&mut b))
        } else {
            DEEP_STACK.with_borrow_mut(|buf| {
                let need = self.stack_need;
                if buf.len() < 2 * need {
                    buf.resize(2 * need, MaybeUninit::uninit());
                }
                let (a, b) = buf[..2 * need].split_at_mut(need);
                f(&mut Stack::new(a), &mut Stack::new(b))
            })
        }
    }

    /// The nearest hit with 0 < t < `t_max` (`t` in multiples of
    /// `ray.direction`; `t_max` may be infinite). `None` for a miss, a
    /// non-finite or zero-direction ray, or `t_max` ≤ 0 or NaN.
    pub fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        if self.nodes.is_empty() || t_max.is_nan() || t_max <= 0.0 {
            return None;
        }
        let r = RayPrep::new(ray.origin, ray.direction, self.corners)?;
        let tree = self.tree();
        let found: Option<(usize, LaneHit)> = self.with_stack(|stack| match self.kernel {
            Kernel::Portable => traverse::closest_near_first(Portable, tree, &r, t_max, stack),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2(k) => k.closest(tree, &r, t_max, stack),
        });
        self.hit_of(found)
    }

    /// A traversal's answer (slot and lane hit) as the caller's [`Hit`].
    #[inline(always)]
    pub(crate) fn hit_of(&self, found: Option<(usize, LaneHit)>) -> Option<Hit> {
        found.map(|(slot, h)| Hit { triangle: self.ids[slot], t: h.t, u: h.u, v: h.v })
    }

    /// [`Bvh::closest_hit`] of every ray in `rays` into `out` (same
    /// length), the same answers, faster: the rays are traced two at a
    /// time with their traversals interleaved.
    ///
    /// # Panics
    ///
    /// Where `rays` and `out` differ in length.
    pub fn closest_hits(&self, rays: &[Ray], t_max: f32, out: &mut [Option<Hit>]) {
        assert_eq!(rays.len(), out.len(), "one answer per ray");
        if self.nodes.is_empty() || t_max.is_nan() || t_max <= 0.0 {
            out.fill(None);
            return;
        }
        let tree = self.tree();
        let mut pairs = rays.chunks_exact(2).zip(out.chunks_exact_mut(2));
        for (ray, found) in pairs.by_ref() {
            let prep = (
                RayPrep::new(ray[0].origin, ray[0].direction, self.corners),
                RayPrep::new(ray[1].origin, ray[1].direction, self.corners),
            );
            let (Some(a), Some(b)) = prep else {
                found[0] = self.closest_hit(&ray[0], t_max);
                found[1] = self.closest_hit(&ray[1], t_max);
                continue;
            };
            let both = self.with_two_stacks(|sa, sb| match self.kernel {
                Kernel::Portable => [
                    traverse::closest_near_first(Portable, tree, &a, t_max, sa),
                    traverse::closest_near_first(Portable, tree, &b, t_max, sb),
                ],
                #[cfg(target_arch = "x86_64")]
                Kernel::Avx2(k) => k.closest_pair(tree, [&a, &b], t_max, sa, sb),
            });
            found[0] = self.hit_of(both[0]);
            found[1] = self.hit_of(both[1]);
        }
        if let (Some(ray), Some(found)) =
            (rays.chunks_exact(2).remainder().first(), out.chunks_exact_mut(2).into_remainder().first_mut())
        {
            *found = self.closest_hit(ray, t_max);
        }
    }

    /// Whether any triangle is hit with 0 < t < `t_max` (a shadow ray:
    /// e.g. `direction = light − origin`, `t_max = 1`). Stops at the first
    /// hit found. Same edge cases as [`Bvh::closest_hit`].
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        if self.nodes.is_empty() || t_max.is_nan() || t_max <= 0.0 {
            return false;
        }
        let Some(r) = RayPrep::new(ray.origin, ray.direction, self.corners) else {
            return false;
        };
        let tree = self.tree();
        self.with_stack(|stack| match self.kernel {
            Kernel::Portable => traverse::occluded(Portable, tree, &r, t_max, stack),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2(k) => k.occluded(tree, &r, t_max, stack),
        })
    }

    /// [`Bvh::closest_hit`] that skips the hits `accept` rejects: the
    /// nearest hit with 0 < t < `t_max` that is on an unflagged triangle or
    /// that `accept` answers `true` for. `accept` is asked only about
    /// flagged triangles (see [`Bvh::build_flagged`]), at most once per
    /// triangle, and maybe about hits that a nearer one then replaces.
    /// Without flagged triangles this is [`Bvh::closest_hit`].
    pub fn closest_hit_filtered(&self, ray: &Ray, t_max: f32, accept: &mut impl FnMut(Hit) -> bool) -> Option<Hit> {
        if self.flags.is_empty() {
            return self.closest_hit(ray, t_max);
        }
        if self.nodes.is_empty() || t_max.is_nan() || t_max <= 0.0 {
            return None;
        }
        let r = RayPrep::new(ray.origin, ray.direction, self.corners)?;
        let tree = self.tree();
        let ids = &self.ids;
        let mut ask = |slot: usize, h: LaneHit| accept(Hit { triangle: ids[slot], t: h.t, u: h.u, v: h.v });
        let found = self.with_stack(|stack| match self.kernel {
            Kernel::Portable => traverse::closest_filtered(Portable, tree, &self.flags, &r, t_max, stack, &mut ask),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2(k) => k.closest_filtered(tree, &self.flags, &r, t_max, stack, &mut ask),
        });
        self.hit_of(found)
    }

    /// [`Bvh::occluded`] with a say for flagged triangles: every hit with
    /// 0 < t < `t_max` on a flagged triangle is reported to `judge`, in no
    /// particular order and each triangle at most once (flagged triangles
    /// are never split), until it answers [`AnyHit::Block`] or an
    /// unflagged triangle is hit (both: occluded). Without flagged
    /// triangles this is [`Bvh::occluded`].
    pub fn occluded_filtered(&self, ray: &Ray, t_max: f32, judge: &mut impl FnMut(Hit) -> AnyHit) -> bool {
        if self.flags.is_empty() {
            return self.occluded(ray, t_max);
        }
        if self.nodes.is_empty() || t_max.is_nan() || t_max <= 0.0 {
            return false;
        }
        let Some(r) = RayPrep::new(ray.origin, ray.direction, self.corners) else {
            return false;
        };
        let tree = self.tree();
        let ids = &self.ids;
        let mut ask =
            |slot: usize, h: LaneHit| judge(Hit { triangle: ids[slot], t: h.t, u: h.u, v: h.v }) == AnyHit::Block;
        self.with_stack(|stack| match self.kernel {
            Kernel::Portable => traverse::occluded_filtered(Portable, tree, &self.flags, &r, t_max, stack, &mut ask),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2(k) => k.occluded_filtered(tree, &self.flags, &r, t_max, stack, &mut ask),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use obvhs::bvh2::node::Bvh2Node;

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
