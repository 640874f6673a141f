//! `gait run`: check the command line and the file, build the run (the
//! rig: the engine and, beside it, a plant or the robot's servos), run it
//! with its outputs streaming, then report: warnings, the fault if any,
//! Table 2 (or JSON), the profile.

use std::cell::RefCell;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

use super::args::{RobotArg, RunCmd};
use super::common::{compile, place, print};
use crate::batch::child::RunJson;
use crate::input::files::{AtomicFile, Io, Overwrite};
use crate::lang;
use crate::report::{self, plot::Points, trace::Csv, view::Frames};
use crate::rig::{Ran, Rig};
use crate::run::{Fault, Outcome, Profile, RunReport};
use crate::{engine, Error};

pub(super) fn run_file(cmd: RunCmd) -> Result<(), Error> {
    let (robot_file, port) = RobotArg::split(cmd.robot.clone());
    usage(&cmd, port.as_deref())?;
    let opts = lang::Options {
        robot: robot_file.or_else(|| cmd.robot_file.clone()),
        overrides: cmd.set.clone(),
        source: cmd.source.clone(),
    };
    let config = cmd.rig.config(port.clone(), cmd.profile)?;
    let (analysis, program) = compile(&cmd.file, &opts)?;
    let inputs = analysis.input_files();
    program_io(&inputs, cmd.source.as_deref())
        .input_if("the world file", cmd.rig.world.path.as_deref())
        .output("--trace", cmd.trace.as_deref())
        .output("--plot", cmd.plot.as_deref())
        .output("--view", cmd.view.as_deref())
        .check()
        .map_err(Error::Usage)?;
    let world = &config.world;
    let seed = engine::first_settings(&program).seed;
    warn_unused_world(
        world,
        seed,
        config.with_plant() && cmd.rig.imu == crate::hw::imu::ImuSpec::Sim,
    );
    let wall = Instant::now();
    let mut rig = Rig::build(&program, &analysis.robot, &config)?;
    // The outputs are opened before the robot stands up: a path that
    // cannot be written stops nothing mid-walk.
    let paths = [cmd.trace.as_ref(), cmd.plot.as_ref(), cmd.view.as_ref()];
    let outputs = Outputs::attach(&mut rig.engine, paths, &program)?;
    rig.start(&analysis.robot)?;
    let period = rig.engine.control_period();
    crate::interrupt::catch();
    if cmd.child {
        crate::interrupt::watch_parent();
    }
    rig.stop_on(&crate::interrupt::STOP);
    // Robot mode sits down and turns the torque off after a walk, and after
    // a fault holds or turns it off: reported after the results, which are
    // never lost.
    let ran = rig.run();
    let report = &ran.report;
    let run_time = wall.elapsed();
    let output_start = Instant::now();
    let safe_pose = cmd.rig.on_fault.outcome();
    let robot_mode = config.robot_mode();
    let fault = fault_message(report, &analysis.sources, robot_mode, safe_pose);
    warn(report, &analysis.sources);
    // The outputs first: a trace ends at a fault, and is kept.
    let note = match (&port, config.with_plant()) {
        (Some(p), _) => format!("robot mode on {}: the model beside the robot", p),
        (None, true) => format!(
            "the controller's model, on the flat floor; the plant walked the world {}",
            world.name
        ),
        (None, false) => String::new(),
    };
    outputs.finish(&ViewContext {
        title: cmd.file.display().to_string(),
        robot: &analysis.robot,
        world: &config.model_world().with_seed(seed),
        program: &program,
        period,
        note,
    })?;
    print(&results(&cmd, &ran, fault.clone()))?;
    if let Some(p) = &report.profile {
        let output = output_start.elapsed();
        crate::err!("{}", profile_text(p, report.sim_time, run_time, output));
        if let Some(cost) = &ran.bus_cost {
            crate::errln!("{cost}");
        }
    }
    if cmd.stats {
        if let Some(stats) = &ran.robot_stats {
            crate::errln!("{}", timing_text(stats));
        }
    }
    exit_of(&ran, fault, safe_pose)
}

/// What the command line asks that makes no sense together, before
/// anything is read: robot-mode options without the robot, a mode word
/// taken for the gait file.
fn usage(cmd: &RunCmd, port: Option<&str>) -> Result<(), Error> {
    if port.is_none() && cmd.robot_file.is_some() {
        return Err(Error::Usage(
            "--robot-file is for robot mode (--robot PORT); in simulation give the \
             description as --robot FILE.toml"
                .into(),
        ));
    }
    let word = cmd.file.to_str().unwrap_or_default();
    if cmd.rig.realtime == Some(crate::hw::realtime::Realtime::Try)
        && ["try", "require"].contains(&word)
        && !cmd.file.exists()
    {
        return Err(Error::Usage(format!(
            "`{word}` was read as the gait file: did you mean --realtime={word}? (--realtime \
             takes its mode after `=`)"
        )));
    }
    if port.is_none() && (cmd.stats || cmd.rig.realtime.is_some()) {
        let flag = if cmd.stats { "--stats" } else { "--realtime" };
        return Err(Error::Usage(format!(
            "{flag} is for robot mode (--robot PORT): it is about the control loop's \
             timing on the robot; a simulation's is --profile"
        )));
    }
    Ok(())
}

/// `--stats`: how late the control periods started, and the overruns.
pub(super) fn timing_text(stats: &serde_json::Value) -> String {
    let l = &stats["lateness"];
    let ms = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    format!(
        "timing: {} periods; started late by median {:.3} ms, p99 {:.3} ms, largest {:.3} ms; \
         {} overran (worst {:.3} ms)",
        l["periods"],
        ms(&l["median_ms"]),
        ms(&l["p99_ms"]),
        ms(&l["max_ms"]),
        stats["overruns"],
        ms(&stats["worst_overrun_ms"])
    )
}

/// Warns of what the world gives and this run does not use: a seed
/// without rough ground, an [imu] when the plant's IMU is not read.
fn warn_unused_world(world: &crate::world::World, seed: u64, imu_read: bool) {
    if seed != 0 && !world.is_rough() {
        crate::errln!(
            "warning: `seed {seed}` does nothing: the world `{}` has no rough ground",
            world.name
        );
    }
    if world.imu != crate::world::ImuError::default() && !imu_read {
        crate::errln!(
            "warning: the world `{}` gives an [imu]: that is the plant's IMU, read with a plant \
             (`plant = true` or --plant) and --imu sim; this run does not read it",
            world.name
        );
    }
}

/// How the run ends, once its results are out: a failed sit-down, the
/// fault (an interruption is not an error), or success.
pub(super) fn exit_of(
    ran: &Ran,
    fault: Option<String>,
    safe_pose: impl std::fmt::Display,
) -> Result<(), Error> {
    if let Err(e) = &ran.shutdown {
        return Err(Error::Hardware(format!(
            "{e} while sitting down; {safe_pose}"
        )));
    }
    match fault {
        Some(f) if ran.report.outcome.interrupted() => {
            crate::errln!("{f}");
            Err(Error::Reported(ran.exit_code()))
        }
        Some(f) => {
            crate::errln!("error: {f}");
            Err(Error::Reported(ran.exit_code()))
        }
        None => Ok(()),
    }
}

/// The files a program was read from, as the inputs of a command's [`Io`]
/// check: the gait file, the files it `use`s, the robot file, and a
/// `--source` text.
pub(super) fn program_io(inputs: &[PathBuf], source: Option<&Path>) -> Io {
    let mut io = Io::new();
    for (k, f) in inputs.iter().enumerate() {
        let what = if k == 0 {
            format!("the gait file {}", f.display())
        } else {
            format!("{}, read by the program", f.display())
        };
        io = io.input(what, f);
    }
    if let Some(s) = source {
        io = io.input("the --source file", s);
    }
    io
}

/// `--trace`, `--plot` and `--view`: sinks the engine hands every row to as
/// the run goes, so memory does not grow with the walk (the view's frames
/// are bounded). Each output file is opened (a temporary beside it) before
/// the run, so a path that cannot be written stops nothing mid-walk.
pub(super) struct Outputs {
    trace: Option<(PathBuf, Rc<RefCell<Csv<AtomicFile>>>)>,
    plot: Option<(PathBuf, AtomicFile, Rc<RefCell<Points>>)>,
    view: Option<(PathBuf, AtomicFile, Rc<RefCell<Frames>>)>,
}

impl Outputs {
    /// `paths`: the trace, the plot and the view, where asked for.
    pub(super) fn attach(
        engine: &mut engine::Engine,
        paths: [Option<&PathBuf>; 3],
        program: &lang::Program,
    ) -> Result<Outputs, Error> {
        let [trace, plot, view] = paths;
        let open = |path: &PathBuf| {
            AtomicFile::create(path, Overwrite::Yes).map_err(|e| Error::file(path, e))
        };
        let mut sinks: Vec<Box<dyn crate::run::TraceSink>> = Vec::new();
        let trace = match trace {
            Some(path) => {
                let places = report::trace::places(program);
                let csv = Rc::new(RefCell::new(Csv::with_places(open(path)?, places)));
                sinks.push(Box::new(Rc::clone(&csv)));
                Some((path.clone(), csv))
            }
            None => None,
        };
        let plot = match plot {
            Some(path) => {
                let points = Rc::new(RefCell::new(Points::new(engine.windows())));
                sinks.push(Box::new(Rc::clone(&points)));
                Some((path.clone(), open(path)?, points))
            }
            None => None,
        };
        let view = match view {
            Some(path) => {
                let frames = Rc::new(RefCell::new(Frames::new()));
                sinks.push(Box::new(Rc::clone(&frames)));
                Some((path.clone(), open(path)?, frames))
            }
            None => None,
        };
        if !sinks.is_empty() {
            engine.set_trace_sink(Box::new(sinks));
        }
        Ok(Outputs { trace, plot, view })
    }

    /// Writes what was collected: the trace renamed into place, the plot,
    /// the view.
    pub(super) fn finish(self, view: &ViewContext) -> Result<(), Error> {
        if let Some((path, csv)) = self.trace {
            let csv = Rc::try_unwrap(csv)
                .map_err(|_| ())
                .expect("the engine is gone")
                .into_inner();
            let file = csv.finish().map_err(|e| Error::Io {
                path: path.clone(),
                error: e,
            })?;
            file.commit().map_err(|e| Error::file(&path, e))?;
        }
        if let Some((path, file, points)) = self.plot {
            let svg = report::plot::svg_of(&points.borrow()).map_err(|e| Error::Io {
                path: path.clone(),
                error: std::io::Error::other(e),
            })?;
            write_into(&path, file, svg.as_bytes())?;
        }
        if let Some((path, file, frames)) = self.view {
            let frames = frames.borrow();
            if let Some(w) = frames.dropped_warning() {
                crate::errln!("{w}");
            }
            let places = report::trace::places(view.program);
            let page = report::view::html(
                &frames,
                &report::view::Context {
                    title: &view.title,
                    robot: view.robot,
                    world: view.world,
                    places: &places,
                    period: view.period,
                    note: &view.note,
                },
            );
            write_into(&path, file, page.as_bytes())?;
        }
        Ok(())
    }
}

/// `bytes` into an output opened before the run, renamed into place.
fn write_into(path: &Path, mut file: AtomicFile, bytes: &[u8]) -> Result<(), Error> {
    file.write_all(bytes).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        error: e,
    })?;
    file.commit().map_err(|e| Error::file(path, e))
}

/// What the view says besides the frames.
pub(super) struct ViewContext<'a> {
    pub(super) title: String,
    pub(super) robot: &'a crate::robot::Robot,
    pub(super) world: &'a crate::world::World,
    pub(super) program: &'a lang::Program,
    pub(super) period: f64,
    /// Where the walk was: robot mode's port, a plant's world.
    pub(super) note: String,
}

/// The out-of-reach targets, the targets faster than the servos and the
/// chattering feet of the walks.
pub(super) fn warn(report: &RunReport, sources: &lang::Sources) {
    for (leg, span, why) in &report.clamps {
        crate::errln!(
            "warning: leg {leg}'s target was out of reach in the phase at {} and was clamped: {why}",
            place(sources, *span)
        );
    }
    for w in &report.walks {
        for warning in [w.speed_warning(), w.chatter_warning()]
            .into_iter()
            .flatten()
        {
            crate::errln!("{warning}");
        }
    }
}

/// Why the run stopped early, if it did. In robot mode every way a run can
/// stop early leaves the servos holding (or limp): the message says which.
pub(super) fn fault_message(
    report: &RunReport,
    sources: &lang::Sources,
    robot_mode: bool,
    safe_pose: &str,
) -> Option<String> {
    let after = if robot_mode {
        format!("; {safe_pose}")
    } else {
        String::new()
    };
    match &report.outcome {
        Outcome::Completed => None,
        Outcome::Fault {
            t,
            fault: Fault::Interrupted(why),
        } => Some(format!(
            "{why} at t = {t:.2} s: the walk under way is reported as interrupted, \
             and every output is kept{after}"
        )),
        // The plant's message carries the time it fell.
        Outcome::Fault {
            fault: Fault::Plant(why),
            ..
        } => Some(why.clone()),
        Outcome::Fault { t, fault } => Some(if robot_mode {
            format!("robot fault at t = {t:.2} s: {fault}{after}")
        } else {
            format!("fault at t = {t:.2} s: {fault}")
        }),
        Outcome::Fell {
            t, reason, span, ..
        } => {
            let at = span
                .map(|s| format!(" in the phase at {}", place(sources, s)))
                .unwrap_or_default();
            Some(if robot_mode {
                format!("robot fault at t = {t:.2} s: the model fell{at}: {reason}{after}")
            } else {
                format!("the robot fell at t = {t:.2} s{at}: {reason}")
            })
        }
    }
}

/// Table 2, or the JSON of `--json`.
fn results(cmd: &RunCmd, ran: &Ran, fault: Option<String>) -> String {
    let report = &ran.report;
    let plant = ran.plant.as_deref();
    if !cmd.json {
        // A program with no walk was warned of at check time: no empty table.
        let mut s = String::new();
        if !report.walks.is_empty() {
            s = report::table(&report.walks, false);
        }
        if let Some(p) = plant.filter(|p| !p.is_empty()) {
            s.push_str(&report::plant_table(p));
        }
        return s;
    }
    run_json(ran, fault).to_line() + "\n"
}

/// What `--json` says of a run (gait run's, and the start of gait drive's).
pub(super) fn run_json(ran: &Ran, fault: Option<String>) -> RunJson {
    let report = &ran.report;
    RunJson {
        walks: report.walks.clone(),
        fell: ran.fell(),
        interrupted: report.outcome.interrupted(),
        fault,
        sim_time_s: report.sim_time,
        robot: ran.robot_stats.clone(),
        plant: ran.plant.clone(),
    }
}

/// `--profile`: time per stage, the real-time factor, peak memory.
fn profile_text(p: &Profile, sim_time: f64, run_time: Duration, output: Duration) -> String {
    let per = |d: Duration, n: u64| d.as_secs_f64() * 1e6 / n.max(1) as f64;
    let total = run_time.as_secs_f64();
    let other = run_time.saturating_sub(p.total());
    let mut s = format!(
        "profile: {sim_time:.2} s simulated in {total:.3} s wall, real-time factor {:.1}\n  \
         collide {:>8.3} s  ({:.2} us/step)\n  \
         step    {:>8.3} s  ({:.2} us/step)\n  \
         power   {:>8.3} s  ({:.2} us/step: the joints' power, from the servo law)\n  \
         control {:>8.3} s  ({:.2} us/period)\n  \
         trace   {:>8.3} s  (rows to --trace and --plot)\n  \
         other   {:>8.3} s  (model build, IMU, servo bus, the rest of the loop)\n  \
         output  {:>8.3} s\n",
        sim_time / total,
        p.collide.as_secs_f64(),
        per(p.collide, p.physics_steps),
        p.step.as_secs_f64(),
        per(p.step, p.physics_steps),
        p.power.as_secs_f64(),
        per(p.power, p.physics_steps),
        p.control.as_secs_f64(),
        per(p.control, p.periods),
        p.trace.as_secs_f64(),
        other.as_secs_f64(),
        output.as_secs_f64()
    );
    if let Some(kb) = peak_memory_kb() {
        s += &format!("  peak memory {:.1} MB\n", kb as f64 / 1024.0);
    }
    s
}

/// The process's peak resident memory (Linux's VmHWM), KiB.
fn peak_memory_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
