//! `gait repl` on a pseudo-terminal, as a person types: a multi-line block,
//! tab completion of a gait name, the up arrow recalling history (kept in
//! the history file across sessions), and Ctrl-C stopping a walk while the
//! REPL goes on; lines typed while a walk runs are not lost.
use std::process::Command;
use std::time::Duration;

use expectrl::{ControlCode, Session};

use crate::common::expect_quietly;

/// Generous: a debug build on a loaded 2-core machine; nothing here waits
/// for longer than a short walk.
const WAIT: Duration = Duration::from_secs(60);

#[test]
fn typing_at_the_prompt() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let history = dir.join("history");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_gait"));
    cmd.arg("repl")
        .current_dir(dir)
        .env("GAIT_HISTORY", &history)
        .env("TERM", "xterm");
    let mut p = Session::spawn(cmd).unwrap();
    // Generous: a debug build on a loaded 2-core machine; nothing here waits
    // for longer than a short walk.
    p.set_expect_timeout(Some(Duration::from_secs(60)));
    expect_quietly(&mut p, "gait> ", WAIT);

    // A block over several lines continues until its braces balance.
    for line in [
        "gait tripod_a {",
        "  phase 1-5-3 for 1 s",
        "  phase 1n-5n-3n",
        "  phase 6-2-4 for 1 s",
        "  phase 6n-2n-4n",
        "}",
    ] {
        p.send_line(line).unwrap();
    }
    expect_quietly(&mut p, "ok: gait tripod_a", WAIT);
    expect_quietly(&mut p, "gait> ", WAIT);

    // Tab completes the gait's name: `trip` becomes `tripod_a`, and the walk
    // runs (an incomplete name would be an unknown gait).
    p.send("walk trip").unwrap();
    p.send("\t").unwrap();
    p.send_line(" 1 cycle").unwrap();
    expect_quietly(&mut p, "tripod_a x1 ", WAIT);
    expect_quietly(&mut p, "gait> ", WAIT);

    // The up arrow brings the walk back; Enter runs it again.
    p.send("\x1b[A").unwrap();
    p.send("\r").unwrap();
    expect_quietly(&mut p, "tripod_a x1 ", WAIT);
    expect_quietly(&mut p, "gait> ", WAIT);

    // Ctrl-C during a long walk stops it and the REPL stays.
    p.send_line("walk tripod_a 500 cycles").unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    p.send(ControlCode::EndOfText).unwrap();
    expect_quietly(&mut p, "interrupted at t = ", WAIT);
    // The row says how much of the walk was walked (issue 10, bug 3).
    expect_quietly(&mut p, " of 500 interrupted ", WAIT);
    expect_quietly(&mut p, "gait> ", WAIT);
    p.send_line(":show gaits").unwrap();
    expect_quietly(&mut p, "gaits defined here: tripod_a", WAIT);

    p.send_line(":quit").unwrap();
    expect_quietly(&mut p, expectrl::Eof, WAIT);
    let kept = std::fs::read_to_string(&history).unwrap();
    assert!(
        kept.contains("walk tripod_a 1 cycle"),
        "history file: {kept}"
    );
    assert!(
        kept.contains("walk tripod_a 500 cycles"),
        "history file: {kept}"
    );
}

/// Issue 21, bug 10: two lines typed while a walk runs are both executed.
/// rustyline reads what was typed in one gulp when the next prompt starts;
/// without its `buffer-redux` feature it dropped all but the first line.
#[test]
fn lines_typed_during_a_walk_all_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(
        dir.join("g.gait"),
        "gait tri {\n  phase 1-5-3 for 1 s\n  phase 1n-5n-3n\n  phase 6-2-4 for 1 s\n  phase 6n-2n-4n\n}\n",
    )
    .unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_gait"));
    cmd.args(["repl", "g.gait"])
        .current_dir(dir)
        .env("GAIT_HISTORY", dir.join("history"))
        .env("TERM", "xterm");
    let mut p = Session::spawn(cmd).unwrap();
    p.set_expect_timeout(Some(Duration::from_secs(120)));
    expect_quietly(&mut p, "gait> ", WAIT);
    // About 1.5 s of work; the two lines follow at once.
    p.send_line("walk tri 15 cycles").unwrap();
    std::thread::sleep(Duration::from_millis(300));
    p.send(":show gaits\r:help quit\r").unwrap();
    let sent = std::time::Instant::now();
    expect_quietly(&mut p, "tri x15 ", WAIT);
    // The walk's row is printed when the walk ends and read as it comes: it
    // came well after the lines, so they were typed while the walk ran
    // (else this test would prove nothing).
    assert!(
        sent.elapsed() > Duration::from_millis(200),
        "the walk was over before the lines were typed: {:?}",
        sent.elapsed()
    );
    expect_quietly(&mut p, "gaits of g.gait: tri", WAIT);
    expect_quietly(&mut p, "leave (Ctrl-D does too)", WAIT);
    expect_quietly(&mut p, "gait> ", WAIT);
    p.send_line(":quit").unwrap();
    expect_quietly(&mut p, expectrl::Eof, WAIT);
}

/// `:drive` at the prompt: the session's gaits (the shipped tripod,
/// loaded) steered with the keys, the status line showing the command,
/// `x` returning to the prompt with the drive's walk in Table 2.
#[test]
fn drive_at_the_prompt_steers_with_the_keys_and_returns() {
    let tmp = tempfile::tempdir().unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_gait"));
    cmd.arg("repl")
        .arg(crate::common::root().join("gaits/tripod.gait"))
        .current_dir(tmp.path())
        .env("GAIT_HISTORY", tmp.path().join("history"))
        .env("TERM", "xterm");
    let mut p = Session::spawn(cmd).unwrap();
    expect_quietly(&mut p, "gait> ", WAIT);
    p.send_line(":drive").unwrap();
    expect_quietly(&mut p, "tripod", WAIT);
    p.send("w").unwrap();
    p.send("w").unwrap();
    expect_quietly(&mut p, "fwd +10 right +0 mm/s", WAIT);
    // Into the walk (it starts after the 1 s start-up).
    expect_quietly(&mut p, expectrl::Regex("t +2\\.[0-9]{2} s  tripod"), WAIT);
    p.send("x").unwrap();
    // The summary, then the walk's row (one check: a match takes what
    // was read with it).
    let row = "drove 1 cycle of tripod; 3 commands[\\s\\S]*tripod x[0-9]+ drive +[0-9.]+";
    expect_quietly(&mut p, expectrl::Regex(row), WAIT);
    expect_quietly(&mut p, "gait> ", WAIT);
    p.send_line(":quit").unwrap();
    p.get_process_mut().wait().unwrap();
}
