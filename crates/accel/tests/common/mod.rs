//! Meshes and helpers shared by the integration tests.
#![allow(dead_code)]
use std::collections::HashMap;

use glam::{DVec3, Vec3};

/// A closed icosphere, `level` times subdivided (20·4^level triangles),
/// vertices on the sphere, consistently wound (normals outward), shared
/// vertices bit-identical between neighbours.
pub fn icosphere(level: u32, center: Vec3, radius: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut verts: Vec<DVec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(faces.len() * 4);
        let mut midpoint = |a: u32, b: u32, verts: &mut Vec<DVec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                verts.push(((verts[a as usize] + verts[b as usize]) * 0.5).normalize());
                verts.len() as u32 - 1
            })
        };
        for [a, b, c] in faces {
            let ab = midpoint(a, b, &mut verts);
            let bc = midpoint(b, c, &mut verts);
            let ca = midpoint(c, a, &mut verts);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    let verts = verts.iter().map(|v| center + v.as_vec3() * radius).collect();
    (verts, faces)
}

pub fn soup(verts: &[Vec3], faces: &[[u32; 3]]) -> Vec<[Vec3; 3]> {
    faces.iter().map(|f| f.map(|i| verts[i as usize])).collect()
}

/// Each undirected edge once.
pub fn edges(faces: &[[u32; 3]]) -> Vec<(u32, u32)> {
    let mut e: Vec<(u32, u32)> =
        faces.iter().flat_map(|&[a, b, c]| [(a, b), (b, c), (c, a)]).map(|(a, b)| (a.min(b), a.max(b))).collect();
    e.sort_unstable();
    e.dedup();
    e
}

pub fn unit3(rng: &mut fastrand::Rng) -> Vec3 {
    loop {
        let v = Vec3::new(rng.f32() * 2.0 - 1.0, rng.f32() * 2.0 - 1.0, rng.f32() * 2.0 - 1.0);
        let l = v.length_squared();
        if l > 1e-4 && l <= 1.0 {
            return v / l.sqrt();
        }
    }
}

/// A wavy heightfield over [x0, x0+size]², `n`×`n` quads.
pub fn wavy(n: usize, origin: Vec3, size: f32, amplitude: f32) -> Vec<[Vec3; 3]> {
    let h = |i: usize, j: usize| {
        let (x, z) = (i as f32 / n as f32, j as f32 / n as f32);
        origin
            + Vec3::new(
                x * size,
                amplitude * ((x * 9.0).sin() * (z * 7.0).cos() + 0.5 * (x * 23.0 + z * 17.0).sin()),
                z * size,
            )
    };
    let mut t = Vec::new();
    for i in 0..n {
        for j in 0..n {
            t.push([h(i, j), h(i + 1, j), h(i + 1, j + 1)]);
            t.push([h(i, j), h(i + 1, j + 1), h(i, j + 1)]);
        }
    }
    t
}
