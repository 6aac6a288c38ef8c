//! `strahl render`: flags → checked job → load → BVH → render → write.
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use strahl_accel::Bvh;
use strahl_shade::render_rows;

use crate::image_args::ImageArgs;
use crate::output::{self, ExrHeader, PngTransform};
use crate::progress::Progress;
use crate::scene_args::SceneArgs;
use crate::settings::{self, WriteOptions};
use crate::settings_record::{SETTINGS_ATTRIBUTE, settings_record};
use crate::tile::{self, Tile};

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,

    /// Output image; .exr (linear RGBA float) or .png (8-bit RGB). May be
    /// given more than once.
    #[arg(short = 'o', long = "output", value_name = "FILE", required = true)]
    pub outputs: Vec<PathBuf>,

    #[command(flatten)]
    pub image: ImageArgs,

    /// Render only band K of N equal bands of rows (0 ≤ K < N), as an EXR
    /// whose data window is the band; `strahl merge` joins the bands.
    #[arg(long, value_name = "K/N", value_parser = crate::tile::parse_tile)]
    pub tile: Option<Tile>,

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
    if let Some(t) = args.tile {
        tile::check_outputs(t, &outputs)?;
    }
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
        for w in &scene.warnings {
            eprintln!("strahl: warning: {w}");
        }
    }
    let render_settings = args.image.render_settings(scene.active_camera())?;
    let (width, height) = (render_settings.width, render_settings.height);
    settings::check_framebuffer(width, height, args.scene.max_memory())?;
    let rows = args.tile.map(|t| t.try_rows(height)).transpose()?;

    let start = Instant::now();
    let bvh = Bvh::build(&scene.positions);
    let build_time = start.elapsed();

    let exr_header = ExrHeader {
        band: rows.clone().map(|r| strahl_image::ExrBand { display_height: height, first_row: r.start }),
        text_attributes: vec![(SETTINGS_ATTRIBUTE.to_string(), settings_record(args, width, height))],
    };
    let rows = rows.unwrap_or(0..height);
    let progress = Progress::new(rows.len(), args.quiet);
    let start = Instant::now();
    let (film, rays) = render_rows(&scene, &bvh, &render_settings, rows, &|done, _| progress.rows_done(done));
    let render_time = start.elapsed();
    progress.finish();

    let start = Instant::now();
    for out in &outputs {
        output::write(&film, out, &write_options, &exr_header)?;
    }
    let write_time = start.elapsed();

    if !args.quiet {
        let total_rays = (rays.camera + rays.shadow) as f64;
        let files: Vec<String> = outputs.iter().map(|o| o.path.display().to_string()).collect();
        eprintln!(
            "strahl: {width}×{height} at {} spp, {} triangles: load {:.2} s, BVH {:.2} s, render {:.2} s ({:.1} Mrays/s), write {:.2} s → {}",
            render_settings.spp,
            scene.triangle_count(),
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
