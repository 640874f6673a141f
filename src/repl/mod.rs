//! `gait repl`: the language at a prompt, plus commands to run, step, show,
//! plot and save. [`Session`] holds the state and executes one input at a
//! time (testable without a terminal); [`main`] drives it with rustyline on
//! a terminal ([`interactive`]), or line by line when stdin is piped
//! ([`piped`]).
//!
//! The session keeps its definitions (gaits, groups, `use`) as chunks of
//! source — typing a gait again replaces it — and its settings as overrides
//! (a setting typed at the prompt is the same as `:set`). Every `walk` or
//! `:run` starts a fresh simulation. `:back` shows the states kept of the
//! last periods (a bounded ring, [`step::HISTORY`]), and replays from the
//! start (runs are deterministic) only to go back further.
//!
//! Rooms: `session` (the state, statements and runs), `commands` (one
//! function per `:command`), `step` (the paused simulation of `:step`,
//! `:phase`, `:back`), `show` (`:show`), `save` (`:save`'s gait file),
//! `locate` (where a diagnostic points), `editor` (the rustyline helper),
//! `term` (writing to the terminal).

mod commands;
mod drive;
mod editor;
mod locate;
mod save;
mod session;
mod show;
mod step;
mod term;
#[cfg(test)]
mod tests;

use std::fmt::Write as _;
use std::io::{BufRead, IsTerminal};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use rustyline::error::ReadlineError;
use rustyline::history::DefaultHistory;
use rustyline::Editor;

pub use session::{Session, Status};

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
    (
        ":back",
        "",
        "return to the previous phase boundary (the last 6000 periods at once, further by a replay)",
    ),
    (
        ":show",
        "cog|polygon|contacts|joints|metrics|settings|phases|gaits",
        "show a part of the state",
    ),
    (":set", "NAME [=] VALUE", "change a setting of every gait"),
    (
        ":drive",
        "",
        "steer the session's gaits with the keys (w/a/s/d, q/e turn, r/f body, g gait, t stand; x or Esc returns)",
    ),
    (
        ":plot",
        "FILE.svg",
        "plot the last run's error and footfalls (`:plot!` replaces the file)",
    ),
    (
        ":trace",
        "FILE.csv",
        "write the last run's trace (`:trace!` replaces the file)",
    ),
    (
        ":view",
        "FILE.html",
        "write the last run as a page to watch in a browser (`:view!` replaces the file)",
    ),
    (
        ":save",
        "FILE",
        "write the session as a gait file (`:save!` replaces FILE)",
    ),
    (
        ":world",
        "[FILE.toml|flat]",
        "walk in a world (docs/WORLDS.md), or the flat floor; alone: say which",
    ),
    (":reset", "", "forget every definition, setting and run"),
    (":help", "[CMD]", "list the commands, or explain one"),
    (":quit", "", "leave (Ctrl-D does too)"),
];

/// What `:show` shows.
const SHOW: [&str; 8] = [
    "cog", "polygon", "contacts", "joints", "metrics", "settings", "phases", "gaits",
];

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
    term::flush(&mut out);
    if std::io::stdin().is_terminal() {
        interactive(&mut session);
        0
    } else {
        failed |= piped(&mut session, std::io::stdin().lock());
        i32::from(failed)
    }
}

/// Reads `input` line by line, echoing each after the prompt, and executes
/// every complete input (a block once its braces balance). Returns whether
/// any failed.
pub fn piped(session: &mut Session, input: impl BufRead) -> bool {
    let mut failed = false;
    let mut pending = String::new();
    let mut out = String::new();
    for line in input.lines() {
        let Ok(line) = line else { break };
        if pending.is_empty() {
            let _ = writeln!(out, "gait> {line}");
        } else {
            let _ = writeln!(out, "....> {line}");
        }
        pending.push_str(&line);
        pending.push('\n');
        if editor::unbalanced(&pending) {
            continue;
        }
        let status = session.execute(&pending, &mut out);
        pending.clear();
        term::flush(&mut out);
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
        term::flush(&mut out);
        failed = true;
    }
    failed
}

/// The prompt on a terminal: rustyline with completion, hints,
/// highlighting, multi-line blocks and a history file. Lines typed while a
/// command runs wait in the terminal; the next prompt reads them in one
/// gulp, and rustyline's `buffer-redux` feature (Cargo.toml) keeps what it
/// read past the first line for the prompts after it.
pub fn interactive(session: &mut Session) {
    let mut rl: Editor<editor::ReplHelper, DefaultHistory> = match Editor::new() {
        Ok(rl) => rl,
        Err(e) => {
            term::error(format_args!("cannot start the line editor: {e}"));
            return;
        }
    };
    rl.set_helper(Some(editor::ReplHelper::new(session.names())));
    let history = history_path();
    if let Some(h) = &history {
        let _ = rl.load_history(h);
    }
    let mut out = format!(
        "gaitscript {} — `:help` lists the commands, Ctrl-D leaves.\n",
        env!("CARGO_PKG_VERSION")
    );
    term::flush(&mut out);
    loop {
        match rl.readline("gait> ") {
            Ok(line) => {
                let _ = rl.add_history_entry(line.as_str());
                let status = session.execute(&line, &mut out);
                term::flush(&mut out);
                if status == Status::Quit {
                    break;
                }
            }
            // Ctrl-C at the prompt clears the line.
            Err(ReadlineError::Interrupted) => continue,
            Err(ReadlineError::Eof) => break,
            Err(e) => {
                term::error(e);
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
