//! The error of every reader and writer of this crate.

use std::path::PathBuf;

/// A file that could not be read, parsed or written. `Display` is one line naming the file.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The operating system refused to read or write the file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// The file's content is not what the format allows.
    #[error("{}: {}{message}", path.display(), line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The 1-based line, for text formats.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// An output was refused before anything was written (it would overwrite an input, it is
    /// listed twice, or its folder does not exist).
    #[error("{}: {message}", path.display())]
    Output {
        /// The output's path.
        path: PathBuf,
        /// Why it was refused.
        message: String,
    },
}

impl FormatError {
    /// A parse error in `path` (at 1-based `line` if given).
    pub fn parse(
        path: impl Into<PathBuf>,
        line: Option<usize>,
        message: impl Into<String>,
    ) -> Self {
        FormatError::Parse {
            path: path.into(),
            line,
            message: message.into(),
        }
    }

    /// Whether this is an operating-system error (Python's `OSError`) rather than bad content
    /// (`ValueError`).
    pub fn is_io(&self) -> bool {
        matches!(self, FormatError::Io { .. })
    }
}

/// Read a whole file, naming it in the error.
pub(crate) fn read_bytes(path: &std::path::Path) -> Result<Vec<u8>, FormatError> {
    std::fs::read(path).map_err(|source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The file's bytes as UTF-8 text.
pub(crate) fn text<'a>(bytes: &'a [u8], path: &std::path::Path) -> Result<&'a str, FormatError> {
    std::str::from_utf8(bytes)
        .map_err(|e| FormatError::parse(path, None, format!("not UTF-8 text ({e})")))
}

/// The lowercase extension of a path (empty if none).
pub(crate) fn ext(path: &std::path::Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// A piece of the input as an error message shows it, on one line: control characters (line feed,
/// carriage return, NUL, escape, ...) and the Unicode line and paragraph separators escaped as Rust
/// writes them (`\r`, `\0`, `\u{1b}`), and at most 40 characters kept, then `...`.
pub(crate) fn show(token: &str) -> String {
    let mut out = String::new();
    for (i, c) in token.chars().enumerate() {
        if i == 40 {
            out.push_str("...");
            break;
        }
        if c.is_control() || c == '\u{2028}' || c == '\u{2029}' {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    out
}

/// Another library's message (npyz's may span lines, and quote the file) on one line: every run
/// of whitespace and control characters becomes one space, and at most 200 characters are kept.
pub(crate) fn one_line(message: &str) -> String {
    let words: Vec<&str> = message
        .split(|c: char| c.is_whitespace() || c.is_control())
        .filter(|w| !w.is_empty())
        .collect();
    let joined = words.join(" ");
    if joined.chars().count() > 200 {
        let cut: String = joined.chars().take(200).collect();
        format!("{cut}...")
    } else {
        joined
    }
}
