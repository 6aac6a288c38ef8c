use glam::{Vec2, Vec3};

/// Per-triangle attributes, struct of arrays: triangle `t` is entry `t` of
/// every non-empty array. Used for the world-space triangles of a
/// [`crate::Scene`] and for each instanced mesh in its object space.
///
/// Plain data: a [`crate::Scene`] checks the lengths and ids when it is
/// made ([`crate::Scene::try_new`]) and hands out only `&Triangles`, so what
/// the renderer reads is always consistent.
///
/// Triangle `t` has corners `positions[t][0..3]`; the barycentric weights
/// used everywhere are (α1, α2, α3) = (1 − u − v, u, v) for the corners 0,
/// 1, 2.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Triangles {
    /// Corner positions, three per triangle, in the winding the renderer
    /// treats as front-facing (world-space triangles: already flipped for
    /// nodes with a negative determinant; instanced meshes: as in the file,
    /// the instance says whether it mirrors).
    pub positions: Vec<[Vec3; 3]>,
    /// Unit-length vertex normals, three per triangle (same space as the
    /// positions). A triangle shaded flat (its primitive had no NORMAL)
    /// carries its unit geometric normal at all three corners; a degenerate
    /// one carries zeros.
    pub normals: Vec<[Vec3; 3]>,
    /// Texture coordinates the material's base color texture reads (the
    /// texCoord set it names, after the KHR_texture_transform texCoord
    /// override), three per triangle. Empty when no triangle here has a
    /// base color texture; otherwise one entry per triangle (zeros where
    /// the primitive lacks that set).
    pub base_uvs: Vec<[Vec2; 3]>,
    /// Texture coordinates the emissive texture reads; same rules as
    /// `base_uvs`.
    pub emissive_uvs: Vec<[Vec2; 3]>,
    /// TEXCOORD_0, three per triangle, kept only when loading asked for it
    /// ([`crate::LoadOptions::texcoord0`], for the `uv` pass). Empty when
    /// no primitive here has TEXCOORD_0 or it was not asked for; otherwise
    /// one entry per triangle (zeros where the primitive lacks it).
    pub uvs0: Vec<[Vec2; 3]>,
    /// COLOR_0 as linear RGB, three per triangle. Empty when no primitive
    /// here has COLOR_0; otherwise one entry per triangle (white where the
    /// primitive has none).
    pub colors: Vec<[Vec3; 3]>,
    /// COLOR_0's alpha, three per triangle. Empty unless a primitive of a
    /// MASK or BLEND material has a four-component COLOR_0; otherwise one
    /// entry per triangle (1 where there is none).
    pub color_alphas: Vec<[f32; 3]>,
    /// Index into the scene's materials for every triangle.
    pub material_ids: Vec<u32>,
}

impl Triangles {
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Bounds of all finite corners, or `None` when there are none.
    #[must_use]
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in self.positions.iter().flatten().filter(|p| p.is_finite()) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }

    /// Bytes held by the arrays.
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        self.positions.len() * size_of::<[Vec3; 3]>()
            + self.normals.len() * size_of::<[Vec3; 3]>()
            + (self.base_uvs.len() + self.emissive_uvs.len() + self.uvs0.len()) * size_of::<[Vec2; 3]>()
            + self.colors.len() * size_of::<[Vec3; 3]>()
            + self.color_alphas.len() * size_of::<[f32; 3]>()
            + self.material_ids.len() * size_of::<u32>()
    }

    /// Every array has one entry per triangle (the optional ones may be
    /// empty) and every material id is below `materials`. `what` names
    /// these triangles in the error.
    pub(crate) fn check(&self, what: &str, materials: usize) -> Result<(), crate::SceneError> {
        use crate::SceneError::Length;
        let n = self.positions.len();
        let required = [("normals", self.normals.len()), ("material_ids", self.material_ids.len())];
        let optional = [
            ("base_uvs", self.base_uvs.len()),
            ("emissive_uvs", self.emissive_uvs.len()),
            ("uvs0", self.uvs0.len()),
            ("colors", self.colors.len()),
            ("color_alphas", self.color_alphas.len()),
        ];
        for (array, len) in required {
            if len != n {
                return Err(Length { what: what.into(), array, len, triangles: n });
            }
        }
        for (array, len) in optional {
            if len != 0 && len != n {
                return Err(Length { what: what.into(), array, len, triangles: n });
            }
        }
        if let Some((triangle, &id)) = self.material_ids.iter().enumerate().find(|(_, m)| **m as usize >= materials) {
            return Err(crate::SceneError::MaterialId { what: what.into(), triangle, id, materials });
        }
        Ok(())
    }
}
