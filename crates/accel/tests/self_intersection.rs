//! Shadow rays leaving a surface (origin moved off it with
//! `offset_ray_origin` along the geometric normal) never hit the triangle
//! they start on, and the offset is small enough not to jump over a close
//! occluder.
mod common;

use common::{icosphere, soup, wavy};
use glam::Vec3;
use strahl_accel::{Bvh, Ray, offset_ray_origin};

/// A random point on triangle `i` (barycentric interpolation in f32, as a
/// renderer computes it) and its geometric normal.
fn sample(tris: &[[Vec3; 3]], i: usize, rng: &mut fastrand::Rng) -> (Vec3, Vec3) {
    let [a, b, c] = tris[i];
    let (mut u, mut v) = (rng.f32(), rng.f32());
    if u + v > 1.0 {
        (u, v) = (1.0 - u, 1.0 - v);
    }
    (a * (1.0 - u - v) + b * u + c * v, (b - a).cross(c - a))
}

/// Shadow rays toward `light` from random points; returns (rays, rays
/// that hit their own triangle, rays occluded at all).
fn shoot(
    bvh: &Bvh,
    tris: &[[Vec3; 3]],
    light: Vec3,
    n: usize,
    offset: bool,
    seed: u64,
) -> (usize, usize, usize, Vec<bool>) {
    let mut rng = fastrand::Rng::with_seed(seed);
    let (mut own, mut blocked) = (0, 0);
    let mut lit_side = Vec::with_capacity(n);
    for _ in 0..n {
        let i = rng.usize(0..tris.len());
        let (p, mut normal) = sample(tris, i, &mut rng);
        lit_side.push(normal.dot(light - p) > 0.0);
        if normal.dot(light - p) < 0.0 {
            normal = -normal;
        }
        let origin = if offset { offset_ray_origin(p, normal) } else { p };
        let ray = Ray { origin, direction: light - origin };
        if let Some(h) = bvh.closest_hit(&ray, 1.0) {
            own += (h.triangle as usize == i) as usize;
        }
        blocked += bvh.occluded(&ray, 1.0) as usize;
    }
    (n, own, blocked, lit_side)
}

#[test]
fn convex_sphere_far_from_origin() {
    // Level 6: 81,920 triangles; coordinates around 100 to 200.
    let (verts, faces) = icosphere(6, Vec3::new(120.0, 60.0, -150.0), 5.0);
    let tris = soup(&verts, &faces);
    let bvh = Bvh::build(&tris);
    let light = Vec3::new(160.0, 90.0, -100.0);

    // Without the offset, rays re-hit their own triangle: the test can fail.
    let (_, own_raw, _, _) = shoot(&bvh, &tris, light, 50_000, false, 1);
    assert!(own_raw > 0, "expected self-hits without offset");

    let (n, own, _, _) = shoot(&bvh, &tris, light, 200_000, true, 2);
    eprintln!("sphere: {n} shadow rays, own-triangle hits: {own} with offset, {own_raw} of 50000 without");
    assert_eq!(own, 0);

    // Convex: from the lit side nothing can block the light; from the dark
    // side the ray must cross the sphere (hit, but not its own triangle).
    let mut rng = fastrand::Rng::with_seed(3);
    for _ in 0..100_000 {
        let i = rng.usize(0..tris.len());
        let (p, n_out) = sample(&tris, i, &mut rng);
        let lit = n_out.dot(light - p) > 0.0;
        let origin = offset_ray_origin(p, if lit { n_out } else { -n_out });
        let ray = Ray { origin, direction: light - origin };
        assert_eq!(bvh.occluded(&ray, 1.0), !lit, "{p} lit {lit}");
        if !lit {
            assert_ne!(bvh.closest_hit(&ray, 1.0).unwrap().triangle as usize, i);
        }
    }
}

#[test]
fn wavy_surface_near_origin() {
    // Coordinates cross zero (the near-origin branch of the offset).
    let tris = wavy(250, Vec3::new(-2.0, -0.3, -2.0), 4.0, 0.2);
    let bvh = Bvh::build(&tris);
    // A low light: the waves shadow each other.
    let light = Vec3::new(1.0, 0.5, 0.5);
    let (_, own_raw, _, _) = shoot(&bvh, &tris, light, 50_000, false, 4);
    let (n, own, blocked, _) = shoot(&bvh, &tris, light, 200_000, true, 5);
    eprintln!("wavy: {n} shadow rays, own-triangle hits {own} (without offset {own_raw} of 50000), occluded {blocked}");
    assert!(own_raw > 0);
    assert_eq!(own, 0);
    assert!(blocked > 1000, "the waves should shadow each other");
}

/// A shell just outside a sphere must block every shadow ray from the
/// sphere toward an outside light: the offset must not skip it. The gap
/// is twice the largest offset at these coordinates (256 ulps of the
/// largest coordinate, ≈ 2e-3 at ~90).
#[test]
fn thin_shell_is_not_skipped() {
    let center = Vec3::new(90.0, -40.0, 60.0);
    let r = 3.0;
    let (vi, fi) = icosphere(5, center, r);
    let p_max = (center.abs() + r).max_element();
    let ulp = f32::from_bits(p_max.to_bits() + 1) - p_max;
    let gap = 2.0 * 256.0 * ulp;
    let (vo, fo) = icosphere(5, center, r + gap);
    let inner = soup(&vi, &fi);
    let mut tris = inner.clone();
    tris.extend(soup(&vo, &fo));
    let bvh = Bvh::build(&tris);
    let light = center + Vec3::new(20.0, 30.0, -10.0);
    let mut rng = fastrand::Rng::with_seed(6);
    let mut tested = 0;
    for _ in 0..100_000 {
        let i = rng.usize(0..inner.len());
        let (p, n) = sample(&inner, i, &mut rng);
        if n.dot(light - p) <= 0.0 {
            continue;
        }
        let origin = offset_ray_origin(p, n);
        let ray = Ray { origin, direction: light - origin };
        let h = bvh.closest_hit(&ray, 1.0).unwrap_or_else(|| panic!("shell skipped from {p} (gap {gap})"));
        assert!(h.triangle as usize >= inner.len(), "hit the inner sphere from {p}");
        tested += 1;
    }
    eprintln!("thin shell: gap {gap:.2e} at |p| ≈ {p_max}, {tested} rays all blocked by the shell");
    assert!(tested > 30_000);
}
