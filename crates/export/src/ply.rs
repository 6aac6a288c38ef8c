//! Binary little-endian PLY meshes for Mitsuba 3: three vertices per
//! triangle (x, y, z, nx, ny, nz and optionally u, v, all float32) and one
//! face per triangle (uchar count, int indices).
use std::fmt::Write as _;

use glam::Vec2;

use crate::scene_view::Tri;

/// `uvs[t]` are the (already transformed) texture coordinates of `tris[t]`.
pub fn encode(tris: &[Tri], uvs: Option<&[[Vec2; 3]]>) -> Vec<u8> {
    let n = tris.len();
    let mut header = String::new();
    let _ = writeln!(header, "ply\nformat binary_little_endian 1.0\ncomment written by strahl export (world space)");
    let _ = writeln!(header, "element vertex {}", 3 * n);
    for p in ["x", "y", "z", "nx", "ny", "nz"] {
        let _ = writeln!(header, "property float {p}");
    }
    if uvs.is_some() {
        let _ = writeln!(header, "property float u\nproperty float v");
    }
    let _ = writeln!(header, "element face {n}\nproperty list uchar int vertex_indices\nend_header");
    let per_vertex = if uvs.is_some() { 8 } else { 6 };
    let mut bytes = Vec::with_capacity(header.len() + n * (3 * 4 * per_vertex + 13));
    bytes.extend_from_slice(header.as_bytes());
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let mut values = vec![tri.p[k].x, tri.p[k].y, tri.p[k].z, tri.n[k].x, tri.n[k].y, tri.n[k].z];
            if let Some(uvs) = uvs {
                values.extend([uvs[t][k].x, uvs[t][k].y]);
            }
            for v in values {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    for t in 0..n {
        bytes.push(3);
        for k in 0..3 {
            bytes.extend_from_slice(&((3 * t + k) as i32).to_le_bytes());
        }
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn sizes_add_up() {
        let tri = Tri { p: [Vec3::ZERO, Vec3::X, Vec3::Y], n: [Vec3::Z; 3], uv: [Vec2::ZERO; 3] };
        let bytes = encode(&[tri, tri], Some(&[[Vec2::ONE; 3]; 2]));
        let header_end = bytes.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        assert_eq!(bytes.len() - header_end, 6 * 8 * 4 + 2 * 13);
        assert!(std::str::from_utf8(&bytes[..header_end]).unwrap().contains("element vertex 6"));
    }
}
