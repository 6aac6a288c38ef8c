//! Poses draws before geometry assembly: a draw whose node gives its mesh
//! non-zero morph weights, or a skin, gets its own posed copy of the mesh
//! (draws that pose a mesh the same way share one copy). A skinned copy is
//! in world space already, so its draw is placed with the identity matrix.
use std::collections::HashMap;

use glam::Mat4;
use gltf::json::Root;

use super::accessor::Buffers;
use super::animation::NodePose;
use super::morph;
use super::primitive::Primitive;
use super::skin::{self, SkinFindings};
use super::walk::{Draw, name_of};
use super::warnings::Warnings;

/// Redirects every draw that needs posing to a posed copy appended to
/// `meshes`. `worlds` and `poses` are the walk's node world matrices and
/// the animated properties at the time rendered.
pub(crate) fn pose_draws(
    root: &Root,
    buffers: &Buffers<'_>,
    draws: &mut [Draw],
    meshes: &mut Vec<Vec<Primitive>>,
    worlds: &[Option<Mat4>],
    poses: &[NodePose],
    warnings: &mut Warnings,
) -> Result<(), String> {
    // (mesh, the skinned node, weight bits) → the posed copy.
    let mut posed: HashMap<(usize, Option<usize>, Vec<u32>), usize> = HashMap::new();
    let mut joint_matrices: HashMap<usize, Vec<Mat4>> = HashMap::new();
    let mut findings = SkinFindings::default();
    let mut unskinned_primitives = 0usize;
    for d in draws.iter_mut() {
        let (Some(node), Some(mesh)) = (root.nodes.get(d.node), root.meshes.get(d.mesh)) else { continue };
        let prims = &meshes[d.mesh];
        let weights: Vec<f32> = if prims.iter().any(|p| !p.targets.is_empty()) {
            let animated = poses.get(d.node).and_then(|p| p.weights.as_deref());
            let w = morph::draw_weights(animated, node, mesh);
            // No weights at all is the glTF default (all 0), not a mismatch.
            if let Some(p) = prims.iter().find(|p| !w.is_empty() && !p.targets.is_empty() && p.targets.len() != w.len())
            {
                warnings.push(format!(
                    "node {}{} gives {} morph weight(s) for {} target(s); missing weights are 0, extra ones unused",
                    d.node,
                    name_of(node),
                    w.len(),
                    p.targets.len()
                ));
            }
            morph::checked_weights(w, &format!("node {}{}", d.node, name_of(node)), warnings)
        } else {
            Vec::new()
        };
        let morphing = weights.iter().any(|&w| w != 0.0);
        let skin = node.skin.map(|s| s.value());
        if !morphing && skin.is_none() {
            continue;
        }
        let key = (d.mesh, skin.map(|_| d.node), weights.iter().map(|w| w.to_bits()).collect());
        let node_world = d.world;
        if skin.is_some() {
            d.world = Mat4::IDENTITY;
        }
        if let Some(&copy) = posed.get(&key) {
            d.mesh = copy;
            continue;
        }
        let matrices = match skin {
            Some(s) => Some(match joint_matrices.get(&s) {
                Some(m) => m.clone(),
                None => {
                    let m = skin::joint_matrices(root, buffers, s, worlds, poses)?;
                    joint_matrices.insert(s, m.clone());
                    m
                }
            }),
            None => None,
        };
        let mut copy = Vec::with_capacity(prims.len());
        for (k, prim) in prims.iter().enumerate() {
            let mut p = prim.clone();
            if morphing && !p.targets.is_empty() {
                p.positions = morph::blend(&prim.positions, &prim.targets, &weights, false);
                p.normals = prim.normals.as_ref().map(|n| morph::blend(n, &prim.targets, &weights, true));
                let overflowed =
                    p.positions.iter().zip(&prim.positions).filter(|(m, b)| b.is_finite() && !m.is_finite()).count();
                if overflowed > 0 {
                    warnings.push(format!(
                        "node {}{} mesh {} primitive {k}: its morph weights move {overflowed} vertex position(s) beyond the range of f32; triangles using them are kept but cannot be hit",
                        d.node,
                        name_of(node),
                        d.mesh
                    ));
                }
            }
            if let Some(matrices) = &matrices {
                let what = format!("node {}{} mesh {} primitive {k}", d.node, name_of(node), d.mesh);
                let (positions, normals) = match &p.influences {
                    Some(influences) => skin::apply(
                        &p.positions,
                        p.normals.as_deref(),
                        influences,
                        matrices,
                        node_world,
                        &mut findings,
                        &what,
                    )?,
                    None => {
                        unskinned_primitives += 1;
                        skin::rigid(&p.positions, p.normals.as_deref(), node_world)
                    }
                };
                p.positions = positions;
                p.normals = normals;
            }
            copy.push(p);
        }
        meshes.push(copy);
        let index = meshes.len() - 1;
        posed.insert(key, index);
        d.mesh = index;
    }
    if findings.unweighted > 0 {
        warnings.push(format!(
            "{} skinned vertex(es) have joint weights that sum to 0; they are placed by their node's transform",
            findings.unweighted
        ));
    }
    if unskinned_primitives > 0 {
        warnings.push(format!(
            "{unskinned_primitives} primitive(s) of skinned meshes have no JOINTS_0/WEIGHTS_0; drawn with their node's transform"
        ));
    }
    Ok(())
}
