use glam::Vec3;

/// How KHR_lights_punctual intensities become radiometric values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LightUnits {
    /// color × intensity / 683 (candela → W/sr, lux → W/m²).
    #[default]
    Photometric,
    /// color × intensity as stored.
    Raw,
}

/// The sheet's light source, world space, linear RGB.
#[derive(Clone, Debug, PartialEq)]
pub struct Lightsource {
    /// The KHR light's name, or its node's name, or "" when it has none.
    pub name: String,
    pub kind: LightKind,
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    /// Attenuation f_att(d) = 1 / (c0 + c1·d + c2·d²); all zero means 1.
    pub const_att: f32,
    pub lin_att: f32,
    pub quad_att: f32,
    /// KHR `range`: f_att is multiplied by clamp(1 − (d/range)⁴, 0, 1)².
    pub range: Option<f32>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    Point {
        position: Vec3,
    },
    /// `direction` is the unit world-space direction the light shines in
    /// (the node's −Z); cone angles in radians, 0 ≤ inner ≤ outer ≤ π/2.
    Spot {
        position: Vec3,
        direction: Vec3,
        inner_cone: f32,
        outer_cone: f32,
    },
    /// `direction` is the unit world-space direction the light travels in
    /// (the node's −Z); the light is at infinity.
    Directional {
        direction: Vec3,
    },
}

impl Lightsource {
    /// The headlight of a scene without lights: a point light at `position`,
    /// white diffuse and specular, no ambient, f_att = 1.
    pub fn headlight(position: Vec3) -> Self {
        Lightsource {
            name: "headlight".into(),
            kind: LightKind::Point { position },
            ambient: Vec3::ZERO,
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
            const_att: 0.0,
            lin_att: 0.0,
            quad_att: 0.0,
            range: None,
        }
    }
}
