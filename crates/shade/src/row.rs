//! The row renderer: a row's camera rays in chunks (a pixel's samples,
//! then its neighbours'), each chunk traced as bundles, its hits shaded
//! together in columns light by light, each light's shadow rays (which
//! share an end point or a direction) traced as bundles too.
//!
//! The bundle walks serve single-level geometry (packets of a pixel's 16
//! samples at 16 spp and more, or of 8 rays; `Bvh::packet_width`); with
//! instances, the queries go one ray at a time through both levels, and
//! the shading is the same. Each ray gets its single-ray
//! answer and each hit's color sums the terms of [`Renderer::shade`] in
//! its order (ambient, then the lights in scene order, then texture and
//! emission), so the pixels are the bits of the hit-by-hit path
//! (`layers.rs`): the `packet_path` tests compare all three row paths.
use glam::Vec3;
use strahl_accel::{Hit, Ray, SceneHit};
use strahl_scene::Phong;

use crate::hit_columns::{HitColumns, LightColumns};
use crate::lighting::{has_shape, phong_terms_given, shape_factor};
use crate::render::{CHUNK_RAYS, PixelSum, Renderer, RowOut, add_scaled, average_into, modulate, scratch};

/// A thread's buffers for one chunk, reused from chunk to chunk; none grows
/// past [`CHUNK_RAYS`] entries (times the pass channels, for the passes).
/// Most only grow (`render::scratch`): a chunk writes its entries by index
/// up to its own counts, and what lies past them is stale and never read.
#[derive(Default)]
pub(crate) struct RowScratch {
    rays: Vec<Ray>,
    /// The camera rays' hits; with instances, first through both levels.
    hits: Vec<Option<Hit>>,
    scene_hits: Vec<Option<SceneHit>>,
    /// Per ray, the instance it hit (empty without instances).
    instances: Vec<Option<u32>>,
    /// The hits in columns, and one light's columns for them.
    columns: HitColumns,
    light: LightColumns,
    /// Per hit, in ray order: its Phong coefficients and its color so far
    /// (the frame is in `columns`; no per-hit record is assembled); and,
    /// where the scene has unlit materials, whether it is lit (empty:
    /// every hit is).
    phong: Vec<Phong>,
    colors: Vec<Vec3>,
    lit: Vec<bool>,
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

/// Whether hit `i` is lit (its material is not unlit), given the chunk's
/// `lit` flags (empty: every hit is).
#[inline(always)]
fn is_lit(lit: &[bool], i: usize) -> bool {
    lit.get(i).copied().unwrap_or(true)
}

impl RowScratch {
    /// Bytes held at the bound, with `pass_channels` pass channels.
    pub(crate) fn bytes(pass_channels: usize) -> u64 {
        (CHUNK_RAYS
            * (size_of::<Ray>()
                + size_of::<Option<Hit>>()
                + size_of::<Option<SceneHit>>()
                + size_of::<Option<u32>>()
                + size_of::<Phong>()
                + size_of::<bool>()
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

/// Proof that this CPU has AVX2 and FMA (made only by
/// [`Avx2Rows::detect`]): the row renderer then runs compiled for them,
/// and its camera rays, frames and light columns run in AVX lanes
/// (`lanes.rs`). The bits do not change: a `target_feature` function only
/// changes the instructions chosen (wider registers, three-operand
/// forms), never the operations, and no multiply-add is fused unless the
/// code asks for one (glam's `cfg(target_feature = "fma")` paths are
/// decided per crate at build time, so they stay as built).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx2Rows {
    _detected: (),
}

impl Avx2Rows {
    pub(crate) fn detect() -> Option<Avx2Rows> {
        #[cfg(target_arch = "x86_64")]
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            return Some(Avx2Rows { _detected: () });
        }
        None
    }
}

impl Renderer<'_> {
    /// Row `j` into `out` (one pixel per entry): linear RGB and coverage,
    /// and the passes, averaged over each pixel's samples; adds the shadow
    /// rays it traced to `shadow_rays`. `bundles` false traces every ray on
    /// its own (the same answers).
    pub(crate) fn row(&self, j: u32, out: &mut RowOut, sc: &mut RowScratch, shadow_rays: &mut u64, bundles: bool) {
        #[cfg(target_arch = "x86_64")]
        if let Some(cpu) = self.cpu {
            // SAFETY: `cpu` exists, so the CPU has AVX2 and FMA.
            return unsafe { self.row_avx2(cpu, j, out, sc, shadow_rays, bundles) };
        }
        self.row_any(j, out, sc, shadow_rays, bundles);
    }

    /// [`Renderer::row`] compiled for AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn row_avx2(
        &self,
        _: Avx2Rows,
        j: u32,
        out: &mut RowOut,
        sc: &mut RowScratch,
        shadow_rays: &mut u64,
        bundles: bool,
    ) {
        self.row_any(j, out, sc, shadow_rays, bundles);
    }

    /// [`Renderer::row`] for any CPU (inlined into its entries).
    #[inline(always)]
    fn row_any(&self, j: u32, out: &mut RowOut, sc: &mut RowScratch, shadow_rays: &mut u64, bundles: bool) {
        // The common case (no instance, no unlit material) compiled apart,
        // without their per-hit checks.
        if self.bvh.has_instances() || self.has_unlit {
            self.row_of::<true>(j, out, sc, shadow_rays, bundles);
        } else {
            self.row_of::<false>(j, out, sc, shadow_rays, bundles);
        }
    }

    /// [`Renderer::row`]; `GENERAL` false where the scene has no instance
    /// and no unlit material.
    #[inline(always)]
    fn row_of<const GENERAL: bool>(
        &self,
        j: u32,
        out: &mut RowOut,
        sc: &mut RowScratch,
        shadow_rays: &mut u64,
        bundles: bool,
    ) {
        let spp = self.spp();
        let c = self.layout.channel_count();
        // The single-ray path fills the columns hit by hit too: the tests
        // compare it with the lanes.
        let lanes = if bundles { self.cpu } else { None };
        sc.pixel_passes.clear();
        sc.pixel_passes.resize(c, 0.0);
        let total = out.pixels.len() * spp;
        let mut pixel = PixelSum::default();
        // The pixel being summed and its samples still to come (counted
        // down: no division per sample).
        let (mut i, mut left) = (0, spp);
        for start in (0..total).step_by(CHUNK_RAYS) {
            let end = (start + CHUNK_RAYS).min(total);
            self.camera_rays(j, start, end, &mut sc.rays, lanes);
            self.trace_camera_rays(sc, bundles);
            sc.columns.fill(self.scene, &sc.rays, &sc.hits, &sc.instances, lanes);
            self.begin_hits::<GENERAL>(sc);
            for index in 0..self.scene.lights().len() {
                self.add_light::<GENERAL>(sc, index, shadow_rays, bundles, lanes);
            }

            let mut next = 0;
            for hit in &sc.hits {
                if hit.is_some() {
                    let (triangle, w) = sc.columns.triangle(next);
                    let instance = if GENERAL { sc.columns.instance(next) } else { None };
                    let (color, lit) = (sc.colors[next], !GENERAL || is_lit(&sc.lit, next));
                    if c == 0 {
                        let color = if lit { self.finished_color(instance, triangle, w, color) } else { color };
                        pixel.add(color, true);
                    } else {
                        let values = &mut sc.passes[next * c..(next + 1) * c];
                        if lit {
                            let (texture, emission) = self.texture_and_emission_at(instance, triangle, w);
                            pixel.add(modulate(color, texture, emission), true);
                            self.hit_passes(values).finish(texture, emission);
                        } else {
                            pixel.add(color, true);
                            self.hit_passes(values).finish(None, color);
                        }
                        add_scaled(&mut sc.pixel_passes, 1.0, values);
                    }
                    next += 1;
                } else {
                    pixel.add(self.settings.background, false);
                }
                left -= 1;
                if left == 0 {
                    out.pixels[i] = pixel.average(spp);
                    pixel = PixelSum::default();
                    average_into(&mut out.passes[i * c..(i + 1) * c], &mut sc.pixel_passes, spp);
                    (i, left) = (i + 1, spp);
                }
            }
        }
    }

    /// The chunk's camera rays' closest hits into `sc.hits` (and, with
    /// instances, the instance of each into `sc.instances`).
    fn trace_camera_rays(&self, sc: &mut RowScratch, bundles: bool) {
        let n = sc.rays.len();
        sc.hits.resize(n, None);
        sc.instances.clear();
        if self.bvh.has_instances() {
            sc.scene_hits.resize(n, None);
            self.bvh.closest_hits(&sc.rays, f32::INFINITY, &mut sc.scene_hits);
            for (hit, found) in sc.hits.iter_mut().zip(&sc.scene_hits) {
                *hit = found.map(|f| f.hit);
            }
            sc.instances.extend(sc.scene_hits.iter().map(|f| f.and_then(|f| f.instance)));
        } else if bundles {
            self.bvh.world().closest_hits_coherent(&sc.rays, self.spp(), f32::INFINITY, &mut sc.hits);
        } else {
            self.bvh.world().closest_hits(&sc.rays, f32::INFINITY, &mut sc.hits);
        }
    }

    /// Per hit: its Phong coefficients and its color so far (the ambient
    /// term; an unlit material's whole color), and its passes begun.
    #[inline(always)]
    fn begin_hits<const GENERAL: bool>(&self, sc: &mut RowScratch) {
        let c = self.layout.channel_count();
        let n = sc.columns.len();
        let black = Phong { ambient: Vec3::ZERO, diffuse: Vec3::ZERO, specular: Vec3::ZERO, shininess: 0.0 };
        let (phongs, colors) = (scratch(&mut sc.phong, n, black), scratch(&mut sc.colors, n, Vec3::ZERO));
        sc.lit.clear();
        sc.passes.clear();
        for (i, ray) in sc.rays.iter().zip(&sc.hits).filter(|(_, hit)| hit.is_some()).map(|(r, _)| r).enumerate() {
            let (triangle, w) = sc.columns.triangle(i);
            let instance = if GENERAL { sc.columns.instance(i) } else { None };
            let (tris, _) = self.triangles_of(instance);
            let phong = self.phong_of(tris, triangle as usize, w);
            let unlit = if GENERAL && self.has_unlit { self.unlit_at(instance, triangle, w) } else { None };
            let color = unlit.unwrap_or_else(|| self.ambient_of(&phong));
            if c > 0 {
                let at = sc.passes.len();
                sc.passes.resize(at + c, 0.0);
                let s = sc.columns.surface(i, phong);
                let mut passes = self.begin_passes(&s, ray.origin, &mut sc.passes[at..]);
                if unlit.is_none() {
                    passes.ambient(color);
                }
            }
            colors[i] = color;
            phongs[i] = phong;
            if GENERAL && self.has_unlit {
                sc.lit.push(unlit.is_none());
            }
        }
    }

    /// Light `index`'s terms added to the lit hits its shadow rays find
    /// clear (and to their passes).
    #[inline(always)]
    fn add_light<const GENERAL: bool>(
        &self,
        sc: &mut RowScratch,
        index: usize,
        shadow_rays: &mut u64,
        bundles: bool,
        lanes: Option<Avx2Rows>,
    ) {
        let c = self.layout.channel_count();
        let light = &self.scene.lights()[index];
        let n = sc.columns.len();
        sc.pass_terms.clear();
        sc.columns.light(light, &mut sc.light, lanes);
        let shaped = has_shape(light);
        let lc = sc.light.first(n);
        let nowhere = Ray { origin: Vec3::ZERO, direction: Vec3::ZERO };
        let shadow = scratch(&mut sc.shadow, n, nowhere);
        let t_max = scratch(&mut sc.t_max, n, 0.0);
        let terms = scratch(&mut sc.terms, n, (Vec3::ZERO, 0));
        // The shadow rays (and their limits and terms) written so far.
        let mut m = 0;
        for (i, phong) in sc.phong[..n].iter().enumerate() {
            if !lc.candidate[i] || (GENERAL && !is_lit(&sc.lit, i)) {
                continue;
            }
            let (sample, shadow_ray) = lc.sample(i);
            let f = if shaped { shape_factor(light, &sample, lc.f_att[i]) } else { lc.f_att[i] };
            if f == 0.0 {
                continue;
            }
            shadow[m] = shadow_ray;
            t_max[m] = lc.t_max[i];
            terms[m] = (f * phong_terms_given(lc.n_dot_l[i], lc.r_dot_a[i], light, phong), i as u32);
            if c > 0 {
                sc.pass_terms.push((sample.l, f));
            }
            m += 1;
        }
        let (shadow, t_max, terms) = (&shadow[..m], &t_max[..m], &terms[..m]);
        *shadow_rays += m as u64;
        let blocked = scratch(&mut sc.blocked, m, false);
        if bundles && !(GENERAL && self.bvh.has_instances()) {
            self.bvh.world().occluded_coherent(shadow, self.spp(), t_max, blocked);
        } else {
            for ((ray, &t_max), blocked) in shadow.iter().zip(t_max).zip(blocked.iter_mut()) {
                *blocked = self.bvh.occluded(ray, t_max);
            }
        }
        for (k, (&(color, i), &blocked)) in terms.iter().zip(&*blocked).enumerate() {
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
}
