//! The rustyline helper: completion, hints, highlighting, and validation
//! (a block typed over several lines continues until its braces balance).

use std::borrow::Cow;
use std::cell::RefCell;
use std::fmt::Write as _;
use std::rc::Rc;

use rustyline::completion::{Completer, FilenameCompleter, Pair};
use rustyline::highlight::{CmdKind, Highlighter};
use rustyline::hint::Hinter;
use rustyline::validate::{ValidationContext, ValidationResult, Validator};
use rustyline::{Context, Helper};

use super::{COMMANDS, SHOW};
use crate::lang;

const KEYWORDS: [&str; 16] = [
    "gait",
    "phase",
    "recovery",
    "duty",
    "offsets",
    "group",
    "walk",
    "stand",
    "pose",
    "repeat",
    "use",
    "for",
    "cycles",
    "on",
    "off",
    "transitions",
];

pub struct ReplHelper {
    /// The session's names (gaits, groups, settings), read at each Tab.
    names: Rc<RefCell<Vec<String>>>,
    files: FilenameCompleter,
}

impl ReplHelper {
    pub fn new(names: Rc<RefCell<Vec<String>>>) -> ReplHelper {
        ReplHelper {
            names,
            files: FilenameCompleter::new(),
        }
    }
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
        } else if matches!(
            first,
            ":load" | ":save" | ":plot" | ":trace" | ":view" | ":world"
        ) {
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
pub fn unbalanced(input: &str) -> bool {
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
