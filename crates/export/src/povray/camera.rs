//! The POV-Ray camera: explicit location, direction, right and up vectors.
use std::fmt::Write as _;

use glam::{DVec3, Vec3};
use strahl_scene::Projection;

use crate::numbers::{num64, pov3};
use crate::scene_view::SceneView;
use crate::warnings::Warnings;

/// `location` and explicit vectors from the camera's world basis: a ray
/// through screen point (x, y) ∈ [−0.5, 0.5]² is direction + x·right + y·up,
/// the contract's M·(x', y', −1) for right = 2·tan(yfov/2)·(W/H)·M x̂ and
/// up = 2·tan(yfov/2)·M ŷ. No look_at, so POV-Ray's handedness never enters.
pub(super) fn write_camera(pov: &mut String, view: &SceneView, width: u32, height: u32, warnings: &mut Warnings) {
    let camera = view.camera();
    let m = camera.world_from_camera;
    let (x, y, z) = (
        DVec3::from(Vec3::from(m.matrix3.x_axis)),
        DVec3::from(Vec3::from(m.matrix3.y_axis)),
        DVec3::from(Vec3::from(m.matrix3.z_axis)),
    );
    let aspect = width as f64 / height as f64;
    let v = |d: DVec3| format!("<{}, {}, {}>", num64(d.x), num64(d.y), num64(d.z));
    let location = pov3(camera.position());
    let _ = match camera.projection {
        Projection::Perspective { yfov, .. } => {
            let t = (0.5 * yfov as f64).tan();
            writeln!(
                pov,
                "camera {{ perspective location {location} direction {} right {} up {} }}",
                v(-z),
                v(x * (2.0 * t * aspect)),
                v(y * (2.0 * t))
            )
        }
        Projection::Orthographic { xmag, ymag } => {
            warnings.add(
                "orthographic camera",
                "written as POV-Ray's orthographic camera; its pixels' rays match strahl's, but its shading has been seen to differ by a constant factor: not a verified reference",
            );
            writeln!(
                pov,
                "camera {{ orthographic location {location} direction {} right {} up {} }}",
                v(-z),
                v(x * (2.0 * xmag as f64)),
                v(y * (2.0 * ymag as f64))
            )
        }
    };
}
