//! Mitsuba shapes: one binary PLY NAME_meshM.ply per used material, world
//! space.
use std::fmt::Write as _;

use glam::Vec2;

use crate::scene_view::{MeshGroup, SceneView};
use crate::texture_bake::Unroll;
use crate::{ExportedFile, ply};

/// The `ply` shape of `group`, its file pushed to `files`; uvs follow
/// `unroll` as the texture was baked.
pub(super) fn write_mesh(
    xml: &mut String,
    files: &mut Vec<ExportedFile>,
    view: &SceneView,
    group: &MeshGroup,
    name: &str,
    unroll: Unroll,
) {
    let m = &view.materials()[group.material];
    let tris: Vec<_> = group.triangles.iter().map(|&t| view.triangle(t)).collect();
    let uvs: Option<Vec<[Vec2; 3]>> = m
        .texture
        .as_ref()
        .map(|tex_ref| tris.iter().map(|t| t.uv.map(|uv| unroll.map_uv(tex_ref.transform_uv(uv)))).collect());
    let file = format!("{name}_mesh{}.ply", group.material);
    files.push(ExportedFile { name: file.clone(), bytes: ply::encode(&tris, uvs.as_deref()) });
    let _ = writeln!(
        xml,
        "  <shape type=\"ply\">\n    <string name=\"filename\" value=\"{file}\"/>\n    <ref id=\"material{}\"/>\n  </shape>",
        group.material
    );
}
