use std::sync::Arc;

use glam::Vec3;

use crate::{Camera, Instance, Lightsource, Material, Texture, Triangles};

/// A render-ready scene: world-space triangles, instanced meshes, materials,
/// textures, lights and cameras, checked to be consistent when it is made
/// ([`Scene::try_new`]), read through accessors.
///
/// A mesh that the file draws more than once (by several nodes, or by
/// EXT_mesh_gpu_instancing) is held once, in object space
/// ([`Scene::meshes`]), with one [`Instance`] per draw; everything drawn
/// once is baked into the world-space [`Scene::triangles`].
#[derive(Clone, Debug)]
pub struct Scene {
    /// The parts, checked by [`Scene::try_new`]; never changed after.
    parts: SceneParts,
}

/// The parts of a [`Scene`], unchecked: fill them (by hand or from
/// [`Scene::into_parts`]) and pass them to [`Scene::try_new`].
#[derive(Clone, Debug, Default)]
pub struct SceneParts {
    /// World-space triangles (everything not instanced).
    pub triangles: Triangles,
    /// Instanced meshes, each in its object space.
    pub meshes: Vec<Triangles>,
    pub instances: Vec<Instance>,
    pub materials: Vec<Material>,
    /// Decoded images, shared: the frames of an animation loaded from one
    /// [`crate::SceneFile`] hold the same `Arc`s (decoded once).
    pub textures: Vec<Arc<Texture>>,
    /// Every light, world space, including the headlight when one was added.
    pub lights: Vec<Lightsource>,
    /// Every camera, in depth-first node order; at least one.
    pub cameras: Vec<Camera>,
    /// Index into `cameras` of the camera to render from.
    pub camera: usize,
    /// Non-fatal problems found while loading, one line each.
    pub warnings: Vec<String>,
    pub stats: SceneStats,
    /// Whether TEXCOORD_0 was kept in [`Triangles::uvs0`] (the `uv` pass
    /// reads it; where it is empty, every uv is 0).
    pub keeps_texcoord0: bool,
}

/// Why [`Scene::try_new`] refused its parts.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SceneError {
    #[error("{what}: {array} has {len} entries for {triangles} triangles")]
    Length { what: String, array: &'static str, len: usize, triangles: usize },
    #[error("{what}: triangle {triangle} has material id {id}, but there are {materials} materials")]
    MaterialId { what: String, triangle: usize, id: u32, materials: usize },
    #[error("material {material} '{name}': texture {id} does not exist ({textures} textures)")]
    TextureId { material: usize, name: String, id: u32, textures: usize },
    #[error(
        "mesh {mesh}: triangle {triangle} has material {material} '{name}', which is MASK or BLEND; instanced meshes must be opaque (bake it into the world-space triangles)"
    )]
    InstancedNonOpaque { mesh: usize, triangle: usize, material: u32, name: String },
    #[error("instance {instance} draws mesh {mesh}, but there are {meshes} meshes")]
    MeshId { instance: usize, mesh: u32, meshes: usize },
    #[error("camera {camera} is to be rendered, but there are {cameras} cameras")]
    CameraIndex { camera: usize, cameras: usize },
    #[error("camera {camera} '{name}' has a transform that is not finite")]
    CameraNotFinite { camera: usize, name: String },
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
    /// Checks `parts` and makes the scene: every per-triangle array has one
    /// entry per triangle (optional ones may be empty), material, texture,
    /// mesh and camera indices are in range, instanced meshes use only
    /// opaque materials, the cameras' transforms are finite.
    pub fn try_new(parts: SceneParts) -> Result<Scene, SceneError> {
        let n_materials = parts.materials.len();
        parts.triangles.check("world-space triangles", n_materials)?;
        for (m, mesh) in parts.meshes.iter().enumerate() {
            mesh.check(&format!("mesh {m}"), n_materials)?;
            // The renderer treats an instance hit as opaque (the any-hit
            // filters run on world-space triangles only).
            if let Some((triangle, &material)) =
                mesh.material_ids.iter().enumerate().find(|(_, id)| parts.materials[**id as usize].is_non_opaque())
            {
                let name = parts.materials[material as usize].name.clone();
                return Err(SceneError::InstancedNonOpaque { mesh: m, triangle, material, name });
            }
        }
        for (material, m) in parts.materials.iter().enumerate() {
            for t in [&m.texture, &m.emissive_texture].into_iter().flatten() {
                if t.texture as usize >= parts.textures.len() {
                    return Err(SceneError::TextureId {
                        material,
                        name: m.name.clone(),
                        id: t.texture,
                        textures: parts.textures.len(),
                    });
                }
            }
        }
        if let Some((instance, i)) =
            parts.instances.iter().enumerate().find(|(_, i)| i.mesh() as usize >= parts.meshes.len())
        {
            return Err(SceneError::MeshId { instance, mesh: i.mesh(), meshes: parts.meshes.len() });
        }
        if parts.camera >= parts.cameras.len() {
            return Err(SceneError::CameraIndex { camera: parts.camera, cameras: parts.cameras.len() });
        }
        for (camera, c) in parts.cameras.iter().enumerate() {
            if !(c.world_from_camera.matrix3.is_finite() && c.world_from_camera.translation.is_finite()) {
                return Err(SceneError::CameraNotFinite { camera, name: c.name.clone() });
            }
        }
        Ok(Scene { parts })
    }

    /// The parts back, to change and check again.
    #[must_use]
    pub fn into_parts(self) -> SceneParts {
        self.parts
    }

    /// The world-space triangles (everything not instanced).
    #[must_use]
    pub fn triangles(&self) -> &Triangles {
        &self.parts.triangles
    }

    /// World-space corner positions of [`Scene::triangles`].
    #[must_use]
    pub fn positions(&self) -> &[[Vec3; 3]] {
        &self.parts.triangles.positions
    }

    /// The instanced meshes, each once, in object space.
    #[must_use]
    pub fn meshes(&self) -> &[Triangles] {
        &self.parts.meshes
    }

    /// One entry per draw of an instanced mesh.
    #[must_use]
    pub fn instances(&self) -> &[Instance] {
        &self.parts.instances
    }

    #[must_use]
    pub fn materials(&self) -> &[Material] {
        &self.parts.materials
    }

    #[must_use]
    pub fn textures(&self) -> &[Arc<Texture>] {
        &self.parts.textures
    }

    /// Every light of the scene, world space, including the headlight when
    /// one was added.
    #[must_use]
    pub fn lights(&self) -> &[Lightsource] {
        &self.parts.lights
    }

    /// Every camera, in depth-first node order; the automatic camera is the
    /// only entry when the file has none. Never empty.
    #[must_use]
    pub fn cameras(&self) -> &[Camera] {
        &self.parts.cameras
    }

    /// Index into [`Scene::cameras`] of the camera to render from.
    #[must_use]
    pub fn camera_index(&self) -> usize {
        self.parts.camera
    }

    /// Whether any material is MASK or BLEND: only then do rays need the
    /// filtered (any-hit) queries.
    #[must_use]
    pub fn has_non_opaque(&self) -> bool {
        self.parts.materials.iter().any(|m| m.is_non_opaque())
    }

    /// Whether TEXCOORD_0 was kept in the triangles' `uvs0` (see
    /// [`crate::LoadOptions::texcoord0`]).
    #[must_use]
    pub fn keeps_texcoord0(&self) -> bool {
        self.parts.keeps_texcoord0
    }

    /// Whether any material is BLEND.
    #[must_use]
    pub fn has_blend(&self) -> bool {
        self.parts.materials.iter().any(|m| m.alpha_mode == crate::AlphaMode::Blend)
    }

    /// Per triangle: whether its material is MASK or BLEND (what the BVH
    /// build is told, so that it asks about α only there). Empty when
    /// every material is opaque.
    #[must_use]
    pub fn non_opaque_triangles(&self) -> Vec<bool> {
        if !self.has_non_opaque() {
            return Vec::new();
        }
        let flags: Vec<bool> = self.parts.materials.iter().map(|m| m.is_non_opaque()).collect();
        self.parts.triangles.material_ids.iter().map(|&m| flags.get(m as usize).copied().unwrap_or(false)).collect()
    }

    /// The camera to render from.
    #[must_use]
    pub fn active_camera(&self) -> &Camera {
        &self.parts.cameras[self.parts.camera]
    }

    /// Non-fatal problems found while loading, one line each, in the order
    /// they were found; never printed by this crate.
    #[must_use]
    pub fn warnings(&self) -> &[String] {
        &self.parts.warnings
    }

    #[must_use]
    pub fn stats(&self) -> &SceneStats {
        &self.parts.stats
    }

    /// World-space (baked) triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.parts.triangles.len()
    }

    /// Triangles held once for the instanced meshes.
    pub fn unique_instanced_triangle_count(&self) -> usize {
        self.parts.meshes.iter().map(Triangles::len).sum()
    }

    /// Triangles the instances draw (each instance counts its mesh).
    #[must_use]
    pub fn instanced_triangle_count(&self) -> u64 {
        self.parts.instances.iter().map(|i| self.parts.meshes[i.mesh() as usize].len() as u64).sum()
    }

    /// Triangles drawn: the baked ones plus every instance's mesh.
    #[must_use]
    pub fn drawn_triangle_count(&self) -> u64 {
        self.triangle_count() as u64 + self.instanced_triangle_count()
    }

    /// World-space axis-aligned bounds of all finite triangle corners,
    /// instances included, or `None` for a scene without any.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mesh_bounds: Vec<_> = self.parts.meshes.iter().map(Triangles::bounds).collect();
        let mut all = self.parts.triangles.bounds();
        for i in self.parts.instances.iter().filter(|i| i.is_invertible()) {
            let Some((lo, hi)) = mesh_bounds[i.mesh() as usize] else { continue };
            for k in 0..8 {
                let c = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                let w = i.point_to_world(c);
                all = Some(all.map_or((w, w), |(a, b)| (a.min(w), b.max(w))));
            }
        }
        all
    }
}
