//! # strahl-accel
//!
//! A BVH over world-space triangles answering the two queries a ray tracer
//! asks: the closest hit along a ray ([`Bvh::closest_hit`]), and whether a
//! shadow segment is blocked ([`Bvh::occluded`]).
//!
//! How it works, one file per job:
//! - [`Bvh::build`] (`build.rs`): drops degenerate and non-finite
//!   triangles (keeping the input numbering), builds a binary BVH with
//!   obvhs' parallel PLOC builder (plus its reinsertion optimizer and,
//!   for [`BuildQuality::High`], its triangle pre-splits).
//! - `collapse.rs` turns it, in parallel, into an 8-wide compressed BVH
//!   (CWBVH, Ylitie et al. 2017: 80-byte nodes, 8-bit child boxes) with
//!   the paper's SAH dynamic programme, and every
//!   child box quantized so that it provably contains its content
//!   (`quantize.rs`, checked in `f64`).
//! - The triangles are copied in BVH order, four to a block,
//!   struct-of-arrays (`layout.rs`), with a slot-to-input-index map.
//! - Traversal (`traverse.rs`): nearest-first with distance culling for
//!   closest hits, the CWBVH group traversal for occlusion, both with our
//!   own conservative ray–box test (`node.rs`: no fixed `t > 1e-4` cut-off,
//!   no box missed through rounding) and a stack sized from the tree's
//!   measured depth (deep trees use a per-thread buffer; never a silent
//!   overflow).
//! - Packet traversal (`packet/`): [`Bvh::closest_hits_coherent`] and
//!   [`Bvh::occluded_coherent`] trace groups of coherent rays through
//!   the tree together (16 rays where the CPU has AVX-512F, else 8: rays
//!   prepared in SIMD lanes, a whole-packet interval test, then the rays
//!   in SIMD lanes, at the leaves one triangle against all the rays),
//!   with answers bit-equal to the single-ray queries.
//! - Triangles are tested with the watertight test of Woop, Benthin and
//!   Wald (JCGT 2013) (`watertight.rs`): a ray aimed at a shared edge or
//!   vertex of a closed mesh always hits one of its triangles.
//! - On x86-64 CPUs with AVX2 and FMA (detected at run time) the box test
//!   runs on all 8 children at once and the triangle test on a block of 4
//!   (`simd_x86.rs`); elsewhere a portable scalar path gives the same
//!   triangle answers bit for bit.
//! - Filtered queries ([`Bvh::closest_hit_filtered`],
//!   [`Bvh::occluded_filtered`]) ask a caller's callback about hits on
//!   triangles flagged at the build ([`Bvh::build_flagged`]: alpha-tested
//!   or blended surfaces), one 4-bit lane mask per block; the plain
//!   queries never look at the flags.
//! - [`offset_ray_origin`] (`offset.rs`) moves secondary-ray origins off the
//!   surface (Wächter & Binder, Ray Tracing Gems ch. 6).
//!
//! - Instances (`scene_bvh.rs`, `tlas/`): [`SceneBvh`] owns the world-space
//!   [`Bvh`] of the baked triangles, one [`Bvh`] per instanced mesh in its
//!   object space (the bottom level) and a binary top-level tree over the
//!   instances' world boxes (`tlas/`, built with obvhs' PLOC). A query
//!   runs the world level, then the top level with the nearest hit so
//!   far as its limit, carrying the ray into each instance's object space
//!   (direction not renormalized: `t` stays in world units). Moving
//!   instances rebuilds only the top level ([`SceneBvh::place_instances`]).
//!   A scene without instances asks [`SceneBvh::world`] directly.
//!
//! No type of obvhs appears in this API. Queries allocate nothing and take
//! `&self`; a [`Bvh`] is `Send + Sync`.
//!
//! ```
//! use glam::Vec3;
//! use strahl_accel::{Bvh, Ray};
//! // One triangle in the z = 0 plane, and a ray down the z axis onto it.
//! let triangles = [[Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)]];
//! let bvh = Bvh::build(&triangles);
//! let ray = Ray { origin: Vec3::new(0.0, 0.0, 5.0), direction: Vec3::new(0.0, 0.0, -1.0) };
//! let hit = bvh.closest_hit(&ray, f32::INFINITY).unwrap();
//! assert_eq!((hit.triangle, hit.t), (0, 5.0));
//! // A shadow segment that ends before the triangle is not blocked.
//! assert!(!bvh.occluded(&ray, 4.0));
//! assert!(bvh.occluded(&ray, 6.0));
//! ```
use glam::Vec3;

#[cfg(test)]
mod brute_force_tests;
mod build;
mod collapse;
mod layout;
mod node;
mod offset;
mod packet;
mod preset;
mod quantize;
mod query;
mod scene_bvh;
#[cfg(test)]
mod scene_bvh_tests;
#[cfg(target_arch = "x86_64")]
mod simd_x86;
mod tlas;
mod traverse;
mod tree;
mod watertight;

pub use build::MAX_COORDINATE;
#[cfg(target_arch = "x86_64")]
pub use offset::offset_ray_origin_unit_avx2;
pub use offset::{offset_ray_origin, offset_ray_origin_unit};
pub use preset::BuildQuality;
pub use query::AnyHit;
pub use scene_bvh::{Placement, SceneBvh, SceneHit};
pub use tree::{Bvh, BvhStats};

/// A ray `origin + t · direction` in world space; `direction` need not be
/// unit length (`t` is measured in multiples of it). `repr(C)`: six
/// floats, origin first (the packet fills load them as such).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Ray {
    pub origin: Vec3,
    pub direction: Vec3,
}

/// The nearest intersection: `p = (1 − u − v)·v0 + u·v1 + v·v2` of
/// triangle `triangle` (an index into the slice the BVH was built from),
/// at `p = origin + t · direction`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub triangle: u32,
    pub t: f32,
    pub u: f32,
    pub v: f32,
}
