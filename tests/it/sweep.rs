//! `gait sweep`: every variant runs with its own settings (the runs are the
//! real ones: a variant equals `gait run --set` of the same values), shards
//! split a sweep and `gait compare` merges them back, and a variant that
//! does not check stops the sweep before anything runs.

use crate::common::*;

use serde_json::Value;

/// The JSON lines of a sweep, in index order (they are printed in the order
/// the variants finish).
fn lines(out: &std::process::Output) -> Vec<Value> {
    let mut v: Vec<Value> = stdout(out)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    v.sort_by_key(|l| l["index"].as_u64());
    v
}

/// A sweep's output lines, in index order.
fn by_index(text: &str) -> Vec<&str> {
    let mut lines: Vec<&str> = text.lines().collect();
    lines.sort_by_key(|l| serde_json::from_str::<Value>(l).unwrap()["index"].as_u64());
    lines
}

#[test]
fn each_variant_is_the_run_with_its_settings() {
    let out = gait(&[
        "sweep",
        "gaits/tripod.gait",
        "--vary",
        "kx=0.02,0.05",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = lines(&out);
    assert_eq!(v.len(), 2);
    assert_eq!(v[0]["index"], 0);
    assert_eq!(v[0]["label"], "kx=0.02");
    assert_eq!(v[1]["set"]["kx"], "0.05");
    // kx = 0.05 is the default: its walk is `gait run`'s, bit for bit (runs
    // are deterministic), and kx = 0.02 is a different walk.
    let plain = gait(&["run", "gaits/tripod.gait", "--json"]);
    let plain: Value = serde_json::from_str(stdout(&plain).trim()).unwrap();
    assert_eq!(v[1]["walks"], plain["walks"]);
    assert_ne!(
        v[0]["walks"][0]["mean_error_mm"],
        plain["walks"][0]["mean_error_mm"]
    );
}

#[test]
fn shards_split_a_sweep_and_compare_merges_them() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let sweep = |shard: &str| {
        let out = gait(&[
            "sweep",
            "gaits/tripod.gait",
            "--vary",
            "stride=20mm..30mm/2",
            "--vary",
            "clearance=20mm,25mm",
            "--shard",
            shard,
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        stdout(&out)
    };
    let whole = sweep("0/1");
    let (a, b) = (sweep("0/2"), sweep("1/2"));
    // Round robin: shard 0 has variants 0 and 2, shard 1 has 1 and 3.
    let index = |text: &str| -> Vec<u64> {
        by_index(text)
            .into_iter()
            .map(|l| {
                serde_json::from_str::<Value>(l).unwrap()["index"]
                    .as_u64()
                    .unwrap()
            })
            .collect()
    };
    assert_eq!(index(&a), [0, 2]);
    assert_eq!(index(&b), [1, 3]);
    // Each shard's line is the whole sweep's, marked with its shard; every
    // line carries the same sweep fingerprint.
    let unmarked = |l: &str, shard: &str| {
        let mut v: Value = serde_json::from_str(l).unwrap();
        assert_eq!(v["shard"], shard, "{l}");
        v.as_object_mut().unwrap().remove("shard");
        v
    };
    let mut merged: Vec<Value> = a
        .lines()
        .map(|l| unmarked(l, "0/2"))
        .chain(b.lines().map(|l| unmarked(l, "1/2")))
        .collect();
    merged.sort_by_key(|l| l["index"].as_u64());
    let whole_lines: Vec<Value> = by_index(&whole)
        .into_iter()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(whole_lines[0].get("shard").is_none());
    assert_eq!(whole_lines[0]["sweep"].as_str().map(str::len), Some(16));
    assert_eq!(merged, whole_lines);

    // `gait compare` reads the shards (second one first) in variant order.
    let (pa, pb) = (dir.join("s0.jsonl"), dir.join("s1.jsonl"));
    std::fs::write(&pa, &a).unwrap();
    std::fs::write(&pb, &b).unwrap();
    let out = gait(&["compare", pb.to_str().unwrap(), pa.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let table = stdout(&out);
    let rows: Vec<&str> = table.lines().skip(1).collect();
    assert_eq!(rows.len(), 4, "{table}");
    assert!(
        rows[0].starts_with("tripod [stride=20mm clearance=20mm] x5 "),
        "{table}"
    );
    assert!(
        rows[3].starts_with("tripod [stride=30mm clearance=25mm] x5 "),
        "{table}"
    );
    // --sort orders the rows by the metric (the first number is the mean).
    let out = gait(&[
        "compare",
        pa.to_str().unwrap(),
        pb.to_str().unwrap(),
        "--sort",
        "-mean_error_mm",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let means: Vec<f64> = stdout(&out)
        .lines()
        .skip(1)
        .map(|l| {
            let after = l.split("] x5").nth(1).unwrap();
            after.split_whitespace().next().unwrap().parse().unwrap()
        })
        .collect();
    assert_eq!(means.len(), 4);
    assert!(means.windows(2).all(|w| w[0] >= w[1]), "{means:?}");
}

#[test]
fn a_variant_that_does_not_check_stops_the_sweep_before_it_runs() {
    let out = gait(&[
        "sweep",
        "gaits/tripod.gait",
        "--vary",
        "kx=0.05,2",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stdout(&out).is_empty(), "nothing ran");
    let err = stderr(&out);
    assert!(
        err.starts_with("error: variant 1 (kx=2) does not check:"),
        "{err}"
    );
    assert!(err.contains("must be from 0 to 1"), "{err}");
    assert!(
        err.contains("nothing ran: 1 of 2 variants failed the check"),
        "{err}"
    );
}

#[test]
fn bad_sweep_options_are_usage_errors() {
    for (args, expected) in [
        (&["--vary", "kx"][..], "expected NAME=V1,V2"),
        (&["--vary", "kx=0..1/1"][..], "2 to 10000 values"),
        (
            &["--vary", "kx=0.1", "--shard", "2/2"][..],
            "expected I/N with 0 <= I < N",
        ),
        (
            &["--vary", "kx=0.1", "--jobs", "0"][..],
            "--jobs must be 1 or more",
        ),
    ] {
        let mut all = vec!["sweep", "gaits/tripod.gait"];
        all.extend_from_slice(args);
        let out = gait(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            stderr(&out).contains(expected),
            "{args:?}: {}",
            stderr(&out)
        );
    }
    let out = gait(&["sweep", "gaits/tripod.gait"]);
    assert_eq!(out.status.code(), Some(2), "--vary is required");
}

/// A variant's warnings stay in its child process; the sweep says which
/// variants had targets out of reach or chattered. Gains of 0.19 per period
/// are past the stable 0.15 (README): they clamp the tripod's legs, and its
/// stance feet chatter, which `gait run` warns of too. (Under the servo
/// model 0.2 and 0.3 made it fall; with footholds from the plan, 0.2 and
/// 0.2 do.)
#[test]
fn the_sweep_names_the_variants_that_clamped_or_chattered() {
    let out = gait(&[
        "sweep",
        "gaits/tripod.gait",
        "--vary",
        "kx=0.19",
        "--vary",
        "ky=0.19",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out)
            .contains("warning: 1 of 1 variants had targets out of reach (clamped_periods): 0"),
        "{}",
        stderr(&out)
    );
    assert!(
        stderr(&out).contains(
            "warning: 1 of 1 variants chattered (contact_changes past 1.5 × 2 per swing): 0"
        ),
        "{}",
        stderr(&out)
    );
    let run = gait(&[
        "run",
        "gaits/tripod.gait",
        "--set",
        "kx=0.19",
        "--set",
        "ky=0.19",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    assert!(
        stderr(&run).contains(
            "warning: the feet chattered in the walk of `tripod`: their contacts changed "
        ),
        "{}",
        stderr(&run)
    );
}

/// Runs `gait ARGS` with stdout and stderr on pipes whose read ends are
/// closed before it starts (a shell waits 0.3 s, then execs it: time enough
/// for the test to close them), as `gait … 2>&1 | head` once head is done.
fn with_closed_pipes(args: &[&str]) -> std::process::ExitStatus {
    let mut child = std::process::Command::new("sh")
        .arg("-c")
        .arg("sleep 0.3; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_gait"))
        .args(args)
        .current_dir(root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    drop(child.stderr.take());
    child.wait().unwrap()
}

/// Issue 10, bug 5: `gait sweep 2>&1 | head` panicked, exit 101, "failed
/// printing to stderr: Broken pipe". A closed stdout or stderr is now no
/// error: each command ends with its own exit code (a variant that does not
/// check: 1; a file that does not exist: 2; a table nobody reads: 0).
#[test]
fn a_closed_stdout_and_stderr_never_panic() {
    let cases: [(&[&str], i32); 3] = [
        (&["sweep", "gaits/tripod.gait", "--vary", "kx=0.05,2"], 1),
        (&["run", "gaits/no-such.gait"], 2),
        (&["check", "gaits/tripod.gait", "gaits/crab.gait"], 0),
    ];
    for (args, code) in cases {
        let status = with_closed_pipes(args);
        assert_eq!(status.code(), Some(code), "{args:?}: {status}");
    }
}

/// Issue 21, bugs 12, 19 and 20: a setting varied twice is refused (the rows
/// would carry both labels and one value); `--vary seed` on the flat floor is
/// warned of; `gait compare` refuses an empty sweep file, a shard given
/// twice and (issue 25) a shard missing, unless --partial.
#[test]
fn repeated_axes_empty_and_doubled_shards_are_refused() {
    let out = gait(&[
        "sweep",
        "gaits/tripod.gait",
        "--vary",
        "kx=0.02,0.05",
        "--vary",
        "kx=0.1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--vary kx is given twice"),
        "{}",
        stderr(&out)
    );
    assert!(stdout(&out).is_empty());

    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let tripod = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    let file = dir.join("one.gait");
    std::fs::write(
        &file,
        tripod.replace("walk tripod 5 cycles", "settle 0.3 s\nwalk tripod 1 cycle"),
    )
    .unwrap();
    let file = file.to_str().unwrap();
    let out = gait(&[
        "sweep", file, "--vary", "seed=1,2", "--shard", "0/2", "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("warning: --vary seed=… does nothing: the world `flat`"),
        "{}",
        stderr(&out)
    );
    let shard = dir.join("s0.jsonl");
    std::fs::write(&shard, stdout(&out)).unwrap();
    let empty = dir.join("empty.jsonl");
    std::fs::write(&empty, "").unwrap();
    let (shard, empty) = (shard.to_str().unwrap(), empty.to_str().unwrap());

    let out = gait(&["compare", empty]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("empty.jsonl: no line of `gait sweep --json`"),
        "{}",
        stderr(&out)
    );
    let out = gait(&["compare", shard, shard]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("variant 0 (seed=1) is also in"),
        "{}",
        stderr(&out)
    );
    // A shard missing is named, and refused unless --partial.
    let out = gait(&["compare", shard]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains(
            "error: the sweep has 2 variants: shard 1/2 (variant 1) is in no file given: \
             give every shard's output (or --partial to merge what there is)"
        ),
        "{}",
        stderr(&out)
    );
    assert!(stdout(&out).is_empty());
    let out = gait(&["compare", shard, "--partial"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out).contains(
            "warning: the sweep has 2 variants: shard 1/2 (variant 1) is in no file given"
        ),
        "{}",
        stderr(&out)
    );
}
