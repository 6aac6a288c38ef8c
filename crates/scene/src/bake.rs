//! Every instance baked into world space: the scene as it would be without
//! instancing (for exporters that want plain triangles, and for tests that
//! compare an instanced render with the baked one).
use glam::Vec3;

use crate::{Instance, Scene, SceneParts, Triangles};

/// `mesh` placed by `instance` as the loader bakes a draw: positions
/// through the matrix, normals through the inverse-transpose (renormalized;
/// the geometric normal where that fails), winding flipped when mirrored.
fn place(mesh: &Triangles, instance: &Instance, out: &mut Triangles) {
    let order: [usize; 3] = if instance.is_mirrored() { [0, 2, 1] } else { [0, 1, 2] };
    for t in 0..mesh.len() {
        let v = order.map(|k| instance.point_to_world(mesh.positions[t][k]));
        let geometric = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero();
        out.positions.push(v);
        out.normals.push(order.map(|k| {
            let n = instance.normal_to_world(mesh.normals[t][k]);
            if n == Vec3::ZERO { geometric } else { n }
        }));
        out.material_ids.push(mesh.material_ids[t]);
    }
    let copy = |dst: &mut Vec<[glam::Vec2; 3]>, src: &[[glam::Vec2; 3]]| {
        dst.extend(src.iter().map(|uv| order.map(|k| uv[k])));
    };
    copy(&mut out.base_uvs, &mesh.base_uvs);
    copy(&mut out.emissive_uvs, &mesh.emissive_uvs);
    copy(&mut out.uvs0, &mesh.uvs0);
    out.colors.extend(mesh.colors.iter().map(|c| order.map(|k| c[k])));
    out.color_alphas.extend(mesh.color_alphas.iter().map(|a| order.map(|k| a[k])));
}

impl Scene {
    /// The same scene with every instance baked into the world-space
    /// triangles (appended after the existing ones, in instance order) and
    /// no meshes or instances left.
    ///
    /// # Panics
    ///
    /// Only on a bug: the baked parts of a scene [`Scene::try_new`] accepted
    /// are accepted again.
    #[must_use]
    pub fn to_baked(&self) -> Scene {
        let mut parts: SceneParts = self.clone().into_parts();
        let mut tris = std::mem::take(&mut parts.triangles);
        let total = tris.len() + self.instanced_triangle_count() as usize;
        // Optional arrays: present when any part has them (zeros/white fill).
        let any = |f: fn(&Triangles) -> bool| f(&tris) || self.meshes().iter().any(f);
        let uvs0 = any(|t| !t.uvs0.is_empty());
        let (base, emissive, colors, alphas) = (
            any(|t| !t.base_uvs.is_empty()),
            any(|t| !t.emissive_uvs.is_empty()),
            any(|t| !t.colors.is_empty()),
            any(|t| !t.color_alphas.is_empty()),
        );
        let pad = |t: &mut Triangles, len: usize| {
            if base {
                t.base_uvs.resize(len, [glam::Vec2::ZERO; 3]);
            }
            if emissive {
                t.emissive_uvs.resize(len, [glam::Vec2::ZERO; 3]);
            }
            if uvs0 {
                t.uvs0.resize(len, [glam::Vec2::ZERO; 3]);
            }
            if colors {
                t.colors.resize(len, [Vec3::ONE; 3]);
            }
            if alphas {
                t.color_alphas.resize(len, [1.0; 3]);
            }
        };
        tris.positions.reserve(total);
        let len = tris.len();
        pad(&mut tris, len);
        for i in self.instances() {
            place(&self.meshes()[i.mesh() as usize], i, &mut tris);
            let len = tris.len();
            pad(&mut tris, len);
        }
        parts.triangles = tris;
        parts.meshes.clear();
        parts.instances.clear();
        Scene::try_new(parts).expect("baking keeps a checked scene consistent")
    }
}
