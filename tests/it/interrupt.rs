//! Ctrl-C and SIGTERM in a simulated `gait run` (issue 21, item 4): the run
//! stops at the end of a control period, prints the walk so far marked
//! interrupted, keeps every output whole and in place, leaves no temporary
//! file, and exits 130.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::common::{last_trace_time, root, stderr, stdout};

/// The tripod for a million cycles (some 35 days simulated): only a signal
/// ends it.
fn endless(dir: &Path) -> std::path::PathBuf {
    let tripod = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    let long = tripod.replace("walk tripod 5 cycles", "walk tripod 1000000 cycles");
    assert_ne!(long, tripod);
    let file = dir.join("long.gait");
    std::fs::write(&file, long).unwrap();
    file
}

/// Bytes in the folder's hidden temporary files (the outputs being written).
fn hidden_bytes(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .filter_map(|e| e.metadata().ok())
        .map(|m| m.len())
        .sum()
}

/// Runs `gait run long.gait ARGS` in `dir`, waits until its trace holds
/// some 400 periods (past the 1 s start-up, in the walk), sends `signal`.
fn interrupt(dir: &Path, args: &[&str], signal: &str) -> std::process::Output {
    let file = endless(dir);
    let child = Command::new(env!("CARGO_BIN_EXE_gait"))
        .arg("run")
        .arg(&file)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    // A trace row is some 600 bytes; the writer's buffer flushes as it fills.
    while hidden_bytes(dir) < 250_000 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the run wrote no trace"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let sent = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(sent.success());
    child.wait_with_output().unwrap()
}

fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

/// The trace and the page are whole: `gait view` reads the trace to its last
/// row, which is the period the run stopped in, and the page ends.
fn outputs_are_whole(dir: &Path, stopped_at: f64) {
    let trace = dir.join("t.csv");
    let last = last_trace_time(&trace);
    // The last row is the period before the one the signal stopped: one
    // 10 ms period before the stop, which the message prints to 0.01 s.
    assert!(
        (stopped_at - last).abs() <= 0.015 + 1e-9,
        "trace ends {last}, run {stopped_at}"
    );
    let page = std::fs::read_to_string(dir.join("t.html")).unwrap();
    assert!(page.trim_end().ends_with("</html>"), "the page is cut");
    let viewed = dir.join("viewed.html");
    let out = Command::new(env!("CARGO_BIN_EXE_gait"))
        .arg("view")
        .arg(&trace)
        .arg("-o")
        .arg(&viewed)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::remove_file(viewed).unwrap();
}

#[test]
fn sigint_keeps_the_walk_the_trace_and_the_page() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let out = interrupt(
        dir,
        &["--trace", "t.csv", "--view", "t.html", "--json"],
        "INT",
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted (Ctrl-C or SIGTERM) at t = "),
        "{err}"
    );
    let json: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    assert_eq!(json["interrupted"], true, "{json}");
    assert_eq!(json["fell"], false, "{json}");
    let walk = &json["walks"][0];
    assert_eq!(walk["interrupted"], true, "{walk}");
    let cycles = walk["cycles_walked"].as_f64().unwrap();
    assert!(cycles > 0.0 && cycles < 1e6, "{walk}");
    outputs_are_whole(dir, json["sim_time_s"].as_f64().unwrap());
    assert_eq!(names(dir), ["long.gait", "t.csv", "t.html"]);
}

#[test]
fn sigterm_prints_the_table_row_marked_interrupted() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let out = interrupt(
        dir,
        &["--trace", "t.csv", "--view", "t.html", "--plot", "t.svg"],
        "TERM",
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    let table = stdout(&out);
    let row = table.lines().nth(1).unwrap_or_default();
    assert!(
        row.starts_with("tripod x") && row.contains(" of 1000000 interrupted "),
        "{table}"
    );
    let t: f64 = err
        .split_once(" at t = ")
        .and_then(|(_, r)| r.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    outputs_are_whole(dir, t);
    let svg = std::fs::read_to_string(dir.join("t.svg")).unwrap();
    assert!(svg.trim_end().ends_with("</svg>"), "the plot is cut");
    assert_eq!(names(dir), ["long.gait", "t.csv", "t.html", "t.svg"]);
}

/// The simulated `gait stand` stopped by SIGTERM: its report for the time
/// stood, marked interrupted, exit 130.
#[test]
fn sigterm_ends_a_simulated_stand_with_its_report() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_gait"))
        .args(["stand", "--seconds", "100000", "--json"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Long enough to build the model and install the handler (some 50 ms).
    std::thread::sleep(Duration::from_secs(2));
    if let Ok(Some(status)) = child.try_wait() {
        panic!("the stand ended by itself: {status}");
    }
    let sent = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    let json: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    assert_eq!(json["interrupted"], true, "{json}");
    let stood = json["seconds"].as_f64().unwrap();
    assert!(stood > 0.0 && stood < 100000.0, "{json}");
    assert!(json["trunk_height_mm"]["min"].as_f64().is_some(), "{json}");
}

/// The processes whose parent is `pid`, from /proc.
fn children_of(pid: u32) -> Vec<u32> {
    let mut kids = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(p) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{p}/stat")) else {
            continue;
        };
        // pid (comm) state ppid ...: the command name may hold spaces.
        let after = stat.rsplit_once(')').map_or("", |(_, r)| r);
        let ppid = after.split_whitespace().nth(1).and_then(|s| s.parse().ok());
        if ppid == Some(pid) {
            kids.push(p);
        }
    }
    kids
}

/// Whether a process has ended (gone, or a zombie nobody has reaped yet).
fn ended(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => true,
        Ok(stat) => stat
            .rsplit_once(')')
            .is_some_and(|(_, r)| r.trim_start().starts_with(['Z', 'X'])),
    }
}

/// Issue 21, bug 5: a batch command killed outright (SIGKILL: no handler
/// runs) takes its children with it: each sees its watched pipe close and
/// stops within a control period, instead of walking a million cycles.
#[test]
fn sigkill_of_a_batch_command_ends_its_children() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = endless(dir);
    for batch in [
        vec!["compare".to_string(), file.display().to_string()],
        vec![
            "optimize".to_string(),
            file.display().to_string(),
            "--param".into(),
            "kx=0..0.15".into(),
            "--minimize".into(),
            "mean_error_mm".into(),
            "--budget".into(),
            "6".into(),
            "--jobs".into(),
            "1".into(),
        ],
    ] {
        let mut parent = Command::new(env!("CARGO_BIN_EXE_gait"))
            .args(&batch)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        let kids = loop {
            let kids = children_of(parent.id());
            if !kids.is_empty() {
                break kids;
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "{}: no child started",
                batch[0]
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        // Let the child build its model and start walking.
        std::thread::sleep(Duration::from_millis(500));
        parent.kill().unwrap();
        parent.wait().unwrap();
        let killed = Instant::now();
        while !kids.iter().all(|&k| ended(k)) {
            assert!(
                killed.elapsed() < Duration::from_secs(20),
                "{}: its children {kids:?} outlived it",
                batch[0]
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

/// Issue 21, bug 4: `gait sweep --json` prints each variant as it finishes,
/// so SIGTERM (a Slurm time limit) keeps them: one variant done, the next
/// stopped mid-walk by its parent and printed marked interrupted, exit 130.
#[test]
fn sigterm_of_a_sweep_keeps_its_finished_variants() {
    use std::io::BufRead;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let tripod = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    let file = dir.join("one.gait");
    std::fs::write(
        &file,
        tripod.replace("walk tripod 5 cycles", "walk tripod 1 cycle"),
    )
    .unwrap();
    // Variant 1 holds its last stance for 11 days: only a signal ends it.
    let mut sweep = Command::new(env!("CARGO_BIN_EXE_gait"))
        .arg("sweep")
        .arg(&file)
        .args(["--vary", "settle=0.3s,1000000s", "--jobs", "1", "--json"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = std::io::BufReader::new(sweep.stdout.take().unwrap());
    let mut first = String::new();
    out.read_line(&mut first).unwrap();
    let first: Value = serde_json::from_str(&first).unwrap();
    assert_eq!(first["index"], 0, "{first}");
    assert!(first.get("interrupted").is_none(), "{first}");
    std::thread::sleep(Duration::from_millis(800));
    Command::new("kill")
        .args(["-TERM", &sweep.id().to_string()])
        .status()
        .unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut out, &mut rest).unwrap();
    let status = sweep.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(&mut sweep.stderr.take().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(130), "{err}");
    let second: Value = serde_json::from_str(rest.trim()).unwrap();
    assert_eq!(second["index"], 1, "{second}");
    assert_eq!(second["interrupted"], true, "{second}");
    assert_eq!(second["walks"][0]["cycles_walked"], 1.0, "{second}");
    assert!(
        err.contains("1 of 2 variants finished, 1 stopped mid-walk"),
        "{err}"
    );
}
