//! Ctrl-C, and SIGTERM / SIGHUP (Slurm's scancel and time limit, a closed
//! terminal): remove every temporary output and every held frame lock file
//! (`frame_claim`), exit 130. Outputs are written to a temporary file and
//! renamed, so this is all that is needed for nothing partial to remain.
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use strahl_image::atomic;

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

/// [`strahl_image::atomic::TempFile`], registered so that an interrupt
/// removes it too; removed on drop unless [`TempFile::persist`] renamed it
/// into place.
pub struct TempFile {
    /// `None` only once dropped or persisted.
    inner: Option<atomic::TempFile>,
}

impl TempFile {
    /// A unique temporary name beside `target` (same directory, so the
    /// final rename is atomic).
    pub fn beside(target: &Path) -> TempFile {
        let inner = atomic::TempFile::beside(target);
        register(inner.path());
        TempFile { inner: Some(inner) }
    }

    pub fn path(&self) -> &Path {
        self.inner.as_ref().map_or(Path::new(""), atomic::TempFile::path)
    }

    /// Renames the finished file onto its target.
    pub fn persist(mut self) -> std::io::Result<()> {
        let Some(inner) = self.inner.take() else { return Ok(()) };
        let path = inner.path().to_owned();
        let result = inner.persist();
        unregister(&path);
        result
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if let Some(inner) = self.inner.take() {
            let path = inner.path().to_owned();
            // Removed first, then forgotten: an interrupt in between finds
            // nothing left to remove.
            drop(inner);
            unregister(&path);
        }
    }
}

/// Adds `path` to the files an interrupt removes.
pub fn register(path: &Path) {
    lock().push(path.to_owned());
}

/// Takes `path` off that list (it was renamed or removed).
pub fn unregister(path: &Path) {
    lock().retain(|p| p != path);
}

fn lock() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    TEMPORARY_FILES.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}
