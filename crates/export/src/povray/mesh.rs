//! NAME.inc: one world-space `mesh2` per used material, three vertices per
//! triangle, uvs flipped to POV-Ray's upward v.
use std::fmt::Write as _;

use glam::Vec2;

use crate::numbers::{pov2, pov3, quoted_name};
use crate::scene_view::{MeshGroup, SceneView};
use crate::texture_bake::Unroll;

/// The text of NAME.inc; `unrolls` (by material) as the materials' textures
/// were baked.
pub(super) fn write_inc(name: &str, view: &SceneView, groups: &[MeshGroup], unrolls: &[Unroll]) -> String {
    let mut inc = String::new();
    let _ = writeln!(inc, "// Meshes of {name}.pov, world space (written by strahl export).");
    for group in groups {
        let m = &view.materials()[group.material];
        let n = group.triangles.len();
        let tris: Vec<_> = group.triangles.iter().map(|&t| view.triangle(t)).collect();
        let _ = writeln!(inc, "mesh2 {{ // material {} \"{}\"", group.material, quoted_name(&m.name));
        let _ = write!(inc, "  vertex_vectors {{ {}", 3 * n);
        for t in &tris {
            for p in t.p {
                let _ = write!(inc, ",\n    {}", pov3(p));
            }
        }
        let _ = write!(inc, "\n  }}\n  normal_vectors {{ {}", 3 * n);
        for t in &tris {
            for v in t.n {
                let _ = write!(inc, ",\n    {}", pov3(v));
            }
        }
        let _ = writeln!(inc, "\n  }}");
        if let Some(tex_ref) = &m.texture {
            let unroll = unrolls[group.material];
            let _ = write!(inc, "  uv_vectors {{ {}", 3 * n);
            for t in &tris {
                for uv in t.uv {
                    let st = unroll.map_uv(tex_ref.transform_uv(uv));
                    let _ = write!(inc, ",\n    {}", pov2(Vec2::new(st.x, 1.0 - st.y)));
                }
            }
            let _ = writeln!(inc, "\n  }}");
        }
        let _ = write!(inc, "  face_indices {{ {n}");
        for i in 0..n {
            let _ = write!(inc, ",\n    <{}, {}, {}>", 3 * i, 3 * i + 1, 3 * i + 2);
        }
        let _ = writeln!(inc, "\n  }}");
        if m.texture.is_some() {
            let _ = writeln!(inc, "  uv_mapping");
        }
        let _ = writeln!(inc, "  texture {{ Strahl_material_{} }}\n}}", group.material);
    }
    inc
}
