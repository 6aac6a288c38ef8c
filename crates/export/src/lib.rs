//! # strahl-export
//!
//! Writes a loaded [`Scene`] as a POV-Ray 3.7 or a Mitsuba 3 scene that
//! renders to the same image as `strahl render` with the same settings, as
//! far as the target can express it (contract v2, section "Export").
//!
//! * Every value written is the mapped one: light units, the PBR → Phong
//!   mapping and `extras` overrides are already applied by the loader.
//!   Geometry is written in world space, linear RGB throughout.
//! * What a target cannot express is one [`ExportWarning`] per thing, naming
//!   it and the approximation; with [`ExportOptions::strict`] any warning is
//!   an [`ExportError::Strict`] instead, and no file is produced.
//! * [`export`] returns the files in memory ([`ExportedFiles`]); the caller
//!   writes them (atomically: temporary name, then rename, main file last).
//!   Nothing here prints or touches the file system.
//!
//! The one place that reads [`Scene`]'s fields is `scene_view.rs`.

mod error;
mod mitsuba;
mod numbers;
mod ply;
mod pov_light;
mod povray;
mod scene_view;
mod spot_texture;
mod texture_bake;
mod warnings;

pub use error::ExportError;
pub use pov_light::{PovFade, pov_fade};
pub use warnings::ExportWarning;

use strahl_scene::RenderSettings;
use strahl_scene::Scene;

/// The renderer the scene is written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// POV-Ray 3.7: NAME.pov, NAME.ini, NAME.inc (meshes), textures as EXR.
    PovRay,
    /// Mitsuba 3: NAME.xml, binary PLY meshes, textures as EXR.
    Mitsuba,
}

impl Target {
    /// The extension of the main file (without the dot).
    #[must_use]
    pub fn extension(self) -> &'static str {
        match self {
            Target::PovRay => "pov",
            Target::Mitsuba => "xml",
        }
    }
}

/// What to write.
#[derive(Clone, Debug)]
pub struct ExportOptions {
    pub target: Target,
    /// The render settings the exported scene must reproduce (size, spp,
    /// global ambient, background, texture decode).
    pub settings: RenderSettings,
    /// The file stem: NAME of NAME.pov / NAME.xml; every other file is named
    /// NAME_… beside it.
    pub name: String,
    /// Any warning is an error.
    pub strict: bool,
}

/// One file of an export, relative to the main file's directory.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportedFile {
    /// A plain file name (no directory part).
    pub name: String,
    pub bytes: Vec<u8>,
}

/// The files of one export and what was approximated.
#[derive(Clone, Debug)]
pub struct ExportedFiles {
    /// Every file; the main file (NAME.pov or NAME.xml) is last, so that a
    /// caller that writes them in order never leaves a main file whose
    /// meshes or textures are missing.
    pub files: Vec<ExportedFile>,
    /// One per thing the target cannot express, in the order found.
    pub warnings: Vec<ExportWarning>,
}

/// Maps `scene` for `options.target`. Errors: [`ExportError::Strict`] when
/// `options.strict` and something was approximated; [`ExportError::Encode`]
/// when an image cannot be encoded; [`ExportError::BadName`] for a name
/// with a path separator or a character the target's syntax cannot quote.
pub fn export(scene: &Scene, options: &ExportOptions) -> Result<ExportedFiles, ExportError> {
    check_name(&options.name)?;
    // Both targets take plain triangles: instances are baked (a copy only
    // when the scene has any).
    let baked;
    let scene = if scene.instances().is_empty() {
        scene
    } else {
        baked = scene.to_baked();
        &baked
    };
    let view = scene_view::SceneView::new(scene);
    let out = match options.target {
        Target::PovRay => povray::write(&view, options)?,
        Target::Mitsuba => mitsuba::write(&view, options)?,
    };
    if options.strict && !out.warnings.is_empty() {
        return Err(ExportError::Strict { warnings: out.warnings });
    }
    Ok(out)
}

fn check_name(name: &str) -> Result<(), ExportError> {
    let bad =
        name.is_empty() || name.chars().any(|c| matches!(c, '/' | '\\' | '"' | '<' | '>' | '&') || c.is_control());
    if bad {
        return Err(ExportError::BadName(name.to_owned()));
    }
    Ok(())
}
