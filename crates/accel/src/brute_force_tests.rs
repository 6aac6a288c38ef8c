//! The BVH against a linear scan with the same watertight test: the BVH
//! may only skip triangles the ray cannot hit, so its answers must be
//! exactly the scan's (bit-equal `t`; the same triangle unless two have
//! exactly the same `t`).
use glam::Vec3;

use crate::layout::TriBlock;
use crate::watertight::{RayPrep, intersect_lane};
use crate::{AnyHit, BuildQuality, Bvh, Hit, Ray};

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

/// Every hit with 0 < t < `t_max` of the valid triangles, by a scan.
fn scan_all(tris: &[[Vec3; 3]], ray: &Ray, t_max: f32) -> Vec<Hit> {
    if t_max.is_nan() || t_max <= 0.0 {
        return Vec::new();
    }
    let Some(r) = RayPrep::new(ray.origin, ray.direction, (ray.origin, ray.origin)) else { return Vec::new() };
    let mut all = Vec::new();
    for (i, t) in tris.iter().enumerate() {
        if !crate::build::is_valid(t) {
            continue;
        }
        let mut b = TriBlock::default();
        b.set(0, t);
        if let Some(h) = intersect_lane(&b, 0, &r, t_max) {
            all.push(Hit { triangle: i as u32, t: h.t, u: h.u, v: h.v });
        }
    }
    all
}

/// A deterministic "alpha test": rejects about half of the flagged
/// triangles, the same ones for every ray.
fn passes(triangle: u32) -> bool {
    (triangle.wrapping_mul(2_654_435_761) >> 16) & 1 == 0
}

fn check_filtered(bvh: &Bvh, tris: &[[Vec3; 3]], flags: &[bool], rays: usize, seed: u64) -> (usize, usize) {
    let mut rng = fastrand::Rng::with_seed(seed);
    let (mut rejected_nearest, mut crossings) = (0, 0);
    for _ in 0..rays {
        let (ray, t_max) = random_ray(&mut rng);
        // Accept-all equals the unfiltered query, bit for bit.
        let plain = bvh.closest_hit(&ray, t_max);
        let mut asked = 0;
        let all = bvh.closest_hit_filtered(&ray, t_max, &mut |h| {
            assert!(flags[h.triangle as usize], "asked about an unflagged triangle");
            asked += 1;
            true
        });
        assert_eq!(all.map(|h| (h.triangle, h.t.to_bits())), plain.map(|h| (h.triangle, h.t.to_bits())));
        assert_eq!(bvh.occluded_filtered(&ray, t_max, &mut |_| AnyHit::Block), bvh.occluded(&ray, t_max));

        // A rejecting filter equals the scan over the accepted hits.
        let hits = scan_all(tris, &ray, t_max);
        let keep = |h: &Hit| !flags[h.triangle as usize] || passes(h.triangle);
        let want = hits
            .iter()
            .filter(|h| keep(h))
            .map(|h| h.t)
            .fold(None, |m: Option<f32>, t| Some(m.map_or(t, |m| m.min(t))));
        let mut seen = Vec::new();
        let got = bvh.closest_hit_filtered(&ray, t_max, &mut |h| {
            assert!(!seen.contains(&h.triangle), "asked twice about {}", h.triangle);
            seen.push(h.triangle);
            passes(h.triangle)
        });
        assert_eq!(got.map(|h| h.t.to_bits()), want.map(f32::to_bits), "{ray:?} {t_max}");
        if let Some(g) = got {
            assert!(keep(&g));
        }
        if plain.is_some() && plain.map(|h| h.t) != want {
            rejected_nearest += 1;
        }

        // Occlusion: every flagged hit is reported exactly once when all pass.
        let mut reported = Vec::new();
        let blocked = bvh.occluded_filtered(&ray, t_max, &mut |h| {
            reported.push(h.triangle);
            AnyHit::Pass
        });
        let opaque_hit = hits.iter().any(|h| !flags[h.triangle as usize]);
        assert_eq!(blocked, opaque_hit, "{ray:?} {t_max}");
        if !opaque_hit {
            let mut want: Vec<u32> = hits.iter().map(|h| h.triangle).collect();
            want.sort_unstable();
            reported.sort_unstable();
            assert_eq!(reported, want, "{ray:?} {t_max}");
            crossings += want.len();
        }
        let masked =
            bvh.occluded_filtered(&ray, t_max, &mut |h| if passes(h.triangle) { AnyHit::Pass } else { AnyHit::Block });
        assert_eq!(masked, hits.iter().any(|h| !flags[h.triangle as usize] || !passes(h.triangle)));
    }
    (rejected_nearest, crossings)
}

/// Filtered queries against the scan, on every preset (High pre-splits the
/// unflagged triangles only) and both kernels; half the triangles flagged.
#[test]
fn filtered_queries_equal_scan_for_every_preset_and_kernel() {
    let mut rng = fastrand::Rng::with_seed(31);
    let tris = scene(&mut rng, 3000);
    let flags: Vec<bool> = (0..tris.len()).map(|i| i % 3 != 0).collect();
    for quality in BuildQuality::ALL {
        let mut bvh = Bvh::build_flagged(&tris, quality, &flags);
        assert!(bvh.has_flagged());
        let (rejected, crossings) = check_filtered(&bvh, &tris, &flags, 2000, 32);
        assert!(rejected > 50 && crossings > 50, "{quality:?}: test too weak ({rejected}, {crossings})");
        // The unfiltered answers are unchanged by the flags.
        check(&bvh, &tris, 500, 33);
        bvh.force_portable_kernel();
        check_filtered(&bvh, &tris, &flags, 1000, 34);
    }
    // No flags: the filter is never called.
    let bvh = Bvh::build_flagged(&tris, BuildQuality::High, &[]);
    assert!(!bvh.has_flagged());
    let mut rng = fastrand::Rng::with_seed(35);
    for _ in 0..200 {
        let (ray, t_max) = random_ray(&mut rng);
        assert_eq!(bvh.closest_hit_filtered(&ray, t_max, &mut |_| panic!("asked")), bvh.closest_hit(&ray, t_max));
        assert_eq!(bvh.occluded_filtered(&ray, t_max, &mut |_| panic!("asked")), bvh.occluded(&ray, t_max));
    }
}

/// With High quality, flagged triangles are kept whole: the references
/// grow only by splits of the others.
#[test]
fn flagged_triangles_are_not_split() {
    // Small triangles and a few long diagonal ones, which High splits.
    let mut rng = fastrand::Rng::with_seed(36);
    let mut tris: Vec<[Vec3; 3]> = (0..400)
        .map(|_| {
            let c = v3(&mut rng, 40.0);
            [c, c + v3(&mut rng, 0.5), c + v3(&mut rng, 0.5)]
        })
        .collect();
    for i in 0..10 {
        let o = i as f32;
        tris.push([Vec3::new(-20.0, -20.0, o), Vec3::new(20.0, 20.0, o), Vec3::new(20.0, 19.0, o + 0.5)]);
    }
    let none = Bvh::build_flagged(&tris, BuildQuality::High, &[]).stats();
    assert!(none.references > tris.len(), "the test needs splits: {none:?}");
    let all = Bvh::build_flagged(&tris, BuildQuality::High, &vec![true; tris.len()]).stats();
    assert_eq!(all.references, tris.len());
}
