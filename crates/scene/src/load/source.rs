//! From file bytes to a validated glTF JSON document: the GLB container,
//! the extension checks (before the full parse, so that a file that needs
//! an extension is refused by name rather than by a parse error it causes),
//! and gltf-json's validation.
use std::path::Path;

use gltf::json::Root;
use gltf::json::validation::{Checked, Validate};
use serde::Deserialize;

use super::warnings::Warnings;
use crate::LoadError;

/// Extensions whose data this crate reads.
pub const SUPPORTED_EXTENSIONS: [&str; 7] = [
    "KHR_lights_punctual",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_unlit",
    "KHR_texture_transform",
    "KHR_materials_emissive_strength",
    "EXT_mesh_gpu_instancing",
    // Integer positions, normals and uvs: the accessor reader handles any
    // component type.
    "KHR_mesh_quantization",
];

/// Extensions that only refine a PBR material (or add metadata) beyond
/// what the contract's Phong mapping reads: accepted, even when required,
/// with a warning that they are ignored.
pub const IGNORED_EXTENSIONS: [&str; 13] = [
    "KHR_materials_specular",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_materials_variants",
    "KHR_materials_sheen",
    "KHR_materials_clearcoat",
    "KHR_materials_iridescence",
    "KHR_materials_anisotropy",
    "KHR_materials_dispersion",
    "KHR_materials_diffuse_transmission",
    "KHR_xmp_json_ld",
    "KHR_xmp",
];

/// Extensions that change what the file means for us only when required;
/// optional ones are ignored with a warning, like every unknown extension.
fn unusable_if_required(name: &str) -> bool {
    !IGNORED_EXTENSIONS.contains(&name) && !SUPPORTED_EXTENSIONS.contains(&name)
}

/// A parsed file: the JSON document and the GLB `BIN` chunk, if any.
pub(crate) struct Source<'a> {
    pub root: Root,
    pub bin: Option<&'a [u8]>,
}

/// Just what must be checked before the full parse.
#[derive(Deserialize)]
struct Preamble {
    #[serde(default, rename = "extensionsRequired")]
    required: Vec<String>,
    #[serde(default, rename = "extensionsUsed")]
    used: Vec<String>,
    asset: Option<Asset>,
}

#[derive(Deserialize)]
struct Asset {
    version: Option<String>,
}

pub(crate) fn parse<'a>(bytes: &'a [u8], path: &Path, warnings: &mut Warnings) -> Result<Source<'a>, LoadError> {
    let fail = |m: String| LoadError::invalid(path, m);
    let (json, bin) = if bytes.starts_with(b"glTF") { split_glb(bytes).map_err(fail)? } else { (bytes, None) };

    let preamble: Preamble = serde_json::from_slice(json).map_err(|e| fail(format!("not valid glTF JSON: {e}")))?;
    match preamble.asset.and_then(|a| a.version) {
        Some(v) if v.split('.').next() == Some("2") => {}
        Some(v) => return Err(fail(format!("glTF version {v}: only glTF 2.0 is supported"))),
        None => return Err(fail("not a glTF 2.0 file: asset.version is missing".into())),
    }
    if let Some(ext) = preamble.required.iter().find(|e| unusable_if_required(e)) {
        return Err(LoadError::UnsupportedExtension { path: path.to_owned(), extension: ext.clone() });
    }
    for ext in &preamble.used {
        if IGNORED_EXTENSIONS.contains(&ext.as_str()) {
            warnings.push(format!("extension {ext} is ignored: the Phong mapping does not read it"));
        } else if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            warnings.push(format!("extension {ext} is not supported and is ignored"));
        }
    }

    let mut root: Root = serde_json::from_slice(json).map_err(|e| fail(format!("not valid glTF JSON: {e}")))?;
    // Checked above against our own list; gltf-json's would refuse
    // EXT_mesh_gpu_instancing and the ignorable ones.
    root.extensions_required.clear();
    validate(&root, json, warnings).map_err(fail)?;
    Ok(Source { root, bin })
}

/// The JSON and BIN chunks of a GLB file (glTF 2.0 §4.4).
fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), String> {
    let u32_at = |at: usize| bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let (Some(version), Some(length)) = (u32_at(4), u32_at(8)) else {
        return Err("GLB header is truncated".into());
    };
    if version != 2 {
        return Err(format!("GLB version {version}: only glTF 2.0 is supported"));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(format!("GLB header says {length} bytes but the file has {}", bytes.len()));
    }
    let body = &bytes[..length];
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    while at < body.len() {
        let (Some(chunk_len), Some(kind)) = (body.get(at..at + 4), body.get(at + 4..at + 8)) else {
            return Err(format!("GLB chunk header at byte {at} is truncated"));
        };
        let chunk_len = u32::from_le_bytes([chunk_len[0], chunk_len[1], chunk_len[2], chunk_len[3]]) as usize;
        let data = at
            .checked_add(8 + chunk_len)
            .and_then(|end| body.get(at + 8..end))
            .ok_or_else(|| format!("GLB chunk at byte {at} claims {chunk_len} bytes, past the end of the file"))?;
        match kind {
            b"JSON" if json.is_none() => json = Some(data),
            b"BIN\0" if json.is_some() && bin.is_none() => bin = Some(data),
            b"JSON" | b"BIN\0" => return Err(format!("GLB chunk at byte {at} is out of order or repeated")),
            // Unknown chunk types must be ignored (glTF 2.0 §4.4.3.1).
            _ => {}
        }
        at += 8 + chunk_len;
        at = (at + 3) & !3;
    }
    let json = json.ok_or("GLB has no JSON chunk")?;
    Ok((json, bin))
}

/// gltf-json's validation (indices in range, enums known, required fields
/// present). A POSITION without min/max is only a warning: nothing here
/// reads them.
fn validate(root: &Root, json: &[u8], warnings: &mut Warnings) -> Result<(), String> {
    // gltf-json's own check indexes the POSITION accessor without a bounds
    // check; refuse a bad index first.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            if let Some(a) = prim.attributes.get(&Checked::Valid(gltf::json::mesh::Semantic::Positions))
                && a.value() >= root.accessors.len()
            {
                return Err(format!("mesh {m} primitive {p}: POSITION accessor {} does not exist", a.value()));
            }
        }
    }
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, error| errors.push((path().0, error.to_string())));
    let (soft, hard): (Vec<_>, Vec<_>) =
        errors.into_iter().partition(|(p, _)| p.contains("POSITION") && (p.ends_with(".min") || p.ends_with(".max")));
    if !soft.is_empty() {
        warnings
            .push(format!("{} POSITION accessor(s) lack min/max (glTF requires them; not needed here)", soft.len()));
    }
    if hard.is_empty() {
        return Ok(());
    }
    // gltf-json says only "Index out of bounds": name the index's value and
    // the size of what it indexes, looked up in the JSON itself.
    let doc = serde_json::from_slice::<serde_json::Value>(json).ok();
    let explain = |p: &str, e: &str| match doc.as_ref().and_then(|d| index_out_of_bounds(d, p)) {
        Some(why) if e == "Index out of bounds" => why,
        _ => e.to_owned(),
    };
    let shown: Vec<String> = hard.iter().take(5).map(|(p, e)| format!("{p}: {}", explain(p, e))).collect();
    let more = if hard.len() > 5 { format!(" (and {} more)", hard.len() - 5) } else { String::new() };
    Err(format!("invalid glTF: {}{more}", shown.join("; ")))
}

/// The segments of a gltf-json path: `animations[0].channels[1].sampler`
/// → `animations`, `0`, `channels`, `1`, `sampler`.
fn path_segments(path: &str) -> Vec<String> {
    path.split(['.', '['])
        .map(|s| s.trim_end_matches(']').trim_matches('"').to_owned())
        .filter(|s| !s.is_empty())
        .collect()
}

/// "sampler 5 does not exist, the animation has 1" for the index at
/// `path`, or `None` when the path is not one this knows.
fn index_out_of_bounds(doc: &serde_json::Value, path: &str) -> Option<String> {
    let segments = path_segments(path);
    let mut value = doc;
    for s in &segments {
        value = match s.parse::<usize>() {
            Ok(i) if value.is_array() => value.get(i)?,
            _ => value.get(s.as_str())?,
        };
    }
    let index = value.as_u64()?;
    let last = segments.last()?.as_str();
    // The field that names the index: `joints[1]` → `joints`.
    let field = if last.parse::<usize>().is_ok() { segments.get(segments.len() - 2)?.as_str() } else { last };
    let len = |key: &str| doc.get(key).and_then(|v| v.as_array()).map_or(0, Vec::len);
    let (noun, count, owner) = match (segments.first().map(String::as_str), field) {
        (Some("animations"), "sampler") => {
            let animation = doc.get("animations")?.get(segments.get(1)?.parse::<usize>().ok()?)?;
            ("sampler", animation.get("samplers").and_then(|v| v.as_array()).map_or(0, Vec::len), "the animation has")
        }
        (Some("skins"), "joints") => ("joint node", len("nodes"), "the file has"),
        (_, "node" | "children" | "nodes" | "skeleton" | "joints") => ("node", len("nodes"), "the file has"),
        (_, "sampler") => ("sampler", len("samplers"), "the file has"),
        (_, "skin") => ("skin", len("skins"), "the file has"),
        (_, "mesh") => ("mesh", len("meshes"), "the file has"),
        (_, "camera") => ("camera", len("cameras"), "the file has"),
        (_, "scene") => ("scene", len("scenes"), "the file has"),
        (_, "material") => ("material", len("materials"), "the file has"),
        (_, "source") => ("image", len("images"), "the file has"),
        (_, "index") => ("texture", len("textures"), "the file has"),
        (_, "bufferView") => ("bufferView", len("bufferViews"), "the file has"),
        (_, "buffer") => ("buffer", len("buffers"), "the file has"),
        (_, _)
            if segments.iter().any(|s| s == "attributes" || s == "targets")
                || matches!(field, "input" | "output" | "indices" | "inverseBindMatrices") =>
        {
            ("accessor", len("accessors"), "the file has")
        }
        _ => return None,
    };
    Some(format!("{noun} {index} does not exist, {owner} {count}"))
}
