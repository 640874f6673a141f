//! `gait optimize`: a gait's numbers tuned by CMA-ES (the `cmaes` crate) to
//! minimise one metric under constraints, over one or several worlds. This
//! module holds what is independent of the command line: the parameters and
//! how their values are written into a gait file's text, the objective and
//! its constraints, the score a variant gets, and the log's lines.
//!
//! Every variant is the original file's text with the parameters' values
//! put in (each quantised to a fixed number of decimals, so that the text
//! is the value), run as a child `gait run` as if it were the original file.
//! The file `--write` writes is one of those texts: running it gives the
//! metrics reported for it, bit for bit.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::lang::ast;
use crate::lang::diagnostic::did_you_mean;
use crate::lang::settings::{spec, Kind, SPECS};
use crate::lang::units::{self, Dim};
use crate::metrics::{WalkMetrics, NUMERIC};
use crate::run::{PlantWalk, PLANT_METRICS, PLANT_NUMERIC};

/// What a parameter changes in the file.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A number setting, wherever the main file writes it (at file level or
    /// in a gait); at file level if it writes it nowhere.
    Setting(String),
    /// The duration (`for`) of the `index`-th phase (from 1) of a gait of
    /// the main file: the gait named, or its only one.
    Phase { gait: Option<String>, index: usize },
}

/// One `--param NAME=LO..HI`.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub name: String,
    pub target: Target,
    /// Bounds in `unit`.
    pub lo: f64,
    pub hi: f64,
    /// The unit its values are written in (empty for a plain number), and
    /// the factor from it to SI.
    pub unit: String,
    pub factor: f64,
    /// Decimals its values are written with: a ten-thousandth of the range
    /// or finer.
    pub decimals: usize,
}

impl std::str::FromStr for Param {
    type Err = String;

    /// `stride=20mm..60mm`, `kx=0..0.15`, `phase2=0.2s..1s`,
    /// `tripod.phase2=0.2s..1s`.
    fn from_str(spec_text: &str) -> Result<Param, String> {
        let usage = "expected NAME=LO..HI, e.g. stride=20mm..60mm or kx=0..0.15";
        let (name, bounds) = spec_text
            .split_once('=')
            .ok_or_else(|| format!("`{spec_text}`: {usage}"))?;
        let name = name.trim();
        let (lo, hi) = bounds
            .split_once("..")
            .ok_or_else(|| format!("`{spec_text}`: {usage}"))?;
        let (target, dim) = target_of(name)?;
        let (lo, lo_unit) =
            crate::batch::sweep::number_and_unit(lo).map_err(|e| format!("`{spec_text}`: {e}"))?;
        let (hi, hi_unit) =
            crate::batch::sweep::number_and_unit(hi).map_err(|e| format!("`{spec_text}`: {e}"))?;
        let unit = if lo_unit.is_empty() { hi_unit } else { lo_unit };
        if !hi_unit.is_empty() && !lo_unit.is_empty() && hi_unit != lo_unit {
            return Err(format!(
                "`{spec_text}`: the bounds have different units, `{lo_unit}` and `{hi_unit}`"
            ));
        }
        let factor = unit_factor(name, dim, unit).map_err(|e| format!("`{spec_text}`: {e}"))?;
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(format!("`{spec_text}`: the bounds must be finite numbers"));
        }
        if lo >= hi {
            return Err(format!(
                "`{spec_text}`: the low bound must be below the high one ({} ≥ {})",
                crate::number::readable(lo),
                crate::number::readable(hi)
            ));
        }
        let step = (hi - lo) / 1e4;
        let decimals = (-step.log10()).ceil().clamp(0.0, 12.0) as usize;
        Ok(Param {
            name: name.to_string(),
            target,
            lo,
            hi,
            unit: unit.to_string(),
            factor,
            decimals,
        })
    }
}

/// What `name` changes, and its dimension.
fn target_of(name: &str) -> Result<(Target, Dim), String> {
    let (gait, last) = match name.rsplit_once('.') {
        Some((g, l)) => (Some(g), l),
        None => (None, name),
    };
    if let Some(n) = last.strip_prefix("phase") {
        let index: usize = n.parse().ok().filter(|&i| i >= 1).ok_or_else(|| {
            format!("`{name}`: a phase is numbered from 1, as phase1, phase2, ...")
        })?;
        let target = Target::Phase {
            gait: gait.map(str::to_string),
            index,
        };
        return Ok((target, Dim::Time));
    }
    if gait.is_some() {
        return Err(format!(
            "`{name}`: only a phase takes a gait's name (GAIT.phaseN); a setting is named alone"
        ));
    }
    match spec(name).map(|s| s.kind) {
        Some(Kind::Quantity(dim)) if name != "seed" => Ok((Target::Setting(name.to_string()), dim)),
        Some(_) => Err(format!(
            "`{name}` is not a number setting: a parameter is a setting with a quantity \
             (stride, transition, clearance, kx, ky, ...) or a phase's duration (phaseN)"
        )),
        None => {
            let numbers = SPECS
                .iter()
                .filter(|s| matches!(s.kind, Kind::Quantity(_)) && s.name != "seed")
                .map(|s| s.name);
            let hint = did_you_mean(name, numbers)
                .map_or(String::new(), |m| format!(" (did you mean `{m}`?)"));
            Err(format!("`{name}` is not a setting{hint}"))
        }
    }
}

/// The factor from `unit` to SI, checked against the parameter's dimension.
fn unit_factor(name: &str, dim: Dim, unit: &str) -> Result<f64, String> {
    match (dim, unit) {
        (Dim::Number, "") => Ok(1.0),
        (Dim::Number, u) => Err(format!(
            "`{name}` is a plain number, it takes no unit (`{u}`)"
        )),
        (d, "") => Err(format!(
            "`{name}` is {d}: its bounds need a unit, {}",
            d.units()
        )),
        (d, u) => match units::lookup(u) {
            Some((got, factor)) if got == d => Ok(factor),
            Some((got, _)) => Err(format!(
                "`{name}` is {d}, but `{u}` is {got}: use {}",
                d.units()
            )),
            None => Err(format!(
                "unknown unit `{u}`: `{name}` is {d}, use {}",
                d.units()
            )),
        },
    }
}

impl Param {
    /// The value at `u` (0 the low bound, 1 the high; clamped), quantised.
    pub fn value(&self, u: f64) -> f64 {
        let v = self.lo + (self.hi - self.lo) * u.clamp(0.0, 1.0);
        let scale = 10f64.powi(self.decimals as i32);
        ((v * scale).round() / scale).clamp(self.lo, self.hi)
    }

    /// Where `value` (in the parameter's unit) sits between the bounds.
    pub fn position(&self, value: f64) -> f64 {
        ((value - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0)
    }

    /// The value as the gait file writes it: `41.237 mm`, `0.03125`; from
    /// 1e6 on in exponent form, the shortest that reads back as the value
    /// (`2.5e6`, `1e300`, where `{:.0}` wrote 301 digits).
    pub fn text(&self, value: f64) -> String {
        let number = if value.abs() < 1e6 {
            format!("{value:.*}", self.decimals)
        } else {
            format!("{value:e}")
        };
        if self.unit.is_empty() {
            number
        } else {
            format!("{number} {}", self.unit)
        }
    }
}

/// The main file's text with each parameter's value (as written by
/// [`Param::text`]) put in; an error names what cannot be changed.
pub fn variant_text(
    text: &str,
    file: &ast::File,
    params: &[Param],
    values: &[String],
) -> Result<String, String> {
    let mut edits: Vec<Edit> = Vec::new();
    for (p, v) in params.iter().zip(values) {
        match &p.target {
            Target::Setting(name) => edits.extend(setting_edits(text, file, name, v)),
            Target::Phase { gait, index } => {
                edits.push(phase_edit(file, p, gait.as_deref(), *index, v)?);
            }
        }
    }
    edits.sort_by_key(|e| (e.0, e.1));
    if edits.windows(2).any(|w| w[0].1 > w[1].0) {
        return Err("two parameters change the same place of the file".into());
    }
    let mut out = text.to_string();
    for (start, end, new) in edits.into_iter().rev() {
        out.replace_range(start..end, &new);
    }
    Ok(out)
}

/// A change to a file's text: the bytes `start..end` replaced by the text.
type Edit = (usize, usize, String);

/// Every place that sets the setting `name` (at file level and in gaits),
/// given the value `v`; if none does, the setting put in at file level.
fn setting_edits(text: &str, file: &ast::File, name: &str, v: &str) -> Vec<Edit> {
    let mut settings: Vec<&ast::Setting> = Vec::new();
    for item in &file.items {
        match item {
            ast::Item::Setting(s) => settings.push(s),
            ast::Item::Gait(g) => settings.extend(g.items.iter().filter_map(|i| match i {
                ast::GaitItem::Setting(s) => Some(s),
                _ => None,
            })),
            _ => {}
        }
    }
    let edits: Vec<Edit> = settings
        .into_iter()
        .filter(|s| s.name.node == *name)
        .map(|s| (s.value.span.start, s.value.span.end, v.to_string()))
        .collect();
    if !edits.is_empty() {
        return edits;
    }
    // At file level, before the first statement, on its line (`;` ends a
    // statement): every line keeps its number, so diagnostics point where
    // the file has it.
    let at = file
        .items
        .iter()
        .map(item_start)
        .min()
        .unwrap_or(text.len());
    vec![(at, at, format!("{name} {v}; "))]
}

/// The phase `index` (from 1) of `gait` (the file's only gait when
/// `None`) given the duration `v`: its own replaced, or `for v` added.
fn phase_edit(
    file: &ast::File,
    p: &Param,
    gait: Option<&str>,
    index: usize,
    v: &str,
) -> Result<Edit, String> {
    let gaits: Vec<&ast::GaitDef> = file
        .items
        .iter()
        .filter_map(|i| match i {
            ast::Item::Gait(g) => Some(g),
            _ => None,
        })
        .collect();
    let g = match gait {
        Some(name) => gaits
            .iter()
            .find(|g| g.name.node == *name)
            .ok_or_else(|| format!("`{}`: the file defines no gait `{name}`", p.name))?,
        None if gaits.len() == 1 => &gaits[0],
        None => {
            return Err(format!(
                "`{}`: the file defines {} gaits: name one, as GAIT.{}",
                p.name,
                gaits.len(),
                p.name
            ))
        }
    };
    let phases: Vec<&ast::Phase> = g
        .items
        .iter()
        .filter_map(|i| match i {
            ast::GaitItem::Phase(ph) => Some(ph),
            _ => None,
        })
        .collect();
    let ph = phases.get(index - 1).ok_or_else(|| {
        format!(
            "`{}`: gait `{}` has {} phases",
            p.name,
            g.name.node,
            phases.len()
        )
    })?;
    Ok(match &ph.duration {
        Some(q) => (q.span.start, q.span.end, v.to_string()),
        None => {
            // After the legs (a phase's span runs on over its line's
            // comment), or after `recovery`.
            let end = match &ph.kind {
                ast::PhaseKind::Legs(legs) => legs.last().map_or(ph.span.end, |l| l.span.end),
                ast::PhaseKind::Recovery => ph.span.start + "recovery".len(),
            };
            (end, end, format!(" for {v}"))
        }
    })
}

fn item_start(item: &ast::Item) -> usize {
    match item {
        ast::Item::Use(u) => u.span.start,
        ast::Item::Gait(g) => g.span.start,
        ast::Item::Group(g) => g.span.start,
        ast::Item::Setting(s) => s.span.start,
        ast::Item::Walk(w) => w.span.start,
        ast::Item::Stand(s) => s.span.start,
        ast::Item::Repeat(r) => r.span.start,
        ast::Item::Pose(p) => p.span.start,
        ast::Item::StrayPhase(p) => p.span.start,
        ast::Item::StrayDuty(span) => span.start,
    }
}

/// `METRIC`: checked against the walk's numeric metrics, and the plant's
/// (`plant.NAME`, for plant worlds).
pub fn metric_name(name: &str) -> Result<&'static str, String> {
    let all = || NUMERIC.iter().chain(PLANT_METRICS).copied();
    all().find(|m| *m == name).ok_or_else(|| {
        let hint =
            did_you_mean(name, all()).map_or(String::new(), |m| format!(" (did you mean `{m}`?)"));
        format!(
            "`{name}` is not a metric{hint}: use one of {}, or with a plant world one of {}",
            NUMERIC.join(", "),
            PLANT_METRICS.join(", ")
        )
    })
}

/// Whether a metric is the plant's (`plant.NAME`).
pub fn is_plant_metric(name: &str) -> bool {
    PLANT_METRICS.contains(&name)
}

/// One `--subject-to "METRIC >= X"` (or `<=`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Constraint {
    pub metric: String,
    pub at_least: bool,
    pub bound: f64,
}

impl std::str::FromStr for Constraint {
    type Err = String;

    fn from_str(s: &str) -> Result<Constraint, String> {
        let (metric, at_least, bound) = if let Some((m, b)) = s.split_once(">=") {
            (m, true, b)
        } else if let Some((m, b)) = s.split_once("<=") {
            (m, false, b)
        } else {
            return Err(format!(
                "`{s}`: expected \"METRIC >= NUMBER\" or \"METRIC <= NUMBER\""
            ));
        };
        let metric = metric_name(metric.trim())?.to_string();
        let bound: f64 = bound
            .trim()
            .parse()
            .ok()
            .filter(|b: &f64| b.is_finite())
            .ok_or_else(|| format!("`{s}`: `{}` is not a number", bound.trim()))?;
        Ok(Constraint {
            metric,
            at_least,
            bound,
        })
    }
}

impl std::fmt::Display for Constraint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let op = if self.at_least { ">=" } else { "<=" };
        write!(f, "{} {op} {}", self.metric, self.bound)
    }
}

impl Constraint {
    /// How far `value` breaks the constraint, relative to the bound (0: kept).
    pub fn violation(&self, value: f64) -> f64 {
        let short = if self.at_least {
            self.bound - value
        } else {
            value - self.bound
        };
        if value.is_nan() {
            return 1.0;
        }
        short.max(0.0) / self.bound.abs().max(1.0)
    }
}

/// `--aggregate`: how the worlds' objectives make one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Aggregate {
    /// Their mean.
    Mean,
    /// The worst (largest).
    Max,
}

/// What one variant did in one world: the mean of each numeric metric over
/// the file's walks, whether a walk fell, or why it did not run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldRun {
    pub world: Option<String>,
    pub metrics: BTreeMap<String, f64>,
    pub fell: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl WorldRun {
    pub fn of(world: Option<String>, result: &crate::batch::child::RunResult) -> WorldRun {
        match result {
            Ok(r) if !r.walks.is_empty() => {
                let fell = r.walks.iter().any(|w| w.fell) || r.plant_fell();
                let mut metrics = mean_metrics(&r.walks);
                if let Some(p) = r.plant.as_deref().filter(|p| !p.is_empty()) {
                    metrics.extend(mean_plant_metrics(p));
                }
                WorldRun {
                    world,
                    metrics,
                    fell,
                    error: r.fault.clone().filter(|_| !fell),
                }
            }
            Ok(r) => WorldRun {
                world,
                metrics: BTreeMap::new(),
                fell: r.plant_fell(),
                error: Some(
                    r.fault
                        .clone()
                        .unwrap_or_else(|| "it walked nothing".into()),
                ),
            },
            Err(e) => WorldRun {
                world,
                metrics: BTreeMap::new(),
                fell: false,
                error: Some(e.clone()),
            },
        }
    }
}

/// The plant's measures, each the mean over its walks, as `plant.NAME`.
fn mean_plant_metrics(walks: &[PlantWalk]) -> BTreeMap<String, f64> {
    PLANT_NUMERIC
        .iter()
        .zip(PLANT_METRICS)
        .map(|(n, name)| {
            let sum: f64 = walks.iter().filter_map(|w| w.number(n)).sum();
            (name.to_string(), sum / walks.len() as f64)
        })
        .collect()
}

fn mean_metrics(walks: &[WalkMetrics]) -> BTreeMap<String, f64> {
    NUMERIC
        .iter()
        .map(|m| {
            let sum: f64 = walks.iter().filter_map(|w| w.number(m)).sum();
            (m.to_string(), sum / walks.len() as f64)
        })
        .collect()
}

/// The score of a variant: what CMA-ES minimises.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// The objective over the worlds (mean or max), NaN when a run failed.
    pub objective: f64,
    /// Every world walked, none fell, every constraint held in every world.
    pub feasible: bool,
    /// The value ranked: the objective when feasible, else
    /// [`INFEASIBLE`] × (1 + the constraints' summed relative violation),
    /// twice that for a fall or a run that failed: any feasible variant
    /// ranks before any infeasible one, and the less infeasible first.
    pub ranked: f64,
}

/// The rank of an infeasible variant starts here: above any metric.
pub const INFEASIBLE: f64 = 1e9;

pub fn score(
    runs: &[WorldRun],
    minimize: &str,
    constraints: &[Constraint],
    aggregate: Aggregate,
) -> Score {
    let values: Vec<f64> = runs
        .iter()
        .map(|r| r.metrics.get(minimize).copied().unwrap_or(f64::NAN))
        .collect();
    let objective = match aggregate {
        Aggregate::Mean => values.iter().sum::<f64>() / values.len().max(1) as f64,
        Aggregate::Max => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    };
    let failed = runs
        .iter()
        .any(|r| r.fell || r.error.is_some() || r.metrics.is_empty());
    let violation: f64 = runs
        .iter()
        .flat_map(|r| {
            constraints
                .iter()
                .map(|c| c.violation(r.metrics.get(&c.metric).copied().unwrap_or(f64::NAN)))
        })
        .sum();
    let feasible = !failed && violation == 0.0 && objective.is_finite();
    let ranked = if feasible {
        objective
    } else if failed || !objective.is_finite() {
        2.0 * INFEASIBLE * (1.0 + violation)
    } else {
        INFEASIBLE * (1.0 + violation)
    };
    Score {
        objective,
        feasible,
        ranked,
    }
}

/// The log's first line: what the run was, so that `--resume` can refuse a
/// log of another.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub file: String,
    pub params: Vec<String>,
    pub minimize: String,
    pub subject_to: Vec<String>,
    pub worlds: Vec<String>,
    pub aggregate: Aggregate,
    pub seed: u64,
    pub robot: Option<String>,
}

/// One evaluated variant, one line of the log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// The CMA-ES generation it belongs to (from 1).
    pub generation: usize,
    /// Each parameter's value as the file writes it, by name.
    pub values: BTreeMap<String, String>,
    pub runs: Vec<WorldRun>,
    pub score: Score,
}

/// A log line: the header first, then evaluations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogLine {
    Optimize(Header),
    Eval(Evaluation),
}

/// The key a variant is known by in a log: its values, in the parameters' order.
pub fn key(params: &[Param], values: &BTreeMap<String, String>) -> String {
    params
        .iter()
        .map(|p| values.get(&p.name).map_or("", String::as_str))
        .collect::<Vec<_>>()
        .join("\u{1f}")
}

/// Reads a log: its header and evaluations; an error names the line.
pub fn read_log(text: &str) -> Result<(Header, Vec<Evaluation>), String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let header = match lines
        .next()
        .map(|(i, l)| (i, serde_json::from_str::<LogLine>(l)))
    {
        Some((_, Ok(LogLine::Optimize(h)))) => h,
        Some((i, _)) => {
            return Err(format!(
                "line {}: not the header of a `gait optimize` log",
                i + 1
            ))
        }
        None => return Err("empty: not a `gait optimize` log".into()),
    };
    let mut evals = Vec::new();
    for (i, l) in lines {
        match serde_json::from_str::<LogLine>(l) {
            Ok(LogLine::Eval(e)) => evals.push(e),
            // A line cut short by a kill is where the log ends.
            Err(_) if i + 1 == text.lines().count() => break,
            _ => return Err(format!("line {}: not an evaluation of the log", i + 1)),
        }
    }
    Ok((header, evals))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::span::FileId;

    fn param(s: &str) -> Param {
        s.parse().unwrap()
    }

    #[test]
    fn params_parse_and_bad_ones_say_what_is_wrong() {
        let p = param("stride=20mm..60mm");
        assert_eq!(
            (p.lo, p.hi, p.unit.as_str(), p.factor),
            (20.0, 60.0, "mm", 1e-3)
        );
        // A ten-thousandth of 40 mm is 0.004 mm: three decimals.
        assert_eq!(p.decimals, 3);
        assert_eq!(p.text(p.value(0.123456)), "24.938 mm");
        let k = param("kx=0..0.15");
        assert_eq!((k.unit.as_str(), k.decimals), ("", 5));
        // Bug 23: from 1e6 on, exponent form, not hundreds of digits.
        let huge = param("kx=0..1e300");
        assert_eq!(huge.text(huge.value(1.0)), "1e300");
        let c = param("contact_stiffness=1e6..4e6");
        assert_eq!(c.text(2.5e6), "2.5e6");
        assert_eq!(c.text(c.value(0.5)).parse::<f64>(), Ok(c.value(0.5)));
        assert_eq!(k.text(k.value(2.0)), "0.15000", "clamped to the bound");
        assert_eq!(
            param("tripod.phase2=0.2s..1s").target,
            Target::Phase {
                gait: Some("tripod".into()),
                index: 2
            }
        );
        let err = |s: &str| s.parse::<Param>().unwrap_err();
        assert!(
            err("strid=20mm..60mm").contains("did you mean `stride`"),
            "{}",
            err("strid=20mm..60mm")
        );
        assert!(err("stride=60mm..20mm").contains("must be below"));
        assert!(err("stride=20mm..20mm").contains("must be below"));
        assert!(err("stride=20..60").contains("need a unit"));
        assert!(
            err("stride=0.2s..1s").contains("`s` is a time"),
            "{}",
            err("stride=0.2s..1s")
        );
        assert!(err("kx=0mm..1mm").contains("takes no unit"));
        assert!(err("stride=20mm..6cm").contains("different units"));
        assert!(err("balance=0..1").contains("not a number setting"));
        assert!(err("phase0=1s..2s").contains("numbered from 1"));
        assert!(err("stride").contains("expected NAME=LO..HI"));
    }

    /// Every number setting a parameter may name has a value to start from
    /// (a setting added to the table and not to `Settings::number` fails here).
    #[test]
    fn every_number_setting_can_be_read_back() {
        let s = crate::lang::Settings::default();
        for spec in SPECS.iter().filter(|s| matches!(s.kind, Kind::Quantity(_))) {
            if matches!(spec.name, "kp" | "body_height") {
                assert_eq!(s.number(spec.name), None, "defaults to the robot file's");
                continue;
            }
            assert!(s.number(spec.name).is_some(), "{}", spec.name);
            assert!(
                spec.name == "seed" || target_of(spec.name).is_ok(),
                "{} is a parameter",
                spec.name
            );
        }
    }

    fn ast_of(text: &str) -> ast::File {
        crate::lang::parse::parse(FileId(0), text).unwrap()
    }

    #[test]
    fn variants_put_each_value_where_the_file_writes_it() {
        let text = "# head\ngait g {\n    stride 30 mm   # per cycle\n    phase 1-5-3 for 1 s\n    phase 1n-5n-3n   # down\n}\nwalk g 5 cycles\n";
        let file = ast_of(text);
        let params = [
            param("stride=20mm..60mm"),
            param("phase1=0.2s..2s"),
            param("phase2=0.2s..2s"),
            param("kx=0..0.15"),
        ];
        let values: Vec<String> = ["41.237 mm", "0.750 s", "0.300 s", "0.03125"]
            .map(String::from)
            .to_vec();
        let out = variant_text(text, &file, &params, &values).unwrap();
        assert_eq!(
            out,
            "# head\nkx 0.03125; gait g {\n    stride 41.237 mm   # per cycle\n    phase 1-5-3 for 0.750 s\n    phase 1n-5n-3n for 0.300 s   # down\n}\nwalk g 5 cycles\n"
        );
        let e = variant_text(text, &file, &[param("phase3=0.2s..2s")], &values[..1]).unwrap_err();
        assert!(e.contains("gait `g` has 2 phases"), "{e}");
        let e = variant_text(text, &file, &[param("h.phase1=0.2s..2s")], &values[..1]).unwrap_err();
        assert!(e.contains("no gait `h`"), "{e}");
    }

    fn run(metrics: &[(&str, f64)], fell: bool) -> WorldRun {
        WorldRun {
            world: None,
            metrics: metrics.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
            fell,
            error: None,
        }
    }

    #[test]
    fn scores_rank_every_feasible_variant_before_any_infeasible_one() {
        let c: Vec<Constraint> = vec!["velocity_mm_s >= 10".parse().unwrap()];
        // One world's walk of this cost of transport and velocity.
        let one = |cot: f64, vel: f64, fell: bool| {
            let r = run(&[("cost_of_transport", cot), ("velocity_mm_s", vel)], fell);
            score(&[r], "cost_of_transport", &c, Aggregate::Mean)
        };
        let ok = one(15.0, 10.5, false);
        assert!(ok.feasible && ok.ranked == 15.0);
        let slow = one(5.0, 9.0, false);
        let slower = one(5.0, 5.0, false);
        let fell = one(1.0, 20.0, true);
        assert!(
            !slow.feasible
                && ok.ranked < slow.ranked
                && slow.ranked < slower.ranked
                && slower.ranked < fell.ranked
        );
        // Two worlds: their mean, or the worse.
        let two = [
            run(
                &[("cost_of_transport", 10.0), ("velocity_mm_s", 11.0)],
                false,
            ),
            run(
                &[("cost_of_transport", 20.0), ("velocity_mm_s", 11.0)],
                false,
            ),
        ];
        assert_eq!(
            score(&two, "cost_of_transport", &c, Aggregate::Mean).objective,
            15.0
        );
        assert_eq!(
            score(&two, "cost_of_transport", &c, Aggregate::Max).objective,
            20.0
        );
        assert!("speed >= 3"
            .parse::<Constraint>()
            .unwrap_err()
            .contains("not a metric"));
        assert!("velocity_mm_s > 3"
            .parse::<Constraint>()
            .unwrap_err()
            .contains("expected"));
        assert!("velocity_mm_s >= fast"
            .parse::<Constraint>()
            .unwrap_err()
            .contains("not a number"));
    }
}
