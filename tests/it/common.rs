//! Helpers shared by the integration tests: run the `gait` binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `gait` with `args` from the project root.
pub fn gait(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gait"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the gait binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("stdout is UTF-8")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("stderr is UTF-8")
}

pub fn rel(p: &Path) -> String {
    p.strip_prefix(root()).unwrap_or(p).display().to_string()
}

/// The time of the last row of a `--trace` CSV file, s.
pub fn last_trace_time(path: &Path) -> f64 {
    let csv = std::fs::read_to_string(path).expect("the trace was written");
    let last = csv.lines().last().expect("the trace has rows");
    last.split(',')
        .next()
        .and_then(|t| t.parse().ok())
        .expect("a time in the first column")
}

/// Settings that knock the tripod over: 200 N sideways at 2 s for 300 ms.
pub const FALLING_PUSH: [&str; 6] = [
    "--set",
    "push=200N",
    "--set",
    "push_at=2s",
    "--set",
    "push_duration=300ms",
];

/// Whether a test may rewrite its expected output: `GAIT_BLESS` is set and
/// this is not CI (`CI=true`), where nothing is ever blessed. A test that
/// blesses still fails, with what changed, so a bless never passes silently.
pub fn bless_allowed() -> bool {
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    std::env::var_os("GAIT_BLESS").is_some() && !ci
}

/// The lines that differ between `expected` and `got`, as `- old` / `+ new`.
pub fn line_diff(expected: &str, got: &str) -> String {
    let (a, b): (Vec<&str>, Vec<&str>) = (expected.lines().collect(), got.lines().collect());
    let mut out = Vec::new();
    for i in 0..a.len().max(b.len()) {
        match (a.get(i), b.get(i)) {
            (Some(x), Some(y)) if x == y => {}
            (x, y) => {
                if let Some(x) = x {
                    out.push(format!("- {x}"));
                }
                if let Some(y) = y {
                    out.push(format!("+ {y}"));
                }
            }
        }
    }
    out.join("\n")
}

/// A file of ../shared/real (other projects' robots and gaits, read in
/// place: the project keeps no copy), beside the project, or where
/// GAIT_REAL_DIR says.
pub fn real(file: &str) -> PathBuf {
    [
        std::env::var_os("GAIT_REAL_DIR").map(PathBuf::from),
        Some(root().join("../shared/real")),
        Some(PathBuf::from("/work/shared/real")),
    ]
    .into_iter()
    .flatten()
    .map(|d| d.join(file))
    .find(|p| p.exists())
    .unwrap_or_else(|| panic!("{file}: set GAIT_REAL_DIR to the folder of ../shared/real"))
}

/// `gait emulate --link LINK ARGS...`, once its link is there (within 10 s).
pub fn spawn_emulator(link: &Path, args: &[&str]) -> std::process::Child {
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_gait"))
        .arg("emulate")
        .arg("--link")
        .arg(link)
        .args(args)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t = std::time::Instant::now();
    while !link.exists() {
        assert!(
            t.elapsed() < std::time::Duration::from_secs(10),
            "the emulator made no link"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child
}

/// Robot mode's Table 2 against the simulation's (both `--json`, the first
/// walk): every metric within `frac` of the simulation's.
pub fn table2_within(robot: &serde_json::Value, sim: &serde_json::Value, frac: f64, what: &str) {
    let (w, s) = (&robot["walks"][0], &sim["walks"][0]);
    for m in [
        "mean_error_mm",
        "rms_error_mm",
        "area_mm_s",
        "max_error_mm",
        "distance_mm",
        "velocity_mm_s",
    ] {
        let (a, b) = (w[m].as_f64().unwrap(), s[m].as_f64().unwrap());
        assert!(
            (a - b).abs() <= frac * b.abs(),
            "{what} {m}: robot {a}, simulation {b}"
        );
    }
}

/// expectrl's `expect` without its busy loop (it reads the terminal again
/// at once, a core for as long as it waits): `check` every 2 ms, up to
/// `timeout`.
pub fn expect_quietly<N: expectrl::Needle>(
    p: &mut expectrl::Session,
    needle: N,
    timeout: std::time::Duration,
) -> expectrl::Captures {
    let start = std::time::Instant::now();
    loop {
        let found = p.check(&needle).unwrap();
        if !found.is_empty() {
            return found;
        }
        assert!(start.elapsed() < timeout, "nothing matched in {timeout:?}");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
}
