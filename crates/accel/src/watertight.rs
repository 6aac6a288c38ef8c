//! The watertight ray–triangle test of Woop, Benthin and Wald,
//! "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013.
//!
//! The ray is made the +z axis of a sheared frame: the vertices are moved
//! to the ray origin, the axes permuted so the ray's largest direction
//! component is z, and x and y sheared so the ray becomes (0, 0, 1). The
//! 2D edge functions U, V, W of the triangle at the origin then decide the
//! hit. Each edge function depends only on the edge's two sheared vertices
//! and flips sign exactly with the edge's orientation, so two triangles
//! sharing an edge see it identically: a ray can never pass between them.
//! When an edge function rounds to exactly zero it is redone in `f64`,
//! where the products of two `f32` are exact, to get its true sign.
//!
//! The test is two-sided. Every step here is a plain `f32` add, multiply
//! or divide in a fixed order (no fused multiply-add), so the SIMD path in
//! `simd_x86.rs`, which does the same steps lane by lane, gives bit-equal
//! results.
use glam::{Vec3, Vec3A, Vec4};

use crate::layout::TriBlock;

/// Four floats, 16-byte aligned.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct Lanes4(pub [f32; 4]);

/// Everything about a ray that its box and triangle tests reuse, computed
/// once per query.
#[derive(Clone, Copy)]
pub(crate) struct RayPrep {
    /// World-space origin; `inv4` repeats `inv` padded to four lanes for
    /// SIMD loads.
    pub org: [f32; 3],
    pub inv4: Lanes4,
    /// Per world axis, `−o·(1/d) ∓ slack`: the box test's near and far
    /// offsets, so that `p·(1/d) + lo4` bounds `(p − o)/d` from below and
    /// `p·(1/d) + hi4` from above for every node corner `p` (see
    /// `node.rs`).
    pub lo4: Lanes4,
    pub hi4: Lanes4,
    /// The permuted axes (kx, ky, kz); kz is where |direction| is largest.
    /// (Small integer types keep the whole struct compact: it is built for
    /// every ray.)
    pub k: [u8; 3],
    /// Shear constants Sx = dx/dz, Sy = dy/dz, Sz = 1/dz (permuted axes).
    pub shear: [f32; 3],
    /// Per world axis, 1/direction, with zero or tiny components replaced
    /// by a tiny value of the same sign so no infinity enters the box test.
    pub inv: [f32; 3],
    /// Per world axis, index into `Node::q` of the box plane the ray meets
    /// first (near) and last (far).
    pub near: [u8; 3],
    pub far: [u8; 3],
}

impl RayPrep {
    /// `None` for rays that can hit nothing: zero or non-finite direction,
    /// non-finite origin. `corners` is a box (min, max) that holds the
    /// corner `p` of every node the ray will be tested against.
    #[inline(always)]
    pub fn new(origin: Vec3, dir: Vec3, corners: (Vec3, Vec3)) -> Option<RayPrep> {
        if !origin.is_finite() || !dir.is_finite() || dir == Vec3::ZERO {
            return None;
        }
        let d = dir.to_array();
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the sheared frame right-handed so U, V, W keep their meaning.
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let shear = [d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]];

        // Whole vectors from here on: one divide for the three axes, and
        // fields written as they are read (16-byte lanes).
        // A component below 2^-40 of the largest one only matters past
        // t ≈ 2^40 · (box distance); clamping it keeps 1/d finite.
        let dv = Vec3A::from(dir);
        let tiny = Vec3A::splat(a.max_element() * f32::from_bits((127 - 40) << 23));
        let clamped = Vec3A::select(dv.abs().cmplt(tiny), tiny.copysign(dv), dv);
        let inv_v = Vec3A::ONE / clamped;
        let o = Vec3A::from(origin);
        let m = o * inv_v;
        let reach = (Vec3A::from(corners.0) - o).abs().max((Vec3A::from(corners.1) - o).abs()) * inv_v.abs();
        let slack = (m.abs() + reach) * crate::node::B_SLACK;
        let lanes = |v: Vec3A| Lanes4(Vec4::from((v, 0.0)).to_array());
        let inv = inv_v.to_array();
        let mut near = [0; 3];
        let mut far = [0; 3];
        for i in 0..3 {
            let negative = d[i].is_sign_negative() as u8;
            near[i] = 2 * i as u8 + negative;
            far[i] = 2 * i as u8 + 1 - negative;
        }
        let (lo4, hi4) = (lanes(-m - slack), lanes(-m + slack));
        Some(RayPrep {
            org: origin.to_array(),
            inv4: lanes(inv_v),
            lo4,
            hi4,
            k: [kx as u8, ky as u8, kz as u8],
            shear,
            inv,
            near,
            far,
        })
    }
}

/// A triangle hit before its `t` is compared with anything: `t` and the
/// barycentrics of v1 (`u`) and v2 (`v`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LaneHit {
    pub t: f32,
    pub u: f32,
    pub v: f32,
}

/// Edge functions of one triangle in the sheared frame, with the `f64`
/// redo when one is exactly zero. Shared by the scalar and SIMD paths.
#[inline]
pub(crate) fn edge_functions_f64(ax: f32, ay: f32, bx: f32, by: f32, cx: f32, cy: f32) -> [f32; 3] {
    let (ax, ay, bx, by, cx, cy) = (ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64);
    [(cx * by - cy * bx) as f32, (ax * cy - ay * cx) as f32, (bx * ay - by * ax) as f32]
}

/// Tests lane `lane` of `block` against the ray; `Some` for a hit with
/// 0 < t < `t_max`. Degenerate (padding) lanes never hit.
#[inline]
pub(crate) fn intersect_lane(block: &TriBlock, lane: usize, r: &RayPrep, t_max: f32) -> Option<LaneHit> {
    let [kx, ky, kz] = r.k.map(usize::from);
    let [sx, sy, sz] = r.shear;
    let vtx = |v: usize| {
        let az = block.v[v][kz][lane] - r.org[kz];
        let ax = (block.v[v][kx][lane] - r.org[kx]) - sx * az;
        let ay = (block.v[v][ky][lane] - r.org[ky]) - sy * az;
        (ax, ay, az)
    };
    let (ax, ay, az) = vtx(0);
    let (bx, by, bz) = vtx(1);
    let (cx, cy, cz) = vtx(2);

    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v == 0.0 || w == 0.0 {
        [u, v, w] = edge_functions_f64(ax, ay, bx, by, cx, cy);
    }
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 || det.is_nan() {
        return None;
    }
    let t_scaled = u * (sz * az) + v * (sz * bz) + w * (sz * cz);
    let t = t_scaled / det;
    if !(t > 0.0 && t < t_max) {
        return None;
    }
    Some(LaneHit { t, u: v / det, v: w / det })
}

/// The closest hit among the lanes set in `lanes` (bit i = lane i), with
/// 0 < t < `t_max`; ties go to the lowest lane.
#[inline]
pub(crate) fn closest_in_block(block: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> Option<(usize, LaneHit)> {
    let mut best: Option<(usize, LaneHit)> = None;
    let mut t_best = t_max;
    for lane in 0..4 {
        if lanes & (1 << lane) != 0
            && let Some(h) = intersect_lane(block, lane, r, t_best)
        {
            t_best = h.t;
            best = Some((lane, h));
        }
    }
    best
}

/// Whether any lane set in `lanes` is hit with 0 < t < `t_max`.
#[inline]
pub(crate) fn any_in_block(block: &TriBlock, lanes: u32, r: &RayPrep, t_max: f32) -> bool {
    (0..4).any(|lane| lanes & (1 << lane) != 0 && intersect_lane(block, lane, r, t_max).is_some())
}
