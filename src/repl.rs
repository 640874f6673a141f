//! `gait repl`: the language at a prompt, plus commands to run, step, show,
//! plot and save. [`Session`] holds the state and executes one input at a
//! time (testable without a terminal); [`main`] drives it with rustyline on
//! a terminal, or line by line when stdin is piped.
//!
//! The session keeps its definitions (gaits, groups, `use`) as chunks of
//! source — typing a gait again replaces it — and its settings as overrides
//! (a setting typed at the prompt is the same as `:set`). Every `walk` or
//! `:run` starts a fresh simulation: runs are deterministic, so `:back`
//! replays from the start.

use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{BufRead, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use rustyline::completion::{Completer, FilenameCompleter, Pair};
use rustyline::error::ReadlineError;
use rustyline::highlight::{CmdKind, Highlighter};
use rustyline::hint::Hinter;
use rustyline::history::DefaultHistory;
use rustyline::validate::{ValidationContext, ValidationResult, Validator};
use rustyline::{Context, Editor, Helper};

use crate::engine::{Engine, Outcome, RunOptions, RunReport, TraceRow};
use crate::lang::{self, ast, settings::SPECS, Program};
use crate::report;

/// Commands, their arguments and what they do (`:help`).
pub const COMMANDS: &[(&str, &str, &str)] = &[
    (":load", "FILE", "use the gaits and groups of FILE"),
    (":reload", "", "re-read the loaded files"),
    (
        ":run",
        "[GAIT [N cycles]]",
        "run GAIT, or the last walks again",
    ),
    (
        ":step",
        "[N]",
        "advance the paused simulation N control periods (1)",
    ),
    (":phase", "", "advance to the next phase boundary"),
    (":back", "", "return to the previous phase boundary"),
    (
        ":show",
        "cog|polygon|contacts|joints|metrics|settings|phases|gaits",
        "show a part of the state",
    ),
    (":set", "NAME = VALUE", "change a setting of every gait"),
    (
        ":plot",
        "FILE.svg",
        "plot the last run's error and footfalls",
    ),
    (":trace", "FILE.csv", "write the last run's trace"),
    (":save", "FILE", "write the session as a gait file"),
    (":reset", "", "forget every definition, setting and run"),
    (":help", "[CMD]", "list the commands, or explain one"),
    (":quit", "", "leave (Ctrl-D does too)"),
];

const SHOW: [&str; 8] = [
    "cog", "polygon", "contacts", "joints", "metrics", "settings", "phases", "gaits",
];
const KEYWORDS: [&str; 12] = [
    "gait",
    "phase",
    "recovery",
    "group",
    "walk",
    "stand",
    "use",
    "for",
    "cycles",
    "on",
    "off",
    "transitions",
];

/// A paused simulation for `:step`, `:phase` and `:back`.
struct Stepper {
    program: Program,
    robot: crate::robot::Robot,
    engine: Engine,
    /// Periods at which a phase (or segment) began, in order.
    boundaries: Vec<u64>,
    key: (u8, u16, u16),
}

/// One REPL session.
pub struct Session {
    chunks: Vec<(String, String)>,
    overrides: BTreeMap<String, String>,
    loaded: Vec<PathBuf>,
    dir: PathBuf,
    last_walks: Vec<String>,
    last_program: Option<Program>,
    last_report: Option<RunReport>,
    stepper: Option<Stepper>,
    interrupt: Arc<AtomicBool>,
    /// Names for completion, shared with the line editor.
    pub names: Rc<RefCell<Vec<String>>>,
    inputs: usize,
}

/// What executing one input did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Status {
    Ok,
    Failed,
    Quit,
}

fn key_of(row: &TraceRow) -> (u8, u16, u16) {
    (row.segment, row.walk, row.phase)
}

impl Session {
    pub fn new(dir: &Path, interrupt: Arc<AtomicBool>) -> Session {
        Session {
            chunks: Vec::new(),
            overrides: BTreeMap::new(),
            loaded: Vec::new(),
            dir: dir.to_path_buf(),
            last_walks: Vec::new(),
            last_program: None,
            last_report: None,
            stepper: None,
            interrupt,
            names: Rc::new(RefCell::new(Vec::new())),
            inputs: 0,
        }
    }

    /// The session's definitions as gait source, followed by `statements`.
    fn source(&self, statements: &[String]) -> String {
        let mut s = String::new();
        for f in &self.loaded {
            let _ = writeln!(s, "use \"{}\"", f.display());
        }
        for (_, text) in &self.chunks {
            s.push_str(text);
            s.push('\n');
        }
        for st in statements {
            s.push_str(st);
            s.push('\n');
        }
        s
    }

    fn options(&self) -> lang::Options {
        lang::Options {
            robot: None,
            overrides: self
                .overrides
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect(),
        }
    }

    /// Checks the session with `statements`; prints diagnostics to `out`.
    fn analyze(&mut self, statements: &[String], out: &mut String) -> Option<lang::Analysis> {
        match lang::analyze_text(
            "<repl>",
            &self.source(statements),
            &self.dir,
            &self.options(),
            &crate::robot::Robot::load,
        ) {
            Ok(a) => {
                out.push_str(&a.render());
                let mut names: Vec<String> = SPECS.iter().map(|s| s.name.to_string()).collect();
                if let Some(p) = &a.program {
                    names.extend(p.walks().map(|w| w.gait.clone()));
                }
                names.extend(self.chunks.iter().filter_map(|(k, _)| {
                    k.strip_prefix("gait ")
                        .or_else(|| k.strip_prefix("group "))
                        .map(String::from)
                }));
                *self.names.borrow_mut() = names;
                Some(a)
            }
            Err(e) => {
                let _ = writeln!(out, "error: {e}");
                None
            }
        }
    }

    /// Executes one input (a statement, a block, or a command) and appends
    /// what it prints to `out`.
    pub fn execute(&mut self, input: &str, out: &mut String) -> Status {
        let trimmed = input.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            return Status::Ok;
        }
        self.inputs += 1;
        if let Some(cmd) = trimmed.strip_prefix(':') {
            return self.command(cmd, out);
        }
        self.statements(input, out)
    }

    fn statements(&mut self, input: &str, out: &mut String) -> Status {
        let mut sources = lang::Sources::new();
        let id = sources.add("<repl>", input);
        let file = match lang::parse::parse(id, input) {
            Ok(f) => f,
            Err(d) => {
                out.push_str(&d.render(&sources));
                return Status::Failed;
            }
        };
        let text = |span: lang::Span| input[span.start..span.end].to_string();
        let saved = (self.chunks.clone(), self.overrides.clone());
        let mut runs = Vec::new();
        for item in &file.items {
            match item {
                ast::Item::Setting(s) => {
                    let value = text(s.value.span);
                    if let Err(d) = lang::Settings::default().apply(s, true) {
                        out.push_str(&d.render(&sources));
                        (self.chunks, self.overrides) = saved;
                        return Status::Failed;
                    }
                    self.overrides.insert(s.name.node.clone(), value);
                }
                ast::Item::Gait(g) => self.define(format!("gait {}", g.name.node), text(g.span)),
                ast::Item::Group(g) => self.define(format!("group {}", g.name.node), text(g.span)),
                ast::Item::Use(u) => {
                    self.define(format!("use {}", u.node), format!("use \"{}\"", u.node))
                }
                ast::Item::Walk(w) => runs.push(text(w.span)),
                ast::Item::Stand(s) => runs.push(text(s.span)),
                ast::Item::StrayPhase(p) => {
                    let d = lang::Diagnostic::error(
                        p.span,
                        "a phase must be inside a `gait NAME { ... }` block",
                    );
                    out.push_str(&d.render(&sources));
                    (self.chunks, self.overrides) = saved;
                    return Status::Failed;
                }
            }
        }
        // The whole session must still check, or the input is taken back.
        let Some(a) = self.analyze(&runs, out) else {
            (self.chunks, self.overrides) = saved;
            return Status::Failed;
        };
        if a.errors() > 0 {
            (self.chunks, self.overrides) = saved;
            return Status::Failed;
        }
        if runs.is_empty() {
            let defined: Vec<String> = file
                .items
                .iter()
                .filter_map(|i| match i {
                    ast::Item::Gait(g) => Some(format!("gait {}", g.name.node)),
                    ast::Item::Group(g) => Some(format!("group {}", g.name.node)),
                    ast::Item::Setting(s) => {
                        Some(format!("{} = {}", s.name.node, text(s.value.span)))
                    }
                    ast::Item::Use(u) => Some(format!("use \"{}\"", u.node)),
                    _ => None,
                })
                .collect();
            let _ = writeln!(out, "ok: {}", defined.join(", "));
            return Status::Ok;
        }
        self.run(runs, a, out)
    }

    fn define(&mut self, key: String, text: String) {
        match self.chunks.iter_mut().find(|(k, _)| *k == key) {
            Some(slot) => slot.1 = text,
            None => self.chunks.push((key, text)),
        }
    }

    /// Runs a checked program to its end, or until Ctrl-C.
    fn run(&mut self, statements: Vec<String>, a: lang::Analysis, out: &mut String) -> Status {
        let Some(program) = a.program else {
            return Status::Failed;
        };
        let mut engine = match Engine::new(
            &program,
            &a.robot,
            RunOptions {
                trace: true,
                profile: false,
            },
        ) {
            Ok(e) => e,
            Err(e) => {
                let _ = writeln!(out, "error: {e}");
                return Status::Failed;
            }
        };
        self.interrupt.store(false, Ordering::SeqCst);
        let mut interrupted = false;
        while !engine.finished() {
            if self.interrupt.swap(false, Ordering::SeqCst) {
                interrupted = true;
                break;
            }
            engine.period();
        }
        let t = engine.time();
        let report = engine.finish();
        let mut status = Status::Ok;
        if interrupted {
            let _ = writeln!(out, "interrupted at t = {t:.2} s; the walk so far:");
        }
        out.push_str(&report::table(&report.walks, false));
        for w in &report.walks {
            if let Some(warning) = w.chatter_warning() {
                let _ = writeln!(out, "{warning}");
            }
        }
        if let Outcome::Fell { t, reason, .. } = &report.outcome {
            let _ = writeln!(out, "error: the robot fell at t = {t:.2} s: {reason}");
            status = Status::Failed;
        }
        self.last_walks = statements;
        self.last_program = Some(program);
        self.last_report = Some(report);
        self.stepper = None;
        status
    }

    fn command(&mut self, cmd: &str, out: &mut String) -> Status {
        let (name, rest) = cmd.split_once(char::is_whitespace).unwrap_or((cmd, ""));
        let rest = rest.trim();
        let fail = |out: &mut String, msg: String| {
            let _ = writeln!(out, "error: {msg}");
            Status::Failed
        };
        match name {
            "quit" | "q" | "exit" => Status::Quit,
            "help" | "h" => {
                out.push_str(&help(rest));
                Status::Ok
            }
            "reset" => {
                *self = Session::new(&self.dir.clone(), Arc::clone(&self.interrupt));
                let _ = writeln!(out, "ok: the session is empty");
                Status::Ok
            }
            "load" => {
                if rest.is_empty() {
                    return fail(
                        out,
                        "`:load` needs a file: `:load gaits/tripod.gait`".into(),
                    );
                }
                let path = self.dir.join(rest);
                if !path.is_file() {
                    return fail(out, format!("cannot read `{rest}`: no such file"));
                }
                self.loaded.push(path);
                match self.analyze(&[], out) {
                    Some(a) if a.errors() == 0 => {
                        let _ = writeln!(out, "ok: loaded {rest}");
                        Status::Ok
                    }
                    _ => {
                        self.loaded.pop();
                        Status::Failed
                    }
                }
            }
            "reload" => match self.analyze(&[], out) {
                Some(a) if a.errors() == 0 => {
                    let _ = writeln!(out, "ok: reloaded {} file(s)", self.loaded.len());
                    self.stepper = None;
                    Status::Ok
                }
                _ => Status::Failed,
            },
            "set" => {
                let Some((n, v)) = rest.split_once('=') else {
                    return fail(
                        out,
                        "`:set` takes NAME = VALUE, e.g. `:set kx = 0.1`".into(),
                    );
                };
                self.statements(&format!("{} {}", n.trim(), v.trim()), out)
            }
            "run" => {
                let statements = if rest.is_empty() {
                    if self.last_walks.is_empty() {
                        return fail(
                            out,
                            "nothing to run yet: `walk GAIT N cycles`, or `:run GAIT`".into(),
                        );
                    }
                    self.last_walks.clone()
                } else {
                    let mut words = rest.split_whitespace();
                    let gait = words.next().unwrap_or_default();
                    let n = words.next().unwrap_or("1");
                    vec![format!("walk {gait} {n} cycles")]
                };
                match self.analyze(&statements, out) {
                    Some(a) if a.errors() == 0 => self.run(statements, a, out),
                    _ => Status::Failed,
                }
            }
            "step" | "phase" | "back" => self.step(name, rest, out),
            "show" => self.show(rest, out),
            "plot" | "trace" => {
                let Some(r) = &self.last_report else {
                    return fail(out, format!("nothing to {name} yet: run a walk first"));
                };
                if rest.is_empty() {
                    return fail(out, format!("`:{name}` needs a file name"));
                }
                let path = self.dir.join(rest);
                let written = if name == "plot" {
                    report::plot::svg(&r.trace, &r.windows)
                        .and_then(|svg| std::fs::write(&path, svg).map_err(|e| e.to_string()))
                } else {
                    std::fs::File::create(&path)
                        .and_then(|f| {
                            report::trace::write(&r.trace, &mut std::io::BufWriter::new(f))
                        })
                        .map_err(|e| e.to_string())
                };
                match written {
                    Ok(()) => {
                        let _ = writeln!(out, "ok: wrote {rest}");
                        Status::Ok
                    }
                    Err(e) => fail(out, format!("cannot write `{rest}`: {e}")),
                }
            }
            "save" => {
                if rest.is_empty() {
                    return fail(out, "`:save` needs a file name".into());
                }
                match std::fs::write(self.dir.join(rest), self.saved_file()) {
                    Ok(()) => {
                        let _ = writeln!(out, "ok: saved {rest}");
                        Status::Ok
                    }
                    Err(e) => fail(out, format!("cannot write `{rest}`: {e}")),
                }
            }
            other => {
                let known: Vec<&str> = COMMANDS.iter().map(|c| &c.0[1..]).collect();
                let hint = lang::diagnostic::did_you_mean(other, known.iter().copied())
                    .map(|m| format!("; did you mean `:{m}`?"))
                    .unwrap_or_else(|| "; `:help` lists the commands".into());
                fail(out, format!("unknown command `:{other}`{hint}"))
            }
        }
    }

    /// The session as a gait file: settings at file level, the definitions,
    /// and the last run's walks.
    pub fn saved_file(&self) -> String {
        let mut s = String::from("# Saved from a gait repl session.\n");
        for (k, v) in &self.overrides {
            let _ = writeln!(s, "{k} {v}");
        }
        s.push_str(&self.source(&self.last_walks));
        s
    }

    fn step(&mut self, name: &str, rest: &str, out: &mut String) -> Status {
        if self.stepper.is_none() {
            let Some(program) = self.last_program.clone() else {
                let _ = writeln!(out, "error: nothing to step through yet: run a walk first");
                return Status::Failed;
            };
            let Some(a) = self.analyze(&self.last_walks.clone(), out) else {
                return Status::Failed;
            };
            match Engine::new(&program, &a.robot, RunOptions::default()) {
                Ok(engine) => {
                    self.stepper = Some(Stepper {
                        program,
                        robot: a.robot,
                        engine,
                        boundaries: vec![0],
                        key: (0, 0, 0),
                    })
                }
                Err(e) => {
                    let _ = writeln!(out, "error: {e}");
                    return Status::Failed;
                }
            }
        }
        let s = self.stepper.as_mut().expect("made above");
        match name {
            "step" => {
                let n: u64 = match rest.parse() {
                    Ok(n) => n,
                    Err(_) if rest.is_empty() => 1,
                    Err(_) => {
                        let _ = writeln!(
                            out,
                            "error: `:step` takes a number of control periods, got `{rest}`"
                        );
                        return Status::Failed;
                    }
                };
                for _ in 0..n {
                    advance(s);
                }
            }
            "phase" => {
                let start = s.boundaries.len();
                while !s.engine.finished() && s.boundaries.len() == start {
                    advance(s);
                }
            }
            _ => {
                // Back to where the current phase began; if we are at that
                // very period already, to where the phase before it began.
                // The state shown after n periods is that of period n - 1.
                let shown = s.engine.periods().saturating_sub(1);
                let start = s
                    .boundaries
                    .iter()
                    .rev()
                    .copied()
                    .find(|&b| b <= shown)
                    .unwrap_or(0);
                let target = if start == shown {
                    s.boundaries
                        .iter()
                        .rev()
                        .copied()
                        .find(|&b| b < start)
                        .unwrap_or(0)
                } else {
                    start
                };
                let Ok(engine) = Engine::new(&s.program, &s.robot, RunOptions::default()) else {
                    return Status::Failed;
                };
                s.engine = engine;
                s.boundaries = vec![0];
                s.key = (0, 0, 0);
                while s.engine.periods() < target + 1 {
                    advance(s);
                }
            }
        }
        out.push_str(&state_line(&s.engine));
        Status::Ok
    }

    fn show(&mut self, what: &str, out: &mut String) -> Status {
        let row = self
            .stepper
            .as_ref()
            .and_then(|s| s.engine.last().copied())
            .or_else(|| {
                self.last_report
                    .as_ref()
                    .and_then(|r| r.trace.last().copied())
            });
        let mm = |v: f64| v * 1e3;
        match what {
            "metrics" => match &self.last_report {
                Some(r) => out.push_str(&report::table(&r.walks, true)),
                None => {
                    let _ = writeln!(out, "error: no walk has run yet");
                    return Status::Failed;
                }
            },
            "settings" => {
                let Some(a) = self.analyze(&self.last_walks.clone(), out) else {
                    return Status::Failed;
                };
                let s = a
                    .program
                    .as_ref()
                    .and_then(|p| p.walks().next().map(|w| w.settings.clone()))
                    .unwrap_or_default();
                let _ = writeln!(
                    out,
                    "transition {} s, stride {} mm, heading {} deg, clearance {} mm, turn {} deg\n\
                     balance {}, kx {}, ky {}, dt {} ms, control_period {} ms, iterations {}, erp {}, cfm {}, friction {}",
                    s.transition, mm(s.stride), s.heading.to_degrees(), mm(s.clearance), s.turn.to_degrees(),
                    if s.balance { "on" } else { "off" }, s.kx, s.ky, s.dt * 1e3, s.control_period * 1e3,
                    s.iterations, s.erp, s.cfm, s.friction
                );
                for (k, v) in &self.overrides {
                    let _ = writeln!(out, "  set here: {k} {v}");
                }
            }
            "phases" => {
                let Some(a) = self.analyze(&self.last_walks.clone(), out) else {
                    return Status::Failed;
                };
                match &a.program {
                    Some(p) if !p.steps.is_empty() => out.push_str(&p.to_string()),
                    _ => {
                        let _ =
                            writeln!(out, "no walks yet; the gaits are listed by `:show gaits`");
                    }
                }
            }
            "gaits" => {
                let gaits: Vec<&str> = self
                    .chunks
                    .iter()
                    .filter_map(|(k, _)| k.strip_prefix("gait "))
                    .collect();
                let _ = writeln!(
                    out,
                    "gaits defined here: {}",
                    if gaits.is_empty() {
                        "none".into()
                    } else {
                        gaits.join(", ")
                    }
                );
                for f in &self.loaded {
                    let _ = writeln!(out, "loaded: {}", f.display());
                }
            }
            "cog" | "polygon" | "contacts" | "joints" => {
                let Some(r) = row else {
                    let _ = writeln!(out, "error: no simulation yet: run a walk or `:step`");
                    return Status::Failed;
                };
                match what {
                    "cog" => {
                        let _ = writeln!(
                            out,
                            "t = {:.3} s: CoG ({:.1}, {:.1}) mm",
                            r.t,
                            mm(r.cog[0]),
                            mm(r.cog[1])
                        );
                    }
                    "polygon" => {
                        let _ = writeln!(
                            out,
                            "t = {:.3} s: support centroid ({:.1}, {:.1}) mm, CoG error ({:.1}, {:.1}) mm, d_euc {:.2} mm, margin {:.1} mm",
                            r.t, mm(r.centroid[0]), mm(r.centroid[1]), mm(r.d[0]), mm(r.d[1]), mm(r.d_euc), mm(r.margin)
                        );
                    }
                    "contacts" => {
                        let down: Vec<String> = (0..6)
                            .filter(|&i| r.contacts[i])
                            .map(|i| (i + 1).to_string())
                            .collect();
                        let _ = writeln!(out, "t = {:.3} s: feet down: {}", r.t, down.join(", "));
                    }
                    _ => {
                        let _ = writeln!(out, "t = {:.3} s: joints, target / angle in deg", r.t);
                        for leg in 0..6 {
                            let _ = write!(out, "  leg {}:", leg + 1);
                            for (j, name) in ["coxa", "femur", "tibia"].iter().enumerate() {
                                let _ = write!(
                                    out,
                                    " {name} {:.1}/{:.1}",
                                    r.targets[leg][j].to_degrees(),
                                    r.angles[leg][j].to_degrees()
                                );
                            }
                            out.push('\n');
                        }
                    }
                }
            }
            other => {
                let _ = writeln!(
                    out,
                    "error: `:show {other}`: show one of {}",
                    SHOW.join(", ")
                );
                return Status::Failed;
            }
        }
        Status::Ok
    }
}

fn advance(s: &mut Stepper) {
    if s.engine.finished() {
        return;
    }
    s.engine.period();
    if let Some(row) = s.engine.last() {
        let key = key_of(row);
        if key != s.key {
            s.key = key;
            s.boundaries.push(s.engine.periods() - 1);
        }
    }
}

fn state_line(e: &Engine) -> String {
    let Some(r) = e.last() else {
        return "not started\n".into();
    };
    const SEGMENTS: [&str; 4] = ["start-up", "walk", "settle", "stand"];
    let contacts: String = r
        .contacts
        .iter()
        .map(|&c| if c { '1' } else { '0' })
        .collect();
    let mut s = format!(
        "t = {:.3} s, {}{}, feet {contacts}, d_euc {:.2} mm",
        r.t,
        SEGMENTS[usize::from(r.segment.min(3))],
        if r.segment == 1 {
            format!(" {} phase {}", r.walk, r.phase)
        } else {
            String::new()
        },
        r.d_euc * 1e3
    );
    if e.finished() {
        s += " (end of the run)";
    }
    s.push('\n');
    s
}

fn help(topic: &str) -> String {
    let topic = topic.trim_start_matches(':');
    if let Some((name, args, about)) = COMMANDS.iter().find(|c| &c.0[1..] == topic) {
        return format!("{name} {args}\n  {about}\n");
    }
    let mut s = String::from(
        "Type gait statements (a `gait NAME { ... }` block may span lines), `walk GAIT N cycles`, or a command:\n",
    );
    for (name, args, about) in COMMANDS {
        let _ = writeln!(s, "  {:<30} {about}", format!("{name} {args}"));
    }
    s
}

// ---- the line editor ---------------------------------------------------

struct ReplHelper {
    names: Rc<RefCell<Vec<String>>>,
    files: FilenameCompleter,
}

impl Completer for ReplHelper {
    type Candidate = Pair;

    fn complete(
        &self,
        line: &str,
        pos: usize,
        ctx: &Context<'_>,
    ) -> rustyline::Result<(usize, Vec<Pair>)> {
        let before = &line[..pos];
        let start = before
            .rfind(|c: char| c.is_whitespace())
            .map_or(0, |i| i + 1);
        let word = &before[start..];
        let first = before.split_whitespace().next().unwrap_or("");
        let pool: Vec<String> = if start == 0 && word.starts_with(':') {
            COMMANDS.iter().map(|c| c.0.to_string()).collect()
        } else if matches!(first, ":load" | ":save" | ":plot" | ":trace") {
            return self.files.complete(line, pos, ctx);
        } else if first == ":show" {
            SHOW.iter().map(|s| s.to_string()).collect()
        } else if first == ":help" {
            COMMANDS.iter().map(|c| c.0[1..].to_string()).collect()
        } else {
            let mut v: Vec<String> = KEYWORDS.iter().map(|s| s.to_string()).collect();
            v.extend(self.names.borrow().iter().cloned());
            v
        };
        let mut found: Vec<Pair> = pool
            .into_iter()
            .filter(|c| c.starts_with(word))
            .map(|c| Pair {
                display: c.clone(),
                replacement: c,
            })
            .collect();
        found.sort_by(|a, b| a.display.cmp(&b.display));
        found.dedup_by(|a, b| a.display == b.display);
        Ok((start, found))
    }
}

impl Hinter for ReplHelper {
    type Hint = String;

    /// After a command name, its arguments.
    fn hint(&self, line: &str, pos: usize, _ctx: &Context<'_>) -> Option<String> {
        if pos < line.len() || !line.starts_with(':') || line.contains(' ') {
            return None;
        }
        let matches: Vec<_> = COMMANDS.iter().filter(|c| c.0.starts_with(line)).collect();
        match matches.as_slice() {
            [(name, args, _)] if !args.is_empty() => {
                Some(format!("{} {args}", &name[line.len()..]))
            }
            [(name, _, _)] => Some(name[line.len()..].to_string()),
            _ => None,
        }
    }
}

impl Highlighter for ReplHelper {
    /// Keywords in bold blue, numbers with their units in green, comments grey.
    fn highlight<'l>(&self, line: &'l str, _pos: usize) -> Cow<'l, str> {
        let mut out = String::with_capacity(line.len() + 16);
        let mut rest = line;
        while !rest.is_empty() {
            if rest.starts_with('#') {
                let _ = write!(out, "\x1b[90m{rest}\x1b[0m");
                break;
            }
            let c = rest.chars().next().unwrap_or(' ');
            let len = if c.is_alphanumeric() || c == '_' || c == '.' || c == ':' {
                rest.find(|c: char| !(c.is_alphanumeric() || c == '_' || c == '.' || c == ':'))
                    .unwrap_or(rest.len())
            } else {
                c.len_utf8()
            };
            let word = &rest[..len];
            if KEYWORDS.contains(&word) {
                let _ = write!(out, "\x1b[1;34m{word}\x1b[0m");
            } else if word.starts_with(|c: char| c.is_ascii_digit()) {
                let _ = write!(out, "\x1b[32m{word}\x1b[0m");
                // A unit after a space is part of the quantity.
                let after = &rest[len..];
                let unit_len = after.strip_prefix(' ').map_or(0, |u| {
                    let n = u
                        .find(|c: char| !c.is_ascii_alphabetic())
                        .unwrap_or(u.len());
                    if lang::units::lookup(&u[..n]).is_some()
                        || lang::units::is_transitions(&u[..n])
                    {
                        n + 1
                    } else {
                        0
                    }
                });
                if unit_len > 0 {
                    let _ = write!(out, "\x1b[32m{}\x1b[0m", &after[..unit_len]);
                    rest = &after[unit_len..];
                    continue;
                }
            } else {
                out.push_str(word);
            }
            rest = &rest[len..];
        }
        Cow::Owned(out)
    }

    fn highlight_hint<'h>(&self, hint: &'h str) -> Cow<'h, str> {
        Cow::Owned(format!("\x1b[2m{hint}\x1b[0m"))
    }

    fn highlight_char(&self, _line: &str, _pos: usize, _kind: CmdKind) -> bool {
        true
    }
}

/// Open braces not yet closed: a block typed over several lines.
fn unbalanced(input: &str) -> bool {
    let code: String = input
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    code.matches('{').count() > code.matches('}').count()
}

impl Validator for ReplHelper {
    fn validate(&self, ctx: &mut ValidationContext<'_>) -> rustyline::Result<ValidationResult> {
        Ok(if unbalanced(ctx.input()) {
            ValidationResult::Incomplete
        } else {
            ValidationResult::Valid(None)
        })
    }
}

impl Helper for ReplHelper {}

/// The history file: `$GAIT_HISTORY`, else the user's data directory.
pub fn history_path() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("GAIT_HISTORY") {
        return Some(PathBuf::from(p));
    }
    let data = std::env::var_os("XDG_DATA_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/share")))?;
    Some(data.join("gaitscript").join("history"))
}

fn flush(out: &mut String) {
    let mut stdout = std::io::stdout().lock();
    let _ = stdout.write_all(out.as_bytes());
    let _ = stdout.flush();
    out.clear();
}

/// Runs the REPL; `files` are loaded first. Returns the exit code: with a
/// terminal 0, piped 1 if any input failed.
pub fn main(files: &[PathBuf]) -> i32 {
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = Arc::clone(&interrupt);
        // Ctrl-C while a walk runs stops the walk; at the prompt the line
        // editor reads it as a key, so this only fires during runs.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    }
    let dir = std::env::current_dir().unwrap_or_default();
    let mut session = Session::new(&dir, Arc::clone(&interrupt));
    let mut out = String::new();
    let mut failed = false;
    for f in files {
        failed |= session.execute(&format!(":load {}", f.display()), &mut out) == Status::Failed;
    }
    flush(&mut out);
    if std::io::stdin().is_terminal() {
        interactive(&mut session);
        0
    } else {
        failed |= piped(&mut session);
        i32::from(failed)
    }
}

fn piped(session: &mut Session) -> bool {
    let mut failed = false;
    let mut pending = String::new();
    let mut out = String::new();
    for line in std::io::stdin().lock().lines() {
        let Ok(line) = line else { break };
        if pending.is_empty() {
            let _ = writeln!(out, "gait> {line}");
        } else {
            let _ = writeln!(out, "....> {line}");
        }
        pending.push_str(&line);
        pending.push('\n');
        if unbalanced(&pending) {
            continue;
        }
        let status = session.execute(&pending, &mut out);
        pending.clear();
        flush(&mut out);
        match status {
            Status::Failed => failed = true,
            Status::Quit => return failed,
            Status::Ok => {}
        }
    }
    if !pending.is_empty() {
        let _ = writeln!(
            out,
            "error: the input ended inside a block (a `}}` is missing)"
        );
        flush(&mut out);
        failed = true;
    }
    failed
}

fn interactive(session: &mut Session) {
    let helper = ReplHelper {
        names: Rc::clone(&session.names),
        files: FilenameCompleter::new(),
    };
    let mut rl: Editor<ReplHelper, DefaultHistory> = match Editor::new() {
        Ok(rl) => rl,
        Err(e) => {
            eprintln!("error: cannot start the line editor: {e}");
            return;
        }
    };
    rl.set_helper(Some(helper));
    let history = history_path();
    if let Some(h) = &history {
        let _ = rl.load_history(h);
    }
    println!(
        "gaitscript {} — `:help` lists the commands, Ctrl-D leaves.",
        env!("CARGO_PKG_VERSION")
    );
    let mut out = String::new();
    loop {
        match rl.readline("gait> ") {
            Ok(line) => {
                let _ = rl.add_history_entry(line.as_str());
                let status = session.execute(&line, &mut out);
                flush(&mut out);
                if status == Status::Quit {
                    break;
                }
            }
            // Ctrl-C at the prompt clears the line.
            Err(ReadlineError::Interrupted) => continue,
            Err(ReadlineError::Eof) => break,
            Err(e) => {
                eprintln!("error: {e}");
                break;
            }
        }
    }
    if let Some(h) = &history {
        if let Some(parent) = h.parent() {
            let _ = std::fs::create_dir_all(parent);
        }
        let _ = rl.save_history(h);
    }
}
