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
use strahl_scene::Phong;

use crate::hit_columns::{HitColumns, LightColumns};
use crate::lighting::{has_shape, phong_terms_given, shape_factor};
use crate::render::{CHUNK_RAYS, PixelSum, Renderer, RowOut, add_scaled, average_into, modulate};

/// A thread's buffers for one chunk, reused from chunk to chunk; none grows
/// past [`CHUNK_RAYS`] entries (times the pass channels, for the passes).
#[derive(Default)]
pub(crate) struct PacketScratch {
    rays: Vec<Ray>,
    hits: Vec<Option<Hit>>,
    /// The hits in columns, and one light's columns for them.
    columns: HitColumns,
    light: LightColumns,
    /// Per hit, in ray order: its Phong coefficients and its color so
    /// far (the frame is in `columns`; no per-hit record is assembled).
    phong: Vec<Phong>,
    colors: Vec<Vec3>,
    /// One light's shadow rays: ray, limit, contribution, surface index;
    /// with passes, also the direction to the light and f_att.
    shadow: Vec<Ray>,
    t_max: Vec<f32>,
    blocked: Vec<bool>,
    terms: Vec<(Vec3, u32)>,
    pass_terms: Vec<(Vec3, f32)>,
    /// Per hit, its pass vector; and one pixel's running sum.
    passes: Vec<f32>,
    pixel_passes: Vec<f32>,
}

impl PacketScratch {
    /// Bytes held at the bound, with `pass_channels` pass channels.
    pub(crate) fn bytes(pass_channels: usize) -> u64 {
        (CHUNK_RAYS
            * (size_of::<Ray>()
                + size_of::<Option<Hit>>()
                + size_of::<Phong>()
                + size_of::<Vec3>()
                + size_of::<Ray>()
                + size_of::<f32>()
                + size_of::<bool>()
                + size_of::<(Vec3, u32)>()
                + size_of::<(Vec3, f32)>()
                + pass_channels * size_of::<f32>())
            + HitColumns::bytes(CHUNK_RAYS)
            + LightColumns::bytes(CHUNK_RAYS)
            + pass_channels * size_of::<f32>()) as u64
    }
}

impl Renderer<'_> {
    /// `Renderer::row` with packets: the same pixels, bit for bit.
    pub(crate) fn row_packets(&self, j: u32, out: &mut RowOut, sc: &mut PacketScratch, shadow_rays: &mut u64) {
        let spp = self.spp();
        let c = self.layout.channel_count();
        sc.pixel_passes.clear();
        sc.pixel_passes.resize(c, 0.0);
        let total = out.pixels.len() * spp;
        let mut pixel = PixelSum::default();
        for start in (0..total).step_by(CHUNK_RAYS) {
            let end = (start + CHUNK_RAYS).min(total);
            self.camera_rays(j, start, end, &mut sc.rays);
            sc.hits.resize(end - start, None);
            self.bvh.world().closest_hits_coherent(&sc.rays, f32::INFINITY, &mut sc.hits);

            let tris = self.scene.triangles();
            sc.columns.fill(tris, &sc.rays, &sc.hits);
            sc.phong.clear();
            sc.colors.clear();
            sc.passes.clear();
            for (i, ray) in sc.rays.iter().zip(&sc.hits).filter(|(_, hit)| hit.is_some()).map(|(r, _)| r).enumerate() {
                let (triangle, w) = sc.columns.triangle(i);
                let phong = self.phong_of(tris, triangle as usize, w);
                let ambient = self.ambient_of(&phong);
                if c > 0 {
                    let at = sc.passes.len();
                    sc.passes.resize(at + c, 0.0);
                    let s = sc.columns.surface(i, phong);
                    self.begin_passes(&s, ray.origin, &mut sc.passes[at..]).ambient(ambient);
                }
                sc.colors.push(ambient);
                sc.phong.push(phong);
            }
            for (index, light) in self.scene.lights().iter().enumerate() {
                sc.shadow.clear();
                sc.t_max.clear();
                sc.terms.clear();
                sc.pass_terms.clear();
                sc.columns.light(light, &mut sc.light);
                let shaped = has_shape(light);
                let lc = &sc.light;
                for (i, phong) in sc.phong.iter().enumerate() {
                    if !lc.candidate[i] {
                        continue;
                    }
                    let (sample, shadow_ray) = lc.sample(i);
                    let f = if shaped { shape_factor(light, &sample, lc.f_att[i]) } else { lc.f_att[i] };
                    if f == 0.0 {
                        continue;
                    }
                    sc.shadow.push(shadow_ray);
                    sc.t_max.push(lc.t_max[i]);
                    sc.terms.push((f * phong_terms_given(lc.n_dot_l[i], lc.r_dot_a[i], light, phong), i as u32));
                    if c > 0 {
                        sc.pass_terms.push((sample.l, f));
                    }
                }
                *shadow_rays += sc.shadow.len() as u64;
                sc.blocked.resize(sc.shadow.len(), false);
                self.bvh.world().occluded_coherent(&sc.shadow, &sc.t_max, &mut sc.blocked);
                for (k, (&(color, i), &blocked)) in sc.terms.iter().zip(&sc.blocked).enumerate() {
                    let i = i as usize;
                    if !blocked {
                        sc.colors[i] += color;
                    }
                    if c > 0 {
                        let s = sc.columns.surface(i, sc.phong[i]);
                        let mut passes = self.hit_passes(&mut sc.passes[i * c..(i + 1) * c]);
                        let transmit = if blocked { 0.0 } else { 1.0 };
                        self.light_passes(&mut passes, index, &s, light, sc.pass_terms[k], transmit);
                    }
                }
            }

            let mut next = 0;
            for (k, hit) in (start..end).zip(&sc.hits) {
                if hit.is_some() {
                    let (triangle, w) = sc.columns.triangle(next);
                    if c == 0 {
                        pixel.add(self.finished_color(None, triangle, w, sc.colors[next]), true);
                    } else {
                        let (texture, emission) = self.texture_and_emission_at(None, triangle, w);
                        pixel.add(modulate(sc.colors[next], texture, emission), true);
                        let values = &mut sc.passes[next * c..(next + 1) * c];
                        self.hit_passes(values).finish(texture, emission);
                        add_scaled(&mut sc.pixel_passes, 1.0, values);
                    }
                    next += 1;
                } else {
                    pixel.add(self.settings.background, false);
                }
                if k % spp == spp - 1 {
                    let i = k / spp;
                    out.pixels[i] = pixel.average(spp);
                    pixel = PixelSum::default();
                    average_into(&mut out.passes[i * c..(i + 1) * c], &mut sc.pixel_passes, spp);
                }
            }
        }
    }
}
