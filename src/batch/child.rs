//! The protocol between a batch command (compare, sweep, converge, optimize)
//! and its child runs. The parent runs
//! `gait run FILE --json --child [--set N=V]... [--robot R] [--world W] [--source S]`
//! with the child's standard input a pipe it never writes to, and reads one
//! line of [`RunJson`] from the child's standard output: the same type
//! `gait run --json` writes, so what one side writes the other reads.
//!
//! Past one machine ([`Launch`]): the same command behind a launcher's
//! words (`srun --exclusive -N1 -n1 -c1 gait run ...`), its stdin, stdout
//! and exit forwarded by the launcher; a child it lost is started again.
//!
//! Stopping: the child stops (as at Ctrl-C: its walks so far, marked
//! interrupted, exit 130) when its standard input closes. The parent closes
//! it on Ctrl-C or SIGTERM ([`Stop::Now`]), and the system closes it when the
//! parent dies, however it died (SIGKILL included), so no child outlives its
//! parent.

use std::ffi::OsString;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

pub use super::launch::Launch;
use crate::errln;
use crate::metrics::WalkMetrics;
use crate::run::PlantWalk;

/// What `gait run --json` prints, and what a parent reads of its child:
/// `{"walks":[...],"fell":false,"sim_time_s":17.5}` and the optional fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunJson {
    pub walks: Vec<WalkMetrics>,
    /// The robot fell, or the plant beside it (a bus fault is not a fall:
    /// see `fault`).
    pub fell: bool,
    /// Ctrl-C or SIGTERM stopped the run (its walk under way is marked
    /// `interrupted` too).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
    /// Why the run stopped early, if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fault: Option<String>,
    pub sim_time_s: f64,
    /// Robot mode: the bus's traffic and the servos' readings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<serde_json::Value>,
    /// With a plant: each walk as the plant lived it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<Vec<PlantWalk>>,
}

impl RunJson {
    /// The run's walks and time, nothing else.
    pub fn of_walks(walks: Vec<WalkMetrics>, fell: bool, sim_time_s: f64) -> RunJson {
        RunJson {
            walks,
            fell,
            interrupted: false,
            fault: None,
            sim_time_s,
            robot: None,
            plant: None,
        }
    }

    /// One line of JSON, without the newline.
    pub fn to_line(&self) -> String {
        // Plain data with string keys: serialising cannot fail.
        serde_json::to_string(self).expect("a run's JSON serialises")
    }

    /// Whether some plant walk fell.
    pub fn plant_fell(&self) -> bool {
        self.plant.iter().flatten().any(|w| w.fell)
    }
}

/// What one child run gave: its JSON, or why it could not run at all (the
/// child's stderr).
pub type RunResult = Result<RunJson, String>;

/// One child run: a gait file, its `--set` overrides, and arguments of its
/// own (a world, a `--source`) after the common ones.
#[derive(Debug, Clone, Default)]
pub struct Job {
    pub file: PathBuf,
    pub overrides: Vec<String>,
    pub args: Vec<OsString>,
    /// What messages call it (`variant 3 (kx=0.1)`); the file and its
    /// `--set`s if `None`.
    pub name: Option<String>,
}

impl Job {
    pub fn new(file: &Path, overrides: Vec<String>) -> Job {
        Job {
            file: file.to_path_buf(),
            overrides,
            args: Vec::new(),
            name: None,
        }
    }

    /// The same job, called `name` in messages.
    pub fn named(self, name: String) -> Job {
        Job {
            name: Some(name),
            ..self
        }
    }

    /// What messages call the job.
    pub fn describe(&self) -> String {
        self.name.clone().unwrap_or_else(|| {
            let mut s = self.file.display().to_string();
            for o in &self.overrides {
                s += &format!(" --set {o}");
            }
            s
        })
    }
}

/// The arguments every child run gets: the robot file, the world file, and
/// `--imu sim` if `imu_sim`.
pub fn common_args(robot: Option<&Path>, world: Option<&Path>, imu_sim: bool) -> Vec<OsString> {
    let mut args = Vec::new();
    for (flag, path) in [("--robot", robot), ("--world", world)] {
        if let Some(p) = path {
            args.push(flag.into());
            args.push(p.as_os_str().to_os_string());
        }
    }
    if imu_sim {
        args.push("--imu".into());
        args.push("sim".into());
    }
    args
}

/// What a batch does with its running children at Ctrl-C or SIGTERM. In
/// both, no new child starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// They stop at their next control period and report what they walked,
    /// marked interrupted (compare, sweep, converge).
    Now,
    /// They run to their end, in a process group of their own so a Ctrl-C
    /// at the terminal does not reach them (optimize: an evaluation is whole
    /// or not at all).
    Finish,
}

/// A child run with its wall time (start to exit) and the time it simulated.
#[derive(Debug)]
pub struct Timed {
    pub result: RunResult,
    pub wall: Duration,
}

impl Timed {
    /// Simulated time, s (0 for a run that did not run).
    pub fn sim_time_s(&self) -> f64 {
        self.result.as_ref().map_or(0.0, |r| r.sim_time_s)
    }
}

/// The `gait` binary this process is: children run the same version.
pub fn this_binary() -> Result<PathBuf, crate::Error> {
    std::env::current_exe().map_err(|error| crate::Error::Io {
        path: PathBuf::from("<gait binary>"),
        error,
    })
}

/// Runs every job in its own child (started as `launch` says), up to
/// `parallel` at a time, and calls
/// `done(i, &result)` as each finishes (from the thread that ran it, in the
/// order they finish). Returns the results in job order; a job that never
/// started (stopped by Ctrl-C first) is `None`.
pub fn run_jobs(
    exe: &Path,
    jobs: &[Job],
    common: &[OsString],
    parallel: usize,
    stop: Stop,
    launch: &Launch,
    done: &(dyn Fn(usize, &Timed) + Sync),
) -> Vec<Option<Timed>> {
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<Timed>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..parallel.clamp(1, jobs.len().max(1)) {
            scope.spawn(|| loop {
                if crate::interrupt::requested() {
                    break;
                }
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(job) = jobs.get(i) else { break };
                let start = Instant::now();
                let result = run_child(exe, job, common, stop, launch);
                let timed = Timed {
                    result,
                    wall: start.elapsed(),
                };
                done(i, &timed);
                *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(timed);
            });
        }
    });
    slots
        .into_iter()
        .map(|s| s.into_inner().unwrap_or_else(|e| e.into_inner()))
        .collect()
}

/// How often a parent looks at its running children (and its stop flag).
const POLL: Duration = Duration::from_millis(20);

/// Runs one job in a child and waits for it (see [`run_jobs`] for many).
/// Through a launcher, a child that gave no result (or one stopped from
/// outside, as `scancel` of its step stops it, while this process was not
/// stopped) is started again up to `launch.retries` times; then its error
/// says so, with the last attempt's reason.
pub fn run_child(
    exe: &Path,
    job: &Job,
    common: &[OsString],
    stop: Stop,
    launch: &Launch,
) -> RunResult {
    let Some(launcher) = &launch.launcher else {
        return run_once(exe, job, common, stop, None);
    };
    let mut attempt = 0;
    loop {
        let result = run_once(exe, job, common, stop, Some(launcher));
        if crate::interrupt::requested() {
            return result;
        }
        let reason = match result {
            Ok(r) if !r.interrupted => return Ok(r),
            Ok(_) => "it was stopped from outside (SIGTERM: its step cancelled?)".to_string(),
            Err(e) => e,
        };
        if attempt == launch.retries {
            return Err(format!(
                "the launcher lost it {} (--retries {}); the last time: {reason}",
                match attempt + 1 {
                    1 => "once".to_string(),
                    n => format!("{n} times"),
                },
                launch.retries
            ));
        }
        attempt += 1;
        errln!(
            "warning: the launcher lost {}: {reason}; retry {attempt} of {}",
            job.describe(),
            launch.retries
        );
    }
}

/// One attempt at a job: `exe` (behind the launcher's words, if any) with
/// the job's arguments.
fn run_once(
    exe: &Path,
    job: &Job,
    common: &[OsString],
    stop: Stop,
    launcher: Option<&super::launch::Launcher>,
) -> RunResult {
    let mut cmd = match launcher {
        Some(l) => {
            let mut cmd = Command::new(&l.program);
            cmd.args(&l.args).arg(exe);
            cmd
        }
        None => Command::new(exe),
    };
    let program = launcher.map_or(exe, |l| l.program.as_path());
    if stop == Stop::Finish {
        std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
    }
    cmd.arg("run").arg(&job.file).arg("--json").arg("--child");
    for o in &job.overrides {
        cmd.arg("--set").arg(o);
    }
    cmd.args(common).args(&job.args);
    cmd.stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", program.display()))?;
    let (stdout, stderr) = (read_all(&mut child, true), read_all(&mut child, false));
    // The pipe the child watches: kept open until the child is done or told
    // to stop.
    let mut watched = child.stdin.take();
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break Some(status),
            Ok(None) => {}
            Err(_) => break None,
        }
        if stop == Stop::Now && crate::interrupt::requested() {
            watched = None;
        }
        std::thread::sleep(POLL);
    };
    drop(watched);
    let stdout = stdout.join().unwrap_or_default();
    let stderr = stderr.join().unwrap_or_default();
    match serde_json::from_slice::<RunJson>(trim(&stdout)) {
        Ok(r) => Ok(r),
        Err(_) => {
            let err = String::from_utf8_lossy(&stderr).trim_end().to_string();
            Err(match (err.is_empty(), status) {
                // The launcher's words and the child's on one line, then
                // how it ended.
                (false, Some(s)) if launcher.is_some() => {
                    let lines: Vec<&str> = err
                        .lines()
                        .map(str::trim)
                        .filter(|l| !l.is_empty())
                        .collect();
                    format!("{} ({s})", lines.join(" | "))
                }
                (false, _) => err,
                (true, Some(s)) => format!("the child run ended ({s}) and printed nothing"),
                (true, None) => "the child run could not be waited for".into(),
            })
        }
    }
}

/// A thread that reads the child's stdout (or stderr) to its end, so the
/// child never blocks on a full pipe.
fn read_all(child: &mut Child, stdout: bool) -> std::thread::JoinHandle<Vec<u8>> {
    let mut pipe: Option<Box<dyn Read + Send>> = if stdout {
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>)
    } else {
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>)
    };
    std::thread::spawn(move || {
        let mut bytes = Vec::new();
        if let Some(p) = pipe.as_mut() {
            let _ = p.read_to_end(&mut bytes);
        }
        bytes
    })
}

fn trim(bytes: &[u8]) -> &[u8] {
    let end = bytes
        .iter()
        .rposition(|b| !b.is_ascii_whitespace())
        .map_or(0, |i| i + 1);
    let start = bytes[..end]
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(end);
    &bytes[start..end]
}
