//! A packet of up to `W` rays (8 or 16), prepared once: each ray's [`RayPrep`] terms
//! (exactly as a single query makes them) regrouped by axis with one lane
//! per ray (for the box and triangle tests of all rays at once), and per axis their smallest and largest values (for the
//! whole-packet interval test).
use glam::Vec3;

use crate::Ray;
use crate::watertight::{Lanes4, RayPrep};

/// Rays per packet with AVX2 (one 256-bit register of `f32`) and the
/// portable kernel.
pub(crate) const WIDTH: usize = 8;
/// Rays per packet with AVX-512 (one 512-bit register), and with AVX2 for
/// groups of 16 coherent rays (two registers).
pub(crate) const WIDE: usize = 16;

/// `W` floats, 64-byte aligned: one per ray of a packet.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Lanes<const W: usize>(pub [f32; W]);

/// Eight lanes (the AVX2 packet).
pub(crate) type Lanes8 = Lanes<WIDTH>;

impl<const W: usize> Default for Lanes<W> {
    fn default() -> Self {
        Lanes([0.0; W])
    }
}

/// The lane mask of the first `n` rays (bit r for ray r < n ≤ 32).
#[inline(always)]
pub(crate) fn first_lanes(n: usize) -> u32 {
    if n >= 32 { u32::MAX } else { (1u32 << n) - 1 }
}

/// Packet terms are only used where no box-test value can become NaN:
/// every per-ray term below this magnitude and every node's grid spacing
/// at most 2^60 keep `q·s` finite and `p·(1/d) + c` NaN-free (an infinite
/// `p·(1/d)` plus a finite `c` stays infinite), so the interval bounds
/// below hold (`Bvh::packets_ok` checks the spacing once per tree).
pub(crate) const TERM_LIMIT: f32 = (1u64 << 60) as f32;

/// A prepared packet of `W` lanes, one ray per lane (struct of arrays: no per-ray
/// struct is built unless a ray goes on alone, [`PacketPrep::ray`]);
/// lanes not in `valid` hold copies of a valid lane.
pub(crate) struct PacketPrep<const W: usize> {
    /// The rays' axis permutations (`RayPrep::k`) as lane masks: bit r of
    /// `kz[0]` where ray r's kz is 0, of `kz[1]` where it is 1 (else 2),
    /// of `flip` where its kx and ky are swapped ([`permutation`]).
    pub kz: [u32; 2],
    pub flip: u32,
    /// Lanes holding a ray that can hit something.
    pub valid: u32,
    /// Per world axis, one lane per ray: `RayPrep::inv`, `lo4`, `hi4`.
    pub inv: [Lanes<W>; 3],
    pub lo: [Lanes<W>; 3],
    pub hi: [Lanes<W>; 3],
    /// Per axis over the valid lanes: min and max of `inv`, min of `lo`,
    /// max of `hi`.
    pub inv_min: [f32; 4],
    pub inv_max: [f32; 4],
    pub lo_min: [f32; 4],
    pub hi_max: [f32; 4],
    /// The near and far plane indices, the same for every ray (the
    /// direction signs agree).
    pub near: [u8; 3],
    pub far: [u8; 3],
    /// For the triangle tests of all rays at once: per world axis the
    /// rays' origins, and their shear constants (`RayPrep::shear`), one
    /// lane per ray; `k` is the first valid ray's axis permutation and
    /// `shared_k` whether every ray has it (else the rays are tested one by
    /// one).
    pub org: [Lanes<W>; 3],
    pub shear: [Lanes<W>; 3],
    pub k: [u8; 3],
    pub shared_k: bool,
}

/// Why a group of rays is not traced as a packet.
pub(crate) enum NoPacket {
    /// No ray of the group can hit anything.
    Empty,
    /// The rays point into different octants or have huge terms: trace
    /// them one by one.
    Incoherent,
}

impl<const W: usize> PacketPrep<W> {
    /// A packet with no valid lane, to be filled by
    /// [`PacketKernel::fill`](super::PacketKernel::fill).
    pub fn blank() -> PacketPrep<W> {
        PacketPrep {
            kz: [0; 2],
            flip: 0,
            valid: 0,
            inv: [Lanes::default(); 3],
            lo: [Lanes::default(); 3],
            hi: [Lanes::default(); 3],
            inv_min: [0.0; 4],
            inv_max: [0.0; 4],
            lo_min: [0.0; 4],
            hi_max: [0.0; 4],
            near: [0, 2, 4],
            far: [1, 3, 5],
            org: [Lanes::default(); 3],
            shear: [Lanes::default(); 3],
            k: [0, 1, 2],
            shared_k: true,
        }
    }

    /// Ray `r`'s own [`RayPrep`], bit for bit the one its single query
    /// makes (for a ray that goes on alone).
    #[inline]
    pub fn ray(&self, r: usize) -> RayPrep {
        let lane = |l: &[Lanes<W>; 3]| Lanes4([l[0].0[r], l[1].0[r], l[2].0[r], 0.0]);
        let inv = [self.inv[0].0[r], self.inv[1].0[r], self.inv[2].0[r]];
        RayPrep {
            org: [self.org[0].0[r], self.org[1].0[r], self.org[2].0[r]],
            inv4: Lanes4([inv[0], inv[1], inv[2], 0.0]),
            lo4: lane(&self.lo),
            hi4: lane(&self.hi),
            k: permutation(self.kz[0] >> r & 1 != 0, self.kz[1] >> r & 1 != 0, self.flip >> r & 1 != 0),
            shear: [self.shear[0].0[r], self.shear[1].0[r], self.shear[2].0[r]],
            inv,
            near: self.near,
            far: self.far,
        }
    }

    /// Prepares `rays` (at most `W`); lanes past its end, and rays
    /// that can hit nothing (see [`RayPrep::new`]), are masked off.
    #[cfg(test)]
    pub fn new(rays: &[Ray], corners: (Vec3, Vec3)) -> Result<PacketPrep<W>, NoPacket> {
        let mut p = PacketPrep::blank();
        p.fill_portable(rays, corners)?;
        Ok(p)
    }

    /// The rays' axis permutations from their lane masks (see `kz`,
    /// `flip`), all `W` lanes set (lanes without a valid ray hold the first
    /// valid one's values, so the rays share a permutation where each mask
    /// is all or nothing).
    #[inline(always)]
    pub(crate) fn set_permutations(&mut self, kz0: u32, kz1: u32, flip: u32) {
        let uniform = |m: u32| m == 0 || m == first_lanes(W);
        (self.kz, self.flip) = ([kz0, kz1], flip);
        self.k = permutation(kz0 & 1 != 0, kz1 & 1 != 0, flip & 1 != 0);
        self.shared_k = uniform(kz0) && uniform(kz1) && uniform(flip);
    }

    /// The packet fill one ray at a time, through [`RayPrep::new`].
    pub fn fill_portable(&mut self, rays: &[Ray], corners: (Vec3, Vec3)) -> Result<(), NoPacket> {
        debug_assert!(rays.len() <= W);
        let preps: [Option<RayPrep>; W] =
            std::array::from_fn(|i| rays.get(i).and_then(|r| RayPrep::new(r.origin, r.direction, corners)));
        let Some(first) = preps.iter().flatten().next().copied() else {
            return Err(NoPacket::Empty);
        };
        let mut valid = 0u32;
        let p = self;
        p.inv_min = [f32::INFINITY; 4];
        p.inv_max = [f32::NEG_INFINITY; 4];
        p.lo_min = [f32::INFINITY; 4];
        p.hi_max = [f32::NEG_INFINITY; 4];
        p.near = first.near;
        p.far = first.far;
        p.k = first.k;
        p.shared_k = true;
        (p.kz, p.flip) = ([0; 2], 0);
        for (i, prep) in preps.iter().enumerate() {
            let mut r = &first;
            if let Some(own) = prep {
                if own.near != first.near {
                    return Err(NoPacket::Incoherent);
                }
                r = own;
                valid |= 1 << i;
            }
            let (kz0, kz1) = (r.k[2] == 0, r.k[2] == 1);
            let flip = r.k != permutation(kz0, kz1, false);
            p.kz[0] |= u32::from(kz0) << i;
            p.kz[1] |= u32::from(kz1) << i;
            p.flip |= u32::from(flip) << i;
            p.shared_k &= r.k == first.k;
            for a in 0..3 {
                p.org[a].0[i] = r.org[a];
                p.shear[a].0[i] = r.shear[a];
                let (inv, lo, hi) = (r.inv[a], r.lo4.0[a], r.hi4.0[a]);
                // `!(x < limit)` also refuses NaN.
                if !(inv.abs() < TERM_LIMIT && lo.abs() < TERM_LIMIT && hi.abs() < TERM_LIMIT) {
                    return Err(NoPacket::Incoherent);
                }
                p.inv[a].0[i] = inv;
                p.lo[a].0[i] = lo;
                p.hi[a].0[i] = hi;
                p.inv_min[a] = p.inv_min[a].min(inv);
                p.inv_max[a] = p.inv_max[a].max(inv);
                p.lo_min[a] = p.lo_min[a].min(lo);
                p.hi_max[a] = p.hi_max[a].max(hi);
            }
        }
        for v in [&mut p.inv_min, &mut p.inv_max, &mut p.lo_min, &mut p.hi_max] {
            v[3] = 0.0;
        }
        p.valid = valid;
        Ok(())
    }
}

/// The axis permutation `[kx, ky, kz]` of `RayPrep::new`: kz is 0 where
/// `kz0`, else 1 where `kz1`, else 2; then kx, ky follow kz cyclically,
/// swapped where `flip` (the direction's kz component is negative).
#[inline(always)]
pub(crate) fn permutation(kz0: bool, kz1: bool, flip: bool) -> [u8; 3] {
    let kz = if kz0 {
        0
    } else if kz1 {
        1
    } else {
        2
    };
    let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
    if flip { [ky, kx, kz] } else { [kx, ky, kz] }
}

/// The near and far plane indices of rays whose direction sign bits per
/// axis are `signs` (bit r for ray r), taken from ray `first`.
#[inline(always)]
pub(crate) fn planes_of(signs: [u32; 3], first: u32) -> ([u8; 3], [u8; 3]) {
    let mut near = [0u8; 3];
    let mut far = [0u8; 3];
    for a in 0..3 {
        let negative = ((signs[a] >> first) & 1) as u8;
        near[a] = 2 * a as u8 + negative;
        far[a] = 2 * a as u8 + 1 - negative;
    }
    (near, far)
}

/// Whether the tree's grid spacings allow packets (see [`TERM_LIMIT`]).
pub(crate) fn spacing_allows_packets(max_exponent: u8) -> bool {
    (max_exponent as u32) <= 127 + 60
}
