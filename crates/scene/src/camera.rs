use glam::Affine3A;

/// A camera: looks down its local −Z with +Y up, placed by `world_from_camera`.
#[derive(Clone, Debug)]
pub struct Camera {
    /// The glTF camera's name, or its node's name, or "" when it has none.
    pub name: String,
    /// The camera node's world transform (may contain scale; ray directions
    /// are renormalised after it).
    pub world_from_camera: Affine3A,
    pub projection: Projection,
    /// True for the camera made up because the scene had none.
    pub automatic: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// `yfov` in radians, in (0, π); `aspect_ratio` as the file gives it
    /// (only used to derive the image height from `--width`).
    Perspective { yfov: f32, aspect_ratio: Option<f32> },
    /// Half extents of the view volume in camera-space units.
    Orthographic { xmag: f32, ymag: f32 },
}

impl Camera {
    /// World-space position of the camera (its node's origin).
    #[must_use]
    pub fn position(&self) -> glam::Vec3 {
        self.world_from_camera.translation.into()
    }
}
