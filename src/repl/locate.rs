//! Where a diagnostic points in a session. The session is checked as one
//! text (its loaded files' `use` lines, its definitions, the walks just
//! typed), but a location in that text, `<repl>:14:13`, matches nothing the
//! user typed. Each part is named after what it is and located in itself:
//! `<gait tri>:3:5` is line 3 of the gait `tri` as typed, `<input>:1:6` the
//! input just typed, `<:load FILE>` the `use` line a `:load` stands for.

use std::fmt::Write as _;

use std::path::Path;

use crate::lang::{self, FileId, Span};

/// The name the session's whole text is checked under.
pub const WHOLE: &str = "<repl>";

/// The name of the input just typed (or the walks `:run` runs again).
pub const INPUT: &str = "<input>";

/// The session's text, and the named parts it is made of.
#[derive(Debug, Default)]
pub struct Entries {
    pub text: String,
    /// Byte ranges in `text`, each with its name.
    parts: Vec<(usize, usize, String)>,
}

impl Entries {
    /// Appends `chunk` (and a newline) as the part called `name`.
    pub fn push(&mut self, name: String, chunk: &str) {
        let start = self.text.len();
        self.text.push_str(chunk);
        self.parts.push((start, self.text.len(), name));
        self.text.push('\n');
    }

    fn part(&self, at: usize) -> Option<usize> {
        self.parts.iter().position(|&(s, e, _)| s <= at && at <= e)
    }

    /// Renders the analysis' diagnostics with every location in the
    /// session's text moved into the part it falls in.
    pub fn render(&self, a: &lang::Analysis) -> String {
        let mut sources = a.sources.clone();
        let mut ids: Vec<Option<FileId>> = vec![None; self.parts.len()];
        let mut diags = a.diagnostics.clone();
        for d in &mut diags {
            if sources.path(d.span.file) == Path::new(WHOLE) {
                if let Some(i) = self.part(d.span.start) {
                    let (start, end, name) = &self.parts[i];
                    let id =
                        *ids[i].get_or_insert_with(|| sources.add(name, &self.text[*start..*end]));
                    d.span = Span::new(
                        id,
                        d.span.start - start,
                        d.span.end.clamp(*start, *end) - start,
                    );
                }
            }
            for text in [&mut d.extra.label, &mut d.extra.help, &mut d.extra.note]
                .into_iter()
                .flatten()
            {
                *text = self.relocate(text);
            }
        }
        lang::render_all(&diags, &sources)
    }

    /// `text` with each `<repl>:LINE:COL` in it as `<part>:LINE:COL`.
    fn relocate(&self, text: &str) -> String {
        let prefix = format!("{WHOLE}:");
        let mut out = String::new();
        let mut rest = text;
        while let Some(i) = rest.find(&prefix) {
            out.push_str(&rest[..i]);
            let after = &rest[i + prefix.len()..];
            let (line, col, len) = line_col(after);
            match self.at_line(line) {
                Some((name, local)) => {
                    let _ = write!(out, "{name}:{local}:{col}");
                    rest = &after[len..];
                }
                _ => {
                    out.push_str(&prefix);
                    rest = after;
                }
            }
        }
        out.push_str(rest);
        out
    }

    /// The part holding line `line` (from 1) of the whole text, and the
    /// line's number in that part.
    fn at_line(&self, line: usize) -> Option<(&str, usize)> {
        let at = match line {
            0 => return None,
            1 => 0,
            _ => self.text.match_indices('\n').nth(line - 2)?.0 + 1,
        };
        let (start, _, name) = &self.parts[self.part(at)?];
        let first = self.text[..*start].matches('\n').count() + 1;
        Some((name.as_str(), line - first + 1))
    }
}

/// `LINE:COL` at the start of `s`: the numbers and the length read (0, 0,
/// 0 when there are none).
fn line_col(s: &str) -> (usize, usize, usize) {
    let digits = |t: &str| t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let n = digits(s);
    let Ok(line) = s[..n].parse() else {
        return (0, 0, 0);
    };
    let Some(rest) = s[n..].strip_prefix(':') else {
        return (0, 0, 0);
    };
    let m = digits(rest);
    match rest[..m].parse() {
        Ok(col) => (line, col, n + 1 + m),
        Err(_) => (0, 0, 0),
    }
}
