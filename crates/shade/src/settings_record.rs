//! The settings that decide a file's pixels, recorded as a text attribute
//! in every EXR header (the CLI's and Python's alike) so that `strahl
//! merge` can refuse bands that were rendered differently. The band itself
//! is not recorded (the data window says it), so a merged image carries
//! the same record as the single render.
use std::path::Path;

use serde_json::{Map, Value, json};
use strahl_scene::{AnimationSelect, CameraSelect, LightUnits, LoadOptions};

use crate::{RenderRequest, TextureDecode};

/// The EXR header attribute that holds the record.
pub const SETTINGS_ATTRIBUTE: &str = "strahlSettings";

/// A JSON object (keys sorted, non-ASCII escaped) of everything that
/// changes the pixels: the strahl version, the scene file (absolute where
/// it can be resolved), the scene, camera, light and animation choices of
/// `load`, the request's size, sampling, colors, texture decode and
/// passes, the time in seconds (`null`: not animated; a frame is recorded
/// as its time) and the EXR precision. Threads, progress, memory limits and
/// output names are not recorded.
#[must_use]
pub fn settings_record(scene_file: &Path, load: &LoadOptions, request: &RenderRequest, half: bool) -> String {
    let scene_file = std::fs::canonicalize(scene_file).unwrap_or_else(|_| scene_file.to_owned());
    let settings = request.settings();
    let color = |c: glam::Vec3| json!([c.x, c.y, c.z]);
    let camera = load.camera.as_ref().map(|c| match c {
        CameraSelect::Index(i) => i.to_string(),
        CameraSelect::Name(n) => n.clone(),
    });
    let animation = load.animation.as_ref().map(|a| match a {
        AnimationSelect::Index(i) => i.to_string(),
        AnimationSelect::Name(n) => n.clone(),
    });
    let record = json!({
        "strahl": env!("CARGO_PKG_VERSION"),
        "scene_file": scene_file.to_string_lossy(),
        "scene": load.scene,
        "camera": camera,
        "light_units": match load.light_units { LightUnits::Photometric => "photometric", LightUnits::Raw => "raw" },
        "headlight": load.headlight,
        "width": settings.width,
        "height": settings.height,
        "spp": settings.spp,
        "ambient": color(settings.ambient),
        "background": color(settings.background),
        "texture_decode": match settings.texture_decode { TextureDecode::Srgb => "srgb", TextureDecode::Raw => "raw" },
        "aovs": request.passes().iter().map(|p| p.name()).collect::<Vec<_>>(),
        "half": half,
        "time": load.time,
        "animation": animation,
    });
    ascii_json(&record)
}

/// The keys whose values differ between two records, as "key a ≠ b"; an
/// unreadable record is compared as a whole.
#[must_use]
pub fn record_differences(a: &str, b: &str) -> Vec<String> {
    let parse = |s: &str| serde_json::from_str::<Map<String, Value>>(s).ok();
    let (Some(a_map), Some(b_map)) = (parse(a), parse(b)) else {
        return if a == b { Vec::new() } else { vec![format!("{a} ≠ {b}")] };
    };
    let mut keys: Vec<&String> = a_map.keys().chain(b_map.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter_map(|k| {
            let (x, y) = (a_map.get(k).unwrap_or(&Value::Null), b_map.get(k).unwrap_or(&Value::Null));
            (x != y).then(|| format!("{k} {x} ≠ {y}"))
        })
        .collect()
}

/// serde_json text with every non-ASCII character as a \u escape, so the
/// header holds plain ASCII whatever the file names are.
fn ascii_json(value: &Value) -> String {
    let text = value.to_string();
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_ascii() {
            out.push(c);
        } else {
            let mut units = [0u16; 2];
            for unit in c.encode_utf16(&mut units) {
                out.push_str(&format!("\\u{unit:04x}"));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_ascii_is_escaped_and_reads_back() {
        let value = json!({"scene_file": "/tmp/süß 🎥.gltf"});
        let text = ascii_json(&value);
        assert!(text.is_ascii(), "{text}");
        assert_eq!(serde_json::from_str::<Value>(&text).unwrap(), value);
    }

    #[test]
    fn differences_name_the_keys() {
        let a = r#"{"spp":4,"width":64}"#;
        assert!(record_differences(a, a).is_empty());
        assert_eq!(record_differences(a, r#"{"spp":8,"width":64}"#), ["spp 4 ≠ 8"]);
        assert_eq!(record_differences(a, r#"{"spp":4}"#), ["width 64 ≠ null"]);
        assert_eq!(record_differences("x", "y"), ["x ≠ y"]);
    }
}
