//! A packet of up to 8 rays, prepared once: each ray's own [`RayPrep`]
//! (for the triangle tests, exactly as a single query makes it), the same
//! terms regrouped by axis with one lane per ray (for the box tests of all
//! rays at once), and per axis their smallest and largest values (for the
//! whole-packet interval test).
use glam::Vec3;

use crate::Ray;
use crate::watertight::RayPrep;

/// Rays per packet (one AVX2 register of `f32`).
pub(crate) const WIDTH: usize = 8;

/// Eight floats, 32-byte aligned: one per ray of a packet.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
pub(crate) struct Lanes8(pub [f32; WIDTH]);

/// Packet terms are only used where no box-test value can become NaN:
/// every per-ray term below this magnitude and every node's grid spacing
/// at most 2^60 keep `q·s` finite and `p·(1/d) + c` NaN-free (an infinite
/// `p·(1/d)` plus a finite `c` stays infinite), so the interval bounds
/// below hold (`Bvh::packets_ok` checks the spacing once per tree).
const TERM_LIMIT: f32 = (1u64 << 60) as f32;

/// A prepared packet; lanes not in `valid` hold copies of a valid lane.
pub(crate) struct PacketPrep {
    pub rays: [RayPrep; WIDTH],
    /// Lanes holding a ray that can hit something.
    pub valid: u8,
    /// Per world axis, one lane per ray: `RayPrep::inv`, `lo4`, `hi4`.
    pub inv: [Lanes8; 3],
    pub lo: [Lanes8; 3],
    pub hi: [Lanes8; 3],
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
}

/// Why a group of rays is not traced as a packet.
pub(crate) enum NoPacket {
    /// No ray of the group can hit anything.
    Empty,
    /// The rays point into different octants or have huge terms: trace
    /// them one by one.
    Incoherent,
}

impl PacketPrep {
    /// Prepares `rays` (at most [`WIDTH`]); lanes past its end, and rays
    /// that can hit nothing (see [`RayPrep::new`]), are masked off.
    pub fn new(rays: &[Ray], corners: (Vec3, Vec3)) -> Result<PacketPrep, NoPacket> {
        debug_assert!(rays.len() <= WIDTH);
        let preps: [Option<RayPrep>; WIDTH] =
            std::array::from_fn(|i| rays.get(i).and_then(|r| RayPrep::new(r.origin, r.direction, corners)));
        let Some(first) = preps.iter().flatten().next().copied() else {
            return Err(NoPacket::Empty);
        };
        let mut valid = 0u8;
        let mut p = PacketPrep {
            rays: [first; WIDTH],
            valid: 0,
            inv: [Lanes8::default(); 3],
            lo: [Lanes8::default(); 3],
            hi: [Lanes8::default(); 3],
            inv_min: [f32::INFINITY; 4],
            inv_max: [f32::NEG_INFINITY; 4],
            lo_min: [f32::INFINITY; 4],
            hi_max: [f32::NEG_INFINITY; 4],
            near: first.near,
            far: first.far,
        };
        for (i, prep) in preps.iter().enumerate() {
            if let Some(r) = prep {
                if r.near != first.near {
                    return Err(NoPacket::Incoherent);
                }
                p.rays[i] = *r;
                valid |= 1 << i;
            }
            let r = &p.rays[i];
            for a in 0..3 {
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
        Ok(p)
    }
}

/// Whether the tree's grid spacings allow packets (see [`TERM_LIMIT`]).
pub(crate) fn spacing_allows_packets(max_exponent: u8) -> bool {
    (max_exponent as u32) <= 127 + 60
}
