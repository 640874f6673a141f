//! The `:commands`, one function each.

use std::fmt::Write as _;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use super::session::{Session, Status};
use super::step::{state_line, Stepper};
use super::COMMANDS;
use crate::input::files::{write_atomic, FileError, Overwrite};
use crate::lang;
use crate::report;

/// The language's statements, which `:help` knows are not commands, each
/// with its form (docs/LANGUAGE.md says the rest).
const STATEMENTS: [(&str, &str); 11] = [
    ("gait", "gait NAME { ... }: a gait, its phases (or `duty` and `offsets`) and settings"),
    ("group", "group NAME = 1-4: a name for some legs"),
    ("walk", "walk GAIT 5 cycles [heading 45 deg, stride 20 mm]: walk it, with settings of its own"),
    ("stand", "stand 2 s: all feet down for a time"),
    ("pose", "pose height 110 mm, roll 5 deg [for 1 s]: the standing body to a pose (height, roll, pitch, yaw, x, y)"),
    ("repeat", "repeat 4 { ... }: the walks, stands and poses of the block, 4 times (it may span lines)"),
    ("use", "use \"file.gait\": the gaits and groups of another file"),
    ("phase", "phase 1-5-3 [for 1 s]: inside a gait, lift legs 1, 5, 3 (`1n` puts one down)"),
    ("recovery", "recovery [for 1 s]: inside a gait, all feet down, the trunk pulled by the stride"),
    ("duty", "duty 1/2: inside a gait, the fraction of the cycle each foot is down"),
    ("offsets", "offsets 1-5-3:0 6-2-4:1/2: inside a gait, when in the cycle each leg lifts"),
];

/// Prints `error: MSG` and fails.
pub(super) fn fail(out: &mut String, msg: impl std::fmt::Display) -> Status {
    let _ = writeln!(out, "error: {msg}");
    Status::Failed
}

impl Session {
    /// Executes `:NAME REST` (the colon already taken off).
    pub(super) fn command(&mut self, cmd: &str, out: &mut String) -> Status {
        let (name, rest) = cmd.split_once(char::is_whitespace).unwrap_or((cmd, ""));
        let rest = rest.trim();
        // `:save! FILE`, as in vim: replace FILE if it exists.
        let (name, overwrite) = match name.strip_suffix('!') {
            Some(n) if matches!(n, "save" | "plot" | "trace" | "view") => (n, Overwrite::Yes),
            Some(n) => {
                return fail(
                    out,
                    format!(
                    "`:{n}!`: only `:save!`, `:plot!`, `:trace!` and `:view!` take a `!` (replace the file)"
                ),
                )
            }
            None => (name, Overwrite::No),
        };
        match name {
            "quit" | "q" | "exit" => Status::Quit,
            "help" | "h" => {
                out.push_str(&help(rest));
                Status::Ok
            }
            "reset" => self.reset(out),
            "load" => self.load(rest, out),
            "reload" => self.reload(out),
            "set" => self.set(rest, out),
            "run" => self.run_command(rest, out),
            "step" | "phase" | "back" => self.step(name, rest, out),
            "show" => self.show(rest, out),
            "plot" | "trace" | "view" => self.write_output(name, rest, overwrite, out),
            "save" => self.save(rest, overwrite, out),
            "world" => self.world(rest, out),
            "drive" => self.drive(rest, out),
            other => {
                let known: Vec<&str> = COMMANDS.iter().map(|c| &c.0[1..]).collect();
                let hint = lang::diagnostic::did_you_mean(other, known.iter().copied())
                    .map(|m| format!("; did you mean `:{m}`?"))
                    .unwrap_or_else(|| "; `:help` lists the commands".into());
                fail(out, format!("unknown command `:{other}`{hint}"))
            }
        }
    }

    /// `:reset`
    fn reset(&mut self, out: &mut String) -> Status {
        // The line editor holds the names: keep them, emptied of the old
        // session's, so that completion offers the new session's.
        let names = self.names();
        *self = Session::with_names(&self.dir.clone(), Arc::clone(&self.interrupt), names);
        let _ = writeln!(out, "ok: the session is empty");
        Status::Ok
    }

    /// `:load FILE`
    fn load(&mut self, rest: &str, out: &mut String) -> Status {
        if rest.is_empty() {
            return fail(out, "`:load` needs a file: `:load gaits/tripod.gait`");
        }
        let path = self.dir.join(rest);
        let why = match std::fs::metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Some("no such file".to_string()),
            Err(e) => Some(e.to_string()),
            Ok(m) if m.is_dir() => Some("it is a folder, not a gait file".into()),
            Ok(m) if !m.is_file() => Some("it is not a regular file (a device or a pipe)".into()),
            Ok(_) => None,
        };
        if let Some(why) = why {
            return fail(out, format!("cannot read `{rest}`: {why}"));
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

    /// `:world [FILE|flat]`: which world runs walk in; a file is loaded and
    /// checked now.
    fn world(&mut self, rest: &str, out: &mut String) -> Status {
        match rest {
            "" => {}
            "flat" => {
                self.world = crate::world::World::flat();
                self.world_file = None;
            }
            file => match crate::world::World::load(&self.dir.join(file)) {
                Ok(w) => {
                    self.world = w;
                    self.world_file = Some(file.to_string());
                }
                Err(e) => return fail(out, e),
            },
        }
        self.stepper = None;
        let plant = if self.world.plant {
            " (beside a plant: the model walks the flat floor, the plant the world)"
        } else {
            ""
        };
        let _ = writeln!(out, "ok: the world is {}{plant}", self.world.name);
        Status::Ok
    }

    /// `:reload`
    fn reload(&mut self, out: &mut String) -> Status {
        match self.analyze(&[], out) {
            Some(a) if a.errors() == 0 => {
                let _ = writeln!(out, "ok: reloaded {} file(s)", self.loaded.len());
                self.stepper = None;
                Status::Ok
            }
            _ => Status::Failed,
        }
    }

    /// `:set NAME = VALUE`, or `:set NAME VALUE` as in a file.
    fn set(&mut self, rest: &str, out: &mut String) -> Status {
        let Some((n, v)) = rest
            .split_once('=')
            .or_else(|| rest.split_once(char::is_whitespace))
        else {
            return fail(out, "`:set` takes NAME = VALUE, e.g. `:set kx = 0.1`");
        };
        if n.trim().is_empty() || v.trim().is_empty() {
            return fail(out, "`:set` takes NAME = VALUE, e.g. `:set kx = 0.1`");
        }
        self.statements(&format!("{} {}", n.trim(), v.trim()), out)
    }

    /// `:run [GAIT [N]]`
    fn run_command(&mut self, rest: &str, out: &mut String) -> Status {
        let statements = if rest.is_empty() {
            if self.last_walks.is_empty() {
                return fail(
                    out,
                    "nothing to run yet: `walk GAIT N cycles`, or `:run GAIT`",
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

    /// `:plot FILE.svg`, `:trace FILE.csv`, `:view FILE.html` (`:plot!`,
    /// `:trace!`, `:view!` replace).
    fn write_output(
        &mut self,
        name: &str,
        rest: &str,
        overwrite: Overwrite,
        out: &mut String,
    ) -> Status {
        let Some(r) = &self.last_report else {
            return fail(out, format!("nothing to {name} yet: run a walk first"));
        };
        if rest.is_empty() {
            return fail(out, format!("`:{name}` needs a file name"));
        }
        let path = self.dir.join(rest);
        let places = self
            .last_program
            .as_ref()
            .map(report::trace::places)
            .unwrap_or_default();
        let written = match name {
            "plot" => match report::plot::svg(&r.trace, &r.windows) {
                Ok(svg) => write_atomic(&path, overwrite, |w| w.write_all(svg.as_bytes())),
                Err(e) => return fail(out, format!("cannot plot the last run: {e}")),
            },
            "view" => {
                let Some((robot, world)) = &self.last_robot else {
                    return fail(out, "nothing to view yet: run a walk first");
                };
                let period = report::view::period(&r.trace);
                let page = report::view::html(
                    &report::view::Frames::of(&r.trace),
                    &report::view::Context {
                        title: "the REPL's last run",
                        robot,
                        world,
                        places: &places,
                        period,
                        note: "",
                    },
                );
                write_atomic(&path, overwrite, |w| w.write_all(page.as_bytes()))
            }
            _ => write_atomic(&path, overwrite, |mut w| {
                report::trace::write(&r.trace, &places, &mut w)
            }),
        };
        let status = wrote(out, name, rest, written, "ok: wrote");
        if r.trace_dropped > 0 {
            let _ = writeln!(
                out,
                "note: the REPL keeps the first {} periods of a run ({} more not kept); \
                 `gait run --trace` streams any length",
                r.trace.len(),
                r.trace_dropped
            );
        }
        status
    }

    /// `:save FILE` (`:save! FILE` replaces FILE).
    fn save(&mut self, rest: &str, overwrite: Overwrite, out: &mut String) -> Status {
        if rest.is_empty() {
            return fail(out, "`:save` needs a file name");
        }
        let text = self.saved_file();
        // The file must check as the session does, or it is not written.
        match lang::analyze_text(
            rest,
            &text,
            &self.dir,
            &lang::Options::default(),
            &crate::import::load_robot,
        ) {
            Ok(a) if a.errors() == 0 => {}
            Ok(a) => {
                out.push_str(&a.render());
                return fail(
                    out,
                    format!("`{rest}` not written: the saved session would not check"),
                );
            }
            Err(e) => return fail(out, format!("`{rest}` not written: {e}")),
        }
        let written = write_atomic(&self.dir.join(rest), overwrite, |w| {
            w.write_all(text.as_bytes())
        });
        let status = wrote(out, "save", rest, written, "ok: saved");
        // The note is of the world the saved walks walked in.
        if let (Status::Ok, Some(world)) = (&status, &self.last_world_file) {
            let _ = writeln!(
                out,
                "note: a gait file holds no world: `gait run {rest} --world {world}` walks \
                 it as this session did"
            );
        }
        status
    }
}

/// Reports how writing `file` for `:name` went.
fn wrote(
    out: &mut String,
    name: &str,
    file: &str,
    written: Result<(), FileError>,
    ok: &str,
) -> Status {
    match written {
        Ok(()) => {
            let _ = writeln!(out, "{ok} {file}");
            Status::Ok
        }
        Err(FileError::Exists) => fail(
            out,
            format!("`{file}` already exists; `:{name}! {file}` replaces it"),
        ),
        Err(e) => fail(out, format!("cannot write `{file}`: {e}")),
    }
}

/// `:help [CMD]`
fn help(topic: &str) -> String {
    let topic = topic.trim_start_matches(':');
    if let Some((name, args, about)) = COMMANDS.iter().find(|c| &c.0[1..] == topic) {
        return format!("{name} {args}\n  {about}\n");
    }
    if let Some((_, form)) = STATEMENTS.iter().find(|(name, _)| *name == topic) {
        return format!(
            "`{topic}` is a statement of the language, typed as it is (docs/LANGUAGE.md):\n  {form}\n"
        );
    }
    let mut s = String::new();
    if !topic.is_empty() {
        let known: Vec<&str> = COMMANDS.iter().map(|c| &c.0[1..]).collect();
        let _ = write!(s, "no command `:{topic}`");
        if let Some(m) = lang::diagnostic::did_you_mean(topic, known.iter().copied()) {
            let _ = write!(s, "; did you mean `:{m}`?");
        }
        s.push('\n');
    }
    s.push_str(
        "Type gait statements (a `gait NAME { ... }` or `repeat N { ... }` block may span lines), `walk GAIT N cycles [heading 45 deg ...]`, or a command:\n",
    );
    for (name, args, about) in COMMANDS {
        let _ = writeln!(s, "  {:<30} {about}", format!("{name} {args}"));
    }
    s
}

impl Session {
    /// `:step [N]`, `:phase`, `:back`.
    pub(super) fn step(&mut self, name: &str, rest: &str, out: &mut String) -> Status {
        let n: u64 = match (name, rest.parse()) {
            ("step", Ok(n)) => n,
            ("step", Err(_)) if !rest.is_empty() => {
                return fail(
                    out,
                    format!("`:step` takes a number of control periods, got `{rest}`"),
                )
            }
            _ => 1,
        };
        self.interrupt.store(false, Ordering::SeqCst);
        if self.stepper.is_none() {
            match self.start_stepper(out) {
                Some(s) => self.stepper = Some(s),
                None => return Status::Failed,
            }
        }
        let Some(s) = self.stepper.as_mut() else {
            return Status::Failed;
        };
        let at_end = s.at_end();
        let stop = &*self.interrupt;
        let stopped = match name {
            "step" => s.advance_to(s.periods() + n, stop),
            "phase" => s.next_phase(stop),
            _ => s.back(stop),
        };
        let stopped = match stopped {
            Ok(stopped) => stopped,
            Err(e) => return fail(out, e),
        };
        if stopped {
            let _ = writeln!(out, "interrupted: stopped here");
        }
        out.push_str(&state_line(s));
        if at_end && name != "back" {
            let _ = writeln!(
                out,
                "the run is over: `:back` returns to the phase before, `:run` walks again"
            );
        }
        Status::Ok
    }

    /// A paused simulation of the last run, where that run stopped.
    fn start_stepper(&mut self, out: &mut String) -> Option<Stepper> {
        let Some(program) = self.last_program.clone() else {
            fail(out, "nothing to step through yet: run a walk first");
            return None;
        };
        let Some((robot, world)) = self.last_robot.clone() else {
            fail(out, "nothing to step through yet: run a walk first");
            return None;
        };
        // From the run's trace when it kept every period: no replay.
        let trace = self.last_report.as_ref().map_or(&[][..], |r| &r.trace[..]);
        let from_run = Stepper::from_run(
            program.clone(),
            robot.clone(),
            world.clone(),
            self.history,
            trace,
            self.position,
            self.last_over,
        );
        if from_run.is_some() {
            return from_run;
        }
        let replayed = Stepper::new(program, robot, world, self.history).and_then(|mut s| {
            // Ctrl-C here stops the replay early; the step after it
            // then stops at once, where the replay did.
            if s.advance_to(self.position, &self.interrupt)? {
                self.interrupt.store(true, Ordering::SeqCst);
            }
            Ok(s)
        });
        match replayed {
            Ok(s) => Some(s),
            Err(e) => {
                fail(out, e);
                None
            }
        }
    }
}
