//! Flags that choose what is loaded from a scene file, shared by `render`
//! and `info`.
use std::path::PathBuf;

use strahl_scene::{CameraSelect, LightUnits, LoadOptions};

#[derive(clap::Args, Debug, Clone)]
pub struct SceneArgs {
    /// The glTF 2.0 file (.gltf or .glb).
    pub scene_file: PathBuf,

    /// Which scene of the file to use (default: the file's default scene, else 0).
    #[arg(long = "scene", value_name = "N")]
    pub scene_index: Option<usize>,

    /// Camera by node/camera name or by index into the scene's cameras
    /// (default: the first camera node, depth first).
    #[arg(long, value_name = "NAME|INDEX")]
    pub camera: Option<String>,

    /// How KHR_lights_punctual intensities are read: photometric divides by
    /// 683 lm/W (Blender's "Standard" export); raw uses them as stored.
    #[arg(long, value_enum, default_value_t = LightUnitsArg::Photometric)]
    pub light_units: LightUnitsArg,

    /// Do not add a headlight to a scene that has no light.
    #[arg(long)]
    pub no_headlight: bool,

    /// Refuse scenes and images that would need more memory than this, before
    /// allocating (e.g. 512M, 8G; default: three quarters of the machine's
    /// memory, or 8G where that cannot be read).
    #[arg(long, value_name = "BYTES", value_parser = parse_bytes)]
    pub max_memory: Option<u64>,
}

pub use strahl_scene::{default_max_memory, parse_bytes};

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightUnitsArg {
    Photometric,
    Raw,
}

impl SceneArgs {
    /// `--max-memory`, or its default.
    pub fn max_memory(&self) -> u64 {
        self.max_memory.unwrap_or_else(default_max_memory)
    }

    pub fn load_options(&self) -> LoadOptions {
        LoadOptions {
            scene: self.scene_index,
            camera: self.camera.as_deref().map(parse_camera),
            light_units: match self.light_units {
                LightUnitsArg::Photometric => LightUnits::Photometric,
                LightUnitsArg::Raw => LightUnits::Raw,
            },
            headlight: !self.no_headlight,
            max_memory: Some(self.max_memory()),
        }
    }
}

/// A camera given as a plain number is an index; anything else is a name.
fn parse_camera(s: &str) -> CameraSelect {
    match s.parse::<usize>() {
        Ok(i) => CameraSelect::Index(i),
        Err(_) => CameraSelect::Name(s.to_owned()),
    }
}
