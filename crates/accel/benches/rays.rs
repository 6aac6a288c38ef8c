//! Ray throughput and build time of strahl-accel against obvhs' own
//! single-ray traversal (its Möller–Trumbore test), on the same rays.
//!
//! `cargo bench -p strahl-accel --bench rays` (release). Scenes: a ~1M
//! triangle procedural heightfield, and the Stanford dragon if
//! `../shared/assets/large/stanford-dragon/dragon_vrip.glb` (relative to
//! the workspace) exists. Rays: a 1920×1080 pinhole camera, one primary
//! ray per pixel, then one shadow ray toward a point light from each
//! primary hit. Every number is the median of several runs. "strahl
//! packets" is the Balanced tree queried through `closest_hits_coherent`
//! and `occluded_coherent` (8 neighbouring rays per packet).
//!
//! Environment: `BENCH_RUNS` (default 5) runs per timing;
//! `BENCH_DUMP=dir` writes each scene's rays to `dir` for
//! `benches/embree_rays.py`.
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::{Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ray::{Ray as ORay, RayHit};
use obvhs::triangle::Triangle;
use rayon::prelude::*;
use strahl_accel::{BuildQuality, Bvh, Ray, offset_ray_origin};

const WIDTH: usize = 1920;
const HEIGHT: usize = 1080;

fn runs() -> usize {
    std::env::var("BENCH_RUNS").ok().and_then(|s| s.parse().ok()).unwrap_or(5)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median seconds of `runs` calls of `f`.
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

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap()
}

struct Scene {
    name: String,
    triangles: Vec<[Vec3; 3]>,
    eye: Vec3,
    target: Vec3,
    light: Vec3,
}

/// A 708×708-vertex grid of rolling hills: 1,000,000 triangles.
fn heightfield() -> Scene {
    let n = 708;
    let h = |i: usize, j: usize| {
        let (x, z) = (i as f32 / n as f32 * 100.0, j as f32 / n as f32 * 100.0);
        let y = 3.0 * (x * 0.21).sin() * (z * 0.17).cos()
            + 1.2 * (x * 0.9 + z * 0.4).sin()
            + 0.3 * (x * 2.3).cos() * (z * 3.1).sin();
        Vec3::new(x, y, z)
    };
    let mut triangles = Vec::with_capacity(2 * (n - 1) * (n - 1));
    for i in 0..n - 1 {
        for j in 0..n - 1 {
            triangles.push([h(i, j), h(i + 1, j), h(i + 1, j + 1)]);
            triangles.push([h(i, j), h(i + 1, j + 1), h(i, j + 1)]);
        }
    }
    triangles.truncate(1_000_000);
    Scene {
        name: format!("heightfield {}k", triangles.len() / 1000),
        triangles,
        eye: Vec3::new(50.0, 40.0, -25.0),
        target: Vec3::new(50.0, 0.0, 45.0),
        light: Vec3::new(-30.0, 60.0, 20.0),
    }
}

/// All triangles of a glTF file, in world space.
fn load_gltf(path: &Path) -> Vec<[Vec3; 3]> {
    let (doc, buffers, _) = gltf::import(path).expect("load glTF");
    let mut out = Vec::new();
    fn walk(node: gltf::Node, parent: glam::Mat4, buffers: &[gltf::buffer::Data], out: &mut Vec<[Vec3; 3]>) {
        let m = parent * glam::Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                let r = prim.reader(|b| Some(&buffers[b.index()]));
                let pos: Vec<Vec3> = r.read_positions().unwrap().map(|p| m.transform_point3(Vec3::from(p))).collect();
                let idx: Vec<u32> = match r.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..pos.len() as u32).collect(),
                };
                out.extend(idx.chunks_exact(3).map(|t| [pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]]));
            }
        }
        for c in node.children() {
            walk(c, m, buffers, out);
        }
    }
    for scene in doc.scenes() {
        for node in scene.nodes() {
            walk(node, glam::Mat4::IDENTITY, &buffers, &mut out);
        }
    }
    out
}

fn dragon() -> Option<Scene> {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets/large/stanford-dragon/dragon_vrip.glb");
    if !path.exists() {
        eprintln!("(skipping the dragon: {} not found)", path.display());
        return None;
    }
    let triangles = load_gltf(&path);
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for t in &triangles {
        for p in t {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    let c = (lo + hi) * 0.5;
    let r = (hi - lo).length() * 0.5;
    Some(Scene {
        name: format!("dragon {}k", triangles.len() / 1000),
        triangles,
        eye: c + Vec3::new(0.3, 0.35, 1.0).normalize() * r * 2.2,
        target: c,
        light: c + Vec3::new(-1.0, 2.0, 1.5) * r * 2.0,
    })
}

/// One ray per pixel, row by row, unit directions.
fn camera_rays(s: &Scene) -> Vec<Ray> {
    let fwd = (s.target - s.eye).normalize();
    let right = fwd.cross(Vec3::Y).normalize();
    let up = right.cross(fwd);
    let tan = (40f32.to_radians() * 0.5).tan();
    let aspect = WIDTH as f32 / HEIGHT as f32;
    let mut rays = Vec::with_capacity(WIDTH * HEIGHT);
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let sx = ((x as f32 + 0.5) / WIDTH as f32 * 2.0 - 1.0) * tan * aspect;
            let sy = (1.0 - (y as f32 + 0.5) / HEIGHT as f32 * 2.0) * tan;
            rays.push(Ray { origin: s.eye, direction: (fwd + right * sx + up * sy).normalize() });
        }
    }
    rays
}

/// From each primary hit, a segment to the light (t in (0, 1)).
fn shadow_rays(s: &Scene, bvh: &Bvh, primary: &[Ray]) -> Vec<Ray> {
    primary
        .par_iter()
        .filter_map(|r| {
            let h = bvh.closest_hit(r, f32::INFINITY)?;
            let [a, b, c] = s.triangles[h.triangle as usize];
            let p = a * (1.0 - h.u - h.v) + b * h.u + c * h.v;
            let mut n = (b - a).cross(c - a);
            if n.dot(s.light - p) < 0.0 {
                n = -n;
            }
            let origin = offset_ray_origin(p, n);
            Some(Ray { origin, direction: s.light - origin })
        })
        .collect()
}

/// Process CPU seconds (user + system), to see through time lost to other
/// processes on a shared machine (valid for the 1-thread runs, where only
/// one thread works).
fn cpu_seconds() -> f64 {
    // SAFETY: rusage is plain integers, for which all zeros is a valid value.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `u` is a valid, writable rusage; getrusage only writes it.
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(u.ru_utime) + tv(u.ru_stime)
}

fn dump(dir: &Path, s: &Scene, primary: &[Ray], shadow: &[Ray]) {
    std::fs::create_dir_all(dir).unwrap();
    let tag = s.name.split(' ').next().unwrap();
    let f32s = |v: &mut Vec<u8>, xs: &[f32]| xs.iter().for_each(|x| v.extend_from_slice(&x.to_le_bytes()));
    let mut tri = Vec::new();
    for t in &s.triangles {
        for p in t {
            f32s(&mut tri, &p.to_array());
        }
    }
    std::fs::write(dir.join(format!("{tag}.tris.f32")), tri).unwrap();
    for (name, rays) in [("primary", primary), ("shadow", shadow)] {
        let mut v = Vec::new();
        for r in rays {
            f32s(&mut v, &r.origin.to_array());
            f32s(&mut v, &r.direction.to_array());
        }
        std::fs::write(dir.join(format!("{tag}.{name}.f32")), v).unwrap();
    }
}

/// One implementation under test.
enum Accel {
    Strahl(Bvh),
    /// The same BVH queried with the packet calls, 8 neighbouring rays
    /// at a time (camera rays of one image row; shadow rays of
    /// neighbouring hits toward the one light).
    StrahlPackets(Bvh),
    Obvhs {
        cw: obvhs::cwbvh::CwBvh,
        ordered: Vec<Triangle>,
    },
}

fn oray(r: &Ray, t_max: f32) -> ORay {
    ORay::new(Vec3A::from(r.origin), Vec3A::from(r.direction), 0.0, t_max)
}

impl Accel {
    fn hit(&self, r: &Ray) -> bool {
        match self {
            Accel::Strahl(b) | Accel::StrahlPackets(b) => b.closest_hit(r, f32::INFINITY).is_some(),
            Accel::Obvhs { cw, ordered } => {
                let mut hit = RayHit::none();
                cw.ray_traverse(oray(r, f32::INFINITY), &mut hit, |ray, id| ordered[id].intersect(ray))
            }
        }
    }
    fn blocked(&self, r: &Ray) -> bool {
        match self {
            Accel::Strahl(b) | Accel::StrahlPackets(b) => b.occluded(r, 1.0),
            Accel::Obvhs { cw, ordered } => !cw.ray_traverse_miss(oray(r, 1.0), |ray, id| ordered[id].intersect(ray)),
        }
    }
    /// Hits (or blocked shadow rays) among `rays`.
    fn count(&self, rays: &[Ray], shadow: bool) -> usize {
        match self {
            Accel::StrahlPackets(b) if shadow => {
                let mut out = vec![false; rays.len()];
                b.occluded_coherent(rays, 1, &vec![1.0; rays.len()], &mut out);
                out.iter().filter(|&&x| x).count()
            }
            Accel::StrahlPackets(b) => {
                let mut out = vec![None; rays.len()];
                b.closest_hits_coherent(rays, 1, f32::INFINITY, &mut out);
                out.iter().filter(|h| h.is_some()).count()
            }
            _ => rays.iter().filter(|r| if shadow { self.blocked(r) } else { self.hit(r) }).count(),
        }
    }
    fn bytes(&self) -> usize {
        match self {
            Accel::Strahl(b) | Accel::StrahlPackets(b) => b.memory_bytes(),
            Accel::Obvhs { cw, ordered } => {
                cw.nodes.len() * 80 + cw.primitive_indices.len() * 4 + ordered.len() * size_of::<Triangle>()
            }
        }
    }
}

struct Row {
    what: String,
    accel: Accel,
    build: [f64; 2],
    /// Per run: [primary, shadow] × [1 thread, 2 threads] wall seconds,
    /// and the 1-thread CPU seconds.
    wall: Vec<[[f64; 2]; 2]>,
    cpu: Vec<[f64; 2]>,
}

fn obvhs_build(tris: &[Triangle]) -> obvhs::cwbvh::CwBvh {
    build_cwbvh_from_tris(tris, BvhBuildParams::medium_build(), &mut Default::default())
}

/// Builds every implementation, then times them; also returns the
/// primary and shadow ray counts.
fn bench_scene(s: &Scene, runs: usize) -> (Vec<Row>, [usize; 2]) {
    let primary = camera_rays(s);
    let pools = [pool(1), pool(2)];
    let mut rows = Vec::new();
    let builds = runs.min(3);

    for quality in BuildQuality::ALL {
        let build =
            pools.each_ref().map(|p| p.install(|| time(builds, || drop(Bvh::build_with(&s.triangles, quality)))));
        let bvh = pools[1].install(|| Bvh::build_with(&s.triangles, quality));
        if quality == BuildQuality::Balanced {
            eprintln!("  {quality:?}: {:?}", bvh.stats());
        }
        let simd = if bvh.stats().simd { "" } else { " (portable)" };
        rows.push(Row {
            what: format!("strahl {quality:?}{simd}"),
            accel: Accel::Strahl(bvh),
            build,
            wall: vec![],
            cpu: vec![],
        });
    }
    // The packet queries on a Balanced tree (its build time is the row's above).
    let build = rows[1].build;
    let bvh = pools[1].install(|| Bvh::build(&s.triangles));
    rows.push(Row {
        what: "strahl packets".into(),
        accel: Accel::StrahlPackets(bvh),
        build,
        wall: vec![],
        cpu: vec![],
    });
    let tris: Vec<Triangle> =
        s.triangles.iter().map(|t| Triangle { v0: t[0].into(), v1: t[1].into(), v2: t[2].into() }).collect();
    let build = pools.each_ref().map(|p| p.install(|| time(builds, || drop(obvhs_build(&tris)))));
    let cw = pools[1].install(|| obvhs_build(&tris));
    // Triangles in BVH order, as obvhs' examples do.
    let ordered: Vec<Triangle> = cw.primitive_indices.iter().map(|&i| tris[i as usize]).collect();
    rows.push(Row {
        what: "obvhs medium_build".into(),
        accel: Accel::Obvhs { cw, ordered },
        build,
        wall: vec![],
        cpu: vec![],
    });

    let Accel::Strahl(reference) = &rows[1].accel else { unreachable!() };
    let shadow = pools[1].install(|| shadow_rays(s, reference, &primary));
    if let Ok(dir) = std::env::var("BENCH_DUMP") {
        dump(Path::new(&dir), s, &primary, &shadow);
    }

    // Where strahl and obvhs disagree on hit / miss (Möller–Trumbore leaks).
    let (a, b) = (&rows[1].accel, &rows.last().unwrap().accel);
    let (ours, theirs, differ) = pools[1].install(|| {
        primary
            .par_iter()
            .map(|r| {
                let (x, y) = (a.hit(r), b.hit(r));
                (x as usize, y as usize, (x != y) as usize)
            })
            .reduce(|| (0, 0, 0), |x, y| (x.0 + y.0, x.1 + y.1, x.2 + y.2))
    });
    eprintln!(
        "  primary rays {}, shadow rays {}; hits: strahl {ours}, obvhs {theirs}, differing {differ}",
        primary.len(),
        shadow.len()
    );

    // Interleaved: every run times every implementation, so load from
    // other processes spreads evenly over them.
    for _ in 0..runs {
        for row in rows.iter_mut() {
            let accel = &row.accel;
            let mut wall = [[0.0; 2]; 2];
            let mut cpu = [0.0; 2];
            for (k, rays) in [&primary, &shadow].into_iter().enumerate() {
                for (t, p) in pools.iter().enumerate() {
                    let (w0, c0) = (Instant::now(), cpu_seconds());
                    let n = p.install(|| rays.par_chunks(1024).map(|c| accel.count(c, k == 1)).sum::<usize>());
                    std::hint::black_box(n);
                    wall[k][t] = w0.elapsed().as_secs_f64();
                    if t == 0 {
                        cpu[k] = cpu_seconds() - c0;
                    }
                }
            }
            row.wall.push(wall);
            row.cpu.push(cpu);
        }
    }
    (rows, [primary.len(), shadow.len()])
}

fn main() {
    // `cargo bench` passes `--bench`; ignore arguments.
    let runs = runs();
    let mut scenes = vec![heightfield()];
    scenes.extend(dragon());
    println!(
        "strahl-accel rays benchmark: {WIDTH}x{HEIGHT} primary + 1 shadow ray per hit, medians of {runs} runs ({} CPUs)",
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    );
    for s in &scenes {
        eprintln!("{}:", s.name);
        let (rows, [np, ns]) = bench_scene(s, runs);
        // Mrays/s from median seconds; "mix" is primary + shadow together.
        let rate = |r: &Row, k: usize, t: usize| {
            let n = [np, ns][k] as f64;
            n / median(r.wall.iter().map(|w| w[k][t]).collect()) / 1e6
        };
        let mix =
            |r: &Row, t: usize| (np + ns) as f64 / median(r.wall.iter().map(|w| w[0][t] + w[1][t]).collect()) / 1e6;
        let mix_cpu = |r: &Row| (np + ns) as f64 / median(r.cpu.iter().map(|c| c[0] + c[1]).collect()) / 1e6;
        let base = rows.last().unwrap();
        println!("\n{} ({} triangles; {np} primary, {ns} shadow rays)", s.name, s.triangles.len());
        println!(
            "{:<20} {:>8} {:>8} | {:>7} {:>7} | {:>7} {:>7} | {:>7} {:>7} {:>7} | {:>6} | {:>9} {:>9}",
            "", "build", "build", "prim", "prim", "shadow", "shadow", "mix", "mix", "mix", "", "mix 1t", "mix 1t cpu"
        );
        println!(
            "{:<20} {:>8} {:>8} | {:>7} {:>7} | {:>7} {:>7} | {:>7} {:>7} {:>7} | {:>6} | {:>9} {:>9}",
            "", "1t s", "2t s", "1t", "2t", "1t", "2t", "1t", "2t", "1t cpu", "B/tri", "/ obvhs", "/ obvhs"
        );
        for r in &rows {
            println!(
                "{:<20} {:>8.3} {:>8.3} | {:>7.2} {:>7.2} | {:>7.2} {:>7.2} | {:>7.2} {:>7.2} {:>7.2} | {:>6.1} | {:>8.2}x {:>8.2}x",
                r.what,
                r.build[0],
                r.build[1],
                rate(r, 0, 0),
                rate(r, 0, 1),
                rate(r, 1, 0),
                rate(r, 1, 1),
                mix(r, 0),
                mix(r, 1),
                mix_cpu(r),
                r.accel.bytes() as f64 / s.triangles.len() as f64,
                mix(r, 0) / mix(base, 0),
                mix_cpu(r) / mix_cpu(base),
            );
        }
        println!("(Mrays/s; median of {runs} interleaved runs; \"cpu\" = rays per process CPU second on 1 thread)");
    }
}
