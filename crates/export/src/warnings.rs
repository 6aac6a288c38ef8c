use std::fmt;

/// One thing the target cannot express: what it is and how it was
/// approximated, e.g. `material "gold": coloured specular (0.9, 0.6, 0.2):
/// POV-Ray's phong is one number; written as 0.9 (the largest channel)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExportWarning {
    /// What cannot be expressed (names the material, light, texture, …).
    pub what: String,
    /// What was written instead.
    pub approximation: String,
}

impl fmt::Display for ExportWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.what, self.approximation)
    }
}

/// Collects warnings, one per `what` (the first approximation wins).
#[derive(Default)]
pub(crate) struct Warnings(Vec<ExportWarning>);

impl Warnings {
    pub fn add(&mut self, what: impl Into<String>, approximation: impl Into<String>) {
        let what = what.into();
        if !self.0.iter().any(|w| w.what == what) {
            self.0.push(ExportWarning { what, approximation: approximation.into() });
        }
    }

    /// The material features neither target is written with yet: alpha
    /// MASK/BLEND (written opaque) and unlit (written as a lit material).
    pub fn material_model(&mut self, label: &str, m: &strahl_scene::Material) {
        use strahl_scene::{AlphaMode, MaterialModel};
        match m.alpha_mode {
            AlphaMode::Opaque => {}
            AlphaMode::Mask { cutoff } => {
                self.add(format!("{label}: alpha MASK (cutoff {cutoff})"), "written opaque: no surface is cut away")
            }
            AlphaMode::Blend => self.add(format!("{label}: alpha BLEND"), "written opaque: nothing shows through it"),
        }
        if m.model == MaterialModel::Unlit {
            self.add(format!("{label}: KHR_materials_unlit"), "written as a lit material with its mapped Phong values");
        }
    }

    pub fn into_vec(self) -> Vec<ExportWarning> {
        self.0
    }
}
