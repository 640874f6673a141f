//! Diagnostics and their one renderer: `error: …`, `--> file:line:col`, the
//! source line and a caret under the span, then help and notes.

use std::fmt::Write;

use unicode_width::UnicodeWidthChar;

use super::span::{Sources, Span};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Error,
    Warning,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub message: String,
    pub span: Span,
    /// Boxed: diagnostics travel in `Result`s, which should stay small.
    pub extra: Box<Extra>,
}

/// The optional parts of a diagnostic.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Extra {
    /// Text written after the caret.
    pub label: Option<String>,
    pub help: Option<String>,
    pub note: Option<String>,
    /// A second place the message is about, with its label (drawn under
    /// the first, `-` under the span).
    pub also: Option<(Span, String)>,
}

impl Diagnostic {
    pub fn error(span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            span,
            extra: Box::default(),
        }
    }

    pub fn warning(span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(span, message)
        }
    }

    pub fn label(mut self, label: impl Into<String>) -> Self {
        self.extra.label = Some(label.into());
        self
    }

    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.extra.help = Some(help.into());
        self
    }

    pub fn note(mut self, note: impl Into<String>) -> Self {
        self.extra.note = Some(note.into());
        self
    }

    pub fn also(mut self, span: Span, label: impl Into<String>) -> Self {
        self.extra.also = Some((span, label.into()));
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// The diagnostic as the user sees it (no colour), ending in a newline.
    pub fn render(&self, sources: &Sources) -> String {
        let mut out = String::new();
        let kind = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        let _ = writeln!(out, "{kind}: {}", self.message);
        let line_of = |span: Span| sources.line_col(span.file, span.start).0;
        let gutter = self
            .extra
            .also
            .as_ref()
            .map_or(0, |(span, _)| line_of(*span))
            .max(line_of(self.span))
            .to_string()
            .len();
        let pad = " ".repeat(gutter);
        let (line_no, col) = sources.line_col(self.span.file, self.span.start);
        let _ = writeln!(
            out,
            "{pad}--> {}:{line_no}:{col}",
            sources.path(self.span.file).display()
        );
        let _ = writeln!(out, "{pad} |");
        snippet(
            &mut out,
            sources,
            self.span,
            '^',
            self.extra.label.as_deref(),
            &pad,
        );
        if let Some((span, label)) = &self.extra.also {
            let (line_no, col) = sources.line_col(span.file, span.start);
            let _ = writeln!(out, "{pad} |");
            let _ = writeln!(
                out,
                "{pad}::: {}:{line_no}:{col}",
                sources.path(span.file).display()
            );
            let _ = writeln!(out, "{pad} |");
            snippet(&mut out, sources, *span, '-', Some(label), &pad);
        }
        if self.extra.help.is_some() || self.extra.note.is_some() {
            let _ = writeln!(out, "{pad} |");
        }
        if let Some(note) = &self.extra.note {
            let _ = writeln!(out, "{pad} = note: {note}");
        }
        if let Some(help) = &self.extra.help {
            let _ = writeln!(out, "{pad} = help: {help}");
        }
        out
    }
}

/// The line of `span` and a row of `mark` under it, with the label.
fn snippet(
    out: &mut String,
    sources: &Sources,
    span: Span,
    mark: char,
    label: Option<&str>,
    pad: &str,
) {
    let text = sources.text(span.file);
    let line_no = sources.line_col(span.file, span.start).0;
    let start = span.start.min(text.len());
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line = text[line_start..line_end].trim_end_matches('\r');
    let end = span.end.clamp(start, line_start + line.len());
    let (shown, caret_at, caret_len) = display_line(line, start - line_start, end - line_start);
    let (shown, caret_at, caret_len) = window(&shown, caret_at, caret_len);
    let _ = writeln!(out, "{line_no:>width$} | {shown}", width = pad.len());
    let _ = write!(
        out,
        "{pad} | {}{}",
        " ".repeat(caret_at),
        mark.to_string().repeat(caret_len.max(1))
    );
    if let Some(label) = label {
        let _ = write!(out, " {label}");
    }
    out.push('\n');
}

const TAB: &str = "    ";

/// The line with tabs expanded, and the caret's display column and width for
/// the byte range `from..to` of it (wide characters take two columns).
fn display_line(line: &str, from: usize, to: usize) -> (String, usize, usize) {
    let mut shown = String::with_capacity(line.len());
    let (mut col, mut caret_at, mut caret_end) = (0, None, None);
    for (i, c) in line.char_indices() {
        if i >= from && caret_at.is_none() {
            caret_at = Some(col);
        }
        if i >= to && caret_end.is_none() {
            caret_end = Some(col);
        }
        if c == '\t' {
            shown.push_str(TAB);
            col += TAB.len();
        } else {
            shown.push(c);
            col += c.width().unwrap_or(0);
        }
    }
    let caret_at = caret_at.unwrap_or(col);
    let caret_end = caret_end.unwrap_or(col);
    (shown, caret_at, caret_end.saturating_sub(caret_at))
}

/// Widest source line shown whole; longer ones are cut around the caret.
const MAX_LINE: usize = 120;

/// A window of at most `MAX_LINE` columns of a long displayed line around
/// the caret, with `...` where it was cut.
fn window(shown: &str, caret_at: usize, caret_len: usize) -> (String, usize, usize) {
    let cols: Vec<(usize, char)> = {
        let mut col = 0;
        shown
            .chars()
            .map(|c| {
                let at = col;
                col += c.width().unwrap_or(0);
                (at, c)
            })
            .collect()
    };
    let width = cols.last().map_or(0, |(at, c)| at + c.width().unwrap_or(0));
    if width <= MAX_LINE {
        return (shown.to_string(), caret_at, caret_len);
    }
    let from = caret_at.saturating_sub(MAX_LINE / 3);
    let to = from + MAX_LINE;
    let body: String = cols
        .iter()
        .filter(|(at, _)| *at >= from && *at < to)
        .map(|(_, c)| c)
        .collect();
    let (prefix, suffix) = (
        if from > 0 { "..." } else { "" },
        if to < width { "..." } else { "" },
    );
    let caret_len = caret_len.min(to.saturating_sub(caret_at));
    (
        format!("{prefix}{body}{suffix}"),
        caret_at - from + prefix.len(),
        caret_len,
    )
}

/// Most diagnostics rendered for one run; the rest are counted.
pub const MAX_SHOWN: usize = 50;

/// Renders many diagnostics, errors and warnings each in source order,
/// errors first so that they are never lost among warnings; past
/// `MAX_SHOWN`, a line says how many more there were.
pub fn render_all(diags: &[Diagnostic], sources: &Sources) -> String {
    let mut sorted: Vec<&Diagnostic> = diags.iter().collect();
    sorted.sort_by_key(|d| (d.severity, d.span.file, d.span.start));
    let mut out = String::new();
    for d in sorted.iter().take(MAX_SHOWN) {
        out.push_str(&d.render(sources));
        out.push('\n');
    }
    if sorted.len() > MAX_SHOWN {
        out.push_str(&format!(
            "... and {} more not shown\n\n",
            sorted.len() - MAX_SHOWN
        ));
    }
    out
}

/// The candidate closest to `name` by edit distance, if close enough to be a
/// likely typo (at most a third of the name's length, and at least 1).
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, c)| (d, c))
        .map(|(_, c)| c)
}

/// Edit distance counting a swap of two neighbours as one edit (optimal
/// string alignment), so `wlak` is one edit from `walk`.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for i in 0..=a.len() {
        for j in 0..=b.len() {
            d[i * w + j] = if i == 0 || j == 0 {
                i + j
            } else {
                let cost = usize::from(a[i - 1] != b[j - 1]);
                let mut best = (d[(i - 1) * w + j] + 1)
                    .min(d[i * w + j - 1] + 1)
                    .min(d[(i - 1) * w + j - 1] + cost);
                if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                    best = best.min(d[(i - 2) * w + j - 2] + 1);
                }
                best
            };
        }
    }
    d[a.len() * w + b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::span::{FileId, Span};

    #[test]
    fn renders_caret_under_the_span() {
        let mut s = Sources::new();
        let f = s.add("x.gait", "gait a {\n    strid 30 mm\n}\n");
        let d = Diagnostic::error(Span::new(f, 13, 18), "unknown setting `strid`")
            .label("not a setting")
            .help("did you mean `stride`?");
        assert_eq!(
            d.render(&s),
            "error: unknown setting `strid`\n --> x.gait:2:5\n  |\n2 |     strid 30 mm\n  |     ^^^^^ not a setting\n  |\n  = help: did you mean `stride`?\n"
        );
    }

    #[test]
    fn tabs_and_wide_characters_keep_the_caret_aligned() {
        let mut s = Sources::new();
        let f = s.add("t.gait", "\t# 歩行\tstride x\n");
        let at = "\t# 歩行\tstride ".len();
        let d = Diagnostic::error(Span::new(f, at, at + 1), "m");
        let out = d.render(&s);
        let lines: Vec<&str> = out.lines().collect();
        // "    # 歩行    stride x": the two CJK characters are two columns each.
        assert_eq!(lines[3], "1 |     # 歩行    stride x");
        assert_eq!(lines[4], format!("  | {}^", " ".repeat(4 + 2 + 4 + 4 + 7)));
    }

    #[test]
    fn a_very_long_line_is_cut_around_the_caret() {
        let mut s = Sources::new();
        let line = format!("{}x{}", "a-".repeat(5000), "-b".repeat(5000));
        let f = s.add("l.gait", line.clone());
        let d = Diagnostic::error(Span::new(f, 10_000, 10_001), "m");
        let out = d.render(&s);
        let lines: Vec<&str> = out.lines().collect();
        assert!(lines[3].len() < MAX_LINE + 20, "{}", lines[3]);
        let caret = lines[4].find('^').unwrap();
        assert_eq!(lines[3].as_bytes()[caret], b'x', "{out}");
    }

    #[test]
    fn span_at_end_of_file_gets_one_caret() {
        let mut s = Sources::new();
        let f = s.add("e.gait", "gait a {");
        let d = Diagnostic::error(Span::new(FileId(f.0), 8, 8), "expected `}`");
        assert!(d.render(&s).contains("1 | gait a {\n  |         ^\n"));
    }

    #[test]
    fn suggestions_are_close_names_only() {
        assert_eq!(did_you_mean("trpod", ["tripod", "wave"]), Some("tripod"));
        assert_eq!(did_you_mean("xyz", ["tripod", "wave"]), None);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("wlak", "walk"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
    }
}
