//! Which draws are baked into world space and which become instances: a
//! glTF mesh drawn more than once (by several nodes, at any depth, or by
//! EXT_mesh_gpu_instancing) is held once in object space with one instance
//! per draw; a mesh drawn once is baked, so that a scene without reuse is
//! exactly what it was before instancing existed.
use super::walk::Draw;

pub(crate) struct Plan<'d> {
    /// Draws baked into the world-space triangles, in draw order.
    pub baked: Vec<&'d Draw>,
    /// glTF mesh index of each instanced mesh, in order of first draw.
    pub meshes: Vec<usize>,
    /// (index into `meshes`, draw) per instance, in draw order.
    pub instances: Vec<(u32, &'d Draw)>,
}

/// `mesh_count` is the file's number of meshes (every draw's mesh is
/// below it). A mesh for which `always_bake` is true is baked however often
/// it is drawn: meshes with a MASK or BLEND material, whose α test runs
/// only in the single-level (world-space) BVH for now.
pub(crate) fn plan(draws: &[Draw], mesh_count: usize, always_bake: impl Fn(usize) -> bool) -> Plan<'_> {
    let mut uses = vec![0usize; mesh_count];
    for d in draws {
        uses[d.mesh] += 1;
    }
    let mut slot = vec![u32::MAX; mesh_count];
    let mut out = Plan { baked: Vec::new(), meshes: Vec::new(), instances: Vec::new() };
    for d in draws {
        if uses[d.mesh] < 2 || always_bake(d.mesh) {
            out.baked.push(d);
            continue;
        }
        if slot[d.mesh] == u32::MAX {
            slot[d.mesh] = out.meshes.len() as u32;
            out.meshes.push(d.mesh);
        }
        out.instances.push((slot[d.mesh], d));
    }
    out
}
