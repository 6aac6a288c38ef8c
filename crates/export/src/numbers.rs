//! Numbers as text: Rust's shortest round-trip form of an f32, so that the
//! value the target parses is exactly the value strahl uses.
use glam::{Vec2, Vec3};

/// A finite f32 as the shortest decimal that reads back to it (non-finite
/// values become 0: they never reach here from a validated scene).
pub fn num(x: f32) -> String {
    if x.is_finite() { format!("{x}") } else { "0".into() }
}

/// f64 values (derived quantities such as fade distances).
pub fn num64(x: f64) -> String {
    if x.is_finite() { format!("{x}") } else { "0".into() }
}

/// `<x, y, z>` (POV-Ray vectors and colours).
pub fn pov3(v: Vec3) -> String {
    format!("<{}, {}, {}>", num(v.x), num(v.y), num(v.z))
}

pub fn pov2(v: Vec2) -> String {
    format!("<{}, {}>", num(v.x), num(v.y))
}

/// `x, y, z` (Mitsuba attribute lists).
pub fn list3(v: Vec3) -> String {
    format!("{}, {}, {}", num(v.x), num(v.y), num(v.z))
}

/// A name safe inside a comment or a double-quoted string of either target.
pub fn quoted_name(s: &str) -> String {
    s.chars().map(|c| if c.is_control() || matches!(c, '"' | '<' | '>' | '&' | '\\') { '_' } else { c }).collect()
}
