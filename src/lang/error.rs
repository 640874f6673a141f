//! What can stop the language front end before it has diagnostics to show:
//! the main gait file cannot be read, or the robot file the program asks
//! for cannot be loaded. Everything wrong inside a gait file is a
//! [`Diagnostic`](super::Diagnostic), not an error.

use std::fmt;
use std::path::PathBuf;

use crate::input::files::FileError;
use crate::input::DescriptionError;

#[derive(Debug)]
pub enum LangError {
    /// The main gait file: missing, not a regular file, past the size
    /// limit, or not UTF-8.
    Read { path: PathBuf, error: FileError },
    /// The robot file (`--robot` or the `robot` setting), from the caller's
    /// loader.
    Robot(DescriptionError),
}

impl fmt::Display for LangError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LangError::Read { path, error } => write!(f, "{}: {error}", path.display()),
            LangError::Robot(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for LangError {}

impl From<DescriptionError> for LangError {
    fn from(e: DescriptionError) -> Self {
        LangError::Robot(e)
    }
}

/// Both are input errors, exit code 2, as before lang had its own type.
impl From<LangError> for crate::Error {
    fn from(e: LangError) -> Self {
        match e {
            LangError::Read {
                path,
                error: FileError::Io(error),
            } => crate::Error::Io { path, error },
            LangError::Read { path, error } => crate::Error::Io {
                path,
                error: std::io::Error::other(error),
            },
            LangError::Robot(e) => crate::Error::Description(e),
        }
    }
}
