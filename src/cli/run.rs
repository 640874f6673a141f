//! `gait run`: check the file, build the engine (and, in robot mode, the
//! link to the servos), run it with its outputs streaming, then report:
//! warnings, the fault if any, Table 2 (or JSON), the profile.

use std::cell::RefCell;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

use super::args::{RobotArg, RunCmd};
use super::robot::{robot_up, sit_pose};
use super::{compile, place, print};
use crate::batch::child::RunJson;
use crate::files::{AtomicFile, Io, Overwrite};
use crate::hw::robot::ServoBus;
use crate::lang;
use crate::report::{self, plot::Points, trace::Csv, view::Frames};
use crate::run::{Fault, Outcome, Profile, RunReport};
use crate::{engine, Error};

type Link = Rc<RefCell<dyn ServoBus>>;

pub(super) fn run_file(cmd: RunCmd) -> Result<(), Error> {
    let (robot_file, port) = RobotArg::split(cmd.robot.clone());
    let opts = lang::Options {
        robot: robot_file,
        overrides: cmd.set.clone(),
        source: cmd.source.clone(),
    };
    if port.is_some() && cmd.world.path.is_some() {
        return Err(Error::Usage(
            "--world is for the simulated robot; in robot mode the world is the real one".into(),
        ));
    }
    let world = super::load_world(cmd.world.path.as_deref())?;
    if port.is_some() && cmd.plant {
        return Err(Error::Usage(
            "--plant is for the simulated robot; in robot mode the plant is the real one".into(),
        ));
    }
    let (analysis, program) = compile(&cmd.file, &opts)?;
    let inputs = analysis.input_files();
    program_io(&inputs, cmd.source.as_deref())
        .input_if("the world file", cmd.world.path.as_deref())
        .output("--trace", cmd.trace.as_deref())
        .output("--plot", cmd.plot.as_deref())
        .output("--view", cmd.view.as_deref())
        .check()
        .map_err(Error::Usage)?;
    let seed = engine::first_settings(&program).seed;
    if seed != 0 && !world.is_rough() {
        crate::errln!(
            "warning: `seed {seed}` does nothing: the world `{}` has no rough ground",
            world.name
        );
    }
    let wall = Instant::now();
    let run_opts = engine::RunOptions {
        trace: false,
        profile: cmd.profile,
    };
    let with_plant = cmd.plant || world.plant;
    let imu_read = with_plant && cmd.imu == crate::hw::imu::ImuSpec::Sim;
    if world.imu != crate::world::ImuError::default() && !imu_read {
        crate::errln!(
            "warning: the world `{}` gives an [imu]: that is the plant's IMU, read with a plant \
             (`plant = true` or --plant) and --imu sim; this run does not read it",
            world.name
        );
    }
    // With a plant, the controller's model is the paper's: on the flat floor.
    let model_world = if with_plant {
        crate::world::World::flat()
    } else {
        world.clone()
    };
    let mut engine = engine::Engine::new_in(&program, &analysis.robot, &model_world, run_opts)?;
    let plant = if with_plant {
        Some(attach_plant(
            &mut engine,
            &program,
            &analysis.robot,
            &world,
            &cmd,
        )?)
    } else {
        None
    };
    let on_bus = match cmd.imu {
        crate::hw::imu::ImuSpec::Bus { id } => Some(id),
        _ => None,
    };
    if on_bus.is_some() && port.is_none() {
        return Err(Error::Usage(
            "--imu bus is a device on the servo bus: it needs robot mode (--robot PORT)".into(),
        ));
    }
    if plant.is_none() && on_bus.is_none() {
        if let Some(imu) = crate::hw::imu::open(&cmd.imu).map_err(Error::Hardware)? {
            engine.set_imu(imu);
        }
    }
    let outputs = Outputs::attach(&mut engine, &cmd, &program)?;
    let link: Option<Link> = match &port {
        Some(port) => {
            let (link, imu) = robot_up(port, &analysis.robot, &engine, &cmd)?;
            if let Some(imu) = imu {
                engine.set_imu(Box::new(imu));
            }
            Some(link)
        }
        None => None,
    };
    if let Some(l) = &link {
        let l = Rc::clone(l);
        engine.set_hook(Box::new(move |targets| {
            l.borrow_mut()
                .period(targets)
                .map(Some)
                .map_err(crate::run::Fault::from)
        }));
    }
    let period = engine.control_period();
    crate::interrupt::catch();
    if cmd.child {
        crate::interrupt::watch_parent();
    }
    engine.stop_on(&crate::interrupt::STOP);
    let report = engine.run();
    // Sit down and turn the torque off after a walk; after a fault, hold
    // or turn it off. Reported after the results, which are never lost.
    let shutdown = link.as_ref().map_or(Ok(()), |l| {
        shut_down(&mut *l.borrow_mut(), &report, &analysis.robot)
    });
    let run_time = wall.elapsed();
    let output_start = Instant::now();
    let safe_pose = cmd.on_fault.outcome();
    let fault = fault_message(&report, &analysis.sources, link.is_some(), safe_pose);
    warn(&report, &analysis.sources);
    // The outputs first: a trace ends at a fault, and is kept.
    let note = match (&port, with_plant) {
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
        world: &model_world.with_seed(seed),
        program: &program,
        period,
        note,
    })?;
    let plant_walks = plant.as_ref().map(|p| p.borrow().walks());
    print(&results(
        &cmd,
        &report,
        fault.clone(),
        link.as_ref(),
        plant_walks.as_deref(),
    ))?;
    if let Some(p) = &report.profile {
        let output = output_start.elapsed();
        crate::err!("{}", profile_text(p, report.sim_time, run_time, output));
        if let Some(l) = &link {
            crate::errln!("{}", l.borrow().bus_cost());
        }
    }
    shutdown.map_err(|e| Error::Hardware(format!("{e} while sitting down; {safe_pose}")))?;
    match fault {
        Some(f) if report.outcome.interrupted() => {
            crate::errln!("{f}");
            Err(Error::Reported(report.outcome.exit_code(link.is_some())))
        }
        Some(f) => {
            crate::errln!("error: {f}");
            Err(Error::Reported(report.outcome.exit_code(link.is_some())))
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

fn shut_down(
    link: &mut dyn ServoBus,
    report: &RunReport,
    robot: &crate::robot::Robot,
) -> Result<(), String> {
    if report.outcome != Outcome::Completed {
        link.on_fault();
        return Ok(());
    }
    let done = link.shut_down(&sit_pose(robot)).map_err(|e| e.to_string());
    if done.is_err() {
        link.on_fault();
    }
    done
}

/// `--trace`, `--plot` and `--view`: sinks the engine hands every row to as
/// the run goes, so memory does not grow with the walk (the view's frames
/// are bounded). Each output file is opened (a temporary beside it) before
/// the run, so a path that cannot be written stops nothing mid-walk.
struct Outputs {
    trace: Option<(PathBuf, Rc<RefCell<Csv<AtomicFile>>>)>,
    plot: Option<(PathBuf, AtomicFile, Rc<RefCell<Points>>)>,
    view: Option<(PathBuf, AtomicFile, Rc<RefCell<Frames>>)>,
}

impl Outputs {
    fn attach(
        engine: &mut engine::Engine,
        cmd: &RunCmd,
        program: &lang::Program,
    ) -> Result<Outputs, Error> {
        let open = |path: &PathBuf| {
            AtomicFile::create(path, Overwrite::Yes).map_err(|e| Error::file(path, e))
        };
        let mut sinks: Vec<Box<dyn crate::run::TraceSink>> = Vec::new();
        let trace = match &cmd.trace {
            Some(path) => {
                let places = report::trace::places(program);
                let csv = Rc::new(RefCell::new(Csv::with_places(open(path)?, places)));
                sinks.push(Box::new(Rc::clone(&csv)));
                Some((path.clone(), csv))
            }
            None => None,
        };
        let plot = match &cmd.plot {
            Some(path) => {
                let points = Rc::new(RefCell::new(Points::new(engine.windows())));
                sinks.push(Box::new(Rc::clone(&points)));
                Some((path.clone(), open(path)?, points))
            }
            None => None,
        };
        let view = match &cmd.view {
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
    fn finish(self, view: &ViewContext) -> Result<(), Error> {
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
struct ViewContext<'a> {
    title: String,
    robot: &'a crate::robot::Robot,
    world: &'a crate::world::World,
    program: &'a lang::Program,
    period: f64,
    /// Where the walk was: robot mode's port, a plant's world.
    note: String,
}

/// The out-of-reach targets and chattering feet of the walks.
fn warn(report: &RunReport, sources: &lang::Sources) {
    for (leg, span, why) in &report.clamps {
        crate::errln!(
            "warning: leg {leg}'s target was out of reach in the phase at {} and was clamped: {why}",
            place(sources, *span)
        );
    }
    for w in &report.walks {
        if let Some(warning) = w.chatter_warning() {
            crate::errln!("{warning}");
        }
    }
}

/// Why the run stopped early, if it did. In robot mode every way a run can
/// stop early leaves the servos holding (or limp): the message says which.
fn fault_message(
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
fn results(
    cmd: &RunCmd,
    report: &RunReport,
    fault: Option<String>,
    link: Option<&Link>,
    plant: Option<&[crate::plant::PlantWalk]>,
) -> String {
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
    let robot = link.map(|l| serde_json::to_value(l.borrow().stats()).expect("stats serialise"));
    let j = RunJson {
        walks: report.walks.clone(),
        fell: report.outcome.fell() || plant.is_some_and(|p| p.iter().any(|w| w.fell)),
        interrupted: report.outcome.interrupted(),
        fault,
        sim_time_s: report.sim_time,
        robot,
        plant: plant.map(<[_]>::to_vec),
    };
    j.to_line() + "\n"
}

/// Puts `world` in a plant beside the engine's model: the targets go to it
/// every period (step 11's hook), and with `--imu sim` its IMU is step 1's.
fn attach_plant(
    engine: &mut engine::Engine,
    program: &lang::Program,
    robot: &crate::robot::Robot,
    world: &crate::world::World,
    cmd: &RunCmd,
) -> Result<crate::plant::SharedPlant, Error> {
    use crate::hw::imu::ImuSpec;
    let first = engine::first_settings(program);
    let walks: Vec<_> = engine
        .windows()
        .iter()
        .cloned()
        .zip(program.walks())
        .map(|(window, w)| {
            let s = &w.settings;
            crate::plant::PlantWalkPlan {
                window,
                heading: s.heading,
                settle: s.settle,
                push: crate::plant::Push {
                    force: s.push,
                    at: s.push_at,
                    duration: s.push_duration,
                    direction: s.push_direction,
                },
            }
        })
        .collect();
    let plant = crate::plant::Plant::new(
        robot,
        &engine::sim_settings(program),
        &world.with_seed(first.seed),
        engine.control_period(),
        &walks,
    )?;
    let plant = Rc::new(RefCell::new(plant));
    // The walks' pushes push the plant; the model knows of them only what
    // the IMU tells it.
    engine.set_push_model(false);
    let p = Rc::clone(&plant);
    engine.set_hook(Box::new(move |targets| {
        p.borrow_mut()
            .period(targets)
            .map(Some)
            .map_err(crate::run::Fault::Plant)
    }));
    match cmd.imu {
        ImuSpec::None => {}
        ImuSpec::Sim => engine.set_imu(Box::new(crate::plant::PlantImu::new(Rc::clone(&plant)))),
        _ => {
            return Err(Error::Usage(
                "with --plant, --imu is `sim` (the plant's IMU) or `none`".into(),
            ))
        }
    }
    Ok(plant)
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
