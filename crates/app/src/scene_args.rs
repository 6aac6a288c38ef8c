//! Flags that choose what is loaded from a scene file, shared by `render`
//! and `info`.
use std::path::PathBuf;

use strahl_scene::{AnimationSelect, CameraSelect, LightUnits, LoadOptions};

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
    #[arg(long, default_value_t = LightUnits::Photometric, value_parser = words(LightUnits::CHOICES))]
    pub light_units: LightUnits,

    /// Do not add a headlight to a scene that has no light.
    #[arg(long)]
    pub no_headlight: bool,

    /// Refuse scenes and images that would need more memory than this, before
    /// allocating (e.g. 512M, 8G; default: three quarters of the machine's
    /// memory, or 8G where that cannot be read).
    #[arg(long, value_name = "BYTES", value_parser = parse_bytes)]
    pub max_memory: Option<u64>,

    /// Also read external buffers and images from DIR (repeatable). By
    /// default a scene may only use files inside its own directory tree
    /// (after resolving `..` and symbolic links).
    #[arg(long = "allow-path", value_name = "DIR")]
    pub allow_paths: Vec<PathBuf>,

    /// Apply the file's animations at T seconds (default: nothing animated).
    #[arg(long, value_name = "T", value_parser = parse_time, allow_negative_numbers = true, conflicts_with = "frame")]
    pub time: Option<f32>,

    /// Apply the file's animations at frame N, time N / FPS (Blender's frame N).
    #[arg(long, value_name = "N")]
    pub frame: Option<u32>,

    /// Frames per second for --frame and --frames.
    #[arg(long, value_name = "F", value_parser = parse_fps, default_value_t = 24.0)]
    pub fps: f64,

    /// Apply only this animation (by name or index; default: all of the file's).
    #[arg(long, value_name = "NAME|INDEX")]
    pub animation: Option<String>,
}

/// A finite time in seconds.
fn parse_time(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(t) if t.is_finite() => Ok(t),
        _ => Err(format!("{s:?} is not a finite time in seconds")),
    }
}

/// A finite frame rate > 0.
fn parse_fps(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(f) if f.is_finite() && f > 0.0 => Ok(f),
        _ => Err(format!("{s:?} is not a frame rate (a number > 0)")),
    }
}

/// Frame `n` at `fps` frames per second, in seconds: t = n / fps, rounded
/// once to f32 (as an exporter rounds frame / fps to the file's floats).
pub fn frame_time(n: u32, fps: f64) -> f32 {
    (n as f64 / fps) as f32
}

pub use strahl_scene::{default_max_memory, parse_bytes};

/// A clap parser for one of `choices` (shown in `--help`, refused with
/// clap's list of them), parsed by the library's `FromStr`.
pub fn words<T>(choices: &[(&'static str, T)]) -> impl clap::builder::TypedValueParser<Value = T>
where
    T: std::str::FromStr<Err = String> + Clone + Send + Sync + 'static,
{
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(choices.iter().map(|(name, _)| *name)).try_map(|s| s.parse::<T>())
}

impl SceneArgs {
    /// `--max-memory`, or its default.
    pub fn max_memory(&self) -> u64 {
        self.max_memory.unwrap_or_else(default_max_memory)
    }

    pub fn load_options(&self) -> LoadOptions {
        LoadOptions {
            scene: self.scene_index,
            camera: self.camera.as_deref().map(|s| {
                let Ok(camera) = s.parse::<CameraSelect>();
                camera
            }),
            light_units: self.light_units,
            headlight: !self.no_headlight,
            max_memory: Some(self.max_memory()),
            allow_paths: self.allow_paths.clone(),
            time: self.time.or(self.frame.map(|n| frame_time(n, self.fps))),
            animation: self.animation.as_deref().map(|s| {
                let Ok(animation) = s.parse::<AnimationSelect>();
                animation
            }),
            texcoord0: false,
        }
    }

    /// `--animation` means nothing without a time: refuse it (`has_frames`:
    /// the command has `--frames`).
    pub fn check_animation(&self, has_frames: bool) -> anyhow::Result<()> {
        let has_time = self.time.is_some() || self.frame.is_some() || has_frames;
        strahl_scene::check_animation_time(self.animation.is_some(), has_time, "--time, --frame or --frames")
            .map_err(|e| crate::settings::usage(format!("--animation {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::{frame_time, parse_fps, parse_time};

    #[test]
    fn times_and_frame_rates() {
        assert_eq!(frame_time(7, 24.0), (7.0f64 / 24.0) as f32);
        assert_eq!(frame_time(0, 30.0), 0.0);
        assert_eq!(parse_time("-0.5"), Ok(-0.5));
        assert!(parse_time("nan").is_err());
        assert!(parse_time("inf").is_err());
        assert!(parse_fps("0").is_err());
        assert!(parse_fps("-24").is_err());
        assert_eq!(parse_fps("29.97"), Ok(29.97));
    }
}
