//! Cameras placed by nodes → [`Camera`]s, the choice of the active one, and
//! the automatic camera of a scene without any.
use glam::{Affine3A, Vec3};
use gltf::json::Root;
use gltf::json::camera::Type;
use gltf::json::validation::Checked;

use super::walk::Placed;
use super::warnings::Warnings;
use crate::{Camera, CameraSelect, Projection};

/// The vertical field of view of the automatic camera.
pub const AUTOMATIC_YFOV_DEGREES: f32 = 40.0;

/// A mapped camera and the two names it can be selected by.
pub(crate) struct NamedCamera {
    pub camera: Camera,
    pub camera_name: Option<String>,
    pub node_name: Option<String>,
}

pub(crate) fn map_all(root: &Root, placed: &[Placed], warnings: &mut Warnings) -> Result<Vec<NamedCamera>, String> {
    placed.iter().map(|p| map_camera(root, p, warnings)).collect()
}

/// One camera node: its projection checked (yfov in (0, π), aspectRatio
/// > 0, xmag and ymag non-zero) and its node's world transform.
fn map_camera(root: &Root, p: &Placed, warnings: &mut Warnings) -> Result<NamedCamera, String> {
    let cam = root.cameras.get(p.index).ok_or_else(|| format!("node {}: camera {} does not exist", p.node, p.index))?;
    let node_name = root.nodes.get(p.node).and_then(|n| n.name.clone());
    let name = cam.name.clone().or_else(|| node_name.clone()).unwrap_or_default();
    let owner = if name.is_empty() { format!("camera {}", p.index) } else { format!("camera {} '{name}'", p.index) };
    let projection = match cam.type_ {
        Checked::Valid(Type::Perspective) => {
            let pp =
                cam.perspective.as_ref().ok_or_else(|| format!("{owner}: type perspective without \"perspective\""))?;
            if !(pp.yfov.is_finite() && pp.yfov > 0.0 && pp.yfov < std::f32::consts::PI) {
                return Err(format!("{owner}: yfov must be in (0, pi) radians, got {}", pp.yfov));
            }
            if let Some(a) = pp.aspect_ratio
                && !(a.is_finite() && a > 0.0)
            {
                return Err(format!("{owner}: aspectRatio must be > 0, got {a}"));
            }
            Projection::Perspective { yfov: pp.yfov, aspect_ratio: pp.aspect_ratio }
        }
        Checked::Valid(Type::Orthographic) => {
            let o = cam
                .orthographic
                .as_ref()
                .ok_or_else(|| format!("{owner}: type orthographic without \"orthographic\""))?;
            if !(o.xmag.is_finite() && o.ymag.is_finite() && o.xmag != 0.0 && o.ymag != 0.0) {
                return Err(format!(
                    "{owner}: xmag and ymag must be finite and non-zero, got {} and {}",
                    o.xmag, o.ymag
                ));
            }
            if o.xmag < 0.0 || o.ymag < 0.0 {
                warnings.push(format!("{owner}: negative xmag/ymag taken as their absolute values"));
            }
            Projection::Orthographic { xmag: o.xmag.abs(), ymag: o.ymag.abs() }
        }
        Checked::Invalid => return Err(format!("{owner}: unknown camera type")),
    };
    let world_from_camera = Affine3A::from_mat4(p.world);
    if !world_from_camera.is_finite() || world_from_camera.matrix3.determinant() == 0.0 {
        return Err(format!("{owner}: its node's world matrix is singular or not finite"));
    }
    Ok(NamedCamera {
        camera: Camera { name, world_from_camera, projection, automatic: false },
        camera_name: cam.name.clone(),
        node_name,
    })
}

/// The camera to render from: by index into the scene's cameras (depth
/// first), by camera or node name, or the first.
pub(crate) fn select(cameras: &[NamedCamera], select: Option<&CameraSelect>) -> Result<usize, String> {
    match select {
        None => Ok(0),
        Some(CameraSelect::Index(i)) if *i < cameras.len() => Ok(*i),
        Some(CameraSelect::Index(i)) => {
            Err(format!("camera {i} does not exist: the scene has {} camera(s), numbered from 0", cameras.len()))
        }
        Some(CameraSelect::Name(name)) => cameras
            .iter()
            .position(|c| {
                c.camera_name.as_deref() == Some(name.as_str()) || c.node_name.as_deref() == Some(name.as_str())
            })
            .ok_or_else(|| {
                let names: Vec<String> =
                    cameras.iter().filter(|c| !c.camera.automatic).map(|c| format!("'{}'", c.camera.name)).collect();
                if names.is_empty() {
                    format!("no camera is named '{name}': the scene has no cameras")
                } else {
                    format!("no camera is named '{name}'; the scene's cameras are {}", names.join(", "))
                }
            }),
    }
}

/// The automatic camera: perspective, yfov 40°, looking down −Z from the
/// +Z side at the center of `bounds`, far enough that the bounding sphere
/// fits the image height (and its width for images at least as wide as
/// tall). A scene without geometry gets the unit sphere at the origin.
#[must_use]
pub fn automatic_camera(bounds: Option<(Vec3, Vec3)>) -> Camera {
    let (center, radius) = match bounds {
        Some((lo, hi)) => ((lo + hi) * 0.5, ((hi - lo) * 0.5).length()),
        None => (Vec3::ZERO, 1.0),
    };
    let radius = if radius.is_finite() && radius > 0.0 { radius } else { 1.0 };
    let yfov = AUTOMATIC_YFOV_DEGREES.to_radians();
    let distance = radius / (yfov * 0.5).sin();
    Camera {
        name: "automatic".into(),
        world_from_camera: Affine3A::from_translation(center + Vec3::new(0.0, 0.0, distance)),
        projection: Projection::Perspective { yfov, aspect_ratio: None },
        automatic: true,
    }
}
