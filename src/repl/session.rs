//! The session's state: its definitions, overrides and loaded files, and
//! its last run. Inputs are checked as a whole program every time.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use super::locate::{self, Entries};
use super::step::{rig_in, Stepper};
use crate::engine::{Fault, Outcome, RunReport};
use crate::lang::{self, ast, settings::SPECS, Program};
use crate::report;
use crate::rig::Rig;

/// One REPL session.
pub struct Session {
    /// Definitions typed here, keyed `gait NAME`, `group NAME`, `use PATH`.
    pub(super) chunks: Vec<(String, String)>,
    /// Settings typed here or `:set`, over every file and gait setting.
    pub(super) overrides: BTreeMap<String, String>,
    pub(super) loaded: Vec<PathBuf>,
    pub(super) dir: PathBuf,
    pub(super) last_walks: Vec<String>,
    pub(super) last_program: Option<Program>,
    pub(super) last_report: Option<RunReport>,
    /// The robot and the world the last run walked (for `:view`).
    pub(super) last_robot: Option<(crate::robot::Robot, crate::world::World)>,
    pub(super) stepper: Option<Stepper>,
    pub(super) interrupt: Arc<AtomicBool>,
    /// Names for completion, shared with the line editor.
    names: Rc<RefCell<Vec<String>>>,
    /// Control periods the last run ran: `:step` goes on from there.
    pub(super) position: u64,
    /// Whether the last run ran to its end (not stopped by Ctrl-C).
    pub(super) last_over: bool,
    /// Periods whose states `:back` keeps ([`super::step::HISTORY`]).
    pub(super) history: usize,
    /// Test hook: a run stops after this many periods, as at Ctrl-C.
    interrupt_after: Option<u64>,
    /// The world runs walk in (`:world`), the flat floor by default.
    pub(super) world: crate::world::World,
    /// The file `:world` loaded it from (`None`: the flat floor).
    pub(super) world_file: Option<String>,
    /// The world file the last run walked in (`None`: the flat floor).
    pub(super) last_world_file: Option<String>,
}

/// What executing one input did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Status {
    Ok,
    Failed,
    Quit,
}

impl Session {
    pub fn new(dir: &Path, interrupt: Arc<AtomicBool>) -> Session {
        Session::with_names(dir, interrupt, Rc::default())
    }

    /// A new session that writes its completion names into `names`.
    pub(super) fn with_names(
        dir: &Path,
        interrupt: Arc<AtomicBool>,
        names: Rc<RefCell<Vec<String>>>,
    ) -> Session {
        let s = Session {
            chunks: Vec::new(),
            overrides: BTreeMap::new(),
            loaded: Vec::new(),
            dir: dir.to_path_buf(),
            last_walks: Vec::new(),
            last_program: None,
            last_report: None,
            last_robot: None,
            stepper: None,
            interrupt,
            names,
            position: 0,
            last_over: false,
            history: super::step::HISTORY,
            interrupt_after: None,
            world: crate::world::World::flat(),
            world_file: None,
            last_world_file: None,
        };
        s.update_names();
        s
    }

    /// The names completion offers (keywords aside), shared with the line
    /// editor.
    pub fn names(&self) -> Rc<RefCell<Vec<String>>> {
        Rc::clone(&self.names)
    }

    /// The session's definitions as gait source, followed by `statements`,
    /// each part named for diagnostics.
    pub(super) fn entries(&self, statements: &[String]) -> Entries {
        let mut e = Entries::default();
        for f in &self.loaded {
            let shown = f.strip_prefix(&self.dir).unwrap_or(f);
            e.push(
                format!("<:load {}>", shown.display()),
                &format!("use \"{}\"", f.display()),
            );
        }
        for (key, text) in &self.chunks {
            e.push(format!("<{key}>"), text);
        }
        if !statements.is_empty() {
            e.push(locate::INPUT.into(), &statements.join("\n"));
        }
        e
    }

    /// The session's definitions as gait source, followed by `statements`.
    pub(super) fn source(&self, statements: &[String]) -> String {
        self.entries(statements).text
    }

    /// Every gait the session knows, by the file it is defined in (`None`:
    /// typed here), in the order they are defined.
    pub(super) fn gaits_by_file(&self) -> Vec<(Option<PathBuf>, Vec<String>)> {
        let mut sources = lang::Sources::new();
        let (loaded, _) =
            lang::load::load_text(locate::WHOLE, &self.source(&[]), &self.dir, &mut sources);
        loaded
            .modules
            .iter()
            .enumerate()
            .map(|(m, module)| {
                let file = (m > 0).then(|| sources.path(module.file).to_path_buf());
                let gaits = module
                    .ast
                    .items
                    .iter()
                    .filter_map(|i| match i {
                        ast::Item::Gait(g) => Some(g.name.node.clone()),
                        _ => None,
                    })
                    .collect();
                (file, gaits)
            })
            .collect()
    }

    /// Recomputes the names completion offers: settings, groups typed
    /// here, and every gait, the loaded files' too.
    pub(super) fn update_names(&self) {
        let mut names: Vec<String> = SPECS.iter().map(|s| s.name.to_string()).collect();
        names.extend(
            self.chunks
                .iter()
                .filter_map(|(k, _)| k.strip_prefix("group ").map(String::from)),
        );
        for (_, gaits) in self.gaits_by_file() {
            names.extend(gaits);
        }
        *self.names.borrow_mut() = names;
    }

    pub(super) fn options(&self) -> lang::Options {
        lang::Options {
            robot: None,
            overrides: self
                .overrides
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect(),
            source: None,
        }
    }

    /// Checks the session with `statements`; prints diagnostics to `out`.
    pub(super) fn analyze(
        &mut self,
        statements: &[String],
        out: &mut String,
    ) -> Option<lang::Analysis> {
        let entries = self.entries(statements);
        match lang::analyze_text(
            locate::WHOLE,
            &entries.text,
            &self.dir,
            &self.options(),
            &crate::import::load_robot,
        ) {
            Ok(a) => {
                out.push_str(&entries.render(&a));
                self.update_names();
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
        if let Some(cmd) = trimmed.strip_prefix(':') {
            return self.command(cmd, out);
        }
        self.statements(input, out)
    }

    pub(super) fn statements(&mut self, input: &str, out: &mut String) -> Status {
        let mut sources = lang::Sources::new();
        let id = sources.add(locate::INPUT, input);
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
                ast::Item::Repeat(r) => runs.push(text(r.span)),
                ast::Item::Pose(p) => runs.push(text(p.span)),
                ast::Item::StrayPhase(p) => {
                    let d = lang::Diagnostic::error(
                        p.span,
                        "a phase must be inside a `gait NAME { ... }` block",
                    );
                    out.push_str(&d.render(&sources));
                    (self.chunks, self.overrides) = saved;
                    return Status::Failed;
                }
                ast::Item::StrayDuty(span) => {
                    let d = lang::Diagnostic::error(
                        *span,
                        "`duty` and `offsets` must be inside a `gait NAME { ... }` block",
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
    pub(super) fn run(
        &mut self,
        statements: Vec<String>,
        a: lang::Analysis,
        out: &mut String,
    ) -> Status {
        let Some(program) = a.program else {
            return Status::Failed;
        };
        let mut rig = match self.rig(&program, &a.robot, true) {
            Ok(r) => r,
            Err(e) => {
                let _ = writeln!(out, "error: {e}");
                return Status::Failed;
            }
        };
        self.interrupt.store(false, Ordering::SeqCst);
        let mut interrupted = false;
        while !rig.engine.finished() {
            if self.interrupt.swap(false, Ordering::SeqCst)
                || self
                    .interrupt_after
                    .is_some_and(|n| rig.engine.periods() >= n)
            {
                interrupted = true;
                break;
            }
            rig.period();
        }
        let t = rig.engine.time();
        self.position = rig.engine.periods();
        self.last_over = rig.engine.finished();
        let ran = rig.finish();
        let mut status = Status::Ok;
        if interrupted {
            let _ = writeln!(out, "interrupted at t = {t:.2} s; the walk so far:");
        }
        if ran.report.walks.is_empty() {
            // A stand or a pose alone: no row for Table 2, not an empty table.
            let _ = writeln!(out, "stood to t = {t:.2} s (no walk, so no Table 2 row)");
        } else {
            out.push_str(&report::table(&ran.report.walks, false));
        }
        if let Some(p) = ran.plant.as_deref().filter(|p| !p.is_empty()) {
            out.push_str(&report::plant_table(p));
        }
        for w in &ran.report.walks {
            for warning in [w.speed_warning(), w.chatter_warning()]
                .into_iter()
                .flatten()
            {
                let _ = writeln!(out, "{warning}");
            }
        }
        match &ran.report.outcome {
            Outcome::Fell { t, reason, .. } => {
                let _ = writeln!(out, "error: the robot fell at t = {t:.2} s: {reason}");
                status = Status::Failed;
            }
            Outcome::Fault {
                fault: Fault::Plant(why),
                ..
            } => {
                let _ = writeln!(out, "error: {why}");
                status = Status::Failed;
            }
            _ => {}
        }
        let report = ran.report;
        self.last_walks = statements;
        self.last_program = Some(program);
        self.last_report = Some(report);
        self.last_robot = Some((a.robot, self.world.clone()));
        self.last_world_file = self.world_file.clone();
        self.stepper = None;
        status
    }

    /// The run of `program` in the session's world (beside a plant, if the
    /// world asks for one), through the one rig every run is built by.
    pub(super) fn rig(
        &self,
        program: &Program,
        robot: &crate::robot::Robot,
        trace: bool,
    ) -> Result<Rig, crate::Error> {
        rig_in(program, robot, &self.world, trace)
    }

    /// Test hook: every run stops after `periods` control periods, as if
    /// Ctrl-C were pressed then.
    #[cfg(test)]
    pub(super) fn interrupt_after(&mut self, periods: u64) {
        self.interrupt_after = Some(periods);
    }
}
