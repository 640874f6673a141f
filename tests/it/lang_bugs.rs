//! One test per language bug of issue 10, each with a line on what broke.

use crate::common::*;

use std::path::Path;

use gaitscript::lang::{analyze_text, Analysis, LangError, Options};
use gaitscript::robot::Robot;

/// `gait check FILE` on a file written into a fresh temporary folder.
fn check_text(name: &str, text: &str) -> (std::process::Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    let out = gait(&["check", path.to_str().unwrap()]);
    (out, dir)
}

/// The front end on `text`, with `use` paths relative to the project root.
fn analyze(text: &str) -> Analysis {
    analyze_text(
        "test.gait",
        text,
        &root(),
        &Options::default(),
        &Robot::load,
    )
    .unwrap()
}

// Issue 10, bug 16: `gait check /dev/zero` read without end (7.2 GB in 10 s).
#[test]
fn a_device_a_folder_and_a_file_past_the_limit_are_refused_by_name_with_exit_2() {
    let out = gait(&["check", "/dev/zero"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr(&out), "error: /dev/zero: not a regular file\n");

    let out = gait(&["check", "gaits"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr(&out), "error: gaits: not a regular file\n");

    // One byte over the 1 MiB limit (all comment: it would parse).
    let over = "#".repeat((gaitscript::files::limit::GAIT + 1) as usize);
    let (out, dir) = check_text("big.gait", &over);
    assert_eq!(out.status.code(), Some(2));
    let path = dir.path().join("big.gait");
    assert_eq!(
        stderr(&out),
        format!(
            "error: {}: larger than the limit of 1 MiB\n",
            path.display()
        )
    );
    // At the limit it is read (and checks: nothing to walk is only a warning).
    std::fs::write(&path, &over[1..]).unwrap();
    let out = gait(&["check", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

// Issue 10, bug 16: a robot file that is a device was read without end too.
#[test]
fn a_robot_file_that_is_a_device_or_too_large_is_refused_with_exit_2() {
    let out = gait(&["check", "--robot", "/dev/zero", "gaits/tripod.gait"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out),
        "error: robot file /dev/zero: cannot read it: not a regular file\n"
    );
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.toml");
    let over = "#".repeat((gaitscript::files::limit::TOML + 1) as usize);
    std::fs::write(&big, over).unwrap();
    let e = Robot::load(&big).unwrap_err();
    assert_eq!(e.problem, "cannot read it: larger than the limit of 1 MiB");
    assert_eq!(e.file, big);
}

// Issue 10, bug 16: a `use`d file is read with the same limit; it is the
// script's mistake, so a diagnostic at the `use` (exit 1), as a missing one is.
#[test]
fn a_used_device_is_a_diagnostic_at_the_use() {
    let a = analyze("use \"/dev/zero\"\n");
    assert_eq!(a.errors(), 1);
    assert_eq!(
        a.diagnostics[0].message,
        "cannot read `/dev/zero`: not a regular file"
    );
}

// Rooms: lang has its own error type; a robot file it cannot load comes
// back from the caller's loader unchanged, and lang reads no robot file.
#[test]
fn lang_loads_the_robot_through_the_callers_loader() {
    let asked = std::cell::RefCell::new(Vec::new());
    let loader = |p: &Path| {
        asked.borrow_mut().push(p.to_path_buf());
        Robot::load(p)
    };
    let e = analyze_text(
        "t.gait",
        "robot \"nowhere.toml\"\n",
        Path::new("/tmp"),
        &Options::default(),
        &loader,
    )
    .unwrap_err();
    assert!(matches!(e, LangError::Robot(_)), "{e:?}");
    assert_eq!(*asked.borrow(), vec![Path::new("/tmp/nowhere.toml")]);
    let a = analyze_text(
        "t.gait",
        "",
        Path::new("/tmp"),
        &Options::default(),
        &|_: &Path| panic!("no robot file asked for: the loader is not called"),
    )
    .unwrap();
    assert_eq!(a.robot, Robot::default_hexapod());
}
