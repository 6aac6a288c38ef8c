//! # strahl-accel
//!
//! A BVH over world-space triangles answering the two queries a ray tracer
//! asks: the closest hit along a ray, and whether a shadow segment is
//! blocked. (Placeholder: brute force until issue 3 lands the obvhs BVH;
//! the API is the one the renderer uses.)
use glam::Vec3;

/// A ray `origin + t · direction`; `direction` need not be unit length
/// (`t` is measured in multiples of it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub direction: Vec3,
}

/// The nearest intersection: `p = (1 − u − v)·v0 + u·v1 + v·v2` of
/// triangle `triangle` (an index into the slice the BVH was built from).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub triangle: u32,
    pub t: f32,
    pub u: f32,
    pub v: f32,
}

pub struct Bvh {
    triangles: Vec<[Vec3; 3]>,
}

impl Bvh {
    /// Builds over `triangles` (world space). Degenerate or non-finite
    /// triangles are kept in the numbering but never hit.
    pub fn build(triangles: &[[Vec3; 3]]) -> Bvh {
        Bvh { triangles: triangles.to_vec() }
    }

    /// The nearest hit with 0 < t < `t_max`.
    pub fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        for (i, tri) in self.triangles.iter().enumerate() {
            if let Some((t, u, v)) = intersect(ray, tri) {
                if t < t_best {
                    t_best = t;
                    best = Some(Hit { triangle: i as u32, t, u, v });
                }
            }
        }
        best
    }

    /// Whether any triangle is hit with 0 < t < `t_max`.
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.triangles.iter().any(|tri| matches!(intersect(ray, tri), Some((t, _, _)) if t < t_max))
    }
}

/// Moves a point off a surface along the geometric normal `n` (any length,
/// either side) so that a ray leaving it toward the `n` side does not hit
/// the surface it starts on.
pub fn offset_ray_origin(p: Vec3, n: Vec3) -> Vec3 {
    let n = n.normalize_or_zero();
    p + n * (1e-4 * (1.0 + p.abs().max_element()))
}

fn intersect(ray: &Ray, [v0, v1, v2]: &[Vec3; 3]) -> Option<(f32, f32, f32)> {
    let e1 = *v1 - *v0;
    let e2 = *v2 - *v0;
    let pv = ray.direction.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let tv = ray.origin - *v0;
    let u = tv.dot(pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = tv.cross(e1);
    let v = ray.direction.dot(qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(qv) * inv;
    (t > 0.0).then_some((t, u, v))
}
