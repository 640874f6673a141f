//! `gait drive`: the rig of `gait run` (the model, and a plant or the
//! robot beside it), walked by the driver (crate::drive) from commands as
//! they come, with gait run's outputs, and a record of every command taken.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::args_drive::{DriveCmd, DriveInput};
use super::common::print;
use super::run::{exit_of, fault_message, program_io, run_json, warn, Outputs, ViewContext};
use crate::batch::child::RunJson;
use crate::drive::gamepad::Gamepad;
use crate::drive::input::{Input, Lines, Script};
use crate::drive::{Driver, Steering, Tally, DEADMAN_S};
use crate::input::files::{AtomicFile, Overwrite};
use crate::lang;
use crate::rig::Rig;
use crate::Error;

/// What `--json` prints: gait run's, and the drive's own.
#[derive(Serialize)]
struct DriveJson {
    #[serde(flatten)]
    run: RunJson,
    drive: DriveSummary,
}

#[derive(Serialize)]
struct DriveSummary {
    #[serde(flatten)]
    tally: Tally,
    gaits: Vec<String>,
    /// The model's trunk at the end, mm: x, y, and its yaw, deg.
    trunk_end_mm: [f64; 2],
    yaw_end_deg: f64,
    /// With a plant in process: its trunk at the end, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    plant_trunk_end_mm: Option<[f64; 2]>,
    /// The driver's last note: a refusal, a clamp, the deadman.
    note: String,
}

pub(super) fn drive(cmd: DriveCmd) -> Result<(), Error> {
    let (robot_file, port) = super::robot_args::RobotArg::split(cmd.robot.clone());
    if port.is_none() && (cmd.robot_file.is_some() || cmd.rig.realtime.is_some()) {
        return Err(Error::Usage(
            "--robot-file and --realtime are for robot mode (--robot PORT)".into(),
        ));
    }
    let opts = lang::Options {
        robot: robot_file.or_else(|| cmd.robot_file.clone()),
        overrides: cmd.set.clone(),
        source: None,
    };
    let (analysis, gaits) = drive_gaits(cmd.file.as_deref(), &opts)?;
    let replay = cmd.replay.as_ref().filter(|p| p.as_os_str() != "-");
    program_io(&analysis.input_files(), None)
        .input_if("the --replay script", replay.map(PathBuf::as_path))
        .input_if("the world file", cmd.rig.world.path.as_deref())
        .output("--trace", cmd.trace.as_deref())
        .output("--view", cmd.view.as_deref())
        .output("--record", cmd.record.as_deref())
        .check()
        .map_err(Error::Usage)?;
    let config = cmd.rig.config(port.clone(), false)?;
    let program = lang::Program {
        settings: gaits[0].settings.clone(),
        steps: Vec::new(),
    };
    let period = program.settings.control_period;
    let mut input = open_input(&cmd, period, &analysis.robot)?;
    let mut record = cmd.record.as_deref().map(open_record).transpose()?;
    let input_live = input.live();
    let keys = input_live && matches!(input_kind(&cmd), DriveInput::Keys);
    let mut driver = Driver::new(analysis.robot.clone(), gaits, (!keys).then_some(DEADMAN_S));
    let mut rig = Rig::build(&program, &analysis.robot, &config)?;
    let paths = [cmd.trace.as_ref(), None, cmd.view.as_ref()];
    let outputs = Outputs::attach(&mut rig.engine, paths, &program)?;
    rig.start(&analysis.robot)?;
    crate::interrupt::catch();
    rig.stop_on(&crate::interrupt::STOP);
    let mut status = keys.then(crate::drive::keys::Status::new);
    let steering = Steering {
        input: input.as_mut(),
        status: status.as_mut(),
        record: record.as_mut().map(|(_, f)| f as &mut dyn Write),
        pace: input_live && port.is_none(),
    };
    let recorded = crate::drive::steer(&mut rig, &mut driver, steering);
    // The terminal out of raw mode before anything is printed.
    drop(status);
    drop(input);
    if keys && !driver.note.is_empty() {
        crate::errln!("drive: {}", driver.note);
    }
    if let (Err(e), Some((path, _))) = (recorded, &record) {
        return Err(Error::Io {
            path: path.clone(),
            error: e,
        });
    }
    let plant_end = rig.plant_trunk();
    let end = rig.engine.last().map(|r| r.trunk);
    let ran = rig.finish();
    let report = &ran.report;
    let fault = fault_message(
        report,
        &analysis.sources,
        port.is_some(),
        cmd.rig.on_fault.outcome(),
    );
    warn(report, &analysis.sources);
    if let Some((path, file)) = record {
        file.commit().map_err(|e| Error::file(&path, e))?;
    }
    let world = config.model_world();
    outputs.finish(&ViewContext {
        title: cmd.file.as_ref().map_or("gait drive".into(), |f| {
            format!("gait drive {}", f.display())
        }),
        robot: &analysis.robot,
        world: &world,
        program: &program,
        period,
        note: port
            .as_ref()
            .map_or(String::new(), |p| format!("robot mode on {p}")),
    })?;
    if cmd.json {
        let ends = Ends {
            model: end,
            plant: plant_end,
        };
        print(&drive_json(&ran, fault.clone(), &driver, ends))?;
    } else if !report.walks.is_empty() {
        print(&crate::report::table(&report.walks, false))?;
    }
    exit_of(&ran, fault, cmd.rig.on_fault.outcome())
}

/// Where the model's trunk (x, y, z, roll, pitch, yaw) and the plant's
/// (x, y, z) ended, m and rad.
struct Ends {
    model: Option<[f64; 6]>,
    plant: Option<[f64; 3]>,
}

/// `--json`: gait run's object and the drive's.
fn drive_json(ran: &crate::rig::Ran, fault: Option<String>, driver: &Driver, end: Ends) -> String {
    let mut run = run_json(ran, fault);
    // The plant's walks are planned before the run: a drive's are not.
    run.plant = run.plant.filter(|p| !p.is_empty());
    let json = DriveJson {
        run,
        drive: DriveSummary {
            tally: driver.tally,
            gaits: driver.gait_names().iter().map(|g| g.to_string()).collect(),
            trunk_end_mm: end.model.map_or([0.0; 2], |t| [t[0] * 1e3, t[1] * 1e3]),
            yaw_end_deg: end.model.map_or(0.0, |t| t[5].to_degrees()),
            plant_trunk_end_mm: end.plant.map(|p| [p[0] * 1e3, p[1] * 1e3]),
            note: driver.note.clone(),
        },
    };
    serde_json::to_string(&json).expect("the drive's JSON serialises") + "\n"
}

/// `--record`'s file, opened (a temporary beside it) before the drive.
fn open_record(path: &Path) -> Result<(PathBuf, AtomicFile), Error> {
    let file = AtomicFile::create(path, Overwrite::Yes).map_err(|e| Error::file(path, e))?;
    Ok((path.to_path_buf(), file))
}

/// `--replay -`: the script on standard input, read to its end, at most a
/// data file's size (a stream that never ends is refused there).
fn stdin_script(path: &Path) -> Result<String, Error> {
    use crate::input::files::{limit, text_of, FileError};
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut std::io::Read::take(std::io::stdin(), limit::DATA + 1),
        &mut bytes,
    )
    .map_err(|e| Error::file(path, FileError::Io(e)))?;
    if bytes.len() as u64 > limit::DATA {
        let big = FileError::TooLarge(limit::DATA);
        return Err(Error::Usage(format!("--replay -: standard input is {big}")));
    }
    text_of(bytes).map_err(|e| Error::Usage(format!("--replay -: {e}")))
}

fn input_kind(cmd: &DriveCmd) -> DriveInput {
    cmd.input.unwrap_or(if std::io::stdin().is_terminal() {
        DriveInput::Keys
    } else {
        DriveInput::Stdin
    })
}

/// The commands' source: the `--replay` script, or `--input`.
fn open_input(
    cmd: &DriveCmd,
    period: f64,
    robot: &crate::robot::Robot,
) -> Result<Box<dyn Input>, Error> {
    if cmd.gamepad.is_some() && input_kind(cmd) != DriveInput::Gamepad {
        return Err(Error::Usage(
            "--gamepad names the pad of --input gamepad".into(),
        ));
    }
    if let Some(path) = &cmd.replay {
        let (text, name) = if path.as_os_str() == "-" {
            (stdin_script(path)?, "stdin".to_string())
        } else {
            (
                crate::batch::compare::read_data(path)?,
                path.display().to_string(),
            )
        };
        return Ok(Box::new(
            Script::read(&text, &name, period).map_err(Error::Usage)?,
        ));
    }
    Ok(match input_kind(cmd) {
        DriveInput::Stdin => Box::new(Lines::spawn(
            std::io::BufReader::new(std::io::stdin()),
            "stdin",
        )),
        DriveInput::Gamepad => {
            let pad = &cmd
                .gamepad
                .clone()
                .unwrap_or_else(|| PathBuf::from("/dev/input/js0"));
            let not = |what: &str| {
                Error::Usage(format!(
                    "--gamepad {}: {what}, not a joystick device (/dev/input/jsN)",
                    pad.display()
                ))
            };
            match std::fs::metadata(pad) {
                Err(e) => return Err(not(&e.to_string())),
                Ok(m) if m.is_dir() => return Err(not("a folder")),
                Ok(m) if m.is_file() => return Err(not("a regular file")),
                Ok(_) => {}
            }
            let device = std::fs::File::open(pad)
                .map_err(|e| Error::Usage(format!("--gamepad {}: {e}", pad.display())))?;
            Box::new(Gamepad::spawn(
                device,
                pad.display().to_string(),
                robot.drive.clone().unwrap_or_default(),
                robot.stance.trunk_height_m * 1e3,
            ))
        }
        DriveInput::Keys => {
            if !std::io::stdin().is_terminal() {
                return Err(Error::Usage(
                    "--input keys needs a terminal; pipe JSON lines with --input stdin".into(),
                ));
            }
            let stance = robot.stance.trunk_height_m * 1e3;
            Box::new(crate::drive::keys::Keys::spawn(stance).map_err(Error::Usage)?)
        }
    })
}

/// The gaits a drive walks (crate::drive::gaits), the diagnostics
/// printed, and the analysis.
fn drive_gaits(
    file: Option<&Path>,
    opts: &lang::Options,
) -> Result<(lang::Analysis, Vec<lang::Walk>), Error> {
    let (name, text, dir) = match file {
        Some(f) => {
            let text = lang::load::read_main(f).map_err(|e| Error::file(f, e))?;
            let dir = f.parent().map_or(PathBuf::from("."), Path::to_path_buf);
            (f.display().to_string(), text, dir)
        }
        None => (
            "<built-in gaits>".into(),
            crate::drive::gaits::built_in(),
            PathBuf::from("."),
        ),
    };
    let (analysis, walks) = crate::drive::gaits::compile(&name, &text, &dir, opts)?;
    crate::err!("{}", analysis.render());
    match walks {
        None => {
            crate::errln!(
                "{name}: {}",
                super::common::plural(analysis.errors(), "error")
            );
            Err(Error::Script(analysis.errors()))
        }
        Some(w) if w.is_empty() => Err(Error::Usage(format!("{name}: no gait to drive"))),
        Some(w) => Ok((analysis, w)),
    }
}
