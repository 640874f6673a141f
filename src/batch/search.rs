//! The search of `gait optimize`: CMA-ES (the `cmaes` crate) in whole
//! generations, each generation's variants evaluated in parallel, until
//! the budget is spent, the search converges, or Ctrl-C. Also where the
//! variants' files go, and a parameter's value in a checked program.

use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use cmaes::DVector;

use super::optimize::{self as opt, Evaluation, Header, LogLine, Param, Target};
use crate::interrupt::STOP;
use crate::{errln, lang, Error};

/// The folder of a search's variant files, removed with everything in it.
pub struct Scratch(pub PathBuf);

impl Scratch {
    /// In the system's temporary folder, or (`here`) in the current one.
    pub fn new(here: bool) -> Result<Scratch, Error> {
        let name = format!("gaitscript-optimize-{}", std::process::id());
        let dir = if here {
            std::env::current_dir()
                .map_err(|e| Error::file(Path::new("."), e.into()))?
                .join(format!(".{name}"))
        } else {
            std::env::temp_dir().join(name)
        };
        std::fs::create_dir_all(&dir).map_err(|e| Error::file(&dir, e.into()))?;
        Ok(Scratch(dir))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// What the search is given: the parameters and where it starts (each in
/// 0..1 of its bounds), its seed, its budget of evaluations, its
/// population (`lambda`) and how many evaluations run at a time.
pub struct Settings<'a> {
    pub params: &'a [Param],
    pub start: Vec<f64>,
    pub seed: u64,
    pub budget: usize,
    pub lambda: usize,
    pub jobs: usize,
}

/// What the search did: every evaluation of its finished generations, in a
/// deterministic order, and why it stopped.
pub struct Found {
    pub history: Vec<Evaluation>,
    pub stopped: String,
}

/// Runs the search. `known` holds evaluations that are not run again (a
/// resumed log's); `evaluate` runs the variant of the values given, in
/// generation `g`; `done` hears of every evaluation of a generation as it
/// finishes, and whether it is new (not known). The error says why the
/// search could not start.
pub fn cma_es(
    s: &Settings<'_>,
    known: HashMap<String, Evaluation>,
    evaluate: &(dyn Fn(&[String], usize) -> Evaluation + Sync),
    done: &(dyn Fn(&Evaluation, bool) + Sync),
) -> Result<Found, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(s.jobs)
        .build()
        .map_err(|e| format!("cannot start {} worker threads: {e}", s.jobs))?;
    let generation = AtomicUsize::new(1);
    let this_generation: Mutex<Vec<Evaluation>> = Mutex::new(Vec::new());
    let known_lock = Mutex::new(known);
    let objective = |x: &DVector<f64>| -> f64 {
        let values: Vec<String> = s
            .params
            .iter()
            .zip(x.iter())
            .map(|(p, &u)| p.text(p.value(u)))
            .collect();
        let named: BTreeMap<String, String> = s
            .params
            .iter()
            .zip(&values)
            .map(|(p, v)| (p.name.clone(), v.clone()))
            .collect();
        let key = opt::key(s.params, &named);
        let g = generation.load(Ordering::SeqCst);
        let found = lock(&known_lock).get(&key).cloned();
        let (eval, new) = match found {
            Some(mut e) => {
                e.generation = g;
                (e, false)
            }
            // After Ctrl-C nothing new starts; this generation is dropped.
            None if STOP.load(Ordering::SeqCst) => return f64::MAX,
            None => {
                let e = evaluate(&values, g);
                lock(&known_lock).insert(key, e.clone());
                (e, true)
            }
        };
        done(&eval, new);
        let ranked = eval.score.ranked;
        lock(&this_generation).push(eval);
        // Outside the bounds: the clamped variant's rank, made worse with
        // the distance out, so the search comes back inside.
        let out: f64 = x.iter().map(|&u| (u - u.clamp(0.0, 1.0)).powi(2)).sum();
        ranked + (ranked.abs() + 1.0) * out
    };
    let mut cma = cmaes::CMAESOptions::new(s.start.clone(), 0.3)
        .seed(s.seed)
        .build(&objective)
        .map_err(|e| format!("the optimiser refused its options: {e:?}"))?;
    debug_assert_eq!(s.lambda, cma.parameters().lambda());
    let mut history: Vec<Evaluation> = Vec::new();
    let stopped = loop {
        if STOP.load(Ordering::SeqCst) {
            break "interrupted (Ctrl-C)".to_string();
        }
        if history.len() + s.lambda > s.budget {
            break "budget".to_string();
        }
        let end = pool.install(|| cma.next_parallel());
        let mut finished = std::mem::take(&mut *lock(&this_generation));
        if STOP.load(Ordering::SeqCst) {
            // The evaluations that ran are in the log; the rest never began.
            finished.sort_by_key(|e| opt::key(s.params, &e.values));
            history.extend(finished);
            break "interrupted (Ctrl-C)".to_string();
        }
        // In a deterministic order, whatever order the jobs finished in.
        finished.sort_by_key(|e| opt::key(s.params, &e.values));
        history.extend(finished);
        generation.fetch_add(1, Ordering::SeqCst);
        if let Some(t) = end {
            break format!("converged ({:?})", t.reasons);
        }
    };
    Ok(Found { history, stopped })
}

/// The log to write to, if any: a new one, or the one resumed (its
/// evaluations known, so they are not run again).
pub struct LogFile(Option<std::io::BufWriter<std::fs::File>>);

impl LogFile {
    /// `resume` (a log to go on with), else a new `log`, else none.
    pub fn open(
        resume: Option<&Path>,
        log: Option<&Path>,
        header: &Header,
    ) -> Result<LogFile, Error> {
        if let Some(path) = resume {
            let f = std::fs::OpenOptions::new()
                .read(true)
                .append(true)
                .open(path)
                .map_err(|e| Error::file(path, e.into()))?;
            // A line cut short by a kill is dropped, so the next one starts
            // on a line of its own.
            let text = std::fs::read(path).map_err(|e| Error::file(path, e.into()))?;
            let whole = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            if whole < text.len() {
                f.set_len(whole as u64)
                    .map_err(|e| Error::file(path, e.into()))?;
            }
            return Ok(LogFile(Some(std::io::BufWriter::new(f))));
        }
        let Some(path) = log else {
            return Ok(LogFile(None));
        };
        let f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|e| {
                if e.kind() == std::io::ErrorKind::AlreadyExists {
                    Error::Usage(format!(
                        "--log {}: exists; --resume it to go on, or name another",
                        path.display()
                    ))
                } else {
                    Error::file(path, e.into())
                }
            })?;
        let mut log = LogFile(Some(std::io::BufWriter::new(f)));
        log.line(&LogLine::Optimize(header.clone()));
        Ok(log)
    }

    pub fn write(&mut self, e: &Evaluation) {
        self.line(&LogLine::Eval(e.clone()));
    }

    /// One line, flushed: a kill loses at most the line being written.
    fn line(&mut self, l: &LogLine) {
        if let Some(w) = &mut self.0 {
            let text = serde_json::to_string(l).expect("log lines serialise");
            if writeln!(w, "{text}").and_then(|()| w.flush()).is_err() {
                errln!("warning: the log could not be written; the search goes on");
                self.0 = None;
            }
        }
    }
}

/// A lock, taken even when a thread panicked holding it.
pub fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// A parameter's value in the original program, SI.
pub fn current_value(
    program: &lang::Program,
    file: &lang::ast::File,
    p: &Param,
) -> Result<f64, Error> {
    let walks: Vec<&lang::Walk> = program.walks().collect();
    match &p.target {
        Target::Setting(name) => Ok(walks
            .first()
            .map(|w| &w.settings)
            .unwrap_or(&program.settings)
            .number(name)
            // kp left to the robot file: start in the middle.
            .unwrap_or((p.lo + p.hi) / 2.0 * p.factor)),
        Target::Phase { .. } => {
            let span = phase_span(file, p)?;
            let d: f64 = walks
                .iter()
                .flat_map(|w| &w.phases)
                .filter(|ph| ph.span.start == span.start && ph.span.end == span.end)
                .map(lang::Phase::duration)
                .fold(0.0, f64::max);
            Ok(d)
        }
    }
}

/// Where the file writes the phase a parameter names.
pub fn phase_span(file: &lang::ast::File, p: &Param) -> Result<lang::Span, Error> {
    let Target::Phase { gait, index } = &p.target else {
        unreachable!("a phase parameter")
    };
    file.items
        .iter()
        .filter_map(|i| match i {
            lang::ast::Item::Gait(g) if gait.as_ref().is_none_or(|n| *n == g.name.node) => Some(g),
            _ => None,
        })
        .flat_map(|g| {
            g.items
                .iter()
                .filter_map(|i| match i {
                    lang::ast::GaitItem::Phase(ph) => Some(ph.span),
                    _ => None,
                })
                .nth(index - 1)
        })
        .next()
        .ok_or_else(|| Error::Usage(format!("--param {}: the file has no such phase", p.name)))
}
