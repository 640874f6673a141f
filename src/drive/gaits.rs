//! The gaits a drive walks: each of a program's gaits (its own and those
//! it `use`s) compiled by the language as one cycle of a walk, checked as
//! the language checks any walk. The program's own walks are checked, not
//! walked.

use std::path::Path;

use crate::lang::{self, Walk};

/// The shipped gaits a drive without a file walks: the tripod first.
const BUILT_IN: [&str; 3] = [
    include_str!("../../gaits/tripod.gait"),
    include_str!("../../gaits/wave.gait"),
    include_str!("../../gaits/ripple.gait"),
];

/// The shipped tripod, wave and ripple, without their walks.
pub fn built_in() -> String {
    BUILT_IN
        .iter()
        .map(|t| {
            t.lines()
                .filter(|l| !l.trim_start().starts_with("walk "))
                .collect::<Vec<_>>()
                .join("\n")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The program `text` (named `name`, its paths from `dir`) analysed with
/// one walk of each of its gaits added, and those walks, in the order the
/// gaits are defined (none if the program has errors: the analysis says
/// which).
pub fn compile(
    name: &str,
    text: &str,
    dir: &Path,
    opts: &lang::Options,
) -> Result<(lang::Analysis, Option<Vec<Walk>>), lang::LangError> {
    let mut sources = lang::Sources::new();
    let (loaded, _) = lang::load::load_text(name, text, dir, &mut sources);
    let names: Vec<String> = loaded
        .modules
        .iter()
        .flat_map(|m| m.ast.items.iter())
        .filter_map(|i| match i {
            lang::ast::Item::Gait(g) => Some(g.name.node.clone()),
            _ => None,
        })
        .collect();
    let mut whole = text.to_string();
    for g in &names {
        whole.push_str(&format!("\nwalk {g} 1 cycles"));
    }
    whole.push('\n');
    let mut analysis = lang::analyze_text(name, &whole, dir, opts, &crate::import::load_robot)?;
    let walks = analysis.program.take().map(|program| {
        let walks: Vec<Walk> = program.walks().cloned().collect();
        walks[walks.len() - names.len()..].to_vec()
    });
    Ok((analysis, walks))
}
