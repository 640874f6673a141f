//! `gait check`: every file checked, a summary line each.

use std::io::Write;
use std::path::PathBuf;

use super::common::{plural, print};
use crate::lang;
use crate::Error;

/// `gait check`: every file is checked, each gets a summary line.
pub(super) fn check(files: &[PathBuf], phases: bool, opts: &lang::Options) -> Result<(), Error> {
    let mut failed = 0;
    let mut io_error = None;
    for file in files {
        let analysis =
            match lang::analyze_file(file, opts, &crate::import::load_robot).map_err(Error::from) {
                Ok(a) => a,
                Err(e @ Error::Io { .. }) => {
                    crate::errln!("error: {e}");
                    io_error = Some(e);
                    continue;
                }
                Err(e) => return Err(e),
            };
        let mut err = std::io::stderr().lock();
        let _ = err.write_all(analysis.render().as_bytes());
        let (errors, warnings) = (analysis.errors(), analysis.warnings());
        if errors > 0 {
            failed += 1;
            let mut line = format!("{}: {}", file.display(), plural(errors, "error"));
            if warnings > 0 {
                line += &format!(", {}", plural(warnings, "warning"));
            }
            let _ = writeln!(err, "{line}");
        } else {
            drop(err);
            let mut line = format!("{}: ok", file.display());
            if warnings > 0 {
                line += &format!(", {}", plural(warnings, "warning"));
            }
            line.push('\n');
            if phases {
                if let Some(p) = &analysis.program {
                    line += &p.to_string();
                }
            }
            print(&line)?;
        }
    }
    match (io_error, failed) {
        (Some(e), _) => Err(Error::Reported(e.exit_code())),
        (None, 0) => Ok(()),
        (None, n) => Err(Error::Script(n)),
    }
}
