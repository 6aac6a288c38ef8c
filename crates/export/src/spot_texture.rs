//! The KHR spot falloff t² as Mitsuba 3's projected spot texture. Mitsuba's
//! `spot` looks down its local +Z and reads its texture at
//! uv = 0.5 + 0.5 · (x, y) / (z · tan(cutoff_angle)); with beam_width =
//! cutoff_angle its own linear ramp is off, so the light is
//! intensity × texture(uv) / d² inside the cone and 0 outside.
use glam::Vec3;
use strahl_scene::LightKind;

use crate::ExportError;
use crate::texture_bake::encode_exr;

/// Texels per side: bilinear interpolation of t² between texel centres is
/// then well inside the reference tolerance for cones wider than a few
/// degrees.
pub const SIDE: usize = 1024;

/// The texture for a spot with cone angles (radians) `inner` ≤ `outer` < π/2:
/// each texel holds t² at the direction through its centre.
pub fn falloff_texture(inner: f32, outer: f32) -> Result<Vec<u8>, ExportError> {
    let spot = LightKind::Spot { position: Vec3::ZERO, direction: Vec3::NEG_Z, inner_cone: inner, outer_cone: outer };
    let tan_outer = (outer as f64).tan();
    encode_exr(SIDE, SIDE, "spot falloff", |x, y| {
        let u = (x as f64 + 0.5) / SIDE as f64;
        let v = (y as f64 + 0.5) / SIDE as f64;
        let (dx, dy) = ((2.0 * u - 1.0) * tan_outer, (2.0 * v - 1.0) * tan_outer);
        let cos_theta = 1.0 / (1.0 + dx * dx + dy * dy).sqrt();
        let f = spot.spot_falloff(cos_theta as f32);
        [f, f, f]
    })
}
