//! `gait converge`: a convergence study of the physics settings. Every
//! shipped metric of a gait program, run over a grid of physics steps × solver
//! iterations, against a reference run at the smallest step under ODE's
//! exact stepper (`dWorldStep`).

use serde::Serialize;

use crate::metrics::WalkMetrics;
use crate::run::{PlantWalk, PLANT_NUMERIC};

/// A solver of a cell: QuickStep with some iterations, or the exact stepper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    Quick(u32),
    Exact,
}

impl std::str::FromStr for Solver {
    type Err = String;
    fn from_str(s: &str) -> Result<Solver, String> {
        match s.trim() {
            "exact" => Ok(Solver::Exact),
            n => match n.parse::<u32>() {
                Ok(n) if (1..=1000).contains(&n) => Ok(Solver::Quick(n)),
                _ => Err(format!(
                    "`{n}` is neither a number of iterations (1 to 1000) nor `exact`"
                )),
            },
        }
    }
}

impl std::fmt::Display for Solver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Solver::Quick(n) => write!(f, "{n}"),
            Solver::Exact => f.write_str("exact"),
        }
    }
}

/// One cell of the grid: a physics step and a solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cell {
    pub dt_ms: f64,
    /// QuickStep iterations; `None`: the exact stepper.
    pub iterations: Option<u32>,
    /// The study's reference.
    pub reference: bool,
}

impl Cell {
    /// The `--set` overrides that make a run use this cell.
    pub fn overrides(&self) -> Vec<String> {
        let mut o = vec![format!("dt={}ms", self.dt_ms)];
        match self.iterations {
            Some(n) => {
                o.push("solver=quick".into());
                o.push(format!("iterations={n}"));
            }
            None => o.push("solver=exact".into()),
        }
        o
    }

    pub fn label(&self) -> String {
        match self.iterations {
            Some(n) => format!("{} ms, {n}", self.dt_ms),
            None => format!("{} ms, exact", self.dt_ms),
        }
    }
}

/// The reference (the exact stepper at `reference_dt_ms`) first, then every
/// dt × solver cell, largest step first (the reference is not run twice).
pub fn grid(dts_ms: &[f64], solvers: &[Solver], reference_dt_ms: f64) -> Vec<Cell> {
    let mut dts = dts_ms.to_vec();
    dts.sort_by(|a, b| b.total_cmp(a));
    dts.dedup();
    let reference = Cell {
        dt_ms: reference_dt_ms,
        iterations: None,
        reference: true,
    };
    let mut cells = vec![reference];
    for &dt_ms in &dts {
        for &s in solvers {
            let iterations = match s {
                Solver::Quick(n) => Some(n),
                Solver::Exact => None,
            };
            if iterations.is_none() && dt_ms == reference_dt_ms {
                continue;
            }
            cells.push(Cell {
                dt_ms,
                iterations,
                reference: false,
            });
        }
    }
    cells
}

/// The metrics the study compares, as (name, value of a walk).
/// A metric's name and how to read it off a walk.
pub type Metric = (&'static str, fn(&WalkMetrics) -> f64);

pub const METRICS: &[Metric] = &[
    ("mean_error_mm", |w| w.mean_error_mm),
    ("rms_error_mm", |w| w.rms_error_mm),
    ("area_mm_s", |w| w.area_mm_s),
    ("max_error_mm", |w| w.max_error_mm),
    ("velocity_mm_s", |w| w.velocity_mm_s),
    ("distance_mm", |w| w.distance_mm),
    ("min_stability_margin_mm", |w| w.min_stability_margin_mm),
    ("energy_j", |w| w.energy_j),
    ("electrical_energy_j", |w| w.electrical_energy_j),
];

/// One walk of one cell beside the same walk of the reference.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub gait: String,
    pub file: String,
    pub cell: Cell,
    pub fell: bool,
    /// The metrics' names, in the order of `values` and `diff_pct`.
    pub metrics: Vec<&'static str>,
    /// Each metric's value.
    pub values: Vec<f64>,
    /// Each metric's difference from the reference, percent of the
    /// reference's magnitude (`None` when the reference is zero or fell).
    pub diff_pct: Vec<Option<f64>>,
    pub contact_changes: u32,
    pub swings: u32,
    /// Wall time of the whole run (a process, start to exit), s.
    pub wall_s: f64,
    /// Simulated time of the run over its wall time.
    pub real_time_factor: f64,
}

impl Row {
    /// The largest difference from the reference among `names`, percent;
    /// `None` if one of them cannot be compared.
    pub fn worst(&self, names: &[&str]) -> Option<f64> {
        let mut worst: f64 = 0.0;
        for (i, (name, _)) in METRICS.iter().enumerate() {
            if names.contains(name) {
                worst = worst.max(self.diff_pct[i]?.abs());
            }
        }
        Some(worst)
    }
}

/// Percent difference of `v` from `reference`.
pub fn diff_pct(v: f64, reference: f64) -> Option<f64> {
    (reference != 0.0 && v.is_finite()).then(|| (v - reference) / reference.abs() * 100.0)
}

/// Pairs each walk of a cell's run with the reference walk of the same gait
/// and file (walk order within a run is the program's).
pub fn rows(
    cell: Cell,
    walks: &[WalkMetrics],
    reference: &[WalkMetrics],
    wall_s: f64,
    sim_time_s: f64,
) -> Vec<Row> {
    walks
        .iter()
        .enumerate()
        .map(|(k, w)| {
            let r = reference
                .get(k)
                .filter(|r| r.gait == w.gait && r.file == w.file && !r.fell);
            let values: Vec<f64> = METRICS.iter().map(|(_, f)| f(w)).collect();
            let diff = METRICS
                .iter()
                .map(|(_, f)| r.and_then(|r| diff_pct(f(w), f(r))))
                .collect();
            Row {
                gait: w.gait.clone(),
                file: w.file.clone(),
                cell,
                fell: w.fell,
                metrics: METRICS.iter().map(|(n, _)| *n).collect(),
                values,
                diff_pct: diff,
                contact_changes: w.contact_changes,
                swings: w.swings,
                wall_s,
                real_time_factor: if wall_s > 0.0 {
                    sim_time_s / wall_s
                } else {
                    0.0
                },
            }
        })
        .collect()
}

/// Each (gait, file) once, in the order of first appearance.
fn walks_of<'a>(rows: impl Iterator<Item = (&'a str, &'a str)>) -> Vec<(&'a str, &'a str)> {
    let mut walks = Vec::new();
    for w in rows {
        if !walks.contains(&w) {
            walks.push(w);
        }
    }
    walks
}

/// A row's cell label and its values, each with its difference from the
/// reference (`fell` written instead for a walk that fell).
fn cells(cell: Cell, fell: bool, values: &[f64], diff: &[Option<f64>], fell_row: &str) -> String {
    let mut out = format!("| {} ", cell.label());
    if fell {
        out += fell_row;
        return out;
    }
    for (v, d) in values.iter().zip(diff) {
        out += &match d {
            Some(d) if !cell.reference => format!("| {v:.2} ({d:+.1} %) "),
            _ => format!("| {v:.2} "),
        };
    }
    out
}

/// One walk of one cell as the plant lived it, beside the reference's.
#[derive(Debug, Clone, Serialize)]
pub struct PlantRow {
    /// Always true: tells a plant row from a model row in the JSON lines.
    pub plant: bool,
    pub gait: String,
    pub file: String,
    pub cell: Cell,
    pub fell: bool,
    /// [`PLANT_NUMERIC`]'s names, in the order of `values` and `diff_pct`.
    pub metrics: &'static [&'static str],
    pub values: Vec<f64>,
    pub diff_pct: Vec<Option<f64>>,
}

/// The plant's walks of a cell's run, each beside the reference run's walk
/// of the same place in the program. `file` names the program (the plant's
/// walks do not carry it).
pub fn plant_rows(
    cell: Cell,
    file: &str,
    walks: &[PlantWalk],
    reference: &[PlantWalk],
) -> Vec<PlantRow> {
    walks
        .iter()
        .enumerate()
        .map(|(k, w)| {
            let r = reference.get(k).filter(|r| r.gait == w.gait && !r.fell);
            let value = |w: &PlantWalk, n: &str| w.number(n).unwrap_or(f64::NAN);
            PlantRow {
                plant: true,
                gait: w.gait.clone(),
                file: file.to_string(),
                cell,
                fell: w.fell,
                metrics: PLANT_NUMERIC,
                values: PLANT_NUMERIC.iter().map(|n| value(w, n)).collect(),
                diff_pct: PLANT_NUMERIC
                    .iter()
                    .map(|n| r.and_then(|r| diff_pct(value(w, n), value(r, n))))
                    .collect(),
            }
        })
        .collect()
}

/// A Markdown table per plant walk, as [`markdown`]'s for the model.
pub fn plant_markdown(rows: &[PlantRow]) -> String {
    let mut out = String::new();
    for (gait, file) in walks_of(rows.iter().map(|r| (r.gait.as_str(), r.file.as_str()))) {
        out += &format!(
            "\nthe plant's `{gait}` ({file}); differences from the first row, the reference\n\n"
        );
        out += "| dt, iterations | mean mm | RMS mm | max mm | margin mm | distance mm | max tilt deg |\n";
        out += "|---|---|---|---|---|---|---|\n";
        for r in rows.iter().filter(|r| r.gait == gait && r.file == file) {
            out += &cells(r.cell, r.fell, &r.values, &r.diff_pct, "| fell | | | | | ");
            out += "|\n";
        }
    }
    out
}

/// A Markdown table per walk: each cell's metrics, each with its difference
/// from the reference.
pub fn markdown(rows: &[Row]) -> String {
    let mut out = String::new();
    for (gait, file) in walks_of(rows.iter().map(|r| (r.gait.as_str(), r.file.as_str()))) {
        out += &format!("\n`{gait}` ({file}); differences from the first row, the reference\n\n");
        out += "| dt, iterations | mean mm | RMS mm | area mm·s | max mm | velocity mm/s | distance mm | margin mm | energy J | electrical J | contact changes (swings×2) | wall s | RTF |\n";
        out += "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for r in rows.iter().filter(|r| r.gait == gait && r.file == file) {
            out += &cells(
                r.cell,
                r.fell,
                &r.values,
                &r.diff_pct,
                "| fell | | | | | | | | | ",
            );
            out += &format!(
                "| {} ({}) | {:.2} | {:.1} |\n",
                r.contact_changes,
                2 * r.swings,
                r.wall_s,
                r.real_time_factor
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_starts_with_the_exact_reference_and_runs_largest_steps_first() {
        let solvers = [Solver::Quick(10), Solver::Quick(20), Solver::Exact];
        let g = grid(&[0.5, 2.0, 1.0, 2.0, 0.125], &solvers, 0.125);
        assert_eq!(g[0].iterations, None);
        assert_eq!(g[0].dt_ms, 0.125);
        assert!(g[0].reference && !g[1].reference);
        let dts: Vec<f64> = g[1..].iter().map(|c| c.dt_ms).collect();
        // Three solvers at each step, but the exact one not again at the
        // reference's step.
        assert_eq!(
            dts,
            [2.0, 2.0, 2.0, 1.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.125, 0.125]
        );
        assert_eq!(g[3].iterations, None);
        assert_eq!(
            g[1].overrides(),
            ["dt=2ms", "solver=quick", "iterations=10"]
        );
        assert_eq!(g[0].overrides(), ["dt=0.125ms", "solver=exact"]);
    }

    #[test]
    fn solvers_parse_from_counts_and_exact_and_nothing_else() {
        assert_eq!("20".parse::<Solver>(), Ok(Solver::Quick(20)));
        assert_eq!("exact".parse::<Solver>(), Ok(Solver::Exact));
        assert!("0".parse::<Solver>().is_err());
        assert!("quick".parse::<Solver>().unwrap_err().contains("`quick`"));
    }

    #[test]
    fn differences_are_percent_of_the_reference_and_none_against_zero() {
        assert_eq!(diff_pct(10.2, 10.0).map(|d| (d * 1e6).round()), Some(2e6));
        assert_eq!(diff_pct(-9.0, -10.0).map(|d| d.round()), Some(10.0));
        assert_eq!(diff_pct(1.0, 0.0), None);
        assert_eq!(diff_pct(f64::NAN, 1.0), None);
    }
}
