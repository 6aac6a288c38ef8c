//! The memory a scene will take, estimated from accessor counts before any
//! geometry is decoded, so that an absurd file is refused up front.
use gltf::json::Root;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;

use super::plan::Plan;

/// Bytes the renderer holds per triangle: positions and normals (36 + 36),
/// the material id (4), two uv sets (24 + 24), colors (36), and the BVH
/// with its own copy of the triangle (about 56, measured).
pub const BYTES_PER_TRIANGLE: u64 = 36 + 36 + 4 + 24 + 24 + 36 + 56;

/// Bytes per instance: the scene's [`crate::Instance`] (matrices, inverse,
/// normal matrix: 160), the BVH's copy (52), its top-level box and tree
/// share (about 3 × 32), the draw while loading (68).
pub const BYTES_PER_INSTANCE: u64 = 160 + 52 + 96 + 68;

/// What [`bytes`] counted.
pub(crate) struct Need {
    pub bytes: u64,
    /// Triangles held: baked plus each instanced mesh once.
    pub triangles: u64,
    /// Of those, the instanced meshes' ones.
    pub instanced_triangles: u64,
}

/// Triangles of each mesh, counted from the accessors.
fn per_mesh(root: &Root) -> Vec<u64> {
    root.meshes
        .iter()
        .map(|mesh| {
            mesh.primitives
                .iter()
                .map(|p| {
                    let count = |i: usize| root.accessors.get(i).map_or(0, |a| a.count.0);
                    let n = match &p.indices {
                        Some(i) => count(i.value()),
                        None => p.attributes.get(&Checked::Valid(Semantic::Positions)).map_or(0, |a| count(a.value())),
                    };
                    match p.mode {
                        Checked::Valid(Mode::Triangles) => n / 3,
                        Checked::Valid(Mode::TriangleStrip | Mode::TriangleFan) => n.saturating_sub(2),
                        _ => 0,
                    }
                })
                .fold(0u64, u64::saturating_add)
        })
        .collect()
}

/// The memory the planned scene needs: every baked draw's triangles, each
/// instanced mesh's once, and the per-instance cost.
pub(crate) fn bytes(root: &Root, plan: &Plan<'_>) -> Need {
    let per_mesh = per_mesh(root);
    let count = |m: usize| per_mesh.get(m).copied().unwrap_or(0);
    let baked = plan.baked.iter().map(|d| count(d.mesh)).fold(0, u64::saturating_add);
    let instanced = plan.meshes.iter().map(|&m| count(m)).fold(0, u64::saturating_add);
    let triangles = baked.saturating_add(instanced);
    let bytes = triangles
        .saturating_mul(BYTES_PER_TRIANGLE)
        .saturating_add((plan.instances.len() as u64).saturating_mul(BYTES_PER_INSTANCE));
    Need { bytes, triangles, instanced_triangles: instanced }
}

/// What the v2 data (animations, morph targets, skins, posed copies) will
/// take, counted from the accessors before any of it is read.
#[derive(Debug, Default)]
pub(crate) struct V2Need {
    /// Keyframe times and values of every sampler (4 bytes per float).
    pub animation: u64,
    /// POSITION and NORMAL deltas of every morph target (24 bytes per
    /// vertex and target).
    pub morph: u64,
    /// Per skinned vertex 8 joints and 8 weights (48 bytes), per joint an
    /// inverse bind matrix and a joint matrix (128 bytes).
    pub skin: u64,
    /// A posed copy of a morphed or skinned mesh per node that draws it:
    /// positions and normals again (24 bytes per vertex) and the
    /// per-frame pose of every node (68 bytes).
    pub posed: u64,
}

impl V2Need {
    pub fn total(&self) -> u64 {
        self.animation.saturating_add(self.morph).saturating_add(self.skin).saturating_add(self.posed)
    }
}

/// The v2 data's memory, from the file's accessor counts (every animation,
/// skin and morph target of the file, whether or not it is used: an upper
/// bound that needs no walk).
pub(crate) fn v2_bytes(root: &Root) -> V2Need {
    let count = |i: usize| root.accessors.get(i).map_or(0, |a| a.count.0);
    let floats = |i: usize| {
        let dims = root.accessors.get(i).map_or(0, |a| match a.type_ {
            Checked::Valid(t) => t.multiplicity() as u64,
            Checked::Invalid => 0,
        });
        count(i).saturating_mul(dims)
    };
    let mut need = V2Need::default();
    for a in &root.animations {
        for s in &a.samplers {
            need.animation = need
                .animation
                .saturating_add(count(s.input.value()).saturating_add(floats(s.output.value())).saturating_mul(4));
        }
    }
    let mut drawn_by = vec![0u64; root.meshes.len()];
    for n in &root.nodes {
        if let Some(m) = n.mesh.and_then(|m| drawn_by.get_mut(m.value())) {
            *m += 1;
        }
    }
    for (m, mesh) in root.meshes.iter().enumerate() {
        let skinned = root.nodes.iter().any(|n| n.mesh.map(|i| i.value()) == Some(m) && n.skin.is_some());
        for p in &mesh.primitives {
            let vertices = p.attributes.get(&Checked::Valid(Semantic::Positions)).map_or(0, |a| count(a.value()));
            let targets = p.targets.as_ref().map_or(0, |t| t.len() as u64);
            need.morph = need.morph.saturating_add(vertices.saturating_mul(targets).saturating_mul(24));
            if skinned {
                need.skin = need.skin.saturating_add(vertices.saturating_mul(48));
            }
            if targets > 0 || skinned {
                need.posed = need.posed.saturating_add(vertices.saturating_mul(24).saturating_mul(drawn_by[m]));
            }
        }
    }
    for skin in &root.skins {
        need.skin = need.skin.saturating_add((skin.joints.len() as u64).saturating_mul(128));
    }
    if !root.animations.is_empty() {
        need.posed = need.posed.saturating_add((root.nodes.len() as u64).saturating_mul(68));
    }
    need
}

/// "1.5 GiB", "300 MiB": a byte count for messages.
#[must_use]
pub fn human_bytes(bytes: u64) -> String {
    const GIB: f64 = (1u64 << 30) as f64;
    const MIB: f64 = (1u64 << 20) as f64;
    let b = bytes as f64;
    if b >= GIB { format!("{:.1} GiB", b / GIB) } else { format!("{:.0} MiB", (b / MIB).max(1.0)) }
}

/// "1234", "512K", "512M", "8G", "1.5GiB": a byte count (`--max-memory`).
/// Binary units; the error says what is wrong with `s`.
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let value: f64 = number.trim().parse().map_err(|_| format!("{s:?} is not a size (e.g. 512M, 8G)"))?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1u64,
        "k" | "kb" | "kib" => 1 << 10,
        "m" | "mb" | "mib" => 1 << 20,
        "g" | "gb" | "gib" => 1 << 30,
        "t" | "tb" | "tib" => 1 << 40,
        _ => return Err(format!("{s:?}: unknown unit (use K, M, G or T)")),
    };
    let bytes = value * scale as f64;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64) {
        return Err(format!("{s:?} must be a positive size"));
    }
    Ok(bytes as u64)
}

/// The memory limit when none is given: three quarters of the machine's
/// memory (Linux: MemTotal), else 8 GiB.
#[must_use]
pub fn default_max_memory() -> u64 {
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        let line = m.lines().find(|l| l.starts_with("MemTotal:"))?;
        line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kib| kib * 1024)
    });
    total.map_or(8 << 30, |t| t / 4 * 3)
}

#[cfg(test)]
mod tests {
    use super::parse_bytes;

    #[test]
    fn byte_sizes() {
        assert_eq!(parse_bytes("1234"), Ok(1234));
        assert_eq!(parse_bytes("512M"), Ok(512 << 20));
        assert_eq!(parse_bytes("8G"), Ok(8 << 30));
        assert_eq!(parse_bytes("1.5GiB"), Ok(3 << 29));
        assert!(parse_bytes("lots").is_err());
        assert!(parse_bytes("5X").is_err());
        assert!(parse_bytes("0").is_err());
        assert!(parse_bytes("-1G").is_err());
    }
}
