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
        &gaitscript::import::load_robot,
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
    let over = "#".repeat((gaitscript::input::files::limit::GAIT + 1) as usize);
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
    let over = "#".repeat((gaitscript::input::files::limit::TOML + 1) as usize);
    std::fs::write(&big, over).unwrap();
    let e = gaitscript::import::load_robot(&big).unwrap_err();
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
        gaitscript::import::load_robot(p)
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

/// The cycles of each walk of a program that checks.
fn cycles(a: &Analysis) -> Vec<u32> {
    let p = a
        .program
        .as_ref()
        .unwrap_or_else(|| panic!("{}", a.render()));
    p.walks().map(|w| w.cycles).collect()
}

// Issue 10, bug 1: 0.27 m / 0.03 m = 9.000000000000002 was rounded up to 10
// cycles (302.7 mm walked); 330 mm gave 12.
#[test]
fn a_distance_of_whole_strides_walks_that_many_cycles() {
    let a = analyze(
        "use \"gaits/tripod.gait\"\nwalk tripod 270 mm\nwalk tripod 330 mm\nwalk tripod 90 mm\n",
    );
    assert_eq!(a.diagnostics, vec![], "{}", a.render());
    assert_eq!(cycles(&a), [9, 11, 3]);
    // A real fraction is still rounded up, with its warning.
    let a = analyze("use \"gaits/tripod.gait\"\nwalk tripod 271 mm\n");
    assert_eq!(cycles(&a), [10]);
    assert_eq!(
        a.diagnostics[0].message,
        "this is 9.03 cycles of `tripod`; the walk makes 10"
    );
}

// Issue 10, bug 1: a distance past 1e6 cycles was capped to 1e6 silently,
// while `N cycles` past 1e6 was an error: both are errors, at one limit.
#[test]
fn a_distance_past_the_cycle_limit_is_an_error_as_a_count_is() {
    let a = analyze("use \"gaits/tripod.gait\"\nwalk tripod 30000 m\n");
    assert_eq!(cycles(&a), [1_000_000], "exactly the limit is allowed");
    for (amount, message) in [
        (
            "30000.03 m",
            "this makes 1000001 cycles of `tripod`; a walk lasts at most 1000000",
        ),
        (
            "1000001 cycles",
            "a walk lasts a whole number of cycles, from 1 to 1000000, got 1000001",
        ),
    ] {
        let a = analyze(&format!(
            "use \"gaits/tripod.gait\"\nwalk tripod {amount}\n"
        ));
        assert!(a.program.is_none(), "{amount}");
        assert_eq!(a.errors(), 1, "{}", a.render());
        assert_eq!(a.diagnostics[0].message, message);
    }
}

// Issue 10, bug 11: an empty file checked (and ran an empty table) without
// a word.
#[test]
fn an_empty_file_warns_that_there_is_nothing_to_walk() {
    let (out, dir) = check_text("empty.gait", "");
    assert_eq!(out.status.code(), Some(0));
    let path = dir.path().join("empty.gait");
    assert_eq!(
        stderr(&out),
        format!(
            "warning: nothing to walk: this file has no `walk`\n --> {}:1:1\n  |\n1 | \n  | ^\n  |\n  = help: add one, e.g. `walk tripod 5 cycles` (a file of gaits that others `use` needs none)\n\n",
            path.display()
        )
    );
}

// Issue 10, bug 6: file-level settings in a file that `use`s another file's
// gait applied to nothing (a 300 N push there was ignored). They apply to
// the gaits it walks, over the gait's own file's; the gait's own settings
// still win, and `--set` wins over all, as within one file.
#[test]
fn the_walking_files_settings_apply_to_a_used_gait() {
    let text = "use \"gaits/tripod.gait\"\nkx 0.1\npush 300 N\nstride 40 mm\nwalk tripod 1 cycle\n";
    let a = analyze(text);
    let p = a
        .program
        .as_ref()
        .unwrap_or_else(|| panic!("{}", a.render()));
    let w = p.walks().next().unwrap();
    assert_eq!(w.settings.kx, 0.1);
    assert_eq!(w.settings.push, 300.0);
    assert_eq!(w.settings.stride, 0.030, "tripod's own `stride 30 mm` wins");
    assert!(p.to_string().contains("balance kx 0.1 ky 0.05"), "{p}");

    let opts = Options {
        robot: None,
        overrides: vec!["kx=0.02".into()],
        ..Default::default()
    };
    let a = analyze_text(
        "t.gait",
        text,
        &root(),
        &opts,
        &gaitscript::import::load_robot,
    )
    .unwrap();
    assert_eq!(a.program.unwrap().walks().next().unwrap().settings.kx, 0.02);
}

fn tripod_with_stride(mm: f64) -> Analysis {
    analyze(&format!(
        "gait t {{\n  stride {mm} mm\n  phase 1-5-3 for 1 s\n  phase 1n-5n-3n\n  phase 6-2-4 for 1 s\n  phase 6n-2n-4n\n}}\nwalk t 2 cycles\n"
    ))
}

// Issue 10, bug 8: a stride too long gave errors at the phases only, none at
// the `stride` line, and suggested "a tripod 1-5-3 / 6-2-4" to a tripod.
#[test]
fn a_stride_too_long_is_pointed_at_with_the_longest_that_fits() {
    let a = tripod_with_stride(250.0);
    let text = a.render();
    assert!(!text.contains("e.g. a tripod"), "{text}");
    let at_stride: Vec<_> = a
        .diagnostics
        .iter()
        .filter(|d| a.sources.slice(d.span) == "stride 250 mm")
        .collect();
    assert_eq!(at_stride.len(), 1, "{text}");
    let message = &at_stride[0].message;
    let prefix =
        "the stride of `t` (250.0 mm) is too long for this robot: the longest that fits is ";
    let longest: f64 = message
        .strip_prefix(prefix)
        .and_then(|m| m.strip_suffix(" mm"))
        .unwrap_or_else(|| panic!("{message}"))
        .parse()
        .unwrap();
    // The stride named fits; 0.2 mm more does not: the bisection stops
    // within 0.1 mm of the boundary and the value shown is floored to 0.1 mm.
    assert_eq!(tripod_with_stride(longest).errors(), 0);
    assert!(tripod_with_stride(longest + 0.2).errors() > 0);
}
