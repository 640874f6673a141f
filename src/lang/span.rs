//! Where things are: files of source text and byte spans into them.

use std::path::{Path, PathBuf};

/// Index of a source in [`Sources`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct FileId(pub u32);

/// A byte range `start..end` in one source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Span {
    pub file: FileId,
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(file: FileId, start: usize, end: usize) -> Span {
        Span { file, start, end }
    }

    /// From the start of `self` to the end of `other` (same file).
    pub fn to(self, other: Span) -> Span {
        Span {
            end: other.end.max(self.end),
            ..self
        }
    }
}

/// A value and where it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Spanned<T> {
    pub node: T,
    pub span: Span,
}

impl<T> Spanned<T> {
    pub fn new(node: T, span: Span) -> Self {
        Spanned { node, span }
    }
}

/// One source text: a file, or the REPL's input.
#[derive(Debug, Clone)]
pub struct Source {
    /// The path as the user wrote or sees it (relative paths stay relative).
    pub path: PathBuf,
    pub text: String,
    /// Byte offset of the start of every line, for O(log n) line lookups.
    line_starts: Vec<usize>,
}

/// Every source text of one run, so that diagnostics can quote any of them.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    files: Vec<Source>,
}

impl Sources {
    pub fn new() -> Sources {
        Sources::default()
    }

    pub fn add(&mut self, path: impl Into<PathBuf>, text: impl Into<String>) -> FileId {
        let text = text.into();
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        self.files.push(Source {
            path: path.into(),
            text,
            line_starts,
        });
        FileId(self.files.len() as u32 - 1)
    }

    pub fn get(&self, id: FileId) -> &Source {
        &self.files[id.0 as usize]
    }

    /// Every file's path, in the order they were added.
    pub fn paths(&self) -> Vec<PathBuf> {
        self.files.iter().map(|f| f.path.clone()).collect()
    }

    pub fn path(&self, id: FileId) -> &Path {
        &self.get(id).path
    }

    pub fn text(&self, id: FileId) -> &str {
        &self.get(id).text
    }

    /// The source text a span covers.
    pub fn slice(&self, span: Span) -> &str {
        let t = self.text(span.file);
        t.get(span.start..span.end).unwrap_or("")
    }

    /// 1-based line and 1-based column (in characters) of a byte offset.
    pub fn line_col(&self, file: FileId, at: usize) -> (usize, usize) {
        let src = self.get(file);
        let t = &src.text;
        let mut at = at.min(t.len());
        while !t.is_char_boundary(at) {
            at -= 1;
        }
        // The last line start at or before `at`.
        let line = src.line_starts.partition_point(|&s| s <= at);
        let line_start = src.line_starts[line - 1];
        (line, t[line_start..at].chars().count() + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_on_line_starts_middles_and_ends() {
        let mut s = Sources::new();
        let f = s.add("x", "ab\ncé\n\nx");
        assert_eq!(s.line_col(f, 0), (1, 1));
        assert_eq!(s.line_col(f, 2), (1, 3), "the newline itself ends line 1");
        assert_eq!(s.line_col(f, 3), (2, 1));
        assert_eq!(s.line_col(f, 5), (2, 2), "inside é rounds down to it");
        assert_eq!(s.line_col(f, 6), (2, 3), "é is one column");
        assert_eq!(s.line_col(f, 7), (3, 1));
        assert_eq!(s.line_col(f, 8), (4, 1));
        assert_eq!(s.line_col(f, 99), (4, 2), "past the end clamps");
    }
}
