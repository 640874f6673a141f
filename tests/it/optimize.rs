//! `gait optimize` end to end: a short search on a one-cycle tripod (two
//! parameters, two CMA-ES generations of 6), its determinism across job
//! counts, `--resume`, the written file's metrics, Ctrl-C, and bad input.

use crate::common::*;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// The tripod walking one cycle: a run takes a fraction of a second.
fn one_cycle(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    assert!(text.contains("walk tripod 5 cycles"));
    let path = dir.join("tripod1.gait");
    // One cycle, and a short settle hold: a run simulates 4 s.
    std::fs::write(
        &path,
        text.replace("walk tripod 5 cycles", "settle 0.3 s\nwalk tripod 1 cycle"),
    )
    .unwrap();
    path
}

fn search(file: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "optimize",
        file.to_str().unwrap(),
        "--param",
        "stride=20mm..50mm",
        "--param",
        "kx=0..0.15",
        "--minimize",
        "cost_of_transport",
        "--subject-to",
        "min_stability_margin_mm >= 20",
        "--budget",
        "12",
        "--json",
    ];
    args.extend_from_slice(extra);
    gait(&args)
}

fn json(o: &std::process::Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
    serde_json::from_str(stdout(o).trim()).unwrap()
}

/// The search lowers the cost of transport against the original (the
/// start is a corner of nothing: stride 30 mm of 20..50, kx 0.05), the
/// best keeps its constraint, and with 1 job or 2 it is the same search,
/// bit for bit: the same evaluations, the same best. The written file is
/// the original with the two values put in, and `gait run` on it gives
/// the best's metrics exactly. A resumed search (half its log kept) ends
/// where the whole one did.
#[test]
fn the_search_is_deterministic_resumable_and_its_file_reproduces_its_metrics() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = one_cycle(dir);
    let log = dir.join("log.jsonl");
    let best_file = dir.join("best.gait");
    let two = json(&search(
        &file,
        &[
            "--jobs",
            "2",
            "--log",
            log.to_str().unwrap(),
            "--write",
            best_file.to_str().unwrap(),
        ],
    ));
    let one = json(&search(&file, &["--jobs", "1"]));
    assert_eq!(two["evaluations"], 12, "{two}");
    assert_eq!(
        two["best"], one["best"],
        "1 job and 2 found different bests"
    );
    let best = &two["best"];
    let cot = best["score"]["objective"].as_f64().unwrap();
    let original = two["original"]["score"]["objective"].as_f64().unwrap();
    assert!(cot < original, "best {cot}, original {original}");
    let margin = best["runs"][0]["metrics"]["min_stability_margin_mm"]
        .as_f64()
        .unwrap();
    assert!(margin >= 20.0, "{margin}");

    // The written file: the original, the values in, and its metrics.
    let text = std::fs::read_to_string(&best_file).unwrap();
    let stride = best["values"]["stride"].as_str().unwrap();
    assert!(text.contains(&format!("stride     {stride}")), "{text}");
    let kx = best["values"]["kx"].as_str().unwrap();
    assert!(text.contains(&format!("kx {kx}; gait tripod {{")), "{text}");
    let run = gait(&["run", best_file.to_str().unwrap(), "--json"]);
    let run = json(&run);
    let w = &run["walks"][0];
    for m in [
        "cost_of_transport",
        "min_stability_margin_mm",
        "velocity_mm_s",
        "electrical_energy_j",
    ] {
        assert_eq!(w[m], best["runs"][0]["metrics"][m], "{m}");
    }

    // The log: a header and one line per evaluation.
    let lines: Vec<String> = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(lines.len(), 13);
    assert!(lines[0].starts_with("{\"optimize\""), "{}", lines[0]);
    // Resume from the header and five evaluations: the same best.
    std::fs::write(&log, lines[..6].join("\n") + "\n").unwrap();
    let resumed = json(&search(
        &file,
        &["--jobs", "2", "--resume", log.to_str().unwrap()],
    ));
    assert_eq!(resumed["best"], two["best"]);
    let after = std::fs::read_to_string(&log).unwrap();
    assert_eq!(
        after.lines().count(),
        13,
        "the seven missing were run and appended"
    );
    // A log of another search is refused.
    let other = gait(&[
        "optimize",
        file.to_str().unwrap(),
        "--param",
        "stride=20mm..40mm",
        "--minimize",
        "cost_of_transport",
        "--resume",
        log.to_str().unwrap(),
    ]);
    assert_eq!(other.status.code(), Some(2));
    assert!(
        stderr(&other).contains("the log is of another search"),
        "{}",
        stderr(&other)
    );
}

/// A phase with no `for` (and a comment after it) takes its duration from
/// the parameter: the written file has it where the legs end. A resumed
/// log whose last line a kill cut short goes on from the line before it.
#[test]
fn a_phase_without_for_is_a_parameter_and_a_cut_log_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = one_cycle(dir);
    let (log, best_file) = (dir.join("log.jsonl"), dir.join("best.gait"));
    let args = |extra: &[&str]| {
        let mut a = vec![
            "optimize",
            file.to_str().unwrap(),
            "--param",
            "phase2=0.25s..1s",
            "--minimize",
            "cost_of_transport",
            "--budget",
            "8",
            "--jobs",
            "2",
            "--json",
        ];
        a.extend_from_slice(extra);
        gait(&a)
    };
    let first = json(&args(&[
        "--log",
        log.to_str().unwrap(),
        "--write",
        best_file.to_str().unwrap(),
    ]));
    let phase2 = first["best"]["values"]["phase2"]
        .as_str()
        .unwrap()
        .to_string();
    let text = std::fs::read_to_string(&best_file).unwrap();
    assert!(
        text.contains(&format!(
            "phase 1n-5n-3n for {phase2}            # put them down"
        )),
        "{text}"
    );
    // Cut the last line short, as a kill would.
    let whole = std::fs::read_to_string(&log).unwrap();
    std::fs::write(&log, &whole[..whole.len() - 40]).unwrap();
    let resumed = json(&args(&["--resume", log.to_str().unwrap()]));
    assert_eq!(resumed["best"], first["best"]);
    for l in std::fs::read_to_string(&log).unwrap().lines() {
        serde_json::from_str::<Value>(l).expect("every log line is whole after the resume");
    }
}

/// Each bad input is refused before anything runs, exit 2, saying what
/// is wrong; a constraint nothing meets is found out after the budget,
/// exit 1.
#[test]
fn bad_input_is_refused_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let file = one_cycle(tmp.path());
    let f = file.to_str().unwrap();
    let exists = tmp.path().join("exists.jsonl");
    std::fs::write(&exists, "keep me\n").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--param", "strid=20mm..50mm"],
            "`strid` is not a setting (did you mean `stride`?)",
        ),
        (
            vec!["--param", "stride=50mm..20mm"],
            "the low bound must be below the high one",
        ),
        (
            vec!["--param", "stride=0.2s..1s"],
            "`stride` is a length, but `s` is a time",
        ),
        (vec!["--param", "stride=20..50"], "its bounds need a unit"),
        (
            vec!["--param", "stride=20mm..50mm", "--minimize", "speed"],
            "`speed` is not a metric",
        ),
        (
            vec![
                "--param",
                "stride=20mm..50mm",
                "--subject-to",
                "margin >= 3",
            ],
            "`margin` is not a metric",
        ),
        (
            vec!["--param", "phase9=0.1s..1s"],
            "gait `tripod` has 4 phases",
        ),
        (vec!["--param", "kx=0..2"], "`kx` must be from 0 to 1"),
        (
            vec![
                "--param",
                "stride=20mm..50mm",
                "--log",
                exists.to_str().unwrap(),
            ],
            "exists; --resume it",
        ),
        (
            vec!["--param", "stride=20mm..50mm", "--write", f],
            "that is the gait file",
        ),
        (
            vec![
                "--param",
                "stride=20mm..50mm",
                "--write",
                "/nonexistent/best.gait",
            ],
            "--write /nonexistent/best.gait: the folder /nonexistent does not exist",
        ),
        (
            vec!["--param", "stride=20mm..50mm", "--budget", "3"],
            "--budget 3: a generation of 1 parameters is 4 evaluations",
        ),
    ];
    for (extra, want) in cases {
        let mut args = vec!["optimize", f];
        if !extra.contains(&"--minimize") {
            args.extend(["--minimize", "cost_of_transport"]);
        }
        args.extend(extra.iter().copied());
        let o = gait(&args);
        let err = stderr(&o);
        assert!(err.contains(want), "{args:?}: {err}");
        assert_ne!(o.status.code(), Some(0), "{args:?}");
        assert!(stdout(&o).is_empty(), "{args:?}: nothing ran");
    }
    assert_eq!(std::fs::read_to_string(&exists).unwrap(), "keep me\n");
    let o = gait(&[
        "optimize",
        f,
        "--param",
        "stride=20mm..50mm",
        "--minimize",
        "cost_of_transport",
        "--subject-to",
        "velocity_mm_s >= 1000",
        "--budget",
        "4",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no variant in 4 evaluations walked every world without a fall and kept velocity_mm_s >= 1000"),
        "{}",
        stderr(&o)
    );
}

/// Ctrl-C: the running evaluations finish, the best so far is printed, the
/// log is whole, exit 130.
#[test]
fn ctrl_c_stops_after_the_running_evaluations_and_keeps_the_log() {
    let tmp = tempfile::tempdir().unwrap();
    let file = one_cycle(tmp.path());
    let log = tmp.path().join("log.jsonl");
    let child = Command::new(env!("CARGO_BIN_EXE_gait"))
        .args([
            "optimize",
            file.to_str().unwrap(),
            "--param",
            "stride=20mm..50mm",
            "--minimize",
        ])
        .args([
            "cost_of_transport",
            "--budget",
            "200",
            "--jobs",
            "1",
            "--log",
        ])
        .arg(&log)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t = Instant::now();
    let evals = || std::fs::read_to_string(&log).map_or(0, |s| s.lines().count().saturating_sub(1));
    while evals() < 3 {
        assert!(
            t.elapsed() < Duration::from_secs(120),
            "no evaluations logged"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("interrupted after"),
        "{}",
        stderr(&out)
    );
    assert!(stdout(&out).contains("\nbest "), "{}", stdout(&out));
    let text = std::fs::read_to_string(&log).unwrap();
    let n = text.lines().count() - 1;
    assert!((3..200).contains(&n), "{n} evaluations");
    for l in text.lines() {
        serde_json::from_str::<Value>(l).expect("every log line is whole");
    }
}

/// Issue 21: the plant's metrics in a search. On a plant world with a noisy
/// IMU (the paper's real setting), `--imu sim` minimises the plant's mean
/// error; the written file, run on the same world with the same IMU,
/// gives the best's plant metric bit for bit. A plant metric with a world
/// that has no plant is refused before anything runs.
#[test]
fn a_plant_metric_is_minimised_on_a_plant_world_and_reproduced() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = one_cycle(dir);
    let world = dir.join("noisy.toml");
    std::fs::write(
        &world,
        "name = \"noisy plant\"\nplant = true\n[imu]\nbias_deg = [0.5, -0.5]\nnoise_deg = 0.2\nseed = 3\n",
    )
    .unwrap();
    let best_file = dir.join("best.gait");
    let args = |minimize: &'static str, world: &Path| {
        let a: Vec<String> = [
            "optimize",
            file.to_str().unwrap(),
            "--param",
            "kx=0..0.15",
            "--minimize",
            minimize,
            "--budget",
            "8",
            "--imu",
            "sim",
            "--json",
            "--world",
            world.to_str().unwrap(),
            "--write",
            best_file.to_str().unwrap(),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a
    };
    let a = args("plant.mean_error_mm", &world);
    let out = gait(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let v = json(&out);
    let best = v["best"]["runs"][0]["metrics"]["plant.mean_error_mm"]
        .as_f64()
        .unwrap();
    let original = v["original"]["runs"][0]["metrics"]["plant.mean_error_mm"]
        .as_f64()
        .unwrap();
    assert!(best <= original, "best {best}, original {original}");
    let run = gait(&[
        "run",
        best_file.to_str().unwrap(),
        "--world",
        world.to_str().unwrap(),
        "--imu",
        "sim",
        "--json",
    ]);
    let run = json(&run);
    assert_eq!(
        run["plant"][0]["mean_error_mm"].as_f64(),
        Some(best),
        "{run}"
    );
    std::fs::remove_file(&best_file).unwrap();

    let flat = root().join("worlds/flat.toml");
    let a = args("plant.mean_error_mm", &flat);
    let out = gait(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("`plant.mean_error_mm` is the plant's, and --world"),
        "{}",
        stderr(&out)
    );
    assert!(!best_file.exists(), "nothing ran, nothing written");
}

/// Issue 21, bug 15: a search whose best is worse than the file's own values
/// says so. Around kx = 0.05 (the file's) within ±0.001, the tripod's one
/// cycle has its lowest mean error at 0.05 itself, so no sampled variant
/// of seed 2 beats it.
#[test]
fn a_best_worse_than_the_file_is_warned_of() {
    let tmp = tempfile::tempdir().unwrap();
    let file = one_cycle(tmp.path());
    let out = gait(&[
        "optimize",
        file.to_str().unwrap(),
        "--param",
        "kx=0.049..0.051",
        "--minimize",
        "mean_error_mm",
        "--budget",
        "4",
        "--seed",
        "2",
        "--json",
    ]);
    let v = json(&out);
    let best = v["best"]["score"]["objective"].as_f64().unwrap();
    let original = v["original"]["score"]["objective"].as_f64().unwrap();
    assert!(best > original, "best {best}, original {original}");
    assert!(
        stderr(&out).contains("is worse than the file's own values"),
        "{}",
        stderr(&out)
    );
}

/// Bug 23: a huge bound was printed in full (1e300 as 301 digits) in the
/// errors and warnings, and written so into the variant the errors quote.
/// Now it is in exponent form, in both.
#[test]
fn huge_bounds_are_printed_readably() {
    let tmp = tempfile::tempdir().unwrap();
    let file = one_cycle(tmp.path());
    let f = file.to_str().unwrap();
    let optimize = |param: &str| {
        gait(&[
            "optimize",
            f,
            "--param",
            param,
            "--minimize",
            "cost_of_transport",
            "--budget",
            "4",
        ])
    };
    let o = optimize("kx=0..1e300");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(
        lines[0],
        "error: `kx` must be from 0 to 1 (a fraction per control period), got 1e300"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.ends_with("| kx 1e300; gait tripod {")),
        "{err}"
    );
    assert_eq!(
        lines.last().copied(),
        Some(
            "error: nothing ran: the file does not check with every parameter at its high \
             bound (1e300)"
        )
    );
    let o = optimize("stride=1e300mm..1e301mm");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(
        err.lines().next(),
        Some(
            "warning: --param stride: the file has 30 mm, outside 1e300 mm..1e301 mm: the \
             search starts at the nearest bound"
        )
    );
    assert!(
        err.lines().any(|l| l
            == "error: the stride of `tripod` (1e300 mm) is too long for this robot: the \
                longest that fits is 116.2 mm"),
        "{err}"
    );
    let o = optimize("stride=1e301mm..1e300mm");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(
        stderr(&o).lines().next(),
        Some(
            "error: invalid value 'stride=1e301mm..1e300mm' for '--param <NAME=LO..HI>': \
             `stride=1e301mm..1e300mm`: the low bound must be below the high one (1e301 ≥ 1e300)"
        )
    );
}
