//! `gait optimize`: CMA-ES over a gait's numbers, every variant a child
//! `gait run` of the file with the values written in. Here: the command
//! line's checks, the evaluations' set-up, the outputs and the exit;
//! crate::batch::optimize has the parameters, the scores and the log's
//! lines, crate::batch::search the search loop, the scratch folder and the
//! log file.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use super::args::OptimizeCmd;
use super::batch::write_output;
use super::common::{load_world, plural, print};
use crate::batch::optimize::{self as opt, Evaluation, Header, WorldRun};
use crate::batch::{child, compare, search};
use crate::input::files::Overwrite;
use crate::lang;
use crate::{errln, Error};

/// What every evaluation needs: the file, its text and syntax tree, the
/// child's common arguments, and where its variants go.
struct Search<'a> {
    c: &'a OptimizeCmd,
    exe: PathBuf,
    text: String,
    ast: lang::ast::File,
    robot_args: Vec<std::ffi::OsString>,
    launch: child::Launch,
    scratch: search::Scratch,
    next_file: AtomicUsize,
}

impl<'a> Search<'a> {
    /// The search of `c`'s file: its text and syntax tree, this binary to
    /// run the children, a scratch folder for the variants.
    fn of(c: &'a OptimizeCmd, launch: child::Launch) -> Result<Search<'a>, Error> {
        let text = lang::load::read_main(&c.file).map_err(|e| Error::file(&c.file, e))?;
        let ast = lang::parse::parse(lang::FileId(0), &text)
            .map_err(|_| Error::Usage(format!("{}: does not parse", c.file.display())))?;
        Ok(Search {
            c,
            exe: std::env::current_exe().map_err(|error| Error::Io {
                path: PathBuf::from("<gait binary>"),
                error,
            })?,
            text,
            ast,
            robot_args: child::common_args(c.robot.as_deref(), None, c.imu.sim()),
            // A launcher's children may run on other machines: the variants
            // go where they can read them, the folder the search runs in.
            scratch: search::Scratch::new(launch.launcher.is_some())?,
            launch,
            next_file: AtomicUsize::new(0),
        })
    }
}

impl Search<'_> {
    /// The file's text with `values` (one per parameter) written in.
    fn variant(&self, values: &[String]) -> Result<String, Error> {
        opt::variant_text(&self.text, &self.ast, &self.c.params, values)
            .map_err(|e| Error::Usage(format!("{}: {e}", self.c.file.display())))
    }

    /// Writes `text` as a variant file of its own.
    fn variant_file(&self, text: &str) -> Result<PathBuf, Error> {
        let n = self.next_file.fetch_add(1, Ordering::SeqCst);
        let path = self.scratch.0.join(format!("variant-{n}.gait"));
        std::fs::write(&path, text).map_err(|e| Error::file(&path, e.into()))?;
        Ok(path)
    }

    /// Runs the file (`source`: a variant's text instead) in every world;
    /// `what` names the run in messages.
    fn run(&self, source: Option<&Path>, what: &str) -> Vec<WorldRun> {
        let worlds: Vec<Option<&PathBuf>> = if self.c.worlds.is_empty() {
            vec![None]
        } else {
            self.c.worlds.iter().map(Some).collect()
        };
        worlds
            .into_iter()
            .map(|w| {
                let mut common = self.robot_args.clone();
                if let Some(w) = w {
                    common.push("--world".into());
                    common.push(w.clone().into_os_string());
                }
                if let Some(s) = source {
                    common.push("--source".into());
                    common.push(s.as_os_str().to_os_string());
                }
                let name = match w {
                    Some(w) => format!("{what} in {}", w.display()),
                    None => what.to_string(),
                };
                let job = child::Job::new(&self.c.file, Vec::new()).named(name);
                let result =
                    child::run_child(&self.exe, &job, &common, child::Stop::Finish, &self.launch);
                WorldRun::of(w.map(|p| p.display().to_string()), &result)
            })
            .collect()
    }

    /// One variant: its values as written, run in every world, scored.
    fn evaluate(&self, values: &[String], generation: usize) -> Evaluation {
        let runs = match self.variant(values).and_then(|t| self.variant_file(&t)) {
            Ok(path) => {
                let named: Vec<String> = self
                    .c
                    .params
                    .iter()
                    .zip(values)
                    .map(|(p, v)| format!("{}={v}", p.name))
                    .collect();
                let runs = self.run(Some(&path), &format!("the variant {}", named.join(" ")));
                let _ = std::fs::remove_file(&path);
                runs
            }
            Err(e) => vec![WorldRun {
                world: None,
                metrics: BTreeMap::new(),
                fell: false,
                error: Some(e.to_string()),
            }],
        };
        let score = opt::score(
            &runs,
            &self.c.minimize,
            &self.c.subject_to,
            self.c.aggregate,
        );
        Evaluation {
            generation,
            values: self
                .c
                .params
                .iter()
                .zip(values)
                .map(|(p, v)| (p.name.clone(), v.clone()))
                .collect(),
            runs,
            score,
        }
    }
}

/// A plant metric (`plant.NAME`) needs every world to have a plant: in
/// another the metric is not measured and every variant would rank last.
fn check_plant_metrics(c: &OptimizeCmd, minimize: &str) -> Result<(), Error> {
    let named: Vec<&str> = std::iter::once(minimize)
        .chain(c.subject_to.iter().map(|s| s.metric.as_str()))
        .filter(|m| opt::is_plant_metric(m))
        .collect();
    let mut worlds = Vec::new();
    for w in &c.worlds {
        worlds.push((w, load_world(Some(w))?));
    }
    let Some(metric) = named.first() else {
        return Ok(());
    };
    if worlds.is_empty() {
        return Err(Error::Usage(format!(
            "`{metric}` is the plant's: give a --world with `plant = true`"
        )));
    }
    match worlds.iter().find(|(_, w)| !w.plant) {
        Some((path, _)) => Err(Error::Usage(format!(
            "`{metric}` is the plant's, and --world {} has no plant (`plant = true`)",
            path.display()
        ))),
        None => Ok(()),
    }
}

pub(super) fn optimize(c: OptimizeCmd) -> Result<(), Error> {
    let (minimize, lambda) = check_command(&c)?;
    let launch = c.launch.launch()?;
    // The original must check, and its values are where the search starts.
    let opts = lang::Options {
        robot: c.robot.clone(),
        ..Default::default()
    };
    let mut analysis = lang::analyze_file(&c.file, &opts, &crate::import::load_robot)?;
    crate::err!("{}", analysis.render());
    let Some(program) = analysis.program.take() else {
        errln!("{}: nothing ran: it has errors", c.file.display());
        return Err(Error::Reported(crate::error::exit::SCRIPT));
    };
    let search = Search::of(&c, launch)?;
    let current = starting_values(&search, &program)?;
    let start: Vec<f64> = c
        .params
        .iter()
        .zip(&current)
        .map(|(p, &v)| p.position(v))
        .collect();
    check_bounds(&search, &opts)?;
    let (header, known) = open_log(&c, minimize)?;
    let mut log = search::LogFile::open(c.resume.as_deref(), c.log.as_deref(), &header)?;

    crate::interrupt::catch();
    let original = search.run(None, "the original");
    let original_score = opt::score(&original, minimize, &c.subject_to, c.aggregate);

    let jobs = c
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let bar = progress(c.budget);
    let best_so_far = Mutex::new(f64::INFINITY);
    let log_lock = Mutex::new(&mut log);
    let found = search::cma_es(
        &search::Settings {
            params: &c.params,
            start,
            seed: c.seed,
            budget: c.budget,
            lambda,
            jobs,
        },
        known,
        &|values, g| search.evaluate(values, g),
        &|eval, new| {
            if new {
                search::lock(&log_lock).write(eval);
            }
            if eval.score.feasible {
                let mut b = search::lock(&best_so_far);
                if eval.score.ranked < *b {
                    *b = eval.score.ranked;
                    bar.set_message(format!("best {minimize} {:.4}", *b));
                }
            }
            bar.inc(1);
        },
    )
    .map_err(Error::Usage)?;
    bar.finish_and_clear();
    let search::Found { history, stopped } = found;
    let interrupted = stopped.starts_with("interrupted");
    let outcome = Outcome {
        minimize,
        generations: history.last().map_or(0, |e| e.generation),
        evaluations: history.len(),
        lambda,
        stopped,
        original: Evaluation {
            generation: 0,
            values: c
                .params
                .iter()
                .zip(&current)
                .map(|(p, &v)| (p.name.clone(), p.text(v)))
                .collect(),
            runs: original,
            score: original_score,
        },
        best: best_of(&c.params, &history),
    };
    write_outputs(&search, &opts, &history, &outcome)?;
    report(&c, &outcome, interrupted)
}

/// The best feasible evaluation: the lowest rank, ties broken by the
/// values, so that the order the jobs finished in does not matter.
fn best_of(params: &[opt::Param], history: &[Evaluation]) -> Option<Evaluation> {
    history
        .iter()
        .filter(|e| e.score.feasible)
        .min_by(|a, b| {
            a.score
                .ranked
                .total_cmp(&b.score.ranked)
                .then_with(|| opt::key(params, &a.values).cmp(&opt::key(params, &b.values)))
        })
        .cloned()
}

/// Checks the command line before any work: the metric (its canonical
/// name is returned), the budget (whole generations of `lambda`, also
/// returned), the parameters, the files, the plant's metrics.
fn check_command(c: &OptimizeCmd) -> Result<(&'static str, usize), Error> {
    let minimize = opt::metric_name(&c.minimize).map_err(Error::Usage)?;
    if c.budget == 0 {
        return Err(Error::Usage("--budget must be 1 or more".into()));
    }
    if c.jobs == Some(0) {
        return Err(Error::Usage("--jobs must be 1 or more".into()));
    }
    for (i, p) in c.params.iter().enumerate() {
        if c.params[..i].iter().any(|q| q.target == p.target) {
            return Err(Error::Usage(format!("--param {}: given twice", p.name)));
        }
    }
    // CMA-ES's default population, 4 + ⌊3 ln n⌋: the budget is whole generations.
    let lambda = 4 + (3.0 * (c.params.len() as f64).ln()).floor() as usize;
    if c.budget < lambda {
        return Err(Error::Usage(format!(
            "--budget {}: a generation of {} parameters is {lambda} evaluations; give at least {lambda}",
            c.budget,
            c.params.len()
        )));
    }
    let mut io = crate::input::files::Io::new()
        .input(format!("the gait file {}", c.file.display()), &c.file)
        .input_if("the robot file", c.robot.as_deref())
        .input_if("the --resume log", c.resume.as_deref())
        .output("--write", c.write.as_deref())
        .output("--plot", c.plot.as_deref())
        .output("--log", c.log.as_deref());
    for w in &c.worlds {
        io = io.input(format!("the world file {}", w.display()), w);
    }
    io.check().map_err(Error::Usage)?;
    check_plant_metrics(c, minimize)?;
    Ok((minimize, lambda))
}

/// The parameters' values in the original program (where the search
/// starts), each after checking that it names a place in the file (a
/// phase it has, a gait it defines); a warning for each outside its bounds.
fn starting_values(search: &Search<'_>, program: &lang::Program) -> Result<Vec<f64>, Error> {
    let c = search.c;
    // Every parameter names a place in the file (a phase it has, a gait
    // it defines), or the error says which does not.
    let low: Vec<String> = c.params.iter().map(|p| p.text(p.lo)).collect();
    search.variant(&low)?;
    let current: Vec<f64> = c
        .params
        .iter()
        .map(|p| search::current_value(program, &search.ast, p).map(|v| v / p.factor))
        .collect::<Result<_, _>>()?;
    for (p, &v) in c.params.iter().zip(&current) {
        if v < p.lo - 1e-12 || v > p.hi + 1e-12 {
            errln!(
                "warning: --param {}: the file has {}, outside {}..{}: the search starts at the nearest bound",
                p.name,
                p.text(v),
                p.text(p.lo),
                p.text(p.hi)
            );
        }
    }
    Ok(current)
}

/// --plot's convergence and --write's best variant, with a warning when
/// the written file does not check where it is.
fn write_outputs(
    search: &Search<'_>,
    opts: &lang::Options,
    history: &[Evaluation],
    outcome: &Outcome,
) -> Result<(), Error> {
    let c = search.c;
    let minimize = outcome.minimize;
    if let Some(path) = &c.plot {
        let objectives: Vec<Option<f64>> = history
            .iter()
            .map(|e| e.score.feasible.then_some(e.score.objective))
            .collect();
        let svg =
            crate::report::plot::convergence_svg(&objectives, minimize).map_err(Error::Usage)?;
        write_output(path, Overwrite::Yes, svg.as_bytes())?;
    }
    if let (Some(path), Some(best)) = (&c.write, &outcome.best) {
        let values: Vec<String> = c
            .params
            .iter()
            .map(|p| best.values[&p.name].clone())
            .collect();
        let text = search.variant(&values)?;
        write_output(path, Overwrite::Yes, text.as_bytes())?;
        let written = lang::analyze_file(path, opts, &crate::import::load_robot);
        if !written.is_ok_and(|a| a.program.is_some()) {
            errln!(
                "warning: {} does not check where it is: its `use` and `robot` paths are relative \
                 to its folder; write it beside {}",
                path.display(),
                c.file.display()
            );
        }
    }
    Ok(())
}

/// Prints the outcome (a table, or JSON), warns if the best is worse than
/// the original, and ends: interrupted, no variant kept the constraints,
/// or success.
fn report(c: &OptimizeCmd, outcome: &Outcome, interrupted: bool) -> Result<(), Error> {
    let minimize = outcome.minimize;
    print(&if c.json {
        serde_json::to_string(&outcome.json(c)).expect("the outcome serialises") + "\n"
    } else {
        outcome.table(c)
    })?;
    if let Some(best) = &outcome.best {
        let o = &outcome.original.score;
        if o.feasible && best.score.ranked > o.ranked {
            errln!(
                "warning: the best variant found ({minimize} {}) is worse than the file's own \
                 values ({}): the search did not improve on them{}",
                best.score.objective,
                o.objective,
                if c.write.is_some() {
                    "; --write wrote the variant all the same"
                } else {
                    ""
                }
            );
        }
    }
    if interrupted {
        errln!(
            "interrupted after {} evaluations: the best so far is above; the log is kept",
            outcome.evaluations
        );
        return Err(Error::Reported(crate::run::EXIT_INTERRUPTED));
    }
    if outcome.best.is_none() {
        errln!(
            "error: no variant in {} evaluations walked every world without a fall and kept {}",
            outcome.evaluations,
            if c.subject_to.is_empty() {
                "running".to_string()
            } else {
                c.subject_to
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(" and ")
            }
        );
        return Err(Error::Reported(crate::error::exit::SCRIPT));
    }
    Ok(())
}

/// Before anything runs: the variants at the low and at the high bounds
/// check, and each parameter's value is the one their walks get (a setting
/// that a gait of another file sets itself would not be).
fn check_bounds(search: &Search<'_>, opts: &lang::Options) -> Result<(), Error> {
    let c = search.c;
    for (which, u) in [("low", 0.0), ("high", 1.0)] {
        let values: Vec<String> = c.params.iter().map(|p| p.text(p.value(u))).collect();
        let text = search.variant(&values)?;
        let path = search.variant_file(&text)?;
        let o = lang::Options {
            source: Some(path),
            ..opts.clone()
        };
        let mut a = lang::analyze_file(&c.file, &o, &crate::import::load_robot)?;
        let Some(program) = a.program.take() else {
            crate::err!("{}", a.render());
            errln!(
                "error: nothing ran: the file does not check with every parameter at its {which} bound ({})",
                values.join(", ")
            );
            return Err(Error::Reported(crate::error::exit::SCRIPT));
        };
        let ast = lang::parse::parse(lang::FileId(0), &text)
            .map_err(|_| Error::Usage("a variant does not parse".into()))?;
        for p in &c.params {
            let want = p.value(u) * p.factor;
            let got = search::current_value(&program, &ast, p)?;
            if (got - want).abs() > 1e-9 * want.abs().max(1e-9) {
                return Err(Error::Usage(format!(
                    "--param {}: written as {} into {}, but its walks get {} ({} in SI units): \
                     a gait that a `use`d file defines sets it itself; optimise that file",
                    p.name,
                    p.text(p.value(u)),
                    c.file.display(),
                    p.text(got / p.factor),
                    crate::number::readable(got)
                )));
            }
        }
    }
    Ok(())
}

/// This search's header, and what a resumed log already holds.
fn open_log(
    c: &OptimizeCmd,
    minimize: &str,
) -> Result<(Header, HashMap<String, Evaluation>), Error> {
    let header = Header {
        file: c.file.display().to_string(),
        params: c
            .params
            .iter()
            .map(|p| format!("{}={}..{}{}", p.name, p.lo, p.hi, p.unit))
            .collect(),
        minimize: minimize.to_string(),
        subject_to: c.subject_to.iter().map(ToString::to_string).collect(),
        worlds: c.worlds.iter().map(|w| w.display().to_string()).collect(),
        aggregate: c.aggregate,
        seed: c.seed,
        robot: c.robot.as_ref().map(|r| r.display().to_string()),
    };
    let Some(path) = &c.resume else {
        return Ok((header, HashMap::new()));
    };
    let text = compare::read_data(path)?;
    let (theirs, evals) = opt::read_log(&text)
        .map_err(|e| Error::Usage(format!("--resume {}: {e}", path.display())))?;
    if theirs != header {
        return Err(Error::Usage(format!(
            "--resume {}: the log is of another search (its file, parameters, objective, \
             constraints, worlds, seed or robot differ): {}",
            path.display(),
            serde_json::to_string(&theirs).unwrap_or_default()
        )));
    }
    let known = evals
        .into_iter()
        .map(|e| (opt::key(&c.params, &e.values), e))
        .collect();
    Ok((header, known))
}

fn progress(budget: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(budget as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:30} {pos}/{len} evaluations  {msg}  [{elapsed_precise}, {eta} left]",
        )
        .expect("the template parses"),
    );
    bar
}

/// What the search found.
struct Outcome {
    minimize: &'static str,
    generations: usize,
    evaluations: usize,
    lambda: usize,
    stopped: String,
    original: Evaluation,
    best: Option<Evaluation>,
}

impl Outcome {
    fn json(&self, c: &OptimizeCmd) -> serde_json::Value {
        serde_json::json!({
            "file": c.file.display().to_string(),
            "minimize": self.minimize,
            "subject_to": c.subject_to.iter().map(ToString::to_string).collect::<Vec<_>>(),
            "evaluations": self.evaluations,
            "generations": self.generations,
            "population": self.lambda,
            "stopped": self.stopped,
            "original": self.original,
            "best": self.best,
            "written": c.write.as_ref().filter(|_| self.best.is_some()).map(|p| p.display().to_string()),
        })
    }

    fn table(&self, c: &OptimizeCmd) -> String {
        let mut s = format!(
            "gait optimize {}: minimise {} over {} ({} of {}), stopped: {}\n\n",
            c.file.display(),
            self.minimize,
            plural(self.evaluations, "evaluation"),
            plural(self.generations, "generation"),
            self.lambda,
            self.stopped
        );
        let ww = self
            .original
            .runs
            .iter()
            .map(|r| r.world.as_deref().map_or(4, |w| short_world(w).len()))
            .max()
            .unwrap_or(5)
            .max(5);
        let mut header = format!("{:<10}", "");
        for p in &c.params {
            header += &format!(" {:>14}", p.name);
        }
        let mut metrics: Vec<&str> = vec![self.minimize];
        for k in &c.subject_to {
            if !metrics.contains(&k.metric.as_str()) {
                metrics.push(&k.metric);
            }
        }
        header += &format!(" {:>ww$}", "world");
        for m in &metrics {
            header += &format!(" {:>24}", m);
        }
        s += &header;
        s += "  fell\n";
        for (name, e) in [
            ("original", Some(&self.original)),
            ("best", self.best.as_ref()),
        ] {
            let Some(e) = e else {
                s += "best       (no variant met the constraints)\n";
                continue;
            };
            for (i, r) in e.runs.iter().enumerate() {
                let mut line = format!("{:<10}", if i == 0 { name } else { "" });
                for p in &c.params {
                    let v = if i == 0 {
                        e.values.get(&p.name).map_or("", String::as_str)
                    } else {
                        ""
                    };
                    line += &format!(" {v:>14}");
                }
                let world = r.world.as_deref().map_or("flat".to_string(), short_world);
                line += &format!(" {world:>ww$}");
                for m in &metrics {
                    let v = r.metrics.get(*m).copied().unwrap_or(f64::NAN);
                    line += &format!(" {v:>24.4}");
                }
                line += if r.fell { "  FELL" } else { "  no" };
                if let Some(err) = &r.error {
                    line += &format!("  ({err})");
                }
                s += &line;
                s += "\n";
            }
        }
        let broken: Vec<String> = c
            .subject_to
            .iter()
            .filter(|k| {
                self.original.runs.iter().any(|r| {
                    k.violation(r.metrics.get(&k.metric).copied().unwrap_or(f64::NAN)) > 0.0
                })
            })
            .map(ToString::to_string)
            .collect();
        if !broken.is_empty() {
            s += &format!("\nthe original breaks {}\n", broken.join(" and "));
        }
        if let Some(b) = &self.best {
            let (o, n) = (self.original.score.objective, b.score.objective);
            s += &format!(
                "\n{}: {o:.4} -> {n:.4} ({:+.1} %){}\n",
                self.minimize,
                (n - o) / o.abs() * 100.0,
                if c.worlds.len() > 1 {
                    format!(", the {:?} over the worlds", c.aggregate).to_lowercase()
                } else {
                    String::new()
                }
            );
            if let Some(w) = &c.write {
                s += &format!("written to {}\n", w.display());
            }
        }
        s
    }
}

fn short_world(path: &str) -> String {
    Path::new(path)
        .file_stem()
        .map_or(path.to_string(), |s| s.to_string_lossy().into_owned())
}
