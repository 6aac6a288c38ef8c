//! Ctrl-C, and SIGTERM / SIGHUP (Slurm's scancel and time limit, a closed
//! terminal): remove every temporary output, exit 130. Outputs are written to
//! a temporary file and renamed, so this is all that is needed for nothing
//! partial to remain.
use std::path::{Path, PathBuf};
use std::sync::Mutex;

static TEMPORARY_FILES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs the handler; an error only means Ctrl-C keeps its default
/// behaviour (temporary files are still removed by their guards on drop).
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        remove_temporary_files();
        eprintln!("strahl: interrupted");
        std::process::exit(130);
    });
}

pub fn remove_temporary_files() {
    let files = match TEMPORARY_FILES.lock() {
        Ok(mut files) => std::mem::take(&mut *files),
        Err(poisoned) => std::mem::take(&mut *poisoned.into_inner()),
    };
    for f in files {
        let _ = std::fs::remove_file(f);
    }
}

/// A temporary file that is removed on drop unless it was renamed into
/// place with [`TempFile::persist`].
pub struct TempFile {
    path: PathBuf,
}

impl TempFile {
    /// A unique temporary name beside `target` (same directory, so the
    /// final rename is atomic).
    pub fn beside(target: &Path) -> TempFile {
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let path = crate::settings::parent_dir(target).join(format!(".{name}.strahl-tmp-{}", std::process::id()));
        lock().push(path.clone());
        TempFile { path }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the finished file onto `target`.
    pub fn persist(self, target: &Path) -> std::io::Result<()> {
        std::fs::rename(&self.path, target)
        // Drop unregisters; the file is gone from its temporary name.
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
        lock().retain(|p| p != &self.path);
    }
}

fn lock() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    TEMPORARY_FILES.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}
