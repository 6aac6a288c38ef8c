//! The contract's attenuation f_att(d) = 1 / (c0 + c1·d + c2·d²) in POV-Ray's
//! terms. POV-Ray scales a light's colour by 2 / (1 + (d/D)^p) where
//! `fade_distance D` and `fade_power p` are given, and by 1 otherwise.

/// A light colour factor and an optional fade that together give f_att.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PovFade {
    /// Multiplies the light's colour.
    pub color_scale: f64,
    /// (fade_distance, fade_power), or none for a constant factor.
    pub fade: Option<(f64, f64)>,
    /// False where POV-Ray cannot express f_att (c1 and c2 both given): the
    /// fade then keeps c0 and c2 and drops c1.
    pub exact: bool,
}

/// How small the fade distance of a pure c1 or c2 attenuation is, as a
/// fraction of the scene's size: with D that small, 2/(1 + (d/D)^p) · 1/(2·c·D^p)
/// = 1/(c·(D^p + d^p)) differs from 1/(c·d^p) by a relative (D/d)^p: below
/// 10⁻⁶ (p = 1) and 10⁻¹² (p = 2) wherever d is over 1/1000 of the scene
/// size. (POV-Ray computes the fade in double precision; the colour,
/// 1/(2·c·D^p) times the light's, stays far inside the float range.)
pub const TINY_FADE: f64 = 1e-9;

/// f_att for c0, c1, c2 ≥ 0 (POV-Ray form). `scene_size` is a length of
/// the order of the scene's extent (fixes D for a pure inverse power).
///
/// * all zero: f_att = 1;  c0 alone: colour / c0, no fade;
/// * c0 and c1: colour / (2·c0), D = c0 / c1, p = 1;
/// * c0 and c2: colour / (2·c0), D = √(c0 / c2), p = 2;
/// * c1 alone (c2 alone): D tiny, colour / (2·c1·D) (colour / (2·c2·D²));
/// * c1 and c2: not expressible (`exact` false): c1 is dropped.
#[must_use]
pub fn pov_fade(c0: f32, c1: f32, c2: f32, scene_size: f32) -> PovFade {
    let (c0, c1, c2) = (c0 as f64, c1 as f64, c2 as f64);
    let tiny = TINY_FADE * (scene_size as f64).max(1e-30);
    let exact = !(c1 > 0.0 && c2 > 0.0);
    let c1 = if exact { c1 } else { 0.0 };
    let fade = |c0: f64, c: f64, p: f64| {
        if c0 > 0.0 {
            let d = (c0 / c).powf(1.0 / p);
            PovFade { color_scale: 1.0 / (2.0 * c0), fade: Some((d, p)), exact }
        } else {
            PovFade { color_scale: 1.0 / (2.0 * c * tiny.powf(p)), fade: Some((tiny, p)), exact }
        }
    };
    if c2 > 0.0 {
        fade(c0, c2, 2.0)
    } else if c1 > 0.0 {
        fade(c0, c1, 1.0)
    } else if c0 > 0.0 {
        PovFade { color_scale: 1.0 / c0, fade: None, exact }
    } else {
        PovFade { color_scale: 1.0, fade: None, exact }
    }
}

impl PovFade {
    /// The factor POV-Ray applies at distance d (for tests and checks).
    #[must_use]
    pub fn factor(&self, d: f64) -> f64 {
        match self.fade {
            None => self.color_scale,
            Some((dist, p)) => self.color_scale * 2.0 / (1.0 + (d / dist).powf(p)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f_att(c0: f64, c1: f64, c2: f64, d: f64) -> f64 {
        if c0 == 0.0 && c1 == 0.0 && c2 == 0.0 { 1.0 } else { 1.0 / (c0 + c1 * d + c2 * d * d) }
    }

    #[test]
    fn every_single_and_paired_form_is_the_contracts() {
        for (c0, c1, c2) in
            [(0.0, 0.0, 0.0), (2.0, 0.0, 0.0), (1.0, 0.5, 0.0), (0.5, 0.0, 0.25), (0.0, 0.0, 1.0), (0.0, 0.3, 0.0)]
        {
            let fade = pov_fade(c0 as f32, c1 as f32, c2 as f32, 10.0);
            assert!(fade.exact);
            for d in [0.05, 0.7, 3.0, 40.0] {
                let (want, got) = (f_att(c0, c1, c2, d), fade.factor(d));
                assert!((got - want).abs() <= 1e-6 * want, "c = ({c0}, {c1}, {c2}), d = {d}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn mixed_linear_and_quadratic_is_flagged() {
        let fade = pov_fade(1.0, 0.5, 0.25, 10.0);
        assert!(!fade.exact);
        assert!((fade.factor(2.0) - 1.0 / (1.0 + 0.25 * 4.0)).abs() < 1e-12);
    }
}
