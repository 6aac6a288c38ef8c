//! The memory a scene will take, estimated from accessor counts before any
//! geometry is decoded, so that an absurd file is refused up front.
use gltf::json::Root;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;

use super::walk::Draw;

/// Bytes the renderer holds per triangle: positions and normals (36 + 36),
/// the material id (4), two uv sets (24 + 24), colors (36), and the BVH
/// with its own copy of the triangle (about 56, measured).
pub const BYTES_PER_TRIANGLE: u64 = 36 + 36 + 4 + 24 + 24 + 36 + 56;

/// Triangles the drawn meshes will expand to (every instance counted).
pub(crate) fn triangles(root: &Root, draws: &[Draw]) -> u64 {
    let per_mesh: Vec<u64> = root
        .meshes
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
        .collect();
    draws.iter().map(|d| per_mesh.get(d.mesh).copied().unwrap_or(0)).fold(0, u64::saturating_add)
}

/// "1.5 GiB", "300 MiB": a byte count for messages.
pub fn human_bytes(bytes: u64) -> String {
    const GIB: f64 = (1u64 << 30) as f64;
    const MIB: f64 = (1u64 << 20) as f64;
    let b = bytes as f64;
    if b >= GIB { format!("{:.1} GiB", b / GIB) } else { format!("{:.0} MiB", (b / MIB).max(1.0)) }
}
