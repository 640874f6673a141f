//! The errors a `gait` command can end with, and their exit codes.

use std::fmt;
use std::path::PathBuf;

use crate::input::DescriptionError;

/// Exit codes, as documented in the README: 0 success, 1 the user's gait
/// program is wrong or the walk failed (diagnostics, a fall), 2 usage, I/O,
/// robot file, physics engine or hardware trouble.
pub mod exit {
    pub const OK: i32 = 0;
    pub const SCRIPT: i32 = 1;
    pub const USAGE_IO_HARDWARE: i32 = 2;
}

#[derive(Debug)]
pub enum Error {
    /// A robot file (TOML or URDF, or its overlay) or a world file.
    Description(DescriptionError),
    Ode(ode::OdeError),
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    Usage(String),
    /// The simulation produced NaN or exploded.
    Diverged(String),
    /// Diagnostics were already printed; the count of files or walks that failed.
    Script(usize),
    /// The servo bus or another device failed.
    Hardware(String),
    /// Already printed; just exit with this code.
    Reported(i32),
}

impl Error {
    /// An input that could not be read, or an output not written.
    pub fn file(path: &std::path::Path, e: crate::input::files::FileError) -> Error {
        let error = match e {
            crate::input::files::FileError::Io(error) => error,
            other => std::io::Error::other(other.to_string()),
        };
        Error::Io {
            path: path.to_path_buf(),
            error,
        }
    }

    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Script(_) | Error::Diverged(_) => exit::SCRIPT,
            Error::Reported(code) => *code,
            Error::Description(_)
            | Error::Ode(_)
            | Error::Io { .. }
            | Error::Usage(_)
            | Error::Hardware(_) => exit::USAGE_IO_HARDWARE,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Description(e) => e.fmt(f),
            Error::Ode(e) => write!(f, "physics engine: {e}"),
            Error::Io { path, error } => write!(f, "{}: {error}", path.display()),
            Error::Usage(m) | Error::Diverged(m) => f.write_str(m),
            Error::Hardware(m) => write!(f, "robot: {m}"),
            Error::Reported(code) => write!(f, "failed (exit code {code})"),
            Error::Script(n) => write!(
                f,
                "could not run the gait program because of {n} previous error{}",
                if *n == 1 { "" } else { "s" }
            ),
        }
    }
}

impl std::error::Error for Error {}

impl From<DescriptionError> for Error {
    fn from(e: DescriptionError) -> Self {
        Error::Description(e)
    }
}

impl From<ode::OdeError> for Error {
    fn from(e: ode::OdeError) -> Self {
        Error::Ode(e)
    }
}
