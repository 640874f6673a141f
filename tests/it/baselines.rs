//! Regression: every shipped gait, run again, matches the baseline stored in
//! tests/baselines/ (written by `gait compare gaits/*.gait --write-baseline
//! tests/baselines/shipped-gaits.json`; rewrite it only for a change meant
//! to alter the walks, and say so in the commit).

use crate::common::*;

use gaitscript::batch::compare::Baseline;

/// The simulation is deterministic, so on the same binary and libode the
/// numbers repeat exactly. 0.5 % leaves room for a different compiler or
/// libm changing the last bits, which a contact simulation can amplify a
/// little; a real change to the controllers moves the metrics far more.
const TOLERANCE: &str = "0.5";

#[test]
fn every_shipped_gait_matches_its_baseline() {
    let mut args = vec!["compare".to_string()];
    let mut files: Vec<_> = std::fs::read_dir(root().join("gaits"))
        .unwrap()
        .map(|e| rel(&e.unwrap().path()))
        .collect();
    files.sort();
    args.extend(files);
    args.extend(
        [
            "--baseline",
            "tests/baselines/shipped-gaits.json",
            "--tolerance",
            TOLERANCE,
        ]
        .map(String::from),
    );
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = gait(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(stderr(&out), "");
}

#[test]
fn a_drifted_metric_is_named_and_fails_the_comparison() {
    let text = std::fs::read_to_string(root().join("tests/baselines/shipped-gaits.json")).unwrap();
    let mut base: Baseline = serde_json::from_str(&text).unwrap();
    base.walks.retain(|w| w.gait == "standard_tripod");
    assert_eq!(base.walks.len(), 1);
    let stored = base.walks[0].mean_error_mm;
    base.walks[0].mean_error_mm = stored * 0.9;
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("drift.json");
    std::fs::write(&path, base.to_json()).unwrap();
    let out = gait(&[
        "compare",
        "gaits/standard-tripod.gait",
        "--baseline",
        path.to_str().unwrap(),
        "--tolerance",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    let expected = format!(
        "drift: standard_tripod (gaits/standard-tripod.gait): mean_error_mm {:.3} -> {stored:.3} (+11.1%, tolerance 5%)\n\
         error: 1 metric drifted from the baseline {}\n",
        stored * 0.9,
        path.display()
    );
    assert_eq!(err, expected);
}

/// Issue 10, bug 4: walks were matched by the path as typed, so `crab.gait`
/// run from gaits/, `./crab.gait` and the absolute path each missed the
/// baseline's `gaits/crab.gait` and counted as "2 metrics drifted". Now they
/// match it, and a walk of the baseline that did not run is named as
/// missing, apart from drifts (exit 1). `--write-baseline` over an existing
/// file replaces it (naming it asks for that), leaving no temporary file.
#[test]
fn walks_match_however_their_paths_are_typed_and_a_missing_one_is_named() {
    let text = std::fs::read_to_string(root().join("tests/baselines/shipped-gaits.json")).unwrap();
    let mut base: Baseline = serde_json::from_str(&text).unwrap();
    base.walks.retain(|w| w.gait == "crab");
    assert_eq!(base.walks.len(), 1);
    let mut ghost = base.walks[0].clone();
    (ghost.gait, ghost.file) = ("ghost".into(), "gaits/ghost.gait".into());
    base.walks = vec![
        base.walks[0].clone(),
        base.walks[0].clone(),
        base.walks[0].clone(),
        ghost,
    ];
    let tmp = tempfile::tempdir().unwrap();
    let (path, written) = (tmp.path().join("base.json"), tmp.path().join("new.json"));
    std::fs::write(&path, base.to_json()).unwrap();
    std::fs::write(&written, "an older baseline").unwrap();
    let crab = root().join("gaits/crab.gait");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gait"))
        .args([
            "compare",
            "crab.gait",
            "./crab.gait",
            crab.to_str().unwrap(),
        ])
        .arg("--baseline")
        .arg(&path)
        .args(["--tolerance", TOLERANCE, "--write-baseline"])
        .arg(&written)
        .current_dir(root().join("gaits"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        stderr(&out),
        format!(
            "missing: ghost (gaits/ghost.gait): in the baseline but not run\n\
             error: 1 walk of the baseline {} did not run\n",
            path.display()
        )
    );
    let new: Baseline = serde_json::from_str(&std::fs::read_to_string(&written).unwrap()).unwrap();
    let files: Vec<&str> = new.walks.iter().map(|w| w.file.as_str()).collect();
    assert_eq!(files, ["crab.gait", "./crab.gait", crab.to_str().unwrap()]);
    let mut names: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["base.json", "new.json"]);
}
