//! Traversal alone, on the bench scene's own camera samples: packets of a
//! pixel's samples (`Bvh::closest_hits_coherent`, `occluded_coherent`)
//! against the single-ray walks (`closest_hits`' interleaved pairs, and
//! `occluded` ray by ray), on one thread, in rays per second. Packets of
//! 16 rays (AVX-512, or two AVX2 halves) and of 8 (AVX2) are timed
//! alternately; the ratio is the width the renderer takes for that sample
//! count (`Bvh::packet_width`) against single rays.
//!
//! `cargo bench --bench bundles` (release). The scene is
//! `target/bench/dragon.glb` (`python3 bench/make_scene.py` writes it) or
//! the file in `STRAHL_BENCH_SCENE`. Rays: the renderer's own camera rays
//! at 1920×1080 (every pixel at 1 spp; every 4th row at 16 spp, a pixel's
//! samples consecutive, as the row renderer traces them), then from each
//! hit one shadow ray toward the first light, made as the renderer makes
//! it. Each figure is the median of `BENCH_RUNS` (default 5) runs; the
//! packet answers are checked against the single-ray ones first.
//! `BENCH_QUALITY=fast|high` builds the tree with that preset instead of
//! the renderer's (`Balanced`).
use std::path::PathBuf;
use std::time::Instant;

use strahl_accel::{BuildQuality, Bvh, Hit, Ray, offset_ray_origin};
use strahl_scene::{LoadOptions, load};
use strahl_shade::{CameraRays, LightSample, pixel_samples};

const WIDTH: u32 = 1920;
const HEIGHT: u32 = 1080;
/// Rays per call, as the row renderer's chunks.
const CHUNK: usize = 256;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time(runs: usize, mut f: impl FnMut()) -> f64 {
    median(
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn main() {
    let runs = std::env::var("BENCH_RUNS").ok().and_then(|s| s.parse().ok()).unwrap_or(5);
    let path = std::env::var_os("STRAHL_BENCH_SCENE")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/bench/dragon.glb"));
    if !path.exists() {
        eprintln!("no bench scene at {} (python3 bench/make_scene.py writes it)", path.display());
        return;
    }
    let scene = load(&path, &LoadOptions::default()).expect("the bench scene loads");
    let quality = match std::env::var("BENCH_QUALITY").as_deref() {
        Ok("fast") => BuildQuality::Fast,
        Ok("high") => BuildQuality::High,
        _ => BuildQuality::Balanced,
    };
    let bvh = Bvh::build_with(scene.positions(), quality);
    // The same tree with 8-ray packets, where `bvh` takes 16 for groups of
    // 16 rays.
    let narrow = (bvh.packet_width(16) != 8).then(|| {
        let mut b = Bvh::build_with(scene.positions(), quality);
        b.force_narrow_packets();
        b
    });
    let camera = CameraRays::new(scene.active_camera(), WIDTH, HEIGHT);
    let light = scene.lights().first().expect("the bench scene has a light");
    println!("bundles: {} triangles ({quality:?} build), medians of {runs} runs, one thread", scene.positions().len());
    println!(
        "{:>4} {:>8} | {:>12} {:>12} {:>12} {:>7} | {:>12} {:>12} {:>12} {:>7}",
        "spp", "rays", "closest 16", "closest 8", "closest 1", "ratio", "shadow 16", "shadow 8", "shadow 1", "ratio"
    );
    for (spp, row_step) in [(1u32, 1u32), (16, 4)] {
        let mut rays = Vec::new();
        for j in (0..HEIGHT).step_by(row_step as usize) {
            for i in 0..WIDTH {
                pixel_samples(i, j, spp, |u, v| rays.push(camera.ray(i, j, u, v)));
            }
        }
        let mut single: Vec<Option<Hit>> = vec![None; rays.len()];
        let mut packet = single.clone();
        let closest_single = time(runs, || {
            for (r, o) in rays.chunks(CHUNK).zip(single.chunks_mut(CHUNK)) {
                bvh.closest_hits(r, f32::INFINITY, o);
            }
        });
        let mut closest_packet = Vec::new();
        let mut closest_narrow = Vec::new();
        for _ in 0..runs {
            closest_packet.push(time(1, || {
                for (r, o) in rays.chunks(CHUNK).zip(packet.chunks_mut(CHUNK)) {
                    bvh.closest_hits_coherent(r, 16, f32::INFINITY, o);
                }
            }));
            assert!(single == packet, "packet hits differ from single-ray hits");
            if let Some(b) = &narrow {
                closest_narrow.push(time(1, || {
                    for (r, o) in rays.chunks(CHUNK).zip(packet.chunks_mut(CHUNK)) {
                        b.closest_hits_coherent(r, 16, f32::INFINITY, o);
                    }
                }));
                assert!(single == packet, "8-ray packet hits differ from single-ray hits");
            }
        }

        // Shadow rays as the renderer makes them (`render::shadow_ray`).
        let (mut shadow, mut limits) = (Vec::new(), Vec::new());
        for h in single.iter().flatten() {
            let [v0, v1, v2] = scene.positions()[h.triangle as usize];
            let p = v0 * (1.0 - h.u - h.v) + v1 * h.u + v2 * h.v;
            let ng = (v1 - v0).cross(v2 - v0).normalize_or_zero();
            let Some(s) = LightSample::try_new(light, p) else { continue };
            let side = if ng.dot(s.l) >= 0.0 { ng } else { -ng };
            let origin = offset_ray_origin(p, side);
            if s.distance.is_infinite() {
                shadow.push(Ray { origin, direction: s.l });
                limits.push(f32::INFINITY);
            } else {
                shadow.push(Ray { origin, direction: p + s.l * s.distance - origin });
                limits.push(1.0);
            }
        }
        let mut blocked_single = vec![false; shadow.len()];
        let mut blocked_packet = blocked_single.clone();
        let shadow_single = time(runs, || {
            for ((r, &t), o) in shadow.iter().zip(&limits).zip(blocked_single.iter_mut()) {
                *o = bvh.occluded(r, t);
            }
        });
        let mut shadow_packet = Vec::new();
        let mut shadow_narrow = Vec::new();
        for _ in 0..runs {
            for (b, times) in [(Some(&bvh), &mut shadow_packet), (narrow.as_ref(), &mut shadow_narrow)] {
                let Some(b) = b else { continue };
                times.push(time(1, || {
                    for ((r, t), o) in
                        shadow.chunks(CHUNK).zip(limits.chunks(CHUNK)).zip(blocked_packet.chunks_mut(CHUNK))
                    {
                        b.occluded_coherent(r, 16, t, o);
                    }
                }));
                assert!(blocked_single == blocked_packet, "packet shadow answers differ from single-ray ones");
            }
        }
        let (closest_packet, shadow_packet) = (median(closest_packet), median(shadow_packet));
        let m = |n: usize, s: f64| n as f64 / s / 1e6;
        let narrow_rate = |n: usize, v: &[f64]| if v.is_empty() { f64::NAN } else { m(n, median(v.to_vec())) };
        // The renderer's width for this sample count.
        let taken = |wide: f64, narrow: &[f64]| {
            if bvh.packet_width(spp as usize) == 8 && !narrow.is_empty() { median(narrow.to_vec()) } else { wide }
        };
        let (n, ns) = (rays.len(), shadow.len());
        println!(
            "{spp:>4} {n:>8} | {:>8.2} M/s {:>8.2} M/s {:>8.2} M/s {:>6.2}x | {:>8.2} M/s {:>8.2} M/s {:>8.2} M/s {:>6.2}x",
            m(n, closest_packet),
            narrow_rate(n, &closest_narrow),
            m(n, closest_single),
            closest_single / taken(closest_packet, &closest_narrow),
            m(ns, shadow_packet),
            narrow_rate(ns, &shadow_narrow),
            m(ns, shadow_single),
            shadow_single / taken(shadow_packet, &shadow_narrow),
        );
    }
}
