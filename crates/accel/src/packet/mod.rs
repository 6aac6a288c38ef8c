//! Packet traversal: up to `W` coherent rays (a pixel's samples,
//! neighbouring pixels, shadow rays toward one light) walk the 8-wide tree
//! together. `W` is 16 or 8: 16 where the CPU has AVX-512F (one ray per
//! lane of a 512-bit register), or AVX2 and the query says its rays come
//! in coherent groups of 16 or more (a pixel's samples; two 8-lane AVX2
//! halves); else 8 (AVX2, or the portable kernel). See
//! [`Bvh::packet_width`].
//!
//! - `prep.rs`: the packet's rays prepared once, struct of arrays (one
//!   lane per ray; no per-ray struct unless a ray goes on alone), with
//!   the per-axis bounds of the interval test; `prep_x86.rs` computes 8
//!   lanes at a time with AVX2, `simd_avx512.rs` all 16 with AVX-512.
//! - `closest.rs`, `occluded.rs`: the two walks, generic over the kernel
//!   and the width ([`PacketKernel`]).
//! - `portable.rs`, `simd_x86.rs`, `simd_avx512.rs`: the packet box tests
//!   — a whole-packet interval test of the 8 children, then each
//!   surviving child against the rays in the lanes — and the leaf test:
//!   one triangle against all the rays that reached it, the rays in the
//!   lanes (when they share their axis permutation; else ray by ray).
//!
//! On the bench scene's 16-spp camera and shadow rays, 16-ray AVX-512
//! packets walk about a third faster than 8-ray AVX2 packets on the same
//! CPU, and 16-ray packets in two AVX2 halves 15–20 % faster on an AVX2
//! CPU (`cargo bench --bench bundles` times both widths); see
//! `bench/README.md`.
//!
//! ## Same answers as single rays
//! Each ray's answer (closest hit `t`, triangle and barycentrics; shadow
//! decision) is bit for bit the one [`Bvh::closest_hit`] / [`Bvh::occluded`]
//! give, for every kernel and width:
//! - a ray's triangle test repeats the steps of its single-ray test
//!   (`watertight::intersect_lane`) in its lane, with the same terms of
//!   its [`RayPrep`](crate::watertight::RayPrep) and the same limits;
//! - a ray's lane box test repeats its single-ray test's operations in the
//!   same order, so it accepts exactly the same children;
//! - the interval test only skips children that no ray's lane test would
//!   accept: it computes a lower bound of every ray's near distance
//!   `q·s + (p·(1/d) + lo)` from the smallest `1/d` (or, for `p < 0`, the
//!   largest) and the smallest `lo`, and an upper bound of every far
//!   distance likewise, with the same operations. Each operation rounds
//!   monotonically (`q ≥ 0`), so the bounds hold after rounding; packets
//!   whose terms could produce NaN are not formed (`prep.rs`);
//! - the closest hit is the smallest `t`, then the lowest triangle slot
//!   (`traverse::nearer`), which does not depend on the visiting order.
//!
//! Groups of rays that are not coherent (direction signs differ) are
//! traced one by one (the interleaved pairs of [`Bvh::closest_hits`]).
use std::cell::RefCell;
use std::mem::MaybeUninit;

use glam::Vec3;

use crate::layout::TriBlock;
use crate::node::Node;
use crate::traverse::{self, Kernel, Portable, Stack, Tree};
use crate::tree::Kernel as Choice;
use crate::watertight::{LaneHit, RayPrep};
use crate::{Bvh, Hit, Ray};

mod closest;
mod occluded;
mod portable;
mod prep;
#[cfg(target_arch = "x86_64")]
mod prep_x86;
#[cfg(target_arch = "x86_64")]
mod simd_avx512;
#[cfg(target_arch = "x86_64")]
mod simd_x86;
#[cfg(test)]
mod tests;

pub(crate) use prep::{Lanes, NoPacket, PacketPrep, WIDE, WIDTH, spacing_allows_packets};
#[cfg(target_arch = "x86_64")]
pub(crate) use simd_avx512::Avx512;

/// A packet stack entry: a node, the rays (bit r) that entered it, and
/// the smallest of their entry distances.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    pub node: u32,
    pub rays: u32,
    pub dist: f32,
}

/// One triangle's hits among a packet's rays: bit r of `mask` where ray r
/// meets it with 0 < t < its limit, and per ray `t` and the barycentrics
/// of v1 (`u`) and v2 (`v`), as `watertight::intersect_lane` gives them.
pub(crate) struct RayHits<const W: usize> {
    pub mask: u32,
    pub t: Lanes<W>,
    pub u: Lanes<W>,
    pub v: Lanes<W>,
}

impl<const W: usize> RayHits<W> {
    pub(crate) fn none() -> Self {
        RayHits { mask: 0, t: Lanes::default(), u: Lanes::default(), v: Lanes::default() }
    }
}

/// The packet fill, box and triangle tests for packets of `W` rays (see
/// the module doc).
pub(crate) trait PacketKernel<const W: usize>: Kernel {
    /// Prepares `rays` (at most `W`) into `p`, bit for bit as
    /// [`PacketPrep::fill_portable`]. On `Err`, `p` holds no packet to
    /// trace.
    fn fill(self, p: &mut PacketPrep<W>, rays: &[Ray], corners: (Vec3, Vec3)) -> Result<(), NoPacket>;
    /// Children (bit c) that some ray may meet within `t_max_ub`.
    fn cull(self, node: &Node, p: &PacketPrep<W>, t_max_ub: f32) -> u8;
    /// The rays of `rays` whose enlarged limit (`grown`) reaches an entry
    /// at distance `dist`, and the largest of their limits (0 when none):
    /// exactly [`closest::reaching`]'s answer. (It runs at every stack pop,
    /// so the kernels do it in lanes.)
    fn reaching(self, rays: u32, dist: f32, grown: &Lanes<W>) -> (u32, f32);
    /// Per child in `children`: the rays of `rays` that meet it within
    /// their own `t_max`, and the smallest entry distance among those.
    fn lanes(self, node: &Node, p: &PacketPrep<W>, children: u8, rays: u32, t_max: &Lanes<W>) -> ([u32; 8], [f32; 8]);
    /// Triangle `lane` of `block` against the rays of `rays`, ray r with
    /// the limit `t_max[r]`: each ray's answer bit for bit its own
    /// triangle test's.
    fn triangle(self, block: &TriBlock, lane: usize, p: &PacketPrep<W>, rays: u32, t_max: &Lanes<W>) -> RayHits<W>;
    /// [`closest::closest_packet`] compiled for this kernel's instructions.
    fn closest_walk(
        self,
        tree: Tree,
        p: &PacketPrep<W>,
        t_max: f32,
        stack: &mut Stack<Entry>,
        single: &mut Stack,
    ) -> [Option<(usize, LaneHit)>; W];
    /// [`occluded::occluded_packet`] compiled for this kernel's
    /// instructions.
    fn occluded_walk(
        self,
        tree: Tree,
        p: &PacketPrep<W>,
        t_max: &[f32; W],
        stack: &mut Stack<Entry>,
        single: &mut Stack,
    ) -> u32;
}

impl<const W: usize> PacketKernel<W> for Portable {
    #[inline(always)]
    fn fill(self, p: &mut PacketPrep<W>, rays: &[Ray], corners: (Vec3, Vec3)) -> Result<(), NoPacket> {
        p.fill_portable(rays, corners)
    }
    #[inline(always)]
    fn cull(self, node: &Node, p: &PacketPrep<W>, t_max_ub: f32) -> u8 {
        portable::cull(node, p, t_max_ub)
    }
    #[inline(always)]
    fn reaching(self, rays: u32, dist: f32, grown: &Lanes<W>) -> (u32, f32) {
        closest::reaching(rays, dist, grown)
    }
    #[inline(always)]
    fn lanes(self, node: &Node, p: &PacketPrep<W>, children: u8, rays: u32, t_max: &Lanes<W>) -> ([u32; 8], [f32; 8]) {
        portable::lanes(node, p, children, rays, t_max)
    }
    #[inline(always)]
    fn triangle(self, block: &TriBlock, lane: usize, p: &PacketPrep<W>, rays: u32, t_max: &Lanes<W>) -> RayHits<W> {
        portable::triangle(block, lane, p, rays, t_max)
    }
    fn closest_walk(
        self,
        tree: Tree,
        p: &PacketPrep<W>,
        t_max: f32,
        stack: &mut Stack<Entry>,
        single: &mut Stack,
    ) -> [Option<(usize, LaneHit)>; W] {
        closest::closest_packet(self, tree, p, t_max, stack, single)
    }
    fn occluded_walk(
        self,
        tree: Tree,
        p: &PacketPrep<W>,
        t_max: &[f32; W],
        stack: &mut Stack<Entry>,
        single: &mut Stack,
    ) -> u32 {
        occluded::occluded_packet(self, tree, p, t_max, stack, single)
    }
}

/// Packet stack entries kept on the call stack; deeper trees use a
/// per-thread buffer.
const INLINE_ENTRIES: usize = 136;

thread_local! {
    static DEEP_ENTRIES: RefCell<Vec<MaybeUninit<Entry>>> = const { RefCell::new(Vec::new()) };
}

/// Packet stack entries a walk may need: at most 7 waiting siblings per
/// level above, and all 8 children of the node just visited.
fn entries_need(stack_need: usize) -> usize {
    stack_need + 8
}

impl Bvh {
    /// [`Bvh::closest_hit`] of every ray in `rays` into `out` (same
    /// length): the same answers, bit for bit, faster when neighbouring
    /// rays in the slice are coherent. Groups of
    /// [`Bvh::packet_width`]`(group)` consecutive rays are traced as one
    /// packet; a group whose directions point into different octants is
    /// traced ray by ray. `group` says how many consecutive rays belong
    /// together (a pixel's samples: its sample count; 1 for neighbouring
    /// pixels): it only picks the packet width.
    ///
    /// # Panics
    ///
    /// Where `rays` and `out` differ in length.
    pub fn closest_hits_coherent(&self, rays: &[Ray], group: usize, t_max: f32, out: &mut [Option<Hit>]) {
        assert_eq!(rays.len(), out.len(), "one answer per ray");
        if self.nodes.is_empty() || t_max.is_nan() || t_max <= 0.0 || !self.packets_ok {
            return self.closest_hits(rays, t_max, out);
        }
        let wide = self.packet_width(group) == WIDE;
        match self.kernel {
            Choice::Portable => self.closest_packets::<WIDTH, _>(Portable, rays, t_max, out),
            #[cfg(target_arch = "x86_64")]
            Choice::Avx2(k) => match self.wide {
                Some(k) if wide => self.closest_packets::<WIDE, _>(k, rays, t_max, out),
                None if wide => self.closest_packets::<WIDE, _>(k, rays, t_max, out),
                _ => self.closest_packets::<WIDTH, _>(k, rays, t_max, out),
            },
        }
    }

    /// [`Bvh::occluded`] of every ray in `rays` with its own limit
    /// `t_max[i]` into `out` (all three the same length): the same
    /// answers, faster for coherent neighbours (shadow rays toward one
    /// light), as [`Bvh::closest_hits_coherent`] (`group` likewise).
    ///
    /// # Panics
    ///
    /// Where `rays`, `t_max` and `out` differ in length.
    pub fn occluded_coherent(&self, rays: &[Ray], group: usize, t_max: &[f32], out: &mut [bool]) {
        assert!(rays.len() == out.len() && rays.len() == t_max.len(), "one limit and one answer per ray");
        if self.nodes.is_empty() || !self.packets_ok {
            for ((r, &t), o) in rays.iter().zip(t_max).zip(out.iter_mut()) {
                *o = self.occluded(r, t);
            }
            return;
        }
        let wide = self.packet_width(group) == WIDE;
        match self.kernel {
            Choice::Portable => self.occluded_packets::<WIDTH, _>(Portable, rays, t_max, out),
            #[cfg(target_arch = "x86_64")]
            Choice::Avx2(k) => match self.wide {
                Some(k) if wide => self.occluded_packets::<WIDE, _>(k, rays, t_max, out),
                None if wide => self.occluded_packets::<WIDE, _>(k, rays, t_max, out),
                _ => self.occluded_packets::<WIDTH, _>(k, rays, t_max, out),
            },
        }
    }

    /// Rays per packet of [`Bvh::closest_hits_coherent`] and
    /// [`Bvh::occluded_coherent`] for groups of `group` rays that belong
    /// together: 16 where the CPU has AVX-512 (one register); 16 through
    /// two AVX2 halves where it has AVX2 and the groups hold at least 16
    /// rays (a half costs as much as a whole 8-ray packet, so 16 rays pay
    /// only where they stay coherent: on the bench scene, 16-ray AVX2
    /// packets of one pixel's 16 samples walk 10–20 % faster than 8-ray
    /// ones, 16-pixel strips at 1 spp up to 12 % slower); else 8.
    #[must_use]
    pub fn packet_width(&self, group: usize) -> usize {
        match self.kernel {
            #[cfg(target_arch = "x86_64")]
            Choice::Avx2(_) if !self.narrow && (self.wide.is_some() || group >= WIDE) => WIDE,
            _ => WIDTH,
        }
    }

    /// [`Bvh::closest_hits_coherent`] in packets of `W` through `k`.
    fn closest_packets<const W: usize, K: PacketKernel<W>>(
        &self,
        k: K,
        rays: &[Ray],
        t_max: f32,
        out: &mut [Option<Hit>],
    ) {
        self.with_packet_stacks(|stack, single| {
            let mut p = PacketPrep::<W>::blank();
            for (group, found) in rays.chunks(W).zip(out.chunks_mut(W)) {
                match k.fill(&mut p, group, self.corners) {
                    Ok(()) => {}
                    Err(NoPacket::Empty) => {
                        found.fill(None);
                        continue;
                    }
                    Err(NoPacket::Incoherent) => {
                        for (ray, f) in group.iter().zip(found.iter_mut()) {
                            *f = self.single_closest(ray, t_max, single);
                        }
                        continue;
                    }
                };
                let mut s = Stack::new(&mut *stack);
                let mut single = Stack::new(&mut *single);
                let all = k.closest_walk(self.tree(), &p, t_max, &mut s, &mut single);
                for (slot, hit) in found.iter_mut().zip(all) {
                    *slot = self.hit_of(hit);
                }
            }
        });
    }

    /// [`Bvh::occluded_coherent`] in packets of `W` through `k`.
    fn occluded_packets<const W: usize, K: PacketKernel<W>>(
        &self,
        k: K,
        rays: &[Ray],
        t_max: &[f32],
        out: &mut [bool],
    ) {
        self.with_packet_stacks(|stack, single| {
            let mut p = PacketPrep::<W>::blank();
            for ((group, limits), found) in rays.chunks(W).zip(t_max.chunks(W)).zip(out.chunks_mut(W)) {
                match k.fill(&mut p, group, self.corners) {
                    Ok(()) => {}
                    Err(NoPacket::Empty) => {
                        found.fill(false);
                        continue;
                    }
                    Err(NoPacket::Incoherent) => {
                        for ((r, &t), o) in group.iter().zip(limits).zip(found.iter_mut()) {
                            *o = self.single_occluded(r, t, single);
                        }
                        continue;
                    }
                };
                // Missing lanes get a limit that blocks nothing.
                let lim: [f32; W] = std::array::from_fn(|i| limits.get(i).copied().unwrap_or(0.0));
                let mut s = Stack::new(&mut *stack);
                let mut single = Stack::new(&mut *single);
                let blocked = k.occluded_walk(self.tree(), &p, &lim, &mut s, &mut single);
                for (i, o) in found.iter_mut().enumerate() {
                    *o = blocked & (1 << i) != 0;
                }
            }
        });
    }

    /// [`Bvh::closest_hit`] on the given stack storage.
    fn single_closest(&self, ray: &Ray, t_max: f32, buf: &mut [MaybeUninit<u64>]) -> Option<Hit> {
        let r = RayPrep::new(ray.origin, ray.direction, self.corners)?;
        let (tree, mut stack) = (self.tree(), Stack::new(buf));
        self.hit_of(match self.kernel {
            Choice::Portable => traverse::closest_near_first(Portable, tree, &r, t_max, &mut stack),
            #[cfg(target_arch = "x86_64")]
            Choice::Avx2(k) => k.closest(tree, &r, t_max, &mut stack),
        })
    }

    /// [`Bvh::occluded`] on the given stack storage.
    fn single_occluded(&self, ray: &Ray, t_max: f32, buf: &mut [MaybeUninit<u64>]) -> bool {
        if t_max.is_nan() || t_max <= 0.0 {
            return false;
        }
        let Some(r) = RayPrep::new(ray.origin, ray.direction, self.corners) else {
            return false;
        };
        let (tree, mut stack) = (self.tree(), Stack::new(buf));
        match self.kernel {
            Choice::Portable => traverse::occluded(Portable, tree, &r, t_max, &mut stack),
            #[cfg(target_arch = "x86_64")]
            Choice::Avx2(k) => k.occluded(tree, &r, t_max, &mut stack),
        }
    }

    /// Runs `f` with a packet stack and a single-ray stack deep enough for
    /// this tree (on the call stack, or per-thread buffers for deep trees).
    fn with_packet_stacks<R>(&self, f: impl FnOnce(&mut [MaybeUninit<Entry>], &mut [MaybeUninit<u64>]) -> R) -> R {
        let need = entries_need(self.stack_need);
        if need <= INLINE_ENTRIES && self.inline_stack_suffices() {
            let mut a = [const { MaybeUninit::uninit() }; INLINE_ENTRIES];
            self.with_stack_buf(|b| f(&mut a, b))
        } else {
            DEEP_ENTRIES.with_borrow_mut(|a| {
                if a.len() < need {
                    a.resize(need, MaybeUninit::uninit());
                }
                self.with_stack_buf(|b| f(&mut a[..need], b))
            })
        }
    }
}
