//! `--launcher` (issue 25): children started through a command that may
//! lose them, here fake launchers (shell scripts) that lose one variant's
//! run. A lost child is retried and the sweep is the local one bit for
//! bit; one lost every time fails by name after its retries; a launcher
//! that cannot run is a usage error before anything runs. The real
//! launcher, Slurm's srun, is `make test-cluster`'s (tests/cluster/run.sh).

use crate::common::*;

use std::path::{Path, PathBuf};

/// The tripod walking one cycle (a run takes a fraction of a second).
fn one_cycle(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    let path = dir.join("tripod1.gait");
    std::fs::write(
        &path,
        text.replace("walk tripod 5 cycles", "settle 0.3 s\nwalk tripod 1 cycle"),
    )
    .unwrap();
    path
}

/// A launcher script in `dir`: `body` runs with the child's command line
/// in "$@"; every start is counted in `dir/starts`.
fn launcher(dir: &Path, body: &str) -> PathBuf {
    let path = dir.join("fake-launcher");
    let starts = dir.join("starts");
    std::fs::write(
        &path,
        format!("#!/bin/sh\necho \"$*\" >> '{}'\n{body}\n", starts.display()),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    path
}

fn starts(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("starts"))
        .unwrap_or_default()
        .lines()
        .map(String::from)
        .collect()
}

/// The JSON lines in index order.
fn sorted(text: &str) -> Vec<String> {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines.sort_by_key(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["index"].as_u64());
    lines
}

/// The launcher loses variant 1's first run (it exits 255 with nothing on
/// stdout, as ssh does when the node is gone): it is started again, and
/// the sweep's lines are the local sweep's, byte for byte.
#[test]
fn a_lost_child_is_retried_and_the_sweep_is_the_local_one_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = one_cycle(dir);
    let lost = dir.join("lost-once");
    let l = launcher(
        dir,
        &format!(
            "case \"$*\" in *kx=0.05*) if [ ! -e '{0}' ]; then : > '{0}'; \
             echo 'fake-launcher: lost the node' >&2; exit 255; fi;; esac\nexec \"$@\"",
            lost.display()
        ),
    );
    let sweep = |extra: &[&str]| {
        let mut args = vec![
            "sweep",
            file.to_str().unwrap(),
            "--vary",
            "kx=0.02,0.05",
            "--json",
        ];
        args.extend_from_slice(extra);
        gait(&args)
    };
    let out = sweep(&["--launcher", l.to_str().unwrap(), "--jobs", "2"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out).contains(
            "warning: the launcher lost variant 1 (kx=0.05): fake-launcher: lost the node \
             (exit status: 255); retry 1 of 2"
        ),
        "{}",
        stderr(&out)
    );
    // Every child went through the launcher: two variants, one of them twice.
    let s = starts(dir);
    assert_eq!(s.len(), 3, "{s:?}");
    assert!(
        s.iter()
            .all(|c| c.contains(" run ") && c.contains("--child")),
        "{s:?}"
    );
    let local = sweep(&[]);
    assert_eq!(local.status.code(), Some(0), "{}", stderr(&local));
    assert_eq!(sorted(&stdout(&out)), sorted(&stdout(&local)));
}

/// A launcher that stops variant 1's child from outside every time (SIGTERM
/// soon after its start, as `scancel` of its step does: the child reports
/// its walk so far, marked interrupted): after --retries 1, the variant is
/// a failure with its reason, named, and the sweep exits 1; variant 0 is
/// a result.
#[test]
fn a_child_lost_every_time_fails_by_name_after_its_retries() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = one_cycle(dir);
    let l = launcher(
        dir,
        "case \"$*\" in *kx=0.05*) \"$@\" <&0 & child=$!; sleep 0.2; kill -TERM $child; \
         wait $child; exit $?;; esac\nexec \"$@\"",
    );
    let out = gait(&[
        "sweep",
        file.to_str().unwrap(),
        "--vary",
        "kx=0.02,0.05",
        "--json",
        "--launcher",
        l.to_str().unwrap(),
        "--retries",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    let reason = "it was stopped from outside (SIGTERM: its step cancelled?)";
    assert!(
        err.contains(&format!(
            "warning: the launcher lost variant 1 (kx=0.05): {reason}; retry 1 of 1"
        )),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "error: variant 1 (kx=0.05) did not run: the launcher lost it 2 times \
             (--retries 1); the last time: {reason}"
        )),
        "{err}"
    );
    let lines = sorted(&stdout(&out));
    assert_eq!(lines.len(), 2, "never a silent gap: {lines:?}");
    let v: Vec<serde_json::Value> = lines
        .iter()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(v[0].get("error").is_none(), "{}", lines[0]);
    assert_eq!(v[0]["walks"].as_array().map(Vec::len), Some(1));
    assert!(
        v[1]["error"].as_str().unwrap().contains("lost it 2 times"),
        "{}",
        lines[1]
    );
    assert_eq!(starts(dir).len(), 3);
}

/// A launcher that is not found, or does not split, is exit 2 before any
/// child runs, in each of the four commands; so is --retries without one.
#[test]
fn a_launcher_that_cannot_run_is_a_usage_error() {
    let cases: [(&[&str], &str); 4] = [
        (
            &["sweep", "gaits/tripod.gait", "--vary", "kx=0.1,0.2"],
            "sweep",
        ),
        (&["compare", "gaits/tripod.gait"], "compare"),
        (
            &[
                "converge",
                "gaits/tripod.gait",
                "--dt",
                "5",
                "--iterations",
                "10",
            ],
            "converge",
        ),
        (
            &[
                "optimize",
                "gaits/tripod.gait",
                "--param",
                "kx=0..0.15",
                "--minimize",
                "cost_of_transport",
                "--budget",
                "4",
            ],
            "optimize",
        ),
    ];
    for (args, name) in cases {
        for (launcher, expected) in [
            (
                "no-such-launcher -N1",
                "error: --launcher `no-such-launcher -N1`: `no-such-launcher` is not a program on the PATH",
            ),
            ("srun 'x", "error: --launcher `srun 'x`: a ' that is not closed"),
            ("  ", "error: --launcher `  `: no command in it"),
        ] {
            let mut all = args.to_vec();
            all.extend(["--launcher", launcher]);
            let out = gait(&all);
            assert_eq!(out.status.code(), Some(2), "{name} {launcher}");
            assert!(
                stderr(&out).contains(expected),
                "{name} {launcher}: {}",
                stderr(&out)
            );
            assert!(stdout(&out).is_empty(), "{name}: nothing ran");
        }
        let mut all = args.to_vec();
        all.extend(["--retries", "3"]);
        let out = gait(&all);
        assert_eq!(out.status.code(), Some(2), "{name} --retries");
        assert!(
            stderr(&out).contains("--launcher"),
            "{name}: {}",
            stderr(&out)
        );
    }
}

/// `gait sweep --plan N` runs nothing: it prints an sbatch array of N
/// shards (a range as its list of values) and counts the variants on
/// stderr; a plan of 0 shards, of more shards than variants (a shard of
/// none would write no line), or with --shard, is exit 2.
#[test]
fn the_plan_is_an_array_job_of_the_same_sweep() {
    let out = gait(&[
        "sweep",
        "gaits/tripod.gait",
        "--vary",
        "stride=20mm..30mm/3",
        "--vary",
        "kx=0.02,0.05",
        "--plan",
        "4",
        "--jobs",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let script = stdout(&out);
    assert!(script.contains("\n#SBATCH --array=0-3\n"), "{script}");
    assert!(script.contains("\n#SBATCH --cpus-per-task=2\n"), "{script}");
    assert!(
        script.contains(&format!("\n#SBATCH --chdir={}\n", root().display())),
        "{script}"
    );
    assert!(
        script.contains(
            " sweep gaits/tripod.gait --vary stride=20mm,25mm,30mm --vary kx=0.02,0.05 \
             --shard \"$SLURM_ARRAY_TASK_ID/4\""
        ),
        "{script}"
    );
    let err = stderr(&out);
    assert!(
        err.starts_with("gaits/tripod.gait: 6 variants in 4 shards (2 CPUs a task)"),
        "{err}"
    );
    for (extra, expected) in [
        (&["--plan", "0"][..], "--plan must be 1 or more shards"),
        (
            &["--plan", "3"][..],
            "--plan 3: the sweep has 2 variants: give at most that many shards",
        ),
        (
            &["--plan", "2", "--shard", "0/2"][..],
            "cannot be used with",
        ),
    ] {
        let mut all = vec!["sweep", "gaits/tripod.gait", "--vary", "kx=0.1,0.2"];
        all.extend_from_slice(extra);
        let out = gait(&all);
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        assert!(
            stderr(&out).contains(expected),
            "{extra:?}: {}",
            stderr(&out)
        );
    }
}
