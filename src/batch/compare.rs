//! `gait compare`: run several programs in parallel (each a child run,
//! [`super::child`]), tabulate their walks, and compare them with a stored
//! baseline.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::metrics::WalkMetrics;
use crate::Error;

/// A stored set of walks to compare against (`--write-baseline`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    pub walks: Vec<WalkMetrics>,
}

/// Reads a data file (a baseline, a sweep's JSON lines) within its limit.
pub(crate) fn read_data(path: &Path) -> Result<String, Error> {
    let bytes = crate::input::files::read_limited(path, crate::input::files::limit::DATA)
        .map_err(|e| Error::file(path, e))?;
    crate::input::files::text_of(bytes)
        .map_err(|e| Error::Usage(format!("{}: {e}", path.display())))
}

impl Baseline {
    pub fn load(path: &Path) -> Result<Baseline, Error> {
        let text = read_data(path)?;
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
    w.number(name)
        .unwrap_or_else(|| unreachable!("not a metric: {name}"))
}

/// A run's walks against a baseline.
#[derive(Debug, Default, PartialEq)]
pub struct Comparison {
    /// Each metric that drifted past the tolerance, and each change of `fell`.
    pub drifts: Vec<String>,
    /// Walks of the baseline that no walk run matches.
    pub missing: Vec<String>,
    /// Walks run that are not in the baseline.
    pub new: Vec<String>,
}

impl Comparison {
    pub fn is_clean(&self) -> bool {
        self.drifts.is_empty() && self.missing.is_empty() && self.new.is_empty()
    }
}

/// The parts of a path that name folders and the file (no `.`, no root).
fn parts(file: &str) -> Vec<&str> {
    Path::new(file)
        .components()
        .filter_map(|c| match c {
            std::path::Component::Normal(n) => n.to_str(),
            _ => None,
        })
        .collect()
}

/// Pairs the baseline's walks with the walks run. A walk matches one of
/// the same gait from a file of the same name, however the path was typed
/// (`crab.gait`, `./crab.gait`, `gaits/crab.gait`, an absolute path); of
/// several such, the one whose path shares the most trailing folders, then
/// the first in order (a file that walks one gait twice pairs in order).
fn pair(baseline: &[WalkMetrics], walks: &[WalkMetrics]) -> Vec<Option<usize>> {
    let mut candidates = Vec::new();
    for (i, old) in baseline.iter().enumerate() {
        let a = parts(&old.file);
        for (j, new) in walks.iter().enumerate() {
            let b = parts(&new.file);
            if old.gait != new.gait || a.last() != b.last() {
                continue;
            }
            let shared = a
                .iter()
                .rev()
                .zip(b.iter().rev())
                .take_while(|(x, y)| x == y);
            candidates.push((std::cmp::Reverse(shared.count()), i, j));
        }
    }
    candidates.sort();
    let mut of_old = vec![None; baseline.len()];
    let mut taken = vec![false; walks.len()];
    for (_, i, j) in candidates {
        if of_old[i].is_none() && !taken[j] {
            of_old[i] = Some(j);
            taken[j] = true;
        }
    }
    of_old
}

/// Every drift past `tolerance_pct`, as a line naming the walk and metric;
/// and the walks that are only in the baseline, or only in the run.
pub fn compare(baseline: &Baseline, walks: &[WalkMetrics], tolerance_pct: f64) -> Comparison {
    let mut out = Comparison::default();
    let pairs = pair(&baseline.walks, walks);
    for (old, found) in baseline.walks.iter().zip(&pairs) {
        let Some(new) = found.map(|j| &walks[j]) else {
            out.missing.push(format!(
                "{} ({}): in the baseline but not run",
                old.gait, old.file
            ));
            continue;
        };
        if new.fell != old.fell {
            out.drifts.push(format!(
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
                out.drifts.push(format!(
                    "{} ({}): {name} {a:.3} -> {b:.3} ({pct}, tolerance {tolerance_pct}%)",
                    old.gait, old.file
                ));
            }
        }
    }
    for (j, w) in walks.iter().enumerate() {
        if !pairs.contains(&Some(j)) {
            out.new.push(format!(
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
        assert!(compare(&base(&old), std::slice::from_ref(&new), 5.0).is_clean());
        let counted = new.clone();
        new.contact_changes = 62;
        assert!(compare(&base(&counted), std::slice::from_ref(&new), 1.0).is_clean());
        new.contact_changes = 63;
        assert_eq!(
            compare(&base(&counted), std::slice::from_ref(&new), 1.0).drifts,
            ["g (f): contact_changes 60.000 -> 63.000 (+5.0%, tolerance 1%)"]
        );
    }

    fn at(file: &str, gait: &str) -> WalkMetrics {
        let mut w = walk(gait, 1.0, false);
        w.file = file.into();
        w
    }

    /// Issue 10, bug 4: `crab.gait`, `./crab.gait` and an absolute path did
    /// not match the baseline's `gaits/crab.gait`, and each was reported as
    /// missing and new, as two drifts. Now they match, whatever the folder.
    #[test]
    fn a_walk_matches_however_its_path_was_typed() {
        let base = Baseline {
            walks: vec![at("gaits/crab.gait", "crab")],
        };
        for typed in [
            "crab.gait",
            "./crab.gait",
            "/home/u/gaitscript/gaits/crab.gait",
            "../gaits/crab.gait",
        ] {
            let c = compare(&base, &[at(typed, "crab")], 5.0);
            assert!(c.is_clean(), "{typed}: {c:?}");
        }
    }

    /// Two files of one name: each walk pairs with the one whose path shares
    /// more folders; a file walking a gait twice pairs in order.
    #[test]
    fn the_closest_path_wins_and_repeats_pair_in_order() {
        let (mut a, mut b) = (at("a/tripod.gait", "tripod"), at("b/tripod.gait", "tripod"));
        (a.mean_error_mm, b.mean_error_mm) = (1.0, 9.0);
        let base = Baseline {
            walks: vec![a.clone(), b.clone()],
        };
        let (mut b2, mut a2) = (
            at("/x/b/tripod.gait", "tripod"),
            at("/x/a/tripod.gait", "tripod"),
        );
        (a2.mean_error_mm, b2.mean_error_mm) = (1.0, 9.0);
        assert!(compare(&base, &[b2, a2], 5.0).is_clean());
        let (mut first, mut second) = (at("g.gait", "w"), at("g.gait", "w"));
        (first.mean_error_mm, second.mean_error_mm) = (1.0, 5.0);
        let base = Baseline {
            walks: vec![first.clone(), second.clone()],
        };
        assert!(compare(&base, &[first, second], 5.0).is_clean());
    }

    /// A walk only in the baseline, or only in the run, is named as such,
    /// not counted as a drift.
    #[test]
    fn missing_and_new_walks_are_not_drifts() {
        let base = Baseline {
            walks: vec![at("gaits/crab.gait", "crab")],
        };
        let c = compare(&base, &[at("gaits/wave.gait", "wave")], 5.0);
        assert_eq!(
            c,
            Comparison {
                drifts: vec![],
                missing: vec!["crab (gaits/crab.gait): in the baseline but not run".into()],
                new: vec!["wave (gaits/wave.gait): run but not in the baseline".into()],
            }
        );
    }
}
