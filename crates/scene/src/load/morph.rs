//! Morph targets (contract: Input): a primitive's POSITION and NORMAL
//! deltas (TANGENT is not used: strahl has no normal maps), added with the
//! draw's weights: the node's animated weights at the time rendered, else
//! the node's `weights`, else the mesh's, else 0.
use glam::Vec3;
use gltf::json::Root;

use super::accessor::{self, Buffers};

/// One morph target of a primitive, in the mesh's local space.
#[derive(Clone, Debug, Default)]
pub(crate) struct MorphTarget {
    pub positions: Option<Vec<Vec3>>,
    pub normals: Option<Vec<Vec3>>,
}

/// Reads the targets of `prim` (sparse accessors included); every delta
/// array has the primitive's `n` vertices.
pub(crate) fn read_targets(
    root: &Root,
    buffers: &Buffers<'_>,
    prim: &gltf::json::mesh::Primitive,
    n: usize,
    what: &str,
) -> Result<Vec<MorphTarget>, String> {
    let Some(targets) = &prim.targets else { return Ok(Vec::new()) };
    let read = |a: Option<&gltf::json::Index<gltf::json::Accessor>>, name: &str| -> Result<Option<Vec<Vec3>>, String> {
        let Some(a) = a else { return Ok(None) };
        let v: Vec<Vec3> =
            accessor::read_vecs::<3>(root, buffers, a.value(), name)?.into_iter().map(Vec3::from_array).collect();
        if v.len() != n {
            return Err(format!("{name} has {} elements but POSITION has {n}", v.len()));
        }
        Ok(Some(v))
    };
    targets
        .iter()
        .enumerate()
        .map(|(k, t)| {
            Ok(MorphTarget {
                positions: read(t.positions.as_ref(), &format!("{what} morph target {k} POSITION"))?,
                normals: read(t.normals.as_ref(), &format!("{what} morph target {k} NORMAL"))?,
            })
        })
        .collect()
}

/// The weights a draw of `mesh` by `node` uses: `animated` (the node's
/// weights at the time rendered), else the node's, else the mesh's, else
/// none (all 0).
pub(crate) fn draw_weights<'a>(
    animated: Option<&'a [f32]>,
    node: &'a gltf::json::Node,
    mesh: &'a gltf::json::Mesh,
) -> &'a [f32] {
    animated.or(node.weights.as_deref()).or(mesh.weights.as_deref()).unwrap_or(&[])
}

/// The largest morph weight magnitude used; a weight beyond it is clamped
/// (warning). glTF puts no bound on weights, but past this a target
/// moves vertices a thousand times its own deltas: a broken file, not a
/// pose.
pub const MAX_MORPH_WEIGHT: f32 = 1000.0;

/// `weights`, checked: a NaN or infinite weight (JSON beyond f32, such as
/// `1e39`) is taken as 0, and one beyond ±[`MAX_MORPH_WEIGHT`] is clamped
/// to it; each is one warning naming `owner` and the weight.
pub(crate) fn checked_weights(weights: &[f32], owner: &str, warnings: &mut super::warnings::Warnings) -> Vec<f32> {
    weights
        .iter()
        .enumerate()
        .map(|(k, &w)| {
            if !w.is_finite() {
                warnings.push(format!(
                    "{owner}: morph weight {k} is {w}, not a finite number (beyond f32's range); taken as 0"
                ));
                0.0
            } else if w.abs() > MAX_MORPH_WEIGHT {
                let c = w.clamp(-MAX_MORPH_WEIGHT, MAX_MORPH_WEIGHT);
                warnings.push(format!("{owner}: morph weight {k} is {w:e}; clamped to {c}"));
                c
            } else {
                w
            }
        })
        .collect()
}

/// `base + Σ w_k · delta_k` for positions (or normals) of every vertex;
/// targets without the attribute, and weights past the given ones, add
/// nothing.
pub(crate) fn blend(base: &[Vec3], targets: &[MorphTarget], weights: &[f32], normals: bool) -> Vec<Vec3> {
    let mut out = base.to_vec();
    for (target, &w) in targets.iter().zip(weights) {
        let delta = if normals { &target.normals } else { &target.positions };
        if let Some(delta) = delta
            && w != 0.0
        {
            for (o, d) in out.iter_mut().zip(delta) {
                *o += w * *d;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deltas_add_with_their_weights() {
        let base = [Vec3::ZERO, Vec3::X];
        let targets = [
            MorphTarget { positions: Some(vec![Vec3::Y, Vec3::Y]), normals: None },
            MorphTarget { positions: Some(vec![Vec3::Z, Vec3::ZERO]), normals: Some(vec![Vec3::X, Vec3::X]) },
        ];
        let p = blend(&base, &targets, &[0.5, 2.0], false);
        assert_eq!(p, vec![Vec3::new(0.0, 0.5, 2.0), Vec3::new(1.0, 0.5, 0.0)]);
        // Missing weights are 0; a target without NORMAL leaves normals be.
        assert_eq!(blend(&base, &targets, &[1.0], false), vec![Vec3::Y, Vec3::new(1.0, 1.0, 0.0)]);
        assert_eq!(blend(&[Vec3::Z, Vec3::Z], &targets, &[1.0, 0.5], true), vec![Vec3::new(0.5, 0.0, 1.0); 2]);
    }
}
