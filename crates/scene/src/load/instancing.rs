//! EXT_mesh_gpu_instancing: a node's per-instance TRANSLATION, ROTATION and
//! SCALE accessors, as matrices that the node's world matrix multiplies
//! (world × T·R·S per instance). gltf does not know the extension, so it is
//! read from the node's raw extension JSON.
use glam::{Mat4, Vec3};
use serde_json::Value;

use super::accessor::{self, Buffers};
use super::walk::{name_of, unit_quat};
use gltf::json::Root;

const NAME: &str = "EXT_mesh_gpu_instancing";

pub(crate) fn has_instancing(node: &gltf::json::Node) -> bool {
    node.extensions.as_ref().is_some_and(|e| e.others.contains_key(NAME))
}

/// The instance matrices of `node`, or `None` when it has no instancing.
pub(crate) fn instance_matrices(
    root: &Root,
    buffers: &Buffers<'_>,
    node: &gltf::json::Node,
    index: usize,
) -> Result<Option<Vec<Mat4>>, String> {
    let Some(ext) = node.extensions.as_ref().and_then(|e| e.others.get(NAME)) else { return Ok(None) };
    let owner = format!("node {index}{} {NAME}", name_of(node));
    let attributes = ext
        .get("attributes")
        .and_then(Value::as_object)
        .ok_or_else(|| format!("{owner}: \"attributes\" must be an object"))?;
    let accessor_of = |key: &str| -> Result<Option<usize>, String> {
        match attributes.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_u64()
                .and_then(|i| usize::try_from(i).ok())
                .filter(|&i| i < root.accessors.len())
                .map(Some)
                .ok_or_else(|| format!("{owner}: {key} must be the index of an accessor, not {v}")),
        }
    };
    let (t, r, s) = (accessor_of("TRANSLATION")?, accessor_of("ROTATION")?, accessor_of("SCALE")?);
    let counts: Vec<usize> = [t, r, s].iter().flatten().map(|&a| accessor::count(root, a)).collect();
    let Some(&n) = counts.first() else {
        return Err(format!("{owner}: none of TRANSLATION, ROTATION, SCALE is given"));
    };
    if counts.iter().any(|&c| c != n) {
        return Err(format!("{owner}: TRANSLATION, ROTATION and SCALE have different counts {counts:?}"));
    }
    let translations = match t {
        Some(a) => accessor::read_vecs::<3>(root, buffers, a, &format!("{owner} TRANSLATION"))?,
        None => vec![[0.0; 3]; n],
    };
    let rotations = match r {
        // Float or normalized byte/short quaternions.
        Some(a) => accessor::read_vecs::<4>(root, buffers, a, &format!("{owner} ROTATION"))?,
        None => vec![[0.0, 0.0, 0.0, 1.0]; n],
    };
    let scales = match s {
        Some(a) => accessor::read_vecs::<3>(root, buffers, a, &format!("{owner} SCALE"))?,
        None => vec![[1.0; 3]; n],
    };
    Ok(Some(
        (0..n)
            .map(|i| {
                Mat4::from_scale_rotation_translation(
                    Vec3::from_array(scales[i]),
                    unit_quat(rotations[i]),
                    Vec3::from_array(translations[i]),
                )
            })
            .collect(),
    ))
}
