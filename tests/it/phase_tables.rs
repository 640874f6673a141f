//! A snapshot of every shipped gait's compiled phase table (`gait check
//! --phases`), so that a change in the language or the compiler shows up as
//! a diff to review. Update with `INSTA_UPDATE=always cargo test` (never
//! under `CI=true`): the test then fails, naming the snapshots it rewrote.
use gaitscript::lang::{analyze_file, Options};

/// Every snapshot file and its text.
fn snapshots() -> Vec<(std::path::PathBuf, String)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/it/snapshots");
    let mut out: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "snap"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect();
    out.sort();
    out
}

#[test]
fn shipped_gaits_compile_to_their_phase_tables() {
    let update = std::env::var("INSTA_UPDATE").unwrap_or_default();
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    assert!(
        !(ci && (update == "always" || update == "new")),
        "INSTA_UPDATE={update} under CI=true: nothing is blessed in CI"
    );
    let before = snapshots();
    insta::glob!("../../gaits", "*.gait", |path| {
        let a = analyze_file(path, &Options::default(), &gaitscript::import::load_robot).unwrap();
        assert_eq!(a.diagnostics, vec![], "{}", a.render());
        let program = a.program.expect("no errors, so a program");
        // Paths in the table are as given; make them independent of the checkout.
        let table = program
            .to_string()
            .replace(&format!("{}/", env!("CARGO_MANIFEST_DIR")), "");
        insta::assert_snapshot!(table);
    });
    // A snapshot rewritten (INSTA_UPDATE=always) passed insta's assertion:
    // fail here instead, so that a bless is looked at.
    let after = snapshots();
    let changed: Vec<String> = before
        .iter()
        .zip(&after)
        .filter(|(a, b)| a != b)
        .map(|(a, _)| a.0.display().to_string())
        .collect();
    assert!(
        changed.is_empty() && before.len() == after.len(),
        "snapshots rewritten, check the change: {changed:?}"
    );
}

#[test]
fn the_paper_gaits_have_the_cycle_times_and_velocities_of_table_2() {
    // 1.5 s per leg group: tripod 2 groups, quadruped 4, pentapod 6.
    for (file, cycle, velocity_mm_s) in [
        ("gaits/tripod.gait", 3.0, 10.0),
        ("gaits/quadruped.gait", 6.0, 5.0),
        ("gaits/pentapod.gait", 9.0, 30.0 / 9.0),
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let p = analyze_file(&path, &Options::default(), &gaitscript::import::load_robot)
            .unwrap()
            .program
            .unwrap();
        let w = p.walks().next().unwrap();
        assert!((w.cycle_time() - cycle).abs() < 1e-12, "{file}");
        assert!(
            (w.nominal_velocity() * 1e3 - velocity_mm_s).abs() < 1e-9,
            "{file}"
        );
        assert_eq!(w.cycles, 5);
    }
}
