//! The KHR spot falloff t² as Mitsuba 3's projected spot texture. Mitsuba's
//! `spot` looks down its local +Z and reads its texture at
//! uv = 0.5 + 0.5 · (x, y) / (z · tan(cutoff_angle)); with beam_width =
//! cutoff_angle its own linear ramp is off, so the light is
//! intensity × texture(uv) / d² inside the cone and 0 outside.
use crate::ExportError;
use crate::texture_bake::encode_exr;

/// Texels per side: bilinear interpolation of t² between texel centres is
/// then well inside the reference tolerance for cones wider than a few
/// degrees.
pub const SIDE: usize = 1024;

/// The texture for a spot with cone angles (radians) `inner` ≤ `outer` < π/2:
/// each texel holds t² at the direction through its centre.
pub fn falloff_texture(inner: f32, outer: f32) -> Result<Vec<u8>, ExportError> {
    let (cos_inner, cos_outer) = ((inner as f64).cos(), (outer as f64).cos());
    let tan_outer = (outer as f64).tan();
    encode_exr(SIDE, SIDE, "spot falloff", |x, y| {
        let u = (x as f64 + 0.5) / SIDE as f64;
        let v = (y as f64 + 0.5) / SIDE as f64;
        let (dx, dy) = ((2.0 * u - 1.0) * tan_outer, (2.0 * v - 1.0) * tan_outer);
        let cos_theta = 1.0 / (1.0 + dx * dx + dy * dy).sqrt();
        let t = if cos_inner > cos_outer {
            ((cos_theta - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0)
        } else if cos_theta >= cos_outer {
            1.0
        } else {
            0.0
        };
        let f = (t * t) as f32;
        [f, f, f]
    })
}
