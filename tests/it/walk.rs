//! The walking engine on the shipped gaits: the paper's three walk at their
//! nominal speed, beat the standard gaits, survive a push, every other gait
//! walks, the turn turns, and two runs are identical.

use crate::common::*;

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};

use gaitscript::engine::{self, Outcome, RunOptions, RunReport};
use gaitscript::lang::{analyze_file, Options};
use gaitscript::metrics::WalkMetrics;

/// Runs a shipped gait once per test binary (they are deterministic): a
/// test that asks for a run another is computing waits for it.
fn run(file: &str, overrides: &[&str], trace: bool) -> RunReport {
    type Slot = Arc<OnceLock<RunReport>>;
    static CACHE: OnceLock<Mutex<HashMap<String, Slot>>> = OnceLock::new();
    let key = format!("{file} {overrides:?} {trace}");
    let slot = CACHE
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .entry(key)
        .or_default()
        .clone();
    slot.get_or_init(|| {
        let opts = Options {
            robot: None,
            overrides: overrides.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        };
        let a = analyze_file(&root().join(file), &opts, &gaitscript::import::load_robot).unwrap();
        let program = a
            .program
            .clone()
            .unwrap_or_else(|| panic!("{file}: {}", a.render()));
        engine::run(
            &program,
            &a.robot,
            RunOptions {
                trace,
                profile: false,
            },
        )
        .unwrap()
    })
    .clone()
}

fn walk(file: &str) -> WalkMetrics {
    let r = run(file, &[], false);
    assert_eq!(r.outcome, Outcome::Completed, "{file}");
    assert_eq!(r.walks.len(), 1, "{file}");
    r.walks[0].clone()
}

fn finite(w: &WalkMetrics) -> bool {
    [
        w.duration_s,
        w.distance_mm,
        w.velocity_mm_s,
        w.nominal_velocity_mm_s,
        w.mean_error_mm,
        w.rms_error_mm,
        w.area_mm_s,
        w.max_error_mm,
        w.min_stability_margin_mm,
        w.turn_deg,
        w.energy_j,
        w.cost_of_transport,
    ]
    .iter()
    .all(|v| v.is_finite())
}

/// The bars: nominal velocity within 1 % of Table 2's; measured
/// velocity (distance after the settle hold, over T) within 8 % of it, and
/// the distance within 8 % of 5 × 30 mm. 8 % is the allowance for
/// feet landing a little short or slipping; the nominal 1 % only absorbs
/// the table's rounding of 10/3 to 3.33.
#[test]
fn the_paper_gaits_walk_five_cycles_at_their_nominal_velocity() {
    for (file, nominal) in [
        ("gaits/tripod.gait", 10.0),
        ("gaits/quadruped.gait", 5.0),
        ("gaits/pentapod.gait", 3.33),
    ] {
        let w = walk(file);
        assert!(!w.fell && finite(&w), "{file}: {w:?}");
        assert_eq!(w.cycles, 5);
        assert!(
            (w.nominal_velocity_mm_s - nominal).abs() <= 0.01 * nominal,
            "{file}: {w:?}"
        );
        assert!(
            (w.velocity_mm_s - w.nominal_velocity_mm_s).abs() <= 0.08 * w.nominal_velocity_mm_s,
            "{file}: {w:?}"
        );
        assert!(
            (w.distance_mm - 150.0).abs() <= 0.08 * 150.0,
            "{file}: {w:?}"
        );
        assert_eq!(w.clamped_periods, 0, "{file}: every target reachable");
        assert!(
            w.min_stability_margin_mm > 0.0,
            "{file}: CoG always inside the polygon"
        );
    }
}

/// The paper's comparison: with the balance controller the CoG stays
/// closer to the support centroid than in the standard gait (balance off,
/// Recovery phase).
#[test]
fn each_balanced_paper_gait_has_a_lower_mean_error_than_its_standard_gait() {
    for g in ["tripod", "quadruped", "pentapod"] {
        let balanced = walk(&format!("gaits/{g}.gait"));
        let standard = walk(&format!("gaits/standard-{g}.gait"));
        assert!(balanced.balance && !standard.balance);
        assert!(
            balanced.mean_error_mm < standard.mean_error_mm,
            "{g}: balanced {} mm, standard {} mm",
            balanced.mean_error_mm,
            standard.mean_error_mm
        );
        // The standard gait still walks: its recovery phase pulls the trunk.
        assert!(
            (standard.distance_mm - 150.0).abs() <= 0.08 * 150.0,
            "{g}: {standard:?}"
        );
    }
}

/// A 15 N sideways push for 100 ms, 5 s into the tripod walk: 77 % of what
/// friction can hold (μ m g = 19 N), enough to move the trunk, not to slide
/// the feet. The robot must not fall, must be moved by at least 3 mm (else
/// the test proves nothing), and come back within 1 mm of the unpushed walk
/// by 3 s later.
#[test]
fn the_robot_recovers_from_a_push() {
    let push = [
        "push=15N",
        "push_at=5s",
        "push_duration=100ms",
        "push_direction=0deg",
    ];
    let pushed = run("gaits/tripod.gait", &push, true);
    let calm = run("gaits/tripod.gait", &[], true);
    assert_eq!(pushed.outcome, Outcome::Completed);
    assert!(!pushed.walks[0].fell);
    let start = 1.0 + 5.0; // start-up, then 5 s into the walk
    let dev: Vec<(f64, f64)> = pushed
        .trace
        .iter()
        .zip(&calm.trace)
        .filter(|(a, _)| a.t >= start && a.t <= start + 3.0)
        .map(|(a, b)| (a.t, (a.trunk[0] - b.trunk[0]) * 1e3))
        .collect();
    let biggest = dev.iter().map(|d| d.1.abs()).fold(0.0, f64::max);
    assert!(biggest >= 3.0, "the push moved the trunk only {biggest} mm");
    let last = dev.last().unwrap().1.abs();
    assert!(
        last < 1.0,
        "3 s after the push the trunk is still {last} mm off"
    );
    assert!((pushed.walks[0].distance_mm - 150.0).abs() <= 0.08 * 150.0);
}

#[test]
fn every_other_shipped_gait_walks_without_falling() {
    for file in [
        "gaits/wave.gait",
        "gaits/ripple.gait",
        "gaits/crab.gait",
        "gaits/tripod-to-wave.gait",
    ] {
        let r = run(file, &[], false);
        assert_eq!(r.outcome, Outcome::Completed, "{file}");
        for w in &r.walks {
            assert!(!w.fell && finite(w), "{file}: {w:?}");
            // Each walks at least half its nominal distance in its direction.
            let nominal = w.nominal_velocity_mm_s * w.duration_s;
            assert!(w.distance_mm > 0.5 * nominal, "{file}: {w:?}");
        }
    }
    assert_eq!(run("gaits/tripod-to-wave.gait", &[], false).walks.len(), 2);
}

/// Debounced, a foot's contact changes once at its lift and once at its
/// touchdown: for the paper's gaits, balanced and standard, exactly twice per
/// swing (each leg swings once a cycle). Past the balance gains' stable range
/// (the tripod is clean to kx = ky = 0.15, changes contact more often from
/// 0.18, falls at 0.25: docs/PHYSICS.md) the stance feet chatter, and the
/// walk says so rather than passing its flickering margin off as balance.
#[test]
fn feet_change_contact_twice_per_swing_unless_they_chatter() {
    for g in ["tripod", "quadruped", "pentapod"] {
        for file in [
            format!("gaits/{g}.gait"),
            format!("gaits/standard-{g}.gait"),
        ] {
            let w = walk(&file);
            assert_eq!(w.swings, 6 * w.cycles, "{file}");
        }
    }
    // Every shipped gait, each of its walks.
    let mut files: Vec<_> = std::fs::read_dir(root().join("gaits"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "gait"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "{files:?}");
    for path in files {
        let file = format!("gaits/{}", path.file_name().unwrap().to_str().unwrap());
        let r = run(&file, &[], false);
        assert_eq!(r.outcome, Outcome::Completed, "{file}");
        for w in &r.walks {
            assert!(w.swings > 0, "{file}: {w:?}");
            // A foot held on its planned foothold bounces once at most in a
            // walk (the wave after the tripod: leg 6 lifts for a period
            // 0.12 s after landing), two changes more than its swings.
            let bounces = w.contact_changes - 2 * w.swings;
            assert!(
                w.contact_changes >= 2 * w.swings && bounces <= 2,
                "{file}: {}: {bounces}",
                w.gait
            );
            assert!(w.chatter_warning().is_none(), "{file}: {}", w.gait);
        }
    }
    let r = run("gaits/tripod.gait", &["kx=0.25", "ky=0.25"], false);
    let w = &r.walks[0];
    assert!(w.chattered(), "{w:?}");
    assert!(w.contact_changes > 3 * w.swings, "{w:?}");
    assert!(w.min_stability_margin_mm < 0.0, "{w:?}");
}

/// The footfall diagram of `--plot`, on the tripod's trace: each leg stands
/// 6 times over the 5 cycles (before its first swing and after each one),
/// and at least 3 feet are on the ground in every period of the walk.
#[test]
fn the_tripods_footfall_diagram_has_six_stances_per_leg() {
    let r = run("gaits/tripod.gait", &[], true);
    let w = &r.windows[0];
    let total = w.cycle_time * f64::from(w.cycles);
    let points = gaitscript::report::plot::Points::of_trace(&r.trace, &r.windows);
    let stances = gaitscript::report::plot::stances(points.whole(1), 1, w.start, 0.0, total);
    for leg in 0..6 {
        let n = stances.iter().filter(|s| s.leg == leg).count();
        assert_eq!(n, 6, "leg {}", leg + 1);
    }
    let fewest = r
        .trace
        .iter()
        .filter(|row| row.walk == 1 && row.segment == gaitscript::run::Segment::Walk)
        .map(|row| row.contacts.iter().filter(|&&c| c).count())
        .min();
    assert_eq!(fewest, Some(3));
}

/// turn.gait says `walk turn 90 deg`; the issue allows ±10 %.
#[test]
fn turn_gait_turns_by_the_angle_it_states() {
    let w = walk("gaits/turn.gait");
    assert!(
        (w.turn_deg - 90.0).abs() <= 9.0,
        "turned {} deg",
        w.turn_deg
    );
    assert!(
        w.distance_mm.abs() < 10.0,
        "turning in place, moved {} mm",
        w.distance_mm
    );
}

/// Same program, same binary: the same bytes (rapier's
/// `issue_868_same_machine_determinism` habit).
#[test]
fn two_runs_print_bit_identical_json() {
    let a = gait(&["run", "gaits/quadruped.gait", "--json"]);
    let b = gait(&["run", "gaits/quadruped.gait", "--json"]);
    assert_eq!(a.status.code(), Some(0), "{}", stderr(&a));
    assert!(!a.stdout.is_empty());
    assert_eq!(a.stdout, b.stdout);
}

/// A shove far past what friction holds knocks the robot over: exit 1, a
/// clear message, `"fell": true`, and the trace and plot written up to the
/// fall.
#[test]
fn a_fall_ends_the_run_with_exit_1_and_keeps_the_trace() {
    let trace = std::env::temp_dir().join(format!("gaitscript-fall-{}.csv", std::process::id()));
    let plot = trace.with_extension("svg");
    let mut args = vec!["run", "gaits/tripod.gait", "--json", "--trace"];
    args.push(trace.to_str().unwrap());
    args.extend(["--plot", plot.to_str().unwrap()]);
    args.extend(FALLING_PUSH);
    let out = gait(&args);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    // Warnings may come first (a 200 N shove slides the robot metres, out
    // of its legs' reach); the one error is the fall, with its place.
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{err}");
    assert!(
        errors[0].starts_with("error: the robot fell at t = "),
        "{err}"
    );
    assert!(
        errors[0].contains("in the phase at gaits/tripod.gait:"),
        "{err}"
    );
    let json: serde_json::Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    assert_eq!(json["fell"], true);
    assert_eq!(json["walks"][0]["fell"], true);
    let t_fall = json["sim_time_s"].as_f64().unwrap();
    let last_t = last_trace_time(&trace);
    // One row per control period, up to the period in which it fell.
    assert!(
        (last_t - t_fall).abs() <= 0.011,
        "trace ends at {last_t}, fall at {t_fall}"
    );
    // The push starts at 2 s; the walk would end at 15 s. Under the servo
    // model the robot falls some 3 s after the push (5.1 s), not during it:
    // its rotors' inertia slows the legs' give and its recovery alike.
    assert!(
        t_fall > 2.0 && t_fall < 8.0,
        "it fell at {t_fall} s, not from the push"
    );
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("tripod: d_euc over the walk"),
        "{svg}"
    );
    // The footfall diagram shows the stances up to the fall: some, not none.
    assert!(svg.matches("fill=\"#3C3C3C\"").count() >= 6, "{svg}");
    let _ = std::fs::remove_file(&trace);
    let _ = std::fs::remove_file(&plot);
    let _ = Path::new("");
}

/// Issue 10, bug 3: a walk stopped part way (Ctrl-C in the REPL) reported
/// its planned T (720 s for 300 cycles) and the distance so far over it.
/// Stopped after 7.5 s of a 15 s tripod walk, it reports 7.5 s, 2.5 of its
/// 5 cycles, the velocity over those 7.5 s, and `interrupted`.
#[test]
fn an_interrupted_walk_reports_what_was_walked() {
    let opts = Options {
        robot: None,
        overrides: vec![],
        ..Default::default()
    };
    let a = analyze_file(
        &root().join("gaits/tripod.gait"),
        &opts,
        &gaitscript::import::load_robot,
    )
    .unwrap();
    let program = a.program.clone().unwrap();
    let mut e = engine::Engine::new(&program, &a.robot, RunOptions::default()).unwrap();
    // 1 s of start-up, then 7.5 s of the walk: 850 periods of 10 ms.
    for _ in 0..850 {
        e.period();
    }
    let r = e.finish();
    let w = &r.walks[0];
    assert!(w.interrupted && !w.fell, "{w:?}");
    // Within one control period of 7.5 s (the period that crossed it).
    assert!((w.duration_s - 7.5).abs() <= 0.0101, "{w:?}");
    assert!((w.cycles_walked - 2.5).abs() <= 0.01 / 3.0 + 1e-9, "{w:?}");
    assert_eq!(w.velocity_mm_s, w.distance_mm / w.duration_s);
    // Half the walk, at about the nominal 10 mm/s: between 5 and 15 mm/s.
    assert!((5.0..15.0).contains(&w.velocity_mm_s), "{w:?}");
    assert_eq!(w.label(), "tripod x2.50 of 5 interrupted");
    let full = walk("gaits/tripod.gait");
    assert!(!full.interrupted && full.cycles_walked == 5.0, "{full:?}");
}

/// Issue 22, item 2: a swing across the cycle's end
/// (tests/data/duty/ripple-across-hand.gait: leg 5 lifts 3.75 s into each
/// 4.5 s cycle and is put down from 0.25 to 0.75 s into the next). In the
/// first cycle the leg stands until its lift; each swing is one continuous
/// path over the cycle's boundary onto a foothold a stride ahead of the one
/// it left; the last lands after the last cycle, in the walk's 0.75 s tail,
/// and Table 2's T is the 5 cycles.
#[test]
fn a_swing_across_the_cycles_end_is_one_continuous_step_a_stride_long() {
    let r = run("tests/data/duty/ripple-across-hand.gait", &[], true);
    assert_eq!(r.outcome, Outcome::Completed);
    let w = &r.walks[0];
    assert_eq!((w.swings, w.contact_changes), (30, 60), "{w:?}");
    assert_eq!(w.duration_s, 22.5);
    let rows: Vec<_> = r.trace.iter().filter(|row| row.walk == 1).collect();
    let start = rows[0].t;
    let leg = 4;
    // Down from the start until its lift at 3.75 s: contact goes once the
    // foot has risen past the contact's give, 0.11 s into the lift here.
    let first_off = rows.iter().find(|row| !row.contacts[leg]).unwrap().t - start;
    assert!((3.75..3.9).contains(&first_off), "{first_off}");
    // In the air over every cycle boundary after it, and the walk's end.
    for c in 1..=5 {
        let at = start + 4.5 * f64::from(c);
        let row = rows.iter().find(|row| row.t >= at - 1e-9).unwrap();
        assert!(!row.contacts[leg], "leg 5 is down at {} s", row.t);
    }
    // Continuous: under 1 mm a 10 ms period here; a swing restarted or cut
    // at the boundary would jump by its clearance or its stride.
    for pair in rows.windows(2) {
        let (a, b) = (pair[0].feet[leg], pair[1].feet[leg]);
        let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        assert!(d < 0.002, "leg 5 jumps {d} m at {} s", pair[1].t);
    }
    // Each landing a stride (30 mm along y) ahead of the foothold before,
    // within 4 mm: this ripple's middle feet land 2.8 to 3.3 mm short.
    let mut footholds = vec![(rows[0].t, rows[0].feet[leg][1])];
    for pair in rows.windows(2) {
        if !pair[0].contacts[leg] && pair[1].contacts[leg] {
            footholds.push((pair[1].t, pair[1].feet[leg][1]));
        }
    }
    assert_eq!(footholds.len(), 6, "{footholds:?}");
    for step in footholds.windows(2) {
        let along = (step[1].1 - step[0].1) * 1e3;
        assert!((along - 30.0).abs() < 4.0, "{footholds:?}");
    }
    let last = footholds[5].0 - start;
    assert!(last > 22.5 && last < 22.5 + 0.75, "lands at {last} s");
}

/// The geometry check counts a leg carried across the cycle's end as in
/// the air from the cycle's start: here leg 6 is, while legs 1 and 2 lift,
/// so legs 3, 4, 5 alone stand in the first phase and the CoG is outside
/// them (it would be inside with leg 6 down too). The second phase, with
/// the same feet down, fails as well.
#[test]
fn a_leg_carried_across_the_cycles_end_is_in_the_air_for_the_support_polygon() {
    let src =
        "gait g {\n    phase 1-2 for 1 s\n    phase 1n-2n-6n\n    phase 6\n}\nwalk g 1 cycle\n";
    let a = gaitscript::lang::analyze_text(
        "carried.gait",
        src,
        &root(),
        &Options::default(),
        &gaitscript::import::load_robot,
    )
    .unwrap();
    let outside: Vec<usize> = a
        .diagnostics
        .iter()
        .filter(|d| d.message.starts_with("the centre of gravity is outside"))
        .map(|d| d.span.start)
        .collect();
    assert_eq!(a.errors(), 2, "{}", a.render());
    assert_eq!(
        outside,
        [
            src.find("phase 1-2 ").unwrap(),
            src.find("phase 1n").unwrap()
        ],
        "{}",
        a.render()
    );
    assert!(a.render().contains("feet down: 3, 4, 5"), "{}", a.render());
}
