//! The top level of the two-level BVH: a binary tree over the world-space
//! boxes of the instances (built with obvhs' PLOC), whose leaves name
//! instances. The bottom level is the ordinary [`crate::Bvh`], one per
//! instanced mesh, in its object space.
//!
//! - `build.rs`: boxes → tree (parallel; rebuilt alone when instances move).
//! - `traverse.rs`: nearest-first closest hit and any hit over the tree,
//!   calling back per instance leaf.
mod build;
mod traverse;

pub(crate) use build::Tlas;
pub(crate) use traverse::BoxRay;
