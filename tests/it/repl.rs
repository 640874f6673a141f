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

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("gaitscript-repl-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_scripted_session_prints_exactly_its_transcript() {
    let dir = scratch("session");
    let script = std::fs::read_to_string(root().join("tests/repl/session.txt")).unwrap();
    let out = repl(&dir, &script);
    let text = stdout(&out);
    let expected_path = root().join("tests/repl/session.out");
    if std::env::var_os("GAIT_BLESS").is_some() {
        std::fs::write(&expected_path, &text).unwrap();
    }
    assert_eq!(out.status.code(), Some(0), "{text}{}", stderr(&out));
    assert_eq!(text, std::fs::read_to_string(&expected_path).unwrap());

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
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failing_input_does_not_end_the_session_but_sets_exit_code_1() {
    let dir = scratch("fail");
    let out = repl(
        &dir,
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
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unclosed_block_at_the_end_of_input_is_an_error() {
    let dir = scratch("unclosed");
    let out = repl(&dir, "gait g {\n  phase 1\n");
    assert_eq!(out.status.code(), Some(1));
    assert!(stdout(&out).ends_with("error: the input ended inside a block (a `}` is missing)\n"));
    let _ = std::fs::remove_dir_all(&dir);
}
