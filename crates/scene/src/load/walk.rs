//! Walks the node hierarchy of one scene, depth first: world transforms
//! (parent × local, TRS or matrix, with the animated properties of the time
//! rendered), and what each node carries (meshes, with
//! EXT_mesh_gpu_instancing expanded into one draw per instance, cameras,
//! lights).
use std::collections::HashSet;

use glam::{Mat4, Quat, Vec3};
use gltf::json::Root;

use super::accessor::Buffers;
use super::animation::NodePose;
use super::instancing;
use super::warnings::Warnings;

/// A mesh to draw with a world matrix.
pub(crate) struct Draw {
    pub mesh: usize,
    pub world: Mat4,
    /// The node that draws it (its morph weights and skin).
    pub node: usize,
}

/// A node carrying something other than a mesh, with its world matrix.
pub(crate) struct Placed {
    pub node: usize,
    /// The camera or KHR light index.
    pub index: usize,
    pub world: Mat4,
}

#[derive(Default)]
pub(crate) struct Walk {
    pub draws: Vec<Draw>,
    pub cameras: Vec<Placed>,
    pub lights: Vec<Placed>,
    /// Every node's world matrix where the walk reached it (the first
    /// visit of a node with several parents); `None` for nodes outside the
    /// scene.
    pub worlds: Vec<Option<Mat4>>,
    /// Nodes visited, distinct meshes drawn, instances expanded.
    pub nodes: usize,
    pub meshes: usize,
    pub instances: usize,
}

/// A hierarchy that makes more node visits than this (a node shared by
/// many parents, nested) is refused rather than expanded without end.
const MAX_NODE_VISITS: usize = 10_000_000;

/// The local transform of a node: its matrix, else T·R·S. A rotation that
/// is not unit length is normalized (glTF requires unit quaternions).
pub(crate) fn local_matrix(node: &gltf::json::Node) -> Mat4 {
    if let Some(m) = node.matrix {
        return Mat4::from_cols_array(&m);
    }
    let t = node.translation.map_or(Vec3::ZERO, Vec3::from_array);
    let s = node.scale.map_or(Vec3::ONE, Vec3::from_array);
    let r = node.rotation.map_or(Quat::IDENTITY, |q| unit_quat(q.0));
    Mat4::from_scale_rotation_translation(s, r, t)
}

/// The local transform with the animated properties of `pose` in place of
/// the stored ones. glTF forbids animating a node given by a matrix; such
/// a matrix is decomposed into T·R·S first.
pub(crate) fn posed_local_matrix(node: &gltf::json::Node, pose: Option<&NodePose>) -> Mat4 {
    let Some(pose) = pose.filter(|p| p.translation.is_some() || p.rotation.is_some() || p.scale.is_some()) else {
        return local_matrix(node);
    };
    let (s, r, t) = match node.matrix {
        Some(m) => Mat4::from_cols_array(&m).to_scale_rotation_translation(),
        None => (
            node.scale.map_or(Vec3::ONE, Vec3::from_array),
            node.rotation.map_or(Quat::IDENTITY, |q| unit_quat(q.0)),
            node.translation.map_or(Vec3::ZERO, Vec3::from_array),
        ),
    };
    Mat4::from_scale_rotation_translation(
        pose.scale.unwrap_or(s),
        pose.rotation.unwrap_or(r),
        pose.translation.unwrap_or(t),
    )
}

/// `[x, y, z, w]` as a unit quaternion; a zero or non-finite one is the
/// identity.
pub(crate) fn unit_quat(q: [f32; 4]) -> Quat {
    let q = Quat::from_array(q);
    let len = q.length();
    if len.is_finite() && len > 0.0 { q / len } else { Quat::IDENTITY }
}

/// Walks scene `scene`; `poses` holds one pose per node of the file (or is
/// empty: nothing animated).
pub(crate) fn walk(
    root: &Root,
    scene: usize,
    buffers: &Buffers<'_>,
    poses: &[NodePose],
    warnings: &mut Warnings,
) -> Result<Walk, String> {
    let roots = &root.scenes.get(scene).ok_or_else(|| format!("scene {scene} does not exist"))?.nodes;
    let mut out = Walk { worlds: vec![None; root.nodes.len()], ..Walk::default() };
    let mut meshes = HashSet::new();
    // Explicit stack (a deep hierarchy must not overflow ours); `Leave`
    // marks the end of a node's subtree, so `on_path` holds its ancestors.
    enum Step {
        Enter(usize, Mat4),
        Leave(usize),
    }
    let mut on_path = vec![false; root.nodes.len()];
    let mut visited = vec![false; root.nodes.len()];
    let mut stack: Vec<Step> = roots.iter().rev().map(|n| Step::Enter(n.value(), Mat4::IDENTITY)).collect();
    let mut shared_warned = false;
    while let Some(step) = stack.pop() {
        let (index, parent) = match step {
            Step::Enter(index, parent) => (index, parent),
            Step::Leave(index) => {
                on_path[index] = false;
                continue;
            }
        };
        let node = root.nodes.get(index).ok_or_else(|| format!("node {index} does not exist"))?;
        if on_path[index] {
            return Err(format!("node {index}{} is its own ancestor (the node hierarchy has a cycle)", name_of(node)));
        }
        if visited[index] && !shared_warned {
            shared_warned = true;
            warnings.push(format!(
                "node {index}{} has more than one parent (glTF requires a tree); it is drawn once per parent",
                name_of(node)
            ));
        }
        visited[index] = true;
        out.nodes += 1;
        if out.nodes > MAX_NODE_VISITS {
            return Err(format!("the node hierarchy expands to more than {MAX_NODE_VISITS} node visits"));
        }
        let world = parent * posed_local_matrix(node, poses.get(index));
        if out.worlds[index].is_none() {
            out.worlds[index] = Some(world);
        }

        if let Some(mesh) = node.mesh {
            let mesh = mesh.value();
            meshes.insert(mesh);
            match instancing::instance_matrices(root, buffers, node, index)? {
                Some(instances) => {
                    out.instances += instances.len();
                    out.draws.extend(instances.into_iter().map(|m| Draw { mesh, world: world * m, node: index }));
                }
                None => out.draws.push(Draw { mesh, world, node: index }),
            }
        } else if instancing::has_instancing(node) {
            warnings.push(format!("node {index}{} has EXT_mesh_gpu_instancing but no mesh; ignored", name_of(node)));
        }
        if let Some(camera) = node.camera {
            out.cameras.push(Placed { node: index, index: camera.value(), world });
        }
        if let Some(light) = node.extensions.as_ref().and_then(|e| e.khr_lights_punctual.as_ref()) {
            out.lights.push(Placed { node: index, index: light.light.value(), world });
        }

        on_path[index] = true;
        stack.push(Step::Leave(index));
        if let Some(children) = &node.children {
            stack.extend(children.iter().rev().map(|c| Step::Enter(c.value(), world)));
        }
    }
    out.meshes = meshes.len();
    Ok(out)
}

/// " 'Name'" for messages, or "" for a node without a name.
pub(crate) fn name_of(node: &gltf::json::Node) -> String {
    node.name.as_deref().map_or(String::new(), |n| format!(" '{n}'"))
}
