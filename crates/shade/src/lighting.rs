//! One light's geometry and attenuation at a hit point (contract, Shading
//! steps 3–4, the spot cone and the range window).
use glam::Vec3;
use strahl_scene::{LightKind, Lightsource, Phong};

/// Where a light is, seen from a point `p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit world-space direction from p toward the light.
    pub l: Vec3,
    /// Distance to the light; `f32::INFINITY` for a directional light.
    pub distance: f32,
}

impl LightSample {
    /// `None` when p sits exactly on a point light (no direction exists).
    pub fn try_new(light: &Lightsource, p: Vec3) -> Option<Self> {
        match light.kind {
            LightKind::Point { position } | LightKind::Spot { position, .. } => {
                let to = position - p;
                let distance = to.length();
                (distance > 0.0 && distance.is_finite()).then(|| LightSample { l: to / distance, distance })
            }
            LightKind::Directional { direction } => Some(LightSample { l: -direction, distance: f32::INFINITY }),
        }
    }
}

/// f_att(d) = 1 / (c0 + c1·d + c2·d²), and 1 where c0 = c1 = c2 = 0.
/// At d = ∞ (directional lights) any positive c1 or c2 gives 0.
#[inline]
pub fn attenuation(light: &Lightsource, d: f32) -> f32 {
    let (c0, c1, c2) = (light.const_att, light.lin_att, light.quad_att);
    if c0 == 0.0 && c1 == 0.0 && c2 == 0.0 {
        return 1.0;
    }
    if d.is_infinite() {
        return if c1 > 0.0 || c2 > 0.0 { 0.0 } else { 1.0 / c0 };
    }
    1.0 / (c0 + c1 * d + c2 * d * d)
}

/// The KHR spot falloff t² ([`LightKind::spot_falloff`]) at the point in
/// unit direction `light_to_point` from a spot with unit `axis`.
#[must_use]
pub fn spot_falloff(axis: Vec3, light_to_point: Vec3, inner_cone: f32, outer_cone: f32) -> f32 {
    LightKind::Spot { position: Vec3::ZERO, direction: axis, inner_cone, outer_cone }
        .spot_falloff(axis.dot(light_to_point))
}

/// KHR_lights_punctual's recommended window clamp(1 − (d/range)⁴, 0, 1)².
pub fn range_window(d: f32, range: f32) -> f32 {
    let w = (1.0 - (d / range).powi(4)).clamp(0.0, 1.0);
    w * w
}

/// Everything that multiplies the light's diffuse and specular terms at
/// distance `sample.distance`: f_att, the spot falloff and the range window.
pub fn light_factor(light: &Lightsource, sample: &LightSample) -> f32 {
    shape_factor(light, sample, attenuation(light, sample.distance))
}

/// Whether [`shape_factor`] changes anything for `light` (a spot, or a
/// range).
pub(crate) fn has_shape(light: &Lightsource) -> bool {
    matches!(light.kind, LightKind::Spot { .. }) || light.range.is_some()
}

/// [`light_factor`] given f_att: times the spot falloff, then the range
/// window.
pub(crate) fn shape_factor(light: &Lightsource, sample: &LightSample, f_att: f32) -> f32 {
    let mut f = f_att;
    if let LightKind::Spot { direction, inner_cone, outer_cone, .. } = light.kind {
        f *= spot_falloff(direction, -sample.l, inner_cone, outer_cone);
    }
    if let (Some(range), false) = (light.range, sample.distance.is_infinite()) {
        f *= range_window(sample.distance, range);
    }
    f
}

/// One visible light's diffuse and specular terms before f_att (Shading
/// steps 5–6): I_d·O_d·(n·l) + I_s·O_s·max(0, r·a)^s with r = 2(n·l)n − l.
/// The specular term is 0 wherever r·a ≤ 0, also for s = 0. `n`, `l`, `a`
/// are unit vectors, n·l > 0.
#[must_use]
pub fn phong_terms(n: Vec3, l: Vec3, a: Vec3, light: &Lightsource, phong: &Phong) -> Vec3 {
    let n_dot_l = n.dot(l);
    phong_terms_given(n_dot_l, reflected_dot(n, l, a, n_dot_l), light, phong)
}

/// [`phong_terms`]' two parts apart: the diffuse term, and the specular
/// term (`None` where I_s·O_s is 0, so that no power is taken).
#[must_use]
pub fn phong_parts(n: Vec3, l: Vec3, a: Vec3, light: &Lightsource, phong: &Phong) -> (Vec3, Option<Vec3>) {
    let n_dot_l = n.dot(l);
    phong_parts_given(n_dot_l, reflected_dot(n, l, a, n_dot_l), light, phong)
}

/// r·a with r = 2(n·l)n − l, the reflected light direction.
#[inline(always)]
pub(crate) fn reflected_dot(n: Vec3, l: Vec3, a: Vec3, n_dot_l: f32) -> f32 {
    let r = 2.0 * n_dot_l * n - l;
    r.dot(a)
}

/// [`phong_parts`] from n·l and r·a (the column loops compute those).
#[inline]
pub(crate) fn phong_parts_given(
    n_dot_l: f32,
    r_dot_a: f32,
    light: &Lightsource,
    phong: &Phong,
) -> (Vec3, Option<Vec3>) {
    let diffuse = light.diffuse * phong.diffuse * n_dot_l;
    let specular = light.specular * phong.specular;
    if specular == Vec3::ZERO {
        return (diffuse, None);
    }
    let highlight = if r_dot_a > 0.0 { r_dot_a.powf(phong.shininess) } else { 0.0 };
    (diffuse, Some(specular * highlight))
}

/// [`phong_terms`] from n·l and r·a.
#[inline]
pub(crate) fn phong_terms_given(n_dot_l: f32, r_dot_a: f32, light: &Lightsource, phong: &Phong) -> Vec3 {
    match phong_parts_given(n_dot_l, r_dot_a, light, phong) {
        (diffuse, None) => diffuse, // a matte surface or light
        (diffuse, Some(specular)) => diffuse + specular,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grey(diffuse: f32, specular: f32, shininess: f32) -> Phong {
        Phong { ambient: Vec3::ZERO, diffuse: Vec3::splat(diffuse), specular: Vec3::splat(specular), shininess }
    }

    #[test]
    fn phong_reflects_l_about_n() {
        let light = point(0.0, 0.0, 0.0);
        let n = Vec3::Z;
        let l = Vec3::new(1.0, 0.0, 1.0).normalize();
        // r = (−1/√2, 0, 1/√2); looking straight down n, r·a = 1/√2.
        let c = phong_terms(n, l, Vec3::Z, &light, &grey(0.0, 1.0, 2.0));
        assert!((c.x - 0.5).abs() < 1e-6, "{c}");
        // Looking along r itself gives the full highlight.
        let r = Vec3::new(-1.0, 0.0, 1.0).normalize();
        let c = phong_terms(n, l, r, &light, &grey(0.0, 1.0, 50.0));
        assert!((c.x - 1.0).abs() < 1e-5, "{c}");
        // Diffuse is I_d·O_d·(n·l).
        let c = phong_terms(n, l, Vec3::Z, &light, &grey(0.5, 0.0, 2.0));
        assert!((c.x - 0.5 * std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-6);
    }

    #[test]
    fn specular_is_zero_where_r_dot_a_is_not_positive() {
        let light = point(0.0, 0.0, 0.0);
        let n = Vec3::Z;
        let l = Vec3::new(1.0, 0.0, 1.0).normalize();
        // An eye near the light, grazing: r points away from it.
        let a = Vec3::new(1.0, 0.0, 0.2).normalize();
        assert!((2.0 * n.dot(l) * n - l).dot(a) < 0.0);
        assert_eq!(phong_terms(n, l, a, &light, &grey(0.0, 1.0, 10.0)), Vec3::ZERO);
        // Also for s = 0, where x^0 would be 1.
        assert_eq!(phong_terms(n, l, a, &light, &grey(0.0, 1.0, 0.0)), Vec3::ZERO);
        // r·a exactly 0: still 0 for s = 0.
        let a = Vec3::new(1.0, 0.0, 1.0).normalize();
        assert!((2.0 * n.dot(l) * n - l).dot(a).abs() < 1e-6);
        let r_dot_a = (2.0 * n.dot(l) * n - l).dot(a);
        let got = phong_terms(n, l, a, &light, &grey(0.0, 1.0, 0.0));
        assert_eq!(got, if r_dot_a > 0.0 { Vec3::ONE } else { Vec3::ZERO });
        // s = 0 where r·a > 0 is the full specular color.
        assert_eq!(phong_terms(n, l, Vec3::Z, &light, &grey(0.0, 0.3, 0.0)), Vec3::splat(0.3));
    }

    fn point(c0: f32, c1: f32, c2: f32) -> Lightsource {
        Lightsource { const_att: c0, lin_att: c1, quad_att: c2, ..Lightsource::headlight(Vec3::ZERO) }
    }

    #[test]
    fn attenuation_all_zero_is_one() {
        assert_eq!(attenuation(&point(0.0, 0.0, 0.0), 7.0), 1.0);
        assert_eq!(attenuation(&point(0.0, 0.0, 0.0), f32::INFINITY), 1.0);
    }

    #[test]
    fn attenuation_each_term() {
        assert_eq!(attenuation(&point(2.0, 0.0, 0.0), 3.0), 0.5);
        assert_eq!(attenuation(&point(0.0, 1.0, 0.0), 4.0), 0.25);
        assert_eq!(attenuation(&point(0.0, 0.0, 1.0), 4.0), 1.0 / 16.0);
        assert_eq!(attenuation(&point(1.0, 2.0, 3.0), 2.0), 1.0 / (1.0 + 4.0 + 12.0));
    }

    #[test]
    fn attenuation_at_infinity() {
        assert_eq!(attenuation(&point(4.0, 0.0, 0.0), f32::INFINITY), 0.25);
        assert_eq!(attenuation(&point(1.0, 0.0, 1.0), f32::INFINITY), 0.0);
    }

    #[test]
    fn spot_inner_equals_outer_is_a_hard_edge() {
        let axis = Vec3::NEG_Z;
        let cone = 0.5f32;
        let inside = Vec3::new((cone - 0.01).sin(), 0.0, -(cone - 0.01).cos());
        let outside = Vec3::new((cone + 0.01).sin(), 0.0, -(cone + 0.01).cos());
        assert_eq!(spot_falloff(axis, inside, cone, cone), 1.0);
        assert_eq!(spot_falloff(axis, outside, cone, cone), 0.0);
    }

    #[test]
    fn spot_falloff_is_squared_linear_in_cosine() {
        let axis = Vec3::NEG_Z;
        let (inner, outer) = (0.2f32, 0.6f32);
        let cos_mid = 0.5 * (inner.cos() + outer.cos());
        let dir = Vec3::new((1.0 - cos_mid * cos_mid).sqrt(), 0.0, -cos_mid);
        assert!((spot_falloff(axis, dir, inner, outer) - 0.25).abs() < 1e-5);
        assert_eq!(spot_falloff(axis, axis, inner, outer), 1.0);
        assert_eq!(spot_falloff(axis, Vec3::X, inner, outer), 0.0);
    }

    #[test]
    fn range_window_values() {
        assert_eq!(range_window(0.0, 10.0), 1.0);
        assert_eq!(range_window(10.0, 10.0), 0.0);
        assert_eq!(range_window(20.0, 10.0), 0.0);
        let w = 1.0 - 0.5f32.powi(4);
        assert!((range_window(5.0, 10.0) - w * w).abs() < 1e-6);
    }

    #[test]
    fn directional_light_sample() {
        let sun = Lightsource { kind: LightKind::Directional { direction: Vec3::NEG_Y }, ..point(0.0, 0.0, 0.0) };
        let s = LightSample::try_new(&sun, Vec3::new(5.0, 1.0, 2.0)).unwrap();
        assert_eq!(s.l, Vec3::Y);
        assert!(s.distance.is_infinite());
        assert_eq!(light_factor(&sun, &s), 1.0);
    }
}
