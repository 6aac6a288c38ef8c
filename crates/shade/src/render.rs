//! The render call (rows in parallel) and the shading of one hit (contract,
//! Shading 1–9).
//!
//! One row renderer (`row.rs`) serves every scene without MASK or BLEND
//! materials: a row's camera rays in chunks of at most [`CHUNK_RAYS`] (a
//! pixel's samples in order, then the next pixel's), so a thread's
//! scratch is bounded whatever the width and sample count
//! ([`scratch_bytes_per_thread`]), each chunk traced as bundles and shaded
//! in columns. Scenes with MASK or BLEND materials take `layers.rs`: each
//! camera sample through its layers, each shadow ray through what it
//! crosses (contract, Alpha), each hit shaded by [`Renderer::shade`] here,
//! whose steps the columns repeat in lanes.
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use strahl_accel::{Hit, Ray, SceneBvh, offset_ray_origin};
use strahl_scene::{Instance, Lightsource, Material, MaterialModel, Phong, Scene, Triangles};

use crate::layers::LayerScratch;
use crate::lighting::{LightSample, light_factor, phong_parts, phong_terms};
use crate::passes::{HitPasses, PassLayout, split_layers};
use crate::row::{Avx2Rows, RowScratch};
use crate::sampling::PixelSampler;
use crate::texture_sample::TexelDecode;
use crate::{CameraRays, Film, Prepared, RenderRequest, RenderSettings, RowPath, TextureDecode};

/// Camera rays traced per batch: bounds the per-thread scratch.
pub(crate) const CHUNK_RAYS: usize = 256;

/// The first `n` entries of scratch buffer `v`, grown with `fill` where it
/// is shorter. Entries already there keep their stale values: the callers
/// write every entry they later read, by index with a count of their own
/// (no `push`, whose length goes through memory on every call, and no
/// clearing per chunk).
#[inline(always)]
pub(crate) fn scratch<T: Copy>(v: &mut Vec<T>, n: usize, fill: T) -> &mut [T] {
    if v.len() < n {
        v.resize(n, fill);
    }
    &mut v[..n]
}

/// How many rays a render traced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    pub camera: u64,
    pub shadow: u64,
}

/// A finished render: the film (the request's rows) and the rays traced.
#[derive(Clone, Debug, PartialEq)]
pub struct Rendered {
    pub film: Film,
    pub rays: RayCounts,
}

/// The render stopped because its cancel flag was set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cancelled;

impl std::fmt::Display for Cancelled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the render was cancelled")
    }
}

impl std::error::Error for Cancelled {}

/// Bytes of scratch each rendering thread holds (both row paths'
/// buffers at their bound) for a render with `pass_channels` pass
/// channels, for the memory limit.
#[must_use]
pub fn scratch_bytes_per_thread(pass_channels: usize) -> u64 {
    RowScratch::bytes(pass_channels) + LayerScratch::bytes(pass_channels)
}

/// Renders `request`'s rows of `prepared` through its active camera: a
/// film whose pixels are, bit for bit, those rows of the whole image,
/// whatever rayon pool it runs in and however many threads it has.
/// `progress(rows_done, rows)` is called from worker threads as rows
/// finish. When `cancel` becomes true (from any thread), rows not yet
/// started are skipped and `Err(Cancelled)` comes back within about one
/// row's time per worker.
pub fn render(
    prepared: &Prepared,
    request: &RenderRequest,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: &AtomicBool,
) -> Result<Rendered, Cancelled> {
    let settings = request.settings();
    let rows = request.rows();
    let layout = request.pass_layout();
    let renderer = Renderer::new(prepared.scene(), prepared.bvh(), settings, layout);
    let (w, h) = (settings.width as usize, rows.len());
    let mut pixels = vec![[0.0f32; 4]; w * h];
    // Each row's pass values, interleaved per pixel; without passes, one
    // unused float per row, so that rows still pair up with a chunk.
    let stride = (w * layout.channel_count()).max(1);
    let mut pass_values = vec![0.0f32; h * stride];
    let rows_done = AtomicUsize::new(0);
    let shadow_rays = AtomicU64::new(0);
    let path = prepared.row_path();
    pixels.par_chunks_mut(w).zip(pass_values.par_chunks_mut(stride)).enumerate().for_each_init(
        Scratch::default,
        |scratch, (k, (row, row_passes))| {
            if cancel.load(Ordering::Relaxed) {
                return;
            }
            let mut shadow = 0;
            let j = rows.start + k as u32;
            let mut out = RowOut { pixels: row, passes: row_passes };
            match path {
                RowPath::Bundles => renderer.row(j, &mut out, &mut scratch.row, &mut shadow, true),
                RowPath::SingleRays => renderer.row(j, &mut out, &mut scratch.row, &mut shadow, false),
                RowPath::Layers => renderer.row_layers(j, &mut out, &mut scratch.layers, &mut shadow),
            }
            shadow_rays.fetch_add(shadow, Ordering::Relaxed);
            progress(rows_done.fetch_add(1, Ordering::Relaxed) + 1, h);
        },
    );
    if cancel.load(Ordering::Relaxed) {
        return Err(Cancelled);
    }
    let rays = RayCounts { camera: (w * h) as u64 * settings.spp as u64, shadow: shadow_rays.into_inner() };
    let passes = if layout.is_empty() { Vec::new() } else { split_layers(layout, w * h, &pass_values) };
    Ok(Rendered { film: Film { width: settings.width, height: h as u32, pixels, passes }, rays })
}

/// One row's outputs: a pixel per entry, and the pixels' pass vectors
/// (one after the other; unused without passes).
pub(crate) struct RowOut<'a> {
    pub pixels: &'a mut [[f32; 4]],
    pub passes: &'a mut [f32],
}

/// A thread's reusable buffers (the row path not in use leaves its part
/// empty).
#[derive(Default)]
struct Scratch {
    row: RowScratch,
    layers: LayerScratch,
}

/// A hit's point and normals in world space.
pub(crate) struct WorldPoint {
    /// World-space hit point.
    pub p: Vec3,
    /// Unit geometric normal in world space, in the orientation of the
    /// triangle's winding (zero for a degenerate triangle).
    pub geometric: Vec3,
    /// Interpolated vertex normal in world space, unit length or zero.
    pub interpolated: Vec3,
}

impl WorldPoint {
    /// A world-space triangle's point and normals at barycentrics `w`
    /// (vertex positions `v`, vertex normals `normals`).
    #[inline(always)]
    pub(crate) fn interpolate(v: &[Vec3; 3], normals: &[Vec3; 3], w: Vec3) -> WorldPoint {
        let [v0, v1, v2] = *v;
        let p = v0 * w.x + v1 * w.y + v2 * w.z;
        let geometric = (v1 - v0).cross(v2 - v0).normalize_or_zero();
        let [n0, n1, n2] = *normals;
        let interpolated = (n0 * w.x + n1 * w.y + n2 * w.z).normalize_or_zero();
        WorldPoint { p, geometric, interpolated }
    }
}

/// The barycentric weights of v0, v1, v2 at a hit's (u, v).
#[inline(always)]
pub(crate) fn barycentric(u: f32, v: f32) -> Vec3 {
    Vec3::new(1.0 - u - v, u, v)
}

/// Step 2: the shading normal n (the interpolated one, or the geometric
/// one where that is zero) turned toward the eye, and the unit direction
/// a toward the eye, for a ray of direction `direction`.
#[inline(always)]
pub(crate) fn facing(interpolated: Vec3, geometric: Vec3, direction: Vec3) -> (Vec3, Vec3) {
    let mut n = interpolated;
    if n == Vec3::ZERO {
        n = geometric;
    }
    let a = -direction.normalize();
    if n.dot(a) < 0.0 {
        n = -n;
    }
    (n, a)
}

/// Everything one pixel needs, shared read-only by all threads.
pub(crate) struct Renderer<'a> {
    pub(crate) scene: &'a Scene,
    pub(crate) bvh: &'a SceneBvh,
    pub(crate) settings: &'a RenderSettings,
    /// The passes to fill (empty: the beauty only).
    pub(crate) layout: &'a PassLayout,
    pub(crate) camera: CameraRays,
    pub(crate) sampler: PixelSampler,
    base_decode: TexelDecode,
    emissive_decode: TexelDecode,
    /// Σ over all lights of their ambient intensity, plus `--ambient`.
    ambient_intensity: Vec3,
    /// Whether any material is MASK or BLEND: then every ray takes the
    /// filtered (any-hit) path, else the plain one.
    non_opaque: bool,
    /// Whether any material is BLEND (shadow rays then walk the layers).
    pub(crate) blend: bool,
    /// Whether any material is KHR_materials_unlit.
    pub(crate) has_unlit: bool,
    /// Where the CPU has AVX2 and FMA: the row renderer then runs compiled
    /// for them (`row.rs`).
    pub(crate) cpu: Option<crate::row::Avx2Rows>,
}

/// A hit point with what its lights need (Shading steps 1–2 done).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Surface {
    /// The instance hit (`None`: a world-space triangle).
    pub instance: Option<u32>,
    /// Index into that instance's mesh, or into the world-space triangles.
    pub triangle: u32,
    /// Barycentric weights of v0, v1, v2.
    pub w: Vec3,
    /// World-space point, unit geometric normal, unit shading normal
    /// turned toward the eye, unit direction toward the eye.
    pub p: Vec3,
    pub geometric: Vec3,
    pub n: Vec3,
    pub a: Vec3,
    pub phong: Phong,
}

/// One light's contribution to a surface, if its shadow ray is clear.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LightTerm {
    pub shadow_ray: Ray,
    pub t_max: f32,
    /// f_att · (diffuse + specular), as the beauty adds it.
    pub color: Vec3,
    /// The unit direction to the light and f_att (for the passes).
    pub l: Vec3,
    pub f: f32,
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
    pub fn new(scene: &'a Scene, bvh: &'a SceneBvh, settings: &'a RenderSettings, layout: &'a PassLayout) -> Self {
        let ambient_intensity = scene.lights().iter().map(|l| l.ambient).sum::<Vec3>() + settings.ambient;
        Renderer {
            scene,
            bvh,
            settings,
            layout,
            camera: CameraRays::new(scene.active_camera(), settings.width, settings.height),
            sampler: PixelSampler::new(settings.spp),
            base_decode: TexelDecode::new(settings.texture_decode),
            emissive_decode: TexelDecode::new(TextureDecode::Srgb),
            ambient_intensity,
            non_opaque: scene.has_non_opaque(),
            blend: scene.has_blend(),
            has_unlit: scene.materials().iter().any(|m| m.model == MaterialModel::Unlit),
            cpu: crate::row::Avx2Rows::detect(),
        }
    }

    /// Samples per pixel (at least 1).
    pub fn spp(&self) -> usize {
        self.settings.spp.max(1) as usize
    }

    /// Camera rays `start..end` of row `j` (ray `k` is sample `k % spp` of
    /// pixel `k / spp`) into `rays`: in AVX lanes where `cpu` is given and
    /// the camera allows, else one by one (the same bits). (Always inlined:
    /// the row renderer's CPU-specific entry compiles it for that CPU.)
    #[inline(always)]
    pub fn camera_rays(&self, j: u32, start: usize, end: usize, rays: &mut Vec<Ray>, cpu: Option<Avx2Rows>) {
        rays.clear();
        rays.reserve(end - start);
        let mut cursor = self.sampler.cursor(start, j);
        let mut sample = || self.sampler.next(&mut cursor);
        let n = end - start;
        #[cfg(target_arch = "x86_64")]
        if let (Some(_), true) = (cpu, self.camera.has_lanes()) {
            use crate::lanes::WIDTH;
            for _ in 0..n / WIDTH {
                let (mut i, mut u, mut v) = ([0; WIDTH], [0.0; WIDTH], [0.0; WIDTH]);
                for k in 0..WIDTH {
                    (i[k], u[k], v[k]) = sample();
                }
                // SAFETY: `cpu` exists, so the CPU has AVX2 and FMA.
                unsafe { self.camera.rays_avx2(i, j, u, v, rays) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = cpu; // the lanes are x86-64 only
        for _ in rays.len()..n {
            let (i, u, v) = sample();
            rays.push(self.camera.ray(i, j, u, v));
        }
    }

    /// Steps 1–8 for one hit: its color; where `passes` is given (a
    /// vector of the layout's length), its pass values too. `eye` is the
    /// camera ray's origin (the depth pass is measured from it).
    pub(crate) fn shade(
        &self,
        ray: &Ray,
        eye: Vec3,
        instance: Option<u32>,
        hit: &Hit,
        shadow_rays: &mut u64,
        passes: Option<&mut [f32]>,
    ) -> Vec3 {
        let s = self.surface(ray, instance, hit);
        let mut passes = passes.map(|values| self.begin_passes(&s, eye, values));
        if let Some(color) = self.unlit(&s) {
            if let Some(p) = passes.as_mut() {
                p.finish(None, color);
            }
            return color;
        }
        let mut color = self.ambient(&s);
        if let Some(p) = passes.as_mut() {
            p.ambient(color);
        }
        for (index, light) in self.scene.lights().iter().enumerate() {
            let Some(term) = self.light_term(&s, light) else { continue };
            *shadow_rays += 1;
            let transmit = if !self.non_opaque {
                if self.bvh.occluded(&term.shadow_ray, term.t_max) { 0.0 } else { 1.0 }
            } else {
                self.transmittance(&term)
            };
            if transmit > 0.0 {
                color += if transmit == 1.0 { term.color } else { transmit * term.color };
            }
            if let Some(p) = passes.as_mut() {
                self.light_passes(p, index, &s, light, (term.l, term.f), transmit);
            }
        }
        let (texture, emission) = self.texture_and_emission(&s);
        if let Some(p) = passes.as_mut() {
            p.finish(texture, emission);
        }
        modulate(color, texture, emission)
    }

    /// A view of a hit's pass vector (filled already, or to be).
    pub(crate) fn hit_passes<'v>(&'v self, values: &'v mut [f32]) -> HitPasses<'v> {
        HitPasses { layout: self.layout, values }
    }

    /// A hit's pass vector over `values`, its geometric passes written.
    pub(crate) fn begin_passes<'v>(&'v self, s: &Surface, eye: Vec3, values: &'v mut [f32]) -> HitPasses<'v> {
        let mut passes = HitPasses { layout: self.layout, values };
        let (tris, _) = self.triangles_of(s.instance);
        let uv = tris.uvs0.get(s.triangle as usize).map_or(Vec2::ZERO, |uv| interpolate2(uv, s.w));
        passes.begin(s.n, (s.p - eye).length(), s.p, uv);
        passes
    }

    /// One light's passes at a surface: the fraction `transmit` of its
    /// diffuse and specular parts reaches the surface, the rest is shadowed.
    pub(crate) fn light_passes(
        &self,
        passes: &mut HitPasses,
        index: usize,
        s: &Surface,
        light: &Lightsource,
        (l, f): (Vec3, f32),
        transmit: f32,
    ) {
        let (diffuse, specular) = phong_parts(s.n, l, s.a, light, &s.phong);
        let (diffuse, specular) = (f * diffuse, f * specular.unwrap_or(Vec3::ZERO));
        if transmit > 0.0 {
            passes.lit(index, transmit * diffuse, transmit * specular);
        }
        if transmit < 1.0 {
            passes.shadowed((1.0 - transmit) * (diffuse + specular));
        }
    }

    /// KHR_materials_unlit: I = b · COLOR_0 · T, with no light, shadow,
    /// ambient or emission; `None` for a lit material.
    fn unlit(&self, s: &Surface) -> Option<Vec3> {
        self.unlit_at(s.instance, s.triangle, s.w)
    }

    /// [`Renderer::unlit`] at barycentric weights `w` of triangle
    /// `triangle` (of instance `instance`'s mesh, or of the world's).
    pub(crate) fn unlit_at(&self, instance: Option<u32>, triangle: u32, w: Vec3) -> Option<Vec3> {
        let scene = self.scene;
        let (tris, material) = self.material_at(instance, triangle);
        if material.model != MaterialModel::Unlit {
            return None;
        }
        let t = triangle as usize;
        let vertex_color = tris.colors.get(t).map_or(Vec3::ONE, |c| interpolate3(c, w));
        let mut color = material.base_color * vertex_color;
        if let Some(tex) = &material.texture {
            let uv = tris.base_uvs.get(t).map_or(Vec2::ZERO, |uv| interpolate2(uv, w));
            color *= self.base_decode.sample(&scene.textures()[tex.texture as usize], tex, uv);
        }
        Some(color)
    }

    /// [`triangles_of`] in this scene.
    #[inline(always)]
    pub(crate) fn triangles_of(&self, instance: Option<u32>) -> (&'a Triangles, Option<&'a Instance>) {
        triangles_of(self.scene, instance)
    }

    /// Steps 1–2: the hit point, its normals (the interpolated one turned
    /// toward the eye), and its Phong coefficients; `instance` is the
    /// instance hit (`None`: a world-space triangle).
    pub fn surface(&self, ray: &Ray, instance: Option<u32>, hit: &Hit) -> Surface {
        let (tris, inst) = self.triangles_of(instance);
        let t = hit.triangle as usize;
        let w = barycentric(hit.u, hit.v);
        let WorldPoint { p, geometric, interpolated } = world_point(tris, inst, t, w);
        let (n, a) = facing(interpolated, geometric, ray.direction);
        Surface { instance, triangle: hit.triangle, w, p, geometric, n, a, phong: self.phong_of(tris, t, w) }
    }

    /// The Phong coefficients of triangle `t` of `tris` at barycentrics `w`.
    /// (Always inlined: the row renderer's CPU-specific entry compiles it
    /// for that CPU.)
    #[inline(always)]
    pub(crate) fn phong_of(&self, tris: &Triangles, t: usize, w: Vec3) -> Phong {
        let material = &self.scene.materials()[tris.material_ids[t] as usize];
        let vertex_color = match tris.colors.get(t) {
            Some(c) => interpolate3(c, w),
            None => Vec3::ONE,
        };
        material.phong(vertex_color)
    }

    /// Step 6's ambient term: over every light, visible or not.
    pub fn ambient(&self, s: &Surface) -> Vec3 {
        self.ambient_of(&s.phong)
    }

    /// [`Renderer::ambient`] of a surface with coefficients `phong`.
    #[inline(always)]
    pub(crate) fn ambient_of(&self, phong: &Phong) -> Vec3 {
        self.ambient_intensity * phong.ambient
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
        Some(LightTerm { shadow_ray, t_max, color: f * phong_terms(s.n, l, s.a, light, &s.phong), l, f })
    }

    /// Steps 7–8's inputs: the texture color T where the material has a
    /// base color texture, and the emission.
    #[inline]
    pub fn texture_and_emission(&self, s: &Surface) -> (Option<Vec3>, Vec3) {
        self.texture_and_emission_at(s.instance, s.triangle, s.w)
    }

    /// [`Renderer::texture_and_emission`] at barycentric weights `w` of
    /// triangle `triangle` (of instance `instance`'s mesh, or of the world's
    /// triangles). Inlined, so that an untextured material costs a load.
    #[inline(always)]
    pub(crate) fn texture_and_emission_at(
        &self,
        instance: Option<u32>,
        triangle: u32,
        w: Vec3,
    ) -> (Option<Vec3>, Vec3) {
        let (tris, material) = self.material_at(instance, triangle);
        if !textured(material) {
            return (None, material.emissive);
        }
        self.sampled_texture_and_emission(triangle, w, tris, material)
    }

    /// `modulate(color, texture_and_emission_at(…))`: the finished color of
    /// a hit whose lights summed to `color`. The untextured case stays in
    /// registers (no pair of results through memory).
    #[inline(always)]
    pub(crate) fn finished_color(&self, instance: Option<u32>, triangle: u32, w: Vec3, color: Vec3) -> Vec3 {
        let (tris, material) = self.material_at(instance, triangle);
        if !textured(material) {
            return modulate(color, None, material.emissive);
        }
        let (texture, emission) = self.sampled_texture_and_emission(triangle, w, tris, material);
        modulate(color, texture, emission)
    }

    /// The triangles `triangle` indexes (of instance `instance`'s mesh, or
    /// the world's) and its material.
    #[inline(always)]
    pub(crate) fn material_at(&self, instance: Option<u32>, triangle: u32) -> (&'a Triangles, &'a Material) {
        let (tris, _) = self.triangles_of(instance);
        (tris, &self.scene.materials()[tris.material_ids[triangle as usize] as usize])
    }

    /// [`Renderer::texture_and_emission`] for a material with a texture.
    #[inline(never)]
    fn sampled_texture_and_emission(
        &self,
        triangle: u32,
        w: Vec3,
        tris: &Triangles,
        material: &Material,
    ) -> (Option<Vec3>, Vec3) {
        let scene = self.scene;
        let t = triangle as usize;
        let texture = material.texture.as_ref().map(|tex| {
            let uv = tris.base_uvs.get(t).map_or(Vec2::ZERO, |uv| interpolate2(uv, w));
            self.base_decode.sample(&scene.textures()[tex.texture as usize], tex, uv)
        });
        let mut emissive = material.emissive;
        if let Some(tex) = &material.emissive_texture {
            let uv = tris.emissive_uvs.get(t).map_or(Vec2::ZERO, |uv| interpolate2(uv, w));
            emissive *= self.emissive_decode.sample(&scene.textures()[tex.texture as usize], tex, uv);
        }
        (texture, emissive)
    }
}

/// The triangles a hit indexes: the world-space ones, or the instance's
/// mesh (object space) and the instance.
#[inline(always)]
pub(crate) fn triangles_of(scene: &Scene, instance: Option<u32>) -> (&Triangles, Option<&Instance>) {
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
pub(crate) fn world_point(tris: &Triangles, instance: Option<&Instance>, t: usize, w: Vec3) -> WorldPoint {
    let mut normals = tris.normals[t];
    if let Some(i) = instance {
        normals = normals.map(|n| i.normal_to_world(n));
    }
    let mut point = WorldPoint::interpolate(&tris.positions[t], &normals, w);
    if let Some(i) = instance {
        point.p = i.point_to_world(point.p);
        point.geometric = i.normal_to_world(point.geometric);
    }
    point
}

/// Whether a material has a base color or emissive texture to sample.
#[inline(always)]
fn textured(material: &Material) -> bool {
    material.texture.is_some() || material.emissive_texture.is_some()
}

/// Steps 7–8: the texture modulates the whole color, then emission is
/// added, unmodulated and unshadowed.
#[inline(always)]
pub(crate) fn modulate(mut color: Vec3, texture: Option<Vec3>, emission: Vec3) -> Vec3 {
    if let Some(t) = texture {
        color *= t;
    }
    color + emission
}

/// `sum += k · v`, element by element.
pub(crate) fn add_scaled(sum: &mut [f32], k: f32, v: &[f32]) {
    for (s, x) in sum.iter_mut().zip(v) {
        *s += k * x;
    }
}

/// A pixel's pass values: the sums over its `spp` samples divided as the
/// beauty's are; the sums are zeroed for the next pixel.
pub(crate) fn average_into(out: &mut [f32], sums: &mut [f32], spp: usize) {
    let n = spp as f32;
    for (o, s) in out.iter_mut().zip(sums.iter_mut()) {
        *o = *s / n;
        *s = 0.0;
    }
}

/// Step 3's shadow ray from p toward the light, and its `t_max`. The
/// origin is moved off the surface along the geometric normal, on the
/// light's side, so that the triangle cannot shadow itself; a light at a
/// finite distance is aimed at (t = 1 is the light's position).
#[inline(always)]
pub(crate) fn shadow_ray(p: Vec3, geometric: Vec3, sample: &LightSample) -> (Ray, f32) {
    let side = if geometric.dot(sample.l) >= 0.0 { geometric } else { -geometric };
    let origin = offset_ray_origin(p, side);
    if sample.distance.is_infinite() {
        (Ray { origin, direction: sample.l }, f32::INFINITY)
    } else {
        let target = p + sample.l * sample.distance;
        (Ray { origin, direction: target - origin }, 1.0)
    }
}

/// The hit point and the unit geometric normal of a world-space triangle.
pub(crate) fn hit_point(scene: &Scene, hit: &Hit) -> (Vec3, Vec3) {
    let [v0, v1, v2] = scene.positions()[hit.triangle as usize];
    let p = v0 * (1.0 - hit.u - hit.v) + v1 * hit.u + v2 * hit.v;
    (p, (v1 - v0).cross(v2 - v0).normalize_or_zero())
}

fn interpolate3(c: &[Vec3; 3], w: Vec3) -> Vec3 {
    c[0] * w.x + c[1] * w.y + c[2] * w.z
}

fn interpolate2(c: &[Vec2; 3], w: Vec3) -> Vec2 {
    c[0] * w.x + c[1] * w.y + c[2] * w.z
}
