//! Atomic file writes: a temporary file in the destination's directory, then a rename, so a failure
//! never leaves a partial file under the destination's name. One implementation for every output
//! of tofu: [`tofu_formats::output::write_atomic`].

use crate::RenderError;
use std::path::Path;

/// Write `bytes` to `path` atomically: a temporary file beside it is written and synced, then
/// renamed onto it; on error the temporary is removed and `path` is untouched. A symbolic link to
/// a regular file is followed (the file it points to is replaced, the link stays); a character
/// device or a FIFO (`/dev/stdout`, `/dev/null`) is written through, not replaced (see
/// [`tofu_formats::output`]).
///
/// # Errors
/// [`RenderError::Io`] naming `path` if the directory does not exist, `path` is a directory, or a
/// write fails.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RenderError> {
    tofu_formats::output::write_atomic(path, bytes).map_err(|e| match e {
        tofu_formats::FormatError::Io { path, source } => RenderError::Io { path, source },
        other => RenderError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(strip_path(&other.to_string(), path)),
        },
    })
}

/// `message` without a leading `PATH: ` (the error names the path itself).
fn strip_path(message: &str, path: &Path) -> String {
    let prefix = format!("{}: ", path.display());
    message.strip_prefix(&prefix).unwrap_or(message).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_replace_files_and_leave_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.png");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let missing = dir.path().join("no/b.png");
        let e = write_atomic(&missing, b"x").unwrap_err().to_string();
        assert!(e.starts_with(&format!("{}: ", missing.display())), "{e}");
        assert!(e.contains("does not exist"), "{e}");
        let e = write_atomic(dir.path(), b"x").unwrap_err().to_string();
        assert_eq!(
            e.matches(&dir.path().display().to_string()).count(),
            1,
            "{e}"
        );
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_written_through() {
        use std::os::unix::fs::FileTypeExt;
        write_atomic(Path::new("/dev/null"), b"nothing").unwrap();
        let meta = std::fs::symlink_metadata("/dev/null").unwrap();
        assert!(meta.file_type().is_char_device());
    }
}
