//! The packet row renderer: a chunk of camera rays (a pixel's samples,
//! then its neighbours') traced in packets of 8, their hits shaded
//! together light by light, each light's shadow rays (which share an end
//! point or a direction) traced in packets too.
//!
//! Same bits as the plain renderer (`render.rs`): the packet queries give
//! every ray its single-ray answer, the shading steps are the same
//! functions, and each hit's color sums the same terms in the same order
//! (ambient, then the lights in scene order, then texture and emission).
use glam::Vec3;
use strahl_accel::{Hit, Ray};
use strahl_scene::Scene;

use crate::render::{CHUNK_RAYS, PixelSum, Renderer, Surface};

/// Whether the packet renderer serves `scene`: it uses only the plain
/// closest-hit and shadow queries of one BVH over opaque triangles, and
/// Phong-lit materials (MASK/BLEND and unlit materials take the plain row
/// renderer).
pub(crate) fn suits(scene: &Scene) -> bool {
    !scene.has_non_opaque() && !scene.materials().iter().any(|m| m.model == strahl_scene::MaterialModel::Unlit)
}

/// A thread's buffers for one chunk, reused from chunk to chunk; none grows
/// past [`CHUNK_RAYS`] entries.
#[derive(Default)]
pub(crate) struct PacketScratch {
    rays: Vec<Ray>,
    hits: Vec<Option<Hit>>,
    /// Per hit, in ray order: the surface and its color so far.
    surfaces: Vec<Surface>,
    colors: Vec<Vec3>,
    /// One light's shadow rays: ray, limit, contribution, surface index.
    shadow: Vec<Ray>,
    t_max: Vec<f32>,
    blocked: Vec<bool>,
    terms: Vec<(Vec3, u32)>,
}

impl PacketScratch {
    /// Bytes held at the bound.
    pub(crate) const BYTES: u64 = (CHUNK_RAYS
        * (size_of::<Ray>()
            + size_of::<Option<Hit>>()
            + size_of::<Surface>()
            + size_of::<Vec3>()
            + size_of::<Ray>()
            + size_of::<f32>()
            + size_of::<bool>()
            + size_of::<(Vec3, u32)>())) as u64;
}

impl Renderer<'_> {
    /// `Renderer::row` with packets: the same pixels, bit for bit.
    pub(crate) fn row_packets(&self, j: u32, row: &mut [[f32; 4]], sc: &mut PacketScratch, shadow_rays: &mut u64) {
        let spp = self.spp();
        let total = row.len() * spp;
        let mut pixel = PixelSum::default();
        for start in (0..total).step_by(CHUNK_RAYS) {
            let end = (start + CHUNK_RAYS).min(total);
            self.camera_rays(j, start, end, &mut sc.rays);
            sc.hits.resize(end - start, None);
            self.bvh.world().closest_hits_coherent(&sc.rays, f32::INFINITY, &mut sc.hits);

            sc.surfaces.clear();
            sc.colors.clear();
            for (ray, hit) in sc.rays.iter().zip(&sc.hits) {
                if let Some(hit) = hit {
                    let s = self.surface(ray, None, hit);
                    sc.colors.push(self.ambient(&s));
                    sc.surfaces.push(s);
                }
            }
            for light in self.scene.lights() {
                sc.shadow.clear();
                sc.t_max.clear();
                sc.terms.clear();
                for (i, s) in sc.surfaces.iter().enumerate() {
                    if let Some(term) = self.light_term(s, light) {
                        sc.shadow.push(term.shadow_ray);
                        sc.t_max.push(term.t_max);
                        sc.terms.push((term.color, i as u32));
                    }
                }
                *shadow_rays += sc.shadow.len() as u64;
                sc.blocked.resize(sc.shadow.len(), false);
                self.bvh.world().occluded_coherent(&sc.shadow, &sc.t_max, &mut sc.blocked);
                for (&(color, i), &blocked) in sc.terms.iter().zip(&sc.blocked) {
                    if !blocked {
                        sc.colors[i as usize] += color;
                    }
                }
            }

            let mut next = 0;
            for (k, hit) in (start..end).zip(&sc.hits) {
                if hit.is_some() {
                    let s = &sc.surfaces[next];
                    pixel.add(self.finish(s, sc.colors[next]), true);
                    next += 1;
                } else {
                    pixel.add(self.settings.background, false);
                }
                if k % spp == spp - 1 {
                    row[k / spp] = pixel.average(spp);
                    pixel = PixelSum::default();
                }
            }
        }
    }
}
