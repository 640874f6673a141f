//! Every file in `tests/bad/` has one mistake; `gait check` must print exactly
//! the `.stderr` file beside it and exit 1. Files in `tests/warnings/` only
//! warn: exact stderr, exit 0. Set GAIT_BLESS=1 to rewrite the expectations
//! (then read every changed one before committing).

use crate::common::*;

use std::fs;
use std::path::Path;

fn cases(dir: &str) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = fs::read_dir(root().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "gait"))
        .collect();
    files.sort();
    files
}

fn run_cases(dir: &str, expected_code: i32) -> usize {
    let bless = bless_allowed();
    let mut failures = Vec::new();
    let files = cases(dir);
    for file in &files {
        let rel = rel(file);
        let out = gait(&["check", &rel]);
        let err = stderr(&out);
        let expected_path = file.with_extension("stderr");
        let expected = fs::read_to_string(&expected_path).unwrap_or_default();
        if out.status.code() != Some(expected_code) {
            failures.push(format!(
                "{rel}: exit {:?}, expected {expected_code}\n{err}",
                out.status.code()
            ));
        } else if err != expected {
            if bless {
                fs::write(&expected_path, &err).unwrap();
            }
            failures.push(format!(
                "{rel}: stderr {}\n{}",
                if bless {
                    "blessed, check the change"
                } else {
                    "differs"
                },
                line_diff(&expected, &err)
            ));
        } else if err.contains("panicked") {
            failures.push(format!("{rel}: panicked"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    files.len()
}

#[test]
fn every_bad_file_gets_its_exact_diagnostic_and_exit_1() {
    let n = run_cases("tests/bad", 1);
    assert!(
        n >= 30,
        "the issue asks for at least 30 bad files, found {n}"
    );
}

#[test]
fn warnings_are_shown_and_exit_0() {
    let n = run_cases("tests/warnings", 0);
    assert!(n >= 2);
}

#[test]
fn a_missing_file_is_an_io_error_with_exit_2() {
    let out = gait(&["check", "tests/bad/no-such-file.gait"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out),
        "error: tests/bad/no-such-file.gait: No such file or directory (os error 2)\n"
    );
}

#[test]
fn several_files_are_all_checked_and_the_worst_decides_the_exit_code() {
    let out = gait(&[
        "check",
        "gaits/tripod.gait",
        "tests/bad/unknown-leg.gait",
        "gaits/wave.gait",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(stdout(&out), "gaits/tripod.gait: ok\ngaits/wave.gait: ok\n");
    assert!(
        stderr(&out).ends_with("tests/bad/unknown-leg.gait: 2 errors\n"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn every_shipped_gait_checks_clean() {
    for entry in fs::read_dir(root().join("gaits")).unwrap() {
        let path = entry.unwrap().path();
        let rel = rel(&path);
        let out = gait(&["check", &rel]);
        assert_eq!(out.status.code(), Some(0), "{rel}: {}", stderr(&out));
        assert_eq!(stdout(&out), format!("{rel}: ok\n"));
        assert_eq!(stderr(&out), "", "{rel} has warnings");
    }
    let _ = Path::new("");
}
