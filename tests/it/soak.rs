//! Walks judged over minutes, as a person lets a robot run (issue 33):
//! no clamped target, no joint target faster than the servo turns, the
//! feet where the stance put them, the speed the plan's, the CoG inside
//! the support, no fall. `make test` walks the tripod for 90 s;
//! `make soak` (run by `.ci/run` after `make test`) walks every shipped
//! gait for 600 s and a program of 40 one-cycle walks and ten squares.

use crate::common::*;

use gaitscript::engine::{self, Outcome, RunOptions, RunReport};
use gaitscript::lang::{analyze_file, analyze_text, Options};
use gaitscript::metrics::WalkMetrics;

/// The stance's drift allowed at a walk's end, mm: 10 mm, the bar.
/// The shipped gaits end 1.2 to 5.2 mm off after 600 s (the trunk sways
/// and sags over its feet by that much while it stands), where planning
/// from the landings drifted 76 mm.
const DRIFT_MM: f64 = 10.0;

/// How far the speed may be from the nominal one: 2 %, the bar.
/// The pace loop brings a long walk within 1 % (docs/PHYSICS.md).
const SPEED_SHARE: f64 = 0.02;

/// `program` (a gait file's text, read as if it stood in `gaits/`) run
/// on the default hexapod.
fn run_program(program: &str) -> RunReport {
    let name = root().join("gaits/soak.gait");
    let a = analyze_text(
        name.to_str().unwrap(),
        program,
        &root().join("gaits"),
        &Options::default(),
        &gaitscript::import::load_robot,
    )
    .unwrap();
    let p = a
        .program
        .clone()
        .unwrap_or_else(|| panic!("{}", a.render()));
    engine::run(&p, &a.robot, RunOptions::default()).unwrap()
}

/// Every walk clean: what "walks clean" means, checked walk by walk.
fn assert_clean(what: &str, r: &RunReport) {
    assert_eq!(r.outcome, Outcome::Completed, "{what}");
    for w in &r.walks {
        let row = serde_json::to_string(w).unwrap();
        assert!(!w.fell, "{what}: fell: {row}");
        assert_eq!(w.clamped_periods, 0, "{what}: clamped: {row}");
        assert_eq!(w.fast_target_periods, 0, "{what}: too fast: {row}");
        assert!(w.min_stability_margin_mm > 0.0, "{what}: margin: {row}");
        assert!(w.stance_drift_mm < DRIFT_MM, "{what}: drift: {row}");
    }
}

/// The walks' distance over their time against their nominal speed, or,
/// for a walk that turns on the spot, its turn against the plan's.
fn assert_on_pace(what: &str, walks: &[WalkMetrics], planned_turn_deg: f64) {
    let distance: f64 = walks.iter().map(|w| w.distance_mm).sum();
    let time: f64 = walks.iter().map(|w| w.duration_s).sum();
    let nominal = walks[0].nominal_velocity_mm_s;
    if nominal > 0.0 {
        let share = distance / time / nominal - 1.0;
        assert!(
            share.abs() < SPEED_SHARE,
            "{what}: {:.2} % off the nominal speed",
            share * 100.0
        );
    } else {
        let turned: f64 = walks.iter().map(|w| w.turn_deg).sum();
        let share = turned / planned_turn_deg - 1.0;
        assert!(
            share.abs() < SPEED_SHARE,
            "{what}: turned {turned:.1} of {planned_turn_deg:.1} deg"
        );
    }
}

/// A shipped gait walked for `seconds`: clean, and on pace.
fn soak(file: &str, gait: &str, seconds: f64) {
    let a = analyze_file(
        &root().join("gaits").join(file),
        &Options::default(),
        &gaitscript::import::load_robot,
    )
    .unwrap();
    let walk = a
        .program
        .as_ref()
        .unwrap()
        .walks()
        .find(|w| w.gait == gait)
        .unwrap()
        .clone();
    let cycles = (seconds / walk.cycle_time()).ceil() as u32;
    let r = run_program(&format!("use \"{file}\"\nwalk {gait} {cycles} cycles\n"));
    assert_clean(file, &r);
    let turn = walk.settings.turn.to_degrees() * f64::from(cycles);
    assert_on_pace(file, &r.walks, turn);
}

/// `make test`'s long walk: 90 s of the tripod (30 cycles), where planning
/// from the landings first clamped a target at 86 s.
#[test]
fn the_tripod_walks_90_seconds_clean() {
    soak("tripod.gait", "tripod", 90.0);
}

const SOAK_S: f64 = 600.0;

#[test]
#[ignore = "make soak"]
fn soak_tripod() {
    soak("tripod.gait", "tripod", SOAK_S);
}

#[test]
#[ignore = "make soak"]
fn soak_wave() {
    soak("wave.gait", "wave", SOAK_S);
}

#[test]
#[ignore = "make soak"]
fn soak_ripple() {
    soak("ripple.gait", "ripple", SOAK_S);
}

#[test]
#[ignore = "make soak"]
fn soak_quadruped() {
    soak("quadruped.gait", "quadruped", SOAK_S);
}

#[test]
#[ignore = "make soak"]
fn soak_pentapod() {
    soak("pentapod.gait", "pentapod", SOAK_S);
}

#[test]
#[ignore = "make soak"]
fn soak_crab() {
    soak("crab.gait", "crab", SOAK_S);
}

#[test]
#[ignore = "make soak"]
fn soak_turn() {
    soak("turn.gait", "turn", SOAK_S);
}

#[test]
#[ignore = "make soak"]
fn soak_standard_tripod() {
    soak("standard-tripod.gait", "standard_tripod", SOAK_S);
}

#[test]
#[ignore = "make soak"]
fn soak_standard_quadruped() {
    soak("standard-quadruped.gait", "standard_quadruped", SOAK_S);
}

#[test]
#[ignore = "make soak"]
fn soak_standard_pentapod() {
    soak("standard-pentapod.gait", "standard_pentapod", SOAK_S);
}

/// The program: forty one-cycle walks (each starts from where the
/// last one left the feet), then ten squares by heading. Every walk clean,
/// and the whole program on pace.
#[test]
#[ignore = "make soak"]
fn soak_one_cycle_walks_and_squares() {
    let text = std::fs::read_to_string(root().join("tests/soak/squares.gait")).unwrap();
    let r = run_program(&text.replace("../../gaits/", ""));
    assert_eq!(r.walks.len(), 80);
    assert_clean("squares.gait", &r);
    assert_on_pace("squares.gait", &r.walks, 0.0);
}
