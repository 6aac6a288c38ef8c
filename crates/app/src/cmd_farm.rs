//! `strahl farm slurm`: writes a Slurm job array that renders one frame or
//! one tile per task with this same binary (and, for tiles, a merge job that
//! runs after every tile succeeded); `--submit` hands it to `sbatch`,
//! `--wait` waits for it and names the tasks that failed. Scheduling is
//! Slurm's: strahl only writes scripts and runs Slurm's tools.
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::parser::ValueSource;
use clap::{ArgAction, ArgMatches, Args, CommandFactory};

use crate::cmd_render::RenderArgs;
use crate::frames::{self, FrameRange};
use crate::output::OutputFormat;
use crate::settings::{self, usage};
use crate::slurm_jobs::{self, TaskEnd};
use crate::slurm_script::{JobHeader, TASK_ID, batch_script, path_text, shell_quote};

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

/// Render flags that farm sets per task or rewrites itself.
const PER_TASK: [&str; 4] = ["scene_file", "outputs", "tile", "frames"];

pub fn run(args: &FarmArgs) -> anyhow::Result<ExitCode> {
    match &args.scheduler {
        Scheduler::Slurm(slurm) => run_slurm(slurm),
    }
}

/// The two kinds of array.
enum Split {
    Frames(FrameRange),
    Tiles(u32),
}

fn run_slurm(args: &SlurmArgs) -> anyhow::Result<ExitCode> {
    let render = &args.render;
    let outputs = settings::check_outputs(&render.outputs)?;
    if render.tile.is_some() {
        return Err(usage("farm slurm sets --tile for each task itself: give --tiles N instead"));
    }
    let split = match (render.frames, args.tiles) {
        (Some(frames), None) => Split::Frames(frames),
        (None, Some(n)) => Split::Tiles(n),
        (None, None) => {
            return Err(usage("give --frames A-B[:STEP] (a task per frame) or --tiles N (a task per band)"));
        }
        (Some(_), Some(_)) => unreachable!("clap refuses --frames with --tiles"),
    };
    match &split {
        Split::Frames(frames) => {
            frames::check_markers(outputs.iter().map(|o| o.path.as_path()), frames.frames().len())?;
        }
        Split::Tiles(n) => {
            let [out] = outputs.as_slice() else {
                return Err(usage("farm slurm --tiles writes one image: give exactly one -o OUT.exr"));
            };
            if out.format != OutputFormat::Exr {
                return Err(usage(format!(
                    "{}: --tiles merges EXR bands, so the output must be .exr",
                    out.path.display()
                )));
            }
            if frames::has_frame_marker(&out.path) && render.scene.frame.is_none() {
                return Err(usage(format!(
                    "{}: a # run in the name needs --frame N (a tiled frame), or use --frames for a sequence",
                    out.path.display()
                )));
            }
            if let Some(h) = render.image.height.filter(|&h| *n > h) {
                return Err(usage(format!("--tiles {n}: the image is only {h} rows high")));
            }
        }
    }

    let exe = std::env::current_exe().context("cannot find the strahl binary to run in the tasks")?;
    let cwd = std::env::current_dir().context("cannot read the current directory")?;
    let matches = render_matches()?;
    let flags = passed_render_flags(&matches)?;
    let scene = cwd.join(&render.scene.scene_file);
    // A tiled frame (--tiles with --frame N): the frame number goes into
    // the names here, so that the bands and the merge agree on them.
    let first_output = match (&split, render.scene.frame) {
        (Split::Tiles(_), Some(n)) => frames::frame_path(&cwd.join(&outputs[0].path), n),
        _ => cwd.join(&outputs[0].path),
    };
    let out_dir = settings::parent_dir(&first_output).to_path_buf();
    let stem = job_stem(&first_output);
    let mut command = vec![shell_quote(path_text(&exe)?), "render".into(), shell_quote(path_text(&scene)?)];
    command.extend(flags);

    let header = |name: &str, array: Option<String>, log: &Path| -> anyhow::Result<JobHeader> {
        Ok(JobHeader {
            job_name: name.to_string(),
            array,
            max_parallel: args.max_parallel,
            log: path_text(log)?.to_string(),
            sbatch_args: args.sbatch_args.clone(),
            workdir: path_text(&cwd)?.to_string(),
        })
    };
    let array_script = out_dir.join(format!("{stem}.sbatch"));
    let array_log = out_dir.join(format!("{stem}-%A_%a.log"));
    let mut merge_script = None;
    match &split {
        Split::Frames(frames) => {
            for o in &outputs {
                command.extend(["-o".into(), shell_quote(path_text(&cwd.join(&o.path))?)]);
            }
            command.extend(["--frame".into(), TASK_ID.into()]);
            let about = format!(
                "Written by `strahl farm slurm`: one array task per frame ({}), each `strahl render --frame N`.\n\
                 Resubmit only some frames: sbatch --array=3,7 {}",
                array_indices(frames),
                shell_quote(path_text(&array_script)?)
            );
            let text = batch_script(
                &header(&format!("strahl-{stem}"), Some(array_indices(frames)), &array_log)?,
                &about,
                &[command.join(" ")],
            );
            write_script(&array_script, &text)?;
        }
        Split::Tiles(n) => {
            let band = |k: &str| out_dir.join(format!("{stem}.tile-{k}-of-{n}.exr"));
            let (before, after) = {
                let pattern = path_text(&band("@"))?.to_string();
                let (b, a) = pattern.split_once('@').expect("the pattern holds @");
                (b.to_string(), a.to_string())
            };
            command.extend(["-o".into(), format!("{}{TASK_ID}{}", shell_quote(&before), shell_quote(&after))]);
            command.extend(["--tile".into(), format!("{TASK_ID}/{n}")]);
            let about = format!(
                "Written by `strahl farm slurm`: one array task per tile (0-{}), each `strahl render --tile K/{n}`;\n\
                 {} merges them. Resubmit only some tiles: sbatch --array=3,7 {}",
                n - 1,
                file_name(&out_dir.join(format!("{stem}.merge.sbatch"))),
                shell_quote(path_text(&array_script)?)
            );
            let text = batch_script(
                &header(&format!("strahl-{stem}"), Some(format!("0-{}", n - 1)), &array_log)?,
                &about,
                &[command.join(" ")],
            );
            write_script(&array_script, &text)?;

            let bands: Vec<String> =
                (0..*n).map(|k| path_text(&band(&k.to_string())).map(shell_quote)).collect::<anyhow::Result<_>>()?;
            let merge = format!(
                "{} merge {} -o {}",
                shell_quote(path_text(&exe)?),
                bands.join(" "),
                shell_quote(path_text(&first_output)?)
            );
            let remove = format!("rm -f -- {}", bands.join(" "));
            let script = out_dir.join(format!("{stem}.merge.sbatch"));
            let about = "Written by `strahl farm slurm`: joins the tiles into the image once every tile succeeded,\n\
                         then removes the tiles. Submit it after the array job: sbatch --dependency=afterok:JOBID THIS";
            let merge_log = out_dir.join(format!("{stem}-merge-%j.log"));
            let text =
                batch_script(&header(&format!("strahl-{stem}-merge"), None, &merge_log)?, about, &[merge, remove]);
            write_script(&script, &text)?;
            merge_script = Some(script);
        }
    }
    println!("{}", array_script.display());
    if let Some(m) = &merge_script {
        println!("{}", m.display());
    }
    if !args.submit {
        if merge_script.is_some() && !render.quiet {
            eprintln!(
                "strahl: submit with: jid=$(sbatch --parsable {}) && sbatch --dependency=afterok:$jid --kill-on-invalid-dep=yes {}",
                shell_quote(path_text(&array_script)?),
                shell_quote(path_text(merge_script.as_deref().expect("tiles"))?)
            );
        }
        return Ok(ExitCode::SUCCESS);
    }

    let array_job = slurm_jobs::submit(&array_script, &[])?;
    println!("{array_job}");
    let merge_job = match &merge_script {
        Some(script) => {
            let dependency = vec![format!("--dependency=afterok:{array_job}"), "--kill-on-invalid-dep=yes".into()];
            let job = slurm_jobs::submit(script, &dependency)?;
            println!("{job}");
            Some(job)
        }
        None => None,
    };
    if !render.quiet {
        let merge_note = merge_job.as_ref().map(|j| format!(", merge job {j} after it")).unwrap_or_default();
        eprintln!("strahl: submitted array job {array_job}{merge_note}");
    }
    if !args.wait {
        return Ok(ExitCode::SUCCESS);
    }

    let tasks = slurm_jobs::wait(&array_job)?;
    let failed: Vec<&TaskEnd> = tasks.iter().filter(|t| !t.succeeded()).collect();
    if !failed.is_empty() {
        if let Some(j) = &merge_job {
            slurm_jobs::cancel(j);
        }
        let indices: Vec<String> = failed.iter().map(|t| t.index.map_or("?".into(), |i| i.to_string())).collect();
        let how: Vec<String> = failed
            .iter()
            .map(|t| format!("{} {} (exit {})", t.index.map_or("?".into(), |i| i.to_string()), t.state, t.exit_code))
            .collect();
        bail!(
            "job {array_job}: {} of {} tasks failed: {}; logs {}; resubmit only those: sbatch --array={} {}",
            failed.len(),
            tasks.len(),
            how.join(", "),
            out_dir.join(format!("{stem}-{array_job}_N.log")).display(),
            indices.join(","),
            shell_quote(path_text(&array_script)?)
        );
    }
    if let Some(j) = &merge_job {
        let ends = slurm_jobs::wait(j)?;
        if let Some(t) = ends.iter().find(|t| !t.succeeded()) {
            bail!(
                "merge job {j}: {} (exit {}); log {}",
                t.state,
                t.exit_code,
                out_dir.join(format!("{stem}-merge-{j}.log")).display()
            );
        }
    }
    if !render.quiet {
        eprintln!("strahl: job {array_job}: all {} tasks succeeded", tasks.len());
    }
    Ok(ExitCode::SUCCESS)
}

/// The parsed command line again, as clap's matches of `farm slurm`, to
/// see which render flags were given and how (clap keeps the raw words).
fn render_matches() -> anyhow::Result<ArgMatches> {
    let all = crate::Cli::command().try_get_matches_from(std::env::args_os())?;
    let slurm = all
        .subcommand_matches("farm")
        .and_then(|farm| farm.subcommand_matches("slurm"))
        .context("farm slurm's command line could not be read again")?;
    Ok(slurm.clone())
}

/// Every render flag given on the command line, except those farm sets per
/// task, as shell words: the same definitions as `strahl render`'s, so a new
/// render flag passes through without a change here.
fn passed_render_flags(matches: &ArgMatches) -> anyhow::Result<Vec<String>> {
    let render = RenderArgs::augment_args(clap::Command::new("render"));
    let mut words = Vec::new();
    for arg in render.get_arguments() {
        let id = arg.get_id().as_str();
        if PER_TASK.contains(&id) || arg.is_positional() || matches.value_source(id) != Some(ValueSource::CommandLine) {
            continue;
        }
        let name = match (arg.get_long(), arg.get_short()) {
            (Some(long), _) => format!("--{long}"),
            (None, Some(short)) => format!("-{short}"),
            (None, None) => continue,
        };
        match arg.get_action() {
            ArgAction::SetTrue => words.push(name),
            ArgAction::Count => words.extend(std::iter::repeat_n(name, matches.get_count(id) as usize)),
            action if action.takes_values() => {
                for occurrence in matches.get_raw_occurrences(id).into_iter().flatten() {
                    for value in occurrence {
                        let text =
                            value.to_str().ok_or_else(|| usage(format!("{name}: the value {value:?} is not UTF-8")))?;
                        words.push(shell_quote(&name));
                        words.push(shell_quote(text));
                    }
                }
            }
            _ => {}
        }
    }
    Ok(words)
}

/// Slurm's `--array` indices of a frame range: "A-B" or "A-B:STEP".
fn array_indices(frames: &FrameRange) -> String {
    if frames.step == 1 {
        format!("{}-{}", frames.first, frames.last)
    } else {
        format!("{}-{}:{}", frames.first, frames.last, frames.step)
    }
}

/// The output's name without extension and `#` runs: "shot_####.exr" →
/// "shot", used for the scripts, logs and job name.
fn job_stem(output: &Path) -> String {
    let stem = output.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let stem = stem.replace('#', "");
    let stem = stem.trim_matches(|c: char| "_-. ".contains(c));
    if stem.is_empty() { "strahl".to_string() } else { stem.to_string() }
}

fn file_name(path: &Path) -> String {
    path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}

/// Writes an executable script (it is small and rewritten whole, so no
/// temporary file is needed: a failed write is reported, and sbatch is
/// never run on it).
fn write_script(path: &PathBuf, text: &str) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("{}: cannot write the batch script", path.display()))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems() {
        assert_eq!(job_stem(Path::new("/a/shot_####.exr")), "shot");
        assert_eq!(job_stem(Path::new("poster.exr")), "poster");
        assert_eq!(job_stem(Path::new("####.png")), "strahl");
    }
}
