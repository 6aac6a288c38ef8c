//! `--skip-existing` claims a frame before rendering it (issue 23), so two
//! workers on one sequence never render the same frame at once: an
//! exclusive, non-blocking advisory lock (`flock`) on a lock file beside the
//! frame's first output, `.NAME.strahl-lock`. The holder checks again, under
//! the lock, that the outputs are still missing, renders, renames the
//! outputs into place, and only then removes the lock file and drops the
//! lock. So a worker that takes the lock after that sees the outputs and
//! skips the frame; one that finds the lock held skips it too (the holder
//! writes it).
//!
//! The OS drops the lock when its process ends, however it ends: a lock file
//! left by a killed worker holds nothing, and the next worker takes it and
//! removes it when done.
use std::fs::{File, OpenOptions, TryLockError};
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use strahl_image::atomic::parent_dir;

/// What [`claim`] found.
pub enum Claim {
    /// This worker holds the frame until the [`Held`] is dropped.
    Held(Held),
    /// Another worker holds the lock: it renders the frame.
    Busy,
    /// The file system does not lock (the error says why): the frame is
    /// rendered unclaimed, as without `--skip-existing`'s claim.
    Unsupported(std::io::Error),
}

/// A held claim. Dropping it removes the lock file, then releases the lock
/// (in that order, see the module docs); drop it only once the outputs are
/// in place, or when giving the frame up.
pub struct Held {
    path: PathBuf,
    _file: File,
}

/// `.NAME.strahl-lock` beside `first_output`.
pub fn lock_path(first_output: &Path) -> PathBuf {
    let name = first_output.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    parent_dir(first_output).join(format!(".{name}.strahl-lock"))
}

/// Tries to claim the frame whose first output is `first_output`; never
/// waits. An error names the lock file.
pub fn claim(first_output: &Path) -> anyhow::Result<Claim> {
    let path = lock_path(first_output);
    // Each round loses only to a holder that removed the file between our
    // open and our lock (it finished the frame): a handful is plenty.
    for _ in 0..64 {
        let file =
            OpenOptions::new().read(true).write(true).create(true).truncate(false).open(&path).with_context(|| {
                format!("{}: cannot create the frame's lock file (--skip-existing)", path.display())
            })?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Ok(Claim::Busy),
            Err(TryLockError::Error(e)) => return Ok(Claim::Unsupported(e)),
        }
        // Locked; but if the file we opened was removed (and perhaps made
        // anew) meanwhile, the lock guards a name no other worker sees.
        if is_at(&file, &path) {
            // Registered so that Ctrl-C / SIGTERM remove it too.
            crate::interrupt::register(&path);
            return Ok(Claim::Held(Held { path, _file: file }));
        }
    }
    bail!("{}: the frame's lock file keeps being replaced (--skip-existing)", path.display())
}

/// Whether `path` still names the open `file`.
#[cfg(unix)]
fn is_at(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn is_at(_file: &File, path: &Path) -> bool {
    path.is_file()
}

impl Drop for Held {
    fn drop(&mut self) {
        // Forgotten first: the interrupt handler must never remove a lock
        // file that another worker made after ours was gone.
        crate::interrupt::unregister(&self.path);
        let _ = std::fs::remove_file(&self.path);
        // `_file` closes after this, which releases the lock.
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    #[test]
    fn a_held_claim_makes_the_next_busy_and_is_removed_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("f_01.exr");
        let Claim::Held(first) = claim(&out).unwrap() else { panic!("the first claim is not held") };
        assert_eq!(names(dir.path()), [".f_01.exr.strahl-lock"]);
        // flock locks belong to the open file, so a second open in this
        // process conflicts as another process's would.
        assert!(matches!(claim(&out).unwrap(), Claim::Busy));
        drop(first);
        assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
        assert!(matches!(claim(&out).unwrap(), Claim::Held(_)));
        assert!(names(dir.path()).is_empty(), "the dropped claim left {:?}", names(dir.path()));
    }

    #[test]
    fn a_lock_file_without_a_holder_does_not_block() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("f_01.exr");
        std::fs::write(lock_path(&out), b"").unwrap(); // left by a killed worker
        let Claim::Held(held) = claim(&out).unwrap() else { panic!("a stale lock file blocked the claim") };
        drop(held);
        assert!(names(dir.path()).is_empty());
    }

    #[test]
    fn a_lock_on_a_removed_file_is_not_a_claim() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(".x.strahl-lock");
        let file = File::create(&path).unwrap();
        assert!(is_at(&file, &path));
        std::fs::remove_file(&path).unwrap();
        assert!(!is_at(&file, &path));
        File::create(&path).unwrap(); // another worker's new lock file
        assert!(!is_at(&file, &path));
    }

    #[test]
    fn an_unwritable_directory_is_an_error_naming_the_lock_file() {
        let err = claim(Path::new("/nonexistent-strahl-dir/f.exr")).err().unwrap();
        assert!(format!("{err:#}").contains("/nonexistent-strahl-dir/.f.exr.strahl-lock"), "{err:#}");
    }
}
