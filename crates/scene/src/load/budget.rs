//! The memory a scene will take, estimated from accessor counts before any
//! geometry is decoded, so that an absurd file is refused up front.
use gltf::json::Root;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;

use super::plan::Plan;

/// Bytes the renderer holds per triangle: positions and normals (36 + 36),
/// the material id (4), two uv sets (24 + 24), colors (36), and the BVH
/// with its own copy of the triangle (about 56, measured).
pub const BYTES_PER_TRIANGLE: u64 = 36 + 36 + 4 + 24 + 24 + 36 + 56;

/// Bytes per instance: the scene's [`crate::Instance`] (matrices, inverse,
/// normal matrix: 160), the BVH's copy (52), its top-level box and tree
/// share (about 3 × 32), the draw while loading (68).
pub const BYTES_PER_INSTANCE: u64 = 160 + 52 + 96 + 68;

/// What [`bytes`] counted.
pub(crate) struct Need {
    pub bytes: u64,
    /// Triangles held: baked plus each instanced mesh once.
    pub triangles: u64,
    /// Of those, the instanced meshes' ones.
    pub instanced_triangles: u64,
}

/// Triangles of each mesh, counted from the accessors.
fn per_mesh(root: &Root) -> Vec<u64> {
    root.meshes
        .iter()
        .map(|mesh| {
            mesh.primitives
                .iter()
                .map(|p| {
                    let count = |i: usize| root.accessors.get(i).map_or(0, |a| a.count.0);
                    let n = match &p.indices {
                        Some(i) => count(i.value()),
                        None => p.attributes.get(&Checked::Valid(Semantic::Positions)).map_or(0, |a| count(a.value())),
                    };
                    match p.mode {
                        Checked::Valid(Mode::Triangles) => n / 3,
                        Checked::Valid(Mode::TriangleStrip | Mode::TriangleFan) => n.saturating_sub(2),
                        _ => 0,
                    }
                })
                .fold(0u64, u64::saturating_add)
        })
        .collect()
}

/// The memory the planned scene needs: every baked draw's triangles, each
/// instanced mesh's once, and the per-instance cost.
pub(crate) fn bytes(root: &Root, plan: &Plan<'_>) -> Need {
    let per_mesh = per_mesh(root);
    let count = |m: usize| per_mesh.get(m).copied().unwrap_or(0);
    let baked = plan.baked.iter().map(|d| count(d.mesh)).fold(0, u64::saturating_add);
    let instanced = plan.meshes.iter().map(|&m| count(m)).fold(0, u64::saturating_add);
    let triangles = baked.saturating_add(instanced);
    let bytes = triangles
        .saturating_mul(BYTES_PER_TRIANGLE)
        .saturating_add((plan.instances.len() as u64).saturating_mul(BYTES_PER_INSTANCE));
    Need { bytes, triangles, instanced_triangles: instanced }
}

/// "1.5 GiB", "300 MiB": a byte count for messages.
pub fn human_bytes(bytes: u64) -> String {
    const GIB: f64 = (1u64 << 30) as f64;
    const MIB: f64 = (1u64 << 20) as f64;
    let b = bytes as f64;
    if b >= GIB { format!("{:.1} GiB", b / GIB) } else { format!("{:.0} MiB", (b / MIB).max(1.0)) }
}
