//! The contract's `extras` overrides (custom properties in Blender): typed
//! reading of the keys, with an error naming the owner and the key when a
//! value has the wrong type.
use glam::Vec3;
use serde_json::{Map, Value};

use crate::{LightOverrides, MaterialOverrides};

/// The keys read from a light's (or a light node's) `extras`.
pub const LIGHT_KEYS: [&str; 6] = ["ambient", "diffuse", "specular", "constAtt", "linAtt", "quadAtt"];
/// The keys read from a material's `extras`.
pub const MATERIAL_KEYS: [&str; 4] = ["ambient", "diffuse", "specular", "shininess"];

/// Parses `extras` JSON text. Anything but an object (glTF allows any JSON
/// value) holds no overrides.
fn object(raw: Option<&str>, owner: &str) -> Result<Option<Map<String, Value>>, String> {
    let Some(raw) = raw else { return Ok(None) };
    match serde_json::from_str::<Value>(raw) {
        Ok(Value::Object(map)) => Ok(Some(map)),
        Ok(_) => Ok(None),
        Err(e) => Err(format!("{owner}: extras are not valid JSON: {e}")),
    }
}

/// Light overrides from the `extras` of a KHR light object or of a node.
/// `owner` names it in messages ("light 'Lamp'", "node 'Lamp'").
/// Returns the overrides and warnings about keys that look like misspelt
/// override keys.
pub(crate) fn light_overrides(raw: Option<&str>, owner: &str) -> Result<(LightOverrides, Vec<String>), String> {
    let Some(map) = object(raw, owner)? else { return Ok((LightOverrides::default(), Vec::new())) };
    let overrides = LightOverrides {
        ambient: color(&map, "ambient", owner)?,
        diffuse: color(&map, "diffuse", owner)?,
        specular: color(&map, "specular", owner)?,
        const_att: non_negative(&map, "constAtt", owner)?,
        lin_att: non_negative(&map, "linAtt", owner)?,
        quad_att: non_negative(&map, "quadAtt", owner)?,
    };
    Ok((overrides, near_misses(&map, &LIGHT_KEYS, owner)))
}

/// Material overrides from a material's `extras`.
pub(crate) fn material_overrides(raw: Option<&str>, owner: &str) -> Result<(MaterialOverrides, Vec<String>), String> {
    let Some(map) = object(raw, owner)? else { return Ok((MaterialOverrides::default(), Vec::new())) };
    let overrides = MaterialOverrides {
        ambient: color(&map, "ambient", owner)?,
        diffuse: color(&map, "diffuse", owner)?,
        specular: color(&map, "specular", owner)?,
        shininess: non_negative(&map, "shininess", owner)?,
    };
    Ok((overrides, near_misses(&map, &MATERIAL_KEYS, owner)))
}

/// `[r, g, b]`: three finite numbers ≥ 0.
fn color(map: &Map<String, Value>, key: &str, owner: &str) -> Result<Option<Vec3>, String> {
    let Some(value) = map.get(key) else { return Ok(None) };
    let wrong =
        || format!("{owner}: extras key \"{key}\" must be [r, g, b] of finite numbers >= 0, not {}", show(value));
    let Value::Array(items) = value else { return Err(wrong()) };
    if items.len() != 3 {
        return Err(wrong());
    }
    let mut rgb = [0.0f32; 3];
    for (slot, item) in rgb.iter_mut().zip(items) {
        let v = item.as_f64().map(|v| v as f32).ok_or_else(wrong)?;
        if !v.is_finite() || v < 0.0 {
            return Err(wrong());
        }
        *slot = v;
    }
    Ok(Some(Vec3::from_array(rgb)))
}

/// A finite number ≥ 0.
fn non_negative(map: &Map<String, Value>, key: &str, owner: &str) -> Result<Option<f32>, String> {
    let Some(value) = map.get(key) else { return Ok(None) };
    match value.as_f64().map(|v| v as f32) {
        Some(v) if v.is_finite() && v >= 0.0 => Ok(Some(v)),
        _ => Err(format!("{owner}: extras key \"{key}\" must be a finite number >= 0, not {}", show(value))),
    }
}

/// Keys that differ from an override key only in case or underscores
/// ("Diffuse", "const_att") are almost certainly meant as one; say so
/// instead of ignoring them silently.
fn near_misses(map: &Map<String, Value>, known: &[&str], owner: &str) -> Vec<String> {
    let fold = |s: &str| {
        s.chars().filter(|c| *c != '_' && *c != '-' && *c != ' ').flat_map(char::to_lowercase).collect::<String>()
    };
    map.keys()
        .filter(|k| !known.contains(&k.as_str()))
        .filter_map(|k| {
            let folded = fold(k);
            known.iter().find(|want| fold(want) == folded).map(|want| {
                format!("{owner}: extras key \"{k}\" is not read (keys are case-sensitive); did you mean \"{want}\"?")
            })
        })
        .collect()
}

/// A JSON value for a message, cut short.
fn show(value: &Value) -> String {
    let s = value.to_string();
    if s.chars().count() > 60 { format!("{}…", s.chars().take(60).collect::<String>()) } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_given_keys_only() {
        let (o, w) = light_overrides(Some(r#"{"diffuse":[1,0.5,0],"quadAtt":2,"other":"x"}"#), "light 'L'").unwrap();
        assert_eq!(o.diffuse, Some(Vec3::new(1.0, 0.5, 0.0)));
        assert_eq!(o.quad_att, Some(2.0));
        assert_eq!(o.ambient, None);
        assert_eq!(o.const_att, None);
        assert!(w.is_empty());
    }

    #[test]
    fn wrong_types_name_owner_and_key() {
        let e = material_overrides(Some(r#"{"diffuse":"red"}"#), "material 'M'").unwrap_err();
        assert!(e.contains("material 'M'") && e.contains("\"diffuse\""), "{e}");
        let e = material_overrides(Some(r#"{"shininess":[1]}"#), "material 'M'").unwrap_err();
        assert!(e.contains("\"shininess\""), "{e}");
        // f64 that overflows f32: not finite.
        let e = material_overrides(Some(r#"{"shininess":1e39}"#), "material 'M'").unwrap_err();
        assert!(e.contains("\"shininess\""), "{e}");
        let e = light_overrides(Some(r#"{"specular":[1,2]}"#), "node 'N'").unwrap_err();
        assert!(e.contains("node 'N'") && e.contains("\"specular\""), "{e}");
        let e = light_overrides(Some(r#"{"linAtt":-1}"#), "node 'N'").unwrap_err();
        assert!(e.contains("\"linAtt\""), "{e}");
    }

    #[test]
    fn non_object_extras_hold_nothing() {
        let (o, _) = material_overrides(Some("[1,2,3]"), "m").unwrap();
        assert_eq!(o, MaterialOverrides::default());
        let (o, _) = material_overrides(None, "m").unwrap();
        assert_eq!(o, MaterialOverrides::default());
    }

    #[test]
    fn near_miss_keys_warn() {
        let (o, w) = light_overrides(Some(r#"{"const_att":1,"Diffuse":[1,1,1]}"#), "light 'L'").unwrap();
        assert_eq!(o, LightOverrides::default());
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w.iter().any(|m| m.contains("constAtt")));
    }
}
