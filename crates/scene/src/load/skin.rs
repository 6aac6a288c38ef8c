//! Skins (contract: Input): linear blend skinning as the glTF spec says.
//! Joint matrix j = world(joint j) · inverseBindMatrix j (identity when the
//! skin has none), with the joints' world transforms at the time rendered.
//! A vertex with joints J and weights W (JOINTS_0/WEIGHTS_0, and
//! JOINTS_1/WEIGHTS_1 where present) goes through M = Σ W_i · joint
//! matrix J_i; its normal through the inverse-transpose of M. The result is
//! in world space: the skinned mesh's own node transform is not applied.
use glam::{Mat3A, Mat4, Vec3};
use gltf::json::Root;
use gltf::json::mesh::Semantic;
use gltf::json::validation::Checked;

use super::accessor::{self, Buffers};
use super::animation::NodePose;
use super::walk::posed_local_matrix;

/// Up to eight joint influences per vertex (two sets of four).
#[derive(Clone, Debug, Default)]
pub(crate) struct Influences {
    /// Per vertex: joint indices into the skin's `joints` and their weights.
    pub joints: Vec<[u16; 8]>,
    pub weights: Vec<[f32; 8]>,
}

/// Reads JOINTS_0/WEIGHTS_0 (and set 1) of a primitive with `n` vertices;
/// `None` when it has no JOINTS_0 or WEIGHTS_0.
pub(crate) fn read_influences(
    root: &Root,
    buffers: &Buffers<'_>,
    prim: &gltf::json::mesh::Primitive,
    n: usize,
    what: &str,
) -> Result<Option<Influences>, String> {
    let attribute = |s: Semantic| prim.attributes.get(&Checked::Valid(s)).map(|a| a.value());
    let mut out = Influences { joints: vec![[0; 8]; n], weights: vec![[0.0; 8]; n] };
    let mut any = false;
    for set in 0..2u32 {
        let (Some(j), Some(w)) = (attribute(Semantic::Joints(set)), attribute(Semantic::Weights(set))) else {
            continue;
        };
        let joints = accessor::read_vecs::<4>(root, buffers, j, &format!("{what} JOINTS_{set}"))?;
        let weights = accessor::read_vecs::<4>(root, buffers, w, &format!("{what} WEIGHTS_{set}"))?;
        if joints.len() != n || weights.len() != n {
            return Err(format!(
                "{what}: JOINTS_{set} and WEIGHTS_{set} have {} and {} elements but POSITION has {n}",
                joints.len(),
                weights.len()
            ));
        }
        let base = 4 * set as usize;
        for v in 0..n {
            for k in 0..4 {
                let joint = joints[v][k];
                if !(joint >= 0.0 && joint <= u16::MAX as f32 && joint.fract() == 0.0) {
                    return Err(format!("{what}: JOINTS_{set} holds {joint}, not a joint index"));
                }
                out.joints[v][base + k] = joint as u16;
                out.weights[v][base + k] = weights[v][k];
            }
        }
        any = true;
    }
    Ok(any.then_some(out))
}

/// The joint matrices of skin `index` at the time rendered. `worlds` holds
/// the walk's world matrix of every node it reached; a joint outside the
/// rendered scene gets its world matrix from its parents.
pub(crate) fn joint_matrices(
    root: &Root,
    buffers: &Buffers<'_>,
    index: usize,
    worlds: &[Option<Mat4>],
    poses: &[NodePose],
) -> Result<Vec<Mat4>, String> {
    let skin = root.skins.get(index).ok_or_else(|| format!("skin {index} does not exist"))?;
    let what = match &skin.name {
        Some(n) => format!("skin {index} '{n}'"),
        None => format!("skin {index}"),
    };
    if skin.joints.is_empty() {
        return Err(format!("{what} has no joints"));
    }
    let inverse_binds = match skin.inverse_bind_matrices {
        Some(a) => {
            let m = accessor::read_mat4s(root, buffers, a.value(), &format!("{what} inverseBindMatrices"))?;
            if m.len() < skin.joints.len() {
                return Err(format!("{what}: {} inverseBindMatrices for {} joints", m.len(), skin.joints.len()));
            }
            m.iter().map(Mat4::from_cols_array).collect()
        }
        None => vec![Mat4::IDENTITY; skin.joints.len()],
    };
    let mut parents: Option<Vec<Option<usize>>> = None;
    skin.joints
        .iter()
        .zip(inverse_binds)
        .map(|(joint, inverse_bind)| {
            let j = joint.value();
            if j >= root.nodes.len() {
                return Err(format!("{what}: joint node {j} does not exist, the file has {}", root.nodes.len()));
            }
            let world = match worlds.get(j).copied().flatten() {
                Some(w) => w,
                None => world_from_parents(root, j, poses, parents.get_or_insert_with(|| parent_table(root))),
            };
            Ok(world * inverse_bind)
        })
        .collect()
}

fn parent_table(root: &Root) -> Vec<Option<usize>> {
    let mut parents = vec![None; root.nodes.len()];
    for (p, node) in root.nodes.iter().enumerate() {
        for c in node.children.iter().flatten() {
            if let Some(slot) = parents.get_mut(c.value()) {
                slot.get_or_insert(p);
            }
        }
    }
    parents
}

/// World matrix of node `j` from its chain of parents (at most one step
/// per node: a cycle ends the chain).
fn world_from_parents(root: &Root, j: usize, poses: &[NodePose], parents: &[Option<usize>]) -> Mat4 {
    let mut world = Mat4::IDENTITY;
    let mut node = Some(j);
    for _ in 0..root.nodes.len() {
        let Some(n) = node else { break };
        world = posed_local_matrix(&root.nodes[n], poses.get(n)) * world;
        node = parents[n];
    }
    world
}

/// What skinning found worth one warning.
#[derive(Default)]
pub(crate) struct SkinFindings {
    /// Vertices whose weights sum to 0 (placed by the node's world matrix).
    pub unweighted: usize,
}

/// Skins `positions` and `normals` (mesh space) into world space. Weights
/// are divided by their sum (quantized weights rarely sum to exactly 1); a
/// vertex whose weights sum to 0 is placed by `node_world`. A joint index
/// past the skin's joints is an error.
pub(crate) fn apply(
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    influences: &Influences,
    matrices: &[Mat4],
    node_world: Mat4,
    findings: &mut SkinFindings,
    what: &str,
) -> Result<(Vec<Vec3>, Option<Vec<Vec3>>), String> {
    let mut out_p = Vec::with_capacity(positions.len());
    let mut out_n = normals.map(|n| Vec::with_capacity(n.len()));
    for (v, p) in positions.iter().enumerate() {
        let (joints, weights) = (&influences.joints[v], &influences.weights[v]);
        let sum: f32 = weights.iter().sum();
        let m = if sum > 0.0 && sum.is_finite() {
            let mut m = Mat4::ZERO;
            for (&j, &w) in joints.iter().zip(weights) {
                if w == 0.0 {
                    continue;
                }
                let joint = matrices.get(j as usize).ok_or_else(|| {
                    format!("{what}: vertex {v} uses joint {j}, but the skin has {} joints", matrices.len())
                })?;
                m += *joint * (w / sum);
            }
            m
        } else {
            findings.unweighted += 1;
            node_world
        };
        out_p.push(m.transform_point3(*p));
        if let (Some(out), Some(n)) = (out_n.as_mut(), normals) {
            out.push(normal_through(m, n[v]));
        }
    }
    Ok((out_p, out_n))
}

/// Positions and normals through one matrix (a skinned mesh's primitive
/// without joints: its node's world matrix).
pub(crate) fn rigid(positions: &[Vec3], normals: Option<&[Vec3]>, m: Mat4) -> (Vec<Vec3>, Option<Vec<Vec3>>) {
    (
        positions.iter().map(|p| m.transform_point3(*p)).collect(),
        normals.map(|n| n.iter().map(|n| normal_through(m, *n)).collect()),
    )
}

/// `n` through the inverse-transpose of `m`'s linear part, normalized; NaN
/// where `m` is singular (the geometry then shades that corner flat).
fn normal_through(m: Mat4, n: Vec3) -> Vec3 {
    let linear = Mat3A::from_mat4(m);
    let det = linear.determinant();
    if !(det.is_finite() && det != 0.0) {
        return Vec3::NAN;
    }
    let w = linear.inverse().transpose() * n;
    let len = w.length();
    if len > 0.0 && len.is_finite() { w / len } else { Vec3::NAN }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blended_matrix_moves_points_and_turns_normals() {
        let influences = Influences {
            joints: vec![[0, 1, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0, 0, 0]],
            weights: vec![[0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]],
        };
        let matrices = [Mat4::from_translation(Vec3::X), Mat4::from_scale(Vec3::new(1.0, 2.0, 1.0))];
        let mut findings = SkinFindings::default();
        let (p, n) = apply(
            &[Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)],
            Some(&[Vec3::new(1.0, 1.0, 0.0).normalize(); 2]),
            &influences,
            &matrices,
            Mat4::IDENTITY,
            &mut findings,
            "t",
        )
        .unwrap();
        // Vertex 0: ½(T·p) + ½(S·p) = ½(1, 1, 0) + ½(0, 2, 0).
        assert!((p[0] - Vec3::new(0.5, 1.5, 0.0)).length() < 1e-6);
        // Vertex 1: weight 2 alone is normalized to 1: S·p.
        assert!((p[1] - Vec3::new(0.0, 2.0, 0.0)).length() < 1e-6);
        // Normal under S = diag(1, 2, 1): inverse-transpose diag(1, ½, 1).
        let n = n.unwrap();
        assert!((n[1] - Vec3::new(1.0, 0.5, 0.0).normalize()).length() < 1e-6);
        assert_eq!(findings.unweighted, 0);
        // A joint past the skin's is an error.
        let bad = Influences {
            joints: vec![[5, 0, 0, 0, 0, 0, 0, 0]],
            weights: vec![[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]],
        };
        assert!(apply(&[Vec3::ZERO], None, &bad, &matrices, Mat4::IDENTITY, &mut findings, "t").is_err());
    }
}
