//! The gait language: `parse` (pest → AST), `load` (files and `use`),
//! `check` (names, units, legs, durations), `compile` (→ [`Program`]) and
//! `verify` (support polygon and reach against the robot). [`analyze_file`]
//! and [`analyze_text`] run them all and collect every diagnostic.

pub mod ast;
pub mod check;
pub mod checked;
pub mod compile;
pub mod diagnostic;
pub mod error;
pub mod expand;
pub mod load;
pub mod parse;
pub mod program;
pub mod ratio;
pub mod rehearse;
pub mod sequence;
pub mod settings;
pub mod span;
pub mod steps;
pub mod units;
pub mod verify;

use std::path::{Path, PathBuf};

pub use diagnostic::{render_all, Diagnostic, Severity};
pub use error::LangError;
pub use program::{LegState, Phase, PhaseKind, Program, Step, Walk};
pub use settings::Settings;
pub use span::{FileId, Sources, Span};

use crate::input::DescriptionError;
use crate::robot::Robot;

/// Loads the robot file a program asks for (`--robot`, or its `robot`
/// setting, relative to the gait file). The caller chooses how: the CLI
/// passes `&crate::import::load_robot`; lang itself reads no robot file.
pub type RobotLoader<'a> = &'a dyn Fn(&Path) -> Result<Robot, DescriptionError>;

/// Everything a check of one program found.
#[derive(Debug)]
pub struct Analysis {
    pub sources: Sources,
    /// The program, if there were no errors.
    pub program: Option<Program>,
    pub diagnostics: Vec<Diagnostic>,
    /// The robot the program was checked against.
    pub robot: Robot,
    /// The robot file it was read from (the options' or the program's
    /// `robot`), if not the default hexapod.
    pub robot_file: Option<PathBuf>,
}

impl Analysis {
    pub fn errors(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.is_error()).count()
    }

    pub fn warnings(&self) -> usize {
        self.diagnostics.len() - self.errors()
    }

    /// Every file the program was read from: the main file, each `use`d
    /// one, and the robot file.
    pub fn input_files(&self) -> Vec<PathBuf> {
        let mut files = self.sources.paths();
        files.extend(self.robot_file.clone());
        files
    }

    /// All diagnostics, rendered, errors first.
    pub fn render(&self) -> String {
        render_all(&self.diagnostics, &self.sources)
    }
}

/// Options that come from outside the file: the CLI or the REPL.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// A robot file that replaces the program's `robot` setting.
    pub robot: Option<PathBuf>,
    /// `NAME=VALUE` settings over every file and gait setting.
    pub overrides: Vec<String>,
    /// Where the main file's text comes from instead of the file itself
    /// (`gait optimize`'s variants): the file still names it, and its paths
    /// are still relative to the file's folder.
    pub source: Option<PathBuf>,
}

/// Parses `NAME=VALUE` overrides (each its own source, named `--set`).
pub fn parse_overrides(
    overrides: &[String],
    sources: &mut Sources,
) -> (Vec<ast::Setting>, Vec<Diagnostic>) {
    let mut out = Vec::new();
    let mut diags = Vec::new();
    for o in overrides {
        let text = o.replacen('=', " ", 1);
        let id = sources.add("--set", text.clone());
        let whole = Span::new(id, 0, text.len());
        match parse::parse(id, &text) {
            Ok(f) => match f.items.as_slice() {
                [ast::Item::Setting(s)] => {
                    if let Err(d) = Settings::default().apply(s, true) {
                        diags.push(d);
                    } else {
                        out.push(s.clone());
                    }
                }
                _ => diags.push(
                    Diagnostic::error(whole, format!("`--set {o}` is not a setting"))
                        .help("write NAME=VALUE, e.g. `--set kx=0.1` or `--set stride=20mm`"),
                ),
            },
            Err(d) => {
                diags.push(d.help("write NAME=VALUE, e.g. `--set kx=0.1` or `--set stride=20mm`"))
            }
        }
    }
    (out, diags)
}

/// Checks and compiles the gait file at `path`, against the robot that
/// `robots` loads (or the built-in hexapod when the program names none).
pub fn analyze_file(
    path: &Path,
    opts: &Options,
    robots: RobotLoader<'_>,
) -> Result<Analysis, LangError> {
    let mut sources = Sources::new();
    let (overrides, mut diags) = parse_overrides(&opts.overrides, &mut sources);
    let (loaded, load_diags) = match &opts.source {
        None => load::load(path, &mut sources),
        Some(src) => load::read_main(src).map(|text| load::load_as(path, text, &mut sources)),
    }
    .map_err(|error| LangError::Read {
        path: opts.source.clone().unwrap_or_else(|| path.to_path_buf()),
        error,
    })?;
    diags.extend(load_diags);
    let walks = walks_anything(&loaded);
    let main = loaded.modules[0].file;
    let mut analysis = finish(
        sources,
        loaded,
        overrides,
        diags,
        opts,
        path.parent().unwrap_or(Path::new("")),
        robots,
    )?;
    // Only when all else is right: an error says enough.
    if !walks && analysis.errors() == 0 {
        analysis.diagnostics.push(
            Diagnostic::warning(
                Span::new(main, 0, 0),
                "nothing to walk: this file has no `walk`",
            )
            .help("add one, e.g. `walk tripod 5 cycles` (a file of gaits that others `use` needs none)"),
        );
    }
    Ok(analysis)
}

/// Whether the main file has a `walk` statement. (Only files get the
/// warning: the REPL's session has none until the user walks.)
fn walks_anything(loaded: &load::Loaded) -> bool {
    loaded.modules[0]
        .ast
        .items
        .iter()
        .any(|i| matches!(i, ast::Item::Walk(_) | ast::Item::Repeat(_)))
}

/// Checks and compiles source text (the REPL's, or a test's); `use` and
/// `robot` paths are relative to `dir`.
pub fn analyze_text(
    name: &str,
    text: &str,
    dir: &Path,
    opts: &Options,
    robots: RobotLoader<'_>,
) -> Result<Analysis, LangError> {
    let mut sources = Sources::new();
    let (overrides, mut diags) = parse_overrides(&opts.overrides, &mut sources);
    let (loaded, load_diags) = load::load_text(name, text, dir, &mut sources);
    diags.extend(load_diags);
    finish(sources, loaded, overrides, diags, opts, dir, robots)
}

fn finish(
    sources: Sources,
    loaded: load::Loaded,
    overrides: Vec<ast::Setting>,
    mut diags: Vec<Diagnostic>,
    opts: &Options,
    dir: &Path,
    robots: RobotLoader<'_>,
) -> Result<Analysis, LangError> {
    let (checked, check_diags) = check::check(&loaded, &sources, &overrides);
    diags.extend(check_diags);
    let robot_file = opts.robot.clone().or_else(|| {
        checked
            .as_ref()
            .and_then(|c| c.file_settings.robot.as_ref())
            .map(|r| dir.join(r))
    });
    let robot = match &robot_file {
        Some(p) => robots(p)?,
        None => Robot::default_hexapod(),
    };
    let mut program = None;
    if let Some(checked) = checked {
        let p = compile::compile(&checked, &robot, &sources);
        let mut found = verify::verify(&p, &robot);
        let mut failed = found.iter().any(Diagnostic::is_error);
        // The second pass: the walks that pass at the phases' ends,
        // rehearsed on the engine's plan between them.
        if !failed {
            let (rehearsed, any) = rehearsals(&checked, &p, &robot);
            found.extend(rehearsed);
            failed = any;
        }
        if failed {
            diags.extend(stride_diagnostics(&checked, &p, &robot));
        }
        diags.extend(found);
        program = Some(p);
    }
    if diags.iter().any(Diagnostic::is_error) {
        program = None;
    }
    // A gait checked again for a walk's own settings, and a walk in a
    // `repeat`, find the same things again: each is said once.
    let mut said = std::collections::HashSet::new();
    diags.retain(|d| said.insert((d.span, d.message.clone())));
    Ok(Analysis {
        sources,
        program,
        diagnostics: diags,
        robot,
        robot_file,
    })
}

/// The walks the engine's plan cannot walk, rehearsed (`rehearse`): an
/// error at each walk statement whose stride is not the cause alone (that
/// one gets its error at the stride, from [`stride_diagnostics`]), and
/// whether any walk failed. A walk is rehearsed once per statement, as it
/// is verified.
fn rehearsals(
    checked: &check::Checked,
    program: &Program,
    robot: &Robot,
) -> (Vec<Diagnostic>, bool) {
    let (mut out, mut failed) = (Vec::new(), false);
    let mut seen = std::collections::HashSet::new();
    for (step, walk) in checked.steps.iter().zip(&program.steps) {
        let (check::CheckedStep::Walk { .. }, Step::Walk(w)) = (step, walk) else {
            continue;
        };
        if !seen.insert(w.span) || (!w.settings.balance && !w.has_recovery()) {
            continue;
        }
        let Some(why) = rehearse::rehearse(w, robot) else {
            continue;
        };
        failed = true;
        if verify::longest_stride(w, robot).is_some() {
            // The stride's own error says it, with the stride that walks.
            continue;
        }
        let help = if w.settings.turn != 0.0 {
            "turn less a cycle: the turn takes the legs out of reach".to_string()
        } else if w.settings.body.values().iter().any(Option::is_some) {
            "bring the walk's body pose (its `body_` settings, or the `pose` before it) nearer the stance".to_string()
        } else {
            "lower the clearance, or lengthen the phases".to_string()
        };
        out.push(
            Diagnostic::error(w.span, format!("`walk {}` cannot be walked: {why}", w.gait))
                .label("rehearsed on the engine's plan")
                .note("every control period of two cycles, with the trunk where the balance controller moves it")
                .help(help),
        );
    }
    (out, failed)
}

/// For each walk that fails its geometry only because of its stride, an
/// error at the stride (where it was set: the gait, a file, `--set`; else
/// at the walk) that says the longest stride that fits.
fn stride_diagnostics(
    checked: &check::Checked,
    program: &Program,
    robot: &Robot,
) -> Vec<Diagnostic> {
    let mut out: Vec<Diagnostic> = Vec::new();
    // One search per statement (see `verify::verify`).
    let mut searched = std::collections::HashSet::new();
    for (step, walk) in checked.steps.iter().zip(&program.steps) {
        let (check::CheckedStep::Walk { gait, .. }, Step::Walk(w)) = (step, walk) else {
            continue;
        };
        if !searched.insert(w.span) {
            continue;
        }
        // Balance off and no recovery: the trunk never follows, which its
        // own warning says; any stride fails given cycles enough.
        if !w.settings.balance && !w.has_recovery() {
            continue;
        }
        let Some(longest) = verify::longest_stride(w, robot) else {
            continue;
        };
        let stride_span = match step {
            check::CheckedStep::Walk {
                variant: Some(v), ..
            } => v.stride_span,
            _ => checked.gaits[*gait].stride_span,
        };
        // Floored to the tenth of a millimetre shown, so the stride shown fits.
        let shown = (longest * 1e4).floor() / 10.0;
        let d = Diagnostic::error(
            stride_span.unwrap_or(w.span),
            format!(
                "the stride of `{}` ({:.1} mm) is too long for this robot: the longest that fits is {shown:.1} mm",
                w.gait,
                crate::number::readable(w.settings.stride * 1e3),
            ),
        )
        .label(if stride_span.is_some() {
            "too long"
        } else {
            "with the default `stride`"
        })
        .note(format!(
            "found by the same checks as the errors at the phases and the rehearsal of `walk {}`",
            w.gait
        ))
        .help(format!("write `stride {shown:.1} mm` or less"));
        if !out
            .iter()
            .any(|o| o.span == d.span && o.message == d.message)
        {
            out.push(d);
        }
    }
    out
}
