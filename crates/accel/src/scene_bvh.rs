//! The whole scene's acceleration structure: the world-space [`Bvh`] of
//! the baked triangles, one bottom-level [`Bvh`] per instanced mesh (in
//! its object space) and the top-level tree over the instances.
use glam::{Affine3A, Vec3};
use rayon::prelude::*;

use crate::tlas::{BoxRay, Tlas};
use crate::{Bvh, Hit, Ray};

/// One draw of an instanced mesh: which mesh (an index into the meshes
/// given to [`SceneBvh::build`]) and where (object space → world space).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    pub mesh: u32,
    pub object_to_world: Affine3A,
}

/// A closest hit through both levels: `instance` is `None` for a baked
/// (world-space) triangle, else the index of the [`Placement`]; then
/// `hit.triangle` indexes that instance's mesh. `hit.t` is in multiples
/// of the world ray's direction either way, and `u`, `v` weigh the
/// triangle's corners as given (object space for an instance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneHit {
    pub instance: Option<u32>,
    pub hit: Hit,
}

/// What a query needs per instance: 48 + 4 bytes.
#[derive(Clone, Copy, Debug)]
struct Placed {
    world_to_object: Affine3A,
    mesh: u32,
}

/// The baked world-space triangles and the instanced meshes, queried as
/// one scene. Build once; [`SceneBvh::place_instances`] moves instances
/// by rebuilding only the top level. `Send + Sync`; queries take `&self`
/// and allocate nothing.
///
/// Rays are carried into an instance's object space by its inverse
/// matrix, direction not renormalized, so `t` stays in world units. The
/// bottom level then runs the same watertight test as the world level
/// (two-sided, so mirrored instances need no special case here).
pub struct SceneBvh {
    world: Bvh,
    meshes: Vec<Bvh>,
    /// Object-space bounds of each mesh's hittable triangles (`None`:
    /// nothing can be hit).
    mesh_bounds: Vec<Option<(Vec3, Vec3)>>,
    instances: Vec<Placed>,
    tlas: Tlas,
}

impl std::fmt::Debug for SceneBvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneBvh")
            .field("world", &self.world)
            .field("meshes", &self.meshes.len())
            .field("instances", &self.instances.len())
            .finish()
    }
}

/// Finite-corner bounds of a triangle list.
fn bounds(tris: &[[Vec3; 3]]) -> Option<(Vec3, Vec3)> {
    let (lo, hi) = tris
        .par_iter()
        .filter(|t| crate::build::is_valid(t))
        .fold(
            || (Vec3::INFINITY, Vec3::NEG_INFINITY),
            |(lo, hi), t| (lo.min(t[0]).min(t[1]).min(t[2]), hi.max(t[0]).max(t[1]).max(t[2])),
        )
        .reduce(|| (Vec3::INFINITY, Vec3::NEG_INFINITY), |a, b| (a.0.min(b.0), a.1.max(b.1)));
    lo.cmple(hi).all().then_some((lo, hi))
}

/// The world box of an object box under `m`, padded for the rounding of
/// the corner transform and of the ray's transform into object space
/// (a hit found in object space must lie inside the box the world ray
/// is tested against).
fn world_box(m: &Affine3A, (lo, hi): (Vec3, Vec3)) -> (Vec3, Vec3) {
    let mut wlo = Vec3::INFINITY;
    let mut whi = Vec3::NEG_INFINITY;
    let mut mag = 0.0f32;
    for k in 0..8 {
        let c = Vec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        );
        let w = m.transform_point3(c);
        wlo = wlo.min(w);
        whi = whi.max(w);
        let abs = glam::Mat3A::from_cols(m.matrix3.x_axis.abs(), m.matrix3.y_axis.abs(), m.matrix3.z_axis.abs());
        mag = mag.max((abs * glam::Vec3A::from(c.abs()) + m.translation.abs()).max_element());
    }
    let pad = Vec3::splat(mag * (64.0 * f32::EPSILON)) + (whi - wlo) * 1e-6;
    (wlo - pad, whi + pad)
}

/// `object_to_world`'s inverse when it is finite and invertible.
fn inverse(m: &Affine3A) -> Option<Affine3A> {
    let det = m.matrix3.determinant();
    if !(det.is_finite() && det != 0.0 && m.translation.is_finite()) {
        return None;
    }
    let inv = m.inverse();
    (inv.matrix3.is_finite() && inv.translation.is_finite()).then_some(inv)
}

impl SceneBvh {
    /// Builds the world level over `world` (world-space triangles, as
    /// [`Bvh::build`]), one bottom level per entry of `meshes` (object
    /// space), all in parallel, and the top level over `instances`.
    /// Instances whose matrix is not finite or not invertible are never
    /// hit (as their triangles, baked, would be degenerate).
    ///
    /// # Panics
    /// When an instance names a mesh that `meshes` does not have.
    pub fn build(world: &[[Vec3; 3]], meshes: &[&[[Vec3; 3]]], instances: &[Placement]) -> SceneBvh {
        SceneBvh::build_flagged(world, &[], meshes, instances)
    }

    /// [`SceneBvh::build`] with `world_non_opaque` flagging world-space
    /// triangles for the filtered queries (as [`Bvh::build_flagged`]; empty:
    /// none). Instanced meshes are never flagged: the filtered queries
    /// treat every instance hit as opaque.
    pub fn build_flagged(
        world: &[[Vec3; 3]],
        world_non_opaque: &[bool],
        meshes: &[&[[Vec3; 3]]],
        instances: &[Placement],
    ) -> SceneBvh {
        let (world, (meshes, mesh_bounds)) = rayon::join(
            || Bvh::build_flagged(world, crate::BuildQuality::default(), world_non_opaque),
            || meshes.par_iter().map(|m| (Bvh::build(m), bounds(m))).unzip(),
        );
        let mut bvh = SceneBvh { world, meshes, mesh_bounds, instances: Vec::new(), tlas: Tlas::default() };
        bvh.place_instances(instances);
        bvh
    }

    /// Replaces every instance's placement (as for a new frame of an
    /// animation) and rebuilds the top level only; the bottom levels are
    /// kept.
    ///
    /// # Panics
    /// When an instance names a mesh this BVH was not built with.
    pub fn place_instances(&mut self, instances: &[Placement]) {
        let n = self.meshes.len();
        if let Some(bad) = instances.iter().find(|p| p.mesh as usize >= n) {
            panic!("instance names mesh {}, but the BVH has {n} meshes", bad.mesh);
        }
        let (placed, boxes): (Vec<Placed>, Vec<(Vec3, Vec3)>) = instances
            .par_iter()
            .map(|p| {
                let empty = (Vec3::INFINITY, Vec3::NEG_INFINITY);
                let inv = inverse(&p.object_to_world);
                let bounds = self.mesh_bounds[p.mesh as usize];
                let b = match (inv, bounds) {
                    (Some(_), Some(b)) => world_box(&p.object_to_world, b),
                    _ => empty,
                };
                (Placed { world_to_object: inv.unwrap_or(Affine3A::ZERO), mesh: p.mesh }, b)
            })
            .unzip();
        self.instances = placed;
        self.tlas = Tlas::build(&boxes);
    }

    /// The world-space level alone (the baked triangles): the single-level
    /// fast path for a scene without instances.
    pub fn world(&self) -> &Bvh {
        &self.world
    }

    /// Whether any instance was placed (else every query is the world
    /// level's).
    pub fn has_instances(&self) -> bool {
        !self.tlas.nodes.is_empty()
    }

    /// Instances placed (hittable or not).
    pub fn instance_count(&self) -> usize {
        self.instances.len()
    }

    /// Bytes held: every level's nodes and triangles, the instances and
    /// the top-level tree.
    pub fn memory_bytes(&self) -> usize {
        self.world.memory_bytes()
            + self.meshes.iter().map(Bvh::memory_bytes).sum::<usize>()
            + self.instances.len() * size_of::<Placed>()
            + self.tlas.memory_bytes()
    }

    /// The ray in instance `i`'s object space.
    #[inline(always)]
    fn object_ray(&self, p: &Placed, ray: &Ray) -> Ray {
        Ray {
            origin: p.world_to_object.transform_point3(ray.origin),
            direction: p.world_to_object.transform_vector3(ray.direction),
        }
    }

    /// The nearest hit with 0 < t < `t_max` among the baked triangles and
    /// every instance; same edge cases as [`Bvh::closest_hit`]. A baked
    /// triangle wins a tie with an instance, and an instance one with a
    /// later instance.
    pub fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<SceneHit> {
        let baked = self.world.closest_hit(ray, t_max);
        let mut best = baked.map(|hit| SceneHit { instance: None, hit });
        if !(self.has_instances() && ray.origin.is_finite() && ray.direction.is_finite()) {
            return best;
        }
        let t_max = baked.map_or(t_max, |h| h.t);
        if t_max.is_nan() || t_max <= 0.0 {
            return best;
        }
        self.tlas.closest(&BoxRay::new(ray.origin, ray.direction), t_max, |i, t| {
            let p = &self.instances[i as usize];
            match self.meshes[p.mesh as usize].closest_hit(&self.object_ray(p, ray), t) {
                Some(hit) if hit.t < t => {
                    best = Some(SceneHit { instance: Some(i), hit });
                    hit.t
                }
                _ => t,
            }
        });
        best
    }

    /// [`SceneBvh::closest_hit`] with the world level's flagged triangles
    /// asked through `accept` (as [`Bvh::closest_hit_filtered`]); instance
    /// hits are all accepted (their meshes are opaque).
    pub fn closest_hit_filtered(
        &self,
        ray: &Ray,
        t_max: f32,
        accept: &mut impl FnMut(Hit) -> bool,
    ) -> Option<SceneHit> {
        let baked = self.world.closest_hit_filtered(ray, t_max, accept);
        let mut best = baked.map(|hit| SceneHit { instance: None, hit });
        if !(self.has_instances() && ray.origin.is_finite() && ray.direction.is_finite()) {
            return best;
        }
        let t_max = baked.map_or(t_max, |h| h.t);
        if t_max.is_nan() || t_max <= 0.0 {
            return best;
        }
        self.tlas.closest(&BoxRay::new(ray.origin, ray.direction), t_max, |i, t| {
            let p = &self.instances[i as usize];
            match self.meshes[p.mesh as usize].closest_hit(&self.object_ray(p, ray), t) {
                Some(hit) if hit.t < t => {
                    best = Some(SceneHit { instance: Some(i), hit });
                    hit.t
                }
                _ => t,
            }
        });
        best
    }

    /// [`SceneBvh::occluded`] with the world level's flagged triangles
    /// judged by `judge` (as [`Bvh::occluded_filtered`]); any instance hit
    /// blocks.
    pub fn occluded_filtered(&self, ray: &Ray, t_max: f32, judge: &mut impl FnMut(Hit) -> crate::AnyHit) -> bool {
        self.world.occluded_filtered(ray, t_max, judge) || self.instances_occlude(ray, t_max)
    }

    /// Whether an instance is hit with 0 < t < `t_max`.
    fn instances_occlude(&self, ray: &Ray, t_max: f32) -> bool {
        if !self.has_instances()
            || t_max.is_nan()
            || t_max <= 0.0
            || !(ray.origin.is_finite() && ray.direction.is_finite())
        {
            return false;
        }
        self.tlas.any(&BoxRay::new(ray.origin, ray.direction), t_max, |i| {
            let p = &self.instances[i as usize];
            self.meshes[p.mesh as usize].occluded(&self.object_ray(p, ray), t_max)
        })
    }

    /// [`SceneBvh::closest_hit`] of every ray into `out` (same length).
    /// (For a scene without instances, [`Bvh::closest_hits`] on
    /// [`SceneBvh::world`] is faster: it interleaves pairs of rays.)
    ///
    /// # Panics
    ///
    /// Where `rays` and `out` differ in length.
    pub fn closest_hits(&self, rays: &[Ray], t_max: f32, out: &mut [Option<SceneHit>]) {
        assert_eq!(rays.len(), out.len(), "one answer per ray");
        for (ray, o) in rays.iter().zip(out) {
            *o = self.closest_hit(ray, t_max);
        }
    }

    /// Whether anything, baked or instanced, is hit with 0 < t < `t_max`
    /// (a shadow ray); same edge cases as [`Bvh::occluded`].
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.world.occluded(ray, t_max) || self.instances_occlude(ray, t_max)
    }
}
