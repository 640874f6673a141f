//! The `gait` command line: arguments are parsed by clap, turned into a
//! command, run, and every error is printed once and mapped to an exit code.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use crate::error::exit;
use crate::lang;
use crate::robot::{Robot, SimSettings};
use crate::Error;
use crate::{engine, report};
use std::time::Instant;

mod batch;
mod robot;

use batch::{compare, sweep, CompareArgs, SweepArgs};
use robot::{emulate, robot_up, servos, sit_pose, stand_robot, BusArgs, StandArgs};

#[derive(Debug, Parser)]
#[command(
    name = "gait",
    version,
    about = "A gait scripting interpreter for six-legged robots, balanced by an ODE model",
    after_help = "Exit codes: 0 success; 1 the gait program has errors or the walk failed; \
                  2 usage, I/O, robot file or hardware error."
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Check gait files: syntax, names, units, legs, support polygon and reach.
    #[command(
        after_help = "Examples:\n  gait check gaits/*.gait\n  gait check --phases gaits/tripod.gait\n\n\
        Prints the diagnostics on stderr and one line per file. Exit code 0 when no file\n\
        has errors (warnings allowed), 1 when one has, 2 when a file cannot be read."
    )]
    Check {
        /// Gait files to check.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<PathBuf>,
        /// Also print each file's compiled phase table.
        #[arg(long)]
        phases: bool,
        /// Robot description (TOML) to check against, instead of the file's `robot`.
        #[arg(long, value_name = "FILE")]
        robot: Option<PathBuf>,
        /// Override a setting of every gait, e.g. --set stride=20mm (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Run a gait program on the simulated robot (or the real one) and print Table 2 per walk.
    #[command(after_help = "Examples:\n  gait run gaits/tripod.gait\n  \
        gait run gaits/tripod.gait --set kx=0.1 --json\n  \
        gait run gaits/tripod.gait --trace tripod.csv --plot tripod.svg --profile\n\n\
        The robot stands up, runs the program, and holds each walk's last stance for\n\
        `settle` before measuring its distance. Exit code 1 when the gait file has\n\
        errors or the simulated robot falls (the trace is still written), 2 for usage,\n\
        I/O or hardware, and in robot mode (--robot PORT) for every fault: the bus, a servo,\n\
        the IMU, the model falling, Ctrl-C (the servos hold, or go limp).\n\
        JSON schema: see the README.")]
    Run {
        /// The gait program.
        #[arg(value_name = "FILE")]
        file: PathBuf,
        /// Override a setting of every gait, e.g. --set kx=0.1 (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// A robot description (a FILE.toml, instead of the file's `robot`), or the
        /// serial PORT of the real robot's servo bus (robot mode, e.g. /dev/ttyUSB0).
        #[arg(long, value_name = "FILE.toml|PORT")]
        robot: Option<String>,
        #[command(flatten)]
        bus: BusArgs,
        /// Robot mode: on a fault, hold the last pose or turn the torque off.
        #[arg(long, value_enum, default_value = "hold")]
        on_fault: crate::hw::robot::OnFault,
        /// Where the trunk's measured roll and pitch come from (step 1): none (the
        /// model's own), sim (an IMU simulated on the model), or an MPU on Linux I2C,
        /// mpu6050:/dev/i2c-N[@0xAA] or mpu9150:... (a build with --features mpu).
        #[arg(long, value_name = "SOURCE", default_value = "none")]
        imu: crate::hw::imu::ImuSpec,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
        /// Write one CSV row per control period.
        #[arg(long, value_name = "OUT.csv")]
        trace: Option<PathBuf>,
        /// Write an SVG plot of the error over each walk and over one cycle, each
        /// above a footfall diagram (when each foot was on the ground).
        #[arg(long, value_name = "OUT.svg")]
        plot: Option<PathBuf>,
        /// Print the time spent in collision, step, control and output.
        #[arg(long)]
        profile: bool,
    },
    /// Run several gait programs and compare their walks, in Table 2's layout.
    #[command(
        after_help = "Examples:\n  gait compare gaits/tripod.gait gaits/standard-tripod.gait --paper\n  \
        gait compare gaits/*.gait --write-baseline base.json\n  \
        gait compare gaits/*.gait --baseline base.json --tolerance 2\n  \
        gait compare shard-0.jsonl shard-1.jsonl      (merge `gait sweep --json` shards)\n\n\
        With --baseline, exits 1 and names every metric that drifted past the tolerance,\n\
        every walk of the baseline that did not run (missing:) and every walk run that is\n\
        not in it (new:). Walks match by gait and file name, however the path is typed."
    )]
    Compare {
        /// Gait programs to run (each in its own simulation, in parallel), and
        /// `gait sweep --json` outputs (.jsonl) to read, in variant order.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<PathBuf>,
        /// Put the paper's measured Table 2 rows beside the simulated ones.
        #[arg(long)]
        paper: bool,
        /// Compare every metric with this stored baseline.
        #[arg(long, value_name = "FILE")]
        baseline: Option<PathBuf>,
        /// Store the walks as a baseline (replacing FILE, through a temporary file).
        #[arg(long, value_name = "FILE")]
        write_baseline: Option<PathBuf>,
        /// Allowed drift from the baseline, in percent of each metric.
        #[arg(long, default_value_t = 5.0, value_name = "PCT")]
        tolerance: f64,
        /// Print the walks as JSON (as `gait run --json`, all files together).
        #[arg(long)]
        json: bool,
        /// Order the walks by a metric, e.g. mean_error_mm (`-` first: descending;
        /// walks that fell come last).
        #[arg(long, value_name = "[-]METRIC", allow_hyphen_values = true)]
        sort: Option<crate::compare::SortKey>,
        /// Override a setting of every gait (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Robot description (TOML), instead of each file's `robot`.
        #[arg(long, value_name = "FILE")]
        robot: Option<PathBuf>,
    },
    /// Run one gait file over every combination of some settings' values, in parallel.
    #[command(
        after_help = "Examples:\n  gait sweep gaits/tripod.gait --vary kx=0.02,0.05,0.1 --vary ky=0.02,0.05,0.1\n  \
        gait sweep gaits/tripod.gait --vary stride=20mm..40mm/5 --json > stride.jsonl\n  \
        gait sweep gaits/tripod.gait --vary kx=0.01..0.15/15 --shard $SLURM_ARRAY_TASK_ID/8 --json > kx-$SLURM_ARRAY_TASK_ID.jsonl\n  \
        gait compare kx-*.jsonl\n\n\
        Variant k (from 0, the first --vary varying slowest) runs on shard k mod N.\n\
        Every variant is checked before any runs: exit 1 if one has errors. A variant\n\
        that falls is a result (FELL in the table, \"fell\" in its JSON), not a failure.\n\
        JSON: one line per variant, {index, label, set, walks, fault?, error?}."
    )]
    Sweep {
        /// The gait program.
        #[arg(value_name = "FILE")]
        file: PathBuf,
        /// A setting and its values: NAME=V1,V2,... or NAME=FROM..TO/COUNT (repeatable).
        #[arg(long = "vary", value_name = "NAME=VALUES", required = true)]
        vary: Vec<crate::sweep::Axis>,
        /// Override a setting in every variant (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Robot description (TOML), instead of the file's `robot`.
        #[arg(long, value_name = "FILE")]
        robot: Option<PathBuf>,
        /// Run only shard I of N (0 <= I < N): the variants k with k mod N = I.
        #[arg(long, value_name = "I/N", default_value = "0/1")]
        shard: crate::sweep::Shard,
        /// Runs at a time (default: one per core).
        #[arg(long, value_name = "N")]
        jobs: Option<usize>,
        /// Order the table by a metric, e.g. mean_error_mm (`-` first: descending;
        /// walks that fell come last). JSON lines stay in variant order.
        #[arg(long, value_name = "[-]METRIC", allow_hyphen_values = true)]
        sort: Option<crate::compare::SortKey>,
        /// Print one JSON line per variant instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Explore and edit gaits at a prompt (or run a script piped to stdin).
    #[command(
        after_help = "Examples:\n  gait repl gaits/tripod.gait\n  gait repl < session.txt\n\n\
        Type statements of the language, `walk GAIT N cycles`, or commands (`:help`).\n\
        History is kept in $GAIT_HISTORY, else $XDG_DATA_HOME/gaitscript/history\n\
        (~/.local/share/gaitscript/history). With stdin piped, the exit code is 1 if\n\
        any input failed."
    )]
    Repl {
        /// Gait files whose gaits and groups to load first.
        #[arg(value_name = "FILE")]
        files: Vec<PathBuf>,
    },
    /// Emulate the robot's AX-12 servo bus on a pseudo-terminal, to try robot mode.
    #[command(
        after_help = "Example:\n  gait emulate --link /tmp/hexapod --stats bus.json &\n  \
        gait run gaits/tripod.gait --robot /tmp/hexapod\n\n\
        Faults (repeatable): KIND[:id=N][:after=SECONDS], KIND one of drop (no reply),\n\
        corrupt (bad checksums), short (a data byte missing), delay (200 ms late, or\n\
        delay:ms=N for N ms: past the client's --bus-timeout and its 3 tries),\n\
        overload, overheat, voltage (error bits), disappear (close the link), stuck\n\
        (stop moving, no error bit). Runs until Ctrl-C or SIGTERM, then writes --stats."
    )]
    Emulate {
        /// Where to put the link to the emulated bus (use it as --robot PORT). Refused
        /// if something other than an earlier emulator's link is there.
        #[arg(long, value_name = "PATH")]
        link: PathBuf,
        /// A fault to inject (repeatable).
        #[arg(long = "fault", value_name = "SPEC")]
        faults: Vec<String>,
        /// Write statistics on exit: packets per instruction, bytes, checksum errors, and
        /// per id the goals (count, min, max), angle limits, moving speed and torque state.
        #[arg(long, value_name = "FILE.json")]
        stats: Option<PathBuf>,
        /// Robot description whose servos to emulate (their ids and no-load speed).
        #[arg(long = "robot-file", value_name = "FILE.toml")]
        robot_file: Option<PathBuf>,
    },
    /// List the servos on the real robot's bus, against the robot file's servo map.
    #[command(after_help = "Example:\n  gait servos --robot /dev/ttyUSB0\n\n\
        Reads each mapped servo's control table (changing nothing): model, firmware,\n\
        position (ticks and the joint's angle), supply voltage, temperature, torque.\n\
        Exit code 2 when a servo does not answer, reports an error bit or is not an\n\
        AX-12 or AX-18A; notes (a position outside the joint limits, a supply outside\n\
        9..12.6 V, a servo at its temperature limit) do not change it.")]
    Servos {
        /// The serial PORT of the servo bus, e.g. /dev/ttyUSB0.
        #[arg(long, value_name = "PORT")]
        robot: String,
        /// Robot description whose servo map to check (the built-in hexapod by default).
        #[arg(long = "robot-file", value_name = "FILE.toml")]
        robot_file: Option<PathBuf>,
        #[command(flatten)]
        bus: BusArgs,
        /// Print one JSON object per servo, as an array.
        #[arg(long)]
        json: bool,
    },
    /// Stand the robot (simulated, or real with --robot PORT) and report how it holds its stance.
    #[command(after_help = "Example:\n  gait stand --seconds 10 --json\n\n\
        JSON fields: robot, seconds, trunk_height_mm {nominal, start, settled, min, max, end},\n\
        feet_in_contact, max_tilt_deg, max_joint_error_mm (see README). In robot mode\n\
        (--robot PORT): robot, port, seconds, link (the bus's traffic and readings),\n\
        imu (roll_deg, pitch_deg, max_deg with --imu, else null).\n\
        Exit code 2 for a fault in robot mode (the servos hold, or go limp).")]
    Stand {
        /// A robot description (FILE.toml; the built-in hexapod by default), or the
        /// serial PORT of the real robot's servo bus: stand up, hold, sit down.
        #[arg(long, value_name = "FILE.toml|PORT")]
        robot: Option<String>,
        /// Robot mode: the robot description whose servo map and stance to use
        /// (the built-in hexapod by default).
        #[arg(long = "robot-file", value_name = "FILE.toml")]
        robot_file: Option<PathBuf>,
        /// Time to stand, in seconds.
        #[arg(long, default_value_t = 5.0, value_name = "S")]
        seconds: f64,
        #[command(flatten)]
        bus: BusArgs,
        /// Robot mode: on a fault, hold the last pose or turn the torque off.
        #[arg(long, value_enum, default_value = "hold")]
        on_fault: crate::hw::robot::OnFault,
        /// Robot mode: an IMU to read while the robot holds its stance (as `gait
        /// run --imu`), to check its mounting before a walk: standing level,
        /// it should read about 0°.
        #[arg(long, value_name = "SOURCE", default_value = "none")]
        imu: crate::hw::imu::ImuSpec,
        /// Print the result as one JSON object.
        #[arg(long)]
        json: bool,
    },
}

fn load_robot(path: Option<&Path>) -> Result<Robot, Error> {
    match path {
        Some(p) => Ok(Robot::load(p)?),
        None => Ok(Robot::default_hexapod()),
    }
}

/// Writes to stdout; a closed pipe (`gait … | head`) is not an error.
fn print(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::Io {
            path: PathBuf::from("<stdout>"),
            error: e,
        }),
        _ => Ok(()),
    }
}

fn plural(n: usize, word: &str) -> String {
    format!("{n} {word}{}", if n == 1 { "" } else { "s" })
}

/// `gait check`: every file is checked, each gets a summary line.
fn check(files: &[PathBuf], phases: bool, opts: &lang::Options) -> Result<(), Error> {
    let mut failed = 0;
    let mut io_error = None;
    for file in files {
        let analysis = match lang::analyze_file(file, opts) {
            Ok(a) => a,
            Err(e @ Error::Io { .. }) => {
                crate::errln!("error: {e}");
                io_error = Some(e);
                continue;
            }
            Err(e) => return Err(e),
        };
        let mut err = std::io::stderr().lock();
        let _ = err.write_all(analysis.render().as_bytes());
        let (errors, warnings) = (analysis.errors(), analysis.warnings());
        if errors > 0 {
            failed += 1;
            let mut line = format!("{}: {}", file.display(), plural(errors, "error"));
            if warnings > 0 {
                line += &format!(", {}", plural(warnings, "warning"));
            }
            let _ = writeln!(err, "{line}");
        } else {
            drop(err);
            let mut line = format!("{}: ok", file.display());
            if warnings > 0 {
                line += &format!(", {}", plural(warnings, "warning"));
            }
            line.push('\n');
            if phases {
                if let Some(p) = &analysis.program {
                    line += &p.to_string();
                }
            }
            print(&line)?;
        }
    }
    match (io_error, failed) {
        (Some(e), _) => Err(Error::Reported(e.exit_code())),
        (None, 0) => Ok(()),
        (None, n) => Err(Error::Script(n)),
    }
}

/// Checks a gait file; prints its diagnostics; the program if it has no error.
fn compile(file: &Path, opts: &lang::Options) -> Result<(lang::Analysis, lang::Program), Error> {
    let mut analysis = lang::analyze_file(file, opts)?;
    crate::err!("{}", analysis.render());
    match analysis.program.take() {
        Some(p) => Ok((analysis, p)),
        None => {
            crate::errln!("{}: {}", file.display(), plural(analysis.errors(), "error"));
            Err(Error::Script(analysis.errors()))
        }
    }
}

fn write_file(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), Error> {
    let io = |error| Error::Io {
        path: path.to_path_buf(),
        error,
    };
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    write(&mut f).map_err(io)
}

/// Where a span is, as `file:line`.
fn place(sources: &lang::Sources, span: lang::Span) -> String {
    let (line, _) = sources.line_col(span.file, span.start);
    format!("{}:{line}", sources.path(span.file).display())
}

struct RunArgs {
    port: Option<String>,
    bus: BusArgs,
    on_fault: crate::hw::robot::OnFault,
    imu: crate::hw::imu::ImuSpec,
    json: bool,
    trace: Option<PathBuf>,
    plot: Option<PathBuf>,
    profile: bool,
}

fn run_file(file: &Path, opts: &lang::Options, args: RunArgs) -> Result<(), Error> {
    let (analysis, program) = compile(file, opts)?;
    let wall = Instant::now();
    let run_opts = engine::RunOptions {
        trace: args.trace.is_some() || args.plot.is_some(),
        profile: args.profile,
    };
    let mut engine = engine::Engine::new(&program, &analysis.robot, run_opts)?;
    if let Some(imu) = crate::hw::imu::open(&args.imu).map_err(Error::Hardware)? {
        engine.set_imu(imu);
    }
    let link = match &args.port {
        Some(port) => Some(robot_up(port, &analysis.robot, &engine, &args)?),
        None => None,
    };
    if let Some(l) = &link {
        let l = std::rc::Rc::clone(l);
        engine.set_hook(Box::new(move |targets| {
            l.borrow_mut()
                .period(targets)
                .map(Some)
                .map_err(|e| e.to_string())
        }));
    }
    let report = engine.run();
    // Sit down and turn the torque off after a walk; after a fault, hold
    // or turn it off. Reported after the results, which are never lost.
    let mut shutdown = Ok(());
    if let Some(l) = &link {
        let mut l = l.borrow_mut();
        match report.outcome {
            engine::Outcome::Completed => {
                shutdown = l.shut_down(&sit_pose(&analysis.robot));
                if shutdown.is_err() {
                    l.on_fault();
                }
            }
            _ => l.on_fault(),
        }
    }
    let run_time = wall.elapsed();
    let output_start = Instant::now();
    for (leg, span, why) in &report.clamps {
        crate::errln!(
            "warning: leg {leg}'s target was out of reach in the phase at {} and was clamped: {why}",
            place(&analysis.sources, *span)
        );
    }
    for w in &report.walks {
        if let Some(warning) = w.chatter_warning() {
            crate::errln!("{warning}");
        }
    }
    // In robot mode every way a run can stop early is a fault of the robot:
    // the servos were told to hold (or went limp), and the exit code is 2.
    let safe_pose = args.on_fault.outcome();
    let fault = match &report.outcome {
        engine::Outcome::Completed => None,
        engine::Outcome::Fault { t, reason } => Some(match &link {
            None => format!("fault at t = {t:.2} s: {reason}"),
            Some(_) => format!("robot fault at t = {t:.2} s: {reason}; {safe_pose}"),
        }),
        engine::Outcome::Fell {
            t, reason, span, ..
        } => {
            let at = span
                .map(|s| format!(" in the phase at {}", place(&analysis.sources, s)))
                .unwrap_or_default();
            Some(match &link {
                None => format!("the robot fell at t = {t:.2} s{at}: {reason}"),
                Some(_) => format!(
                    "robot fault at t = {t:.2} s: the model fell{at}: {reason}; {safe_pose}"
                ),
            })
        }
    };
    if let Some(path) = &args.trace {
        write_file(path, |f| report::trace::write(&report.trace, f))?;
    }
    if let Some(path) = &args.plot {
        let svg = report::plot::svg(&report.trace, &report.windows).map_err(|e| Error::Io {
            path: path.clone(),
            error: std::io::Error::other(e),
        })?;
        write_file(path, |f| f.write_all(svg.as_bytes()))?;
    }
    let text = if args.json {
        let fell = matches!(report.outcome, engine::Outcome::Fell { .. });
        let mut j = report::json(&report.walks, fell, fault.clone(), report.sim_time);
        if let Some(l) = &link {
            let mut v: serde_json::Value = serde_json::from_str(&j).expect("our JSON");
            v["robot"] = serde_json::to_value(l.borrow().stats()).expect("stats serialise");
            j = v.to_string();
        }
        j + "\n"
    } else {
        report::table(&report.walks, false)
    };
    print(&text)?;
    if let Some(p) = &report.profile {
        let output = output_start.elapsed();
        let per = |d: std::time::Duration, n: u64| d.as_secs_f64() * 1e6 / n.max(1) as f64;
        let total = run_time.as_secs_f64();
        crate::errln!(
            "profile: {:.2} s simulated in {:.3} s wall, real-time factor {:.1}\n  \
             collide {:>8.3} s  ({:.2} us/step)\n  step    {:>8.3} s  ({:.2} us/step)\n  \
             control {:>8.3} s  ({:.2} us/period)\n  output  {:>8.3} s",
            report.sim_time,
            total,
            report.sim_time / total,
            p.collide.as_secs_f64(),
            per(p.collide, p.physics_steps),
            p.step.as_secs_f64(),
            per(p.step, p.physics_steps),
            p.control.as_secs_f64(),
            per(p.control, p.periods),
            output.as_secs_f64()
        );
    }
    if let (true, Some(l)) = (args.profile, &link) {
        crate::errln!("{}", l.borrow().bus_cost());
    }
    shutdown.map_err(|e| Error::Hardware(format!("{e} while sitting down; {safe_pose}")))?;
    match fault {
        Some(f) => {
            crate::errln!("error: {f}");
            let code = if link.is_some() || matches!(report.outcome, engine::Outcome::Fault { .. })
            {
                exit::USAGE_IO_HARDWARE
            } else {
                exit::SCRIPT
            };
            Err(Error::Reported(code))
        }
        None => Ok(()),
    }
}

/// `--robot X`: a robot description if X names a .toml file, else a port.
fn robot_arg(robot: Option<String>) -> (Option<PathBuf>, Option<String>) {
    match robot {
        Some(r) if r.ends_with(".toml") => (Some(PathBuf::from(r)), None),
        Some(port) => (None, Some(port)),
        None => (None, None),
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Repl { files } => match crate::repl::main(&files) {
            0 => Ok(()),
            code => Err(Error::Reported(code)),
        },
        Command::Sweep {
            file,
            vary,
            set,
            robot,
            shard,
            jobs,
            sort,
            json,
        } => sweep(
            &file,
            &vary,
            &set,
            robot,
            SweepArgs {
                shard,
                jobs,
                sort,
                json,
            },
        ),
        Command::Compare {
            files,
            paper,
            baseline,
            write_baseline,
            tolerance,
            json,
            sort,
            set,
            robot,
        } => {
            let opts = lang::Options {
                robot,
                overrides: set,
            };
            compare(
                &files,
                &opts,
                CompareArgs {
                    sort,
                    paper,
                    baseline,
                    write_baseline,
                    tolerance,
                    json,
                },
            )
        }
        Command::Emulate {
            link,
            faults,
            stats,
            robot_file,
        } => emulate(&link, &faults, stats.as_deref(), robot_file.as_deref()),
        Command::Run {
            file,
            set,
            robot,
            bus,
            on_fault,
            imu,
            json,
            trace,
            plot,
            profile,
        } => {
            let (robot, port) = robot_arg(robot);
            let opts = lang::Options {
                robot,
                overrides: set,
            };
            run_file(
                &file,
                &opts,
                RunArgs {
                    port,
                    bus,
                    on_fault,
                    imu,
                    json,
                    trace,
                    plot,
                    profile,
                },
            )
        }
        Command::Check {
            files,
            phases,
            robot,
            set,
        } => {
            let opts = lang::Options {
                robot,
                overrides: set,
            };
            check(&files, phases, &opts)
        }
        Command::Servos {
            robot,
            robot_file,
            bus,
            json,
        } => servos(&robot, robot_file.as_deref(), bus, json),
        Command::Stand {
            robot,
            robot_file,
            seconds,
            bus,
            on_fault,
            imu,
            json,
        } => {
            let (file, port) = robot_arg(robot);
            if port.is_none() && imu != crate::hw::imu::ImuSpec::None {
                return Err(Error::Usage(
                    "--imu is for robot mode (--robot PORT): the simulated stand reports its tilt itself"
                        .into(),
                ));
            }
            if port.is_none() && robot_file.is_some() {
                return Err(Error::Usage(
                    "--robot-file is for robot mode (--robot PORT); in simulation give the \
                     description as --robot FILE.toml"
                        .into(),
                ));
            }
            let robot = load_robot(file.or(robot_file).as_deref())?;
            if let Some(port) = port {
                let args = StandArgs {
                    bus,
                    seconds,
                    on_fault,
                    imu,
                    json,
                };
                return stand_robot(&robot, &port, args);
            }
            let report = crate::stand::stand(&robot, &SimSettings::default(), seconds)?;
            if json {
                let mut s = serde_json::to_string(&report).expect("report serialises");
                s.push('\n');
                print(&s)
            } else {
                print(&report.to_text())
            }
        }
    }
}

/// Runs the CLI with the process arguments and returns the exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() {
                exit::USAGE_IO_HARDWARE
            } else {
                exit::OK
            };
            let _ = e.print();
            return code;
        }
    };
    match run(cli) {
        Ok(()) => exit::OK,
        Err(e @ (Error::Script(_) | Error::Reported(_))) => e.exit_code(),
        Err(e) => {
            crate::errln!("error: {e}");
            e.exit_code()
        }
    }
}
