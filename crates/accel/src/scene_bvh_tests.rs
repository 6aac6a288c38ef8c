//! The two-level queries against brute force: the world triangles scanned
//! as they are, and every instance's mesh scanned in its object space with
//! the ray carried there exactly as `SceneBvh` does, so the answers must be
//! the same bit for bit (`t`; the same hit unless two have the same `t`).
//! Then against one world-space BVH over the flattened triangles, which
//! may differ only by the rounding of the transforms.
use glam::{Affine3A, Quat, Vec3};

use crate::brute_force_tests::{random_ray, scene};
use crate::layout::TriBlock;
use crate::watertight::{RayPrep, intersect_lane};
use crate::{Bvh, Placement, Ray, SceneBvh, SceneHit};

/// The nearest hit of `ray` in `tris` below `t_max`: (triangle, t, u, v).
fn scan(tris: &[[Vec3; 3]], ray: &Ray, t_max: f32) -> Option<(u32, f32, f32, f32)> {
    let r = RayPrep::new(ray.origin, ray.direction, (ray.origin, ray.origin))?;
    let mut best = None;
    let mut t_best = t_max;
    for (i, t) in tris.iter().enumerate() {
        if !crate::build::is_valid(t) {
            continue;
        }
        let mut b = TriBlock::default();
        b.set(0, t);
        if let Some(h) = intersect_lane(&b, 0, &r, t_best) {
            t_best = h.t;
            best = Some((i as u32, h.t, h.u, h.v));
        }
    }
    best
}

fn object_ray(m: &Affine3A, ray: &Ray) -> Ray {
    let inv = m.inverse();
    Ray { origin: inv.transform_point3(ray.origin), direction: inv.transform_vector3(ray.direction) }
}

fn invertible(m: &Affine3A) -> bool {
    let d = m.matrix3.determinant();
    d.is_finite() && d != 0.0 && m.translation.is_finite()
}

struct Case {
    world: Vec<[Vec3; 3]>,
    meshes: Vec<Vec<[Vec3; 3]>>,
    instances: Vec<Placement>,
}

impl Case {
    fn new(seed: u64, instances: usize, mesh_size: usize) -> Case {
        let mut rng = fastrand::Rng::with_seed(seed);
        let world = scene(&mut rng, 300);
        let meshes = vec![scene(&mut rng, mesh_size), scene(&mut rng, 50), Vec::new()];
        let mut placements: Vec<Placement> = (0..instances).map(|_| Case::random_placement(&mut rng)).collect();
        // A singular and a non-finite one: never hit.
        placements.push(Placement { mesh: 0, object_to_world: Affine3A::from_scale(Vec3::new(1.0, 0.0, 1.0)) });
        placements.push(Placement { mesh: 1, object_to_world: Affine3A::from_translation(Vec3::NAN) });
        Case { world, meshes, instances: placements }
    }

    /// Non-uniform scale (some mirrored), any rotation, a translation in
    /// the region the random rays aim at.
    fn random_placement(rng: &mut fastrand::Rng) -> Placement {
        let mut s = Vec3::new(rng.f32() + 0.1, rng.f32() + 0.1, rng.f32() + 0.1) * 0.6;
        if rng.bool() {
            s.x = -s.x;
        }
        let axis = Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5).normalize_or(Vec3::Y);
        let r = Quat::from_axis_angle(axis, rng.f32() * 6.0);
        let t = Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5) * 20.0;
        Placement { mesh: rng.u32(0..3), object_to_world: Affine3A::from_scale_rotation_translation(s, r, t) }
    }

    fn build(&self) -> SceneBvh {
        let meshes: Vec<&[[Vec3; 3]]> = self.meshes.iter().map(Vec::as_slice).collect();
        SceneBvh::build(&self.world, &meshes, &self.instances)
    }

    /// Brute force through both levels: (instance, triangle, t, u, v).
    fn scan(&self, ray: &Ray, t_max: f32) -> Option<(Option<u32>, u32, f32, f32, f32)> {
        if t_max.is_nan() || t_max <= 0.0 {
            return None;
        }
        let mut best = scan(&self.world, ray, t_max).map(|(tri, t, u, v)| (None, tri, t, u, v));
        for (i, p) in self.instances.iter().enumerate() {
            if !invertible(&p.object_to_world) {
                continue;
            }
            let limit = best.map_or(t_max, |b| b.2);
            let r = object_ray(&p.object_to_world, ray);
            if let Some((tri, t, u, v)) = scan(&self.meshes[p.mesh as usize], &r, limit) {
                best = Some((Some(i as u32), tri, t, u, v));
            }
        }
        best
    }

    /// `t` of the given hit recomputed alone.
    fn t_of(&self, h: &SceneHit, ray: &Ray) -> Option<f32> {
        let (tris, r) = match h.instance {
            None => (&self.world, *ray),
            Some(i) => {
                let p = &self.instances[i as usize];
                (&self.meshes[p.mesh as usize], object_ray(&p.object_to_world, ray))
            }
        };
        scan(&tris[h.hit.triangle as usize..h.hit.triangle as usize + 1], &r, f32::INFINITY).map(|h| h.1)
    }
}

fn check(bvh: &SceneBvh, case: &Case, rays: usize, seed: u64) -> usize {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut instance_hits = 0;
    for _ in 0..rays {
        let (ray, t_max) = random_ray(&mut rng);
        let want = case.scan(&ray, t_max);
        let got = bvh.closest_hit(&ray, t_max);
        match (got, want) {
            (None, None) => {}
            (Some(g), Some(w)) => {
                instance_hits += g.instance.is_some() as usize;
                assert_eq!(g.hit.t.to_bits(), w.2.to_bits(), "{ray:?} {t_max}: {g:?} vs {w:?}");
                if (g.instance, g.hit.triangle) != (w.0, w.1) {
                    assert_eq!(case.t_of(&g, &ray), Some(w.2), "{ray:?}: {g:?} vs {w:?}");
                } else {
                    assert_eq!((g.hit.u, g.hit.v), (w.3, w.4));
                }
            }
            _ => panic!("{ray:?} {t_max}: two-level {got:?}, scan {want:?}"),
        }
        assert_eq!(bvh.occluded(&ray, t_max), want.is_some(), "{ray:?} {t_max}");
    }
    instance_hits
}

#[test]
fn two_level_equals_brute_force() {
    let case = Case::new(31, 40, 500);
    let bvh = case.build();
    assert!(bvh.has_instances());
    let hits = check(&bvh, &case, 2000, 32);
    assert!(hits > 300, "only {hits} instance hits: test too weak");
}

#[test]
fn moved_instances_equal_brute_force_after_a_top_level_rebuild() {
    let mut case = Case::new(41, 30, 500);
    let mut bvh = case.build();
    let mut rng = fastrand::Rng::with_seed(42);
    for p in &mut case.instances[..30] {
        *p = Case::random_placement(&mut rng);
    }
    bvh.place_instances(&case.instances);
    check(&bvh, &case, 1500, 43);
}

#[test]
fn without_instances_the_world_level_answers() {
    let mut case = Case::new(51, 0, 500);
    case.instances.clear();
    let bvh = case.build();
    assert!(!bvh.has_instances());
    let mut rng = fastrand::Rng::with_seed(52);
    for _ in 0..500 {
        let (ray, t_max) = random_ray(&mut rng);
        assert_eq!(bvh.closest_hit(&ray, t_max).map(|h| h.hit), bvh.world().closest_hit(&ray, t_max));
    }
}

/// Many instances of a few meshes: a deep top level, equal to brute force.
#[test]
fn thousands_of_instances() {
    let case = Case::new(61, 3000, 20);
    let hits = check(&case.build(), &case, 300, 62);
    assert!(hits > 50, "only {hits} instance hits: test too weak");
}

/// One world-space BVH over every instance's triangles, transformed: the
/// same hits but for rounding (t within a relative 1e-4, the same triangle
/// for nearly every ray).
#[test]
fn two_level_matches_flattened_triangles() {
    let case = Case::new(71, 40, 800);
    let bvh = case.build();
    let mut flat = case.world.clone();
    let mut owner = vec![(None, 0u32); flat.len()];
    for (k, t) in owner.iter_mut().enumerate() {
        t.1 = k as u32;
    }
    for (i, p) in case.instances.iter().enumerate() {
        if !invertible(&p.object_to_world) {
            continue;
        }
        for (k, t) in case.meshes[p.mesh as usize].iter().enumerate() {
            flat.push(t.map(|v| p.object_to_world.transform_point3(v)));
            owner.push((Some(i as u32), k as u32));
        }
    }
    let flat_bvh = Bvh::build(&flat);
    let mut rng = fastrand::Rng::with_seed(72);
    let (mut same, mut both) = (0, 0);
    for _ in 0..3000 {
        let (ray, _) = random_ray(&mut rng);
        let (Some(g), Some(w)) = (bvh.closest_hit(&ray, f32::INFINITY), flat_bvh.closest_hit(&ray, f32::INFINITY))
        else {
            continue;
        };
        both += 1;
        if (g.instance, g.hit.triangle) == owner[w.triangle as usize] {
            same += 1;
            assert!((g.hit.t - w.t).abs() <= 1e-4 * w.t.abs().max(1e-3), "{ray:?}: {g:?} vs {w:?}");
        }
    }
    assert!(both > 1000, "test too weak: {both}");
    assert!(same as f64 >= 0.99 * both as f64, "{same} of {both} agree");
}
