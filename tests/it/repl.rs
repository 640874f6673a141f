//! `gait repl` with stdin piped: a scripted session's whole output, and a
//! saved session that checks clean and walks the same.

use crate::common::*;

use std::io::Write;
use std::process::{Command, Stdio};

/// Runs `gait repl` in `dir` with `script` on stdin.
fn repl(dir: &std::path::Path, script: &str) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_gait"))
        .arg("repl")
        .current_dir(dir)
        .env("GAIT_HISTORY", dir.join("history"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(script.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

/// A temporary folder, removed when the test ends, however it ends.
fn scratch() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

/// Compares `text` with the expected file. `GAIT_BLESS=1` (never under
/// `CI=true`) writes `text` there when they differ, and still fails with
/// what changed, so a bless never passes silently.
fn expect_file(path: &std::path::Path, text: &str) {
    let expected = std::fs::read_to_string(path).unwrap_or_default();
    if text == expected {
        return;
    }
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    let blessed = std::env::var_os("GAIT_BLESS").is_some() && !ci;
    if blessed {
        std::fs::write(path, text).unwrap();
    }
    let changed: Vec<String> = expected
        .lines()
        .zip(text.lines())
        .filter(|(a, b)| a != b)
        .map(|(a, b)| format!("- {a}\n+ {b}"))
        .collect();
    panic!(
        "{} {}: {} line(s) expected, {} printed; changed:\n{}",
        path.display(),
        if blessed {
            "blessed, check the change"
        } else {
            "differs"
        },
        expected.lines().count(),
        text.lines().count(),
        changed.join("\n")
    );
}

#[test]
fn a_scripted_session_prints_exactly_its_transcript() {
    let tmp = scratch();
    let dir = tmp.path();
    let script = std::fs::read_to_string(root().join("tests/repl/session.txt")).unwrap();
    let out = repl(dir, &script);
    let text = stdout(&out);
    assert_eq!(out.status.code(), Some(0), "{text}{}", stderr(&out));
    expect_file(&root().join("tests/repl/session.out"), &text);

    // The saved file passes `gait check`, and running it prints the same
    // Table 2 row as the session's last walk (kx 0.1).
    let saved = dir.join("saved.gait");
    let check = Command::new(env!("CARGO_BIN_EXE_gait"))
        .arg("check")
        .arg(&saved)
        .output()
        .unwrap();
    assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
    let run = Command::new(env!("CARGO_BIN_EXE_gait"))
        .arg("run")
        .arg(&saved)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let row = stdout(&run).lines().nth(1).unwrap().to_string();
    assert!(row.starts_with("tri x2"), "{row}");
    let session_rows: Vec<&str> = text.lines().filter(|l| l.starts_with("tri x2")).collect();
    assert_eq!(
        session_rows.len(),
        5,
        "two walks, :show metrics, the run after :load, and the walk that chatters"
    );
    // Only that last walk is warned of (the transcript has its words).
    assert_eq!(text.matches("warning: the feet chattered").count(), 1);
    assert_eq!(
        session_rows[2], row,
        "the saved file walks like the session's second walk"
    );
    assert_eq!(
        session_rows[3], row,
        "and so does its gait, loaded into a fresh session"
    );
    assert_ne!(session_rows[0], row, "the gain change made a difference");
}

#[test]
fn a_failing_input_does_not_end_the_session_but_sets_exit_code_1() {
    let dir = scratch();
    let out = repl(
        dir.path(),
        "walk nowhere 2 cycles\n:show wibble\ngait g {\n  phase 1\n  phase 1n\n}\n:run g 1\n",
    );
    assert_eq!(out.status.code(), Some(1));
    let text = stdout(&out);
    assert!(text.contains("error: unknown gait `nowhere`"), "{text}");
    assert!(
        text.contains("error: `:show wibble`: show one of cog, polygon"),
        "{text}"
    );
    assert!(text.contains("ok: gait g"), "the session went on: {text}");
    assert!(text.contains("\ng x1 "), "and walked: {text}");
}

/// Issue 22: a `repeat` block typed over several lines runs when its `}`
/// comes, a row for each time round, and a walk takes settings of its own.
#[test]
fn a_repeat_typed_over_lines_walks_each_time_round() {
    let dir = scratch();
    let out = repl(
        dir.path(),
        "gait g {\n  phase 1-5-3 for 1 s\n  phase 1n-5n-3n\n  phase 6-2-4 for 1 s\n  phase 6n-2n-4n\n}\nrepeat 2 {\n  walk g 1 cycle\n}\nwalk g 1 cycle stride 20 mm\n",
    );
    let text = stdout(&out);
    assert_eq!(out.status.code(), Some(0), "{text}");
    for row in ["\ng x1 [1/2] ", "\ng x1 [2/2] ", "\ng x1 stride 20 mm "] {
        assert!(text.contains(row), "no `{row}` in {text}");
    }
}

#[test]
fn an_unclosed_block_at_the_end_of_input_is_an_error() {
    let dir = scratch();
    let out = repl(dir.path(), "gait g {\n  phase 1\n");
    assert_eq!(out.status.code(), Some(1));
    assert!(stdout(&out).ends_with("error: the input ended inside a block (a `}` is missing)\n"));
}

// Issue 10, bug 15: an empty session saved over a copy of gaits/tripod.gait
// erased the gait.
#[test]
fn save_over_an_existing_file_is_refused_and_the_file_kept() {
    let dir = scratch();
    let tripod = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    std::fs::write(dir.path().join("tripod.gait"), &tripod).unwrap();
    let out = repl(dir.path(), ":save tripod.gait\n");
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    assert_eq!(
        stdout(&out),
        "gait> :save tripod.gait\n\
         error: `tripod.gait` already exists; `:save! tripod.gait` replaces it\n"
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("tripod.gait")).unwrap(),
        tripod
    );
}

/// Bug 23: huge numbers were printed in full in the REPL's errors (1e300 as
/// 301 digits, the foot's distance as 303). Now in exponent form.
#[test]
fn huge_numbers_in_errors_are_printed_readably() {
    let dir = scratch();
    let script = format!(
        ":load {}\n:set kx = 1e300\n:set stride = 1e300 mm\nwalk tripod 1 cycle\n",
        root().join("gaits/tripod.gait").display()
    );
    let o = repl(dir.path(), &script);
    let out = stdout(&o);
    for want in [
        "error: `kx` must be from 0 to 1 (a fraction per control period), got 1e300",
        "error: the stride of `tripod` (1e300 mm) is too long for this robot: the longest \
         that fits is 116.2 mm",
        "error: leg 2 cannot reach its foothold in this phase: the foot is 3.333e299 mm \
         from the femur joint, the leg reaches 200.0 mm",
    ] {
        assert!(out.lines().any(|l| l == want), "`{want}` not in\n{out}");
    }
    let longest = out.lines().map(str::len).max().unwrap_or(0);
    assert!(longest < 200, "a line of {longest} bytes:\n{out}");
}
