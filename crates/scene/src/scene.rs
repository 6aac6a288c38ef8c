use glam::{Vec2, Vec3};

use crate::{Camera, Lightsource, Material, Texture};

/// A flat, render-ready scene: everything in world space, one entry per
/// triangle in every per-triangle array.
///
/// Triangle `t` has corners `positions[t][0..3]`; the barycentric weights
/// used everywhere are (α1, α2, α3) = (1 − u − v, u, v) for the corners
/// 0, 1, 2.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// World-space corner positions, three per triangle, in the winding the
    /// renderer should treat as front-facing (already flipped for nodes with
    /// a negative determinant).
    pub positions: Vec<[Vec3; 3]>,
    /// Unit-length world-space vertex normals, three per triangle. A triangle
    /// shaded flat (its primitive had no NORMAL) carries its unit geometric
    /// normal at all three corners; a degenerate one carries zeros.
    pub normals: Vec<[Vec3; 3]>,
    /// Texture coordinates the material's base color texture reads (the
    /// texCoord set it names, after the KHR_texture_transform texCoord
    /// override), three per triangle. Empty when no triangle of the scene
    /// has a base color texture; otherwise one entry per triangle (zeros
    /// where the primitive lacks that set).
    pub base_uvs: Vec<[Vec2; 3]>,
    /// Texture coordinates the emissive texture reads; same rules as
    /// `base_uvs`.
    pub emissive_uvs: Vec<[Vec2; 3]>,
    /// COLOR_0 as linear RGB, three per triangle. Empty when no primitive of
    /// the scene has COLOR_0; otherwise one entry per triangle (white where
    /// the primitive has none).
    pub colors: Vec<[Vec3; 3]>,
    /// COLOR_0's alpha, three per triangle. Empty unless a primitive of a
    /// MASK or BLEND material has a four-component COLOR_0; otherwise one
    /// entry per triangle (1 where there is none).
    pub color_alphas: Vec<[f32; 3]>,
    /// Index into `materials` for every triangle.
    pub material_ids: Vec<u32>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    /// Every light of the scene, world space, including the headlight when
    /// one was added.
    pub lights: Vec<Lightsource>,
    /// Every camera of the rendered scene, in depth-first node order; the
    /// automatic camera is the only entry when the file has none.
    pub cameras: Vec<Camera>,
    /// Index into `cameras` of the camera to render from.
    pub camera: usize,
    /// Non-fatal problems found while loading, one line each, in the order
    /// they were found; never printed by this crate.
    pub warnings: Vec<String>,
    pub stats: SceneStats,
}

/// Counts of what the file held (for `strahl info`).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct SceneStats {
    /// Nodes walked in the rendered scene.
    pub nodes: usize,
    /// Distinct meshes referenced by those nodes.
    pub meshes: usize,
    /// Instances expanded from EXT_mesh_gpu_instancing.
    pub instances: usize,
}

impl Scene {
    pub fn triangle_count(&self) -> usize {
        self.positions.len()
    }

    /// Whether any material is MASK or BLEND: only then do rays need the
    /// filtered (any-hit) queries.
    pub fn has_non_opaque(&self) -> bool {
        self.materials.iter().any(|m| m.is_non_opaque())
    }

    /// Whether any material is BLEND.
    pub fn has_blend(&self) -> bool {
        self.materials.iter().any(|m| m.alpha_mode == crate::AlphaMode::Blend)
    }

    /// Per triangle: whether its material is MASK or BLEND (what the BVH
    /// build is told, so that it asks about α only there). Empty when
    /// every material is opaque.
    pub fn non_opaque_triangles(&self) -> Vec<bool> {
        if !self.has_non_opaque() {
            return Vec::new();
        }
        let flags: Vec<bool> = self.materials.iter().map(|m| m.is_non_opaque()).collect();
        self.material_ids.iter().map(|&m| flags.get(m as usize).copied().unwrap_or(false)).collect()
    }

    /// The camera to render from.
    pub fn active_camera(&self) -> &Camera {
        &self.cameras[self.camera]
    }

    /// World-space axis-aligned bounds of all finite triangle corners, or
    /// `None` for a scene without any.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in self.positions.iter().flatten().filter(|p| p.is_finite()) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }
}
