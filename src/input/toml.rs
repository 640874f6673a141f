//! TOML input files (robot descriptions, world files, overlays): read with
//! their size limit and UTF-8 checked, deserialised with the field of the
//! first problem named and its `line:col` found, and the one way their
//! errors are written.

use std::path::Path;

use serde::Deserialize;

/// `[f64; N]` from an array of exactly N numbers: serde's own takes the
/// first N and drops the rest (`[-80, 90, 3]` read as `[-80, 90]`).
pub(crate) fn exactly<'de, D, const N: usize>(d: D) -> Result<[f64; N], D::Error>
where
    D: serde::Deserializer<'de>,
{
    let v = Vec::<f64>::deserialize(d)?;
    let n = v.len();
    v.try_into().map_err(|_| {
        serde::de::Error::invalid_length(n, &format!("an array of {N} numbers").as_str())
    })
}

/// A description file's text: read with the size limit, UTF-8 checked.
/// The error says what is wrong with the file (its name is the caller's).
pub(crate) fn read_toml_text(path: &Path) -> Result<String, String> {
    let bytes = crate::input::files::read_limited(path, crate::input::files::limit::TOML)
        .map_err(|e| format!("cannot read it: {e}"))?;
    crate::input::files::text_of(bytes).map_err(|e| e.to_string())
}

/// Where a description's TOML could not be read into `T`: the `line:col`
/// when known, the dotted field (empty for the whole file) and the problem.
pub(crate) type TomlProblem = (Option<(usize, usize)>, String, String);

/// Deserialises TOML text, naming the field of the first problem.
pub(crate) fn from_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, TomlProblem> {
    let de = toml::Deserializer::new(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let mut field = e.path().to_string();
        if field == "." {
            field.clear();
        }
        let inner = e.into_inner();
        let mut problem = inner.message().trim().to_string();
        // serde says "missing field `x`" about the table; name the field itself.
        if let Some(name) = problem
            .strip_prefix("missing field `")
            .and_then(|r| r.strip_suffix('`'))
        {
            field = if field.is_empty() {
                name.to_string()
            } else {
                format!("{field}.{name}")
            };
            problem = "is missing".to_string();
        } else if field.is_empty() {
            problem = format!("invalid TOML: {problem}");
        }
        (
            inner.span().map(|s| line_col(text, s.start)),
            field,
            problem,
        )
    })
}

/// Where the dotted `field` (`fault[1].leg`, `ground.angle_deg`,
/// `legs[3]`) is written in TOML `text`, `line:col` of its key or of the
/// header that opens it, when it is a key of a `[table]` or `[[array]]`
/// (or of the top level); `None` for what this cannot find (inline tables
/// and arrays, fields left out).
pub(crate) fn locate(text: &str, field: &str) -> Option<(usize, usize)> {
    // A key inside an inline table (`tibia = { length_m = ... }`): the
    // line of the table's own key.
    let mut f = field;
    loop {
        if let Some(at) = locate_exactly(text, f) {
            return Some(inline_entry(text, f, at).unwrap_or(at));
        }
        f = &f[..f.rfind('.')?];
    }
}

/// [`locate`], or else the line of a `[field]` or `[[field]]` header (a
/// table that is not one of the file's, as `[urdf]` or a misspelt one).
pub(crate) fn locate_table(text: &str, field: &str) -> Option<(usize, usize)> {
    locate(text, field).or_else(|| {
        text.lines().enumerate().find_map(|(n, line)| {
            let t = line.trim_start();
            let name = t
                .strip_prefix("[[")
                .and_then(|r| r.split_once("]]"))
                .or_else(|| t.strip_prefix('[').and_then(|r| r.split_once(']')))
                .map(|(name, _)| name.trim());
            (name == Some(field)).then(|| (n + 1, line.len() - t.len() + 1))
        })
    })
}

/// Entry `i` of an inline array of tables (`map = [` with an entry a line,
/// `{ ... }`) when `field` is `...name[i]` and `at` is the array's line.
fn inline_entry(text: &str, field: &str, (line, _): (usize, usize)) -> Option<(usize, usize)> {
    let i: usize = field
        .rsplit('.')
        .next()?
        .split_once('[')?
        .1
        .trim_end_matches(']')
        .parse()
        .ok()?;
    let mut lines = text.lines().enumerate().skip(line - 1);
    let (_, first) = lines.next()?;
    let after = &first[first.find("= [")? + 3..];
    let mut seen = 0;
    for (n, l) in std::iter::once((line - 1, after)).chain(lines) {
        if let Some(c) = l.find('{') {
            if seen == i {
                let col = if n + 1 == line {
                    first.len() - after.len() + c
                } else {
                    c
                };
                return Some((n + 1, col + 1));
            }
            seen += 1;
        }
        if l.contains(']') && !l.contains('[') && l.trim_start().starts_with(']') {
            return None;
        }
    }
    None
}

fn locate_exactly(text: &str, field: &str) -> Option<(usize, usize)> {
    let mut segs: Vec<(&str, Option<usize>)> = Vec::new();
    for part in field.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, rest.trim_end_matches(']').parse().ok()),
            None => (part, None),
        };
        segs.push((name, index));
    }
    let ((last, last_index), parents) = segs.split_last()?;
    let parent: Vec<&str> = parents.iter().map(|(n, _)| *n).collect();
    let parent = parent.join(".");
    let parent_index = parents.last().and_then(|(_, i)| *i);
    // A field that is itself an array of tables' entry: find its header.
    let (want_header, want_index, key) = match last_index {
        Some(i) if parents.is_empty() || !text.contains(&format!("{last} =")) => {
            let mut h = parent.clone();
            if !h.is_empty() {
                h.push('.');
            }
            h.push_str(last);
            (h, Some(*i), None)
        }
        _ => (parent, parent_index, Some(*last)),
    };
    let mut inside = want_header.is_empty();
    let mut seen: std::collections::HashMap<String, usize> = Default::default();
    for (n, line) in text.lines().enumerate() {
        let t = line.trim_start();
        let col = line.len() - t.len() + 1;
        if let Some(rest) = t.strip_prefix("[[") {
            let name = rest.split("]]").next().unwrap_or("").trim().to_string();
            let k = seen.entry(name.clone()).or_insert(0);
            let here = *k;
            *k += 1;
            inside = name == want_header && want_index.is_none_or(|i| i == here);
            if inside && key.is_none() {
                return Some((n + 1, col));
            }
        } else if let Some(rest) = t.strip_prefix('[') {
            let name = rest.split(']').next().unwrap_or("").trim();
            inside = name == want_header && want_index.is_none();
            if inside && key.is_none() {
                return Some((n + 1, col));
            }
        } else if inside {
            if let (Some(key), Some((k, _))) = (key, t.split_once('=')) {
                if k.trim() == key {
                    return Some((n + 1, col));
                }
            }
        }
    }
    None
}

/// 1-based line and column (in characters) of byte offset `at`.
pub(crate) fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..text.floor_char_boundary_compat(at)];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

trait FloorCharBoundary {
    fn floor_char_boundary_compat(&self, at: usize) -> usize;
}

impl FloorCharBoundary for str {
    fn floor_char_boundary_compat(&self, mut at: usize) -> usize {
        while !self.is_char_boundary(at) {
            at -= 1;
        }
        at
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_characters() {
        assert_eq!(line_col("ab\ncé\nx", 0), (1, 1));
        assert_eq!(line_col("ab\ncé\nx", 3), (2, 1));
        assert_eq!(line_col("ab\ncé\nx", 7), (3, 1));
    }
}
