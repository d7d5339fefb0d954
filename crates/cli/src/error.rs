//! The command line's error: one line of text for the user, and a non-zero exit code.

use std::fmt;

/// An error to report to the user as `error: <message>`.
#[derive(Debug)]
pub struct CliError {
    message: String,
    usage: bool,
}

impl CliError {
    /// An error with this message.
    pub fn new(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            usage: false,
        }
    }

    /// A usage error: an option's value out of its domain, or options that cannot go together
    /// (exit code 2, as for the command lines clap refuses).
    pub fn usage(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            usage: true,
        }
    }

    /// The same error with `prefix: ` before its message (a usage error stays one).
    pub fn within(self, prefix: &str) -> Self {
        CliError {
            message: format!("{prefix}: {}", self.message),
            usage: self.usage,
        }
    }

    /// The process exit code: 2 for usage errors, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        if self.usage {
            2
        } else {
            1
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}

macro_rules! from_error {
    ($($t:ty),*) => {$(
        impl From<$t> for CliError {
            fn from(e: $t) -> Self {
                CliError::new(e.to_string())
            }
        }
    )*};
}

from_error!(
    tofu_formats::FormatError,
    tofu_pipeline::PipelineError,
    tofu_render::RenderError,
    tofu_geometry::GeometryError,
    tofu_persistence::PersistenceError,
    tofu_optim::OptimError,
    tofu_topo::TopoError,
    tofu_fmaps::FmapError,
    std::io::Error,
    serde_json::Error
);
