//! Reading a gait file and the files it `use`s: paths relative to the
//! including file, each file read once, include cycles reported.

use std::path::{Path, PathBuf};

use super::ast;
use super::diagnostic::Diagnostic;
use super::parse::parse_file;
use super::span::{FileId, Sources, Span};
use crate::input::files::{self, limit, FileError};

/// One parsed file.
#[derive(Debug, Clone)]
pub struct Module {
    pub file: FileId,
    pub ast: ast::File,
    /// Indices (into `Loaded::modules`) of the modules it `use`s.
    pub uses: Vec<usize>,
}

/// The main file (module 0) and everything it includes.
#[derive(Debug, Clone, Default)]
pub struct Loaded {
    pub modules: Vec<Module>,
}

/// Loads `path` and its includes into `sources`. A file that cannot be read
/// or parsed is a diagnostic at its `use`, except the main file being
/// unreadable (missing, not a regular file, past [`limit::GAIT`], not
/// UTF-8), which is an error for the caller.
pub fn load(path: &Path, sources: &mut Sources) -> Result<(Loaded, Vec<Diagnostic>), FileError> {
    let text = read_text(path)?;
    Ok(load_as(path, text, sources))
}

/// Loads `text` as if it were the file at `path`: its name, and its `use`
/// paths relative to `path`'s folder (`gait optimize`'s variants of a file,
/// written elsewhere).
pub fn load_as(path: &Path, text: String, sources: &mut Sources) -> (Loaded, Vec<Diagnostic>) {
    let mut loader = Loader {
        loaded: Loaded::default(),
        keys: Vec::new(),
        stack: Vec::new(),
        diags: Vec::new(),
    };
    let key = canonical(path);
    let id = sources.add(path, text);
    loader.add(sources, id, key);
    (loader.loaded, loader.diags)
}

/// A gait file's text, read as the main file is (within its limit, UTF-8).
pub fn read_main(path: &Path) -> Result<String, FileError> {
    read_text(path)
}

/// Loads text that is not a file (the REPL, tests) as the main module;
/// its `use` paths are relative to `dir`.
pub fn load_text(
    name: &str,
    text: &str,
    dir: &Path,
    sources: &mut Sources,
) -> (Loaded, Vec<Diagnostic>) {
    let mut loader = Loader {
        loaded: Loaded::default(),
        keys: Vec::new(),
        stack: Vec::new(),
        diags: Vec::new(),
    };
    let id = sources.add(name, text);
    loader.add(sources, id, dir.join(name));
    (loader.loaded, loader.diags)
}

/// A gait file's text: a regular file of at most [`limit::GAIT`] bytes
/// (`/dev/zero` would otherwise be read without end), in UTF-8.
fn read_text(path: &Path) -> Result<String, FileError> {
    let bytes = files::read_limited(path, limit::GAIT)?;
    files::text_of(bytes).map_err(|e| {
        FileError::Io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            e.to_string(),
        ))
    })
}

fn canonical(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

struct Loader {
    loaded: Loaded,
    /// Canonical path of each module, to read each file once.
    keys: Vec<PathBuf>,
    /// Modules being loaded (for cycle detection), as (module, canonical path).
    stack: Vec<(usize, PathBuf)>,
    diags: Vec<Diagnostic>,
}

impl Loader {
    fn add(&mut self, sources: &mut Sources, id: FileId, key: PathBuf) -> Option<usize> {
        let ast = match parse_file(id, sources.text(id)) {
            Ok(ast) => ast,
            Err(d) => {
                self.diags.extend(d);
                ast::File { items: Vec::new() }
            }
        };
        let index = self.loaded.modules.len();
        self.loaded.modules.push(Module {
            file: id,
            ast: ast.clone(),
            uses: Vec::new(),
        });
        self.keys.push(key.clone());
        self.stack.push((index, key));
        let dir = sources
            .path(id)
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        for item in &ast.items {
            if let ast::Item::Use(u) = item {
                if let Some(m) = self.include(sources, &dir, &u.node, u.span) {
                    self.loaded.modules[index].uses.push(m);
                }
            }
        }
        self.stack.pop();
        Some(index)
    }

    fn include(
        &mut self,
        sources: &mut Sources,
        dir: &Path,
        rel: &str,
        span: Span,
    ) -> Option<usize> {
        let path = dir.join(rel);
        let key = canonical(&path);
        if let Some(pos) = self.stack.iter().position(|(_, k)| *k == key) {
            let chain: Vec<String> = self.stack[pos..]
                .iter()
                .map(|(m, _)| {
                    sources
                        .path(self.loaded.modules[*m].file)
                        .display()
                        .to_string()
                })
                .chain(std::iter::once(path.display().to_string()))
                .collect();
            self.diags.push(
                Diagnostic::error(span, format!("include cycle: {}", chain.join(" -> ")))
                    .help("a file cannot `use` itself, directly or through other files"),
            );
            return None;
        }
        if let Some(m) = self.keys.iter().position(|k| *k == key) {
            return Some(m);
        }
        match read_text(&path) {
            Ok(text) => {
                let id = sources.add(&path, text);
                self.add(sources, id, key)
            }
            Err(e) => {
                self.diags.push(
                    Diagnostic::error(span, format!("cannot read `{}`: {e}", path.display()))
                        .label("used here"),
                );
                None
            }
        }
    }
}
