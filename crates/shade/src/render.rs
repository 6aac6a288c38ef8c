//! The per-pixel loop and the shading of one hit (contract, Shading 1–9).
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use strahl_accel::{BuildQuality, Bvh, Hit, Ray, offset_ray_origin};
use strahl_scene::{AlphaMode, MaterialModel, Scene};

use crate::alpha::{self, MAX_LAYERS};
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
    let renderer = Renderer::new(scene, bvh, settings);
    let (w, h) = (settings.width as usize, settings.height as usize);
    let mut pixels = vec![[0.0f32; 4]; w * h];
    let rows_done = AtomicUsize::new(0);
    let shadow_rays = AtomicU64::new(0);
    pixels.par_chunks_mut(w).enumerate().for_each_init(RowScratch::default, |scratch, (j, row)| {
        let mut shadow = 0;
        renderer.row(j as u32, row, scratch, &mut shadow);
        shadow_rays.fetch_add(shadow, Ordering::Relaxed);
        progress(rows_done.fetch_add(1, Ordering::Relaxed) + 1, h);
    });
    let counts = RayCounts { camera: (w * h) as u64 * settings.spp as u64, shadow: shadow_rays.into_inner() };
    (Film { width: settings.width, height: settings.height, pixels }, counts)
}

/// The BVH a render of `scene` needs: triangles of MASK and BLEND
/// materials flagged, so that the filtered queries ask about their α.
pub fn build_bvh(scene: &Scene, quality: BuildQuality) -> Bvh {
    Bvh::build_flagged(&scene.positions, quality, &scene.non_opaque_triangles())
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
    /// Whether any material is MASK or BLEND: then every ray takes the
    /// filtered (any-hit) path, else the plain one.
    non_opaque: bool,
    /// Whether any material is BLEND (shadow rays then walk the layers).
    blend: bool,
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
            non_opaque: scene.has_non_opaque(),
            blend: scene.has_blend(),
        }
    }

    /// Whether rows take the plain opaque path (batched closest hits, plain
    /// occlusion); false when the scene has MASK or BLEND materials.
    pub fn uses_opaque_path(&self) -> bool {
        !self.non_opaque
    }

    /// Row `j` into `row` (one pixel per entry): linear RGB and coverage,
    /// averaged over each pixel's samples; adds the shadow rays it traced
    /// to `shadow_rays`. All camera rays of the row are traced first, as a
    /// batch (the BVH interleaves them in pairs), then shaded sample by
    /// sample in order.
    pub fn row(&self, j: u32, row: &mut [[f32; 4]], scratch: &mut RowScratch, shadow_rays: &mut u64) {
        if self.non_opaque {
            return self.row_with_alpha(j, row, shadow_rays);
        }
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

    /// [`Renderer::row`] for scenes with MASK or BLEND materials: each
    /// sample traced on its own through its layers.
    fn row_with_alpha(&self, j: u32, row: &mut [[f32; 4]], shadow_rays: &mut u64) {
        let n = self.settings.spp.max(1) as f32;
        for (i, px) in row.iter_mut().enumerate() {
            let (mut sum, mut coverage) = (Vec3::ZERO, 0.0f32);
            pixel_samples(i as u32, j, self.settings.spp, |u, v| {
                let (c, a) = self.trace_layers(&self.camera.ray(i as u32, j, u, v), shadow_rays);
                sum += c;
                coverage += a;
            });
            let c = sum / n;
            *px = [c.x, c.y, c.z, coverage / n];
        }
    }

    /// A camera ray through MASK holes and BLEND layers (contract, Alpha):
    /// the composited color and the sample's alpha (1 where it ends on an
    /// OPAQUE or kept MASK hit, else 1 − Π(1 − α_k)). Each next layer is
    /// found from a new origin just past the last one's plane, so a layer
    /// is never composited twice (not even where two of its triangles
    /// share the edge the ray meets).
    pub fn trace_layers(&self, ray: &Ray, shadow_rays: &mut u64) -> (Vec3, f32) {
        let scene = self.scene;
        let (mut color, mut transmit) = (Vec3::ZERO, 1.0f32);
        let mut segment = *ray;
        for layer in 0..MAX_LAYERS {
            let Some(hit) =
                self.bvh.closest_hit_filtered(&segment, f32::INFINITY, &mut |h| alpha::mask_accepts(scene, &h))
            else {
                return (color + transmit * self.settings.background, 1.0 - transmit);
            };
            let shaded = self.shade(&segment, &hit, shadow_rays);
            if !alpha::is_blend(scene, hit.triangle) || layer + 1 == MAX_LAYERS {
                return (color + transmit * shaded, 1.0);
            }
            let a = alpha::alpha_at(scene, &hit);
            color += transmit * a * shaded;
            transmit *= 1.0 - a;
            let (p, geometric) = hit_point(scene, &hit);
            let away = if geometric.dot(segment.direction) >= 0.0 { geometric } else { -geometric };
            segment.origin = offset_ray_origin(p, away);
        }
        unreachable!("the last layer returns")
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
        if material.model == MaterialModel::Unlit {
            // I = b · T: no light, shadow, ambient or emission.
            let mut color = material.base_color * vertex_color;
            if let Some(tex) = &material.texture {
                let uv = scene.base_uvs.get(t).map_or(Vec2::ZERO, |uv| interpolate2(uv, w));
                color *= self.base_decode.sample(&scene.textures[tex.texture as usize], tex, uv);
            }
            return color;
        }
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
            let transmit = if self.non_opaque {
                self.transmittance(p, geometric, &sample)
            } else if self.shadowed(p, geometric, &sample) {
                0.0
            } else {
                1.0
            };
            if transmit == 0.0 {
                continue;
            }
            color += (f * transmit) * phong_terms(n, l, a, light, &phong);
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

    /// Step 3 with alpha: the fraction of the light that reaches p. MASK
    /// hits below their cutoff let it through, OPAQUE and kept MASK hits
    /// block it, and each BLEND surface crossed multiplies it by 1 − α.
    /// With BLEND materials the segment is walked surface by surface (each
    /// next search starts just past the last surface's plane, so none is
    /// counted twice); without, one any-hit query answers.
    fn transmittance(&self, p: Vec3, geometric: Vec3, sample: &LightSample) -> f32 {
        let scene = self.scene;
        let side = if geometric.dot(sample.l) >= 0.0 { geometric } else { -geometric };
        let mut origin = offset_ray_origin(p, side);
        let target = p + sample.l * sample.distance;
        let segment = |origin: Vec3| {
            if sample.distance.is_infinite() {
                (Ray { origin, direction: sample.l }, f32::INFINITY)
            } else {
                // t = 1 is the light's position.
                (Ray { origin, direction: target - origin }, 1.0)
            }
        };
        if !self.blend {
            let (ray, t_max) = segment(origin);
            let blocked = self.bvh.occluded_filtered(&ray, t_max, &mut |h| alpha::mask_blocks(scene, &h));
            return if blocked { 0.0 } else { 1.0 };
        }
        let mut transmit = 1.0f32;
        for _ in 0..MAX_LAYERS {
            let (ray, t_max) = segment(origin);
            let Some(hit) = self.bvh.closest_hit_filtered(&ray, t_max, &mut |h| alpha::mask_accepts(scene, &h)) else {
                return transmit;
            };
            let material = &scene.materials[scene.material_ids[hit.triangle as usize] as usize];
            if material.alpha_mode != AlphaMode::Blend {
                return 0.0;
            }
            transmit *= 1.0 - alpha::alpha_at(scene, &hit);
            if transmit <= 0.0 {
                return 0.0;
            }
            let (q, ng) = hit_point(scene, &hit);
            let toward = if ng.dot(sample.l) >= 0.0 { ng } else { -ng };
            origin = offset_ray_origin(q, toward);
        }
        0.0
    }
}

/// The hit point and the triangle's unit geometric normal (world space).
fn hit_point(scene: &Scene, hit: &Hit) -> (Vec3, Vec3) {
    let [v0, v1, v2] = scene.positions[hit.triangle as usize];
    let p = v0 * (1.0 - hit.u - hit.v) + v1 * hit.u + v2 * hit.v;
    (p, (v1 - v0).cross(v2 - v0).normalize_or_zero())
}

fn interpolate3(c: &[Vec3; 3], w: Vec3) -> Vec3 {
    c[0] * w.x + c[1] * w.y + c[2] * w.z
}

fn interpolate2(c: &[Vec2; 3], w: Vec3) -> Vec2 {
    c[0] * w.x + c[1] * w.y + c[2] * w.z
}
