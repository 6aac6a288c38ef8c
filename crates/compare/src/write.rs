//! Writing a file so that a crash or an error leaves either the old file or the
//! complete new one, never half of it: a temporary file beside the target,
//! renamed over it once complete.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::CompareError;

/// Runs `fill` on a temporary file in `path`'s folder, then renames it to `path`.
/// On any error the temporary file is removed and `path` is untouched.
pub(crate) fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> Result<(), CompareError>,
) -> Result<(), CompareError> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        let why = format!("the folder {} does not exist", dir.display());
        return Err(CompareError::io(path, std::io::Error::new(std::io::ErrorKind::NotFound, why)));
    }
    let mut builder = tempfile::Builder::new();
    builder.prefix(".strahl-tmp-");
    // A temporary file is private (0600); the file it becomes gets the
    // permissions any new file gets (0666 less the umask), like render's images.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let tmp = builder.tempfile_in(dir).map_err(|e| CompareError::io(path, e))?;
    let mut writer = BufWriter::new(tmp.reopen().map_err(|e| CompareError::io(path, e))?);
    fill(&mut writer)?;
    writer.flush().map_err(|e| CompareError::io(path, e))?;
    drop(writer);
    tmp.persist(path).map_err(|e| CompareError::io(path, e.error))?;
    Ok(())
}
