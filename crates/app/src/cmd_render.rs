//! `strahl render`: flags → checked jobs (one per frame) → load → a
//! checked request → the prepared scene (its BVH kept from frame to frame
//! while the geometry does not move) → render → write.
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use strahl_shade::{Pass, Prepared, RenderRequest, Reuse, SETTINGS_ATTRIBUTE, render, settings_record};

use crate::frame_claim::{self, Claim};
use crate::frames::{self, FrameRange};
use crate::image_args::ImageArgs;
use crate::output::{self, ExrHeader, Output, OutputFormat};
use crate::progress::Progress;
use crate::scene_args::{self, SceneArgs};
use crate::settings::{self, WriteOptions};
use crate::tile::{self, Tile};
use strahl_image::PngTransform;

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

    /// Also write these passes into every EXR output, as LAYER.CHANNEL
    /// channels beside R, G, B, A: comma-separated names from ambient,
    /// diffuse, specular, emission, shadowed, lights, normal, depth,
    /// position, uv, or all. PNG outputs get the beauty only.
    #[arg(long, value_name = "LIST", value_parser = parse_aov)]
    pub aov: Option<AovList>,

    /// Write EXR as 16-bit half floats instead of 32-bit floats (passes too).
    #[arg(long)]
    pub half: bool,

    /// How PNG values are made: srgb (clamp, then the sRGB curve) or linear (round(clamp(I)·255)).
    #[arg(long, default_value_t = PngTransform::Srgb, value_parser = png_transform_words())]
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

/// The passes of `--aov`, in layer order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AovList(pub Vec<Pass>);

fn parse_aov(s: &str) -> Result<AovList, String> {
    Pass::try_parse_list(s).map(AovList)
}

impl RenderArgs {
    /// The passes asked for (none without `--aov`).
    pub fn passes(&self) -> &[Pass] {
        self.aov.as_ref().map_or(&[], |a| &a.0)
    }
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
    frames::check_markers(args.outputs.iter().map(PathBuf::as_path), frames.len())?;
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
    if args.aov.is_some()
        && let Some(job) = jobs.first()
        && job.outputs.iter().all(|o| o.format != OutputFormat::Exr)
    {
        return Err(settings::usage(format!(
            "--aov: the passes are written into EXR outputs, and {} is not one (PNG gets the beauty only)",
            job.outputs[0].path.display()
        )));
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

    // The file is read and parsed, and its images decoded, once, however
    // many frames are rendered.
    let file = strahl_scene::SceneFile::read(&args.scene.scene_file)?;
    let mut options = args.scene.load_options();
    options.texcoord0 = args.passes().contains(&Pass::Uv);
    let mut warned = std::collections::HashSet::new();
    // The last frame's scene and BVH, for the next frame to reuse.
    let mut prepared: Option<Prepared> = None;
    let cancel = AtomicBool::new(false); // Ctrl-C ends the process instead
    for job in &jobs {
        // With --skip-existing the frame is claimed first (see frame_claim):
        // never rendered by two workers at once. Held until its outputs are
        // in place.
        let claim = if args.skip_existing {
            let first = &job.outputs[0].path;
            let skipped = |why: &str| {
                if !args.quiet {
                    eprintln!("strahl: {}: {why}, skipped (--skip-existing)", first.display());
                }
            };
            if all_exist(job) {
                skipped("exists");
                continue;
            }
            match frame_claim::claim(first)? {
                // Checked again under the lock: another worker may have
                // finished it since.
                Claim::Held(held) if all_exist(job) => {
                    drop(held);
                    skipped("exists");
                    continue;
                }
                Claim::Held(held) => Some(held),
                Claim::Busy => {
                    skipped("being rendered by another worker");
                    continue;
                }
                Claim::Unsupported(e) => {
                    if !args.quiet && warned.insert(format!("lock: {e}")) {
                        eprintln!(
                            "strahl: warning: {}: cannot lock ({e}); frames are rendered without a claim, as without --skip-existing",
                            frame_claim::lock_path(first).display()
                        );
                    }
                    None
                }
            }
        } else {
            None
        };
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
        let threads = rayon::current_num_threads();
        let render_options = args.image.render_options(args.tile, args.passes(), threads, args.scene.max_memory());
        let request = RenderRequest::new(&scene, &render_options).map_err(|e| settings::usage(e.to_string()))?;
        let settings = request.settings();
        let (width, height) = (settings.width, settings.height);

        let start = Instant::now();
        let bvh_note = match prepared.as_mut() {
            Some(p) => match p.next_frame(scene) {
                Reuse::Kept => " (reused: geometry unchanged)",
                Reuse::TopLevel => " (top level only: instances moved)",
                Reuse::Rebuilt => "",
            },
            None => {
                prepared = Some(Prepared::new(scene));
                ""
            }
        };
        let Some(prepared) = prepared.as_ref() else { unreachable!("set above") };
        let build_time = start.elapsed();

        let rows = request.rows();
        let exr_header = ExrHeader {
            band: args.tile.map(|_| strahl_image::ExrBand { display_height: height, first_row: rows.start }),
            text_attributes: vec![(
                SETTINGS_ATTRIBUTE.to_string(),
                settings_record(&args.scene.scene_file, &options, &request, args.half),
            )],
        };
        let progress = Progress::new(rows.len(), args.quiet);
        let start = Instant::now();
        let rendered = render(prepared, &request, &|done, _| progress.rows_done(done), &cancel)?;
        let (film, rays) = (rendered.film, rendered.rays);
        let render_time = start.elapsed();
        progress.finish();

        let start = Instant::now();
        for out in &job.outputs {
            output::write(&film, out, &write_options, &exr_header)?;
        }
        // The outputs are in place: now the lock file may go (frame_claim).
        drop(claim);
        let write_time = start.elapsed();
        let scene = prepared.scene();

        if !args.quiet {
            let total_rays = (rays.camera + rays.shadow) as f64;
            let files: Vec<String> = job.outputs.iter().map(|o| o.path.display().to_string()).collect();
            let frame = job.frame.map_or(String::new(), |n| format!("frame {n}: "));
            eprintln!(
                "strahl: {frame}{width}×{height} at {} spp, {} triangles{}: load {:.2} s, BVH {:.2} s{bvh_note}, render {:.2} s ({:.1} Mrays/s), write {:.2} s → {}",
                settings.spp,
                scene.triangle_count(),
                instanced_note(scene),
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

/// `--png-transform`'s words (strahl-image's), each with its help line.
fn png_transform_words() -> impl clap::builder::TypedValueParser<Value = PngTransform> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    let help = |t: PngTransform| match t {
        PngTransform::Srgb => "Clamp to [0, 1], then the sRGB transfer function",
        PngTransform::Linear => "round(clamp(I) · 255), the original raytracer's plain conversion",
    };
    PossibleValuesParser::new(PngTransform::CHOICES.iter().map(|&(name, t)| PossibleValue::new(name).help(help(t))))
        .try_map(|s| s.parse::<PngTransform>())
}
