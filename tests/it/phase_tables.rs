//! A snapshot of every shipped gait's compiled phase table (`gait check
//! --phases`), so that a change in the language or the compiler shows up as
//! a diff to review. Update with `INSTA_UPDATE=always cargo test`, then read
//! the diff.
use gaitscript::lang::{analyze_file, Options};
use gaitscript::robot::Robot;

#[test]
fn shipped_gaits_compile_to_their_phase_tables() {
    insta::glob!("../../gaits", "*.gait", |path| {
        let a = analyze_file(path, &Options::default(), &Robot::load).unwrap();
        assert_eq!(a.diagnostics, vec![], "{}", a.render());
        let program = a.program.expect("no errors, so a program");
        // Paths in the table are as given; make them independent of the checkout.
        let table = program
            .to_string()
            .replace(&format!("{}/", env!("CARGO_MANIFEST_DIR")), "");
        insta::assert_snapshot!(table);
    });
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
        let p = analyze_file(&path, &Options::default(), &Robot::load)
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
