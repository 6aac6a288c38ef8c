//! Packet answers against single-ray answers, ray by ray, for every
//! kernel and packet width (8 rays: portable and AVX2; 16: AVX-512, AVX2
//! in two halves, and the portable code at 16 for the generic walk): random and adversarial rays (aimed at shared vertices and
//! edges, grazing planes, identical rays, lanes masked off, short
//! packets, incoherent groups), closest hits and shadow rays.
use glam::Vec3;

use super::PacketKernel;
use super::prep::{Lanes, PacketPrep, WIDE, WIDTH};
use crate::brute_force_tests::{random_ray, scene, t_of};
use crate::node::tests::random_node;
use crate::traverse::Portable;
use crate::{Bvh, Hit, Ray};

fn key(h: Option<Hit>) -> Option<(u32, u32, u32, u32)> {
    h.map(|h| (h.triangle, h.t.to_bits(), h.u.to_bits(), h.v.to_bits()))
}

/// A flat grid of unit squares at z = 0 (two triangles each, shared
/// vertices exact): rays aimed at its vertices meet six triangles at the
/// same `t`.
fn grid(n: i32) -> Vec<[Vec3; 3]> {
    let mut tris = Vec::new();
    for i in -n..n {
        for j in -n..n {
            let p = |a: i32, b: i32| Vec3::new(a as f32, b as f32, 0.0);
            tris.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
            tris.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
        }
    }
    tris
}

fn v3(rng: &mut fastrand::Rng, s: f32) -> Vec3 {
    Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5) * s
}

/// Groups of up to `width` rays of many kinds; each comes with a `t_max`.
fn packets(rng: &mut fastrand::Rng, count: usize, width: usize) -> Vec<(Vec<Ray>, f32)> {
    let mut out = Vec::new();
    for _ in 0..count {
        let len = if rng.u32(0..6) == 0 { rng.usize(1..=width) } else { width };
        let t_max = match rng.u32(0..4) {
            0 => rng.f32() * 40.0,
            _ => f32::INFINITY,
        };
        let origin = v3(rng, 30.0) + Vec3::Z * 12.0;
        let rays: Vec<Ray> = match rng.u32(0..7) {
            // A camera tile: one origin, directions a few pixels apart.
            0 => {
                let aim = v3(rng, 10.0);
                let spread = 10f32.powi(rng.i32(-4..0));
                (0..len).map(|_| Ray { origin, direction: (aim - origin).normalize() + v3(rng, spread) }).collect()
            }
            // Aimed exactly at grid vertices and edge midpoints.
            1 => (0..len)
                .map(|_| {
                    let (a, b) = (rng.i32(-6..6) as f32, rng.i32(-6..6) as f32);
                    let target = match rng.u32(0..3) {
                        0 => Vec3::new(a, b, 0.0),
                        1 => Vec3::new(a + 0.5, b, 0.0),
                        _ => Vec3::new(a + 0.5, b + 0.5, 0.0),
                    };
                    let o = if rng.bool() { origin } else { target + Vec3::new(0.0, 0.0, 5.0) + v3(rng, 0.001) };
                    Ray { origin: o, direction: target - o }
                })
                .collect(),
            // Grazing: in the plane of the grid or of the z quads.
            2 => {
                let z = [0.0, -2.5, 0.25 * rng.i32(0..20) as f32 - 2.5][rng.usize(0..3)];
                let o = Vec3::new(-20.0, rng.f32() * 4.0 - 2.0, z);
                (0..len)
                    .map(|_| Ray {
                        origin: o + Vec3::Y * rng.f32() * 0.01,
                        direction: Vec3::new(1.0, rng.f32() * 0.1, 0.0),
                    })
                    .collect()
            }
            // Identical rays.
            3 => vec![Ray { origin, direction: v3(rng, 1.0) }; len],
            // Lanes masked off: zero and non-finite rays among valid ones.
            4 => (0..len)
                .map(|i| match i % 3 {
                    0 => Ray { origin, direction: Vec3::ZERO },
                    1 if rng.bool() => Ray { origin: Vec3::new(f32::NAN, 0.0, 0.0), direction: Vec3::X },
                    _ => Ray { origin, direction: (v3(rng, 6.0) - origin) },
                })
                .collect(),
            // Shadow-like: many origins toward one point.
            5 => {
                let light = v3(rng, 20.0) + Vec3::Z * 20.0;
                (0..len)
                    .map(|_| {
                        let o = v3(rng, 8.0);
                        Ray { origin: o, direction: light - o }
                    })
                    .collect()
            }
            // Incoherent: random rays of any kind.
            _ => (0..len).map(|_| random_ray(rng).0).collect(),
        };
        out.push((rays, t_max));
    }
    out
}

fn check_closest(bvh: &Bvh, groups: &[(Vec<Ray>, f32)]) -> usize {
    let mut hits = 0;
    for (rays, t_max) in groups {
        let mut got = vec![None; rays.len()];
        bvh.closest_hits_coherent(rays, rays.len(), *t_max, &mut got);
        for (ray, g) in rays.iter().zip(&got) {
            let want = bvh.closest_hit(ray, *t_max);
            assert_eq!(key(*g), key(want), "{ray:?} t_max {t_max}");
            hits += want.is_some() as usize;
        }
    }
    hits
}

fn check_occluded(bvh: &Bvh, groups: &[(Vec<Ray>, f32)], rng: &mut fastrand::Rng) -> usize {
    let mut blocked = 0;
    for (rays, _) in groups {
        let limits: Vec<f32> = rays
            .iter()
            .map(|_| match rng.u32(0..6) {
                0 => f32::INFINITY,
                1 => 0.0,
                2 => f32::NAN,
                _ => rng.f32() * 2.0,
            })
            .collect();
        let mut got = vec![false; rays.len()];
        bvh.occluded_coherent(rays, rays.len(), &limits, &mut got);
        for ((ray, &t), &g) in rays.iter().zip(&limits).zip(&got) {
            let want = bvh.occluded(ray, t);
            assert_eq!(g, want, "{ray:?} t_max {t}");
            blocked += want as usize;
        }
    }
    blocked
}

/// Every kernel this CPU has (16-ray packets, through AVX-512 or two AVX2
/// halves; then 8-ray AVX2 packets; then the portable kernel), and the
/// deep-stack path.
#[test]
fn packets_equal_single_rays() {
    let mut rng = fastrand::Rng::with_seed(31);
    let mut tris = scene(&mut rng, 3_000);
    tris.extend(grid(8));
    let groups = packets(&mut rng, 1_500, WIDE);
    let mut bvh = Bvh::build(&tris);
    assert!(bvh.packets_ok);
    let formed = groups.iter().filter(|(rays, _)| PacketPrep::<WIDE>::new(rays, bvh.corners).is_ok()).count();
    assert!(formed > groups.len() / 2, "only {formed} of {} groups form packets", groups.len());
    for pass in 0..4 {
        if pass == 1 {
            bvh.force_narrow_packets();
            assert_eq!(bvh.packet_width(WIDE), WIDTH);
        }
        if pass == 2 {
            bvh.force_portable_kernel();
        }
        if pass == 3 {
            let depth = bvh.stats().max_depth;
            bvh.force_deep_stack(crate::traverse::stack_need(depth));
        }
        let hits = check_closest(&bvh, &groups);
        assert!(hits > 3_000, "pass {pass}: only {hits} hits, test too weak");
        let blocked = check_occluded(&bvh, &groups, &mut rng);
        assert!(blocked > 1_000, "pass {pass}: only {blocked} blocked, test too weak");
    }
}

/// Rays at shared grid vertices do meet several triangles at exactly the
/// same `t`: the tie rule, not the visiting order, picks the triangle.
#[test]
fn vertex_ties_are_exercised() {
    let tris = grid(4);
    let bvh = Bvh::build(&tris);
    let mut ties = 0;
    for a in -3..3 {
        for b in -3..3 {
            let target = Vec3::new(a as f32, b as f32, 0.0);
            let ray = Ray { origin: target + Vec3::Z * 3.0, direction: -Vec3::Z };
            let h = bvh.closest_hit(&ray, f32::INFINITY).expect("vertex hit");
            let same_t = (0..tris.len() as u32).filter(|&i| t_of(&tris, i, &ray) == Some(h.t)).count();
            ties += (same_t > 1) as usize;
        }
    }
    assert!(ties > 10, "{ties}");
}

/// The per-ray lane test accepts exactly the children the single-ray box
/// test accepts, with the same entry distance; the interval test keeps
/// every one of them.
fn check_lanes<const W: usize, K: PacketKernel<W>>(k: K) {
    let mut rng = fastrand::Rng::with_seed(41);
    let mut accepted = 0;
    for _ in 0..20_000 {
        let n = random_node(&mut rng);
        let p0 = Vec3::from(n.p);
        let corners = (p0, p0 + Vec3::from(n.spacing()) * 255.0);
        let origin = p0 + v3(&mut rng, 4.0) * Vec3::from(n.spacing()) * 255.0;
        let aim = p0 + Vec3::new(rng.f32(), rng.f32(), rng.f32()) * Vec3::from(n.spacing()) * 255.0;
        let spread = 10f32.powi(rng.i32(-3..1));
        let rays: Vec<Ray> = (0..W)
            .map(|_| {
                let o = if rng.bool() { origin } else { origin + v3(&mut rng, spread) };
                Ray { origin: o, direction: (aim - o) + v3(&mut rng, spread) * (aim - o).length() }
            })
            .collect();
        let Ok(p) = PacketPrep::<W>::new(&rays, corners) else { continue };
        let t_max = Lanes(std::array::from_fn(|_| if rng.bool() { f32::INFINITY } else { rng.f32() * 3.0 }));
        let ub = t_max.0.iter().copied().fold(0.0, f32::max);
        let culled = k.cull(&n, &p, ub);
        let all: u8 = (0..8).filter(|&c| n.meta[c] != 0).map(|c| 1u8 << c).sum();
        let (hit, near) = k.lanes(&n, &p, all, p.valid, &t_max);
        for c in 0..8 {
            if n.meta[c] == 0 {
                continue;
            }
            let mut want_near = f32::INFINITY;
            for r in 0..W {
                if p.valid & (1 << r) == 0 {
                    continue;
                }
                let (bits, d) = k.node(&n, &p.ray(r), t_max.0[r]);
                let single = bits & n.child_bits(c) != 0;
                assert_eq!(hit[c] & (1 << r) != 0, single, "child {c} ray {r}: {n:?}");
                if single {
                    want_near = want_near.min(d[c]);
                    accepted += 1;
                    assert_ne!(culled & (1 << c), 0, "interval test dropped child {c} that ray {r} meets: {n:?}");
                }
            }
            assert_eq!(near[c].to_bits(), want_near.to_bits());
        }
    }
    assert!(accepted > 10_000, "{accepted}");
}

#[test]
fn portable_lane_and_interval_tests_agree_with_single_rays() {
    check_lanes::<WIDTH, _>(Portable);
    check_lanes::<WIDE, _>(Portable);
}

#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_lane_and_interval_tests_agree_with_single_rays() {
    if let Some(k) = crate::simd_x86::Avx2::detect() {
        check_lanes::<WIDTH, _>(k);
        check_lanes::<WIDE, _>(k);
    }
}

/// Runs only where the CPU has AVX-512F (elsewhere there is nothing to
/// test: the AVX-512 kernel is never chosen).
#[cfg(target_arch = "x86_64")]
#[test]
fn avx512_lane_and_interval_tests_agree_with_single_rays() {
    if let Some(k) = super::Avx512::detect() {
        check_lanes::<WIDE, _>(k);
    }
}

/// A packet's every field as bits (signed zeros told apart), for the
/// kernel fills' comparison.
fn prep_bits<const W: usize>(p: &PacketPrep<W>) -> Vec<u32> {
    let mut v = vec![p.valid];
    for r in (0..W).map(|r| p.ray(r)) {
        v.extend(
            r.org
                .iter()
                .chain(&r.inv4.0)
                .chain(&r.lo4.0)
                .chain(&r.hi4.0)
                .chain(&r.shear)
                .chain(&r.inv)
                .map(|x| x.to_bits()),
        );
        v.extend(r.k.iter().chain(&r.near).chain(&r.far).map(|&x| x as u32));
    }
    for l in p.inv.iter().chain(&p.lo).chain(&p.hi) {
        v.extend(l.0.iter().map(|x| x.to_bits()));
    }
    // The interval bounds need only be equal as numbers (a bound of ±0 is
    // the same bound).
    for x in p.inv_min.iter().chain(&p.inv_max).chain(&p.lo_min).chain(&p.hi_max) {
        v.push(if *x == 0.0 { 0 } else { x.to_bits() });
    }
    v.extend(p.near.iter().chain(&p.far).chain(&p.k).map(|&x| x as u32));
    for l in p.org.iter().chain(&p.shear) {
        v.extend(l.0.iter().map(|x| x.to_bits()));
    }
    v.push(p.shared_k as u32);
    v
}

/// Rays whose components probe `RayPrep::new`'s branches: ties between
/// the largest components, zero and tiny components, signed zeros,
/// negative dominant axes, huge and non-finite values.
fn awkward_rays(rng: &mut fastrand::Rng, width: usize) -> Vec<Ray> {
    let pick = |rng: &mut fastrand::Rng| -> f32 {
        match rng.u32(0..12) {
            0 => 0.0,
            1 => -0.0,
            2 => 1.0,
            3 => -1.0,
            4 => 1e-30,
            5 => -3e-13,
            6 => 1e30,
            7 if rng.u32(0..8) == 0 => f32::NAN,
            8 if rng.u32(0..8) == 0 => f32::INFINITY,
            _ => rng.f32() * 4.0 - 2.0,
        }
    };
    let base = Ray { origin: v3(rng, 20.0), direction: v3(rng, 2.0) };
    (0..rng.usize(0..=width))
        .map(|_| {
            let mut r = base;
            for a in 0..3 {
                if rng.u32(0..3) == 0 {
                    r.direction[a] = pick(rng);
                }
                if rng.u32(0..6) == 0 {
                    r.origin[a] = pick(rng);
                }
            }
            r
        })
        .collect()
}

/// `k`'s packet fill against the portable one, bit for bit.
fn check_fill<const W: usize, K: PacketKernel<W>>(k: K) {
    let mut rng = fastrand::Rng::with_seed(7);
    let corners = (Vec3::new(-40.0, -30.0, -5.0), Vec3::new(35.0, 44.0, 9.0));
    let (mut formed, mut empty, mut incoherent) = (0, 0, 0);
    let mut groups: Vec<Vec<Ray>> = packets(&mut rng, 3000, W).into_iter().map(|(r, _)| r).collect();
    groups.extend((0..20_000).map(|_| awkward_rays(&mut rng, W)));
    for rays in &groups {
        let (mut a, mut b) = (PacketPrep::<W>::blank(), PacketPrep::<W>::blank());
        let ra = a.fill_portable(rays, corners);
        let rb = k.fill(&mut b, rays, corners);
        match (ra, rb) {
            (Ok(()), Ok(())) => {
                formed += 1;
                assert_eq!(prep_bits(&a), prep_bits(&b), "{rays:?}");
            }
            (Err(super::NoPacket::Empty), Err(super::NoPacket::Empty)) => empty += 1,
            (Err(super::NoPacket::Incoherent), Err(super::NoPacket::Incoherent)) => incoherent += 1,
            _ => panic!("the fills disagree on whether {rays:?} is a packet"),
        }
    }
    assert!(formed > 2000 && empty > 100 && incoherent > 1000, "{formed} {empty} {incoherent}");
}

#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_packet_fill_is_the_portable_one_bit_for_bit() {
    if let Some(k) = crate::simd_x86::Avx2::detect() {
        check_fill::<WIDTH, _>(k);
        check_fill::<WIDE, _>(k);
    }
}

/// Runs only where the CPU has AVX-512F.
#[cfg(target_arch = "x86_64")]
#[test]
fn avx512_packet_fill_is_the_portable_one_bit_for_bit() {
    if let Some(k) = super::Avx512::detect() {
        check_fill::<WIDE, _>(k);
    }
}

/// Rays aimed at points of a triangle's edges, where the `f32` edge
/// function is often exactly zero and the kernel must redo it in `f64` as
/// the single-ray test does: `k`'s triangle test against
/// `intersect_lane`, lane by lane. Returns how many lanes took the redo
/// with an `f64` answer that differs from zero (the cases that test it).
fn check_edge_rays<const W: usize, K: PacketKernel<W>>(k: K) -> usize {
    use crate::layout::TriBlock;
    use crate::watertight::{edge_functions_f64, intersect_lane};
    let mut rng = fastrand::Rng::with_seed(53);
    let mut redone = 0;
    for _ in 0..4_000 {
        let tri = [v3(&mut rng, 10.0), v3(&mut rng, 10.0), v3(&mut rng, 10.0)];
        let mut block = TriBlock::default();
        block.set(1, &tri);
        let origin = v3(&mut rng, 10.0) + Vec3::Z * 20.0;
        let rays: Vec<Ray> = (0..W)
            .map(|_| {
                let e = rng.usize(0..3);
                let (a, b) = (tri[e], tri[(e + 1) % 3]);
                let o = if rng.bool() { origin } else { origin + v3(&mut rng, 1.0) };
                Ray { origin: o, direction: a + (b - a) * rng.f32() - o }
            })
            .collect();
        let Ok(p) = PacketPrep::<W>::new(&rays, (Vec3::splat(-10.0), Vec3::splat(30.0))) else { continue };
        let t_max = Lanes([f32::INFINITY; W]);
        let got = k.triangle(&block, 1, &p, p.valid, &t_max);
        for r in 0..W {
            if p.valid & (1 << r) == 0 {
                continue;
            }
            let ray = p.ray(r);
            let want = intersect_lane(&block, 1, &ray, f32::INFINITY);
            let bits = |h: Option<LaneHit>| h.map(|h| (h.t.to_bits(), h.u.to_bits(), h.v.to_bits()));
            let mine = (got.mask & (1 << r) != 0).then(|| LaneHit { t: got.t.0[r], u: got.u.0[r], v: got.v.0[r] });
            assert_eq!(bits(mine), bits(want), "ray {r} of {rays:?} at {tri:?}");
            // The f32 edge functions, as `intersect_lane` makes them.
            let [kx, ky, kz] = ray.k.map(usize::from);
            let s = |v: usize| {
                let az = tri[v][kz] - ray.org[kz];
                ((tri[v][kx] - ray.org[kx]) - ray.shear[0] * az, (tri[v][ky] - ray.org[ky]) - ray.shear[1] * az)
            };
            let ((ax, ay), (bx, by), (cx, cy)) = (s(0), s(1), s(2));
            let f32s = [cx * by - cy * bx, ax * cy - ay * cx, bx * ay - by * ax];
            let f64s = edge_functions_f64(ax, ay, bx, by, cx, cy);
            redone += usize::from(f32s.contains(&0.0) && f32s != f64s);
        }
    }
    redone
}

use crate::watertight::LaneHit;

#[test]
fn edge_rays_take_the_exact_edge_test_portable() {
    for n in [check_edge_rays::<WIDTH, _>(Portable), check_edge_rays::<WIDE, _>(Portable)] {
        assert!(n > 100, "only {n} lanes needed the f64 edge test: test too weak");
    }
}

#[cfg(target_arch = "x86_64")]
#[test]
fn edge_rays_take_the_exact_edge_test_avx2() {
    if let Some(k) = crate::simd_x86::Avx2::detect() {
        for n in [check_edge_rays::<WIDTH, _>(k), check_edge_rays::<WIDE, _>(k)] {
            assert!(n > 100, "only {n} lanes needed the f64 edge test: test too weak");
        }
    }
}

/// Runs only where the CPU has AVX-512F.
#[cfg(target_arch = "x86_64")]
#[test]
fn edge_rays_take_the_exact_edge_test_avx512() {
    if let Some(k) = super::Avx512::detect() {
        let n = check_edge_rays::<WIDE, _>(k);
        assert!(n > 100, "only {n} lanes needed the f64 edge test: test too weak");
    }
}

/// `k`'s [`PacketKernel::reaching`] against the portable definition, bit
/// for bit: random ray masks, limits around the entry distance (equal,
/// one ulp either side, infinite, NaN, zero) and distances.
fn check_reaching<const W: usize, K: PacketKernel<W>>(k: K) {
    let mut rng = fastrand::Rng::with_seed(11);
    let mut some = 0;
    for _ in 0..50_000 {
        let dist = match rng.u32(0..4) {
            0 => 0.0,
            1 => f32::INFINITY,
            _ => rng.f32() * 10.0,
        };
        let grown = Lanes(std::array::from_fn(|_| {
            // A limit g reaches dist where dist <= g·(1 + T_SLACK).
            let at = dist / (1.0 + crate::node::T_SLACK);
            match rng.u32(0..8) {
                0 => at,
                1 => f32::from_bits(at.to_bits().saturating_add(1)),
                2 => f32::from_bits(at.to_bits().saturating_sub(1)),
                3 => f32::INFINITY,
                4 => f32::NAN,
                5 => 0.0,
                _ => rng.f32() * 12.0,
            }
        }));
        let rays = rng.u32(..) & super::prep::first_lanes(W);
        let (want, got) = (super::closest::reaching(rays, dist, &grown), k.reaching(rays, dist, &grown));
        assert_eq!((want.0, want.1.to_bits()), (got.0, got.1.to_bits()), "{rays:b} {dist} {:?}", grown.0);
        some += usize::from(want.0 != 0);
    }
    assert!(some > 10_000, "{some}");
}

#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_reaching_is_the_portable_one() {
    if let Some(k) = crate::simd_x86::Avx2::detect() {
        check_reaching::<WIDTH, _>(k);
        check_reaching::<WIDE, _>(k);
    }
}

/// Runs only where the CPU has AVX-512F.
#[cfg(target_arch = "x86_64")]
#[test]
fn avx512_reaching_is_the_portable_one() {
    if let Some(k) = super::Avx512::detect() {
        check_reaching::<WIDE, _>(k);
    }
}
