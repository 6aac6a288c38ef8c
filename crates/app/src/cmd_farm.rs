//! `strahl farm slurm`: writes a Slurm job array that renders one frame or
//! one tile per task with this same binary (and, for tiles, a merge job that
//! runs after every tile succeeded); `--submit` hands it to `sbatch`,
//! `--wait` waits for it and names the tasks that failed. Scheduling is
//! Slurm's: strahl only writes scripts and runs Slurm's tools.
//!
//! Three steps: [`farm_plan::plan`] (the scripts, pure), [`write_scripts`],
//! then [`slurm_jobs::submit_plan`] and [`slurm_jobs::wait_plan`].
use std::path::Path;
use std::process::ExitCode;

use anyhow::Context;
use clap::ArgMatches;

use crate::cmd_render::RenderArgs;
use crate::farm_plan::{self, FarmPlan};
use crate::settings;
use crate::slurm_jobs;

#[derive(clap::Args, Debug)]
pub struct FarmArgs {
    #[command(subcommand)]
    pub scheduler: Scheduler,
}

#[derive(clap::Subcommand, Debug)]
pub enum Scheduler {
    /// Write a Slurm job array: one task per frame (--frames) or per tile
    /// (--tiles, plus a merge job); --submit runs sbatch.
    Slurm(SlurmArgs),
}

#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("split").args(["frames", "tiles"])))]
pub struct SlurmArgs {
    /// The render flags; `--frames A-B[:STEP]` makes one array task per
    /// frame, each `render --frame N`.
    #[command(flatten)]
    pub render: RenderArgs,

    /// One array task per band of N (each runs `render --tile K/N`), then a
    /// merge job into the output.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=settings::MAX_SIDE as i64))]
    pub tiles: Option<u32>,

    /// An option for sbatch, written as an #SBATCH line (e.g.
    /// --sbatch-arg=--partition=gpu); may be given more than once.
    #[arg(long = "sbatch-arg", value_name = "ARG", allow_hyphen_values = true)]
    pub sbatch_args: Vec<String>,

    /// At most K tasks of the array run at once (`--array=…%K`).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..))]
    pub max_parallel: Option<u32>,

    /// Submit the scripts with sbatch (the merge job depends on the array job).
    #[arg(long)]
    pub submit: bool,

    /// With --submit: wait until the jobs end; a failed task is an error that names its index.
    #[arg(long, requires = "submit")]
    pub wait: bool,
}

/// `slurm` is the command line's matches of `farm slurm` (main parses
/// once; they tell which render flags were given and how).
pub fn run(args: &FarmArgs, slurm: Option<&ArgMatches>) -> anyhow::Result<ExitCode> {
    match &args.scheduler {
        Scheduler::Slurm(args) => {
            let matches = slurm.context("farm slurm's command line matches are missing")?;
            run_slurm(args, matches)
        }
    }
}

fn run_slurm(args: &SlurmArgs, matches: &ArgMatches) -> anyhow::Result<ExitCode> {
    // The file system checks first (output directories), then the plan's own.
    settings::check_outputs(&args.render.outputs)?;
    let exe = std::env::current_exe().context("cannot find the strahl binary to run in the tasks")?;
    let cwd = std::env::current_dir().context("cannot read the current directory")?;
    let plan = farm_plan::plan(args, matches, &exe, &cwd)?;
    write_scripts(&plan)?;
    println!("{}", plan.array.path.display());
    if let Some(m) = &plan.merge {
        println!("{}", m.path.display());
    }
    let quiet = args.render.quiet;
    if !args.submit {
        if let (Some(hint), false) = (plan.submit_hint()?, quiet) {
            eprintln!("strahl: submit with: {hint}");
        }
        return Ok(ExitCode::SUCCESS);
    }

    let jobs = slurm_jobs::submit_plan(&plan, |job| println!("{job}"))?;
    if !quiet {
        let merge_note = jobs.merge.as_ref().map(|j| format!(", merge job {j} after it")).unwrap_or_default();
        eprintln!("strahl: submitted array job {}{merge_note}", jobs.array);
    }
    if !args.wait {
        return Ok(ExitCode::SUCCESS);
    }
    let tasks = slurm_jobs::wait_plan(&plan, &jobs)?;
    if !quiet {
        eprintln!("strahl: job {}: all {tasks} tasks succeeded", jobs.array);
    }
    Ok(ExitCode::SUCCESS)
}

/// The write step: every script of `plan`, array first.
fn write_scripts(plan: &FarmPlan) -> anyhow::Result<()> {
    write_script(&plan.array.path, &plan.array.text)?;
    if let Some(merge) = &plan.merge {
        write_script(&merge.path, &merge.text)?;
    }
    Ok(())
}

/// Writes an executable script through a temporary file and a rename, as
/// every output: a failed write (a full disk) leaves no partial script for
/// sbatch to run.
fn write_script(path: &Path, text: &str) -> anyhow::Result<()> {
    let temp = crate::interrupt::TempFile::beside(path);
    std::fs::write(temp.path(), text)
        .and_then(|()| {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                std::fs::set_permissions(temp.path(), std::fs::Permissions::from_mode(0o755))?;
            }
            temp.persist()
        })
        .with_context(|| format!("{}: cannot write the batch script", path.display()))?;
    Ok(())
}
