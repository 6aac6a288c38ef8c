//! Places decoded primitives by a matrix: one [`Triangles`] entry per
//! triangle, positions through the matrix, vertex normals through its
//! inverse-transpose (renormalized), winding flipped where the determinant
//! is negative. Used for the baked world-space triangles (each draw's world
//! matrix) and for each instanced mesh (the identity: object space). Runs in
//! parallel over jobs, and over chunks of big ones, each writing its own
//! slice of pre-sized output arrays.
use glam::{Affine3A, Mat3A, Vec2, Vec3};
use rayon::prelude::*;

use super::primitive::Primitive;
use crate::Triangles;

/// Triangles placed by [`assemble`], and what went wrong on the way.
#[derive(Default)]
pub(crate) struct Assembled {
    pub triangles: Triangles,
    /// Vertex normals that were not finite or zero after the transform,
    /// replaced by the geometric normal.
    pub bad_normals: usize,
    /// Draws whose world matrix is singular (normals fall back to flat).
    pub singular_draws: usize,
}

/// Triangles per parallel task within one big draw.
const CHUNK: usize = 1 << 15;

/// The output slices one task writes; unused arrays are empty.
#[derive(Default)]
struct Out<'a> {
    positions: &'a mut [[Vec3; 3]],
    normals: &'a mut [[Vec3; 3]],
    base_uvs: &'a mut [[Vec2; 3]],
    emissive_uvs: &'a mut [[Vec2; 3]],
    uvs0: &'a mut [[Vec2; 3]],
    colors: &'a mut [[Vec3; 3]],
    color_alphas: &'a mut [[f32; 3]],
    material_ids: &'a mut [u32],
}

fn split<T>(s: &mut [T], n: usize) -> (&mut [T], &mut [T]) {
    if s.is_empty() { (Default::default(), Default::default()) } else { s.split_at_mut(n) }
}

impl<'a> Out<'a> {
    fn split_at(self, n: usize) -> (Out<'a>, Out<'a>) {
        let (p0, p1) = split(self.positions, n);
        let (n0, n1) = split(self.normals, n);
        let (b0, b1) = split(self.base_uvs, n);
        let (e0, e1) = split(self.emissive_uvs, n);
        let (u0, u1) = split(self.uvs0, n);
        let (c0, c1) = split(self.colors, n);
        let (a0, a1) = split(self.color_alphas, n);
        let (m0, m1) = split(self.material_ids, n);
        (
            Out {
                positions: p0,
                normals: n0,
                base_uvs: b0,
                emissive_uvs: e0,
                uvs0: u0,
                colors: c0,
                color_alphas: a0,
                material_ids: m0,
            },
            Out {
                positions: p1,
                normals: n1,
                base_uvs: b1,
                emissive_uvs: e1,
                uvs0: u1,
                colors: c1,
                color_alphas: a1,
                material_ids: m1,
            },
        )
    }
}

/// One draw of one primitive: vertices in world space.
struct Placed<'p> {
    prim: &'p Primitive,
    positions: Vec<Vec3>,
    /// World normals, unit length, or NaN where the transform broke them.
    normals: Option<Vec<Vec3>>,
    flip: bool,
}

/// Transforms a primitive's vertices once (in parallel when big).
fn place<'p>(prim: &'p Primitive, world: &glam::Mat4) -> (Placed<'p>, bool) {
    let m = Affine3A::from_mat4(*world);
    let linear = m.matrix3;
    let det = linear.determinant();
    let singular = !(det.is_finite() && det != 0.0);
    let normal_matrix: Mat3A = if singular { Mat3A::ZERO } else { linear.inverse().transpose() };
    let big = prim.positions.len() > CHUNK;
    let positions: Vec<Vec3> = if big {
        prim.positions.par_iter().map(|p| m.transform_point3(*p)).collect()
    } else {
        prim.positions.iter().map(|p| m.transform_point3(*p)).collect()
    };
    let to_world = |n: &Vec3| {
        let w = normal_matrix * *n;
        let len = w.length();
        if len > 0.0 && len.is_finite() { w / len } else { Vec3::NAN }
    };
    let normals = match (&prim.normals, singular) {
        (Some(n), false) if big => Some(n.par_iter().map(to_world).collect()),
        (Some(n), false) => Some(n.iter().map(to_world).collect()),
        _ => None,
    };
    (Placed { prim, positions, normals, flip: det < 0.0 }, singular && prim.normals.is_some())
}

/// Writes triangles `start..start + out.len()` of a placed primitive.
/// Returns how many vertex normals fell back to the geometric normal.
fn fill(p: &Placed<'_>, start: usize, out: Out<'_>) -> usize {
    let prim = p.prim;
    let tris = &prim.triangles[start..start + out.positions.len()];
    // Corner order in the output: 0, 2, 1 under a negative determinant.
    let order: [usize; 3] = if p.flip { [0, 2, 1] } else { [0, 1, 2] };
    let corners = |t: &[u32; 3]| order.map(|k| t[k] as usize);
    let mut bad = 0;
    for (k, t) in tris.iter().enumerate() {
        let c = corners(t);
        let v = c.map(|i| p.positions[i]);
        out.positions[k] = v;
        let geometric = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero();
        out.normals[k] = match &p.normals {
            Some(n) => c.map(|i| {
                let n = n[i];
                if n.is_finite() {
                    n
                } else {
                    bad += 1;
                    geometric
                }
            }),
            None => [geometric; 3],
        };
        out.material_ids[k] = prim.material;
    }
    let uvs = |dst: &mut [[Vec2; 3]], src: &Option<Vec<Vec2>>| {
        if let Some(src) = src {
            for (d, t) in dst.iter_mut().zip(tris) {
                *d = corners(t).map(|i| src[i]);
            }
        } // else: the zeros the array was made with.
    };
    uvs(out.base_uvs, &prim.base_uvs);
    uvs(out.emissive_uvs, &prim.emissive_uvs);
    uvs(out.uvs0, &prim.uvs0);
    if !out.colors.is_empty() {
        match &prim.colors {
            Some(src) => {
                for (d, t) in out.colors.iter_mut().zip(tris) {
                    *d = corners(t).map(|i| src[i]);
                }
            }
            None => out.colors.fill([Vec3::ONE; 3]),
        }
    }
    if !out.color_alphas.is_empty() {
        match &prim.color_alphas {
            Some(src) => {
                for (d, t) in out.color_alphas.iter_mut().zip(tris) {
                    *d = corners(t).map(|i| src[i]);
                }
            }
            None => out.color_alphas.fill([1.0; 3]),
        }
    }
    bad
}

/// Every job's primitive placed by its matrix, in job order.
pub(crate) fn assemble(jobs: &[(&Primitive, &glam::Mat4)]) -> Result<Assembled, String> {
    let total = jobs.iter().fold(0usize, |n, (p, _)| n.saturating_add(p.triangles.len()));
    let want_base = jobs.iter().any(|(p, _)| p.wants_base_uvs);
    let want_emissive = jobs.iter().any(|(p, _)| p.wants_emissive_uvs);
    let want_uvs0 = jobs.iter().any(|(p, _)| p.uvs0.is_some());
    let want_colors = jobs.iter().any(|(p, _)| p.colors.is_some());
    let want_alphas = jobs.iter().any(|(p, _)| p.color_alphas.is_some());

    let mut out = Assembled::default();
    let t = &mut out.triangles;
    let bytes_per = 2 * 36
        + 4
        + 24 * (want_base as usize + want_emissive as usize + want_uvs0 as usize)
        + 36 * want_colors as usize
        + 12 * want_alphas as usize;
    let too_big = || {
        format!(
            "the scene has {total} triangles; {} GiB of memory could not be reserved for them",
            total.saturating_mul(bytes_per) >> 30
        )
    };
    reserve(&mut t.positions, total).map_err(|_| too_big())?;
    reserve(&mut t.normals, total).map_err(|_| too_big())?;
    reserve(&mut t.material_ids, total).map_err(|_| too_big())?;
    t.positions.resize(total, [Vec3::ZERO; 3]);
    t.normals.resize(total, [Vec3::ZERO; 3]);
    t.material_ids.resize(total, 0);
    if want_base {
        reserve(&mut t.base_uvs, total).map_err(|_| too_big())?;
        t.base_uvs.resize(total, [Vec2::ZERO; 3]);
    }
    if want_emissive {
        reserve(&mut t.emissive_uvs, total).map_err(|_| too_big())?;
        t.emissive_uvs.resize(total, [Vec2::ZERO; 3]);
    }
    if want_uvs0 {
        reserve(&mut t.uvs0, total).map_err(|_| too_big())?;
        t.uvs0.resize(total, [Vec2::ZERO; 3]);
    }
    if want_colors {
        reserve(&mut t.colors, total).map_err(|_| too_big())?;
        t.colors.resize(total, [Vec3::ONE; 3]);
    }
    if want_alphas {
        reserve(&mut t.color_alphas, total).map_err(|_| too_big())?;
        t.color_alphas.resize(total, [1.0; 3]);
    }

    // Hand every job its own slices of the output.
    let mut rest = Out {
        positions: &mut t.positions,
        normals: &mut t.normals,
        base_uvs: &mut t.base_uvs,
        emissive_uvs: &mut t.emissive_uvs,
        uvs0: &mut t.uvs0,
        colors: &mut t.colors,
        color_alphas: &mut t.color_alphas,
        material_ids: &mut t.material_ids,
    };
    let mut tasks = Vec::with_capacity(jobs.len());
    for (prim, world) in jobs {
        let (mine, after) = rest.split_at(prim.triangles.len());
        rest = after;
        tasks.push((*prim, *world, mine));
    }

    let (bad, singular) = tasks
        .into_par_iter()
        .map(|(prim, world, out)| {
            let (placed, singular) = place(prim, world);
            let n = prim.triangles.len();
            let bad = if n <= CHUNK {
                fill(&placed, 0, out)
            } else {
                let mut chunks = Vec::with_capacity(n.div_ceil(CHUNK));
                let mut rest = out;
                for start in (0..n).step_by(CHUNK) {
                    let (mine, after) = rest.split_at(CHUNK.min(n - start));
                    rest = after;
                    chunks.push((start, mine));
                }
                chunks.into_par_iter().map(|(start, out)| fill(&placed, start, out)).sum()
            };
            (bad, singular as usize)
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    out.bad_normals = bad;
    out.singular_draws = singular;
    Ok(out)
}

fn reserve<T>(v: &mut Vec<T>, n: usize) -> Result<(), std::collections::TryReserveError> {
    v.try_reserve_exact(n)
}
