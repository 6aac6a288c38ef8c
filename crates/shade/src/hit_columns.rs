//! A chunk's hits in columns (structure of arrays), for the row
//! renderer: Shading steps 1–5 (the hit frame, then per light its
//! direction, attenuation, shadow ray and the dot products of the Phong
//! terms) run four hits at a time in SIMD lanes (`lanes.rs`), with the
//! operations of the one-hit functions in `render.rs` and `lighting.rs` in
//! the same order, so the bits are the same (the `packet_path` tests
//! compare the row paths bit for bit); the shadow ray's origin offset
//! runs in lanes too (`offset_ray_origin_unit4`). What cannot run in lanes
//! (the material and its `powf`, the spot cone, an instance's matrices)
//! stays per hit.
use glam::Vec3;
use strahl_accel::{Hit, Ray, offset_ray_origin_unit4};
use strahl_scene::{LightKind, Lightsource, Phong, Scene};

use crate::lanes::{F4, M4, V3, WIDTH};
use crate::lighting::LightSample;
use crate::render::{Surface, WorldPoint, barycentric, facing, scratch, triangles_of, world_point};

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

    /// Lane group `i..i + WIDTH`.
    #[inline(always)]
    fn load(&self, i: usize) -> V3 {
        V3 { x: F4::from_slice(&self.x[i..]), y: F4::from_slice(&self.y[i..]), z: F4::from_slice(&self.z[i..]) }
    }

    #[inline(always)]
    fn store(&mut self, i: usize, v: V3) {
        v.x.write_to_slice(&mut self.x[i..]);
        v.y.write_to_slice(&mut self.y[i..]);
        v.z.write_to_slice(&mut self.z[i..]);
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

/// Corner `k` of four triangles into lanes.
#[inline(always)]
fn corner(t: &[&[Vec3; 3]; WIDTH], k: usize) -> V3 {
    V3 {
        x: F4::new(t[0][k].x, t[1][k].x, t[2][k].x, t[3][k].x),
        y: F4::new(t[0][k].y, t[1][k].y, t[2][k].y, t[3][k].y),
        z: F4::new(t[0][k].z, t[1][k].z, t[2][k].z, t[3][k].z),
    }
}

/// Four vectors into lanes.
#[inline(always)]
fn gather(v: &[Vec3]) -> V3 {
    V3 {
        x: F4::new(v[0].x, v[1].x, v[2].x, v[3].x),
        y: F4::new(v[0].y, v[1].y, v[2].y, v[3].y),
        z: F4::new(v[0].z, v[1].z, v[2].z, v[3].z),
    }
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
        let n = n.next_multiple_of(WIDTH);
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

    /// Takes the hits of `rays`, in ray order, and computes their frames.
    /// `instances` gives each ray's instance (empty: none has one).
    #[inline(always)]
    pub fn fill(&mut self, scene: &Scene, rays: &[Ray], hits: &[Option<Hit>], instances: &[Option<u32>]) {
        let bound = rays.len().next_multiple_of(WIDTH);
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
        let padded = n.next_multiple_of(WIDTH);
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
        self.frames(scene, padded);
    }

    /// Steps 1–2 for every hit, as `Renderer::surface` computes them
    /// (`world_point`, then `facing`): four world-space hits at a time in
    /// lanes; a group with an instanced hit one hit at a time.
    #[inline(always)]
    fn frames(&mut self, scene: &Scene, padded: usize) {
        let instanced = !self.instances.is_empty();
        for c in [&mut self.p, &mut self.geometric, &mut self.n, &mut self.a] {
            c.reserve_len(padded);
        }
        let tris = scene.triangles();
        for (g, (hits, directions)) in
            self.hits[..padded].chunks_exact(WIDTH).zip(self.directions[..padded].chunks_exact(WIDTH)).enumerate()
        {
            let i = g * WIDTH;
            if instanced && self.instances[i..i + WIDTH].iter().any(Option::is_some) {
                for k in i..i + WIDTH {
                    let (tris, instance) = triangles_of(scene, self.instances[k]);
                    let hit = &self.hits[k];
                    let w = barycentric(hit.u, hit.v);
                    let WorldPoint { p, geometric, interpolated } =
                        world_point(tris, instance, hit.triangle as usize, w);
                    let (n, a) = facing(interpolated, geometric, self.directions[k]);
                    self.p.store_lane(k, p);
                    self.geometric.store_lane(k, geometric);
                    self.n.store_lane(k, n);
                    self.a.store_lane(k, a);
                }
                continue;
            }
            let (h0, h1, h2, h3) = (&hits[0], &hits[1], &hits[2], &hits[3]);
            let u = F4::new(h0.u, h1.u, h2.u, h3.u);
            let v = F4::new(h0.v, h1.v, h2.v, h3.v);
            let w = [F4::ONE - u - v, u, v];
            let tri = |h: &Hit| h.triangle as usize;
            let corners = [
                &tris.positions[tri(h0)],
                &tris.positions[tri(h1)],
                &tris.positions[tri(h2)],
                &tris.positions[tri(h3)],
            ];
            let normals =
                [&tris.normals[tri(h0)], &tris.normals[tri(h1)], &tris.normals[tri(h2)], &tris.normals[tri(h3)]];
            let (v0, v1, v2) = (corner(&corners, 0), corner(&corners, 1), corner(&corners, 2));
            let (n0, n1, n2) = (corner(&normals, 0), corner(&normals, 1), corner(&normals, 2));
            let p = v0.scale(w[0]).add(v1.scale(w[1])).add(v2.scale(w[2]));
            let geometric = v1.sub(v0).cross(v2.sub(v0)).normalize_or_zero();
            let interpolated = n0.scale(w[0]).add(n1.scale(w[1])).add(n2.scale(w[2])).normalize_or_zero();
            let n = V3::select(interpolated.is_zero(), geometric, interpolated);
            let a = gather(directions).normalize().neg();
            let n = V3::select(n.dot(a).cmplt(F4::ZERO), n.neg(), n);
            self.p.store(i, p);
            self.geometric.store(i, geometric);
            self.n.store(i, n);
            self.a.store(i, a);
        }
    }

    /// Steps 3–5 of one light for every hit, as `Renderer::light_term`
    /// computes them (`LightSample::try_new`, n·l, `attenuation`,
    /// `shadow_ray`, the dot products of `phong_terms`): into `out`.
    #[inline(always)]
    pub fn light(&self, light: &Lightsource, out: &mut LightColumns) {
        let padded = self.len.next_multiple_of(WIDTH);
        out.reserve_len(padded);
        if light.diffuse == Vec3::ZERO && light.specular == Vec3::ZERO {
            // No hit is a candidate (and no other column is read).
            out.candidate[..padded].fill(false);
            return;
        }
        let (c0, c1, c2) = (F4::splat(light.const_att), F4::splat(light.lin_att), F4::splat(light.quad_att));
        let unattenuated = light.const_att == 0.0 && light.lin_att == 0.0 && light.quad_att == 0.0;
        // `attenuation` at d = ∞.
        let at_infinity =
            F4::splat(if light.lin_att > 0.0 || light.quad_att > 0.0 { 0.0 } else { 1.0 / light.const_att });
        let finite_light = !matches!(light.kind, LightKind::Directional { .. });
        for i in (0..padded).step_by(WIDTH) {
            let p = self.p.load(i);
            let (l, distance, exists) = match light.kind {
                LightKind::Point { position } | LightKind::Spot { position, .. } => {
                    let to = V3::splat(position).sub(p);
                    let distance = to.length();
                    let exists = distance.cmpgt(F4::ZERO) & distance.is_finite_mask();
                    (to.div(distance), distance, exists)
                }
                LightKind::Directional { direction } => {
                    (V3::splat(-direction), F4::INFINITY, M4::new(true, true, true, true))
                }
            };
            let n = self.n.load(i);
            let n_dot_l = n.dot(l);
            // `light_term` goes on past a NaN n·l: `!(n·l <= 0)`.
            let candidate = exists & !n_dot_l.cmple(F4::ZERO);
            let r = n.scale(F4::splat(2.0) * n_dot_l).sub(l);
            let r_dot_a = r.dot(self.a.load(i));
            let f_att = if unattenuated {
                F4::ONE
            } else {
                let finite = F4::ONE / (c0 + c1 * distance + c2 * distance * distance);
                F4::select(distance.cmpeq(F4::INFINITY), at_infinity, finite)
            };
            // `shadow_ray`: off the surface on the light's side.
            let g = self.geometric.load(i);
            let side = V3::select(g.dot(l).cmpge(F4::ZERO), g, g.neg()).normalize_or_zero();
            let target = p.add(l.scale(distance));
            out.l.store(i, l);
            distance.write_to_slice(&mut out.distance[i..]);
            n_dot_l.write_to_slice(&mut out.n_dot_l[i..]);
            r_dot_a.write_to_slice(&mut out.r_dot_a[i..]);
            f_att.write_to_slice(&mut out.f_att[i..]);
            let [x, y, z] = offset_ray_origin_unit4([p.x, p.y, p.z], [side.x, side.y, side.z]);
            let origin = V3 { x, y, z };
            out.origin.store(i, origin);
            out.direction.store(i, if finite_light { target.sub(origin) } else { l });
            let candidates = &mut out.candidate[i..i + WIDTH];
            for (k, flag) in candidates.iter_mut().enumerate() {
                *flag = candidate.test(k);
            }
            F4::splat(if finite_light { 1.0 } else { f32::INFINITY }).write_to_slice(&mut out.t_max[i..]);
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
        let n = n.next_multiple_of(WIDTH);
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
