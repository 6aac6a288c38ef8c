//! The BVH against a linear scan with the same watertight test: the BVH
//! may only skip triangles the ray cannot hit, so its answers must be
//! exactly the scan's (bit-equal `t`; the same triangle unless two have
//! exactly the same `t`).
use glam::Vec3;

use crate::layout::TriBlock;
use crate::watertight::{RayPrep, intersect_lane};
use crate::{BuildQuality, Bvh, Hit, Ray};

fn scan(tris: &[[Vec3; 3]], ray: &Ray, t_max: f32) -> Option<Hit> {
    if t_max.is_nan() || t_max <= 0.0 {
        return None;
    }
    let r = RayPrep::new(ray.origin, ray.direction, (ray.origin, ray.origin))?;
    let mut best: Option<Hit> = None;
    let mut t_best = t_max;
    for (i, t) in tris.iter().enumerate() {
        if !crate::build::is_valid(t) {
            continue;
        }
        let mut b = TriBlock::default();
        b.set(0, t);
        if let Some(h) = intersect_lane(&b, 0, &r, t_best) {
            t_best = h.t;
            best = Some(Hit { triangle: i as u32, t: h.t, u: h.u, v: h.v });
        }
    }
    best
}

pub(crate) fn t_of(tris: &[[Vec3; 3]], id: u32, ray: &Ray) -> Option<f32> {
    let r = RayPrep::new(ray.origin, ray.direction, (ray.origin, ray.origin))?;
    let mut b = TriBlock::default();
    b.set(0, &tris[id as usize]);
    intersect_lane(&b, 0, &r, f32::INFINITY).map(|h| h.t)
}

fn v3(rng: &mut fastrand::Rng, s: f32) -> Vec3 {
    Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5) * s
}

/// Random soup of sizes over four orders of magnitude, a shared-edge grid,
/// axis-aligned quads, and some degenerate and non-finite triangles.
pub(crate) fn scene(rng: &mut fastrand::Rng, n: usize) -> Vec<[Vec3; 3]> {
    let mut tris = Vec::new();
    for _ in 0..n {
        let c = v3(rng, 10.0);
        let s = 10f32.powf(rng.f32() * 4.0 - 3.0);
        tris.push([c + v3(rng, s), c + v3(rng, s), c + v3(rng, s)]);
    }
    let g = 12;
    for i in 0..g {
        for j in 0..g {
            let p = |a: usize, b: usize| {
                Vec3::new(a as f32 * 0.5 - 3.0, b as f32 * 0.5 - 3.0, ((a * 7 + b * 3) % 5) as f32 * 0.1)
            };
            tris.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
            tris.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
        }
    }
    for k in 0..20 {
        let z = k as f32 * 0.25 - 2.5;
        tris.push([Vec3::new(-1.0, -1.0, z), Vec3::new(1.0, -1.0, z), Vec3::new(1.0, 1.0, z)]);
    }
    let p = Vec3::new(1.0, 2.0, 3.0);
    tris.push([p, p, p]);
    tris.push([p, p * 2.0, p * 3.0]);
    tris.push([p, Vec3::new(f32::NAN, 0.0, 0.0), -p]);
    tris.push([p, Vec3::INFINITY, -p]);
    tris.push([p, Vec3::new(0.0, f32::NEG_INFINITY, 1.0), Vec3::ZERO]);
    rng.shuffle(&mut tris);
    tris
}

pub(crate) fn random_ray(rng: &mut fastrand::Rng) -> (Ray, f32) {
    let origin = v3(rng, 30.0);
    let mut direction = match rng.u32(0..5) {
        // A shadow ray toward a far light: hits at tiny t.
        4 => (v3(rng, 8.0) - origin) * 10f32.powf(rng.f32() * 3.0 + 3.0),
        // Toward the scene, of any length.
        0 | 1 => (v3(rng, 8.0) - origin) * 10f32.powf(rng.f32() * 4.0 - 2.0),
        // Axis-aligned, with exact zeros.
        2 => [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z][rng.usize(0..6)],
        _ => v3(rng, 2.0),
    };
    if rng.u32(0..8) == 0 {
        direction.x = 0.0;
    }
    let t_max = match rng.u32(0..3) {
        0 => f32::INFINITY,
        _ => rng.f32() * 2.0,
    };
    (Ray { origin, direction }, t_max)
}

fn check(bvh: &Bvh, tris: &[[Vec3; 3]], rays: usize, seed: u64) -> usize {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut hits = 0;
    for _ in 0..rays {
        let (ray, t_max) = random_ray(&mut rng);
        let want = scan(tris, &ray, t_max);
        let got = bvh.closest_hit(&ray, t_max);
        match (got, want) {
            (None, None) => {}
            (Some(g), Some(w)) => {
                hits += 1;
                assert_eq!(g.t.to_bits(), w.t.to_bits(), "{ray:?} {t_max}: {g:?} vs {w:?}");
                if g.triangle != w.triangle {
                    assert_eq!(t_of(tris, g.triangle, &ray), Some(w.t), "{ray:?}: {g:?} vs {w:?}");
                } else {
                    assert_eq!((g.u, g.v), (w.u, w.v));
                }
            }
            _ => panic!("{ray:?} {t_max}: bvh {got:?}, scan {want:?}"),
        }
        assert_eq!(bvh.occluded(&ray, t_max), want.is_some(), "{ray:?} {t_max}");
    }
    hits
}

#[test]
fn bvh_equals_scan_for_every_preset_and_kernel() {
    let mut rng = fastrand::Rng::with_seed(1);
    let tris = scene(&mut rng, 3000);
    for quality in BuildQuality::ALL {
        let mut bvh = Bvh::build_with(&tris, quality);
        let s = bvh.stats();
        assert_eq!(s.triangles, tris.len() - 5);
        let hits = check(&bvh, &tris, 3000, 2);
        assert!(hits > 800, "{quality:?}: only {hits} hits, test too weak");
        bvh.force_portable_kernel();
        check(&bvh, &tris, 1500, 3);
    }
}

#[test]
fn small_counts() {
    let mut rng = fastrand::Rng::with_seed(4);
    for n in 1..40 {
        let tris: Vec<_> = (0..n).map(|_| [v3(&mut rng, 8.0), v3(&mut rng, 8.0), v3(&mut rng, 8.0)]).collect();
        for quality in BuildQuality::ALL {
            check(&Bvh::build_with(&tris, quality), &tris, 200, n as u64);
        }
    }
}

/// The traversal never needs more stack entries than the tree has levels
/// minus one: run it on a stack of exactly that size (a bounds-checked
/// slice: one entry too few would panic), on the per-thread stack path
/// that deep trees use.
#[test]
fn stack_of_depth_minus_one_suffices() {
    let mut rng = fastrand::Rng::with_seed(12);
    let tris = scene(&mut rng, 6_000);
    for quality in BuildQuality::ALL {
        let mut bvh = Bvh::build_with(&tris, quality);
        let depth = bvh.stats().max_depth;
        assert!(depth >= 4, "{depth}");
        bvh.force_deep_stack(crate::traverse::stack_need(depth));
        check(&bvh, &tris, 800, 13);
    }
}

#[test]
#[should_panic]
fn stack_overflow_panics() {
    let mut rng = fastrand::Rng::with_seed(14);
    let tris = scene(&mut rng, 6_000);
    let mut bvh = Bvh::build(&tris);
    bvh.force_deep_stack(1);
    check(&bvh, &tris, 800, 15);
}

/// The batched query gives, ray for ray, what the single query gives:
/// odd and even batch lengths, invalid rays among valid ones, both
/// kernels, and the per-thread stack path.
#[test]
fn batched_closest_hits_equal_single_queries() {
    let mut rng = fastrand::Rng::with_seed(21);
    let tris = scene(&mut rng, 4_000);
    let mut bvh = Bvh::build(&tris);
    for pass in 0..3 {
        if pass == 1 {
            bvh.force_portable_kernel();
        }
        if pass == 2 {
            let depth = bvh.stats().max_depth;
            bvh.force_deep_stack(crate::traverse::stack_need(depth));
        }
        for len in [0, 1, 2, 7, 64] {
            let mut rays: Vec<Ray> = (0..len).map(|_| random_ray(&mut rng).0).collect();
            if len > 2 {
                rays[1].direction = Vec3::ZERO;
                rays[2].origin.x = f32::NAN;
            }
            for t_max in [f32::INFINITY, 1.5, 0.0] {
                let mut out = vec![None; len];
                bvh.closest_hits(&rays, t_max, &mut out);
                let hits = out.iter().filter(|h| h.is_some()).count();
                for (ray, got) in rays.iter().zip(&out) {
                    let want = bvh.closest_hit(ray, t_max);
                    assert_eq!(
                        got.map(|h| (h.triangle, h.t.to_bits(), h.u.to_bits())),
                        want.map(|h| (h.triangle, h.t.to_bits(), h.u.to_bits()))
                    );
                }
                if len == 64 && t_max.is_infinite() {
                    assert!(hits > 5, "test too weak: {hits} hits");
                }
            }
        }
    }
}
