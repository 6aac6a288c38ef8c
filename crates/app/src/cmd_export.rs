//! `strahl export`: the scene as POV-Ray 3.7 or Mitsuba 3 sees it, mapped
//! for exactly the image `strahl render` makes with the same flags
//! (contract, section Export). The files are written to temporary names
//! and renamed into place, the main file last, so a failed or interrupted
//! export leaves no main file whose meshes or textures are missing.
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use strahl_export::{ExportError, ExportOptions, Target};

use crate::image_args::ImageArgs;
use crate::interrupt::TempFile;
use crate::scene_args::SceneArgs;
use crate::settings::{self, usage};

#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    #[command(flatten)]
    pub scene: SceneArgs,

    #[command(flatten)]
    pub image: ImageArgs,

    /// The renderer to write the scene for.
    #[arg(long = "to", value_enum)]
    pub to: TargetArg,

    /// The main file, DIR/NAME.pov (povray) or DIR/NAME.xml (mitsuba); meshes,
    /// textures (and NAME.ini) are written beside it as NAME.* and NAME_*.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: PathBuf,

    /// Refuse (exit 1, nothing written) when the target cannot express
    /// something of the scene, instead of approximating it with a warning.
    #[arg(long)]
    pub strict: bool,

    /// Print nothing but errors.
    #[arg(short, long)]
    pub quiet: bool,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetArg {
    Povray,
    Mitsuba,
}

impl From<TargetArg> for Target {
    fn from(t: TargetArg) -> Self {
        match t {
            TargetArg::Povray => Target::PovRay,
            TargetArg::Mitsuba => Target::Mitsuba,
        }
    }
}

pub fn run(args: &ExportArgs) -> anyhow::Result<ExitCode> {
    let target = Target::from(args.to);
    let out = &args.output;
    let ext = out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if ext.as_deref() != Some(target.extension()) {
        return Err(usage(format!(
            "{}: the output of --to {} must end in .{}",
            out.display(),
            format!("{:?}", args.to).to_ascii_lowercase(),
            target.extension()
        )));
    }
    let dir = settings::parent_dir(out).to_path_buf();
    if !dir.is_dir() {
        return Err(usage(format!("{}: the output directory {} does not exist", out.display(), dir.display())));
    }
    let name = out.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_owned();
    args.scene.check_animation(false)?;
    crate::interrupt::install();

    let scene = strahl_scene::load(&args.scene.scene_file, &args.scene.load_options())?;
    if !args.quiet {
        for w in scene.warnings() {
            eprintln!("strahl: warning: {w}");
        }
    }
    let options = ExportOptions {
        target,
        settings: args.image.render_settings(scene.active_camera())?,
        name,
        strict: args.strict,
    };
    let exported = match strahl_export::export(&scene, &options) {
        Ok(e) => e,
        Err(ExportError::Strict { warnings }) => {
            for w in &warnings {
                eprintln!("strahl: cannot express: {w}");
            }
            anyhow::bail!(
                "--strict: {} cannot express {} thing(s) of {} (listed above); nothing written",
                format!("{:?}", args.to).to_ascii_lowercase(),
                warnings.len(),
                args.scene.scene_file.display()
            );
        }
        Err(e) => return Err(e).with_context(|| format!("{}: cannot export", out.display())),
    };

    // Every file to its temporary name first, then the renames (main file last).
    let mut staged = Vec::with_capacity(exported.files.len());
    for file in &exported.files {
        let target_path = dir.join(&file.name);
        let temp = TempFile::beside(&target_path);
        std::fs::write(temp.path(), &file.bytes).with_context(|| format!("{}: cannot write", target_path.display()))?;
        staged.push((temp, target_path));
    }
    for (temp, target_path) in staged {
        temp.persist().with_context(|| format!("{}: cannot move the file into place", target_path.display()))?;
    }

    if !args.quiet {
        for w in &exported.warnings {
            eprintln!("strahl: warning: {w}");
        }
        let names: Vec<&str> = exported.files.iter().map(|f| f.name.as_str()).collect();
        eprintln!(
            "strahl: {}×{} at {} spp for {}: wrote {} in {}",
            options.settings.width,
            options.settings.height,
            options.settings.spp,
            format!("{:?}", args.to).to_ascii_lowercase(),
            names.join(", "),
            dir.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
