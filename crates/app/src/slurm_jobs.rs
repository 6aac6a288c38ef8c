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
            plan.out_dir.join(format!("{}-{array_job}_N.log", plan.stem)).display(),
            indices.join(","),
            shell_quote(path_text(&plan.array.path)?)
        );
    }
    if let Some(j) = &jobs.merge {
        let ends = wait(j)?;
        if let Some(t) = ends.iter().find(|t| !t.succeeded()) {
            bail!(
                "merge job {j}: {} (exit {}); log {}",
                t.state,
                t.exit_code,
                plan.out_dir.join(format!("{}-merge-{j}.log", plan.stem)).display()
            );
        }
    }
    Ok(tasks.len())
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
    fn sacct_records() {
        let tasks = parse_sacct("42_1|COMPLETED|0:0\n42_3|CANCELLED by 0|0:15\n42_2|FAILED|1:0\n");
        assert_eq!(tasks.len(), 3);
        assert!(tasks[0].succeeded());
        assert_eq!((tasks[1].index, tasks[1].state.as_str()), (Some(3), "CANCELLED"));
        assert_eq!(tasks[2].exit_code, "1:0");
    }
}
