//! The `:commands`, one function each.

use std::fmt::Write as _;
use std::sync::Arc;

use super::session::{Session, Status};
use super::COMMANDS;
use crate::lang;
use crate::report;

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
            "plot" | "trace" => self.write_output(name, rest, out),
            "save" => self.save(rest, out),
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
        *self = Session::new(&self.dir.clone(), Arc::clone(&self.interrupt));
        let _ = writeln!(out, "ok: the session is empty");
        Status::Ok
    }

    /// `:load FILE`
    fn load(&mut self, rest: &str, out: &mut String) -> Status {
        if rest.is_empty() {
            return fail(out, "`:load` needs a file: `:load gaits/tripod.gait`");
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

    /// `:set NAME = VALUE`
    fn set(&mut self, rest: &str, out: &mut String) -> Status {
        let Some((n, v)) = rest.split_once('=') else {
            return fail(out, "`:set` takes NAME = VALUE, e.g. `:set kx = 0.1`");
        };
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

    /// `:plot FILE.svg`, `:trace FILE.csv`
    fn write_output(&mut self, name: &str, rest: &str, out: &mut String) -> Status {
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
                .and_then(|f| report::trace::write(&r.trace, &mut std::io::BufWriter::new(f)))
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

    /// `:save FILE`
    fn save(&mut self, rest: &str, out: &mut String) -> Status {
        if rest.is_empty() {
            return fail(out, "`:save` needs a file name");
        }
        match std::fs::write(self.dir.join(rest), self.saved_file()) {
            Ok(()) => {
                let _ = writeln!(out, "ok: saved {rest}");
                Status::Ok
            }
            Err(e) => fail(out, format!("cannot write `{rest}`: {e}")),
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
}

/// `:help [CMD]`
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
