//! Empty input, degenerate and non-finite triangles, odd rays, and trees
//! deeper than the traversal's inline stack.
mod common;

use glam::Vec3;
use strahl_accel::{BuildQuality, Bvh, Hit, Ray};

fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
    Ray { origin: Vec3::from(o), direction: Vec3::from(d) }
}

#[test]
fn empty_bvh_misses_everything() {
    for quality in BuildQuality::ALL {
        let bvh = Bvh::build_with(&[], quality);
        assert_eq!(bvh.stats().nodes, 0);
        let r = ray([0.0; 3], [0.0, 0.0, 1.0]);
        assert_eq!(bvh.closest_hit(&r, f32::INFINITY), None);
        assert!(!bvh.occluded(&r, f32::INFINITY));
    }
}

#[test]
fn degenerate_and_non_finite_triangles_are_ignored() {
    let good = [Vec3::new(-1.0, -1.0, 5.0), Vec3::new(1.0, -1.0, 5.0), Vec3::new(0.0, 1.0, 5.0)];
    let z = 2.0;
    let bad = vec![
        [Vec3::new(0.0, 0.0, z); 3],                                                    // a point
        [Vec3::new(-1.0, 0.0, z), Vec3::new(0.0, 0.0, z), Vec3::new(1.0, 0.0, z)],      // collinear
        [Vec3::new(-1.0, -1.0, z), Vec3::new(1.0, 1.0, z), Vec3::new(-1.0, -1.0, z)],   // repeated vertex
        [Vec3::new(f32::NAN, 0.0, z), Vec3::new(1.0, -1.0, z), Vec3::new(0.0, 1.0, z)], // NaN
        [Vec3::new(-1.0, -1.0, z), Vec3::new(f32::INFINITY, -1.0, z), Vec3::new(0.0, 1.0, z)],
        [Vec3::new(-1.0, -1.0, z), Vec3::new(1.0, -1.0, f32::NEG_INFINITY), Vec3::new(0.0, 1.0, z)],
        [Vec3::splat(f32::NAN); 3],
        // Finite but past MAX_COORDINATE: PLOC's surface areas would
        // overflow (a fuzz finding: the build panicked).
        [Vec3::new(-3e38, 0.0, z), Vec3::new(3e38, 0.0, z), Vec3::new(0.0, 3e38, z)],
        [Vec3::new(-1.0, -1.0, z), Vec3::new(1.0, -1.0, z), Vec3::new(0.0, 2e18, z)],
    ];
    for quality in BuildQuality::ALL {
        // Only bad triangles: builds, never hits.
        let bvh = Bvh::build_with(&bad, quality);
        assert_eq!(bvh.stats().triangles, 0);
        for d in [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [0.3, 0.1, 1.0]] {
            assert_eq!(bvh.closest_hit(&ray([0.0, 0.0, 0.0], d), f32::INFINITY), None);
        }
        // Mixed: the good one (index 9) is found behind the bad ones, ids kept.
        let mut tris = bad.clone();
        tris.push(good);
        tris.extend(bad.iter().copied());
        let bvh = Bvh::build_with(&tris, quality);
        assert_eq!(bvh.stats().triangles, 1);
        let h = bvh.closest_hit(&ray([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]), f32::INFINITY).unwrap();
        assert_eq!(h.triangle, bad.len() as u32);
        assert!((h.t - 5.0).abs() < 1e-6);
        // p = (1-u-v) v0 + u v1 + v v2 = (0,0,5)
        let p = good[0] * (1.0 - h.u - h.v) + good[1] * h.u + good[2] * h.v;
        assert!(p.abs_diff_eq(Vec3::new(0.0, 0.0, 5.0), 1e-6), "{h:?} {p}");
        assert!(bvh.occluded(&ray([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]), 5.001));
        assert!(!bvh.occluded(&ray([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]), 4.999));
    }
}

#[test]
fn odd_rays_and_ranges() {
    let tri = [Vec3::new(-1.0, -1.0, 5.0), Vec3::new(1.0, -1.0, 5.0), Vec3::new(0.0, 1.0, 5.0)];
    let bvh = Bvh::build(&[tri]);
    let up = [0.0, 0.0, 1.0];
    // Zero, NaN or infinite direction / origin, and empty or NaN ranges miss.
    for (r, t) in [
        (ray([0.0; 3], [0.0; 3]), f32::INFINITY),
        (ray([0.0; 3], [f32::NAN, 0.0, 1.0]), f32::INFINITY),
        (ray([0.0; 3], [f32::INFINITY, 0.0, 1.0]), f32::INFINITY),
        (ray([f32::NAN, 0.0, 0.0], up), f32::INFINITY),
        (ray([0.0; 3], up), 0.0),
        (ray([0.0; 3], up), -1.0),
        (ray([0.0; 3], up), f32::NAN),
        (ray([0.0, 0.0, 6.0], up), f32::INFINITY), // behind the origin
    ] {
        assert_eq!(bvh.closest_hit(&r, t), None, "{r:?} {t}");
        assert!(!bvh.occluded(&r, t), "{r:?} {t}");
    }
    // t is in multiples of the direction, whatever its length; tiny t works
    // (no minimum distance cut-off).
    for scale in [1e-6f32, 1e-3, 1.0, 1e3, 1e6] {
        let h: Hit = bvh.closest_hit(&ray([0.0; 3], [0.0, 0.0, scale]), f32::INFINITY).unwrap();
        assert!((h.t * scale - 5.0).abs() < 5e-6, "{scale} {h:?}");
        assert!(bvh.occluded(&ray([0.0; 3], [0.0, 0.0, scale]), 5.0001 / scale));
        assert!(!bvh.occluded(&ray([0.0; 3], [0.0, 0.0, scale]), 4.9999 / scale));
    }
    // A hit at t = 1e-6 of a long direction.
    let h = bvh.closest_hit(&ray([0.0, 0.0, 4.99], [0.0, 0.0, 1e4]), 1.0).unwrap();
    assert!((h.t - 1e-6).abs() < 1e-9, "{h:?}");
}

/// Tiny triangles along a diagonal at geometrically shrinking spacing: each
/// one's nearest neighbour is the next smaller one, which pushes PLOC
/// toward a chain, i.e. a deep tree. Every triangle must still be found.
/// (Whether the tree gets deeper than the inline traversal stack depends
/// on obvhs; the deep-stack path itself is tested in the crate's unit
/// tests with the stack forced onto it.)
#[test]
fn deep_trees_still_find_everything() {
    let n = 1500;
    let mut tris = Vec::new();
    let mut x = 1.0f32;
    for _ in 0..n {
        let s = x * 0.002;
        let c = Vec3::splat(x);
        tris.push([c + Vec3::new(0.0, -s, 0.0), c + Vec3::new(s, s, 0.0), c + Vec3::new(-s, s, 0.0)]);
        x *= 0.99;
    }
    for quality in BuildQuality::ALL {
        let bvh = Bvh::build_with(&tris, quality);
        eprintln!("{quality:?}: {:?}", bvh.stats());
        for (i, t) in tris.iter().enumerate() {
            let c = (t[0] + t[1] + t[2]) / 3.0;
            let h = bvh.closest_hit(&ray([c.x, c.y, c.z - 1e-4], [0.0, 0.0, 1.0]), f32::INFINITY);
            assert_eq!(h.map(|h| h.triangle), Some(i as u32), "{quality:?} triangle {i}");
            assert!(bvh.occluded(&ray([c.x, c.y, c.z + 1e-4], [0.0, 0.0, -1.0]), 2.0));
        }
    }
}

#[test]
fn bvh_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<Bvh>();
}
