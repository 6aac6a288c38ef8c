//! A chunk's hits in columns (structure of arrays), for the row
//! renderer: Shading steps 1–5 (the hit frame, then per light its
//! direction, attenuation, shadow ray and the dot products of the Phong
//! terms). With AVX2 they run eight hits at a time in lanes (`lanes.rs`),
//! with the operations of the one-hit functions in `render.rs` and
//! `lighting.rs` in the same order, so the bits are the same; the shadow
//! ray's origin offset runs in lanes too (`offset_ray_origin_unit_avx2`).
//! Without AVX2, and for a group with an instanced hit, the columns are
//! filled hit by hit by those one-hit functions themselves. The
//! `packet_path` tests compare both ways bit for bit (the single-ray row
//! path fills them hit by hit). What cannot run in lanes (the material
//! and its `powf`, the spot cone, an instance's matrices) stays per hit.
use glam::Vec3;
use strahl_accel::{Hit, Ray};
#[cfg(target_arch = "x86_64")]
use strahl_scene::LightKind;
use strahl_scene::{Lightsource, Phong, Scene};

#[cfg(target_arch = "x86_64")]
use crate::lanes::{F8, M8, V3};
use crate::lighting::{LightSample, attenuation, reflected_dot};
use crate::render::{Surface, WorldPoint, barycentric, facing, scratch, shadow_ray, triangles_of, world_point};
use crate::row::Avx2Rows;

/// Hits per group: the columns are padded to whole groups, the AVX lanes'
/// width.
pub(crate) const GROUP: usize = 8;
#[cfg(target_arch = "x86_64")]
const _: () = assert!(GROUP == crate::lanes::WIDTH);

/// A column of vectors: x, y and z apart, padded to whole lane groups.
#[derive(Default)]
pub(crate) struct Column3 {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
}

impl Column3 {
    /// At least `n` entries (stale ones kept), for the lane loops to
    /// overwrite.
    fn reserve_len(&mut self, n: usize) {
        for c in [&mut self.x, &mut self.y, &mut self.z] {
            scratch(c, n, 0.0);
        }
    }

    #[inline(always)]
    pub fn get(&self, i: usize) -> Vec3 {
        Vec3::new(self.x[i], self.y[i], self.z[i])
    }

    /// Lane group `i..i + GROUP`.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn load(&self, i: usize) -> V3 {
        V3 { x: F8::load(&self.x[i..]), y: F8::load(&self.y[i..]), z: F8::load(&self.z[i..]) }
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn store(&mut self, i: usize, v: V3) {
        v.x.store(&mut self.x[i..]);
        v.y.store(&mut self.y[i..]);
        v.z.store(&mut self.z[i..]);
    }

    #[inline(always)]
    fn store_lane(&mut self, i: usize, v: Vec3) {
        self.x[i] = v.x;
        self.y[i] = v.y;
        self.z[i] = v.z;
    }

    fn bytes(n: usize) -> usize {
        3 * n * size_of::<f32>()
    }

    /// The first `n` entries (at most the column's length).
    #[inline(always)]
    fn first(&self, n: usize) -> First3<'_> {
        First3 { x: &self.x[..n], y: &self.y[..n], z: &self.z[..n] }
    }
}

/// A column's first `n` entries, as slices of exactly `n`: a loop below
/// `n` indexes them without further bounds checks.
struct First3<'a> {
    x: &'a [f32],
    y: &'a [f32],
    z: &'a [f32],
}

impl First3<'_> {
    #[inline(always)]
    fn get(&self, i: usize) -> Vec3 {
        Vec3::new(self.x[i], self.y[i], self.z[i])
    }
}

/// Corner `k` of [`GROUP`] triangles into lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn corner(t: &[&[Vec3; 3]; GROUP], k: usize) -> V3 {
    V3::from_fn(|lane| t[lane][k])
}

/// A chunk's hits, in ray order, and the frames the lane loops compute for
/// them. Columns are padded to whole lane groups (with copies of the last
/// hit); the padding's results are never read. The buffers only grow:
/// entries past the padded length are stale, and nothing reads them.
#[derive(Default)]
pub(crate) struct HitColumns {
    len: usize,
    hits: Vec<Hit>,
    /// Per hit, the instance hit (`None`: a world-space triangle); empty
    /// where no ray of the chunk could hit an instance.
    instances: Vec<Option<u32>>,
    directions: Vec<Vec3>,
    /// Steps 1–2: the world point, unit geometric normal, shading normal
    /// toward the eye and unit direction toward the eye.
    pub p: Column3,
    pub geometric: Column3,
    pub n: Column3,
    pub a: Column3,
}

impl HitColumns {
    /// Bytes held with up to `n` hits.
    pub(crate) fn bytes(n: usize) -> usize {
        let n = n.next_multiple_of(GROUP);
        n * (size_of::<Hit>() + size_of::<Option<u32>>() + size_of::<Vec3>()) + 4 * Column3::bytes(n)
    }

    /// How many hits the chunk has.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.len
    }

    /// The `i`-th hit's triangle and barycentrics.
    #[inline(always)]
    pub fn triangle(&self, i: usize) -> (u32, Vec3) {
        let hit = &self.hits[i];
        (hit.triangle, barycentric(hit.u, hit.v))
    }

    /// The instance the `i`-th hit is on (`None`: a world-space triangle).
    #[inline(always)]
    pub fn instance(&self, i: usize) -> Option<u32> {
        self.instances.get(i).copied().flatten()
    }

    /// Hit `i` as one record, with its Phong coefficients `phong` (for the
    /// passes, which take a whole surface).
    pub fn surface(&self, i: usize, phong: Phong) -> Surface {
        let (triangle, w) = self.triangle(i);
        Surface {
            instance: self.instance(i),
            triangle,
            w,
            p: self.p.get(i),
            geometric: self.geometric.get(i),
            n: self.n.get(i),
            a: self.a.get(i),
            phong,
        }
    }

    /// Takes the hits of `rays`, in ray order, and computes their frames
    /// (in lanes where `cpu` is given). `instances` gives each ray's
    /// instance (empty: none has one).
    #[inline(always)]
    pub fn fill(
        &mut self,
        scene: &Scene,
        rays: &[Ray],
        hits: &[Option<Hit>],
        instances: &[Option<u32>],
        cpu: Option<Avx2Rows>,
    ) {
        let bound = rays.len().next_multiple_of(GROUP);
        let none = Hit { triangle: 0, t: 0.0, u: 0.0, v: 0.0 };
        let out = scratch(&mut self.hits, bound, none);
        let directions = scratch(&mut self.directions, bound, Vec3::ZERO);
        let mut n = 0;
        for (ray, hit) in rays.iter().zip(hits) {
            if let Some(hit) = hit {
                out[n] = *hit;
                directions[n] = ray.direction;
                n += 1;
            }
        }
        self.len = n;
        let padded = n.next_multiple_of(GROUP);
        if n > 0 {
            let (hit, direction) = (out[n - 1], directions[n - 1]);
            out[n..padded].fill(hit);
            directions[n..padded].fill(direction);
        }
        self.instances.clear();
        if !instances.is_empty() {
            self.instances.extend(instances.iter().zip(hits).filter(|(_, h)| h.is_some()).map(|(&i, _)| i));
            if let Some(&instance) = self.instances.last() {
                self.instances.resize(padded, instance);
            }
        }
        self.frames(scene, padded, cpu);
    }

    /// Steps 1–2 for every hit, as `Renderer::surface` computes them
    /// (`world_point`, then `facing`): a group of world-space hits at a
    /// time in lanes where `cpu` is given, else (and for a group with an
    /// instanced hit) hit by hit.
    #[inline(always)]
    fn frames(&mut self, scene: &Scene, padded: usize, cpu: Option<Avx2Rows>) {
        let instanced = !self.instances.is_empty();
        for c in [&mut self.p, &mut self.geometric, &mut self.n, &mut self.a] {
            c.reserve_len(padded);
        }
        for i in (0..padded).step_by(GROUP) {
            let group_instanced = instanced && self.instances[i..i + GROUP].iter().any(Option::is_some);
            #[cfg(target_arch = "x86_64")]
            if let (Some(_), false) = (cpu, group_instanced) {
                // SAFETY: `cpu` exists, so the CPU has AVX2 and FMA.
                unsafe { self.frames_avx2(scene, i) };
                continue;
            }
            #[cfg(not(target_arch = "x86_64"))]
            let _ = (cpu, group_instanced); // the lanes are x86-64 only
            for k in i..i + GROUP {
                let (tris, instance) = triangles_of(scene, self.instance(k));
                let hit = &self.hits[k];
                let w = barycentric(hit.u, hit.v);
                let WorldPoint { p, geometric, interpolated } = world_point(tris, instance, hit.triangle as usize, w);
                let (n, a) = facing(interpolated, geometric, self.directions[k]);
                self.p.store_lane(k, p);
                self.geometric.store_lane(k, geometric);
                self.n.store_lane(k, n);
                self.a.store_lane(k, a);
            }
        }
    }

    /// [`HitColumns::frames`] of the world-space hits `i..i + GROUP`, in
    /// lanes.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn frames_avx2(&mut self, scene: &Scene, i: usize) {
        let tris = scene.triangles();
        let (hits, directions) = (&self.hits[i..i + GROUP], &self.directions[i..i + GROUP]);
        let u = F8::from_fn(|k| hits[k].u);
        let v = F8::from_fn(|k| hits[k].v);
        let w = [F8::splat(1.0) - u - v, u, v];
        let corners = std::array::from_fn(|k| &tris.positions[hits[k].triangle as usize]);
        let normals = std::array::from_fn(|k| &tris.normals[hits[k].triangle as usize]);
        let (v0, v1, v2) = (corner(&corners, 0), corner(&corners, 1), corner(&corners, 2));
        let (n0, n1, n2) = (corner(&normals, 0), corner(&normals, 1), corner(&normals, 2));
        let p = v0.scale(w[0]).add(v1.scale(w[1])).add(v2.scale(w[2]));
        let geometric = v1.sub(v0).cross(v2.sub(v0)).normalize_or_zero();
        let interpolated = n0.scale(w[0]).add(n1.scale(w[1])).add(n2.scale(w[2])).normalize_or_zero();
        let n = V3::select(interpolated.is_zero(), geometric, interpolated);
        let a = V3::from_fn(|k| directions[k]).normalize().neg();
        let n = V3::select(n.dot(a).cmplt(F8::splat(0.0)), n.neg(), n);
        self.p.store(i, p);
        self.geometric.store(i, geometric);
        self.n.store(i, n);
        self.a.store(i, a);
    }

    /// Steps 3–5 of one light for every hit, as `Renderer::light_term`
    /// computes them (`LightSample::try_new`, n·l, `attenuation`,
    /// `shadow_ray`, the dot products of `phong_terms`): into `out`; in
    /// lanes where `cpu` is given, else hit by hit.
    #[inline(always)]
    pub fn light(&self, light: &Lightsource, out: &mut LightColumns, cpu: Option<Avx2Rows>) {
        let padded = self.len.next_multiple_of(GROUP);
        out.reserve_len(padded);
        if light.diffuse == Vec3::ZERO && light.specular == Vec3::ZERO {
            // No hit is a candidate (and no other column is read).
            out.candidate[..padded].fill(false);
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if cpu.is_some() {
            // SAFETY: `cpu` exists, so the CPU has AVX2 and FMA.
            unsafe { self.light_avx2(light, out, padded) };
            return;
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = cpu; // the lanes are x86-64 only
        for i in 0..padded {
            let Some(sample) = LightSample::try_new(light, self.p.get(i)) else {
                out.candidate[i] = false;
                continue;
            };
            let (n, l) = (self.n.get(i), sample.l);
            let n_dot_l = n.dot(l);
            // `light_term` goes on past a NaN n·l: `!(n·l <= 0)`.
            out.candidate[i] = n_dot_l > 0.0 || n_dot_l.is_nan();
            out.l.store_lane(i, l);
            out.distance[i] = sample.distance;
            out.n_dot_l[i] = n_dot_l;
            out.r_dot_a[i] = reflected_dot(n, l, self.a.get(i), n_dot_l);
            out.f_att[i] = attenuation(light, sample.distance);
            let (ray, t_max) = shadow_ray(self.p.get(i), self.geometric.get(i), &sample);
            out.origin.store_lane(i, ray.origin);
            out.direction.store_lane(i, ray.direction);
            out.t_max[i] = t_max;
        }
    }

    /// [`HitColumns::light`] in lanes, for the first `padded` hits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn light_avx2(&self, light: &Lightsource, out: &mut LightColumns, padded: usize) {
        let (c0, c1, c2) = (F8::splat(light.const_att), F8::splat(light.lin_att), F8::splat(light.quad_att));
        let unattenuated = light.const_att == 0.0 && light.lin_att == 0.0 && light.quad_att == 0.0;
        // `attenuation` at d = ∞.
        let at_infinity =
            F8::splat(if light.lin_att > 0.0 || light.quad_att > 0.0 { 0.0 } else { 1.0 / light.const_att });
        let finite_light = !matches!(light.kind, LightKind::Directional { .. });
        let (zero, one, infinity) = (F8::splat(0.0), F8::splat(1.0), F8::splat(f32::INFINITY));
        for i in (0..padded).step_by(GROUP) {
            let p = self.p.load(i);
            let (l, distance, exists) = match light.kind {
                LightKind::Point { position } | LightKind::Spot { position, .. } => {
                    let to = V3::splat(position).sub(p);
                    let distance = to.length();
                    let exists = distance.cmpgt(zero) & distance.is_finite_mask();
                    (to.div(distance), distance, exists)
                }
                LightKind::Directional { direction } => (V3::splat(-direction), infinity, M8::all()),
            };
            let n = self.n.load(i);
            let n_dot_l = n.dot(l);
            // `light_term` goes on past a NaN n·l: `!(n·l <= 0)`.
            let candidate = exists & !n_dot_l.cmple(zero);
            let r = n.scale(F8::splat(2.0) * n_dot_l).sub(l);
            let r_dot_a = r.dot(self.a.load(i));
            let f_att = if unattenuated {
                one
            } else {
                let finite = one / (c0 + c1 * distance + c2 * distance * distance);
                F8::select(distance.cmpeq(infinity), at_infinity, finite)
            };
            // `shadow_ray`: off the surface on the light's side.
            let g = self.geometric.load(i);
            let side = V3::select(g.dot(l).cmpge(zero), g, g.neg()).normalize_or_zero();
            let target = p.add(l.scale(distance));
            out.l.store(i, l);
            distance.store(&mut out.distance[i..]);
            n_dot_l.store(&mut out.n_dot_l[i..]);
            r_dot_a.store(&mut out.r_dot_a[i..]);
            f_att.store(&mut out.f_att[i..]);
            let [x, y, z] = strahl_accel::offset_ray_origin_unit_avx2(
                [p.x.raw(), p.y.raw(), p.z.raw()],
                [side.x.raw(), side.y.raw(), side.z.raw()],
            );
            let origin = V3 { x: F8::from_raw(x), y: F8::from_raw(y), z: F8::from_raw(z) };
            out.origin.store(i, origin);
            out.direction.store(i, if finite_light { target.sub(origin) } else { l });
            let candidates = &mut out.candidate[i..i + GROUP];
            for (k, flag) in candidates.iter_mut().enumerate() {
                *flag = candidate.test(k);
            }
            (if finite_light { one } else { infinity }).store(&mut out.t_max[i..]);
        }
    }
}

/// One light's columns for a chunk's hits (see [`HitColumns::light`]).
#[derive(Default)]
pub(crate) struct LightColumns {
    /// Whether the light may add something (it exists, n·l > 0); f_att,
    /// the spot cone and the range window still decide.
    pub candidate: Vec<bool>,
    pub l: Column3,
    pub distance: Vec<f32>,
    pub n_dot_l: Vec<f32>,
    pub r_dot_a: Vec<f32>,
    pub f_att: Vec<f32>,
    /// The shadow ray and its `t_max`.
    pub origin: Column3,
    pub direction: Column3,
    pub t_max: Vec<f32>,
}

impl LightColumns {
    /// Bytes held with up to `n` hits.
    pub(crate) fn bytes(n: usize) -> usize {
        let n = n.next_multiple_of(GROUP);
        n * (size_of::<bool>() + 5 * size_of::<f32>()) + 3 * Column3::bytes(n)
    }

    /// At least `n` entries in every column (stale ones kept, for the lane
    /// loop to overwrite).
    fn reserve_len(&mut self, n: usize) {
        scratch(&mut self.candidate, n, false);
        for c in [&mut self.distance, &mut self.n_dot_l, &mut self.r_dot_a, &mut self.f_att, &mut self.t_max] {
            scratch(c, n, 0.0);
        }
        for c in [&mut self.l, &mut self.origin, &mut self.direction] {
            c.reserve_len(n);
        }
    }

    /// The columns of the first `n` hits (at most the columns' length),
    /// for a loop over them.
    #[inline(always)]
    pub fn first(&self, n: usize) -> LightView<'_> {
        LightView {
            candidate: &self.candidate[..n],
            l: self.l.first(n),
            distance: &self.distance[..n],
            n_dot_l: &self.n_dot_l[..n],
            r_dot_a: &self.r_dot_a[..n],
            f_att: &self.f_att[..n],
            origin: self.origin.first(n),
            direction: self.direction.first(n),
            t_max: &self.t_max[..n],
        }
    }
}

/// [`LightColumns`] of a chunk's first `n` hits, every column exactly `n`
/// long (see [`LightColumns::first`]).
pub(crate) struct LightView<'a> {
    pub candidate: &'a [bool],
    l: First3<'a>,
    distance: &'a [f32],
    pub n_dot_l: &'a [f32],
    pub r_dot_a: &'a [f32],
    pub f_att: &'a [f32],
    origin: First3<'a>,
    direction: First3<'a>,
    pub t_max: &'a [f32],
}

impl LightView<'_> {
    /// The `i`-th hit's light sample and shadow ray.
    #[inline(always)]
    pub fn sample(&self, i: usize) -> (LightSample, Ray) {
        let sample = LightSample { l: self.l.get(i), distance: self.distance[i] };
        (sample, Ray { origin: self.origin.get(i), direction: self.direction.get(i) })
    }
}
