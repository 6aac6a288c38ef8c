//! `closest_hit` and `occluded` against an independent double-precision
//! reference (Möller–Trumbore in f64) over random triangles and rays, for
//! every build preset.
//!
//! f32 and f64 may honestly disagree for rays within rounding distance of
//! a triangle's edge, of grazing incidence, or with t at the range's ends.
//! The reference therefore sorts each (ray, triangle) pair into a clear
//! hit, a clear miss, or "too close to call", and the BVH must agree with
//! every clear answer; too-close-to-call pairs may go either way (they are
//! counted, and must stay rare).
mod common;

use glam::Vec3;
use strahl_accel::{BuildQuality, Bvh, Ray};

const MARGIN: f64 = 1e-5;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Ref {
    Hit(f64),
    Miss,
    Unclear(f64),
}

fn reference(tri: &[Vec3; 3], ray: &Ray, t_max: f32) -> Ref {
    let [a, b, c] = tri.map(|v| v.as_dvec3());
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return Ref::Miss;
    }
    let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3());
    let (e1, e2) = (b - a, c - a);
    let n = e1.cross(e2);
    if n.length() == 0.0 {
        return Ref::Miss;
    }
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    // Grazing: |cos| between ray and plane tiny.
    let grazing = det.abs() < 1e-6 * n.length() * d.length();
    if det == 0.0 {
        return Ref::Miss;
    }
    let tv = o - a;
    let u = tv.dot(pv) / det;
    let qv = tv.cross(e1);
    let v = d.dot(qv) / det;
    let t = e2.dot(qv) / det;
    let w = 1.0 - u - v;
    let t_max = t_max as f64;
    let inside = u.min(v).min(w);
    // t's rounding grows with the distance of the triangle from the origin.
    let t_tol = MARGIN * (t.abs() + tv.length() / d.length());
    let in_range_clear = t > t_tol && t < t_max - t_tol;
    let out_of_range_clear = t < -t_tol || t > t_max + t_tol;
    if inside > MARGIN && in_range_clear && !grazing {
        Ref::Hit(t)
    } else if inside < -MARGIN || out_of_range_clear {
        Ref::Miss
    } else {
        Ref::Unclear(t)
    }
}

fn v3(rng: &mut fastrand::Rng, s: f32) -> Vec3 {
    Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5) * s
}

fn scene(rng: &mut fastrand::Rng) -> Vec<[Vec3; 3]> {
    let mut tris: Vec<[Vec3; 3]> = (0..4000)
        .map(|_| {
            let c = v3(rng, 20.0);
            let s = 10f32.powf(rng.f32() * 3.0 - 2.0);
            [c + v3(rng, s), c + v3(rng, s), c + v3(rng, s)]
        })
        .collect();
    // A mesh with shared edges, and a few long thin slivers.
    tris.extend(common::wavy(30, Vec3::new(-5.0, -2.0, -5.0), 10.0, 0.5));
    for _ in 0..50 {
        let c = v3(rng, 20.0);
        tris.push([c, c + v3(rng, 30.0), c + v3(rng, 0.01)]);
    }
    tris
}

#[test]
fn matches_double_precision_reference() {
    let mut rng = fastrand::Rng::with_seed(9);
    let tris = scene(&mut rng);
    for quality in BuildQuality::ALL {
        let bvh = Bvh::build_with(&tris, quality);
        let mut rng = fastrand::Rng::with_seed(10);
        let (mut rays, mut hits, mut unclear) = (0, 0, 0);
        for _ in 0..4000 {
            let origin = v3(&mut rng, 40.0);
            let direction = (v3(&mut rng, 20.0) - origin) * 10f32.powf(rng.f32() * 4.0 - 2.0);
            let t_max = if rng.bool() { f32::INFINITY } else { rng.f32() * 3.0 / direction.length().max(1e-3) * 20.0 };
            let ray = Ray { origin, direction };
            let refs: Vec<Ref> = tris.iter().map(|t| reference(t, &ray, t_max)).collect();
            let nearest_clear = refs
                .iter()
                .filter_map(|r| if let Ref::Hit(t) = r { Some(*t) } else { None })
                .fold(f64::INFINITY, f64::min);
            let nearest_any = refs
                .iter()
                .filter_map(|r| match r {
                    Ref::Hit(t) | Ref::Unclear(t) => Some(*t),
                    Ref::Miss => None,
                })
                .fold(f64::INFINITY, f64::min);
            if nearest_any < nearest_clear {
                unclear += 1;
            }
            rays += 1;
            let got = bvh.closest_hit(&ray, t_max);
            match got {
                None => assert!(
                    nearest_clear.is_infinite(),
                    "{quality:?} {ray:?} {t_max}: missed a clear hit at t={nearest_clear}"
                ),
                Some(h) => {
                    hits += 1;
                    let r = refs[h.triangle as usize];
                    let t_ref = match r {
                        Ref::Hit(t) | Ref::Unclear(t) => t,
                        Ref::Miss => {
                            panic!("{quality:?} {ray:?}: hit {h:?} is a clear miss in f64")
                        }
                    };
                    let tol = 1e-4 * t_ref.abs() + 1e-4 * (origin.length() as f64 / direction.length() as f64);
                    assert!((h.t as f64 - t_ref).abs() <= tol, "{quality:?} {ray:?}: t {} vs {t_ref}", h.t);
                    assert!(
                        h.t as f64 <= nearest_clear + tol,
                        "{quality:?} {ray:?}: {h:?} beyond clear hit {nearest_clear}"
                    );
                    // The barycentrics give back the hit point.
                    let [a, b, c] = tris[h.triangle as usize].map(|v| v.as_dvec3());
                    let p = a * (1.0 - h.u - h.v) as f64 + b * h.u as f64 + c * h.v as f64;
                    let q = origin.as_dvec3() + direction.as_dvec3() * h.t as f64;
                    let scale = (a.abs().max(b.abs()).max(c.abs())).max_element() + (b - a).length() + (c - a).length();
                    assert!((p - q).length() <= 1e-3 * scale, "{quality:?}: barycentrics {h:?} give {p}, ray {q}");
                }
            }
            let occ = bvh.occluded(&ray, t_max);
            if nearest_clear.is_finite() {
                assert!(occ, "{quality:?} {ray:?} {t_max}: not occluded despite clear hit");
            }
            if nearest_any.is_infinite() {
                assert!(!occ, "{quality:?} {ray:?} {t_max}: occluded with nothing in range");
            }
        }
        eprintln!("{quality:?}: {rays} rays, {hits} hits, {unclear} too close to call");
        assert!(hits > rays / 5, "{quality:?}: test too weak, {hits} hits");
        assert!(unclear * 100 < rays, "{quality:?}: {unclear} unclear rays");
    }
}
