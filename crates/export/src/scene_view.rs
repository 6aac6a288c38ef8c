//! The only reader of [`Scene`]'s fields: when the scene's layout changes
//! (instances, accessors), this file is the one to adapt.
use glam::{Vec2, Vec3};
use strahl_scene::{Camera, Lightsource, Material, Scene, Texture};

/// One triangle as both targets write it: world-space corners, unit
/// world-space vertex normals, and the base color texture's coordinates
/// (before KHR_texture_transform; zeros when the scene has none).
#[derive(Clone, Copy, Debug)]
pub struct Tri {
    pub p: [Vec3; 3],
    pub n: [Vec3; 3],
    pub uv: [Vec2; 3],
}

/// The triangles of one material, in scene order.
pub struct MeshGroup {
    pub material: usize,
    pub triangles: Vec<usize>,
}

pub struct SceneView<'a> {
    scene: &'a Scene,
}

impl<'a> SceneView<'a> {
    pub fn new(scene: &'a Scene) -> Self {
        SceneView { scene }
    }

    pub fn materials(&self) -> &'a [Material] {
        self.scene.materials()
    }

    pub fn texture(&self, index: u32) -> &'a Texture {
        &self.scene.textures()[index as usize]
    }

    pub fn lights(&self) -> &'a [Lightsource] {
        self.scene.lights()
    }

    pub fn camera(&self) -> &'a Camera {
        self.scene.active_camera()
    }

    /// World-space bounds of the geometry, or a unit box at the origin for an
    /// empty scene (used only to size fade distances and far planes).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.scene.bounds().unwrap_or((Vec3::splat(-1.0), Vec3::ONE))
    }

    /// Triangles grouped by material, in order of first use. A triangle
    /// whose normals are not unit vectors (a degenerate flat triangle carries
    /// zeros) is left out: it has no area, so no ray can hit it.
    pub fn groups(&self) -> Vec<MeshGroup> {
        let mut groups: Vec<MeshGroup> = Vec::new();
        let mut slot = vec![usize::MAX; self.scene.materials().len()];
        for (t, &m) in self.scene.triangles().material_ids.iter().enumerate() {
            let usable =
                self.scene.triangles().normals[t].iter().all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-3)
                    && self.scene.positions()[t].iter().all(|p| p.is_finite());
            if !usable {
                continue;
            }
            let m = m as usize;
            if slot[m] == usize::MAX {
                slot[m] = groups.len();
                groups.push(MeshGroup { material: m, triangles: Vec::new() });
            }
            groups[slot[m]].triangles.push(t);
        }
        groups
    }

    pub fn triangle(&self, t: usize) -> Tri {
        let s = self.scene.triangles();
        Tri { p: s.positions[t], n: s.normals[t], uv: s.base_uvs.get(t).copied().unwrap_or([Vec2::ZERO; 3]) }
    }

    /// Whether COLOR_0 changes triangle `t`'s color (not white at a corner).
    pub fn has_vertex_colors(&self, t: usize) -> bool {
        self.scene.triangles().colors.get(t).is_some_and(|c| c.iter().any(|&c| c != Vec3::ONE))
    }
}
