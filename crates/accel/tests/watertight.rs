//! No ray slips through the shared edges and vertices of a closed mesh.
mod common;

use common::{edges, icosphere, soup, unit3};
use glam::{Vec3, Vec3A};
use strahl_accel::{BuildQuality, Bvh, Ray};

/// Rays through points on every edge (and every vertex) of a subdivided
/// icosphere, from inside (must hit: the mesh is closed) and from outside
/// (aimed at the surface point, must hit at or before it).
#[test]
fn rays_at_edges_and_vertices_never_slip_through() {
    let center = Vec3::new(3.7, -1.25, 12.5);
    let radius = 2.3;
    let (verts, faces) = icosphere(5, center, radius);
    let tris = soup(&verts, &faces);
    let bvh = Bvh::build_with(&tris, BuildQuality::Balanced);
    let mut rng = fastrand::Rng::with_seed(5);

    let mut targets: Vec<Vec3> = Vec::new();
    for (a, b) in edges(&faces) {
        let (pa, pb) = (verts[a as usize], verts[b as usize]);
        targets.push(pa.lerp(pb, 0.5));
        for _ in 0..15 {
            targets.push(pa.lerp(pb, rng.f32()));
        }
    }
    for v in &verts {
        for _ in 0..6 {
            targets.push(*v);
        }
    }

    let mut rays = 0usize;
    let mut leaks = Vec::new();
    // obvhs' own traversal with its Möller–Trumbore test on the same rays,
    // to show that the rays do probe the weak spots.
    let cw = obvhs::cwbvh::builder::build_cwbvh_from_tris(
        &tris
            .iter()
            .map(|t| obvhs::triangle::Triangle { v0: t[0].into(), v1: t[1].into(), v2: t[2].into() })
            .collect::<Vec<_>>(),
        obvhs::BvhBuildParams::medium_build(),
        &mut Default::default(),
    );
    let mt: Vec<obvhs::triangle::Triangle> = cw
        .primitive_indices
        .iter()
        .map(|&i| {
            let t = tris[i as usize];
            obvhs::triangle::Triangle { v0: t[0].into(), v1: t[1].into(), v2: t[2].into() }
        })
        .collect();
    let mut mt_leaks = 0usize;

    for (k, &target) in targets.iter().enumerate() {
        // Inside: from the center half the time, else a random interior point.
        let inside = if k % 2 == 0 { center } else { center + unit3(&mut rng) * radius * 0.9 * rng.f32() };
        // Outside: 1.5 to 6 radii away, seeing the target at least at a
        // small angle (a target rounded a hair outside the edge could
        // otherwise be grazed past legitimately).
        let outside = loop {
            let o = center + unit3(&mut rng) * radius * (1.5 + 4.5 * rng.f32());
            if (o - target).normalize().dot((target - center).normalize()) > 0.1 {
                break o;
            }
        };
        for origin in [inside, outside] {
            let direction = target - origin;
            let ray = Ray { origin, direction };
            rays += 1;
            // The target lies on the surface at t ≈ 1: a closed mesh must be
            // hit at or before it (inside: the only way out is through it).
            match bvh.closest_hit(&ray, f32::INFINITY) {
                Some(h) if h.t <= 1.0 + 1e-4 => {}
                other => leaks.push((origin, target, other)),
            }
            if !bvh.occluded(&ray, 1.0 + 1e-4) {
                leaks.push((origin, target, None));
            }
            let mut hit = obvhs::ray::RayHit::none();
            let o = obvhs::ray::Ray::new(Vec3A::from(origin), Vec3A::from(direction), 0.0, 1.0 + 1e-4);
            if !cw.ray_traverse(o, &mut hit, |r, id| mt[id].intersect(r)) {
                mt_leaks += 1;
            }
        }
    }
    eprintln!("{rays} rays at edges/vertices; leaks: strahl {}, obvhs Möller–Trumbore {mt_leaks}", leaks.len());
    assert!(rays >= 1_000_000, "only {rays} rays");
    assert!(
        leaks.is_empty(),
        "{} of {rays} rays slipped through, e.g. {:?}",
        leaks.len(),
        &leaks[..leaks.len().min(5)]
    );
}
