//! `:save`: the session as a gait file that walks exactly as the session
//! did.
//!
//! A setting typed at the prompt (or `:set`) overrides every file and gait
//! setting, as `gait run --set` does; a file-level setting in a gait file
//! only gives gaits a default that their own settings win over. So with
//! overrides the saved file writes each one into every gait block (in place
//! of the gait's own setting of that name), and brings the gaits of loaded
//! files in, each with its file's settings and groups, rather than `use`
//! them: the file then stands alone and every gait gets the session's
//! values. Without overrides the loaded files are `use`d as they are.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use super::session::Session;
use crate::lang::{self, ast};

impl Session {
    /// The session as a gait file: its settings, definitions, and the last
    /// run's walks.
    pub fn saved_file(&self) -> String {
        let mut s = String::from("# Saved from a gait repl session.\n");
        let overrides = self.saved_overrides();
        for (k, v) in &overrides {
            let _ = writeln!(s, "{k} {v}");
        }
        if overrides.is_empty() {
            s.push_str(&self.source(&self.last_walks));
            return s;
        }
        let mut sources = lang::Sources::new();
        let (loaded, _) =
            lang::load::load_text("<repl>", &self.source(&[]), &self.dir, &mut sources);
        for (m, module) in loaded.modules.iter().enumerate() {
            let text = sources.text(module.file);
            for item in &module.ast.items {
                match item {
                    ast::Item::Gait(g) => {
                        s.push_str(&inline_gait(text, g, &module.ast, m == 0, &overrides));
                        s.push('\n');
                    }
                    // The session's own groups stay at file level; a loaded
                    // file's go into its gaits (`inline_gait`).
                    ast::Item::Group(g) if m == 0 => {
                        s.push_str(&text[g.span.start..g.span.end]);
                        s.push('\n');
                    }
                    _ => {}
                }
            }
        }
        for w in &self.last_walks {
            s.push_str(w);
            s.push('\n');
        }
        s
    }

    /// The overrides as they are written in a file: a relative `robot`
    /// path made absolute, as the session read it from its folder.
    fn saved_overrides(&self) -> BTreeMap<String, String> {
        let mut o = self.overrides.clone();
        if let Some(robot) = o.get_mut("robot") {
            let path = robot.trim_matches('"');
            if Path::new(path).is_relative() {
                *robot = format!("\"{}\"", self.dir.join(path).display());
            }
        }
        o
    }
}

/// The text of gait `g` (from module text `text`) with the overrides in its
/// block in place of its own settings of those names; for a loaded file's
/// gait (`main` false), also the file's settings and the file's groups it
/// uses, so that it walks as it did under `use`.
fn inline_gait(
    text: &str,
    g: &ast::GaitDef,
    module: &ast::File,
    main: bool,
    overrides: &BTreeMap<String, String>,
) -> String {
    let own = &text[g.span.start..g.span.end];
    let mut own_settings = Vec::new();
    let mut own_groups = Vec::new();
    let mut used_groups = Vec::new();
    let mut dropped = Vec::new();
    for item in &g.items {
        match item {
            ast::GaitItem::Setting(s) => {
                own_settings.push(s.name.node.as_str());
                if overrides.contains_key(&s.name.node) {
                    dropped.push((s.span.start - g.span.start, s.span.end - g.span.start));
                }
            }
            ast::GaitItem::Group(d) => own_groups.push(d.name.node.as_str()),
            ast::GaitItem::Phase(p) => {
                if let ast::PhaseKind::Legs(legs) = &p.kind {
                    used_groups.extend(legs.iter().filter_map(group_name));
                }
            }
            ast::GaitItem::Offsets(o) => {
                used_groups.extend(
                    o.entries
                        .iter()
                        .flat_map(|e| &e.legs)
                        .filter_map(group_name),
                );
            }
            ast::GaitItem::Duty(_) => {}
        }
    }
    let mut inserted = String::new();
    if !main {
        for item in &module.items {
            let line = match item {
                ast::Item::Setting(s)
                    if s.name.node != "robot"
                        && !own_settings.contains(&s.name.node.as_str())
                        && !overrides.contains_key(&s.name.node) =>
                {
                    &text[s.span.start..s.span.end]
                }
                ast::Item::Group(d)
                    if used_groups.contains(&d.name.node.as_str())
                        && !own_groups.contains(&d.name.node.as_str()) =>
                {
                    &text[d.span.start..d.span.end]
                }
                _ => continue,
            };
            let _ = writeln!(inserted, "    {line}");
        }
    }
    for (k, v) in overrides {
        if k != "robot" {
            let _ = writeln!(inserted, "    {k} {v}");
        }
    }
    // The removed settings leave an empty statement (a blank line, or `;`
    // beside others), which the grammar allows.
    let mut out = own.to_string();
    for &(start, end) in dropped.iter().rev() {
        out.replace_range(start..end, "");
    }
    let brace = out.find('{').map_or(out.len(), |i| i + 1);
    out.insert_str(brace, &format!("\n{inserted}"));
    out
}

/// The group a leg reference names, if it names one.
fn group_name(l: &ast::LegRef) -> Option<&str> {
    match &l.target {
        ast::LegTarget::Group(name) => Some(name.as_str()),
        ast::LegTarget::Number(_) => None,
    }
}
