//! The per-pixel loop and the shading of one hit (contract, Shading 1–9).
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use strahl_accel::{Bvh, Hit, Ray, offset_ray_origin};
use strahl_scene::Scene;

use crate::lighting::{LightSample, light_factor, phong_terms};
use crate::texture_sample::TexelDecode;
use crate::{CameraRays, Film, RenderSettings, TextureDecode, pixel_samples};

/// How many rays a render traced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    pub camera: u64,
    pub shadow: u64,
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
    match render_cancellable(scene, bvh, settings, progress, &AtomicBool::new(false)) {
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
    let renderer = Renderer::new(scene, bvh, settings);
    let (w, h) = (settings.width as usize, settings.height as usize);
    let mut pixels = vec![[0.0f32; 4]; w * h];
    let rows_done = AtomicUsize::new(0);
    let shadow_rays = AtomicU64::new(0);
    pixels.par_chunks_mut(w).enumerate().for_each_init(RowScratch::default, |scratch, (j, row)| {
        if cancel.load(Ordering::Relaxed) {
            return;
        }
        let mut shadow = 0;
        renderer.row(j as u32, row, scratch, &mut shadow);
        shadow_rays.fetch_add(shadow, Ordering::Relaxed);
        progress(rows_done.fetch_add(1, Ordering::Relaxed) + 1, h);
    });
    if cancel.load(Ordering::Relaxed) {
        return None;
    }
    let counts = RayCounts { camera: (w * h) as u64 * settings.spp as u64, shadow: shadow_rays.into_inner() };
    Some((Film { width: settings.width, height: settings.height, pixels }, counts))
}

/// A row's camera rays and their hits, reused from row to row by a thread.
#[derive(Default)]
pub struct RowScratch {
    rays: Vec<Ray>,
    hits: Vec<Option<Hit>>,
}

/// Everything one pixel needs, shared read-only by all threads.
pub struct Renderer<'a> {
    scene: &'a Scene,
    bvh: &'a Bvh,
    settings: &'a RenderSettings,
    camera: CameraRays,
    base_decode: TexelDecode,
    emissive_decode: TexelDecode,
    /// Σ over all lights of their ambient intensity, plus `--ambient`.
    ambient_intensity: Vec3,
}

impl<'a> Renderer<'a> {
    pub fn new(scene: &'a Scene, bvh: &'a Bvh, settings: &'a RenderSettings) -> Self {
        let ambient_intensity = scene.lights.iter().map(|l| l.ambient).sum::<Vec3>() + settings.ambient;
        Renderer {
            scene,
            bvh,
            settings,
            camera: CameraRays::new(scene.active_camera(), settings.width, settings.height),
            base_decode: TexelDecode::new(settings.texture_decode),
            emissive_decode: TexelDecode::new(TextureDecode::Srgb),
            ambient_intensity,
        }
    }

    /// Row `j` into `row` (one pixel per entry): linear RGB and coverage,
    /// averaged over each pixel's samples; adds the shadow rays it traced
    /// to `shadow_rays`. All camera rays of the row are traced first, as a
    /// batch (the BVH interleaves them in pairs), then shaded sample by
    /// sample in order.
    pub fn row(&self, j: u32, row: &mut [[f32; 4]], scratch: &mut RowScratch, shadow_rays: &mut u64) {
        let spp = self.settings.spp.max(1) as usize;
        scratch.rays.clear();
        for i in 0..row.len() as u32 {
            pixel_samples(i, j, self.settings.spp, |u, v| scratch.rays.push(self.camera.ray(i, j, u, v)));
        }
        debug_assert_eq!(scratch.rays.len(), row.len() * spp);
        scratch.hits.resize(scratch.rays.len(), None);
        self.bvh.closest_hits(&scratch.rays, f32::INFINITY, &mut scratch.hits);
        let samples = scratch.rays.chunks_exact(spp).zip(scratch.hits.chunks_exact(spp));
        for (px, (rays, hits)) in row.iter_mut().zip(samples) {
            let mut sum = Vec3::ZERO;
            let mut covered = 0u32;
            for (ray, hit) in rays.iter().zip(hits) {
                match hit {
                    Some(hit) => {
                        sum += self.shade(ray, hit, shadow_rays);
                        covered += 1;
                    }
                    None => sum += self.settings.background,
                }
            }
            let n = spp as f32;
            let c = sum / n;
            *px = [c.x, c.y, c.z, covered as f32 / n];
        }
    }

    /// The shaded color of the nearest hit, or `None` for a miss.
    pub fn trace(&self, ray: &Ray, shadow_rays: &mut u64) -> Option<Vec3> {
        let hit = self.bvh.closest_hit(ray, f32::INFINITY)?;
        Some(self.shade(ray, &hit, shadow_rays))
    }

    fn shade(&self, ray: &Ray, hit: &Hit, shadow_rays: &mut u64) -> Vec3 {
        let scene = self.scene;
        let t = hit.triangle as usize;
        let w = Vec3::new(1.0 - hit.u - hit.v, hit.u, hit.v);
        let [v0, v1, v2] = scene.positions[t];
        let p = v0 * w.x + v1 * w.y + v2 * w.z;
        let geometric = (v1 - v0).cross(v2 - v0).normalize_or_zero();

        // Steps 1–2: interpolated normal, turned toward the eye.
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
        let phong = material.phong(vertex_color);

        // Step 6: ambient over every light, visible or not.
        let mut color = self.ambient_intensity * phong.ambient;
        for light in &scene.lights {
            if light.diffuse == Vec3::ZERO && light.specular == Vec3::ZERO {
                continue;
            }
            let Some(sample) = LightSample::try_new(light, p) else { continue };
            let l = sample.l;
            let n_dot_l = n.dot(l);
            if n_dot_l <= 0.0 {
                continue;
            }
            let f = light_factor(light, &sample);
            if f == 0.0 {
                continue;
            }
            *shadow_rays += 1;
            if self.shadowed(p, geometric, &sample) {
                continue;
            }
            color += f * phong_terms(n, l, a, light, &phong);
        }

        // Step 7: the texture modulates the whole color.
        if let Some(tex) = &material.texture {
            let uv = scene.base_uvs.get(t).map_or(Vec2::ZERO, |uv| interpolate2(uv, w));
            color *= self.base_decode.sample(&scene.textures[tex.texture as usize], tex, uv);
        }

        // Step 8: emission, unmodulated and unshadowed.
        let mut emissive = material.emissive;
        if let Some(tex) = &material.emissive_texture {
            let uv = scene.emissive_uvs.get(t).map_or(Vec2::ZERO, |uv| interpolate2(uv, w));
            emissive *= self.emissive_decode.sample(&scene.textures[tex.texture as usize], tex, uv);
        }
        color + emissive
    }

    /// Step 3: is the segment from p toward the light blocked? The origin is
    /// moved off the surface along the geometric normal, on the light's side,
    /// so that the triangle cannot shadow itself.
    fn shadowed(&self, p: Vec3, geometric: Vec3, sample: &LightSample) -> bool {
        let side = if geometric.dot(sample.l) >= 0.0 { geometric } else { -geometric };
        let origin = offset_ray_origin(p, side);
        if sample.distance.is_infinite() {
            self.bvh.occluded(&Ray { origin, direction: sample.l }, f32::INFINITY)
        } else {
            // Aim at the light itself: t = 1 is the light's position.
            let target = p + sample.l * sample.distance;
            self.bvh.occluded(&Ray { origin, direction: target - origin }, 1.0)
        }
    }
}

fn interpolate3(c: &[Vec3; 3], w: Vec3) -> Vec3 {
    c[0] * w.x + c[1] * w.y + c[2] * w.z
}

fn interpolate2(c: &[Vec2; 3], w: Vec3) -> Vec2 {
    c[0] * w.x + c[1] * w.y + c[2] * w.z
}
