//! `gait compare`: run several programs in parallel, tabulate their walks,
//! and compare them with a stored baseline.
//!
//! Each file runs in a child process (`gait run --json`), not a thread: ODE
//! keeps global state (its random seed), so simulations in one process take
//! turns (see the `ode` crate's docs), while processes truly run side by side.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::{Deserialize, Serialize};

use crate::lang::Options;
use crate::metrics::WalkMetrics;
use crate::Error;

/// The result of running one file.
#[derive(Debug)]
pub struct FileRun {
    pub file: PathBuf,
    /// The walks, and why the run stopped early if it did; or why it could
    /// not run at all (the child's stderr).
    pub result: RunResult,
}

/// What `gait run --json` prints.
#[derive(Debug, Deserialize)]
struct RunOutput {
    walks: Vec<WalkMetrics>,
    #[serde(default)]
    fault: Option<String>,
}

/// What one child run gave: its walks and why it stopped early, if it did;
/// or why it could not run at all (the child's stderr).
pub type RunResult = Result<(Vec<WalkMetrics>, Option<String>), String>;

/// One child run: a gait file and its `--set` overrides.
#[derive(Debug, Clone)]
pub struct Job {
    pub file: PathBuf,
    pub overrides: Vec<String>,
}

/// Runs every file with `gait` (the binary at `exe`), up to `jobs` at a
/// time; results in file order.
pub fn run_all(exe: &Path, files: &[PathBuf], opts: &Options, jobs: usize) -> Vec<FileRun> {
    let list: Vec<Job> = files
        .iter()
        .map(|f| Job {
            file: f.clone(),
            overrides: opts.overrides.clone(),
        })
        .collect();
    run_jobs(exe, &list, opts.robot.as_deref(), jobs)
        .into_iter()
        .zip(files)
        .map(|(result, file)| FileRun {
            file: file.clone(),
            result,
        })
        .collect()
}

/// Runs every job in its own `gait run --json` child, up to `parallel` at
/// a time; results in job order.
pub fn run_jobs(exe: &Path, jobs: &[Job], robot: Option<&Path>, parallel: usize) -> Vec<RunResult> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<RunResult>>> =
        jobs.iter().map(|_| Default::default()).collect();
    std::thread::scope(|scope| {
        for _ in 0..parallel.clamp(1, jobs.len().max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(job) = jobs.get(i) else { break };
                let result = run_one(exe, job, robot);
                *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(result);
            });
        }
    });
    slots
        .into_iter()
        .map(|s| {
            s.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every job ran")
        })
        .collect()
}

fn run_one(exe: &Path, job: &Job, robot: Option<&Path>) -> RunResult {
    let mut cmd = Command::new(exe);
    cmd.arg("run").arg(&job.file).arg("--json");
    for o in &job.overrides {
        cmd.arg("--set").arg(o);
    }
    if let Some(r) = robot {
        cmd.arg("--robot").arg(r);
    }
    let out = cmd
        .output()
        .map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    match serde_json::from_str::<RunOutput>(stdout.trim()) {
        Ok(r) => Ok((r.walks, r.fault)),
        Err(_) => Err(String::from_utf8_lossy(&out.stderr).trim_end().to_string()),
    }
}

/// A stored set of walks to compare against (`--write-baseline`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    pub walks: Vec<WalkMetrics>,
}

impl Baseline {
    pub fn load(path: &Path) -> Result<Baseline, Error> {
        let text = std::fs::read_to_string(path).map_err(|error| Error::Io {
            path: path.to_path_buf(),
            error,
        })?;
        serde_json::from_str(&text).map_err(|e| {
            Error::Usage(format!(
                "{}: not a baseline written by `gait compare --write-baseline`: {e}",
                path.display()
            ))
        })
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("baseline serialises") + "\n"
    }
}

/// The metrics compared with a baseline, with the absolute difference below
/// which a change never counts (so that a metric near zero, like the turn of
/// a straight walk, cannot drift by a large percentage of nothing).
const COMPARED: [(&str, f64); 11] = [
    ("mean_error_mm", 0.1),
    ("rms_error_mm", 0.1),
    ("area_mm_s", 1.0),
    ("max_error_mm", 0.5),
    ("velocity_mm_s", 0.05),
    ("distance_mm", 1.0),
    ("min_stability_margin_mm", 0.5),
    ("turn_deg", 0.5),
    ("energy_j", 0.05),
    ("duration_s", 1e-9),
    // One bounce of one foot (off and on again) is a change worth naming.
    ("contact_changes", 2.0),
];

/// `--sort [-]METRIC`: walks ordered by one metric, ascending (descending
/// with `-`), walks that fell last.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SortKey {
    pub metric: &'static str,
    pub descending: bool,
}

impl std::str::FromStr for SortKey {
    type Err = String;

    fn from_str(s: &str) -> Result<SortKey, String> {
        let (descending, name) = match s.strip_prefix('-') {
            Some(rest) => (true, rest),
            None => (false, s),
        };
        let metric = COMPARED
            .iter()
            .map(|(m, _)| *m)
            .chain(["cost_of_transport"])
            .find(|m| *m == name)
            .ok_or_else(|| {
                let names: Vec<&str> = COMPARED.iter().map(|(m, _)| *m).collect();
                format!(
                    "`{name}` is not a metric: use {} or cost_of_transport, `-` first for descending",
                    names.join(", ")
                )
            })?;
        Ok(SortKey { metric, descending })
    }
}

impl SortKey {
    /// Sorts `walks` in place (stable: ties keep their order).
    pub fn sort(&self, walks: &mut [WalkMetrics]) {
        let key = |w: &WalkMetrics| {
            let v = metric(w, self.metric);
            let v = if self.descending { -v } else { v };
            // Falls, then NaNs, after every walk that stood.
            (w.fell, v.is_nan(), v)
        };
        walks.sort_by(|a, b| {
            let (ka, kb) = (key(a), key(b));
            (ka.0, ka.1).cmp(&(kb.0, kb.1)).then(ka.2.total_cmp(&kb.2))
        });
    }
}

fn metric(w: &WalkMetrics, name: &str) -> f64 {
    match name {
        "cost_of_transport" => w.cost_of_transport,
        "mean_error_mm" => w.mean_error_mm,
        "rms_error_mm" => w.rms_error_mm,
        "area_mm_s" => w.area_mm_s,
        "max_error_mm" => w.max_error_mm,
        "velocity_mm_s" => w.velocity_mm_s,
        "distance_mm" => w.distance_mm,
        "min_stability_margin_mm" => w.min_stability_margin_mm,
        "turn_deg" => w.turn_deg,
        "energy_j" => w.energy_j,
        "duration_s" => w.duration_s,
        "contact_changes" => f64::from(w.contact_changes),
        other => unreachable!("not a compared metric: {other}"),
    }
}

/// Every drift past `tolerance_pct`, as a line naming the walk and metric.
/// Walks are matched by file and gait, in order; missing or extra walks and
/// falls count as drift too.
pub fn drifts(baseline: &Baseline, walks: &[WalkMetrics], tolerance_pct: f64) -> Vec<String> {
    let mut out = Vec::new();
    let mut used = vec![false; walks.len()];
    for old in &baseline.walks {
        let found = walks
            .iter()
            .enumerate()
            .find(|(i, w)| !used[*i] && w.file == old.file && w.gait == old.gait);
        let Some((i, new)) = found else {
            out.push(format!(
                "{} ({}): in the baseline but not run",
                old.gait, old.file
            ));
            continue;
        };
        used[i] = true;
        if new.fell != old.fell {
            out.push(format!(
                "{} ({}): fell {} -> {}",
                old.gait, old.file, old.fell, new.fell
            ));
        }
        for (name, floor) in COMPARED {
            // A baseline written before contacts were counted has none.
            if name == "contact_changes" && old.swings == 0 {
                continue;
            }
            let (a, b) = (metric(old, name), metric(new, name));
            let diff = (b - a).abs();
            let limit = (a.abs() * tolerance_pct / 100.0).max(floor);
            // NaN on either side counts as drift.
            if diff.is_nan() || diff > limit {
                let pct = if a != 0.0 {
                    format!("{:+.1}%", (b - a) / a.abs() * 100.0)
                } else {
                    "new".into()
                };
                out.push(format!(
                    "{} ({}): {name} {a:.3} -> {b:.3} ({pct}, tolerance {tolerance_pct}%)",
                    old.gait, old.file
                ));
            }
        }
    }
    for (i, w) in walks.iter().enumerate() {
        if !used[i] {
            out.push(format!(
                "{} ({}): run but not in the baseline",
                w.gait, w.file
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(gait: &str, mean: f64, fell: bool) -> WalkMetrics {
        let mut w = WalkMetrics::stored_before_contacts_were_counted();
        w.gait = gait.into();
        w.mean_error_mm = mean;
        w.fell = fell;
        w
    }

    #[test]
    fn sort_orders_by_a_metric_with_falls_and_nans_last() {
        let mut walks = vec![
            walk("fell", 0.5, true),
            walk("nan", f64::NAN, false),
            walk("b", 3.0, false),
            walk("a", 2.0, false),
        ];
        let up: SortKey = "mean_error_mm".parse().unwrap();
        up.sort(&mut walks);
        let order: Vec<&str> = walks.iter().map(|w| w.gait.as_str()).collect();
        assert_eq!(order, ["a", "b", "nan", "fell"]);
        let down: SortKey = "-mean_error_mm".parse().unwrap();
        down.sort(&mut walks);
        let order: Vec<&str> = walks.iter().map(|w| w.gait.as_str()).collect();
        assert_eq!(order, ["b", "a", "nan", "fell"]);
        let e = "mean".parse::<SortKey>().unwrap_err();
        assert!(
            e.contains("`mean` is not a metric: use mean_error_mm"),
            "{e}"
        );
    }

    /// Contact changes drift like any metric (past 2, one foot's bounce), and
    /// a baseline stored before they were counted does not report them.
    #[test]
    fn contact_changes_drift_unless_the_baseline_never_counted_them() {
        let old = WalkMetrics::stored_before_contacts_were_counted();
        let mut new = old.clone();
        (new.swings, new.contact_changes) = (30, 60);
        let base = |w: &WalkMetrics| Baseline {
            walks: vec![w.clone()],
        };
        assert!(drifts(&base(&old), std::slice::from_ref(&new), 5.0).is_empty());
        let counted = new.clone();
        new.contact_changes = 62;
        assert!(drifts(&base(&counted), std::slice::from_ref(&new), 1.0).is_empty());
        new.contact_changes = 63;
        assert_eq!(
            drifts(&base(&counted), std::slice::from_ref(&new), 1.0),
            ["g (f): contact_changes 60.000 -> 63.000 (+5.0%, tolerance 1%)"]
        );
    }
}
