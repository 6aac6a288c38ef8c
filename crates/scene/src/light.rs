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

strahl_image::option_words!(
    LightUnits,
    "`--light-units`, `light_units=`",
    [("photometric", Photometric), ("raw", Raw)]
);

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

/// lm/W: the luminous efficacy that turns photometric glTF intensities
/// into radiometric ones (the contract's ÷683).
pub const LUMINOUS_EFFICACY: f32 = 683.0;

/// `extras` overrides of a light (keys `ambient`, `diffuse`, `specular`,
/// `constAtt`, `linAtt`, `quadAtt`): a key that is given replaces the
/// mapped value; the rest keep theirs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightOverrides {
    pub ambient: Option<Vec3>,
    pub diffuse: Option<Vec3>,
    pub specular: Option<Vec3>,
    pub const_att: Option<f32>,
    pub lin_att: Option<f32>,
    pub quad_att: Option<f32>,
}

impl LightOverrides {
    /// These overrides with every key `winner` gives replaced by its value
    /// (the node's extras win over the KHR light object's).
    #[must_use]
    pub fn overridden_by(self, winner: LightOverrides) -> LightOverrides {
        LightOverrides {
            ambient: winner.ambient.or(self.ambient),
            diffuse: winner.diffuse.or(self.diffuse),
            specular: winner.specular.or(self.specular),
            const_att: winner.const_att.or(self.const_att),
            lin_att: winner.lin_att.or(self.lin_att),
            quad_att: winner.quad_att.or(self.quad_att),
        }
    }

    /// Replaces the given values of `light`.
    pub fn apply(&self, light: &mut Lightsource) {
        if let Some(v) = self.ambient {
            light.ambient = v;
        }
        if let Some(v) = self.diffuse {
            light.diffuse = v;
        }
        if let Some(v) = self.specular {
            light.specular = v;
        }
        if let Some(v) = self.const_att {
            light.const_att = v;
        }
        if let Some(v) = self.lin_att {
            light.lin_att = v;
        }
        if let Some(v) = self.quad_att {
            light.quad_att = v;
        }
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        *self == LightOverrides::default()
    }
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

impl LightKind {
    /// The KHR spot falloff t² at cos θ between the spot's axis and the
    /// direction from the light to the point, with t the position of cos θ
    /// between cos(outer) (t = 0) and cos(inner) (t = 1), clamped; inner =
    /// outer is a hard edge. 1 for point and directional lights.
    #[must_use]
    pub fn spot_falloff(&self, cos_theta: f32) -> f32 {
        let LightKind::Spot { inner_cone, outer_cone, .. } = *self else { return 1.0 };
        let (cos_inner, cos_outer) = (inner_cone.cos(), outer_cone.cos());
        let t = if cos_inner > cos_outer {
            ((cos_theta - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0)
        } else if cos_theta >= cos_outer {
            1.0
        } else {
            0.0
        };
        t * t
    }
}

impl Lightsource {
    /// The contract's mapping of a KHR_lights_punctual light (section
    /// Lights), before any `extras` override:
    /// diffuse = specular = color × intensity / 683 (photometric units:
    /// candela → W/sr for point and spot, lux → W/m² for directional) or
    /// color × intensity ([`LightUnits::Raw`]); ambient = 0;
    /// c0 = c1 = 0, c2 = 1 for point and spot (inverse square),
    /// c0 = c1 = c2 = 0 for directional (f_att = 1); `range` kept as given.
    ///
    /// The caller checks the inputs (intensity ≥ 0, cone angles in order).
    pub fn from_punctual(
        name: impl Into<String>,
        kind: LightKind,
        color: Vec3,
        intensity: f32,
        range: Option<f32>,
        units: LightUnits,
    ) -> Self {
        let radiant = match units {
            LightUnits::Photometric => color * intensity / LUMINOUS_EFFICACY,
            LightUnits::Raw => color * intensity,
        };
        let quad_att = match kind {
            LightKind::Directional { .. } => 0.0,
            LightKind::Point { .. } | LightKind::Spot { .. } => 1.0,
        };
        Lightsource {
            name: name.into(),
            kind,
            ambient: Vec3::ZERO,
            diffuse: radiant,
            specular: radiant,
            const_att: 0.0,
            lin_att: 0.0,
            quad_att,
            range,
        }
    }

    /// World-space position, `None` for a directional light.
    #[must_use]
    pub fn position(&self) -> Option<Vec3> {
        match self.kind {
            LightKind::Point { position } | LightKind::Spot { position, .. } => Some(position),
            LightKind::Directional { .. } => None,
        }
    }

    /// The headlight of a scene without lights: a point light at `position`,
    /// white diffuse and specular, no ambient, f_att = 1.
    #[must_use]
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
