//! Atomic file writes: a temporary file in the destination's directory, then a rename, so a failure
//! never leaves a partial file under the destination's name.

use crate::RenderError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Write `bytes` to `path` atomically: `DIR/.NAME.tmpPID` is written and synced, then renamed to
/// `path` (a rename within one directory is atomic on POSIX file systems). On error the temporary
/// file is removed and `path` is untouched.
///
/// # Errors
/// [`RenderError::Io`] naming `path` if the directory does not exist or a write fails.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RenderError> {
    let io_err = |source: std::io::Error| RenderError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(io_err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("the directory {} does not exist", dir.display()),
        )));
    }
    let name = path.file_name().ok_or_else(|| {
        io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        ))
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io_err(e)
    })
}
