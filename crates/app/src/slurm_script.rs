//! The batch scripts of `strahl farm slurm`: a job array that runs one
//! strahl command per frame or tile, and the merge job of a tiled image.
//! Every word is quoted for the shell, and every `#SBATCH` value for
//! sbatch's own option parser, so any path or flag survives.
use std::path::Path;

/// Slurm's variable that holds the array task's index.
pub const TASK_ID: &str = "\"$SLURM_ARRAY_TASK_ID\"";

/// What goes into a batch script besides its command.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JobHeader {
    pub job_name: String,
    /// `--array=` indices (e.g. "1-12", "0-7", "1-240:2"), `None` for a single job.
    pub array: Option<String>,
    /// Tasks running at once (`%K`), `None`: no limit.
    pub max_parallel: Option<u32>,
    /// `--output=` (Slurm's % patterns allowed).
    pub log: String,
    /// The user's `--sbatch-arg`s, in order, after strahl's own.
    pub sbatch_args: Vec<String>,
    /// Where the commands run (`cd` first, so relative paths hold).
    pub workdir: String,
}

/// The script: a shebang, what it is, the `#SBATCH` lines, then `commands`
/// (already quoted with [`shell_quote`]); a single command is `exec`ed so
/// that Slurm's signals (scancel, time limit) reach strahl itself.
pub fn batch_script(header: &JobHeader, about: &str, commands: &[String]) -> String {
    let mut s = String::from("#!/bin/bash\n");
    for line in about.lines() {
        s += &format!("# {line}\n");
    }
    let mut options = vec![format!("--job-name={}", header.job_name)];
    if let Some(array) = &header.array {
        let limit = header.max_parallel.map(|k| format!("%{k}")).unwrap_or_default();
        options.push(format!("--array={array}{limit}"));
    }
    options.push(format!("--output={}", header.log));
    options.extend(header.sbatch_args.iter().cloned());
    for option in &options {
        s += &format!("#SBATCH {}\n", sbatch_quote(option));
    }
    s += "set -eu\n";
    s += &format!("cd -- {}\n", shell_quote(&header.workdir));
    for command in commands {
        if commands.len() == 1 {
            s += "exec ";
        }
        s += command;
        s += "\n";
    }
    s
}

/// `word` as one shell word: bare when it holds only characters no shell
/// treats specially, else in single quotes (a `'` becomes `'\''`).
pub fn shell_quote(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "_./:=,+-@%".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// A `#SBATCH` value: sbatch splits those lines at blanks, strips quotes,
/// honours backslash escapes and ends the line at an unquoted `#`, so a
/// value with any of these is single-quoted with `\` and `'` escaped.
pub fn sbatch_quote(value: &str) -> String {
    let plain = |c: char| !c.is_whitespace() && !"'\"\\#".contains(c);
    if !value.is_empty() && value.chars().all(plain) {
        value.to_string()
    } else {
        format!("'{}'", value.replace('\\', "\\\\").replace('\'', "\\'"))
    }
}

/// A path as script text; strahl writes only UTF-8 paths into scripts.
pub fn path_text(path: &Path) -> anyhow::Result<&str> {
    path.to_str().ok_or_else(|| crate::settings::usage(format!("{}: the path is not UTF-8", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shell_quoting() {
        assert_eq!(shell_quote("--width"), "--width");
        assert_eq!(shell_quote("/a/b_1.exr"), "/a/b_1.exr");
        assert_eq!(shell_quote("my scene.gltf"), "'my scene.gltf'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
        assert_eq!(shell_quote("shot_####.exr"), "'shot_####.exr'");
        assert_eq!(shell_quote("$HOME"), "'$HOME'");
        assert_eq!(shell_quote(""), "''");
    }

    #[test]
    fn sbatch_quoting() {
        assert_eq!(sbatch_quote("--partition=gpu"), "--partition=gpu");
        assert_eq!(sbatch_quote("--comment=two words"), "'--comment=two words'");
        assert_eq!(sbatch_quote("--output=/a/#1"), "'--output=/a/#1'");
        assert_eq!(sbatch_quote("--comment=it's a \\"), "'--comment=it\\'s a \\\\'");
    }

    #[test]
    fn script_layout() {
        let header = JobHeader {
            job_name: "strahl-shot".into(),
            array: Some("1-12".into()),
            max_parallel: Some(4),
            log: "/out/shot-%A_%a.log".into(),
            sbatch_args: vec!["--partition=short".into(), "--comment=a b".into()],
            workdir: "/home/u/my dir".into(),
        };
        let script = batch_script(&header, "one task per frame", &["strahl render x.gltf".into()]);
        assert_eq!(
            script,
            "#!/bin/bash\n# one task per frame\n#SBATCH --job-name=strahl-shot\n#SBATCH --array=1-12%4\n\
             #SBATCH --output=/out/shot-%A_%a.log\n#SBATCH --partition=short\n#SBATCH '--comment=a b'\n\
             set -eu\ncd -- '/home/u/my dir'\nexec strahl render x.gltf\n"
        );
    }
}
