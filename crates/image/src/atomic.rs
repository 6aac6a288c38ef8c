//! Writing a file so that a failure or an interrupt leaves either the old
//! file or the complete new one, never half of it: a temporary file beside
//! the target (the same directory, so the rename is atomic), renamed over
//! the target once complete, removed on error or drop.
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A temporary file beside a target: removed on drop unless
/// [`TempFile::persist`] renamed it into place. Its name is unique per
/// process and call (`.NAME.strahl-tmp-PID-N`), so two threads writing one
/// target do not write into each other's file.
#[derive(Debug)]
pub struct TempFile {
    path: PathBuf,
    target: PathBuf,
}

impl TempFile {
    /// A temporary name beside `target`; nothing is created yet (the
    /// writer creates the file at [`TempFile::path`]).
    #[must_use]
    pub fn beside(target: &Path) -> TempFile {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let path = parent_dir(target).join(format!(".{name}.strahl-tmp-{}-{n}", std::process::id()));
        TempFile { path, target: target.to_owned() }
    }

    /// Where to write the file.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file it becomes.
    #[must_use]
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Renames the finished file onto the target (replacing it whole); on
    /// an error the temporary file is removed.
    pub fn persist(self) -> io::Result<()> {
        std::fs::rename(&self.path, &self.target)
        // Drop removes the temporary name: gone after a rename, and the
        // half-written file after a failed one.
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Runs `write` on a temporary file beside `target`, then renames it onto
/// `target`. On any error (of `write` or of the rename) the temporary file
/// is removed and `target` is untouched.
pub fn write_with<E: From<io::Error>>(target: &Path, write: impl FnOnce(&Path) -> Result<(), E>) -> Result<(), E> {
    let temp = TempFile::beside(target);
    write(temp.path())?;
    temp.persist()?;
    Ok(())
}

/// The directory `path` is in (`.` for a bare file name).
#[must_use]
pub fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        names
    }

    #[test]
    fn success_leaves_only_the_target() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        write_with::<io::Error>(&target, |p| std::fs::write(p, b"done")).unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"done");
        assert_eq!(names(dir.path()), ["out.txt"]);
    }

    #[test]
    fn a_failing_writer_leaves_no_temporary_and_no_target() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        let result = write_with(&target, |p| {
            std::fs::write(p, b"half")?;
            Err(io::Error::other("the writer failed"))
        });
        assert_eq!(result.unwrap_err().to_string(), "the writer failed");
        assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
    }

    #[test]
    fn an_existing_target_is_replaced_whole() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        std::fs::write(&target, b"an older and longer file").unwrap();
        write_with::<io::Error>(&target, |p| std::fs::write(p, b"new")).unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        // A failed write keeps the old file as it was.
        let _ = write_with(&target, |p| {
            std::fs::write(p, b"half")?;
            Err(io::Error::other("failed"))
        });
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert_eq!(names(dir.path()), ["out.txt"]);
    }

    #[test]
    fn names_are_unique_and_beside_the_target() {
        let (a, b) = (TempFile::beside(Path::new("d/x.exr")), TempFile::beside(Path::new("d/x.exr")));
        assert_ne!(a.path(), b.path());
        assert_eq!(a.path().parent(), Some(Path::new("d")));
        assert!(a.path().file_name().unwrap().to_string_lossy().starts_with(".x.exr.strahl-tmp-"));
        assert_eq!(TempFile::beside(Path::new("x.exr")).path().parent(), Some(Path::new(".")));
    }

    #[test]
    fn a_dropped_temporary_file_is_removed() {
        let dir = tempfile::tempdir().unwrap();
        let temp = TempFile::beside(&dir.path().join("out.txt"));
        std::fs::write(temp.path(), b"half").unwrap();
        drop(temp);
        assert!(names(dir.path()).is_empty());
    }
}
