//! The render settings that decide a file's pixels, recorded as a text
//! attribute in every EXR header so that `strahl merge` can refuse bands
//! that were rendered differently. The band itself is not recorded (the
//! data window says it), so a merged image carries the same record as the
//! single render.
use serde_json::{Map, Value, json};

use crate::cmd_render::RenderArgs;

/// The EXR header attribute that holds the record.
pub const SETTINGS_ATTRIBUTE: &str = "strahlSettings";

/// A JSON object (keys sorted, non-ASCII escaped) of everything that
/// changes the pixels of a `width × height` render: the strahl version, the
/// scene file (absolute where it can be resolved), and the scene, camera,
/// light, shading, sampling and precision flags, the animation time in
/// seconds (`null`: not animated; `--frame N` is recorded as its time N / fps)
/// and `--animation`. Threads, progress and output names are not recorded.
pub fn settings_record(args: &RenderArgs, width: u32, height: u32, time: Option<f32>) -> String {
    let scene = &args.scene;
    let scene_file = std::fs::canonicalize(&scene.scene_file).unwrap_or_else(|_| scene.scene_file.clone());
    let color = |c: glam::Vec3| json!([c.x, c.y, c.z]);
    let record = json!({
        "strahl": env!("CARGO_PKG_VERSION"),
        "scene_file": scene_file.to_string_lossy(),
        "scene": scene.scene_index,
        "camera": scene.camera,
        "light_units": format!("{:?}", scene.light_units).to_lowercase(),
        "headlight": !scene.no_headlight,
        "width": width,
        "height": height,
        "spp": args.image.spp,
        "ambient": color(args.image.ambient),
        "background": color(args.image.background),
        "texture_decode": format!("{:?}", args.image.texture_decode).to_lowercase(),
        "half": args.half,
        "time": time,
        "animation": scene.animation,
    });
    ascii_json(&record)
}

/// The keys whose values differ between two records, as "key a ≠ b"; an
/// unreadable record is compared as a whole.
pub fn differences(a: &str, b: &str) -> Vec<String> {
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
        assert!(differences(a, a).is_empty());
        assert_eq!(differences(a, r#"{"spp":8,"width":64}"#), ["spp 4 ≠ 8"]);
        assert_eq!(differences(a, r#"{"spp":4}"#), ["width 64 ≠ null"]);
        assert_eq!(differences("x", "y"), ["x ≠ y"]);
    }
}
