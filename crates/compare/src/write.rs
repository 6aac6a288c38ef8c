//! Writing a file so that a crash or an error leaves either the old file or the
//! complete new one, never half of it ([`strahl_image::atomic`]).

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
    let dir = strahl_image::atomic::parent_dir(path);
    if !dir.is_dir() {
        let why = format!("the folder {} does not exist", dir.display());
        return Err(CompareError::io(path, std::io::Error::new(std::io::ErrorKind::NotFound, why)));
    }
    let temp = strahl_image::atomic::TempFile::beside(path);
    let file = File::create(temp.path()).map_err(|e| CompareError::io(path, e))?;
    let mut writer = BufWriter::new(file);
    fill(&mut writer)?;
    writer.flush().map_err(|e| CompareError::io(path, e))?;
    drop(writer);
    temp.persist().map_err(|e| CompareError::io(path, e))
}
