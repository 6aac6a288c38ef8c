//! `strahl render`: flags → checked job → load → BVH → render → write.
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use glam::Vec3;
use strahl_shade::{RenderSettings, build_accel, render};

use crate::output::{self, PngTransform};
use crate::progress::Progress;
use crate::scene_args::SceneArgs;
use crate::settings::{self, TextureDecodeArg, WriteOptions};

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,

    /// Output image; .exr (linear RGBA float) or .png (8-bit RGB). May be
    /// given more than once.
    #[arg(short = 'o', long = "output", value_name = "FILE", required = true)]
    pub outputs: Vec<PathBuf>,

    /// Image width in pixels (default 800, or from --height and the camera's aspectRatio).
    #[arg(long, value_name = "W", value_parser = clap::value_parser!(u32).range(1..=settings::MAX_SIDE as i64))]
    pub width: Option<u32>,

    /// Image height in pixels (default: width / the camera's aspectRatio, else width · 3/4).
    #[arg(long, value_name = "H", value_parser = clap::value_parser!(u32).range(1..=settings::MAX_SIDE as i64))]
    pub height: Option<u32>,

    /// Samples per pixel: 1 traces the pixel center; N > 1 averages N stratified, jittered samples.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=65_536))]
    pub spp: u32,

    /// Global ambient intensity, linear RGB, added to the lights' ambient.
    #[arg(long, value_name = "R,G,B", value_parser = settings::parse_color, default_value = "0,0,0")]
    pub ambient: Vec3,

    /// Color of rays that hit nothing, linear RGB.
    #[arg(long, value_name = "R,G,B", value_parser = settings::parse_color, default_value = "0,0,0")]
    pub background: Vec3,

    /// How base color texels are decoded: srgb (glTF's rule) or raw (value / 255).
    #[arg(long, value_enum, default_value_t = TextureDecodeArg::Srgb)]
    pub texture_decode: TextureDecodeArg,

    /// Write EXR as 16-bit half floats instead of 32-bit floats.
    #[arg(long)]
    pub half: bool,

    /// How PNG values are made: srgb (clamp, then the sRGB curve) or linear (round(clamp(I)·255)).
    #[arg(long, value_enum, default_value_t = PngTransform::Srgb)]
    pub png_transform: PngTransform,

    /// Worker threads (default: one per core). The image is the same for any number.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,

    /// Print nothing but errors: no progress bar, warnings or summary.
    #[arg(short, long)]
    pub quiet: bool,
}

pub fn run(args: &RenderArgs) -> anyhow::Result<ExitCode> {
    let outputs = settings::check_outputs(&args.outputs)?;
    let write_options = WriteOptions { half: args.half, png_transform: args.png_transform };
    crate::interrupt::install();
    if let Some(n) = args.threads {
        // Fails only when a pool already exists (never, in this process).
        let _ = rayon::ThreadPoolBuilder::new().num_threads(n as usize).build_global();
    }

    let start = Instant::now();
    let scene = strahl_scene::load(&args.scene.scene_file, &args.scene.load_options())?;
    let load_time = start.elapsed();
    if !args.quiet {
        for w in scene.warnings() {
            eprintln!("strahl: warning: {w}");
        }
    }
    let (width, height) = settings::image_size(args.width, args.height, scene.active_camera())?;
    settings::check_framebuffer(width, height, args.scene.max_memory())?;

    let start = Instant::now();
    let bvh = build_accel(&scene);
    let build_time = start.elapsed();

    let render_settings = RenderSettings {
        width,
        height,
        spp: args.spp,
        ambient: args.ambient,
        background: args.background,
        texture_decode: args.texture_decode.into(),
    };
    let progress = Progress::new(height as usize, args.quiet);
    let start = Instant::now();
    let (film, rays) = render(&scene, &bvh, &render_settings, &|done, _| progress.rows_done(done));
    let render_time = start.elapsed();
    progress.finish();

    let start = Instant::now();
    for out in &outputs {
        output::write(&film, out, &write_options)?;
    }
    let write_time = start.elapsed();

    if !args.quiet {
        let total_rays = (rays.camera + rays.shadow) as f64;
        let files: Vec<String> = outputs.iter().map(|o| o.path.display().to_string()).collect();
        eprintln!(
            "strahl: {width}×{height} at {} spp, {} triangles{}: load {:.2} s, BVH {:.2} s, render {:.2} s ({:.1} Mrays/s), write {:.2} s → {}",
            args.spp,
            scene.triangle_count(),
            instanced_note(&scene),
            load_time.as_secs_f64(),
            build_time.as_secs_f64(),
            render_time.as_secs_f64(),
            total_rays / render_time.as_secs_f64().max(1e-9) / 1e6,
            write_time.as_secs_f64(),
            files.join(", ")
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// " + 2 instanced meshes (871,414 triangles) drawn 10000 times" for the
/// summary line, or "" without instances.
fn instanced_note(scene: &strahl_scene::Scene) -> String {
    if scene.instances().is_empty() {
        return String::new();
    }
    format!(
        " + {} instanced mesh(es) ({} triangles) drawn {} times",
        scene.meshes().len(),
        scene.unique_instanced_triangle_count(),
        scene.instances().len()
    )
}
