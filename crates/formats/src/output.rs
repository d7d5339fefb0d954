//! The outputs of one command, committed together at its end or not at all.
//!
//! A command declares its inputs ([`Outputs::input`]) and then its outputs, before doing any work
//! ([`Outputs::declare`]): an output that is an input (the same file, through any path or link),
//! an output listed twice, or an output in a folder that does not exist (and is not to be created,
//! [`Outputs::create_dir`]) is refused there, so a bad command line costs nothing. Each output's
//! bytes are then written to a temporary file beside its destination ([`Outputs::put`], or a
//! writer of its own writes to [`Outputs::temp_path`]); [`Outputs::commit`] renames them all into
//! place. If the command fails first, dropping the [`Outputs`] deletes the temporaries: no output
//! file is written, none is half-written, and no folder is created.
//!
//! Destinations that are not regular files are **written through**, not replaced: a character
//! device or a FIFO (`/dev/stdout`, `/dev/null`, a named pipe), and anything under `/dev` or
//! `/proc` (where `/dev/stdout` may resolve to the shell's redirection target). A symbolic link to
//! a regular file is followed: the file it points to is replaced and the link stays.
//!
//! The renames of a commit are not one atomic transaction (POSIX has none across files), but
//! they happen after every output has been written in full, in the destination's own folder, so
//! the window in which some outputs are in place and others not is that of a few renames.

use crate::FormatError;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Where an output's bytes end up.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Target {
    /// A regular file (possibly not existing yet), replaced by a rename.
    File(PathBuf),
    /// A device, FIFO or `/dev`, `/proc` path: opened and written.
    Through(PathBuf),
}

#[derive(Debug)]
struct Output {
    /// The path as the user gave it (for messages).
    dest: PathBuf,
    target: Target,
    /// The temporary file holding the bytes, once written.
    tmp: Option<PathBuf>,
    /// Bytes held until commit (for outputs in a folder created at commit, or written through).
    held: Option<Vec<u8>>,
}

/// The outputs of one command; see the [module documentation](self).
#[derive(Debug, Default)]
pub struct Outputs {
    inputs: Vec<(PathBuf, Option<FileId>)>,
    outputs: Vec<Output>,
    dirs: Vec<PathBuf>,
    committed: bool,
}

/// Device and inode of an existing file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct FileId(u64, u64);

#[cfg(unix)]
fn file_id(path: &Path) -> Option<FileId> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path)
        .ok()
        .map(|m| FileId(m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn file_id(_path: &Path) -> Option<FileId> {
    None
}

fn refuse(path: &Path, message: impl Into<String>) -> FormatError {
    FormatError::Output {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn io(path: &Path, source: std::io::Error) -> FormatError {
    FormatError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The folder a path's file lives in (`.` for a bare name).
fn parent(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Whether writes to this path must go through it rather than replace it.
fn is_special(path: &Path) -> bool {
    let under_dev = |p: &Path| p.starts_with("/dev") || p.starts_with("/proc");
    if under_dev(path) {
        return true;
    }
    if let Ok(c) = std::fs::canonicalize(path) {
        if under_dev(&c) {
            return true;
        }
    }
    match std::fs::metadata(path) {
        Ok(m) => !m.is_file() && !m.is_dir(),
        Err(_) => false,
    }
}

impl Outputs {
    /// No inputs and no outputs yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Declare an input: no output may be this file.
    pub fn input(&mut self, path: &Path) {
        self.inputs.push((path.to_path_buf(), file_id(path)));
    }

    /// A folder created (with its parents) at commit, for outputs declared inside it. Nothing is
    /// created if the command fails before the commit.
    pub fn create_dir(&mut self, dir: &Path) {
        self.dirs.push(dir.to_path_buf());
    }

    /// Declare an output, before any work: refused if it is an input, is declared twice, is a
    /// folder, or lies in a folder that neither exists nor is to be created.
    ///
    /// # Errors
    /// [`FormatError::Output`] naming the path and the reason.
    pub fn declare(&mut self, dest: &Path) -> Result<(), FormatError> {
        let special = is_special(dest);
        let target = if special {
            Target::Through(dest.to_path_buf())
        } else {
            if dest.is_dir() {
                return Err(refuse(dest, "is a folder, not a file name"));
            }
            if dest.file_name().is_none() {
                return Err(refuse(dest, "names no file"));
            }
            // A link to a regular file: replace the file it points to, keep the link.
            let resolved = if dest.is_symlink() {
                std::fs::canonicalize(dest).unwrap_or_else(|_| dest.to_path_buf())
            } else {
                dest.to_path_buf()
            };
            let dir = parent(&resolved);
            if !dir.is_dir() && !self.dirs.iter().any(|d| dir.starts_with(d) || d == &dir) {
                return Err(refuse(
                    dest,
                    format!("the folder {} does not exist", dir.display()),
                ));
            }
            Target::File(resolved)
        };
        if let Some(id) = file_id(dest) {
            if !special {
                if let Some((input, _)) = self.inputs.iter().find(|(_, i)| *i == Some(id)) {
                    return Err(refuse(
                        dest,
                        format!(
                            "is also an input ({}); refusing to overwrite it",
                            input.display()
                        ),
                    ));
                }
            }
        }
        let key = |t: &Target| match t {
            Target::File(p) | Target::Through(p) => normalise(p),
        };
        if self.outputs.iter().any(|o| key(&o.target) == key(&target)) {
            return Err(refuse(dest, "is given as two outputs of this command"));
        }
        self.outputs.push(Output {
            dest: dest.to_path_buf(),
            target,
            tmp: None,
            held: None,
        });
        Ok(())
    }

    fn find(&mut self, dest: &Path) -> Result<usize, FormatError> {
        if let Some(i) = self.outputs.iter().position(|o| o.dest == dest) {
            return Ok(i);
        }
        self.declare(dest)?;
        Ok(self.outputs.len() - 1)
    }

    /// Write an output's bytes (declaring it first if it was not): to a temporary file beside the
    /// destination, or held in memory until the commit when its folder is yet to be created or
    /// it is written through.
    ///
    /// # Errors
    /// [`FormatError::Output`] as [`Outputs::declare`]; [`FormatError::Io`] if the temporary
    /// file cannot be written.
    pub fn put(&mut self, dest: &Path, bytes: Vec<u8>) -> Result<(), FormatError> {
        let i = self.find(dest)?;
        let o = &mut self.outputs[i];
        match &o.target {
            Target::File(p) if parent(p).is_dir() => {
                let tmp = match o.tmp.take() {
                    Some(t) => t,
                    None => temp_name(p),
                };
                let r = (|| {
                    let mut f = std::fs::File::create(&tmp)?;
                    f.write_all(&bytes)?;
                    f.sync_all()
                })();
                if let Err(e) = r {
                    let _ = std::fs::remove_file(&tmp);
                    return Err(io(dest, e));
                }
                o.tmp = Some(tmp);
            }
            _ => o.held = Some(bytes),
        }
        Ok(())
    }

    /// A temporary path for a writer that writes files itself (meshes, images): write it there,
    /// and [`Outputs::commit`] moves it into place. The destination's folder must exist.
    ///
    /// # Errors
    /// As [`Outputs::declare`], and [`FormatError::Output`] for a destination written through or
    /// in a folder not yet created.
    pub fn temp_path(&mut self, dest: &Path) -> Result<PathBuf, FormatError> {
        let i = self.find(dest)?;
        let o = &mut self.outputs[i];
        match &o.target {
            Target::File(p) if parent(p).is_dir() => {
                let tmp = o.tmp.get_or_insert_with(|| temp_name(p)).clone();
                Ok(tmp)
            }
            Target::File(p) => {
                std::fs::create_dir_all(parent(p)).map_err(|e| io(dest, e))?;
                let tmp = o.tmp.get_or_insert_with(|| temp_name(p)).clone();
                Ok(tmp)
            }
            Target::Through(_) => Err(refuse(
                dest,
                "is not a regular file; this output can only be written to a file",
            )),
        }
    }

    /// Move every output into place: create the declared folders, write held bytes, rename the
    /// temporaries, write through special files.
    ///
    /// # Errors
    /// [`FormatError::Io`] naming the output that could not be put in place, or an output that
    /// was declared but never written.
    pub fn commit(mut self) -> Result<(), FormatError> {
        for o in &self.outputs {
            if o.tmp.as_ref().is_none_or(|t| !t.exists()) && o.held.is_none() {
                return Err(refuse(&o.dest, "was declared but never written (a bug)"));
            }
        }
        for d in &self.dirs {
            std::fs::create_dir_all(d).map_err(|e| io(d, e))?;
        }
        for o in &mut self.outputs {
            match &o.target {
                Target::Through(p) => {
                    let bytes = match (&o.held, &o.tmp) {
                        (Some(b), _) => b.clone(),
                        (None, Some(t)) => std::fs::read(t).map_err(|e| io(&o.dest, e))?,
                        (None, None) => Vec::new(),
                    };
                    let mut f = std::fs::OpenOptions::new()
                        .write(true)
                        .open(p)
                        .map_err(|e| io(&o.dest, e))?;
                    f.write_all(&bytes).map_err(|e| io(&o.dest, e))?;
                    f.flush().map_err(|e| io(&o.dest, e))?;
                }
                Target::File(p) => {
                    if let Some(bytes) = o.held.take() {
                        let tmp = temp_name(p);
                        let r = (|| {
                            let mut f = std::fs::File::create(&tmp)?;
                            f.write_all(&bytes)?;
                            f.sync_all()
                        })();
                        if let Err(e) = r {
                            let _ = std::fs::remove_file(&tmp);
                            return Err(io(&o.dest, e));
                        }
                        o.tmp = Some(tmp);
                    }
                    let tmp = o.tmp.as_ref().expect("checked above");
                    std::fs::rename(tmp, p).map_err(|e| io(&o.dest, e))?;
                    o.tmp = None;
                }
            }
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for Outputs {
    fn drop(&mut self) {
        for o in &self.outputs {
            if let Some(t) = &o.tmp {
                let _ = std::fs::remove_file(t);
            }
        }
    }
}

/// A fresh hidden temporary name beside `path`, ending as `path` does (writers that choose the
/// format by the extension see the right one): `DIR/.tofu-tmp-PID-N-NAME`.
fn temp_name(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let mut name = std::ffi::OsString::from(format!(
        ".tofu-tmp-{}-{}-",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    name.push(path.file_name().unwrap_or_default());
    parent(path).join(name)
}

/// A path made absolute and with `.` components removed, for comparing outputs that do not
/// exist yet; existing folders are canonicalised.
fn normalise(path: &Path) -> PathBuf {
    let dir = parent(path);
    let dir = std::fs::canonicalize(&dir).unwrap_or(dir);
    match path.file_name() {
        Some(n) => dir.join(n),
        None => dir,
    }
}

/// Write one output atomically (see [`Outputs`]): `bytes` go to a temporary beside `path`, then
/// are renamed onto it; special files are written through.
///
/// # Errors
/// As [`Outputs::put`] and [`Outputs::commit`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    let mut out = Outputs::new();
    out.put(path, bytes.to_vec())?;
    out.commit()
}
