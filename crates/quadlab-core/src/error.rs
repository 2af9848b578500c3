//! One error type for every reader and command of the core.
//!
//! Messages follow the contract's rule (FORMATS §3, §5): they name the file
//! and the line and column (`file:line:col: ...`), or the key
//! (`file: key 'effects.motor_lag.tau_m': ...`). Line numbers count the file's
//! physical lines from 1, header and comments included.

use std::fmt;

/// An error with a message fit to show a user as it is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error {
    msg: String,
}

/// Result with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// A plain message.
    pub fn msg(msg: impl Into<String>) -> Self {
        Error { msg: msg.into() }
    }

    /// `source:line:col: msg` (line and column from 1).
    pub fn at(source: &str, line: usize, col: usize, msg: impl fmt::Display) -> Self {
        Error {
            msg: format!("{source}:{line}:{col}: {msg}"),
        }
    }

    /// `source:line: msg`, for faults of a whole line.
    pub fn at_line(source: &str, line: usize, msg: impl fmt::Display) -> Self {
        Error {
            msg: format!("{source}:{line}: {msg}"),
        }
    }

    /// `source: key 'key': msg`.
    pub fn key(source: &str, key: &str, msg: impl fmt::Display) -> Self {
        Error {
            msg: format!("{source}: key '{key}': {msg}"),
        }
    }

    /// `source: msg`.
    pub fn in_file(source: &str, msg: impl fmt::Display) -> Self {
        Error {
            msg: format!("{source}: {msg}"),
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.msg
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.msg)
    }
}

impl std::error::Error for Error {}
