//! The per-pixel loop and the shading of one hit (contract, Shading 1–9).
//!
//! Rows are traced in chunks of at most [`CHUNK_RAYS`] camera rays (a
//! pixel's samples in order, then the next pixel's), so a thread's
//! scratch is bounded whatever the width and sample count
//! ([`scratch_bytes_per_thread`]). Two row renderers share the shading
//! steps below: the plain one here (any scene), and the packet one in
//! `packet_row.rs` for the scenes [`RowPath::choose`] gives it.
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use strahl_accel::{Bvh, Hit, Ray, offset_ray_origin};
use strahl_scene::{Lightsource, Phong, Scene};

use crate::lighting::{LightSample, light_factor, phong_terms};
use crate::packet_row::PacketScratch;
use crate::sampling::PixelSampler;
use crate::texture_sample::TexelDecode;
use crate::{CameraRays, Film, RenderSettings, TextureDecode};

/// Camera rays traced per batch: bounds the per-thread scratch.
pub(crate) const CHUNK_RAYS: usize = 256;

/// How many rays a render traced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    pub camera: u64,
    pub shadow: u64,
}

/// Which row renderer runs. Both give the same bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowPath {
    /// One ray at a time (camera rays in interleaved pairs): any scene.
    Single,
    /// Camera and shadow rays in packets of 8 (`packet_row.rs`).
    Packets,
}

impl RowPath {
    /// Packets for the scenes they serve: opaque, single-level geometry
    /// with the plain closest-hit and shadow queries (today every scene;
    /// a scene needing any-hit filters or instances must take `Single`).
    pub fn choose(scene: &Scene) -> RowPath {
        if crate::packet_row::suits(scene) { RowPath::Packets } else { RowPath::Single }
    }
}

/// Bytes of scratch each rendering thread holds (both row renderers'
/// buffers at their bound), for the memory limit.
pub fn scratch_bytes_per_thread() -> u64 {
    (CHUNK_RAYS * (size_of::<Ray>() + size_of::<Option<Hit>>())) as u64 + PacketScratch::BYTES
}

/// Renders `scene` through its active camera. `progress(rows_done, rows)`
/// is called from worker threads as rows finish. The film is the same bits
/// whatever rayon pool it runs in.
pub fn render(
    scene: &Scene,
    bvh: &Bvh,
    settings: &RenderSettings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> (Film, RayCounts) {
    render_with(scene, bvh, settings, RowPath::choose(scene), progress)
}

/// [`render`] with the row renderer given (tests and benchmarks compare
/// the two).
pub fn render_with(
    scene: &Scene,
    bvh: &Bvh,
    settings: &RenderSettings,
    path: RowPath,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> (Film, RayCounts) {
    match render_rows(scene, bvh, settings, path, progress, &AtomicBool::new(false)) {
        Some(done) => done,
        None => unreachable!("nobody else holds the cancel flag"),
    }
}

/// [`render`] that gives up when `cancel` becomes true (set from any
/// thread): rows not yet started are skipped, and `None` comes back
/// within about one row's time per worker.
pub fn render_cancellable(
    scene: &Scene,
    bvh: &Bvh,
    settings: &RenderSettings,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: &AtomicBool,
) -> Option<(Film, RayCounts)> {
    render_rows(scene, bvh, settings, RowPath::choose(scene), progress, cancel)
}

fn render_rows(
    scene: &Scene,
    bvh: &Bvh,
    settings: &RenderSettings,
    path: RowPath,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: &AtomicBool,
) -> Option<(Film, RayCounts)> {
    let renderer = Renderer::new(scene, bvh, settings);
    let (w, h) = (settings.width as usize, settings.height as usize);
    let mut pixels = vec![[0.0f32; 4]; w * h];
    let rows_done = AtomicUsize::new(0);
    let shadow_rays = AtomicU64::new(0);
    pixels.par_chunks_mut(w).enumerate().for_each_init(Scratch::default, |scratch, (j, row)| {
        if cancel.load(Ordering::Relaxed) {
            return;
        }
        let mut shadow = 0;
        match path {
            RowPath::Single => renderer.row(j as u32, row, &mut scratch.single, &mut shadow),
            RowPath::Packets => renderer.row_packets(j as u32, row, &mut scratch.packets, &mut shadow),
        }
        shadow_rays.fetch_add(shadow, Ordering::Relaxed);
        progress(rows_done.fetch_add(1, Ordering::Relaxed) + 1, h);
    });
    if cancel.load(Ordering::Relaxed) {
        return None;
    }
    let counts = RayCounts { camera: (w * h) as u64 * settings.spp as u64, shadow: shadow_rays.into_inner() };
    Some((Film { width: settings.width, height: settings.height, pixels }, counts))
}

/// A thread's reusable buffers (the row renderer not in use leaves its
/// part empty).
#[derive(Default)]
struct Scratch {
    single: RowScratch,
    packets: PacketScratch,
}

/// A chunk's camera rays and their hits.
#[derive(Default)]
struct RowScratch {
    rays: Vec<Ray>,
    hits: Vec<Option<Hit>>,
}

/// Everything one pixel needs, shared read-only by all threads.
pub(crate) struct Renderer<'a> {
    pub(crate) scene: &'a Scene,
    pub(crate) bvh: &'a Bvh,
    pub(crate) settings: &'a RenderSettings,
    camera: CameraRays,
    sampler: PixelSampler,
    base_decode: TexelDecode,
    emissive_decode: TexelDecode,
    /// Σ over all lights of their ambient intensity, plus `--ambient`.
    ambient_intensity: Vec3,
}

/// A hit point with what its lights need (Shading steps 1–2 done).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Surface {
    triangle: u32,
    /// Barycentric weights of v0, v1, v2.
    w: Vec3,
    /// World-space point, unit geometric normal, unit shading normal
    /// turned toward the eye, unit direction toward the eye.
    p: Vec3,
    geometric: Vec3,
    n: Vec3,
    a: Vec3,
    phong: Phong,
}

/// One light's contribution to a surface, if its shadow ray is clear.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LightTerm {
    pub shadow_ray: Ray,
    pub t_max: f32,
    pub color: Vec3,
}

/// The running sum of a pixel's samples.
#[derive(Clone, Copy, Default)]
pub(crate) struct PixelSum {
    sum: Vec3,
    covered: u32,
}

impl PixelSum {
    pub fn add(&mut self, color: Vec3, covered: bool) {
        self.sum += color;
        self.covered += covered as u32;
    }
    /// Linear RGB and coverage averaged over `spp` samples.
    pub fn average(self, spp: usize) -> [f32; 4] {
        let n = spp as f32;
        let c = self.sum / n;
        [c.x, c.y, c.z, self.covered as f32 / n]
    }
}

impl<'a> Renderer<'a> {
    pub fn new(scene: &'a Scene, bvh: &'a Bvh, settings: &'a RenderSettings) -> Self {
        let ambient_intensity = scene.lights.iter().map(|l| l.ambient).sum::<Vec3>() + settings.ambient;
        Renderer {
            scene,
            bvh,
            settings,
            camera: CameraRays::new(scene.active_camera(), settings.width, settings.height),
            sampler: PixelSampler::new(settings.spp),
            base_decode: TexelDecode::new(settings.texture_decode),
            emissive_decode: TexelDecode::new(TextureDecode::Srgb),
            ambient_intensity,
        }
    }

    /// Samples per pixel (at least 1).
    pub fn spp(&self) -> usize {
        self.settings.spp.max(1) as usize
    }

    /// Camera rays `start..end` of row `j` (ray `k` is sample `k % spp` of
    /// pixel `k / spp`) into `rays`.
    pub fn camera_rays(&self, j: u32, start: usize, end: usize, rays: &mut Vec<Ray>) {
        let spp = self.spp();
        rays.clear();
        for k in start..end {
            let (i, s) = ((k / spp) as u32, (k % spp) as u32);
            let (u, v) = self.sampler.offset(i, j, s);
            rays.push(self.camera.ray(i, j, u, v));
        }
    }

    /// Row `j` into `row` (one pixel per entry): linear RGB and coverage,
    /// averaged over each pixel's samples; adds the shadow rays it traced
    /// to `shadow_rays`. Camera rays are traced a chunk at a time, as a
    /// batch (the BVH interleaves them in pairs), then shaded sample by
    /// sample in order.
    fn row(&self, j: u32, row: &mut [[f32; 4]], scratch: &mut RowScratch, shadow_rays: &mut u64) {
        let spp = self.spp();
        let total = row.len() * spp;
        let mut pixel = PixelSum::default();
        for start in (0..total).step_by(CHUNK_RAYS) {
            let end = (start + CHUNK_RAYS).min(total);
            self.camera_rays(j, start, end, &mut scratch.rays);
            scratch.hits.resize(end - start, None);
            self.bvh.closest_hits(&scratch.rays, f32::INFINITY, &mut scratch.hits);
            for (k, (ray, hit)) in (start..end).zip(scratch.rays.iter().zip(&scratch.hits)) {
                match hit {
                    Some(hit) => pixel.add(self.shade(ray, hit, shadow_rays), true),
                    None => pixel.add(self.settings.background, false),
                }
                if k % spp == spp - 1 {
                    row[k / spp] = pixel.average(spp);
                    pixel = PixelSum::default();
                }
            }
        }
    }

    fn shade(&self, ray: &Ray, hit: &Hit, shadow_rays: &mut u64) -> Vec3 {
        let s = self.surface(ray, hit);
        let mut color = self.ambient(&s);
        for light in &self.scene.lights {
            let Some(term) = self.light_term(&s, light) else { continue };
            *shadow_rays += 1;
            if !self.bvh.occluded(&term.shadow_ray, term.t_max) {
                color += term.color;
            }
        }
        self.finish(&s, color)
    }

    /// Steps 1–2: the hit point, its normals (the interpolated one turned
    /// toward the eye), and its Phong coefficients.
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> Surface {
        let scene = self.scene;
        let t = hit.triangle as usize;
        let w = Vec3::new(1.0 - hit.u - hit.v, hit.u, hit.v);
        let [v0, v1, v2] = scene.positions[t];
        let p = v0 * w.x + v1 * w.y + v2 * w.z;
        let geometric = (v1 - v0).cross(v2 - v0).normalize_or_zero();

        let [n0, n1, n2] = scene.normals[t];
        let mut n = (n0 * w.x + n1 * w.y + n2 * w.z).normalize_or_zero();
        if n == Vec3::ZERO {
            n = geometric;
        }
        let a = -ray.direction.normalize();
        if n.dot(a) < 0.0 {
            n = -n;
        }

        let material = &scene.materials[scene.material_ids[t] as usize];
        let vertex_color = match scene.colors.get(t) {
            Some(c) => interpolate3(c, w),
            None => Vec3::ONE,
        };
        Surface { triangle: hit.triangle, w, p, geometric, n, a, phong: material.phong(vertex_color) }
    }

    /// Step 6's ambient term: over every light, visible or not.
    pub fn ambient(&self, s: &Surface) -> Vec3 {
        self.ambient_intensity * s.phong.ambient
    }

    /// Steps 3–6 for one light: its diffuse and specular contribution and
    /// the shadow ray that decides it; `None` where the light adds nothing
    /// (no diffuse or specular, behind the surface, attenuated to 0), so no
    /// shadow ray is needed.
    pub fn light_term(&self, s: &Surface, light: &Lightsource) -> Option<LightTerm> {
        if light.diffuse == Vec3::ZERO && light.specular == Vec3::ZERO {
            return None;
        }
        let sample = LightSample::try_new(light, s.p)?;
        let l = sample.l;
        let n_dot_l = s.n.dot(l);
        if n_dot_l <= 0.0 {
            return None;
        }
        let f = light_factor(light, &sample);
        if f == 0.0 {
            return None;
        }
        let (shadow_ray, t_max) = shadow_ray(s.p, s.geometric, &sample);
        Some(LightTerm { shadow_ray, t_max, color: f * phong_terms(s.n, l, s.a, light, &s.phong) })
    }

    /// Steps 7–8: the texture modulates the whole color, then emission is
    /// added, unmodulated and unshadowed.
    pub fn finish(&self, s: &Surface, mut color: Vec3) -> Vec3 {
        let scene = self.scene;
        let t = s.triangle as usize;
        let material = &scene.materials[scene.material_ids[t] as usize];
        if let Some(tex) = &material.texture {
            let uv = scene.base_uvs.get(t).map_or(Vec2::ZERO, |uv| interpolate2(uv, s.w));
            color *= self.base_decode.sample(&scene.textures[tex.texture as usize], tex, uv);
        }
        let mut emissive = material.emissive;
        if let Some(tex) = &material.emissive_texture {
            let uv = scene.emissive_uvs.get(t).map_or(Vec2::ZERO, |uv| interpolate2(uv, s.w));
            emissive *= self.emissive_decode.sample(&scene.textures[tex.texture as usize], tex, uv);
        }
        color + emissive
    }
}

/// Step 3's shadow ray from p toward the light, and its `t_max`. The
/// origin is moved off the surface along the geometric normal, on the
/// light's side, so that the triangle cannot shadow itself; a light at a
/// finite distance is aimed at (t = 1 is the light's position).
fn shadow_ray(p: Vec3, geometric: Vec3, sample: &LightSample) -> (Ray, f32) {
    let side = if geometric.dot(sample.l) >= 0.0 { geometric } else { -geometric };
    let origin = offset_ray_origin(p, side);
    if sample.distance.is_infinite() {
        (Ray { origin, direction: sample.l }, f32::INFINITY)
    } else {
        let target = p + sample.l * sample.distance;
        (Ray { origin, direction: target - origin }, 1.0)
    }
}

fn interpolate3(c: &[Vec3; 3], w: Vec3) -> Vec3 {
    c[0] * w.x + c[1] * w.y + c[2] * w.z
}

fn interpolate2(c: &[Vec2; 3], w: Vec3) -> Vec2 {
    c[0] * w.x + c[1] * w.y + c[2] * w.z
}
