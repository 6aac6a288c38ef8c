//! `strahl render`: flags → checked jobs (one per frame) → load → BVH →
//! render → write; the BVH is kept from frame to frame while the geometry
//! does not move.
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use glam::Vec3;
use strahl_accel::SceneBvh;
use strahl_shade::{build_accel, placements, render_rows};

use crate::frames::{self, FrameRange};
use crate::image_args::ImageArgs;
use crate::output::{self, ExrHeader, Output, PngTransform};
use crate::progress::Progress;
use crate::scene_args::{self, SceneArgs};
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

    /// Render frames A to B (every STEP-th), reading the file once; a run of
    /// # in each output name becomes the frame number (shot_####.exr).
    #[arg(long, value_name = "A-B[:STEP]", value_parser = frames::parse_frame_range, conflicts_with_all = ["frame", "time"])]
    pub frames: Option<FrameRange>,

    /// Skip a frame (or the image) whose output files all exist already.
    #[arg(long)]
    pub skip_existing: bool,
}

/// One image to render: the frame (with `--frame`/`--frames`), its time and
/// its output files (`#` runs replaced).
struct Job {
    frame: Option<u32>,
    time: Option<f32>,
    outputs: Vec<Output>,
}

/// The jobs the flags ask for, every output checked, in frame order.
fn plan(args: &RenderArgs) -> anyhow::Result<Vec<Job>> {
    args.scene.check_animation(args.frames.is_some())?;
    let frames = match (args.frames, args.scene.frame) {
        (Some(range), _) => Some(range.frames()),
        (None, Some(n)) => Some(vec![n]),
        (None, None) => None,
    };
    let Some(frames) = frames else {
        let outputs = settings::check_outputs(&args.outputs)?;
        return Ok(vec![Job { frame: None, time: args.scene.time, outputs }]);
    };
    if frames.len() > 1
        && let Some(plain) = args.outputs.iter().find(|p| !frames::has_frame_marker(p))
    {
        return Err(settings::usage(format!(
            "{}: {} frames need a run of # in the output name for the frame number (e.g. shot_####.exr)",
            plain.display(),
            frames.len()
        )));
    }
    let mut seen = std::collections::HashMap::new();
    let mut jobs = Vec::with_capacity(frames.len());
    for n in frames {
        let paths: Vec<PathBuf> = args.outputs.iter().map(|p| frames::frame_path(p, n)).collect();
        let outputs = settings::check_outputs(&paths)?;
        for o in &outputs {
            if let Some(other) = seen.insert(o.path.clone(), n) {
                return Err(settings::usage(format!(
                    "{}: frames {other} and {n} would both be written to this file",
                    o.path.display()
                )));
            }
        }
        jobs.push(Job { frame: Some(n), time: Some(scene_args::frame_time(n, args.scene.fps)), outputs });
    }
    Ok(jobs)
}

fn all_exist(job: &Job) -> bool {
    job.outputs.iter().all(|o| o.path.is_file())
}

pub fn run(args: &RenderArgs) -> anyhow::Result<ExitCode> {
    let jobs = plan(args)?;
    if let Some(t) = args.tile {
        for job in &jobs {
            tile::check_outputs(t, &job.outputs)?;
        }
    }
    let write_options = WriteOptions { half: args.half, png_transform: args.png_transform };
    crate::interrupt::install();
    if let Some(n) = args.threads {
        // Fails only when a pool already exists (never, in this process).
        let _ = rayon::ThreadPoolBuilder::new().num_threads(n as usize).build_global();
    }
    if args.skip_existing && jobs.iter().all(all_exist) {
        if !args.quiet {
            eprintln!(
                "strahl: every output of the {} image(s) exists already (--skip-existing); nothing to render",
                jobs.len()
            );
        }
        return Ok(ExitCode::SUCCESS);
    }

    // The file is read once, however many frames are rendered.
    let file = strahl_scene::SceneFile::read(&args.scene.scene_file)?;
    let mut options = args.scene.load_options();
    let mut warned = std::collections::HashSet::new();
    // The BVH of the last frame, kept while the geometry does not move;
    // when only instances move, only its top level is rebuilt.
    let mut cached: Option<(Geometry, SceneBvh)> = None;
    let several = jobs.len() > 1;
    for job in &jobs {
        if args.skip_existing && all_exist(job) {
            if !args.quiet {
                eprintln!("strahl: {}: exists, skipped (--skip-existing)", job.outputs[0].path.display());
            }
            continue;
        }
        options.time = job.time;
        let start = Instant::now();
        let scene = file.load(&options)?;
        let load_time = start.elapsed();
        if !args.quiet {
            for w in scene.warnings() {
                if warned.insert(w.clone()) {
                    eprintln!("strahl: warning: {w}");
                }
            }
        }
        let render_settings = args.image.render_settings(scene.active_camera())?;
        let (width, height) = (render_settings.width, render_settings.height);
        settings::check_framebuffer(width, height, rayon::current_num_threads(), args.scene.max_memory())?;
        let rows = args.tile.map(|t| t.try_rows(height)).transpose()?;

        let start = Instant::now();
        let geometry = if several { Geometry::of(&scene) } else { Geometry::default() };
        let reuse = several && cached.as_ref().is_some_and(|(g, _)| g.positions == geometry.positions);
        let mut bvh_note = "";
        match cached.as_mut() {
            Some((g, bvh)) if reuse => {
                if g.placements == geometry.placements {
                    bvh_note = " (reused: geometry unchanged)";
                } else {
                    bvh.place_instances(&geometry.placements);
                    bvh_note = " (top level only: instances moved)";
                }
                *g = geometry;
            }
            // Triangles of MASK/BLEND materials flagged for the any-hit path.
            _ => cached = Some((geometry, build_accel(&scene))),
        }
        let Some((_, bvh)) = cached.as_ref() else { unreachable!("set above") };
        let build_time = start.elapsed();

        let exr_header = ExrHeader {
            band: rows.clone().map(|r| strahl_image::ExrBand { display_height: height, first_row: r.start }),
            text_attributes: vec![(SETTINGS_ATTRIBUTE.to_string(), settings_record(args, width, height, job.time))],
        };
        let rows = rows.unwrap_or(0..height);
        let progress = Progress::new(rows.len(), args.quiet);
        let start = Instant::now();
        let (film, rays) = render_rows(&scene, bvh, &render_settings, rows, &|done, _| progress.rows_done(done));
        let render_time = start.elapsed();
        progress.finish();

        let start = Instant::now();
        for out in &job.outputs {
            output::write(&film, out, &write_options, &exr_header)?;
        }
        let write_time = start.elapsed();

        if !args.quiet {
            let total_rays = (rays.camera + rays.shadow) as f64;
            let files: Vec<String> = job.outputs.iter().map(|o| o.path.display().to_string()).collect();
            let frame = job.frame.map_or(String::new(), |n| format!("frame {n}: "));
            eprintln!(
                "strahl: {frame}{width}×{height} at {} spp, {} triangles{}: load {:.2} s, BVH {:.2} s{bvh_note}, render {:.2} s ({:.1} Mrays/s), write {:.2} s → {}",
                render_settings.spp,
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
    }
    Ok(ExitCode::SUCCESS)
}

/// What decides whether a frame's BVH can be kept: the baked and the
/// instanced meshes' positions, and (top level only) the placements.
#[derive(Default)]
struct Geometry {
    positions: (Vec<[Vec3; 3]>, Vec<Vec<[Vec3; 3]>>),
    placements: Vec<strahl_accel::Placement>,
}

impl Geometry {
    fn of(scene: &strahl_scene::Scene) -> Geometry {
        Geometry {
            positions: (scene.positions().to_vec(), scene.meshes().iter().map(|m| m.positions.clone()).collect()),
            placements: placements(scene),
        }
    }
}

/// " + 2 instanced meshes (871414 triangles) drawn 10000 times" for the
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
