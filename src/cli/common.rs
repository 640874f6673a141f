//! What the commands share: loading a world or robot, compiling a gait file
//! (its diagnostics printed), printing that a closed pipe cannot break.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::lang;
use crate::robot::Robot;
use crate::Error;

/// The world of `--world`, loaded and checked (the flat floor without one).
pub(crate) fn load_world(path: Option<&Path>) -> Result<crate::world::World, Error> {
    match path {
        Some(p) => Ok(crate::world::World::load(p)?),
        None => Ok(crate::world::World::flat()),
    }
}

pub(super) fn load_robot(path: Option<&Path>) -> Result<Robot, Error> {
    match path {
        Some(p) => Ok(crate::import::load_robot(p)?),
        None => Ok(Robot::default_hexapod()),
    }
}

/// Writes to stdout; a closed pipe (`gait … | head`) is not an error.
pub(super) fn print(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::Io {
            path: PathBuf::from("<stdout>"),
            error: e,
        }),
        _ => Ok(()),
    }
}

pub(super) fn plural(n: usize, word: &str) -> String {
    format!("{n} {word}{}", if n == 1 { "" } else { "s" })
}

/// Checks a gait file; prints its diagnostics; the program if it has no error.
pub(super) fn compile(
    file: &Path,
    opts: &lang::Options,
) -> Result<(lang::Analysis, lang::Program), Error> {
    let mut analysis = lang::analyze_file(file, opts, &crate::import::load_robot)?;
    crate::err!("{}", analysis.render());
    match analysis.program.take() {
        Some(p) => Ok((analysis, p)),
        None => {
            crate::errln!("{}: {}", file.display(), plural(analysis.errors(), "error"));
            Err(Error::Script(analysis.errors()))
        }
    }
}

/// Where a span is, as `file:line`.
pub(super) fn place(sources: &lang::Sources, span: lang::Span) -> String {
    let (line, _) = sources.line_col(span.file, span.start);
    format!("{}:{line}", sources.path(span.file).display())
}
