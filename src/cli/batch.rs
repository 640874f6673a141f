//! `gait sweep` and `gait compare`: many runs, one table.

use std::path::{Path, PathBuf};

use super::{plural, print};
use crate::error::exit;
use crate::files::{write_atomic, Overwrite};
use crate::{compare, errln, lang, report, Error};

/// Writes an output file through a temporary file and a rename, so a failed
/// write leaves any older file whole.
pub(super) fn write_output(path: &Path, overwrite: Overwrite, bytes: &[u8]) -> Result<(), Error> {
    write_atomic(path, overwrite, |w| w.write_all(bytes)).map_err(|e| Error::file(path, e))
}

/// `gait sweep`: check every variant of this shard, run them, print a table
/// (or JSON lines).
pub(super) struct SweepArgs {
    pub(super) shard: crate::sweep::Shard,
    pub(super) world: Option<PathBuf>,
    pub(super) jobs: Option<usize>,
    pub(super) sort: Option<crate::compare::SortKey>,
    pub(super) json: bool,
}

pub(super) fn sweep(
    file: &Path,
    axes: &[crate::sweep::Axis],
    set: &[String],
    robot: Option<PathBuf>,
    args: SweepArgs,
) -> Result<(), Error> {
    let SweepArgs {
        world,
        shard,
        jobs,
        sort,
        json,
    } = args;
    if jobs == Some(0) {
        return Err(Error::Usage("--jobs must be 1 or more".into()));
    }
    let all = crate::sweep::variants(axes);
    let mine: Vec<usize> = (0..all.len()).filter(|&k| shard.owns(k)).collect();
    let overrides = |k: usize| -> Vec<String> {
        let mut o = set.to_vec();
        o.extend(all[k].iter().map(|(n, v)| format!("{n}={v}")));
        o
    };
    super::load_batch_world(world.as_deref(), "sweep")?;
    check_variants(file, robot.as_ref(), &mine, &all, &overrides)?;
    let exe = std::env::current_exe().map_err(|error| Error::Io {
        path: PathBuf::from("<gait binary>"),
        error,
    })?;
    let list: Vec<compare::Job> = mine
        .iter()
        .map(|&k| compare::Job {
            file: file.to_path_buf(),
            overrides: overrides(k),
        })
        .collect();
    let parallel =
        jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let common = compare::child_args(robot.as_deref(), world.as_deref());
    let results = compare::run_jobs(&exe, &list, &common, parallel);
    let mut lines = Vec::new();
    for (&k, result) in mine.iter().zip(results) {
        let (walks, fault, error) = match result {
            Ok((walks, fault)) => (walks, fault, None),
            Err(e) => (Vec::new(), None, Some(e)),
        };
        lines.push(crate::sweep::SweepLine {
            index: k,
            label: crate::sweep::label(&all[k]),
            set: all[k].iter().cloned().collect(),
            walks,
            fault,
            error,
        });
    }
    let mut text = String::new();
    if json {
        for l in &lines {
            text += &(serde_json::to_string(l).expect("sweep lines serialise") + "\n");
        }
    } else {
        let mut walks: Vec<_> = lines.iter().flat_map(|l| l.labelled_walks()).collect();
        if let Some(key) = &sort {
            key.sort(&mut walks);
        }
        text = report::table(&walks, false);
    }
    print(&text)?;
    warn_about(&lines);
    let failed: Vec<_> = lines.iter().filter(|l| l.error.is_some()).collect();
    for l in &failed {
        errln!(
            "error: variant {} ({}) did not run: {}",
            l.index,
            l.label,
            l.error.as_deref().unwrap_or_default()
        );
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(Error::Reported(exit::SCRIPT))
    }
}

/// Checks every variant of the shard before any runs: a typo in a value
/// fails now, not after an hour of runs. The first three failures' diagnostics.
fn check_variants(
    file: &Path,
    robot: Option<&PathBuf>,
    mine: &[usize],
    all: &[Vec<(String, String)>],
    overrides: &dyn Fn(usize) -> Vec<String>,
) -> Result<(), Error> {
    let mut bad = 0;
    for &k in mine {
        let opts = lang::Options {
            robot: robot.cloned(),
            overrides: overrides(k),
            source: None,
        };
        let analysis = lang::analyze_file(file, &opts, &crate::robot::Robot::load)?;
        if analysis.program.is_none() {
            bad += 1;
            if bad <= 3 {
                errln!(
                    "error: variant {k} ({}) does not check:",
                    crate::sweep::label(&all[k])
                );
                crate::err!("{}", analysis.render());
            }
        }
    }
    if bad > 0 {
        errln!(
            "{}: nothing ran: {bad} of {} variants failed the check",
            file.display(),
            mine.len()
        );
        return Err(Error::Reported(exit::SCRIPT));
    }
    Ok(())
}

/// The children's warnings are not shown: says which variants had some.
fn warn_about(lines: &[crate::sweep::SweepLine]) {
    let which = |has: &dyn Fn(&crate::metrics::WalkMetrics) -> bool| -> Vec<String> {
        lines
            .iter()
            .filter(|l| l.walks.iter().any(has))
            .map(|l| l.index.to_string())
            .collect()
    };
    for (what, variants) in [
        (
            "had targets out of reach (clamped_periods)",
            which(&|w| w.clamped_periods > 0),
        ),
        (
            "chattered (contact_changes past 1.5 × 2 per swing)",
            which(&|w| w.chattered()),
        ),
        ("fell", which(&|w| w.fell)),
    ] {
        if !variants.is_empty() {
            errln!(
                "warning: {} of {} variants {what}: {}",
                variants.len(),
                lines.len(),
                variants.join(", ")
            );
        }
    }
}

pub(super) struct CompareArgs {
    pub(super) sort: Option<compare::SortKey>,
    pub(super) paper: bool,
    pub(super) baseline: Option<PathBuf>,
    pub(super) write_baseline: Option<PathBuf>,
    pub(super) tolerance: f64,
    pub(super) json: bool,
    pub(super) world: Option<PathBuf>,
}

pub(super) fn compare(
    files: &[PathBuf],
    opts: &lang::Options,
    args: CompareArgs,
) -> Result<(), Error> {
    if !(args.tolerance.is_finite() && args.tolerance >= 0.0) {
        return Err(Error::Usage(format!(
            "--tolerance must be a percentage of 0 or more, got {}",
            args.tolerance
        )));
    }
    super::load_batch_world(args.world.as_deref(), "compare")?;
    let baseline = args
        .baseline
        .as_deref()
        .map(compare::Baseline::load)
        .transpose()?;
    let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
    let exe = std::env::current_exe().map_err(|error| Error::Io {
        path: PathBuf::from("<gait binary>"),
        error,
    })?;
    // Sweep outputs (`gait sweep --json`, .jsonl) are read, not run: their
    // variants, from all of them, in index order.
    let (sweeps, gaits): (Vec<PathBuf>, Vec<PathBuf>) = files
        .iter()
        .cloned()
        .partition(|f| f.extension().is_some_and(|e| e == "jsonl"));
    let mut lines = Vec::new();
    for path in &sweeps {
        let text = compare::read_data(path)?;
        lines.extend(crate::sweep::read_lines(path, &text).map_err(Error::Usage)?);
    }
    lines.sort_by_key(|l| l.index);
    let runs = compare::run_all(&exe, &gaits, opts, args.world.as_deref(), jobs);
    let mut walks: Vec<crate::metrics::WalkMetrics> =
        lines.iter().flat_map(|l| l.labelled_walks()).collect();
    let mut failed = lines
        .iter()
        .filter(|l| l.error.is_some() || l.fault.is_some())
        .count();
    for r in &runs {
        match &r.result {
            Ok((w, fault)) => {
                walks.extend(w.iter().cloned());
                if let Some(f) = fault {
                    errln!("error: {}: {f}", r.file.display());
                    failed += 1;
                }
            }
            Err(e) => {
                errln!("{e}");
                failed += 1;
            }
        }
    }
    if let Some(key) = &args.sort {
        key.sort(&mut walks);
    }
    let text = if args.json {
        let fell = walks.iter().any(|w| w.fell);
        let sim_time: f64 = runs.iter().map(|r| r.sim_time_s).sum();
        report::json(&walks, fell, None, sim_time) + "\n"
    } else {
        report::table(&walks, args.paper)
    };
    print(&text)?;
    if let Some(path) = &args.write_baseline {
        let b = compare::Baseline {
            walks: walks.clone(),
        };
        // Naming the file asks for it: an older baseline is replaced, atomically.
        write_output(path, Overwrite::Yes, b.to_json().as_bytes())?;
    }
    if let (Some(b), Some(path)) = (&baseline, &args.baseline) {
        if !report_comparison(&compare::compare(b, &walks, args.tolerance), path) {
            return Err(Error::Reported(exit::SCRIPT));
        }
    }
    if failed > 0 {
        return Err(Error::Reported(exit::SCRIPT));
    }
    Ok(())
}

/// Prints a comparison with the baseline at `path`: each drift, each walk
/// missing from the run or from the baseline, and a count of each kind.
/// Whether it was clean.
fn report_comparison(c: &compare::Comparison, path: &Path) -> bool {
    for d in &c.drifts {
        errln!("drift: {d}");
    }
    for m in &c.missing {
        errln!("missing: {m}");
    }
    for n in &c.new {
        errln!("new: {n}");
    }
    let path = path.display();
    if !c.drifts.is_empty() {
        let n = plural(c.drifts.len(), "metric");
        errln!("error: {n} drifted from the baseline {path}");
    }
    if !c.missing.is_empty() {
        let n = plural(c.missing.len(), "walk");
        errln!("error: {n} of the baseline {path} did not run");
    }
    if !c.new.is_empty() {
        let n = plural(c.new.len(), "walk");
        errln!("error: {n} not in the baseline {path}");
    }
    c.is_clean()
}

/// `gait converge`: the reference and every cell of every file, then one
/// table (or JSON lines).
pub(super) fn converge(c: super::args::ConvergeCmd) -> Result<(), Error> {
    use crate::converge;
    if c.jobs == Some(0) {
        return Err(Error::Usage("--jobs must be 1 or more".into()));
    }
    if let Some(bad) =
        c.dt.iter()
            .chain(&c.reference_dt)
            .find(|d| !(**d > 0.0 && d.is_finite()))
    {
        return Err(Error::Usage(format!(
            "--dt and --reference-dt must be above zero, got {bad}"
        )));
    }
    if c.dt.is_empty() || c.iterations.is_empty() {
        return Err(Error::Usage(
            "--dt and --iterations need at least one value each".into(),
        ));
    }
    let reference_dt = c
        .reference_dt
        .unwrap_or_else(|| c.dt.iter().copied().fold(f64::INFINITY, f64::min));
    super::load_batch_world(c.world.path.as_deref(), "converge")?;
    let cells = converge::grid(&c.dt, &c.iterations, reference_dt);
    // Every file and cell is checked before any runs (a bad --set fails now).
    let mut jobs = Vec::new();
    for file in &c.files {
        for cell in &cells {
            let mut overrides = c.set.clone();
            overrides.extend(cell.overrides());
            jobs.push(compare::Job {
                file: file.clone(),
                overrides,
            });
        }
    }
    let opts = |o: &[String]| lang::Options {
        robot: c.robot.clone(),
        overrides: o.to_vec(),
        source: None,
    };
    for j in &jobs {
        let analysis =
            lang::analyze_file(&j.file, &opts(&j.overrides), &crate::robot::Robot::load)?;
        if analysis.program.is_none() {
            crate::err!("{}", analysis.render());
            errln!(
                "{}: nothing ran: it does not check with {}",
                j.file.display(),
                j.overrides.join(" ")
            );
            return Err(Error::Reported(exit::SCRIPT));
        }
    }
    let exe = std::env::current_exe().map_err(|error| Error::Io {
        path: PathBuf::from("<gait binary>"),
        error,
    })?;
    let parallel = c
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let common = compare::child_args(c.robot.as_deref(), c.world.path.as_deref());
    let results = compare::run_jobs_timed(&exe, &jobs, &common, parallel);
    let mut rows = Vec::new();
    let mut failed = 0;
    for (f, file) in c.files.iter().enumerate() {
        let runs = &results[f * cells.len()..(f + 1) * cells.len()];
        let reference: &[crate::metrics::WalkMetrics] = match &runs[0].result {
            Ok((walks, _)) => walks,
            Err(_) => &[],
        };
        for (cell, run) in cells.iter().zip(runs) {
            match &run.result {
                Ok((walks, fault)) if walks.is_empty() => {
                    failed += 1;
                    errln!(
                        "error: {} at {} walked nothing: {}",
                        file.display(),
                        cell.label(),
                        fault.as_deref().unwrap_or("no walk in the program")
                    );
                }
                Ok((walks, _)) => rows.extend(converge::rows(
                    *cell,
                    walks,
                    reference,
                    run.wall.as_secs_f64(),
                    run.sim_time_s,
                )),
                Err(e) => {
                    failed += 1;
                    errln!(
                        "error: {} at {} did not run: {e}",
                        file.display(),
                        cell.label()
                    );
                }
            }
        }
    }
    let text = if c.json {
        rows.iter()
            .map(|r| serde_json::to_string(r).expect("rows serialise") + "\n")
            .collect()
    } else {
        converge::markdown(&rows)
    };
    print(&text)?;
    if failed == 0 {
        Ok(())
    } else {
        Err(Error::Reported(exit::SCRIPT))
    }
}
