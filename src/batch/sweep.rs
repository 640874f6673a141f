//! `gait sweep`: one gait file run over every combination of some settings'
//! values (`--vary kx=0.02,0.05,0.1`, `--vary stride=20mm..40mm/5`), one
//! child process per variant, in parallel. `--shard I/N` runs only the
//! variants whose index k has k mod N = I, so that N machines (Slurm array
//! jobs, Kubernetes indexed Jobs) split a sweep without talking to each
//! other; their JSON lines are merged by `gait compare`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::child::Timed;
use crate::metrics::WalkMetrics;
use crate::run::PlantWalk;

/// One `--vary NAME=VALUES`: a setting and the values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub name: String,
    pub values: Vec<String>,
}

/// How many points a range may ask for: more is almost surely a typo.
pub const MAX_POINTS: usize = 10_000;

impl std::str::FromStr for Axis {
    type Err = String;

    /// `NAME=V1,V2,...` or `NAME=A..B/N` (N evenly spaced values from A to
    /// B, both included; A and B with the same unit, or B without one).
    fn from_str(spec: &str) -> Result<Axis, String> {
        let (name, values) = spec
            .split_once('=')
            .ok_or_else(|| format!("`{spec}`: expected NAME=V1,V2,... or NAME=FROM..TO/COUNT"))?;
        let name = name.trim();
        if name.is_empty() {
            return Err(format!("`{spec}`: no setting name before `=`"));
        }
        let values = if values.contains("..") {
            range(values).map_err(|e| format!("`{spec}`: {e}"))?
        } else {
            let v: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
            if v.iter().any(String::is_empty) {
                return Err(format!("`{spec}`: an empty value in the list"));
            }
            v
        };
        Ok(Axis {
            name: name.to_string(),
            values,
        })
    }
}

/// Splits `20mm` or `0.05` into its number and unit.
pub(crate) fn number_and_unit(s: &str) -> Result<(f64, &str), String> {
    let s = s.trim();
    let end = s
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .unwrap_or(s.len());
    // No unit of the language starts with `e`, so an `e` is an exponent.
    let (num, unit) = s.split_at(end);
    let v: f64 = num
        .parse()
        .map_err(|_| format!("`{s}` does not start with a number"))?;
    Ok((v, unit.trim()))
}

fn range(spec: &str) -> Result<Vec<String>, String> {
    let (bounds, count) = spec
        .split_once('/')
        .ok_or("a range needs a count: FROM..TO/COUNT")?;
    let (from, to) = bounds.split_once("..").ok_or("expected FROM..TO/COUNT")?;
    let count: usize = count
        .trim()
        .parse()
        .map_err(|_| format!("the count `{}` is not a whole number", count.trim()))?;
    if !(2..=MAX_POINTS).contains(&count) {
        return Err(format!(
            "a range takes 2 to {MAX_POINTS} values, not {count}"
        ));
    }
    let (a, unit) = number_and_unit(from)?;
    let (b, unit_b) = number_and_unit(to)?;
    if !unit_b.is_empty() && unit_b != unit {
        return Err(format!("`{from}` and `{to}` have different units"));
    }
    Ok((0..count)
        .map(|i| {
            let v = a + (b - a) * i as f64 / (count - 1) as f64;
            // Rounded to 9 decimals: 0.1 + 0.02·k prints as 0.14, not 0.14000000000000001.
            let v = (v * 1e9).round() / 1e9;
            format!("{v}{unit}")
        })
        .collect())
}

/// Every combination of the axes' values, the first axis varying slowest:
/// each a list of `(name, value)`.
pub fn variants(axes: &[Axis]) -> Vec<Vec<(String, String)>> {
    let mut out = vec![Vec::new()];
    for axis in axes {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                axis.values.iter().map(move |v| {
                    let mut next = prefix.clone();
                    next.push((axis.name.clone(), v.clone()));
                    next
                })
            })
            .collect();
    }
    out
}

/// `NAME=VALUE NAME=VALUE`: how a variant is shown.
pub fn label(set: &[(String, String)]) -> String {
    set.iter()
        .map(|(n, v)| format!("{n}={v}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `--shard I/N`: this machine's share of the variants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether variant `k` is this shard's (round robin, so that every
    /// shard gets a similar mix of the sweep).
    pub fn owns(self, k: usize) -> bool {
        k % self.count == self.index
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("`{s}`: expected I/N with 0 <= I < N, e.g. 0/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// Refuses a setting varied twice (`--vary kx=… --vary kx=…`): the second
/// would override the first and the rows be labelled with both.
pub fn refuse_repeated(axes: &[Axis]) -> Result<(), String> {
    for (i, a) in axes.iter().enumerate() {
        if axes[..i].iter().any(|b| b.name == a.name) {
            return Err(format!(
                "--vary {} is given twice: give all its values in one --vary",
                a.name
            ));
        }
    }
    Ok(())
}

/// One line of `gait sweep --json`: a variant and what its run gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepLine {
    /// The variant's index in the whole sweep (not the shard).
    pub index: usize,
    /// `NAME=VALUE ...`, in the order of the `--vary` options.
    pub label: String,
    pub set: BTreeMap<String, String>,
    pub walks: Vec<WalkMetrics>,
    /// Why the run stopped early (a fall is in `walks[].fell`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fault: Option<String>,
    /// Why the variant could not run at all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// With a plant: each walk as the plant lived it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<Vec<PlantWalk>>,
    /// Ctrl-C or SIGTERM stopped the variant mid-walk.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
    /// How many variants the whole sweep has (every shard's), so that
    /// `gait compare` can tell a shard that is missing (0: not said, an
    /// older line).
    #[serde(default)]
    pub variants: usize,
}

impl SweepLine {
    /// Variant `index` (of `variants`, with the settings `set`) and what its
    /// child run gave.
    pub fn of(index: usize, set: &[(String, String)], variants: usize, run: &Timed) -> SweepLine {
        let (walks, fault, error, plant, interrupted) = match &run.result {
            Ok(r) => (
                r.walks.clone(),
                r.fault.clone(),
                None,
                r.plant.clone(),
                r.interrupted,
            ),
            Err(e) => (Vec::new(), None, Some(e.clone()), None, false),
        };
        SweepLine {
            index,
            label: label(set),
            set: set.iter().cloned().collect(),
            walks,
            fault,
            error,
            plant,
            interrupted,
            variants,
        }
    }

    /// The plant's walks, named as [`SweepLine::labelled_walks`] names them.
    pub fn labelled_plant(&self) -> Vec<PlantWalk> {
        self.plant
            .iter()
            .flatten()
            .map(|w| PlantWalk {
                gait: format!("{} [{}]", w.gait, self.label),
                ..w.clone()
            })
            .collect()
    }

    /// The plant walked every walk of the program and none fell.
    pub fn plant_walked(&self) -> bool {
        self.error.is_none()
            && !self.interrupted
            && self
                .plant
                .as_ref()
                .is_some_and(|p| p.len() == self.walks.len() && p.iter().all(|w| !w.fell))
    }

    /// The walks, each gait named with the variant's settings, for tables
    /// and baselines: `tripod [kx=0.1 ky=0.05]`.
    pub fn labelled_walks(&self) -> Vec<WalkMetrics> {
        self.walks
            .iter()
            .map(|w| WalkMetrics {
                gait: format!("{} [{}]", w.gait, self.label),
                ..w.clone()
            })
            .collect()
    }
}

/// Reads the JSON lines of one or more `gait sweep --json` outputs (shards),
/// ordered by variant index.
pub fn read_lines(path: &Path, text: &str) -> Result<Vec<SweepLine>, String> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, l)| {
            serde_json::from_str(l).map_err(|e| {
                format!(
                    "{}:{}: not a line of `gait sweep --json`: {e}",
                    path.display(),
                    n + 1
                )
            })
        })
        .collect()
}

/// The lines of several sweep outputs (shards) as one sweep, in index
/// order. A file with no line, or a variant in two lines (a shard given
/// twice), is refused; variants the sweep has and no file holds (a shard not
/// given) are named in the second value, to warn of.
pub fn merge(
    shards: Vec<(std::path::PathBuf, Vec<SweepLine>)>,
) -> Result<(Vec<SweepLine>, Option<String>), String> {
    let mut seen: BTreeMap<usize, std::path::PathBuf> = BTreeMap::new();
    let mut all = Vec::new();
    let mut total = 0;
    for (path, lines) in shards {
        if lines.is_empty() {
            return Err(format!(
                "{}: no line of `gait sweep --json` in it (an empty shard?)",
                path.display()
            ));
        }
        for l in lines {
            if let Some(first) = seen.insert(l.index, path.clone()) {
                return Err(format!(
                    "{}: variant {} ({}) is also in {}: a shard given twice?",
                    path.display(),
                    l.index,
                    l.label,
                    first.display()
                ));
            }
            total = total.max(l.variants);
            all.push(l);
        }
    }
    all.sort_by_key(|l| l.index);
    let missing: Vec<usize> = (0..total).filter(|k| !seen.contains_key(k)).collect();
    let note = (!missing.is_empty()).then(|| {
        let shown: Vec<String> = missing.iter().take(10).map(usize::to_string).collect();
        format!(
            "the sweep has {total} variants and {} of them are in no file given ({}{}): a shard missing?",
            missing.len(),
            shown.join(", "),
            if missing.len() > 10 { ", …" } else { "" }
        )
    });
    Ok((all, note))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(s: &str) -> Result<Vec<String>, String> {
        s.parse::<Axis>().map(|a| a.values)
    }

    #[test]
    fn lists_and_ranges() {
        assert_eq!(axis("kx=0.02, 0.05,0.1").unwrap(), ["0.02", "0.05", "0.1"]);
        assert_eq!(
            axis("kx=0.01..0.05/5").unwrap(),
            ["0.01", "0.02", "0.03", "0.04", "0.05"]
        );
        assert_eq!(
            axis("stride=20mm..40mm/3").unwrap(),
            ["20mm", "30mm", "40mm"]
        );
        assert_eq!(axis("stride=2cm..4/2").unwrap(), ["2cm", "4cm"]);
        assert_eq!(
            axis("heading=-90deg..90deg/3").unwrap(),
            ["-90deg", "0deg", "90deg"]
        );
        assert_eq!(
            axis("cfm=1e-5..3e-5/3").unwrap(),
            ["0.00001", "0.00002", "0.00003"]
        );
    }

    #[test]
    fn bad_specs_say_what_is_wrong() {
        let err = |s: &str| s.parse::<Axis>().unwrap_err();
        assert!(err("kx").contains("expected NAME=V1,V2"));
        assert!(err("=1,2").contains("no setting name"));
        assert!(err("kx=1,,2").contains("empty value"));
        assert!(err("kx=0..1").contains("needs a count"));
        assert!(err("kx=0..1/1").contains("2 to 10000 values, not 1"));
        assert!(err("kx=0..1/x").contains("`x` is not a whole number"));
        assert!(err("stride=20mm..4cm/3").contains("different units"));
        assert!(err("kx=a..b/3").contains("`a` does not start with a number"));
    }

    #[test]
    fn variants_are_the_product_first_axis_slowest() {
        let axes: Vec<Axis> = ["kx=1,2", "ky=a,b,c"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        let v = variants(&axes);
        assert_eq!(v.len(), 6);
        assert_eq!(label(&v[0]), "kx=1 ky=a");
        assert_eq!(label(&v[2]), "kx=1 ky=c");
        assert_eq!(label(&v[3]), "kx=2 ky=a");
    }

    #[test]
    fn shards_split_the_variants_without_overlap() {
        let shards: Vec<Shard> = ["0/3", "1/3", "2/3"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        for k in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.owns(k)).count(), 1);
        }
        for bad in ["3/3", "0/0", "1", "a/2", "-1/2"] {
            assert!(
                bad.parse::<Shard>().unwrap_err().contains("expected I/N"),
                "{bad}"
            );
        }
    }
}
