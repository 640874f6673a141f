//! `gait sweep`: one gait file run over every combination of some settings'
//! values (`--vary kx=0.02,0.05,0.1`, `--vary stride=20mm..40mm/5`), one
//! child process per variant, in parallel. `--shard I/N` runs only the
//! variants whose index k has k mod N = I, so that N machines (Slurm array
//! jobs, Kubernetes indexed Jobs) split a sweep without talking to each
//! other; their JSON lines are merged by `gait compare`, which refuses
//! lines of another sweep (each line carries the sweep's fingerprint) and,
//! by name, a shard missing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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

    /// `I/N` as `--shard` takes it; `None` for the whole sweep.
    pub fn label(self) -> Option<String> {
        (self != Shard::ALL).then(|| format!("{}/{}", self.index, self.count))
    }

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
    /// The sweep's fingerprint ([`fingerprint`]), the same in every shard
    /// of one sweep: `gait compare` refuses to merge lines of two sweeps
    /// (empty: an older line, not checked).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub sweep: String,
    /// The `--shard I/N` that ran it (none for a whole sweep).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
}

/// The sweep's fingerprint: 16 hex digits of FNV-1a over what decides its
/// results (the gait file's text, the robot's and the world's, the
/// variants, the `--set`s, `--imu`), each part with its length so that no
/// two lists of parts run together.
pub fn fingerprint(parts: &[&[u8]]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for p in parts {
        eat(&(p.len() as u64).to_le_bytes());
        eat(p);
    }
    format!("{h:016x}")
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
            sweep: String::new(),
            shard: None,
        }
    }

    /// The line, marked as of sweep `id` and run by `shard`.
    pub fn in_sweep(self, id: &str, shard: Shard) -> SweepLine {
        SweepLine {
            sweep: id.to_string(),
            shard: shard.label(),
            ..self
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
/// order. Refused: a file with no line, a variant in two lines (a shard
/// given twice), lines of two sweeps (their fingerprints, their counts of
/// variants or their `--shard` counts differ), and, unless `partial`,
/// variants of the sweep that no file holds, named by shard (a shard
/// missing, or cut short). With `partial` those are the second value, to
/// warn of.
pub fn merge(
    shards: Vec<(PathBuf, Vec<SweepLine>)>,
    partial: bool,
) -> Result<(Vec<SweepLine>, Option<String>), String> {
    let mut seen: BTreeMap<usize, PathBuf> = BTreeMap::new();
    let mut all = Vec::new();
    // The first file's sweep, variant count and shard count, to hold the
    // others to.
    let mut first: Option<(PathBuf, String, usize, usize)> = None;
    for (path, lines) in shards {
        if lines.is_empty() {
            return Err(format!(
                "{}: no line of `gait sweep --json` in it (an empty shard?)",
                path.display()
            ));
        }
        for l in lines {
            let count = shard_count(&l).map_err(|e| format!("{}: {e}", path.display()))?;
            match &first {
                None => first = Some((path.clone(), l.sweep.clone(), l.variants, count)),
                Some((p, id, variants, n)) => {
                    let other = |what: String| {
                        format!(
                            "{} is of another sweep than {} ({what}): merge the shards of one sweep",
                            path.display(),
                            p.display()
                        )
                    };
                    if !id.is_empty() && !l.sweep.is_empty() && *id != l.sweep {
                        return Err(other(format!(
                            "fingerprint {} against {id}: the gait file, --vary, --set, robot, \
                             world or --imu differ",
                            l.sweep
                        )));
                    }
                    if *variants != l.variants {
                        return Err(other(format!("{} variants against {variants}", l.variants)));
                    }
                    if *n != count {
                        return Err(other(format!("split in {count} shards against {n}")));
                    }
                }
            }
            if let Some(earlier) = seen.insert(l.index, path.clone()) {
                return Err(format!(
                    "{}: variant {} ({}) is also in {}: a shard given twice?",
                    path.display(),
                    l.index,
                    l.label,
                    earlier.display()
                ));
            }
            all.push(l);
        }
    }
    all.sort_by_key(|l| l.index);
    let (total, count) = first.map_or((0, 1), |(_, _, v, n)| (v, n));
    let missing = missing_shards(total, count, &seen);
    match missing {
        Some(m) if !partial => Err(format!(
            "{m}: give every shard's output (or --partial to merge what there is)"
        )),
        m => Ok((all, m)),
    }
}

/// A line's `--shard` count: 1 for a whole sweep's line.
fn shard_count(l: &SweepLine) -> Result<usize, String> {
    match &l.shard {
        None => Ok(1),
        Some(s) => s
            .parse::<Shard>()
            .map(|s| s.count)
            .map_err(|e| format!("variant {}: shard {e}", l.index)),
    }
}

/// What of the sweep (`total` variants, split in `count` shards) no file
/// holds, by shard: `shard 1/4 (variants 1, 5, 9) is in no file given`, or
/// `shard 2/4 lacks variants 6 of 2, 6, 10`.
fn missing_shards(total: usize, count: usize, seen: &BTreeMap<usize, PathBuf>) -> Option<String> {
    let list = |v: &[usize]| {
        let shown: Vec<String> = v.iter().take(10).map(usize::to_string).collect();
        format!(
            "{}{}",
            shown.join(", "),
            if v.len() > 10 { ", …" } else { "" }
        )
    };
    let mut says = Vec::new();
    for i in 0..count {
        let own: Vec<usize> = (i..total).step_by(count).collect();
        let lacking: Vec<usize> = own
            .iter()
            .copied()
            .filter(|k| !seen.contains_key(k))
            .collect();
        if lacking.is_empty() {
            continue;
        }
        let name = if count == 1 {
            "the sweep".to_string()
        } else {
            format!("shard {i}/{count}")
        };
        let variants =
            |v: &[usize]| format!("variant{} {}", if v.len() == 1 { "" } else { "s" }, list(v));
        says.push(if lacking.len() == own.len() && count > 1 {
            format!("{name} ({}) is in no file given", variants(&own))
        } else {
            format!(
                "{name} lacks {} of its {} variants ({}): cut short?",
                lacking.len(),
                own.len(),
                list(&lacking)
            )
        });
    }
    (!says.is_empty()).then(|| {
        let shown = says.len().min(5);
        let more = if says.len() > shown {
            format!(", and {} shards more", says.len() - shown)
        } else {
            String::new()
        };
        format!(
            "the sweep has {total} variants: {}{more}",
            says[..shown].join("; ")
        )
    })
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

    fn line(index: usize, variants: usize, sweep: &str, shard: Option<&str>) -> SweepLine {
        SweepLine {
            index,
            label: format!("kx={index}"),
            set: BTreeMap::new(),
            walks: Vec::new(),
            fault: None,
            error: None,
            plant: None,
            interrupted: false,
            variants,
            sweep: sweep.into(),
            shard: shard.map(Into::into),
        }
    }

    /// Shards 0/2 and 1/2 of a sweep of 5: variants 0, 2, 4 and 1, 3.
    fn shard(i: usize, sweep: &str, skip: &[usize]) -> (PathBuf, Vec<SweepLine>) {
        let label = format!("{i}/2");
        let lines = (i..5)
            .step_by(2)
            .filter(|k| !skip.contains(k))
            .map(|k| line(k, 5, sweep, Some(&label)))
            .collect();
        (PathBuf::from(format!("s{i}.jsonl")), lines)
    }

    #[test]
    fn shards_of_one_sweep_merge_in_index_order() {
        let (all, note) = merge(vec![shard(1, "ab", &[]), shard(0, "ab", &[])], false).unwrap();
        assert_eq!(
            all.iter().map(|l| l.index).collect::<Vec<_>>(),
            [0, 1, 2, 3, 4]
        );
        assert_eq!(note, None);
    }

    #[test]
    fn shards_of_another_sweep_or_split_another_way_are_refused() {
        let err = merge(vec![shard(0, "ab", &[]), shard(1, "cd", &[])], false).unwrap_err();
        assert!(
            err.starts_with(
                "s1.jsonl is of another sweep than s0.jsonl (fingerprint cd against ab"
            ),
            "{err}"
        );
        let mut other = shard(1, "ab", &[]);
        other.1[0].variants = 6;
        let err = merge(vec![shard(0, "ab", &[]), other], false).unwrap_err();
        assert!(err.contains("(6 variants against 5)"), "{err}");
        let thirds = (
            PathBuf::from("t.jsonl"),
            vec![line(1, 5, "ab", Some("1/3"))],
        );
        let err = merge(vec![shard(0, "ab", &[]), thirds], false).unwrap_err();
        assert!(err.contains("(split in 3 shards against 2)"), "{err}");
    }

    #[test]
    fn a_shard_missing_or_cut_short_is_named_and_refused_unless_partial() {
        let err = merge(vec![shard(0, "ab", &[])], false).unwrap_err();
        assert_eq!(
            err,
            "the sweep has 5 variants: shard 1/2 (variants 1, 3) is in no file given: give \
             every shard's output (or --partial to merge what there is)"
        );
        let (all, note) = merge(vec![shard(0, "ab", &[4]), shard(1, "ab", &[])], true).unwrap();
        assert_eq!(all.len(), 4);
        assert_eq!(
            note.as_deref(),
            Some("the sweep has 5 variants: shard 0/2 lacks 1 of its 3 variants (4): cut short?")
        );
        let whole = (PathBuf::from("w.jsonl"), vec![line(0, 2, "ab", None)]);
        let err = merge(vec![whole], false).unwrap_err();
        assert!(
            err.starts_with("the sweep has 2 variants: the sweep lacks 1 of its 2 variants (1)"),
            "{err}"
        );
    }
}
