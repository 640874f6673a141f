//! Regression: every shipped gait, run again, matches the baseline stored in
//! tests/baselines/ (written by `gait compare gaits/*.gait --write-baseline
//! tests/baselines/shipped-gaits.json`; rewrite it only for a change meant
//! to alter the walks, and say so in the commit).

use crate::common::*;

use gaitscript::compare::Baseline;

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
    let path = std::env::temp_dir().join(format!("gaitscript-drift-{}.json", std::process::id()));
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
    let _ = std::fs::remove_file(&path);
}
