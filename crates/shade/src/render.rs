//! The per-pixel loop and the shading of one hit (contract, Shading 1–9).
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use strahl_accel::{Hit, Placement, Ray, SceneBvh, SceneHit, offset_ray_origin};
use strahl_scene::{Scene, Triangles};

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
    bvh: &SceneBvh,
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

/// The acceleration structure for `scene`: its world-space triangles, one
/// bottom-level BVH per instanced mesh, its instances. Parallel.
pub fn build_accel(scene: &Scene) -> SceneBvh {
    let meshes: Vec<&[[Vec3; 3]]> = scene.meshes().iter().map(|m| m.positions.as_slice()).collect();
    SceneBvh::build(scene.positions(), &meshes, &placements(scene))
}

/// The scene's instances as the BVH takes them (for
/// [`SceneBvh::place_instances`] when only instances moved).
pub fn placements(scene: &Scene) -> Vec<Placement> {
    scene.instances().iter().map(|i| Placement { mesh: i.mesh(), object_to_world: *i.object_to_world() }).collect()
}

/// A row's camera rays and their hits, reused from row to row by a thread.
#[derive(Default)]
pub struct RowScratch {
    rays: Vec<Ray>,
    /// Hits of the single-level path (no instances).
    hits: Vec<Option<Hit>>,
    /// Hits through both levels.
    scene_hits: Vec<Option<SceneHit>>,
}

/// A hit's surface in world space, computed once for the winning hit.
struct Surface {
    /// World-space hit point.
    p: Vec3,
    /// Unit geometric normal in world space, in the orientation of the
    /// triangle's winding (zero for a degenerate triangle).
    geometric: Vec3,
    /// Interpolated vertex normal in world space, unit length or zero.
    interpolated: Vec3,
}

/// Everything one pixel needs, shared read-only by all threads.
pub struct Renderer<'a> {
    scene: &'a Scene,
    bvh: &'a SceneBvh,
    settings: &'a RenderSettings,
    camera: CameraRays,
    base_decode: TexelDecode,
    emissive_decode: TexelDecode,
    /// Σ over all lights of their ambient intensity, plus `--ambient`.
    ambient_intensity: Vec3,
}

impl<'a> Renderer<'a> {
    pub fn new(scene: &'a Scene, bvh: &'a SceneBvh, settings: &'a RenderSettings) -> Self {
        let ambient_intensity = scene.lights().iter().map(|l| l.ambient).sum::<Vec3>() + settings.ambient;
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
        if self.bvh.has_instances() {
            scratch.scene_hits.resize(scratch.rays.len(), None);
            self.bvh.closest_hits(&scratch.rays, f32::INFINITY, &mut scratch.scene_hits);
            let samples = scratch.rays.chunks_exact(spp).zip(scratch.scene_hits.chunks_exact(spp));
            for (px, (rays, hits)) in row.iter_mut().zip(samples) {
                *px = self.pixel(rays, hits.iter().map(|h| h.map(|h| (h.instance, h.hit))), shadow_rays);
            }
        } else {
            // The single-level fast path: the world BVH's interleaved batch.
            scratch.hits.resize(scratch.rays.len(), None);
            self.bvh.world().closest_hits(&scratch.rays, f32::INFINITY, &mut scratch.hits);
            let samples = scratch.rays.chunks_exact(spp).zip(scratch.hits.chunks_exact(spp));
            for (px, (rays, hits)) in row.iter_mut().zip(samples) {
                *px = self.pixel(rays, hits.iter().map(|h| h.map(|h| (None, h))), shadow_rays);
            }
        }
    }

    /// One pixel from its samples' rays and hits: the average color and the
    /// covered fraction.
    #[inline(always)]
    fn pixel(
        &self,
        rays: &[Ray],
        hits: impl Iterator<Item = Option<(Option<u32>, Hit)>>,
        shadow_rays: &mut u64,
    ) -> [f32; 4] {
        let mut sum = Vec3::ZERO;
        let mut covered = 0u32;
        for (ray, hit) in rays.iter().zip(hits) {
            match hit {
                Some((instance, hit)) => {
                    sum += self.shade(ray, instance, &hit, shadow_rays);
                    covered += 1;
                }
                None => sum += self.settings.background,
            }
        }
        let n = rays.len() as f32;
        let c = sum / n;
        [c.x, c.y, c.z, covered as f32 / n]
    }

    /// The triangles a hit indexes: the world-space ones, or the instance's
    /// mesh (object space) and the instance.
    #[inline(always)]
    fn triangles_of(&self, instance: Option<u32>) -> (&'a Triangles, Option<&'a strahl_scene::Instance>) {
        let scene = self.scene;
        match instance {
            None => (scene.triangles(), None),
            Some(i) => {
                let inst = &scene.instances()[i as usize];
                (&scene.meshes()[inst.mesh() as usize], Some(inst))
            }
        }
    }

    /// Position and normals of a hit in world space. For an instance, the
    /// object-space ones through its matrices: the point by
    /// `object_to_world`; the vertex normals each by the inverse-transpose
    /// and normalized before they are interpolated (as the baked triangles
    /// have them, so that non-uniform scale shades the same); the geometric
    /// normal by the inverse-transpose too, which keeps its side even for a
    /// mirrored instance, as the baked triangles get by their flipped
    /// winding.
    #[inline(always)]
    fn surface(tris: &Triangles, instance: Option<&strahl_scene::Instance>, t: usize, w: Vec3) -> Surface {
        let [v0, v1, v2] = tris.positions[t];
        let p = v0 * w.x + v1 * w.y + v2 * w.z;
        let geometric = (v1 - v0).cross(v2 - v0).normalize_or_zero();
        let mut normals = tris.normals[t];
        let p = match instance {
            None => p,
            Some(i) => {
                normals = normals.map(|n| i.normal_to_world(n));
                i.point_to_world(p)
            }
        };
        let [n0, n1, n2] = normals;
        let interpolated = (n0 * w.x + n1 * w.y + n2 * w.z).normalize_or_zero();
        let geometric = instance.map_or(geometric, |i| i.normal_to_world(geometric));
        Surface { p, geometric, interpolated }
    }

    fn shade(&self, ray: &Ray, instance: Option<u32>, hit: &Hit, shadow_rays: &mut u64) -> Vec3 {
        let scene = self.scene;
        let (tris, inst) = self.triangles_of(instance);
        let t = hit.triangle as usize;
        let w = Vec3::new(1.0 - hit.u - hit.v, hit.u, hit.v);
        let Surface { p, geometric, interpolated } = Self::surface(tris, inst, t, w);

        // Steps 1–2: interpolated normal, turned toward the eye.
        let mut n = interpolated;
        if n == Vec3::ZERO {
            n = geometric;
        }
        let a = -ray.direction.normalize();
        if n.dot(a) < 0.0 {
            n = -n;
        }

        let material = &scene.materials()[tris.material_ids[t] as usize];
        let vertex_color = match tris.colors.get(t) {
            Some(c) => interpolate3(c, w),
            None => Vec3::ONE,
        };
        let phong = material.phong(vertex_color);

        // Step 6: ambient over every light, visible or not.
        let mut color = self.ambient_intensity * phong.ambient;
        for light in scene.lights() {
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
            let uv = tris.base_uvs.get(t).map_or(Vec2::ZERO, |uv| interpolate2(uv, w));
            color *= self.base_decode.sample(&scene.textures()[tex.texture as usize], tex, uv);
        }

        // Step 8: emission, unmodulated and unshadowed.
        let mut emissive = material.emissive;
        if let Some(tex) = &material.emissive_texture {
            let uv = tris.emissive_uvs.get(t).map_or(Vec2::ZERO, |uv| interpolate2(uv, w));
            emissive *= self.emissive_decode.sample(&scene.textures()[tex.texture as usize], tex, uv);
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
