use glam::{Affine3A, Mat3A, Mat4, Vec3};

/// One draw of an instanced mesh: the mesh (an index into
/// [`crate::Scene::meshes`]) placed by `object_to_world`. Everything that
/// shading needs from the matrix is computed once, here.
///
/// A matrix that is not finite or not invertible gives an instance that is
/// never hit (its triangles, baked into world space, would be degenerate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    mesh: u32,
    object_to_world: Affine3A,
    /// Zero when the matrix is not invertible.
    world_to_object: Affine3A,
    /// Inverse-transpose of the linear part (zero when not invertible).
    normal_to_world: Mat3A,
    mirrored: bool,
}

impl Instance {
    /// Mesh `mesh` placed by `object_to_world` (its last row is ignored, as
    /// for glTF node matrices).
    #[must_use]
    pub fn new(mesh: u32, object_to_world: Mat4) -> Instance {
        let m = Affine3A::from_mat4(object_to_world);
        let det = m.matrix3.determinant();
        let invertible = det.is_finite() && det != 0.0 && m.translation.is_finite();
        let (world_to_object, normal_to_world) =
            if invertible { (m.inverse(), m.matrix3.inverse().transpose()) } else { (Affine3A::ZERO, Mat3A::ZERO) };
        Instance { mesh, object_to_world: m, world_to_object, normal_to_world, mirrored: det < 0.0 }
    }

    /// Index into [`crate::Scene::meshes`].
    #[must_use]
    pub fn mesh(&self) -> u32 {
        self.mesh
    }

    #[must_use]
    pub fn object_to_world(&self) -> &Affine3A {
        &self.object_to_world
    }

    /// The inverse of [`Instance::object_to_world`]; zero when it has none.
    #[must_use]
    pub fn world_to_object(&self) -> &Affine3A {
        &self.world_to_object
    }

    /// Whether the matrix is finite and invertible (else never hit).
    #[must_use]
    pub fn is_invertible(&self) -> bool {
        self.normal_to_world != Mat3A::ZERO
    }

    /// A negative determinant: the mesh is mirrored, so its winding (and
    /// its geometric normal from the cross product of its edges) flips.
    #[must_use]
    pub fn is_mirrored(&self) -> bool {
        self.mirrored
    }

    /// An object-space point in world space.
    #[must_use]
    pub fn point_to_world(&self, p: Vec3) -> Vec3 {
        self.object_to_world.transform_point3(p)
    }

    /// An object-space normal in world space through the inverse-transpose,
    /// unit length, or zero where that fails.
    #[must_use]
    pub fn normal_to_world(&self, n: Vec3) -> Vec3 {
        (self.normal_to_world * n).normalize_or_zero()
    }
}
