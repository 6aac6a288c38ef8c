//! Slurm's own command-line tools, run for `farm slurm --submit --wait`:
//! `sbatch --parsable` submits, `scontrol -o show job` (or `sacct` once
//! slurmctld has forgotten the job) tells how each array task ended.
use std::path::Path;
use std::process::Command;
use std::time::Duration;

use anyhow::{Context, anyhow, bail};

use crate::farm_plan::{FarmPlan, merge_dependency};
use crate::slurm_script::{path_text, shell_quote};

/// How one job, or one task of an array job, ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskEnd {
    /// The array index; `None` for a job that is not an array.
    pub index: Option<u32>,
    /// Slurm's state: COMPLETED, FAILED, CANCELLED, TIMEOUT, ...
    pub state: String,
    /// "exit:signal", e.g. "0:0", "1:0", "0:15".
    pub exit_code: String,
}

impl TaskEnd {
    pub fn succeeded(&self) -> bool {
        self.state == "COMPLETED" && self.exit_code == "0:0"
    }
}

/// Runs `sbatch --parsable [options] script`; the job id.
pub fn submit(script: &Path, options: &[String]) -> anyhow::Result<String> {
    let output = Command::new("sbatch")
        .arg("--parsable")
        .args(options)
        .arg(script)
        .output()
        .context("cannot run sbatch (is Slurm installed and on PATH?)")?;
    if !output.status.success() {
        bail!("sbatch refused {}: {}", script.display(), one_line(&output.stderr));
    }
    let text = String::from_utf8_lossy(&output.stdout);
    // "JOBID" or "JOBID;CLUSTER".
    let id = text.trim().split(';').next().unwrap_or_default();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!("sbatch printed {:?} for {}, not a job id", text.trim(), script.display());
    }
    Ok(id.to_string())
}

/// Runs `scancel job`; errors are ignored (the job may be gone already).
pub fn cancel(job: &str) {
    let _ = Command::new("scancel").arg(job).output();
}

/// The jobs of a submitted [`FarmPlan`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Submitted {
    pub array: String,
    /// The merge job (tiles), held by `afterok` on the array job.
    pub merge: Option<String>,
}

/// Submits the plan's array script, then its merge script to run after
/// every task succeeded; `on_job` gets each job id as soon as it is known
/// (so a merge that sbatch refuses still leaves the array's id shown).
pub fn submit_plan(plan: &FarmPlan, mut on_job: impl FnMut(&str)) -> anyhow::Result<Submitted> {
    let array = submit(&plan.array.path, &[])?;
    on_job(&array);
    let merge = match &plan.merge {
        Some(script) => {
            let job = submit(&script.path, &merge_dependency(&array))?;
            on_job(&job);
            Some(job)
        }
        None => None,
    };
    Ok(Submitted { array, merge })
}

/// Waits for the jobs of `plan`: an error that names the failed tasks
/// (cancelling the merge job, which could never run) or the merge's end;
/// else the number of array tasks.
pub fn wait_plan(plan: &FarmPlan, jobs: &Submitted) -> anyhow::Result<usize> {
    let array_job = &jobs.array;
    let tasks = wait(array_job)?;
    let failed: Vec<&TaskEnd> = tasks.iter().filter(|t| !t.succeeded()).collect();
    if !failed.is_empty() {
        if let Some(j) = &jobs.merge {
            cancel(j);
        }
        let log = |i: &str| plan.out_dir.join(format!("{}-{array_job}_{i}.log", plan.stem));
        let failed: Vec<Failed> = failed
            .into_iter()
            .map(|task| Failed { task, log_says: task.index.and_then(|i| limit_in_log(&log(&i.to_string()))) })
            .collect();
        bail!("{}", failure_message(array_job, tasks.len(), &failed, &log("N"), path_text(&plan.array.path)?));
    }
    if let Some(j) = &jobs.merge {
        let ends = wait(j)?;
        if let Some(t) = ends.iter().find(|t| !t.succeeded()) {
            let log = plan.out_dir.join(format!("{}-merge-{j}.log", plan.stem));
            let state = match limit_in_log(&log) {
                Some(said) if said != t.state => format!("{said} (Slurm: {})", t.state),
                _ => t.state.clone(),
            };
            bail!("merge job {j}: {state} (exit {}); log {}", t.exit_code, log.display());
        }
    }
    Ok(tasks.len())
}

/// A failed task, and the limit its log says it hit (see [`limit_in_log`]).
pub struct Failed<'a> {
    pub task: &'a TaskEnd,
    pub log_says: Option<&'static str>,
}

impl Failed<'_> {
    /// TIMEOUT, OUT_OF_MEMORY, ...: Slurm's state, or the log's where
    /// Slurm's is only FAILED or CANCELLED.
    fn state(&self) -> &str {
        self.log_says.unwrap_or(&self.task.state)
    }
}

/// A Slurm without cgroups enforces `--mem` by polling (jobacct_gather
/// with OverMemoryKill) and records the task it kills as FAILED (exit 0:9);
/// only slurmstepd's line in the task's log says why. OUT_OF_MEMORY or
/// TIMEOUT when the end of the log at `path` says so.
pub fn limit_in_log(path: &Path) -> Option<&'static str> {
    use std::io::{Read, Seek, SeekFrom};
    let mut file = std::fs::File::open(path).ok()?;
    let len = file.metadata().ok()?.len();
    file.seek(SeekFrom::Start(len.saturating_sub(64 * 1024))).ok()?;
    let mut tail = Vec::new();
    file.read_to_end(&mut tail).ok()?;
    limit_in_log_text(&String::from_utf8_lossy(&tail))
}

/// [`limit_in_log`] of the log's text.
pub fn limit_in_log_text(log: &str) -> Option<&'static str> {
    let log = log.to_ascii_lowercase();
    if ["exceeded job memory limit", "exceeded memory limit", "oom-kill", "oom_kill"].iter().any(|w| log.contains(w)) {
        Some("OUT_OF_MEMORY")
    } else if log.contains("due to time limit") {
        Some("TIMEOUT")
    } else {
        None
    }
}

/// The error of [`wait_plan`] when tasks failed: each failed index with its
/// state and exit, the logs, the command that resubmits just those, and,
/// for a task that hit its time or memory limit, how to give it more
/// (sbatch's command-line options override the script's `#SBATCH` lines).
pub fn failure_message(array_job: &str, total: usize, failed: &[Failed], logs: &Path, script: &str) -> String {
    let index = |f: &Failed| f.task.index.map_or("?".into(), |i| i.to_string());
    let indices: Vec<String> = failed.iter().map(index).collect();
    let how: Vec<String> = failed
        .iter()
        .map(|f| match f.log_says {
            Some(said) if said != f.task.state => {
                format!("{} {said} (Slurm: {}, exit {}; by its log)", index(f), f.task.state, f.task.exit_code)
            }
            _ => format!("{} {} (exit {})", index(f), f.task.state, f.task.exit_code),
        })
        .collect();
    let mut limits = Vec::new();
    for (state, what, option) in
        [("TIMEOUT", "ran out of time", "--time"), ("OUT_OF_MEMORY", "ran out of memory", "--mem")]
    {
        let hit: Vec<String> = failed.iter().filter(|f| f.state() == state).map(index).collect();
        if !hit.is_empty() {
            limits.push(format!(
                "{} {what}: give more with sbatch {option}=… before the script (it overrides the script's #SBATCH {option})",
                hit.join(",")
            ));
        }
    }
    let limits: String = limits.iter().map(|l| format!("; {l}")).collect();
    format!(
        "job {array_job}: {} of {total} tasks failed: {}; logs {}; resubmit only those: sbatch --array={} {}{limits}",
        failed.len(),
        how.join(", "),
        logs.display(),
        indices.join(","),
        shell_quote(script)
    )
}

/// States in which a job or task has not ended yet.
const ACTIVE: [&str; 13] = [
    "PENDING",
    "RUNNING",
    "CONFIGURING",
    "COMPLETING",
    "SUSPENDED",
    "REQUEUED",
    "REQUEUE_HOLD",
    "REQUEUE_FED",
    "RESIZING",
    "SIGNALING",
    "STAGE_OUT",
    "STOPPED",
    "RESV_DEL_HOLD",
];

/// Polls until every task of `job` has ended; how each ended, by index.
pub fn wait(job: &str) -> anyhow::Result<Vec<TaskEnd>> {
    loop {
        let tasks = match scontrol_tasks(job)? {
            Some(tasks) => tasks,
            None => return sacct_tasks(job),
        };
        if !tasks.is_empty() && tasks.iter().all(|t| !ACTIVE.contains(&t.state.as_str())) {
            let mut tasks = tasks;
            tasks.sort_by_key(|t| t.index);
            return Ok(tasks);
        }
        std::thread::sleep(Duration::from_secs(1));
    }
}

/// `scontrol -o show job JOB`: one record per task that has started (the
/// tasks not yet started are one PENDING record); `None` when slurmctld no
/// longer knows the job.
fn scontrol_tasks(job: &str) -> anyhow::Result<Option<Vec<TaskEnd>>> {
    let output = Command::new("scontrol")
        .args(["-o", "show", "job", job])
        .output()
        .context("cannot run scontrol (is Slurm installed and on PATH?)")?;
    if !output.status.success() {
        let message = one_line(&output.stderr);
        if message.to_ascii_lowercase().contains("invalid job id") {
            return Ok(None);
        }
        bail!("scontrol show job {job}: {message}");
    }
    Ok(Some(parse_scontrol(&String::from_utf8_lossy(&output.stdout))))
}

/// Records of `scontrol -o show job`: `Key=Value` words, one job per line.
pub fn parse_scontrol(text: &str) -> Vec<TaskEnd> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let field =
                |key: &str| line.split_whitespace().find_map(|w| w.strip_prefix(key).and_then(|v| v.strip_prefix('=')));
            TaskEnd {
                // A pending remainder ("4-11%2") has no single index.
                index: field("ArrayTaskId").and_then(|v| v.parse().ok()),
                state: field("JobState").unwrap_or("UNKNOWN").to_string(),
                exit_code: field("ExitCode").unwrap_or("?").to_string(),
            }
        })
        .collect()
}

/// `sacct` (needs Slurm's accounting): the job's tasks, once ended.
fn sacct_tasks(job: &str) -> anyhow::Result<Vec<TaskEnd>> {
    let output = Command::new("sacct")
        .args(["-n", "-P", "-X", "-j", job, "-o", "JobID,State,ExitCode"])
        .output()
        .context("cannot run sacct")?;
    if !output.status.success() {
        bail!(
            "job {job} is no longer known to slurmctld, and sacct cannot say how it ended: {}",
            one_line(&output.stderr)
        );
    }
    let tasks = parse_sacct(&String::from_utf8_lossy(&output.stdout));
    if tasks.is_empty() {
        return Err(anyhow!("job {job} is no longer known to slurmctld, and sacct has no record of it"));
    }
    Ok(tasks)
}

/// `sacct -n -P -X -o JobID,State,ExitCode`: "42_3|COMPLETED|0:0" lines
/// ("CANCELLED by 0" is CANCELLED).
pub fn parse_sacct(text: &str) -> Vec<TaskEnd> {
    text.lines()
        .filter_map(|line| {
            let mut parts = line.trim().split('|');
            let (id, state, exit) = (parts.next()?, parts.next()?, parts.next()?);
            Some(TaskEnd {
                index: id.split_once('_').and_then(|(_, i)| i.parse().ok()),
                state: state.split_whitespace().next().unwrap_or("UNKNOWN").to_string(),
                exit_code: exit.to_string(),
            })
        })
        .collect()
}

fn one_line(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    let line = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" ");
    if line.is_empty() { "no message".to_string() } else { line }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scontrol_records() {
        let text = "JobId=43 ArrayJobId=42 ArrayTaskId=3 JobName=strahl-shot JobState=CANCELLED Reason=None ExitCode=0:15 Comment=a b\n\
                    JobId=42 ArrayJobId=42 ArrayTaskId=4-11%2 JobState=PENDING ExitCode=0:0\n\
                    JobId=50 JobName=merge JobState=COMPLETED ExitCode=0:0\n";
        let tasks = parse_scontrol(text);
        assert_eq!(tasks[0], TaskEnd { index: Some(3), state: "CANCELLED".into(), exit_code: "0:15".into() });
        assert_eq!(tasks[1].index, None);
        assert_eq!(tasks[1].state, "PENDING");
        assert!(tasks[2].succeeded() && tasks[2].index.is_none());
        assert!(!tasks[0].succeeded());
    }

    #[test]
    fn failure_messages_name_each_state_and_the_limit_to_raise() {
        let end =
            |i: u32, state: &str, exit: &str| TaskEnd { index: Some(i), state: state.into(), exit_code: exit.into() };
        let (cancelled, timeout, oom, killed) = (
            end(1, "CANCELLED", "0:15"),
            end(2, "TIMEOUT", "0:0"),
            end(4, "OUT_OF_MEMORY", "0:125"),
            end(5, "FAILED", "0:9"),
        );
        fn plain(task: &TaskEnd) -> Failed<'_> {
            Failed { task, log_says: None }
        }
        let logs = Path::new("/w/k-42_N.log");
        let m = failure_message("42", 6, &[plain(&cancelled)], logs, "/w/k.sbatch");
        assert_eq!(
            m,
            "job 42: 1 of 6 tasks failed: 1 CANCELLED (exit 0:15); logs /w/k-42_N.log; resubmit only those: sbatch --array=1 /w/k.sbatch"
        );
        let failed = [
            plain(&cancelled),
            plain(&timeout),
            plain(&oom),
            Failed { task: &killed, log_says: Some("OUT_OF_MEMORY") },
        ];
        let m = failure_message("42", 6, &failed, logs, "/w/my k.sbatch");
        assert!(
            m.starts_with(
                "job 42: 4 of 6 tasks failed: 1 CANCELLED (exit 0:15), 2 TIMEOUT (exit 0:0), 4 OUT_OF_MEMORY (exit 0:125), \
                 5 OUT_OF_MEMORY (Slurm: FAILED, exit 0:9; by its log); "
            ),
            "{m}"
        );
        assert!(m.contains("resubmit only those: sbatch --array=1,2,4,5 '/w/my k.sbatch'; "), "{m}");
        assert!(m.contains("; 2 ran out of time: give more with sbatch --time=… before the script"), "{m}");
        assert!(
            m.ends_with(
                "; 4,5 ran out of memory: give more with sbatch --mem=… before the script (it overrides the script's #SBATCH --mem)"
            ),
            "{m}"
        );
        assert!(!failure_message("42", 6, &[plain(&oom)], logs, "k").contains("--time"));
    }

    #[test]
    fn a_log_tells_a_memory_kill_from_a_failure() {
        let polled = "slurmstepd-vm: error: StepId=6.batch exceeded memory limit (42364928 > 31457280), being killed\n\
                      slurmstepd-vm: error: Exceeded job memory limit\n";
        assert_eq!(limit_in_log_text(polled), Some("OUT_OF_MEMORY"));
        assert_eq!(
            limit_in_log_text("slurmstepd: error: Detected 1 oom-kill event(s) in StepId=7.batch."),
            Some("OUT_OF_MEMORY")
        );
        assert_eq!(
            limit_in_log_text("*** JOB 8 ON vm CANCELLED AT 2026-12-17T17:42:56 DUE TO TIME LIMIT ***"),
            Some("TIMEOUT")
        );
        assert_eq!(limit_in_log_text("strahl: scene.gltf: cannot read the file\n"), None);
        assert_eq!(limit_in_log(Path::new("/nonexistent/strahl.log")), None);
    }

    #[test]
    fn sacct_records() {
        let tasks = parse_sacct("42_1|COMPLETED|0:0\n42_3|CANCELLED by 0|0:15\n42_2|FAILED|1:0\n");
        assert_eq!(tasks.len(), 3);
        assert!(tasks[0].succeeded());
        assert_eq!((tasks[1].index, tasks[1].state.as_str()), (Some(3), "CANCELLED"));
        assert_eq!(tasks[2].exit_code, "1:0");
    }
}
