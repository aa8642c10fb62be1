//! The library's error type. Input errors name the file (and the line and column where the
//! input has them); the CLI maps them to exit code 2 and everything else to 1.

use std::fmt;
use std::path::{Path, PathBuf};

/// Everything that can go wrong in lightcuts.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a scene file, mesh, material, texture or image that cannot be used, or an
    /// output path that cannot be written. `line` and `column` are 1-based.
    #[error("{}", Located { path, line: *line, column: *column, message })]
    Input {
        /// The offending file.
        path: PathBuf,
        /// 1-based line, where the format has lines.
        line: Option<usize>,
        /// 1-based column, where known.
        column: Option<usize>,
        /// What is wrong, in words a user can act on.
        message: String,
    },
    /// A command-line value that makes no sense (a crop outside the image, zero threads).
    #[error("{0}")]
    Usage(String),
    /// Embree reported an error (out of memory, an unsupported CPU, a bug of ours).
    #[error("embree: {0}")]
    Embree(String),
    /// Anything else that is not the user's fault (a failed write after the checks passed).
    #[error("internal error: {0}")]
    Internal(String),
}

impl Error {
    /// An input error about a whole file.
    pub fn file(path: impl AsRef<Path>, message: impl Into<String>) -> Self {
        Error::Input {
            path: path.as_ref().to_path_buf(),
            line: None,
            column: None,
            message: message.into(),
        }
    }

    /// An input error at a 1-based line of a file.
    pub fn at_line(path: impl AsRef<Path>, line: usize, message: impl Into<String>) -> Self {
        Error::Input {
            path: path.as_ref().to_path_buf(),
            line: Some(line),
            column: None,
            message: message.into(),
        }
    }

    /// The process exit code for this error: 2 for bad input or usage, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input { .. } | Error::Usage(_) => 2,
            Error::Embree(_) | Error::Internal(_) => 1,
        }
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

struct Located<'a> {
    path: &'a Path,
    line: Option<usize>,
    column: Option<usize>,
    message: &'a str,
}

impl fmt::Display for Located<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        write!(f, ": {}", self.message)
    }
}
