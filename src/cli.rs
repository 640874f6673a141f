//! The `gait` command line: arguments are parsed by clap, turned into a
//! command, run, and every error is printed once and mapped to an exit code.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Parser;

use crate::error::exit;
use crate::lang;
use crate::robot::{Robot, SimSettings};
use crate::Error;

mod args;
mod batch;
mod optimize;
mod robot;
mod run;
mod view;

pub use args::Cli;
use args::{Command, RobotArg, StandCmd};
use batch::{compare, sweep, CompareArgs, SweepArgs};
use robot::{emulate, servos, stand_robot, StandArgs};

/// The world of `--world`, loaded and checked (the flat floor without one).
pub(crate) fn load_world(path: Option<&Path>) -> Result<crate::world::World, Error> {
    match path {
        Some(p) => Ok(crate::world::World::load(p)?),
        None => Ok(crate::world::World::flat()),
    }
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
        let analysis = match lang::analyze_file(file, opts, &Robot::load).map_err(Error::from) {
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
    let mut analysis = lang::analyze_file(file, opts, &Robot::load)?;
    crate::err!("{}", analysis.render());
    match analysis.program.take() {
        Some(p) => Ok((analysis, p)),
        None => {
            crate::errln!("{}: {}", file.display(), plural(analysis.errors(), "error"));
            Err(Error::Script(analysis.errors()))
        }
    }
}

/// Where a span is, as `file:line`.
fn place(sources: &lang::Sources, span: lang::Span) -> String {
    let (line, _) = sources.line_col(span.file, span.start);
    format!("{}:{line}", sources.path(span.file).display())
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Repl(c) => match crate::repl::main(&c.files) {
            0 => Ok(()),
            code => Err(Error::Reported(code)),
        },
        Command::Sweep(c) => sweep(
            &c.file,
            &c.vary,
            &c.set,
            c.robot,
            SweepArgs {
                world: c.world.path,
                shard: c.shard,
                jobs: c.jobs,
                sort: c.sort,
                json: c.json,
                imu_sim: c.imu.sim(),
            },
        ),
        Command::Converge(c) => batch::converge(c),
        Command::Compare(c) => {
            let opts = lang::Options {
                robot: c.robot,
                overrides: c.set,
                source: None,
            };
            compare(
                &c.files,
                &opts,
                CompareArgs {
                    sort: c.sort,
                    paper: c.paper,
                    baseline: c.baseline,
                    write_baseline: c.write_baseline,
                    tolerance: c.tolerance,
                    json: c.json,
                    world: c.world.path,
                    imu_sim: c.imu.sim(),
                },
            )
        }
        Command::Emulate(c) => emulate(&c),
        Command::Run(c) => run::run_file(c),
        Command::Optimize(c) => optimize::optimize(c),
        Command::Import(args::ImportCmd::Openshc(c)) => import_openshc(&c),
        Command::Robot(args::RobotFileCmd::Show { file, overlay, svg }) => {
            robot_show(&file, overlay.as_deref(), svg.as_deref())
        }
        Command::Robot(args::RobotFileCmd::Import {
            file,
            overlay,
            output,
        }) => robot_import(&file, overlay.as_deref(), output.as_deref()),
        Command::Check(c) => {
            let opts = lang::Options {
                robot: c.robot,
                overrides: c.set,
                source: None,
            };
            check(&c.files, c.phases, &opts)
        }
        Command::Servos(c) => servos(&c.robot, c.robot_file.as_deref(), c.bus, c.json),
        Command::Stand(c) => stand(c),
        Command::View(c) => view::view(c),
    }
}

/// `gait stand`: the simulated robot, or the real one with `--robot PORT`.
fn stand(c: StandCmd) -> Result<(), Error> {
    let (file, port) = RobotArg::split(c.robot);
    if port.is_none() && c.imu != crate::hw::imu::ImuSpec::None {
        return Err(Error::Usage(
            "--imu is for robot mode (--robot PORT): the simulated stand reports its tilt itself"
                .into(),
        ));
    }
    if port.is_some() && c.world.is_some() {
        return Err(Error::Usage(
            "--world is for the simulated robot; the real one stands on the real floor".into(),
        ));
    }
    if port.is_none() && c.robot_file.is_some() {
        return Err(Error::Usage(
            "--robot-file is for robot mode (--robot PORT); in simulation give the \
             description as --robot FILE.toml"
                .into(),
        ));
    }
    let robot = load_robot(file.or(c.robot_file).as_deref())?;
    if let Some(port) = port {
        let args = StandArgs {
            bus: c.bus,
            seconds: c.seconds,
            on_fault: c.on_fault,
            imu: c.imu,
            json: c.json,
        };
        return stand_robot(&robot, &port, args);
    }
    let world = load_world(c.world.as_deref())?;
    crate::interrupt::catch();
    let report = crate::stand::stand_in(&robot, &SimSettings::default(), &world, c.seconds)?;
    if c.json {
        let mut s = serde_json::to_string(&report).expect("report serialises");
        s.push('\n');
        print(&s)?;
    } else {
        print(&report.to_text())?;
    }
    if report.interrupted {
        crate::errln!(
            "interrupted (Ctrl-C or SIGTERM) after {:.2} s of the stand",
            report.seconds
        );
        return Err(Error::Reported(crate::run::EXIT_INTERRUPTED));
    }
    Ok(())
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

/// `gait import openshc`: the gait file on stdout, its notes on stderr.
fn import_openshc(c: &args::OpenshcCmd) -> Result<(), Error> {
    let bad = |what: &str, v: f64, rule: &str| {
        Error::Usage(format!(
            "--{what} must be {rule} and finite, got {}",
            crate::number::readable(v)
        ))
    };
    // Up to 100 Hz: a phase is then still 2.5 ms or more, far above what
    // the file's 6 decimals can write.
    if !(c.step_frequency > 0.0 && c.step_frequency <= 100.0) {
        return Err(Error::Usage(format!(
            "--step-frequency must be above 0 and at most 100 Hz, got {}",
            crate::number::readable(c.step_frequency)
        )));
    }
    if !(c.stride > 0.0 && c.stride.is_finite()) {
        return Err(bad("stride", c.stride, "above zero"));
    }
    if !(c.clearance >= 0.0 && c.clearance.is_finite()) {
        return Err(bad("clearance", c.clearance, "0 or more"));
    }
    if c.cycles == 0 {
        return Err(Error::Usage("--cycles must be 1 or more".into()));
    }
    let file_error = |problem: String| {
        Error::Usage(format!("OpenSHC gait file {}: {problem}", c.file.display()))
    };
    let bytes = crate::files::read_limited(&c.file, crate::files::limit::TOML)
        .map_err(|e| Error::file(&c.file, e))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        file_error(format!(
            "not a text file: invalid UTF-8 at byte {}",
            e.utf8_error().valid_up_to()
        ))
    })?;
    let mut gaits = crate::import::parse(&text).map_err(file_error)?;
    if let Some(name) = &c.gait {
        let known: Vec<String> = gaits.iter().map(|g| g.key.clone()).collect();
        gaits.retain(|g| g.key == *name || crate::import::name_of(&g.key) == *name);
        if gaits.is_empty() {
            return Err(file_error(format!(
                "no gait `{name}`: it has {}",
                known.join(", ")
            )));
        }
    }
    let opts = crate::import::ImportOptions {
        step_frequency: c.step_frequency,
        stride: c.stride * 1e-3,
        clearance: c.clearance * 1e-3,
        cycles: c.cycles,
    };
    let (out, warnings) = crate::import::gait_file(&c.file.display().to_string(), &gaits, &opts);
    for w in warnings {
        crate::errln!("note: {w}");
    }
    // Checked as `gait check` checks it (on the default hexapod): a file
    // that does not check is not printed, and its errors are the program's
    // (exit 1, as for `gait check`).
    let name = format!("<import of {}>", c.file.display());
    let dir = c.file.parent().unwrap_or(Path::new(""));
    let analysis = lang::analyze_text(&name, &out, dir, &lang::Options::default(), &Robot::load)?;
    crate::err!("{}", analysis.render());
    let errors = analysis.errors();
    if errors > 0 {
        crate::errln!(
            "error: the gait file imported from {} does not check ({}, above, as `gait check` \
             would give them): it is not printed",
            c.file.display(),
            plural(errors, "error")
        );
        return Err(Error::Script(errors));
    }
    print(&out)
}

fn is_urdf(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
}

/// A robot file, or a URDF imported (its overlay: the one given, else
/// NAME.overlay.toml beside it), and the notes of the import.
fn robot_of(file: &Path, overlay: Option<&Path>) -> Result<(Robot, String, Vec<String>), Error> {
    if !is_urdf(file) {
        if overlay.is_some() {
            return Err(Error::Usage("--overlay is for a URDF".into()));
        }
        return Ok((Robot::load(file)?, String::new(), Vec::new()));
    }
    let beside = file.with_extension("overlay.toml");
    let overlay = overlay
        .map(Path::to_path_buf)
        .or_else(|| beside.exists().then_some(beside));
    let (robot, text, mut notes) = Robot::load_urdf(file, overlay.as_deref())?;
    if let Some(o) = &overlay {
        notes.insert(0, format!("the overlay {} is merged in", o.display()));
    }
    Ok((robot, text, notes))
}

/// A robot file (and a URDF's overlay, given or found beside it) as the
/// inputs of an [`Io`](crate::files::Io) check.
fn robot_io(file: &Path, overlay: Option<&Path>) -> crate::files::Io {
    let io = crate::files::Io::new()
        .input(format!("the robot file {}", file.display()), file)
        .input_if("the overlay", overlay);
    let beside = file.with_extension("overlay.toml");
    match overlay {
        None if is_urdf(file) && beside.exists() => io.input("the overlay beside it", beside),
        _ => io,
    }
}

/// `gait robot show`: the robot as a table.
fn robot_show(file: &Path, overlay: Option<&Path>, svg: Option<&Path>) -> Result<(), Error> {
    robot_io(file, overlay)
        .output("--svg", svg)
        .check()
        .map_err(Error::Usage)?;
    let (r, _, notes) = robot_of(file, overlay)?;
    if let Some(out) = svg {
        let drawing = crate::report::robot_svg::svg(&r).map_err(Error::Usage)?;
        crate::files::write_atomic(out, crate::files::Overwrite::Yes, |w| {
            w.write_all(drawing.as_bytes())
        })
        .map_err(|e| Error::file(out, e))?;
    }
    let mut s = format!(
        "{} ({}): {:.3} kg in all, trunk {:.3} kg, {:.0} x {:.0} x {:.0} mm (across, along, thick)\n",
        r.name,
        file.display(),
        r.total_mass(),
        r.trunk.mass_kg,
        r.trunk.size_m[0] * 1e3,
        r.trunk.size_m[1] * 1e3,
        r.trunk.size_m[2] * 1e3
    );
    for (name, l, j) in [
        ("coxa", &r.coxa, 0),
        ("femur", &r.femur, 1),
        ("tibia", &r.tibia, 2),
    ] {
        let [lo, hi] = r.limits_deg.get(j);
        s += &format!(
            "  {name:<6} {:>6.1} mm  {:>6.3} kg  limits {:>7.1} to {:>6.1} deg\n",
            l.length_m * 1e3,
            l.mass_kg,
            lo,
            hi
        );
    }
    s += &format!(
        "  foot radius {:.1} mm; stance: trunk {:.1} mm high, feet {:.1} mm out from the mounts\n",
        r.foot.radius_m * 1e3,
        r.stance.trunk_height_m * 1e3,
        r.stance.foot_reach_m * 1e3
    );
    s += &format!(
        "  servo {}: stall {} N·m, {} rpm, kp {} 1/s\n\n leg  name          mount x mm  mount y mm  yaw deg  servos (id sign offset)\n",
        r.servo.model, r.servo.stall_torque_nm, r.servo.no_load_speed_rpm, r.servo.kp
    );
    for leg in &r.legs {
        let ids: Vec<String> = r
            .servo
            .map
            .iter()
            .filter(|m| m.leg == leg.number)
            .map(|m| format!("{} {:+} {}", m.id, m.sign, m.offset_deg))
            .collect();
        s += &format!(
            " {:>3}  {:<12} {:>11.1} {:>11.1} {:>8.1}  {}\n",
            leg.number,
            leg.name,
            leg.mount_m[0] * 1e3,
            leg.mount_m[1] * 1e3,
            leg.yaw_deg,
            ids.join(", ")
        );
    }
    if r.per_leg() {
        s += "\n Each leg (some have links, limits or a mount of their own):\n leg  coxa mm  femur mm  tibia mm  mass kg  limits deg (coxa; femur; tibia)        mount z mm  roll  pitch\n";
        for leg in &r.legs {
            let n = leg.number;
            let lim: Vec<String> = (0..3)
                .map(|j| {
                    let [lo, hi] = r.limits_deg(n, j);
                    format!("{lo:.0} to {hi:.0}")
                })
                .collect();
            let mass: f64 = (0..3).map(|j| r.link(n, j).mass_kg).sum();
            s += &format!(
                " {:>3}  {:>7.1}  {:>8.1}  {:>8.1}  {:>7.3}  {:<38} {:>10.1}  {:>4.1}  {:>5.1}\n",
                n,
                r.link(n, 0).length_m * 1e3,
                r.link(n, 1).length_m * 1e3,
                r.link(n, 2).length_m * 1e3,
                mass,
                lim.join("; "),
                leg.mount().z * 1e3,
                leg.roll_deg,
                leg.pitch_deg
            );
        }
    }
    for n in notes {
        s += &format!("note: {n}\n");
    }
    print(&s)
}

/// `gait robot import`: the TOML of a URDF (with an overlay), checked.
fn robot_import(file: &Path, overlay: Option<&Path>, output: Option<&Path>) -> Result<(), Error> {
    if !is_urdf(file) {
        return Err(Error::Usage(format!(
            "{}: gait robot import takes a .urdf",
            file.display()
        )));
    }
    robot_io(file, overlay)
        .output("-o", output)
        .check()
        .map_err(Error::Usage)?;
    let (_, text, notes) = robot_of(file, overlay)?;
    for n in &notes {
        crate::errln!("note: {n}");
    }
    match output {
        Some(p) => crate::files::write_atomic(p, crate::files::Overwrite::Yes, |w| {
            w.write_all(text.as_bytes())
        })
        .map_err(|e| Error::file(p, e)),
        None => print(&text),
    }
}
