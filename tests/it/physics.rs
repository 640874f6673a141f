//! The physics settings: the energy is the walk's alone, `gait converge`
//! measures the default step against a finer one, and the `solver` setting
//! takes its two words and no others.

use crate::common::*;

fn json(args: &[&str]) -> serde_json::Value {
    let o = gait(args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

/// Energy is integrated over the walk's T only: the settle hold after it
/// adds nothing, so a 0.2 s and a 4 s hold give the same joules bit for bit
/// (before, 7.83 and 8.21 J).
#[test]
fn the_settle_hold_adds_no_energy() {
    let energy = |settle: &str| {
        let v = json(&[
            "run",
            "gaits/tripod.gait",
            "--json",
            "--set",
            &format!("settle={settle}"),
        ]);
        v["walks"][0]["energy_j"].as_f64().unwrap()
    };
    let (short, long) = (energy("0.2s"), energy("4s"));
    assert!(short > 1.0, "a walk costs energy: {short} J");
    assert_eq!(short.to_bits(), long.to_bits(), "{short} J vs {long} J");
}

/// `gait converge` at the default step against half of it, under the exact
/// solver. docs/PHYSICS.md's table has the default within 2 % of a 0.125 ms
/// reference on every Table 2 metric (1 % on velocity and distance, 3 % on
/// energy); halving the step is the cheap version of that check, with the
/// same bounds, and it also checks the study's own bookkeeping: the
/// reference row is first and has no difference from itself, every row
/// names its metrics, and contact changes stay at two per swing.
#[test]
fn the_default_step_is_converged_against_half_of_it() {
    let o = gait(&[
        "converge",
        "gaits/tripod.gait",
        "--dt",
        "5",
        "--iterations",
        "exact",
        "--reference-dt",
        "2.5",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows: Vec<serde_json::Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert_eq!(rows[0]["cell"]["reference"], true);
    assert_eq!(rows[0]["cell"]["dt_ms"], 2.5);
    assert_eq!(rows[1]["cell"]["dt_ms"], 5.0);
    let names: Vec<&str> = rows[1]["metrics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    for row in &rows {
        assert_eq!(row["fell"], false);
        assert_eq!(
            row["contact_changes"].as_u64().unwrap(),
            2 * row["swings"].as_u64().unwrap(),
            "{row}"
        );
    }
    for (i, name) in names.iter().enumerate() {
        assert_eq!(rows[0]["diff_pct"][i].as_f64(), Some(0.0), "{name}");
        let d = rows[1]["diff_pct"][i].as_f64().unwrap().abs();
        let bound = match *name {
            "velocity_mm_s" | "distance_mm" => 1.0,
            "energy_j" | "electrical_energy_j" => 3.0,
            _ => 2.0,
        };
        assert!(d <= bound, "{name} differs by {d:.2} % (bound {bound} %)");
    }
    assert!(names.contains(&"mean_error_mm") && names.contains(&"electrical_energy_j"));
}

/// A bad grid is refused before anything runs: a bad option with exit 2, a
/// setting the gait cannot take as a script error, exit 1.
#[test]
fn a_bad_convergence_grid_is_refused() {
    for (args, code, says) in [
        (
            &["--dt", "0"][..],
            2,
            "--dt and --reference-dt must be above zero",
        ),
        (&["--iterations", "fast"][..], 2, "fast"),
        (&["--set", "dt=1kg"][..], 1, "unknown unit `kg`"),
    ] {
        let mut all = vec!["converge", "gaits/tripod.gait"];
        all.extend_from_slice(args);
        let o = gait(&all);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).is_empty(), "{args:?}");
    }
}

/// `solver` takes `exact` or `quick`; anything else names the choices and
/// the place. `quick` runs QuickStep (a different walk, not a fall).
#[test]
fn the_solver_setting_takes_exact_or_quick() {
    let o = gait(&["check", "gaits/tripod.gait", "--set", "solver=fast"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("`quick`") && e.contains("`exact`"), "{e}");
    assert!(e.contains("solver"), "{e}");

    let exact = json(&[
        "run",
        "gaits/tripod.gait",
        "--json",
        "--set",
        "solver=exact",
    ]);
    let quick = json(&[
        "run",
        "gaits/tripod.gait",
        "--json",
        "--set",
        "solver=quick",
        "--set",
        "dt=1ms",
    ]);
    let mean = |v: &serde_json::Value| v["walks"][0]["mean_error_mm"].as_f64().unwrap();
    assert_eq!(quick["walks"][0]["fell"], false);
    assert_ne!(mean(&exact), mean(&quick));
}

/// A `--set dt` that does not divide the control period is refused as one
/// written in the file is (it let 3 ms through, and the energy came out
/// 10 % low), once, at the `--set`.
#[test]
fn a_set_dt_that_does_not_divide_the_control_period_is_an_error() {
    for args in [
        vec!["run", "gaits/tripod.gait", "--set", "dt=3ms"],
        vec!["check", "gaits/tripod.gait", "--set", "dt=1000ms"],
        vec!["converge", "gaits/tripod.gait", "--dt", "3"],
    ] {
        let o = gait(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(
            e.matches("must be a whole number of `dt` steps").count(),
            1,
            "{e}"
        );
        assert!(e.contains("--set"), "{e}");
        assert!(stdout(&o).is_empty(), "{args:?}");
    }
}

/// `gait compare --json` says what its runs simulated (their times summed)
/// and whether a walk fell; it printed 0 s and `false` whatever ran.
#[test]
fn compare_json_sums_the_simulated_time() {
    let v = json(&[
        "compare",
        "gaits/tripod.gait",
        "gaits/quadruped.gait",
        "--json",
    ]);
    // The tripod's run is 17.5 s, the quadruped's 32.5 s (start-up, walk,
    // settle hold); the sum to well within a period.
    assert!(
        (v["sim_time_s"].as_f64().unwrap() - 50.0).abs() < 0.01,
        "{v}"
    );
    assert_eq!(v["fell"], false);
    assert_eq!(v["walks"].as_array().unwrap().len(), 2);
}
