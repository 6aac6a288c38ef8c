use glam::{Affine3A, Vec3};
use strahl_accel::Ray;
use strahl_scene::{Camera, Projection};

/// Turns pixel coordinates into world-space camera rays (contract, Camera).
#[derive(Clone, Copy, Debug)]
pub struct CameraRays {
    world_from_camera: Affine3A,
    projection: Projection,
    width: f32,
    height: f32,
    /// tan(yfov/2) · W/H and tan(yfov/2) for perspective, xmag and ymag for
    /// orthographic: the camera-space half extents at distance 1.
    half_x: f32,
    half_y: f32,
}

impl CameraRays {
    /// The image aspect `width / height` is used whatever the camera's
    /// aspectRatio says; yfov spans the image height.
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let (w, h) = (width as f32, height as f32);
        let (half_x, half_y) = match camera.projection {
            Projection::Perspective { yfov, .. } => {
                let t = (0.5 * yfov).tan();
                (t * w / h, t)
            }
            Projection::Orthographic { xmag, ymag } => (xmag, ymag),
        };
        CameraRays {
            world_from_camera: camera.world_from_camera,
            projection: camera.projection,
            width: w,
            height: h,
            half_x,
            half_y,
        }
    }

    /// The ray through pixel (i, j) — i from the left, j from the top — at
    /// sample offset (u, v) ∈ [0, 1)²; the pixel center is (0.5, 0.5). The
    /// direction is unit length in world space.
    pub fn ray(&self, i: u32, j: u32, u: f32, v: f32) -> Ray {
        let x = (2.0 * (i as f32 + u) / self.width - 1.0) * self.half_x;
        let y = (1.0 - 2.0 * (j as f32 + v) / self.height) * self.half_y;
        let m = &self.world_from_camera;
        match self.projection {
            // M·(x, y, −1) normalized once (M may scale; the result is
            // unit length in world space either way).
            Projection::Perspective { .. } => Ray {
                origin: m.translation.into(),
                direction: Vec3::from(m.matrix3.x_axis * x + m.matrix3.y_axis * y - m.matrix3.z_axis).normalize(),
            },
            Projection::Orthographic { .. } => Ray {
                origin: m.transform_point3(Vec3::new(x, y, 0.0)),
                direction: Vec3::from(-m.matrix3.z_axis).normalize(),
            },
        }
    }
}
