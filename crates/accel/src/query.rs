//! Closest-hit and occlusion queries on a built [`Bvh`], single rays: one
//! kernel dispatch each, on a traversal stack from the call stack (or a
//! per-thread buffer for deep trees).
use std::cell::RefCell;
use std::mem::MaybeUninit;

use crate::traverse::{self, Portable, Stack};
use crate::tree::{Bvh, Kernel};
use crate::watertight::{LaneHit, RayPrep};
use crate::{Hit, Ray};

/// Stack entries kept on the call stack; deeper trees use a per-thread
/// buffer (allocated once per thread, not per ray).
const INLINE_STACK: usize = 128;

thread_local! {
    static DEEP_STACK: RefCell<Vec<MaybeUninit<u64>>> = const { RefCell::new(Vec::new()) };
}

/// What a filtered occlusion query's judge says about one hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnyHit {
    /// The hit blocks the ray: the query answers occluded at once.
    Block,
    /// The ray goes on past it.
    Pass,
}
impl Bvh {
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
