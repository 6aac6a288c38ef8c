//! The triangles as the traversal reads them: in BVH order, four to a
//! block, struct-of-arrays, so one block is one SIMD test.
use glam::Vec3;

/// Triangle slots per block (the SIMD width of the triangle test).
pub(crate) const LANES: usize = 4;

/// Four triangles: `v[vertex][axis][lane]`, world space. Unused lanes hold
/// a degenerate triangle (all vertices at the world origin) that the
/// watertight test rejects; the traversal never asks for them anyway.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(16))]
pub(crate) struct TriBlock {
    pub v: [[[f32; LANES]; 3]; 3],
}

impl TriBlock {
    pub fn set(&mut self, lane: usize, tri: &[Vec3; 3]) {
        for (vertex, p) in tri.iter().enumerate() {
            for axis in 0..3 {
                self.v[vertex][axis][lane] = p[axis];
            }
        }
    }
}
