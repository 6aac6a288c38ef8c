use glam::{Affine3A, Vec3};

#[cfg(target_arch = "x86_64")]
use crate::lanes::{F8, V3, WIDTH};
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

    /// Whether [`CameraRays::rays_avx2`] serves this camera.
    #[cfg(target_arch = "x86_64")]
    pub(crate) fn has_lanes(&self) -> bool {
        matches!(self.projection, Projection::Perspective { .. })
    }

    /// [`CameraRays::ray`] for [`WIDTH`] samples of row `j` at once (pixel
    /// columns `i`, offsets `u`, `v`), pushed onto `out`: in AVX lanes with
    /// the same operations, so the same bits. For a perspective camera
    /// only ([`CameraRays::has_lanes`]; an orthographic one's rays need no
    /// square root, so they are taken one by one).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(crate) fn rays_avx2(&self, i: [u32; WIDTH], j: u32, u: [f32; WIDTH], v: [f32; WIDTH], out: &mut Vec<Ray>) {
        let column = F8::from_array(i.map(|i| i as f32));
        let (one, two) = (F8::splat(1.0), F8::splat(2.0));
        let x = (two * (column + F8::from_array(u)) / F8::splat(self.width) - one) * F8::splat(self.half_x);
        let y =
            (one - two * (F8::splat(j as f32) + F8::from_array(v)) / F8::splat(self.height)) * F8::splat(self.half_y);
        let m = &self.world_from_camera.matrix3;
        let axis = |a: glam::Vec3A| V3::splat(Vec3::from(a));
        let direction = axis(m.x_axis).scale(x).add(axis(m.y_axis).scale(y)).sub(axis(m.z_axis)).normalize();
        let origin: Vec3 = self.world_from_camera.translation.into();
        let (x, y, z) = (direction.x.to_array(), direction.y.to_array(), direction.z.to_array());
        for k in 0..WIDTH {
            out.push(Ray { origin, direction: Vec3::new(x[k], y[k], z[k]) });
        }
    }
}
