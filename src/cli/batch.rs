//! `gait sweep` and `gait compare`: many runs, one table.

use std::path::{Path, PathBuf};

use super::common::{load_world, plural, print};
use crate::batch::child::{self, Stop};
use crate::batch::compare;
use crate::error::exit;
use crate::input::files::{write_atomic, Overwrite};
use crate::{errln, lang, report, Error};

/// Writes an output file through a temporary file and a rename, so a failed
/// write leaves any older file whole.
pub(super) fn write_output(path: &Path, overwrite: Overwrite, bytes: &[u8]) -> Result<(), Error> {
    write_atomic(path, overwrite, |w| w.write_all(bytes)).map_err(|e| Error::file(path, e))
}

/// `gait sweep`: check every variant of this shard, run them, print a table
/// (or JSON lines).
pub(super) struct SweepArgs {
    pub(super) launch: child::Launch,
    pub(super) shard: crate::batch::sweep::Shard,
    /// `--plan N`: print an sbatch array of N shards instead of running.
    pub(super) plan: Option<usize>,
    pub(super) world: Option<PathBuf>,
    pub(super) jobs: Option<usize>,
    pub(super) sort: Option<crate::batch::compare::SortKey>,
    pub(super) json: bool,
    /// The children run with `--imu sim`.
    pub(super) imu_sim: bool,
}

pub(super) fn sweep(
    file: &Path,
    axes: &[crate::batch::sweep::Axis],
    set: &[String],
    robot: Option<PathBuf>,
    args: SweepArgs,
) -> Result<(), Error> {
    use crate::batch::child::{self, Stop};
    use crate::batch::sweep::{self as sw, SweepLine};
    let SweepArgs {
        launch,
        world,
        shard,
        plan,
        jobs,
        sort,
        json,
        imu_sim,
    } = args;
    if jobs == Some(0) {
        return Err(Error::Usage("--jobs must be 1 or more".into()));
    }
    if plan == Some(0) {
        return Err(Error::Usage("--plan must be 1 or more shards".into()));
    }
    sw::refuse_repeated(axes).map_err(Error::Usage)?;
    let all = sw::variants(axes);
    let mine: Vec<usize> = (0..all.len()).filter(|&k| shard.owns(k)).collect();
    let overrides = |k: usize| -> Vec<String> {
        let mut o = set.to_vec();
        o.extend(all[k].iter().map(|(n, v)| format!("{n}={v}")));
        o
    };
    let w = load_world(world.as_deref())?;
    if axes.iter().any(|a| a.name == "seed") && !w.is_rough() {
        errln!(
            "warning: --vary seed=… does nothing: the world `{}` has no rough ground",
            w.name
        );
    }
    check_variants(file, robot.as_ref(), &mine, &all, &overrides)?;
    let source = super::sweep_plan::SweepSource {
        file,
        axes,
        set,
        robot: robot.as_deref(),
        world: world.as_deref(),
        imu_sim,
    };
    let id = source.fingerprint()?;
    if let Some(shards) = plan {
        return super::sweep_plan::plan(&source, &id, shards, all.len(), jobs.unwrap_or(1));
    }
    let exe = child::this_binary()?;
    let list: Vec<child::Job> = mine
        .iter()
        .map(|&k| {
            child::Job::new(file, overrides(k))
                .named(format!("variant {k} ({})", sw::label(&all[k])))
        })
        .collect();
    let parallel =
        jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let common = child::common_args(robot.as_deref(), world.as_deref(), imu_sim);
    let line = |i: usize, t: &child::Timed| {
        SweepLine::of(mine[i], &all[mine[i]], all.len(), t).in_sweep(&id, shard)
    };
    crate::interrupt::catch();
    // With --json each variant's line is printed as it finishes (in the
    // order they finish; each names its index), so a stop keeps them all.
    let printing = std::sync::Mutex::new(Ok(()));
    let results = child::run_jobs(
        &exe,
        &list,
        &common,
        parallel,
        Stop::Now,
        &launch,
        &|i, t| {
            if json {
                let mut p = printing.lock().unwrap_or_else(|e| e.into_inner());
                if p.is_ok() {
                    *p = print(
                        &(serde_json::to_string(&line(i, t)).expect("sweep lines serialise")
                            + "\n"),
                    );
                }
            }
        },
    );
    printing.into_inner().unwrap_or_else(|e| e.into_inner())?;
    let lines: Vec<SweepLine> = results
        .iter()
        .enumerate()
        .filter_map(|(i, t)| t.as_ref().map(|t| line(i, t)))
        .collect();
    if !json {
        print(&sweep_table(&lines, sort.as_ref(), w.plant))?;
    }
    sweep_end(&lines, mine.len(), w.plant)
}

/// After a sweep's table: the plant's count, the variants that warned or
/// failed, and the exit (interrupted, failed, or success). `mine` is the
/// number of variants of the shard.
/// The sweep's walks (sorted by `sort`), and its plant's with a plant.
fn sweep_table(
    lines: &[crate::batch::sweep::SweepLine],
    sort: Option<&crate::batch::compare::SortKey>,
    plant: bool,
) -> String {
    use crate::batch::sweep::SweepLine;
    let mut walks: Vec<_> = lines.iter().flat_map(SweepLine::labelled_walks).collect();
    if let Some(key) = sort {
        key.sort(&mut walks);
    }
    let mut text = report::table(&walks, false);
    if plant {
        let plant: Vec<_> = lines.iter().flat_map(SweepLine::labelled_plant).collect();
        text += &report::plant_table(&plant);
    }
    text
}

fn sweep_end(
    lines: &[crate::batch::sweep::SweepLine],
    mine: usize,
    plant: bool,
) -> Result<(), Error> {
    if plant {
        let stood = lines.iter().filter(|l| l.plant_walked()).count();
        errln!(
            "plant: {stood} of {} variants walked every walk without a fall",
            lines.len()
        );
    }
    warn_about(lines);
    let failed: Vec<_> = lines.iter().filter(|l| l.error.is_some()).collect();
    for l in &failed {
        errln!(
            "error: variant {} ({}) did not run: {}",
            l.index,
            l.label,
            l.error.as_deref().unwrap_or_default()
        );
    }
    if crate::interrupt::requested() {
        let cut = lines.iter().filter(|l| l.interrupted).count();
        errln!(
            "interrupted (Ctrl-C or SIGTERM): {} of {} variants finished, {cut} stopped mid-walk \
             (marked interrupted), {} never started",
            lines.len() - cut,
            mine,
            mine - lines.len()
        );
        return Err(Error::Reported(crate::run::EXIT_INTERRUPTED));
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
        let analysis = lang::analyze_file(file, &opts, &crate::import::load_robot)?;
        if analysis.program.is_none() {
            bad += 1;
            if bad <= 3 {
                errln!(
                    "error: variant {k} ({}) does not check:",
                    crate::batch::sweep::label(&all[k])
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
fn warn_about(lines: &[crate::batch::sweep::SweepLine]) {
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
    /// The children run with `--imu sim`.
    pub(super) imu_sim: bool,
    /// Merge shards with variants missing (warned of).
    pub(super) partial: bool,
    pub(super) jobs: Option<usize>,
    pub(super) launch: child::Launch,
}

pub(super) fn compare(
    files: &[PathBuf],
    opts: &lang::Options,
    args: CompareArgs,
) -> Result<(), Error> {
    check_compare_args(files, opts, &args)?;
    let world = load_world(args.world.as_deref())?;
    let baseline = args
        .baseline
        .as_deref()
        .map(compare::Baseline::load)
        .transpose()?;
    if args.jobs == Some(0) {
        return Err(Error::Usage("--jobs must be 1 or more".into()));
    }
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let exe = child::this_binary()?;
    // Sweep outputs (`gait sweep --json`, .jsonl) are read, not run: their
    // variants, from all of them, in index order.
    let (sweeps, gaits): (Vec<PathBuf>, Vec<PathBuf>) = files
        .iter()
        .cloned()
        .partition(|f| f.extension().is_some_and(|e| e == "jsonl"));
    let lines = merged_sweeps(&sweeps, args.partial)?;
    let list: Vec<child::Job> = gaits
        .iter()
        .map(|f| child::Job::new(f, opts.overrides.clone()))
        .collect();
    let common = child::common_args(opts.robot.as_deref(), args.world.as_deref(), args.imu_sim);
    crate::interrupt::catch();
    let runs = child::run_jobs(
        &exe,
        &list,
        &common,
        jobs,
        Stop::Now,
        &args.launch,
        &|_, _| {},
    );
    let mut walks: Vec<crate::metrics::WalkMetrics> =
        lines.iter().flat_map(|l| l.labelled_walks()).collect();
    let mut plant: Vec<_> = lines.iter().flat_map(|l| l.labelled_plant()).collect();
    let (run_failed, sim_time) = gather_runs(&runs, &gaits, &mut walks, &mut plant);
    let failed = run_failed
        + lines
            .iter()
            .filter(|l| l.error.is_some() || l.fault.is_some())
            .count();
    if let Some(key) = &args.sort {
        key.sort(&mut walks);
    }
    let text = if args.json {
        let fell = walks.iter().any(|w| w.fell) || plant.iter().any(|w| w.fell);
        let mut j = child::RunJson::of_walks(walks.clone(), fell, sim_time);
        j.plant = world.plant.then_some(plant);
        j.interrupted = crate::interrupt::requested();
        j.to_line() + "\n"
    } else {
        let mut t = report::table(&walks, args.paper);
        if world.plant {
            t += &report::plant_table(&plant);
        }
        t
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
    if crate::interrupt::requested() {
        let ran = runs.iter().filter(|r| r.is_some()).count();
        errln!(
            "interrupted (Ctrl-C or SIGTERM): {ran} of {} files ran (those stopped mid-walk \
             are marked interrupted)",
            gaits.len()
        );
        return Err(Error::Reported(crate::run::EXIT_INTERRUPTED));
    }
    if failed > 0 {
        return Err(Error::Reported(exit::SCRIPT));
    }
    Ok(())
}

/// The lines of `gait sweep --json` outputs, merged (shards of one sweep,
/// every one there unless `partial`).
fn merged_sweeps(
    sweeps: &[PathBuf],
    partial: bool,
) -> Result<Vec<crate::batch::sweep::SweepLine>, Error> {
    let mut shards = Vec::new();
    for path in sweeps {
        let text = compare::read_data(path)?;
        let lines = crate::batch::sweep::read_lines(path, &text).map_err(Error::Usage)?;
        shards.push((path.clone(), lines));
    }
    let (lines, missing) = crate::batch::sweep::merge(shards, partial).map_err(Error::Usage)?;
    if let Some(m) = missing {
        errln!("warning: {m}");
    }
    Ok(lines)
}

/// Refuses a bad --tolerance, and inputs and outputs that are missing or
/// the same file.
fn check_compare_args(
    files: &[PathBuf],
    opts: &lang::Options,
    args: &CompareArgs,
) -> Result<(), Error> {
    if !(args.tolerance.is_finite() && args.tolerance >= 0.0) {
        return Err(Error::Usage(format!(
            "--tolerance must be a percentage of 0 or more, got {}",
            crate::number::readable(args.tolerance)
        )));
    }
    let mut io = crate::input::files::Io::new()
        .input_if("the --baseline", args.baseline.as_deref())
        .input_if("the world file", args.world.as_deref())
        .input_if("the robot file", opts.robot.as_deref())
        .output("--write-baseline", args.write_baseline.as_deref());
    for f in files {
        io = io.input(format!("the input {}", f.display()), f);
    }
    io.check().map_err(Error::Usage)
}

/// Adds the walks (and the plant's) of the files that ran to `walks` and
/// `plant`, printing each failure: how many failed, and the simulated time.
fn gather_runs(
    runs: &[Option<child::Timed>],
    gaits: &[PathBuf],
    walks: &mut Vec<crate::metrics::WalkMetrics>,
    plant: &mut Vec<crate::run::PlantWalk>,
) -> (usize, f64) {
    let mut failed = 0;
    let mut sim_time = 0.0;
    for (r, file) in runs.iter().zip(gaits) {
        let Some(r) = r else { continue };
        sim_time += r.sim_time_s();
        match &r.result {
            Ok(run) => {
                walks.extend(run.walks.iter().cloned());
                plant.extend(run.plant.iter().flatten().cloned());
                if let Some(f) = &run.fault {
                    errln!("error: {}: {f}", file.display());
                    failed += 1;
                }
            }
            Err(e) => {
                errln!("{e}");
                failed += 1;
            }
        }
    }
    (failed, sim_time)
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
    use crate::batch::converge;
    let reference_dt = reference_dt(&c)?;
    let launch = c.launch.launch()?;
    let world = load_world(c.world.path.as_deref())?;
    let cells = converge::grid(&c.dt, &c.iterations, reference_dt);
    // Every file and cell is checked before any runs (a bad --set fails now).
    let mut jobs = Vec::new();
    for file in &c.files {
        for cell in &cells {
            let mut overrides = c.set.clone();
            overrides.extend(cell.overrides());
            jobs.push(child::Job::new(file, overrides));
        }
    }
    check_cells(&jobs, c.robot.as_ref())?;
    let exe = child::this_binary()?;
    let parallel = c
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let common = child::common_args(c.robot.as_deref(), c.world.path.as_deref(), c.imu.sim());
    crate::interrupt::catch();
    let results = child::run_jobs(
        &exe,
        &jobs,
        &common,
        parallel,
        Stop::Now,
        &launch,
        &|_, _| {},
    );
    let (rows, plant_rows, failed) = cell_rows(&c.files, &cells, &results);
    if world.plant && c.json {
        let text: String = plant_rows
            .iter()
            .map(|r| serde_json::to_string(r).expect("rows serialise") + "\n")
            .collect();
        print(&text)?;
    }
    let text = if c.json {
        rows.iter()
            .map(|r| serde_json::to_string(r).expect("rows serialise") + "\n")
            .collect()
    } else {
        converge::markdown(&rows) + &converge::plant_markdown(&plant_rows)
    };
    print(&text)?;
    if crate::interrupt::requested() {
        errln!("interrupted (Ctrl-C or SIGTERM): the cells that ran are above");
        return Err(Error::Reported(crate::run::EXIT_INTERRUPTED));
    }
    if failed == 0 {
        Ok(())
    } else {
        Err(Error::Reported(exit::SCRIPT))
    }
}

/// Checks the command line's numbers: the reference step, --dt's smallest
/// when not given.
fn reference_dt(c: &super::args::ConvergeCmd) -> Result<f64, Error> {
    if c.jobs == Some(0) {
        return Err(Error::Usage("--jobs must be 1 or more".into()));
    }
    if let Some(bad) =
        c.dt.iter()
            .chain(&c.reference_dt)
            .find(|d| !(**d > 0.0 && d.is_finite()))
    {
        return Err(Error::Usage(format!(
            "--dt and --reference-dt must be above zero, got {}",
            crate::number::readable(*bad)
        )));
    }
    if c.dt.is_empty() || c.iterations.is_empty() {
        return Err(Error::Usage(
            "--dt and --iterations need at least one value each".into(),
        ));
    }
    Ok(c.reference_dt
        .unwrap_or_else(|| c.dt.iter().copied().fold(f64::INFINITY, f64::min)))
}

/// Every file and cell checked before any runs (a bad --set fails now).
fn check_cells(jobs: &[child::Job], robot: Option<&PathBuf>) -> Result<(), Error> {
    let opts = |o: &[String]| lang::Options {
        robot: robot.cloned(),
        overrides: o.to_vec(),
        source: None,
    };
    for j in jobs {
        let analysis =
            lang::analyze_file(&j.file, &opts(&j.overrides), &crate::import::load_robot)?;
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
    Ok(())
}

/// The table's rows of every file's cells (each against the file's
/// reference, its first cell), the plant's, and how many cells failed.
fn cell_rows(
    files: &[PathBuf],
    cells: &[crate::batch::converge::Cell],
    results: &[Option<child::Timed>],
) -> (
    Vec<crate::batch::converge::Row>,
    Vec<crate::batch::converge::PlantRow>,
    usize,
) {
    use crate::batch::converge;
    let mut rows = Vec::new();
    let mut plant_rows = Vec::new();
    let mut failed = 0;
    for (f, file) in files.iter().enumerate() {
        let runs = &results[f * cells.len()..(f + 1) * cells.len()];
        let ok =
            |t: &Option<child::Timed>| t.as_ref().and_then(|t| t.result.as_ref().ok()).cloned();
        let reference =
            ok(&runs[0]).unwrap_or_else(|| child::RunJson::of_walks(Vec::new(), false, 0.0));
        for (cell, run) in cells.iter().zip(runs) {
            let Some(run) = run else { continue };
            match &run.result {
                Ok(r) if r.walks.is_empty() => {
                    failed += 1;
                    errln!(
                        "error: {} at {} walked nothing: {}",
                        file.display(),
                        cell.label(),
                        r.fault.as_deref().unwrap_or("no walk in the program")
                    );
                }
                Ok(r) => {
                    rows.extend(converge::rows(
                        *cell,
                        &r.walks,
                        &reference.walks,
                        run.wall.as_secs_f64(),
                        r.sim_time_s,
                    ));
                    if let Some(p) = &r.plant {
                        let name = r.walks[0].file.clone();
                        let refp = reference.plant.as_deref().unwrap_or_default();
                        plant_rows.extend(converge::plant_rows(*cell, &name, p, refp));
                    }
                }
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
    (rows, plant_rows, failed)
}
