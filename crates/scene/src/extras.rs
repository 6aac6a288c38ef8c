//! The contract's `extras` overrides (custom properties in Blender): typed
//! reading of the keys, with an error naming the owner and the key when a
//! value has the wrong type.
use glam::Vec3;
use serde_json::{Map, Value};

use crate::material::MAX_SHININESS;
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
    let mut warnings = Vec::new();
    let mut w = Reader { map: &map, owner, warnings: &mut warnings };
    let overrides = LightOverrides {
        ambient: w.color("ambient")?,
        diffuse: w.color("diffuse")?,
        specular: w.color("specular")?,
        const_att: w.non_negative("constAtt", f32::MAX)?,
        lin_att: w.non_negative("linAtt", f32::MAX)?,
        quad_att: w.non_negative("quadAtt", f32::MAX)?,
    };
    warnings.extend(near_misses(&map, &LIGHT_KEYS, owner));
    Ok((overrides, warnings))
}

/// Material overrides from a material's `extras`.
pub(crate) fn material_overrides(raw: Option<&str>, owner: &str) -> Result<(MaterialOverrides, Vec<String>), String> {
    let Some(map) = object(raw, owner)? else { return Ok((MaterialOverrides::default(), Vec::new())) };
    let mut warnings = Vec::new();
    let mut w = Reader { map: &map, owner, warnings: &mut warnings };
    let overrides = MaterialOverrides {
        ambient: w.color("ambient")?,
        diffuse: w.color("diffuse")?,
        specular: w.color("specular")?,
        shininess: w.non_negative("shininess", MAX_SHININESS)?,
    };
    warnings.extend(near_misses(&map, &MATERIAL_KEYS, owner));
    Ok((overrides, warnings))
}

/// Reads typed keys of one `extras` object, collecting warnings.
struct Reader<'a> {
    map: &'a Map<String, Value>,
    owner: &'a str,
    warnings: &'a mut Vec<String>,
}

impl Reader<'_> {
    /// `[r, g, b]`: three numbers ≥ 0 (JSON numbers are always finite).
    fn color(&mut self, key: &str) -> Result<Option<Vec3>, String> {
        let Some(value) = self.map.get(key) else { return Ok(None) };
        let wrong = || {
            format!(
                "{}: extras key \"{key}\" must be [r, g, b] of finite numbers >= 0, not {}",
                self.owner,
                show(value)
            )
        };
        let Value::Array(items) = value else { return Err(wrong()) };
        if items.len() != 3 {
            return Err(wrong());
        }
        let mut rgb = [0.0f64; 3];
        for (slot, item) in rgb.iter_mut().zip(items) {
            *slot = item.as_f64().filter(|v| v.is_finite() && *v >= 0.0).ok_or_else(wrong)?;
        }
        Ok(Some(Vec3::from_array(rgb.map(|v| self.fit(key, v, f32::MAX)))))
    }

    /// A number ≥ 0, at most `max` (a larger one is clamped to `max`).
    fn non_negative(&mut self, key: &str, max: f32) -> Result<Option<f32>, String> {
        let Some(value) = self.map.get(key) else { return Ok(None) };
        match value.as_f64() {
            Some(v) if v.is_finite() && v >= 0.0 => Ok(Some(self.fit(key, v, max))),
            _ => Err(format!("{}: extras key \"{key}\" must be a finite number >= 0, not {}", self.owner, show(value))),
        }
    }

    /// `v` as an f32 no larger than `max`; a value that f32 cannot hold is
    /// clamped to `max`, with a warning (it would otherwise become infinite).
    fn fit(&mut self, key: &str, v: f64, max: f32) -> f32 {
        if v > f32::MAX as f64 {
            let used = if max == f32::MAX { format!("{max:e}, the largest 32-bit float,") } else { format!("{max}") };
            self.warnings.push(format!(
                "{}: extras key \"{key}\" = {v:e} is larger than a 32-bit float holds; {used} is used",
                self.owner
            ));
            max
        } else {
            v as f32
        }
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
        let e = light_overrides(Some(r#"{"specular":[1,2]}"#), "node 'N'").unwrap_err();
        assert!(e.contains("node 'N'") && e.contains("\"specular\""), "{e}");
        let e = light_overrides(Some(r#"{"linAtt":-1}"#), "node 'N'").unwrap_err();
        assert!(e.contains("\"linAtt\""), "{e}");
    }

    /// Any finite JSON number is accepted; one that f32 cannot hold is
    /// clamped to the key's documented range, with a warning.
    #[test]
    fn numbers_beyond_f32_are_clamped_with_a_warning() {
        let (o, w) = material_overrides(Some(r#"{"shininess":1e308,"diffuse":[1e39,0.5,0]}"#), "material 'M'").unwrap();
        assert_eq!(o.shininess, Some(MAX_SHININESS));
        assert_eq!(o.diffuse, Some(Vec3::new(f32::MAX, 0.5, 0.0)));
        assert_eq!(w.len(), 2, "{w:?}");
        let shininess = w.iter().find(|m| m.contains("\"shininess\"")).unwrap();
        assert!(
            shininess.contains("material 'M'") && shininess.contains("1e308") && shininess.contains("10000"),
            "{w:?}"
        );
        let (o, w) = light_overrides(Some(r#"{"quadAtt":1e300}"#), "light 'L'").unwrap();
        assert_eq!(o.quad_att, Some(f32::MAX));
        assert_eq!(w.len(), 1);
        // In range: taken as it is, no warning (also above the PBR cap).
        let (o, w) = material_overrides(Some(r#"{"shininess":20000}"#), "material 'M'").unwrap();
        assert_eq!((o.shininess, w.len()), (Some(20000.0), 0));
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
