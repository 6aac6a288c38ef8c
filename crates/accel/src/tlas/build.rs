//! Building the top-level tree from instance boxes.
use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::ploc::{PlocBuilder, PlocSearchDistance, SortPrecision};

/// One node of the binary top-level tree (32 bytes): its box in world
/// space; `count > 0` for a leaf holding `items[first..first + count]`,
/// else an inner node with children `first` and `first + 1`.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct TlasNode {
    pub min: [f32; 3],
    pub count: u32,
    pub max: [f32; 3],
    pub first: u32,
}

/// A binary BVH over boxes; `items` holds the caller's box indices in
/// leaf order.
#[derive(Clone, Debug, Default)]
pub(crate) struct Tlas {
    pub nodes: Vec<TlasNode>,
    pub items: Vec<u32>,
    /// Nodes on the longest root-to-leaf path (the traversal stack needs
    /// one entry fewer).
    pub depth: usize,
}

impl Tlas {
    /// A tree over `boxes` (world space, `(min, max)`); boxes that are not
    /// finite, reach past ±`MAX_COORDINATE` or are empty (min > max) are
    /// left out, so no query meets them. Parallel on the current rayon pool.
    pub fn build(boxes: &[(Vec3, Vec3)]) -> Tlas {
        assert!(boxes.len() < u32::MAX as usize, "too many instances");
        let keep: Vec<u32> = (0..boxes.len() as u32)
            .filter(|&i| {
                let (lo, hi) = boxes[i as usize];
                let limit = Vec3::splat(crate::build::MAX_COORDINATE);
                lo.abs().cmple(limit).all() && hi.abs().cmple(limit).all() && lo.cmple(hi).all()
            })
            .collect();
        if keep.is_empty() {
            return Tlas::default();
        }
        let aabbs: Vec<Aabb> = keep
            .iter()
            .map(|&i| {
                let (lo, hi) = boxes[i as usize];
                Aabb::new(Vec3A::from(lo), Vec3A::from(hi))
            })
            .collect();
        // The fastest PLOC preset: a top level is rebuilt whenever an
        // instance moves, and its leaves are whole meshes, so a slightly
        // worse tree costs little.
        let indices: Vec<u32> = (0..aabbs.len() as u32).collect();
        let bvh2 = PlocBuilder::with_capacity(aabbs.len()).build(
            PlocSearchDistance::VeryLow,
            &aabbs,
            indices,
            SortPrecision::U64,
            0,
        );
        let nodes: Vec<TlasNode> = bvh2
            .nodes
            .iter()
            .map(|n| TlasNode {
                min: n.aabb().min.to_array(),
                count: n.prim_count,
                max: n.aabb().max.to_array(),
                first: n.first_index,
            })
            .collect();
        let items = bvh2.primitive_indices.iter().map(|&p| keep[p as usize]).collect();
        let depth = depth(&nodes);
        Tlas { nodes, items, depth }
    }

    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<TlasNode>() + self.items.len() * size_of::<u32>()
    }
}

/// Longest root-to-leaf path in nodes, without recursion.
fn depth(nodes: &[TlasNode]) -> usize {
    if nodes.is_empty() {
        return 0;
    }
    let mut max = 0;
    let mut todo = vec![(0usize, 1usize)];
    while let Some((i, d)) = todo.pop() {
        max = max.max(d);
        let n = &nodes[i];
        if n.count == 0 {
            todo.push((n.first as usize, d + 1));
            todo.push((n.first as usize + 1, d + 1));
        }
    }
    max
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_finite_box_is_in_exactly_one_leaf() {
        let mut rng = fastrand::Rng::with_seed(3);
        for n in [1usize, 2, 3, 17, 1000] {
            let mut boxes: Vec<(Vec3, Vec3)> = (0..n)
                .map(|_| {
                    let c = Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 100.0;
                    (c, c + Vec3::splat(rng.f32()))
                })
                .collect();
            boxes.push((Vec3::NAN, Vec3::ZERO));
            boxes.push((Vec3::ONE, Vec3::ZERO));
            let t = Tlas::build(&boxes);
            let mut items = t.items.clone();
            items.sort_unstable();
            assert_eq!(items, (0..n as u32).collect::<Vec<_>>());
            assert!(t.depth >= 1);
        }
        assert!(Tlas::build(&[]).nodes.is_empty());
    }
}
