//! Walking the top-level tree: nearest first for closest hits (children in
//! order of entry distance, a popped child beyond the closest hit so far
//! dropped unloaded), any order for occlusion. Each instance leaf calls
//! back the caller, which traces the instance's bottom-level BVH.
use std::cell::RefCell;

use glam::Vec3;

use super::build::{Tlas, TlasNode};

/// Stack entries kept on the call stack; deeper trees use a per-thread
/// buffer (grown once, not per ray).
const INLINE_STACK: usize = 64;

thread_local! {
    static DEEP_STACK: RefCell<Vec<u64>> = const { RefCell::new(Vec::new()) };
}

/// A world-space ray prepared for box tests.
pub(crate) struct BoxRay {
    origin: Vec3,
    /// 1/direction per axis (infinite for a zero component: the slab test
    /// below then ignores that axis where the product is NaN, which can
    /// only make it accept more).
    inv: Vec3,
}

/// Slab distances are computed in `f32`; enlarging the far one by this
/// factor (pbrt's 1 + 2γ₃) makes the test conservative: a box the exact
/// ray meets is never rejected through rounding.
const FAR_GROW: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

impl BoxRay {
    pub fn new(origin: Vec3, direction: Vec3) -> BoxRay {
        BoxRay { origin, inv: direction.recip() }
    }

    /// Entry distance of the ray into `n`'s box within [0, t_max], or
    /// `None` when it misses.
    #[inline(always)]
    fn enter(&self, n: &TlasNode, t_max: f32) -> Option<f32> {
        let t0 = (Vec3::from(n.min) - self.origin) * self.inv;
        let t1 = (Vec3::from(n.max) - self.origin) * self.inv;
        // `f32::min`/`max` return the non-NaN operand: a NaN slab (origin
        // on a plane of a zero direction component) does not cut.
        let near = t0.min(t1);
        let far = t0.max(t1);
        let near = near.x.max(near.y).max(near.z).max(0.0);
        let far = far.x.min(far.y).min(far.z).min(t_max) * FAR_GROW;
        (near <= far).then_some(near)
    }
}

impl Tlas {
    /// Runs `f` with a stack deep enough for this tree.
    #[inline(always)]
    fn with_stack<R>(&self, f: impl FnOnce(&mut [u64]) -> R) -> R {
        if self.depth <= INLINE_STACK {
            let mut buf = [0u64; INLINE_STACK];
            f(&mut buf)
        } else {
            DEEP_STACK.with_borrow_mut(|buf| {
                if buf.len() < self.depth {
                    buf.resize(self.depth, 0);
                }
                f(&mut buf[..])
            })
        }
    }

    /// Nearest first over the instance leaves the ray meets before
    /// `t_max`: `leaf(item, t_max)` returns the new closest distance (or
    /// the one it got when it found nothing nearer).
    #[inline]
    pub fn closest(&self, ray: &BoxRay, mut t_max: f32, mut leaf: impl FnMut(u32, f32) -> f32) {
        if self.nodes.is_empty() {
            return;
        }
        self.with_stack(|stack| {
            let mut len = 0usize;
            let mut index = 0usize;
            if ray.enter(&self.nodes[0], t_max).is_none() {
                return;
            }
            loop {
                let n = &self.nodes[index];
                let next = if n.count > 0 {
                    for &item in &self.items[n.first as usize..(n.first + n.count) as usize] {
                        t_max = leaf(item, t_max);
                    }
                    None
                } else {
                    let (a, b) = (n.first as usize, n.first as usize + 1);
                    match (ray.enter(&self.nodes[a], t_max), ray.enter(&self.nodes[b], t_max)) {
                        (Some(ta), Some(tb)) => {
                            let (near, far, t_far) = if tb < ta { (b, a, ta) } else { (a, b, tb) };
                            stack[len] = ((t_far.to_bits() as u64) << 32) | far as u64;
                            len += 1;
                            Some(near)
                        }
                        (Some(_), None) => Some(a),
                        (None, Some(_)) => Some(b),
                        (None, None) => None,
                    }
                };
                match next {
                    Some(i) => index = i,
                    None => loop {
                        if len == 0 {
                            return;
                        }
                        len -= 1;
                        let e = stack[len];
                        // Entry distances are ≥ 0: their bits order like the floats.
                        if f32::from_bits((e >> 32) as u32) <= t_max * FAR_GROW {
                            index = e as u32 as usize;
                            break;
                        }
                    },
                }
            }
        })
    }

    /// Whether `leaf(item)` is true for any instance leaf the ray meets
    /// before `t_max`; stops at the first.
    #[inline]
    pub fn any(&self, ray: &BoxRay, t_max: f32, mut leaf: impl FnMut(u32) -> bool) -> bool {
        if self.nodes.is_empty() || ray.enter(&self.nodes[0], t_max).is_none() {
            return false;
        }
        self.with_stack(|stack| {
            let mut len = 0usize;
            let mut index = 0usize;
            loop {
                let n = &self.nodes[index];
                let mut next = None;
                if n.count > 0 {
                    for &item in &self.items[n.first as usize..(n.first + n.count) as usize] {
                        if leaf(item) {
                            return true;
                        }
                    }
                } else {
                    let (a, b) = (n.first as usize, n.first as usize + 1);
                    let hit_a = ray.enter(&self.nodes[a], t_max).is_some();
                    let hit_b = ray.enter(&self.nodes[b], t_max).is_some();
                    match (hit_a, hit_b) {
                        (true, true) => {
                            stack[len] = b as u64;
                            len += 1;
                            next = Some(a);
                        }
                        (true, false) => next = Some(a),
                        (false, true) => next = Some(b),
                        (false, false) => {}
                    }
                }
                match next {
                    Some(i) => index = i,
                    None if len == 0 => return false,
                    None => {
                        len -= 1;
                        index = stack[len] as usize;
                    }
                }
            }
        })
    }
}
