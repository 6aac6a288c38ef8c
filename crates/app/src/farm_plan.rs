//! What `strahl farm slurm` writes, as a value: the scripts' paths and
//! texts and how the merge job depends on the array job. [`plan`] reads no
//! file and runs nothing, so every script can be checked without Slurm;
//! writing is `cmd_farm`'s step, submitting and waiting `slurm_jobs`'.
use std::path::{Path, PathBuf};

use clap::parser::ValueSource;
use clap::{ArgAction, ArgMatches, Args};

use crate::cmd_farm::SlurmArgs;
use crate::cmd_render::RenderArgs;
use crate::frames::{self, FrameRange};
use crate::settings::{self, usage};
use crate::slurm_script::{JobHeader, TASK_ID, batch_script, path_text, shell_quote};

/// Render flags that farm sets per task or rewrites itself.
const PER_TASK: [&str; 4] = ["scene_file", "outputs", "tile", "frames"];

/// One batch script to write.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Script {
    pub path: PathBuf,
    pub text: String,
}

/// The scripts of one `farm slurm` call.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FarmPlan {
    /// The job array: one task per frame or per tile.
    pub array: Script,
    /// Tiles only: joins the bands; submitted with [`merge_dependency`] on
    /// the array job, so it runs only once every tile succeeded.
    pub merge: Option<Script>,
    /// Where the scripts and logs go, and the name they share (logs are
    /// `{stem}-JOB_N.log` and `{stem}-merge-JOB.log`).
    pub out_dir: PathBuf,
    pub stem: String,
}

/// sbatch's options for the merge job once the array job is `array_job`:
/// after every task succeeded, and dropped (not left pending) if one failed.
pub fn merge_dependency(array_job: &str) -> Vec<String> {
    vec![format!("--dependency=afterok:{array_job}"), "--kill-on-invalid-dep=yes".into()]
}

impl FarmPlan {
    /// The shell line that submits both scripts by hand (tiles only).
    pub fn submit_hint(&self) -> anyhow::Result<Option<String>> {
        let Some(merge) = &self.merge else { return Ok(None) };
        Ok(Some(format!(
            "jid=$(sbatch --parsable {}) && sbatch --dependency=afterok:$jid --kill-on-invalid-dep=yes {}",
            shell_quote(path_text(&self.array.path)?),
            shell_quote(path_text(&merge.path)?)
        )))
    }
}

/// The two kinds of array.
enum Split {
    Frames(FrameRange),
    Tiles(u32),
}

/// The scripts for `args`, whose command line `matches` is (farm slurm's
/// own matches: they tell which render flags were given), to run `exe` in
/// `cwd`. The outputs must have passed `settings::check_outputs` (which
/// reads the file system); every other check is here, as usage errors.
pub fn plan(args: &SlurmArgs, matches: &ArgMatches, exe: &Path, cwd: &Path) -> anyhow::Result<FarmPlan> {
    let render = &args.render;
    let outputs = &render.outputs;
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
            frames::check_markers(outputs.iter().map(PathBuf::as_path), frames.frames().len())?;
        }
        Split::Tiles(n) => {
            let [out] = outputs.as_slice() else {
                return Err(usage("farm slurm --tiles writes one image: give exactly one -o OUT.exr"));
            };
            if !is_exr(out) {
                return Err(usage(format!("{}: --tiles merges EXR bands, so the output must be .exr", out.display())));
            }
            if frames::has_frame_marker(out) && render.scene.frame.is_none() {
                return Err(usage(format!(
                    "{}: a # run in the name needs --frame N (a tiled frame), or use --frames for a sequence",
                    out.display()
                )));
            }
            if let Some(h) = render.image.height.filter(|&h| *n > h) {
                return Err(usage(format!("--tiles {n}: the image is only {h} rows high")));
            }
        }
    }

    let flags = passed_render_flags(matches)?;
    let scene = cwd.join(&render.scene.scene_file);
    // A tiled frame (--tiles with --frame N): the frame number goes into
    // the names here, so that the bands and the merge agree on them.
    let first_output = match (&split, render.scene.frame) {
        (Split::Tiles(_), Some(n)) => frames::frame_path(&cwd.join(&outputs[0]), n),
        _ => cwd.join(&outputs[0]),
    };
    let out_dir = settings::parent_dir(&first_output).to_path_buf();
    let stem = job_stem(&first_output);
    let mut command = vec![shell_quote(path_text(exe)?), "render".into(), shell_quote(path_text(&scene)?)];
    command.extend(flags);

    let header = |name: &str, array: Option<String>, log: &Path| -> anyhow::Result<JobHeader> {
        Ok(JobHeader {
            job_name: name.to_string(),
            array,
            max_parallel: args.max_parallel,
            log: path_text(log)?.to_string(),
            sbatch_args: args.sbatch_args.clone(),
            workdir: path_text(cwd)?.to_string(),
        })
    };
    let array_path = out_dir.join(format!("{stem}.sbatch"));
    let array_log = out_dir.join(format!("{stem}-%A_%a.log"));
    let (array, merge) = match &split {
        Split::Frames(frames) => {
            for o in outputs {
                command.extend(["-o".into(), shell_quote(path_text(&cwd.join(o))?)]);
            }
            command.extend(["--frame".into(), TASK_ID.into()]);
            let about = format!(
                "Written by `strahl farm slurm`: one array task per frame ({}), each `strahl render --frame N`.\n\
                 Resubmit only some frames: sbatch --array=3,7 {}",
                array_indices(frames),
                shell_quote(path_text(&array_path)?)
            );
            let text = batch_script(
                &header(&format!("strahl-{stem}"), Some(array_indices(frames)), &array_log)?,
                &about,
                &[command.join(" ")],
            );
            (Script { path: array_path, text }, None)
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
            let merge_path = out_dir.join(format!("{stem}.merge.sbatch"));
            let about = format!(
                "Written by `strahl farm slurm`: one array task per tile (0-{}), each `strahl render --tile K/{n}`;\n\
                 {} merges them. Resubmit only some tiles: sbatch --array=3,7 {}",
                n - 1,
                file_name(&merge_path),
                shell_quote(path_text(&array_path)?)
            );
            let text = batch_script(
                &header(&format!("strahl-{stem}"), Some(format!("0-{}", n - 1)), &array_log)?,
                &about,
                &[command.join(" ")],
            );
            let array = Script { path: array_path, text };

            let bands: Vec<String> =
                (0..*n).map(|k| path_text(&band(&k.to_string())).map(shell_quote)).collect::<anyhow::Result<_>>()?;
            let merge = format!(
                "{} merge {} -o {}",
                shell_quote(path_text(exe)?),
                bands.join(" "),
                shell_quote(path_text(&first_output)?)
            );
            let remove = format!("rm -f -- {}", bands.join(" "));
            let about = "Written by `strahl farm slurm`: joins the tiles into the image once every tile succeeded,\n\
                         then removes the tiles. Submit it after the array job: sbatch --dependency=afterok:JOBID THIS";
            let merge_log = out_dir.join(format!("{stem}-merge-%j.log"));
            let text =
                batch_script(&header(&format!("strahl-{stem}-merge"), None, &merge_log)?, about, &[merge, remove]);
            (array, Some(Script { path: merge_path, text }))
        }
    };
    Ok(FarmPlan { array, merge, out_dir, stem })
}

/// As `settings::check_outputs` tells the formats apart.
fn is_exr(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("exr"))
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

#[cfg(test)]
mod tests {
    use clap::{CommandFactory, FromArgMatches};

    use super::*;
    use crate::cmd_farm::Scheduler;
    use crate::{Cli, Command};

    const EXE: &str = "/opt/strahl/bin/strahl";

    /// `strahl farm slurm WORDS…` parsed as main parses it, planned in `cwd`.
    fn plan_of(cwd: &str, words: &[&str]) -> anyhow::Result<FarmPlan> {
        let argv: Vec<&str> = ["strahl", "farm", "slurm"].into_iter().chain(words.iter().copied()).collect();
        let matches = Cli::command().try_get_matches_from(argv)?;
        let cli = Cli::from_arg_matches(&matches)?;
        let Command::Farm(farm) = cli.command else { panic!("not farm") };
        let Scheduler::Slurm(args) = farm.scheduler;
        let slurm = matches.subcommand_matches("farm").and_then(|f| f.subcommand_matches("slurm")).unwrap();
        plan(&args, slurm, Path::new(EXE), Path::new(cwd))
    }

    fn lines(text: &str) -> Vec<&str> {
        text.lines().collect()
    }

    /// The script's one command line (after `exec `), split at blanks.
    fn command_words(script: &Script) -> Vec<String> {
        let line = script.text.lines().find_map(|l| l.strip_prefix("exec ")).expect("an exec line");
        line.split(' ').map(str::to_string).collect()
    }

    #[test]
    fn frames_make_one_task_per_frame_and_no_merge() {
        let plan = plan_of("/w", &["s.gltf", "-o", "shot_##.exr", "--frames", "3-11:4", "--width", "16"]).unwrap();
        assert_eq!(plan.array.path, Path::new("/w/shot.sbatch"));
        assert!(plan.merge.is_none());
        assert_eq!(plan.submit_hint().unwrap(), None);
        let text = lines(&plan.array.text);
        assert!(text.contains(&"#SBATCH --array=3-11:4"), "{text:?}");
        assert!(text.contains(&"#SBATCH --job-name=strahl-shot"), "{text:?}");
        assert!(text.contains(&"#SBATCH --output=/w/shot-%A_%a.log"), "{text:?}");
        assert!(text.contains(&"cd -- /w"), "{text:?}");
        // --frames becomes the task's --frame; the output is absolute.
        let words = command_words(&plan.array);
        assert_eq!(&words[..3], [EXE, "render", "/w/s.gltf"]);
        let tail: Vec<&str> = words[3..].iter().map(String::as_str).collect();
        assert_eq!(tail, ["--width", "16", "-o", "'/w/shot_##.exr'", "--frame", TASK_ID]);
    }

    #[test]
    fn tiles_make_bands_and_a_merge_after_every_band() {
        let plan = plan_of("/w", &["s.gltf", "-o", "out/poster.exr", "--tiles", "3", "--spp", "2"]).unwrap();
        assert_eq!(plan.array.path, Path::new("/w/out/poster.sbatch"));
        assert_eq!(plan.out_dir, Path::new("/w/out"));
        assert_eq!(plan.stem, "poster");
        assert!(plan.array.text.contains("\n#SBATCH --array=0-2\n"), "{}", plan.array.text);
        let words = command_words(&plan.array);
        let tail: Vec<&str> = words[3..].iter().map(String::as_str).collect();
        let band = format!("/w/out/poster.tile-{TASK_ID}-of-3.exr");
        assert_eq!(tail, ["--spp", "2", "-o", band.as_str(), "--tile", &format!("{TASK_ID}/3")]);

        let merge = plan.merge.as_ref().expect("a merge script");
        assert_eq!(merge.path, Path::new("/w/out/poster.merge.sbatch"));
        let text = lines(&merge.text);
        assert!(text.contains(&"#SBATCH --job-name=strahl-poster-merge"), "{text:?}");
        assert!(!merge.text.contains("--array"), "{}", merge.text);
        let bands: Vec<String> = (0..3).map(|k| format!("/w/out/poster.tile-{k}-of-3.exr")).collect();
        assert!(text.contains(&format!("{EXE} merge {} -o /w/out/poster.exr", bands.join(" ")).as_str()), "{text:?}");
        assert!(text.contains(&format!("rm -f -- {}", bands.join(" ")).as_str()), "{text:?}");
        // Two commands: neither is exec'ed, so the rm runs after the merge.
        assert!(!merge.text.contains("exec "), "{}", merge.text);
        // The merge waits for every band: afterok on the array job.
        assert_eq!(merge_dependency("42"), ["--dependency=afterok:42", "--kill-on-invalid-dep=yes"]);
        let hint = plan.submit_hint().unwrap().expect("a hint for tiles");
        assert_eq!(
            hint,
            "jid=$(sbatch --parsable /w/out/poster.sbatch) && sbatch --dependency=afterok:$jid --kill-on-invalid-dep=yes /w/out/poster.merge.sbatch"
        );
    }

    #[test]
    fn odd_names_are_quoted_for_the_shell() {
        let plan = plan_of("/home/u/it's a dir", &["my scene.gltf", "-o", "$x.exr", "--tiles", "2"]).unwrap();
        let words = plan.array.text.lines().find_map(|l| l.strip_prefix("exec ")).unwrap().to_string();
        assert!(words.contains(" render '/home/u/it'\\''s a dir/my scene.gltf' "), "{words}");
        assert!(words.contains(&format!(" -o '/home/u/it'\\''s a dir/$x.tile-'{TASK_ID}-of-2.exr ")), "{words}");
        assert!(plan.array.text.contains("\ncd -- '/home/u/it'\\''s a dir'\n"), "{}", plan.array.text);
        // sbatch's own quoting for the log path (a blank and a quote).
        assert!(
            plan.array.text.contains("\n#SBATCH '--output=/home/u/it\\'s a dir/$x-%A_%a.log'\n"),
            "{}",
            plan.array.text
        );
        let merge = &plan.merge.unwrap().text;
        assert!(merge.contains(" -o '/home/u/it'\\''s a dir/$x.exr'\n"), "{merge}");
    }

    #[test]
    fn per_task_flags_are_rewritten_and_the_rest_passed_as_given() {
        let plan = plan_of(
            "/w",
            &["s.gltf", "-o", "f_#.png", "--frames", "1-2", "--background", "0.1,0.2,0.3", "--no-headlight", "-q"],
        )
        .unwrap();
        let words = command_words(&plan.array);
        let tail: Vec<&str> = words[3..].iter().map(String::as_str).collect();
        // In the definitions' order (scene, image, output flags), not the user's.
        assert_eq!(
            tail,
            ["--no-headlight", "--background", "0.1,0.2,0.3", "--quiet", "-o", "'/w/f_#.png'", "--frame", TASK_ID]
        );
        assert!(!plan.array.text.contains("--frames"), "{}", plan.array.text);
        // Flags not on the command line (defaults) are not written.
        assert!(!plan.array.text.contains("--spp"), "{}", plan.array.text);
    }

    #[test]
    fn sbatch_args_and_max_parallel_go_into_the_header() {
        let plan = plan_of(
            "/w",
            &[
                "s.gltf",
                "-o",
                "p.exr",
                "--tiles",
                "4",
                "--max-parallel",
                "2",
                "--sbatch-arg=--partition=gpu",
                "--sbatch-arg",
                "--comment=a b",
            ],
        )
        .unwrap();
        let text = lines(&plan.array.text);
        let header: Vec<&str> = text.iter().copied().filter(|l| l.starts_with("#SBATCH")).collect();
        assert_eq!(
            header,
            [
                "#SBATCH --job-name=strahl-p",
                "#SBATCH --array=0-3%2",
                "#SBATCH --output=/w/p-%A_%a.log",
                "#SBATCH --partition=gpu",
                "#SBATCH '--comment=a b'"
            ]
        );
        // The merge job gets the user's options too, but no array limit.
        let merge = plan.merge.unwrap().text;
        assert!(merge.contains("\n#SBATCH --partition=gpu\n#SBATCH '--comment=a b'\n"), "{merge}");
        assert!(!merge.contains("%2"), "{merge}");
    }

    #[test]
    fn usage_errors_come_before_any_script() {
        for (words, needle) in [
            (vec!["s.gltf", "-o", "a.exr"], "--frames"),
            (vec!["s.gltf", "-o", "a.png", "--tiles", "2"], "must be .exr"),
            (vec!["s.gltf", "-o", "a.exr", "-o", "b.exr", "--tiles", "2"], "exactly one"),
            (vec!["s.gltf", "-o", "a.exr", "--tiles", "2", "--tile", "1/2"], "--tiles N"),
            (vec!["s.gltf", "-o", "a.exr", "--tiles", "9", "--height", "8"], "8 rows"),
            (vec!["s.gltf", "-o", "a.exr", "--frames", "1-3"], "run of #"),
            (vec!["s.gltf", "-o", "a_#.exr", "--tiles", "2"], "--frame N"),
        ] {
            let err = plan_of("/w", &words).expect_err("a usage error");
            assert!(err.downcast_ref::<settings::UsageError>().is_some(), "{words:?}: {err}");
            assert!(err.to_string().contains(needle), "{words:?}: {needle:?} not in {err}");
        }
    }

    #[test]
    fn stems() {
        assert_eq!(job_stem(Path::new("/a/shot_####.exr")), "shot");
        assert_eq!(job_stem(Path::new("poster.exr")), "poster");
        assert_eq!(job_stem(Path::new("####.png")), "strahl");
    }
}
