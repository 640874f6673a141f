//! `gait import openshc`: an OpenSHC gait file as a `.gait` file.

use super::args;
use std::path::Path;

use super::common::{plural, print};
use crate::lang;
use crate::Error;

/// `gait import openshc`: the gait file on stdout, its notes on stderr.
pub(super) fn import_openshc(c: &args::OpenshcCmd) -> Result<(), Error> {
    let bad = |what: &str, v: f64, rule: &str| {
        Error::Usage(format!(
            "--{what} must be {rule} and finite, got {}",
            crate::number::readable(v)
        ))
    };
    // Up to 100 Hz: a phase is then still 2.5 ms or more, far above what
    // the file's 6 decimals can write.
    if !(c.step_frequency > 0.0 && c.step_frequency <= 100.0) {
        return Err(Error::Usage(format!(
            "--step-frequency must be above 0 and at most 100 Hz, got {}",
            crate::number::readable(c.step_frequency)
        )));
    }
    if !(c.stride > 0.0 && c.stride.is_finite()) {
        return Err(bad("stride", c.stride, "above zero"));
    }
    if !(c.clearance >= 0.0 && c.clearance.is_finite()) {
        return Err(bad("clearance", c.clearance, "0 or more"));
    }
    if c.cycles == 0 {
        return Err(Error::Usage("--cycles must be 1 or more".into()));
    }
    let file_error = |problem: String| {
        Error::Usage(format!("OpenSHC gait file {}: {problem}", c.file.display()))
    };
    let bytes = crate::input::files::read_limited(&c.file, crate::input::files::limit::TOML)
        .map_err(|e| Error::file(&c.file, e))?;
    let text = crate::input::files::text_of(bytes).map_err(|e| file_error(e.to_string()))?;
    let mut gaits = crate::import::openshc::parse(&text).map_err(file_error)?;
    if let Some(name) = &c.gait {
        let known: Vec<String> = gaits.iter().map(|g| g.key.clone()).collect();
        gaits.retain(|g| g.key == *name || crate::import::openshc::name_of(&g.key) == *name);
        if gaits.is_empty() {
            return Err(file_error(format!(
                "no gait `{name}`: it has {}",
                known.join(", ")
            )));
        }
    }
    let opts = crate::import::openshc::ImportOptions {
        step_frequency: c.step_frequency,
        stride: c.stride * 1e-3,
        clearance: c.clearance * 1e-3,
        cycles: c.cycles,
    };
    let out = crate::import::openshc::gait_file(&c.file.display().to_string(), &gaits, &opts);
    // Checked as `gait check` checks it (on the default hexapod): a file
    // that does not check is not printed, and its errors are the program's
    // (exit 1, as for `gait check`).
    let name = format!("<import of {}>", c.file.display());
    let dir = c.file.parent().unwrap_or(Path::new(""));
    let analysis = lang::analyze_text(
        &name,
        &out,
        dir,
        &lang::Options::default(),
        &crate::import::load_robot,
    )?;
    crate::err!("{}", analysis.render());
    let errors = analysis.errors();
    if errors > 0 {
        crate::errln!(
            "error: the gait file imported from {} does not check ({}, above, as `gait check` \
             would give them): it is not printed",
            c.file.display(),
            plural(errors, "error")
        );
        return Err(Error::Script(errors));
    }
    print(&out)
}
