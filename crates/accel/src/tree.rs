//! The built tree: nodes, triangle blocks and their input ids, the query
//! kernel chosen for this CPU, and its sizes.
use glam::Vec3;

use crate::layout::TriBlock;
use crate::node::Node;
use crate::traverse::Tree;

/// Which box and triangle tests the queries run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kernel {
    Portable,
    /// Holds the proof that the CPU has AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    Avx2(crate::simd_x86::Avx2),
}

impl Kernel {
    pub(crate) fn detect() -> Kernel {
        #[cfg(target_arch = "x86_64")]
        if let Some(k) = crate::simd_x86::Avx2::detect() {
            return Kernel::Avx2(k);
        }
        Kernel::Portable
    }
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
    pub(crate) blocks: Vec<TriBlock>,
    /// Input triangle index per slot (`u32::MAX` for padding).
    pub(crate) ids: Vec<u32>,
    /// Per block, the lanes holding a triangle the caller flagged
    /// non-opaque (bit `lane`); empty when none was flagged.
    pub(crate) flags: Vec<u8>,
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
    pub(crate) force_deep_stack: bool,
    pub(crate) kernel: Kernel,
    /// The 16-ray packet kernel, where the CPU has AVX-512 (else 16-ray
    /// packets go through AVX2 in two 8-lane halves).
    #[cfg(target_arch = "x86_64")]
    pub(crate) wide: Option<crate::packet::Avx512>,
    /// Packets of 8 rays (one AVX2 register) instead of 16; for tests and
    /// benchmarks.
    pub(crate) narrow: bool,
    pub(crate) input_triangles: usize,
    pub(crate) triangles: usize,
    pub(crate) references: usize,
    pub(crate) max_depth: usize,
}

impl std::fmt::Debug for Bvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bvh").field("stats", &self.stats()).finish()
    }
}

impl Bvh {
    /// Whether any triangle was flagged non-opaque at the build.
    pub fn has_flagged(&self) -> bool {
        !self.flags.is_empty()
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
        self.force_narrow_packets();
    }

    /// Traces packets of 8 rays instead of 16 (the same answers); for tests
    /// and benchmarks.
    #[doc(hidden)]
    pub fn force_narrow_packets(&mut self) {
        self.narrow = true;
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
}
