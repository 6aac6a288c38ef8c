use glam::{Affine3A, Vec3};

use crate::lanes::{F4, V3, WIDTH};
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

    /// [`CameraRays::ray`] for four samples of row `j` at once (pixel
    /// columns `i`, offsets `u`, `v`), in SIMD lanes with the same
    /// operations, so the same bits; `None` for an orthographic camera
    /// (whose rays need no square root: take them one by one).
    #[inline]
    pub(crate) fn rays4(&self, i: [u32; WIDTH], j: u32, u: [f32; WIDTH], v: [f32; WIDTH]) -> Option<[Ray; WIDTH]> {
        let Projection::Perspective { .. } = self.projection else { return None };
        let column = F4::new(i[0] as f32, i[1] as f32, i[2] as f32, i[3] as f32);
        let two = F4::splat(2.0);
        let x = (two * (column + F4::from_array(u)) / F4::splat(self.width) - F4::ONE) * F4::splat(self.half_x);
        let y = (F4::ONE - two * (F4::splat(j as f32) + F4::from_array(v)) / F4::splat(self.height))
            * F4::splat(self.half_y);
        let m = &self.world_from_camera.matrix3;
        let axis = |a: glam::Vec3A| V3::splat(Vec3::from(a));
        let direction = axis(m.x_axis).scale(x).add(axis(m.y_axis).scale(y)).sub(axis(m.z_axis)).normalize();
        let origin: Vec3 = self.world_from_camera.translation.into();
        let ray = |k: usize| Ray { origin, direction: direction.lane(k) };
        Some([ray(0), ray(1), ray(2), ray(3)])
    }
}
