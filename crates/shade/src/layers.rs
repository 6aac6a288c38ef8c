//! The hit-by-hit row path, for scenes with MASK or BLEND materials
//! (contract, Alpha): each camera sample is traced on its own through its
//! layers, each layer shaded by [`Renderer::shade`], and each shadow ray
//! walks what it crosses.
use glam::Vec3;
use strahl_accel::{Ray, SceneHit, offset_ray_origin};
use strahl_scene::AlphaMode;

use crate::alpha::{self, MAX_LAYERS};
use crate::render::{LightTerm, Renderer, RowOut, add_scaled, average_into, hit_point};

/// One hit's pass vector, and the running sum of a sample's layers' and
/// of a pixel's samples'.
#[derive(Default)]
pub(crate) struct LayerScratch {
    pub hit_passes: Vec<f32>,
    pixel_passes: Vec<f32>,
    sample_passes: Vec<f32>,
}

impl LayerScratch {
    /// Bytes held with `pass_channels` pass channels.
    pub(crate) fn bytes(pass_channels: usize) -> u64 {
        (3 * pass_channels * size_of::<f32>()) as u64
    }
}

impl Renderer<'_> {
    /// Row `j` into `out`, as [`Renderer::row`] gives it, each sample
    /// traced on its own through its layers and shaded by
    /// [`Renderer::shade`].
    pub(crate) fn row_layers(&self, j: u32, out: &mut RowOut, scratch: &mut LayerScratch, shadow_rays: &mut u64) {
        let spp = self.spp();
        let c = self.layout.channel_count();
        scratch.hit_passes.resize(c, 0.0);
        scratch.pixel_passes.clear();
        scratch.pixel_passes.resize(c, 0.0);
        for (i, px) in out.pixels.iter_mut().enumerate() {
            let (mut sum, mut coverage) = (Vec3::ZERO, 0.0f32);
            for s in 0..spp as u32 {
                let (u, v) = self.sampler.offset(i as u32, j, s);
                let (color, a) = self.trace_layers(&self.camera.ray(i as u32, j, u, v), shadow_rays, scratch);
                sum += color;
                coverage += a;
                add_scaled(&mut scratch.pixel_passes, 1.0, &scratch.sample_passes);
            }
            let color = sum / spp as f32;
            *px = [color.x, color.y, color.z, coverage / spp as f32];
            average_into(&mut out.passes[i * c..(i + 1) * c], &mut scratch.pixel_passes, spp);
        }
    }

    /// A camera ray through MASK holes and BLEND layers (contract, Alpha):
    /// the composited color and the sample's alpha (1 where it ends on an
    /// OPAQUE or kept MASK hit, else 1 − Π(1 − α_k)). Each next layer is
    /// found from a new origin just past the last one's plane, so a layer
    /// is never composited twice (not even where two of its triangles
    /// share the edge the ray meets).
    /// The sample's passes are left in `scratch.sample_passes`, each
    /// layer's weighted as its color is.
    fn trace_layers(&self, ray: &Ray, shadow_rays: &mut u64, scratch: &mut LayerScratch) -> (Vec3, f32) {
        let scene = self.scene;
        let passes = self.layout.channel_count() > 0;
        scratch.sample_passes.clear();
        scratch.sample_passes.resize(self.layout.channel_count(), 0.0);
        let (mut color, mut transmit) = (Vec3::ZERO, 1.0f32);
        let mut segment = *ray;
        for layer in 0..MAX_LAYERS {
            let Some(SceneHit { instance, hit }) =
                self.bvh.closest_hit_filtered(&segment, f32::INFINITY, &mut |h| alpha::mask_accepts(scene, &h))
            else {
                return (color + transmit * self.settings.background, 1.0 - transmit);
            };
            let hit_passes = passes.then_some(&mut scratch.hit_passes[..]);
            let shaded = self.shade(&segment, ray.origin, instance, &hit, shadow_rays, hit_passes);
            // Instanced meshes are opaque (the loader bakes MASK/BLEND ones).
            if instance.is_some() || !alpha::is_blend(scene, hit.triangle) || layer + 1 == MAX_LAYERS {
                add_scaled(&mut scratch.sample_passes, transmit, &scratch.hit_passes);
                return (color + transmit * shaded, 1.0);
            }
            let a = alpha::alpha_at(scene, &hit);
            color += transmit * a * shaded;
            add_scaled(&mut scratch.sample_passes, transmit * a, &scratch.hit_passes);
            transmit *= 1.0 - a;
            let (p, geometric) = hit_point(scene, &hit);
            let away = if geometric.dot(segment.direction) >= 0.0 { geometric } else { -geometric };
            segment.origin = offset_ray_origin(p, away);
        }
        unreachable!("the last layer returns")
    }

    /// Step 3 with alpha: the fraction of the light that reaches the
    /// surface along `term`'s shadow ray. MASK hits below their cutoff let
    /// it through, OPAQUE and kept MASK hits block it, and each BLEND
    /// surface crossed multiplies it by 1 − α. With BLEND materials the
    /// segment is walked surface by surface (each next search starts just
    /// past the last surface's plane, so none is counted twice); without,
    /// one any-hit query answers.
    pub(crate) fn transmittance(&self, term: &LightTerm) -> f32 {
        let scene = self.scene;
        if !self.blend {
            let blocked =
                self.bvh.occluded_filtered(&term.shadow_ray, term.t_max, &mut |h| alpha::mask_blocks(scene, &h));
            return if blocked { 0.0 } else { 1.0 };
        }
        // A finite light is aimed at (t = 1 is its position); a directional
        // one keeps its direction.
        let finite = term.t_max.is_finite();
        let toward = term.shadow_ray.direction;
        let target = term.shadow_ray.origin + term.shadow_ray.direction;
        let mut ray = term.shadow_ray;
        let mut transmit = 1.0f32;
        for _ in 0..MAX_LAYERS {
            let Some(SceneHit { instance, hit }) =
                self.bvh.closest_hit_filtered(&ray, term.t_max, &mut |h| alpha::mask_accepts(scene, &h))
            else {
                return transmit;
            };
            // Instanced meshes are opaque (the loader bakes MASK/BLEND ones).
            if instance.is_some() {
                return 0.0;
            }
            let material = &scene.materials()[scene.triangles().material_ids[hit.triangle as usize] as usize];
            if material.alpha_mode != AlphaMode::Blend {
                return 0.0;
            }
            transmit *= 1.0 - alpha::alpha_at(scene, &hit);
            if transmit <= 0.0 {
                return 0.0;
            }
            let (q, ng) = hit_point(scene, &hit);
            let side = if ng.dot(toward) >= 0.0 { ng } else { -ng };
            ray.origin = offset_ray_origin(q, side);
            if finite {
                ray.direction = target - ray.origin;
            }
        }
        0.0
    }
}
