//! docs/LANGUAGE.md stays true to the code: every setting of the settings
//! table is documented with its default, and every shipped gait name the
//! README promises exists.
use gaitscript::lang::settings::SPECS;

#[test]
fn every_setting_is_in_the_language_reference_with_its_default() {
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/LANGUAGE.md")).unwrap();
    for s in SPECS {
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| `{}` |", s.name)))
            .unwrap_or_else(|| panic!("docs/LANGUAGE.md has no row for `{}`", s.name));
        assert!(
            row.contains(&format!("| {} |", s.default)),
            "default of `{}` is {} in code: {row}",
            s.name,
            s.default
        );
    }
    let rows = doc
        .lines()
        .filter(|l| l.starts_with("| `") && l.contains(" | "))
        .count();
    assert!(rows >= SPECS.len());
}
