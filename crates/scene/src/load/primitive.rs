//! One mesh primitive decoded in its mesh's local space: vertex attributes
//! and a triangle list (strips and fans converted by glTF's rules), every
//! index checked against the vertex count.
use glam::{Vec2, Vec3};
use gltf::json::Root;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;

use super::accessor::{self, Buffers};
use super::materials::MaterialTable;
use super::morph::{self, MorphTarget};
use super::skin::{self, Influences};

/// A primitive ready to be placed into the world.
#[derive(Clone)]
pub(crate) struct Primitive {
    pub positions: Vec<Vec3>,
    pub normals: Option<Vec<Vec3>>,
    /// The texCoord set the material's base color texture reads; `None`
    /// when it has no texture or the primitive lacks the set.
    pub base_uvs: Option<Vec<Vec2>>,
    pub emissive_uvs: Option<Vec<Vec2>>,
    /// TEXCOORD_0 for the uv pass (only when loading keeps it).
    pub uvs0: Option<Vec<Vec2>>,
    /// COLOR_0 as linear RGB.
    pub colors: Option<Vec<Vec3>>,
    /// COLOR_0's alpha, only where it has one and the material is MASK or
    /// BLEND (else dropped: α = 1).
    pub color_alphas: Option<Vec<f32>>,
    pub triangles: Vec<[u32; 3]>,
    pub material: u32,
    /// Whether the material has a base color / emissive texture (so the
    /// scene needs that uv array).
    pub wants_base_uvs: bool,
    pub wants_emissive_uvs: bool,
    /// Morph targets (empty when it has none); posed per draw.
    pub targets: Vec<MorphTarget>,
    /// JOINTS_n/WEIGHTS_n, used when a node draws it with a skin.
    pub influences: Option<Influences>,
}

/// What decoding found that deserves one warning for the whole file.
#[derive(Default)]
pub(crate) struct Findings {
    pub points: usize,
    pub lines: usize,
    pub non_finite_positions: usize,
    /// Texture coordinates that are NaN or infinite (sampled as (0, 0)).
    pub non_finite_uvs: usize,
    pub missing_uv_sets: Vec<String>,
    pub dropped_indices: usize,
    /// COLOR_0 components outside [0, 1] (clamped) or NaN (taken as 1).
    pub bad_colors: usize,
}

/// Decodes every primitive of mesh `index`; points and lines are skipped
/// (counted in `findings`).
pub(crate) fn decode_mesh(
    root: &Root,
    buffers: &Buffers<'_>,
    index: usize,
    texcoord0: bool,
    materials: &mut MaterialTable,
    findings: &mut Findings,
) -> Result<Vec<Primitive>, String> {
    let mesh = root.meshes.get(index).ok_or_else(|| format!("mesh {index} does not exist"))?;
    let mesh_name = mesh.name.as_deref().map_or(format!("mesh {index}"), |n| format!("mesh {index} '{n}'"));
    let mut out = Vec::with_capacity(mesh.primitives.len());
    for (p, prim) in mesh.primitives.iter().enumerate() {
        let what = format!("{mesh_name} primitive {p}");
        let mode = match prim.mode {
            Checked::Valid(m) => m,
            Checked::Invalid => return Err(format!("{what}: unknown mode")),
        };
        match mode {
            Mode::Points => {
                findings.points += 1;
                continue;
            }
            Mode::Lines | Mode::LineLoop | Mode::LineStrip => {
                findings.lines += 1;
                continue;
            }
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => {}
        }
        out.push(decode_primitive(root, buffers, prim, mode, &what, texcoord0, materials, findings)?);
    }
    Ok(out)
}

#[allow(clippy::too_many_arguments)] // the decoder's inputs, each used once
fn decode_primitive(
    root: &Root,
    buffers: &Buffers<'_>,
    prim: &gltf::json::mesh::Primitive,
    mode: Mode,
    what: &str,
    texcoord0: bool,
    materials: &mut MaterialTable,
    findings: &mut Findings,
) -> Result<Primitive, String> {
    let attribute = |s: Semantic| prim.attributes.get(&Checked::Valid(s)).map(|a| a.value());
    let position_accessor = attribute(Semantic::Positions).ok_or_else(|| format!("{what} has no POSITION"))?;
    let positions: Vec<Vec3> = accessor::read_vecs::<3>(root, buffers, position_accessor, &format!("{what} POSITION"))?
        .into_iter()
        .map(Vec3::from_array)
        .collect();
    let n = positions.len();
    findings.non_finite_positions += positions.iter().filter(|p| !p.is_finite()).count();
    let same_count = |len: usize, name: &str| {
        if len == n { Ok(()) } else { Err(format!("{what}: {name} has {len} elements but POSITION has {n}")) }
    };

    let normals = match attribute(Semantic::Normals) {
        Some(a) => {
            let v: Vec<Vec3> = accessor::read_vecs::<3>(root, buffers, a, &format!("{what} NORMAL"))?
                .into_iter()
                .map(Vec3::from_array)
                .collect();
            same_count(v.len(), "NORMAL")?;
            Some(v)
        }
        None => None,
    };

    let material = match prim.material {
        Some(m) if m.value() < root.materials.len() => m.value() as u32,
        Some(m) => return Err(format!("{what}: material {} does not exist", m.value())),
        None => materials.default_material(),
    };
    let base_set = materials.base_set[material as usize];
    let emissive_set = materials.emissive_set[material as usize];
    let mut read_uvs = |set: Option<u32>| -> Result<Option<Vec<Vec2>>, String> {
        let Some(set) = set else { return Ok(None) };
        let Some(a) = attribute(Semantic::TexCoords(set)) else {
            findings
                .missing_uv_sets
                .push(format!("{what} lacks TEXCOORD_{set} that its material's texture reads (uv = 0 used)"));
            return Ok(None);
        };
        let v: Vec<Vec2> = accessor::read_vecs::<2>(root, buffers, a, &format!("{what} TEXCOORD_{set}"))?
            .into_iter()
            .map(Vec2::from_array)
            .collect();
        same_count(v.len(), &format!("TEXCOORD_{set}"))?;
        findings.non_finite_uvs += v.iter().filter(|uv| !uv.is_finite()).count();
        Ok(Some(v))
    };
    let base_uvs = read_uvs(base_set)?;
    let emissive_uvs = if emissive_set == base_set { base_uvs.clone() } else { read_uvs(emissive_set)? };
    // The uv pass's TEXCOORD_0, where the primitive has it.
    let uvs0 = match (texcoord0, base_set, attribute(Semantic::TexCoords(0))) {
        (false, _, _) | (_, _, None) => None,
        (true, Some(0), Some(_)) => base_uvs.clone(),
        (true, _, Some(_)) => read_uvs(Some(0))?,
    };

    let wants_alpha = materials.materials[material as usize].is_non_opaque();
    let (colors, color_alphas) = match attribute(Semantic::Colors(0)) {
        Some(a) => {
            let (mut flat, dims) = accessor::read_floats(root, buffers, a, &[3, 4], &format!("{what} COLOR_0"))?;
            // glTF's colours lie in [0, 1]; a NaN is no tint.
            for c in &mut flat {
                if !(0.0..=1.0).contains(c) {
                    findings.bad_colors += 1;
                    *c = if c.is_nan() { 1.0 } else { c.clamp(0.0, 1.0) };
                }
            }
            let v: Vec<Vec3> = flat.chunks_exact(dims).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
            same_count(v.len(), "COLOR_0")?;
            let alphas = (dims == 4 && wants_alpha).then(|| flat.chunks_exact(4).map(|c| c[3]).collect());
            (Some(v), alphas)
        }
        None => (None, None),
    };

    let indices = match prim.indices {
        Some(a) => {
            let idx = accessor::read_indices(root, buffers, a.value(), &format!("{what} indices"))?;
            if let Some(bad) = idx.iter().find(|&&i| i as usize >= n) {
                return Err(format!(
                    "{what}: index accessor {} holds index {bad}, but POSITION has only {n} vertices",
                    a.value()
                ));
            }
            idx
        }
        None => (0..n as u32).collect(),
    };
    let (triangles, dropped) = triangulate(mode, &indices);
    findings.dropped_indices += dropped;
    let targets = morph::read_targets(root, buffers, prim, n, what)?;
    let influences = skin::read_influences(root, buffers, prim, n, what)?;

    Ok(Primitive {
        positions,
        normals,
        base_uvs,
        emissive_uvs,
        uvs0,
        colors,
        color_alphas,
        triangles,
        material,
        wants_base_uvs: base_set.is_some(),
        wants_emissive_uvs: emissive_set.is_some(),
        targets,
        influences,
    })
}

/// Triangles from an index list by glTF's rules (§3.7.2.1): TRIANGLES in
/// threes; TRIANGLE_STRIP triangle i = (v_i, v_{i+1+i%2}, v_{i+2−i%2});
/// TRIANGLE_FAN triangle i = (v_{i+1}, v_{i+2}, v_0). Strip and fan
/// triangles that repeat a vertex (the restart idiom) are dropped. Returns
/// the triangles and the number of trailing indices of TRIANGLES that do
/// not make a whole triangle.
pub(crate) fn triangulate(mode: Mode, idx: &[u32]) -> (Vec<[u32; 3]>, usize) {
    let degenerate = |t: &[u32; 3]| t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
    match mode {
        Mode::TriangleStrip => {
            let tris = (0..idx.len().saturating_sub(2))
                .map(|i| if i % 2 == 0 { [idx[i], idx[i + 1], idx[i + 2]] } else { [idx[i], idx[i + 2], idx[i + 1]] })
                .filter(|t| !degenerate(t))
                .collect();
            (tris, 0)
        }
        Mode::TriangleFan => {
            let tris = (0..idx.len().saturating_sub(2))
                .map(|i| [idx[i + 1], idx[i + 2], idx[0]])
                .filter(|t| !degenerate(t))
                .collect();
            (tris, 0)
        }
        _ => (idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(), idx.len() % 3),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_winding_alternates_by_gltf_rule() {
        let (t, _) = triangulate(Mode::TriangleStrip, &[0, 1, 2, 3, 4]);
        assert_eq!(t, vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]);
    }

    #[test]
    fn fan_pivots_on_first() {
        let (t, _) = triangulate(Mode::TriangleFan, &[0, 1, 2, 3]);
        assert_eq!(t, vec![[1, 2, 0], [2, 3, 0]]);
    }

    #[test]
    fn restarts_dropped_and_short_lists_empty() {
        let (t, _) = triangulate(Mode::TriangleStrip, &[0, 1, 2, 2, 3, 4]);
        assert!(t.iter().all(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]));
        assert!(triangulate(Mode::TriangleStrip, &[0, 1]).0.is_empty());
        assert!(triangulate(Mode::TriangleFan, &[]).0.is_empty());
        assert_eq!(triangulate(Mode::Triangles, &[0, 1, 2, 3]).1, 1);
    }
}
