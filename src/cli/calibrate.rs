//! `gait calibrate`: opens the bus, runs the calibration session
//! (src/hw/calibrate.rs) on the terminal, and writes what it measured into
//! the robot file with toml_edit, so its comments and layout stay.

use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use toml_edit::{value, Array, DocumentMut, InlineTable, Item, Value};

use super::args::{CalibrateCmd, Torque};
use super::common::load_robot;
use crate::hw::calibrate::{Ended, Joint, Joints, Measured, Options, Session};
use crate::hw::robot::{OnFault, RobotLink};
use crate::input::files::{limit, read_limited, same_file, write_atomic, Io, Overwrite};
use crate::robot::description::DEFAULT_ROBOT_TOML;
use crate::robot::kinematics::JOINT_NAMES;
use crate::robot::Robot;
use crate::Error;

pub(super) fn calibrate(c: &CalibrateCmd) -> Result<(), Error> {
    let out = output_path(c)?;
    let robot = load_robot(c.robot_file.as_deref())?;
    let text = match &c.robot_file {
        // With the robot file's own limit (load_robot read it so already).
        Some(p) => {
            let bytes = read_limited(p, limit::TOML).map_err(|e| Error::file(p, e))?;
            String::from_utf8(bytes).map_err(|e| Error::file(p, std::io::Error::other(e).into()))?
        }
        None => DEFAULT_ROBOT_TOML.to_string(),
    };
    // Parsed before the bus opens: a file this cannot edit stops nothing.
    let doc: DocumentMut =
        text.parse().map_err(|e| {
            Error::Usage(format!(
            "{}: calibrate edits a TOML robot file, and this one does not parse as TOML ({e}); \
             import a URDF first (gait robot import)",
            c.robot_file.as_deref().unwrap_or(Path::new("robots/hexapod.toml")).display()
        ))
        })?;
    let family = robot.servo.family();
    let pwm = family.table.is_none();
    if pwm && c.torque == Some(Torque::Off) {
        return Err(Error::Usage(format!(
            "--torque off: a {} has no readings, so a joint moved by hand cannot be \
             measured; give --torque on, and the keys set each channel's pulse",
            family.label
        )));
    }
    let torque_on = pwm || c.torque == Some(Torque::On);
    crate::interrupt::catch();
    let mut link = open_joints(c, &robot, pwm)?;
    let joints = joints_of(&robot);
    crate::errln!(
        "gait calibrate: {} {} servos on {}, torque {}{}",
        joints.len(),
        family.label,
        c.robot,
        if torque_on {
            "on: the keys move each joint (+ or - a tick, ++ or -- ten, +N or -N; Enter accepts)"
        } else {
            "off: move each joint by hand, then Enter"
        },
        "; s skips a joint, q stops (what was measured is written)"
    );
    let lines = stdin_lines();
    let mut stdout = std::io::stdout();
    let mut session = Session {
        joints: link.as_mut(),
        lines,
        out: &mut stdout,
        stop: &crate::interrupt::STOP,
        opts: Options {
            torque_on,
            limits: c.limits,
            ticks_per_deg: f64::from(robot.servo.ticks) / robot.servo.range_deg,
            center: robot.servo.center_tick as u16,
            poll: std::time::Duration::from_millis(50),
        },
    };
    let ran = session.run(&joints);
    let off = link.all_off();
    let (measured, ended) = ran.map_err(|e| Error::Hardware(format!("{e}; the torque is off")))?;
    if let Err(e) = off {
        crate::errln!("gait calibrate: cannot turn the torque off: {e}");
    }
    if measured.is_empty() {
        crate::errln!("gait calibrate: no joint was measured, so nothing was written");
        return Err(Error::Reported(match ended {
            Ended::Interrupted => crate::run::EXIT_INTERRUPTED,
            Ended::InputEnded => 2,
            _ => 0,
        }));
    }
    write_calibrated(doc, &robot, &measured, &out, c.force)?;
    crate::errln!(
        "gait calibrate: {} of {} joints measured, written to {}{}",
        measured.len(),
        joints.len(),
        out.display(),
        match ended {
            Ended::Done => "",
            Ended::Quit => " (stopped: the others keep the file's numbers)",
            Ended::InputEnded => " (the input ended: the others keep the file's numbers)",
            Ended::Interrupted => " (interrupted: the others keep the file's numbers)",
        }
    );
    if ended == Ended::Interrupted || crate::interrupt::STOP.load(Ordering::SeqCst) {
        return Err(Error::Reported(crate::run::EXIT_INTERRUPTED));
    }
    Ok(())
}

/// The servos to calibrate: the serial bus, its servos checked and their
/// limits opened, or PCA9685 boards, set up with every channel off.
fn open_joints(c: &CalibrateCmd, robot: &Robot, pwm: bool) -> Result<Box<dyn Joints>, Error> {
    Ok(if pwm {
        let sit = crate::rig::sit_pose(robot);
        let mut l = crate::hw::pwm::open(&c.robot, robot, OnFault::TorqueOff, 0.01, &sit)
            .map_err(|e| Error::Hardware(e.to_string()))?;
        l.open_for_calibration()
            .map_err(|e| Error::Hardware(e.to_string()))?;
        Box::new(l)
    } else {
        let settings = c.bus.settings(robot);
        let mut l = RobotLink::open(&c.robot, settings, robot, OnFault::TorqueOff, 0.01)
            .map_err(|e| Error::Hardware(e.to_string()))?;
        l.open_for_calibration()
            .map_err(|e| Error::Hardware(format!("{e} (no torque was turned on)")))?;
        Box::new(l)
    })
}

/// Where the calibrated file goes, refused before anything moves: -o, or
/// the robot file itself; an existing file only with --force.
fn output_path(c: &CalibrateCmd) -> Result<PathBuf, Error> {
    super::robot_args::port_not_file(&c.robot)?;
    if let Some(f) = c
        .robot_file
        .as_ref()
        .filter(|f| f.extension().is_some_and(|e| e == "urdf"))
    {
        return Err(Error::Usage(format!(
            "--robot-file {}: calibrate writes its numbers into a TOML robot file; import \
             the URDF first (gait robot import {} -o mine.toml) and calibrate that",
            f.display(),
            f.display()
        )));
    }
    if let Some(o) = c
        .output
        .as_ref()
        .filter(|o| o.extension().is_none_or(|e| e != "toml"))
    {
        return Err(Error::Usage(format!(
            "-o {}: the calibrated robot file is TOML: name it FILE.toml",
            o.display()
        )));
    }
    let out = match (&c.output, &c.robot_file) {
        (Some(o), _) => o.clone(),
        (None, Some(f)) => f.clone(),
        (None, None) => {
            return Err(Error::Usage(
                "calibrate: give --robot-file FILE.toml (updated in place with --force), \
                 or -o OUT.toml to write the built-in hexapod's file calibrated"
                    .into(),
            ))
        }
    };
    let same = c.robot_file.as_ref().is_some_and(|f| same_file(f, &out));
    if !same {
        Io::new()
            .input_if("the robot file", c.robot_file.as_deref())
            .output("-o", Some(&out))
            .check()
            .map_err(Error::Usage)?;
    }
    if out.exists() && !c.force {
        return Err(Error::Usage(format!(
            "{} exists: give --force to replace it (with the robot file's comments and \
             layout, and the numbers measured), or -o NEW.toml",
            out.display()
        )));
    }
    Ok(out)
}

/// The robot's joints, leg by leg, coxa first, with the file's numbers.
fn joints_of(robot: &Robot) -> Vec<Joint> {
    let mut joints: Vec<Joint> = robot
        .servo
        .map
        .iter()
        .map(|m| Joint {
            id: m.id,
            leg: usize::from(m.leg),
            joint: m.joint.index(),
            sign: m.sign,
            offset_deg: m.offset_deg,
        })
        .collect();
    joints.sort_by_key(|j| (j.leg, j.joint));
    joints
}

/// The terminal's lines, read on a thread of their own so that Ctrl-C is
/// seen while a line is awaited.
fn stdin_lines() -> std::sync::mpsc::Receiver<String> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::stdin().lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    rx
}

/// A number as the file keeps it: three decimals (a thousandth of a degree,
/// far under a tick of any servo here: 0.088° on the X-series).
fn rounded(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0 + 0.0
}

/// Sets `key` of an inline table in place, keeping its key's and its old
/// value's spacing (the map's aligned columns).
fn set_keeping(t: &mut InlineTable, key: &str, v: Value) {
    match t.get_mut(key) {
        Some(old) => {
            let decor = old.decor().clone();
            *old = v;
            *old.decor_mut() = decor;
        }
        None => {
            t.insert(key, v);
        }
    }
}

/// The measured numbers into the document, checked as a robot file, then
/// written atomically.
fn write_calibrated(
    mut doc: DocumentMut,
    robot: &Robot,
    measured: &[Measured],
    out: &Path,
    force: bool,
) -> Result<(), Error> {
    let map = doc
        .get_mut("servo")
        .and_then(|s| s.get_mut("map"))
        .and_then(Item::as_array_mut)
        .ok_or_else(|| {
            Error::Usage("the robot file's servo.map is not an array of inline tables".into())
        })?;
    for m in measured {
        let entry = map
            .iter_mut()
            .filter_map(Value::as_inline_table_mut)
            .find(|t| t.get("id").and_then(Value::as_integer) == Some(i64::from(m.id)));
        let Some(t) = entry else { continue };
        set_keeping(t, "sign", Value::from(i64::from(m.sign)));
        set_keeping(t, "offset_deg", Value::from(rounded(m.offset_deg)));
    }
    if measured.iter().any(|m| m.limits_deg.is_some()) {
        write_limits(&mut doc, robot, measured)?;
    }
    let text = doc.to_string();
    Robot::from_toml_str(&text, out).map_err(|e| {
        Error::Usage(format!(
            "the calibrated file would not be a valid robot file, so nothing was written: {e}"
        ))
    })?;
    let overwrite = if force { Overwrite::Yes } else { Overwrite::No };
    write_atomic(out, overwrite, |w| w.write_all(text.as_bytes()))
        .map_err(|e| Error::Usage(format!("cannot write {}: {e}", out.display())))
}

/// Each leg's measured limits into its `[[legs]]` entry's `limits_deg`.
fn write_limits(doc: &mut DocumentMut, robot: &Robot, measured: &[Measured]) -> Result<(), Error> {
    let legs = doc
        .get_mut("legs")
        .and_then(Item::as_array_of_tables_mut)
        .ok_or_else(|| Error::Usage("the robot file has no [[legs]] to put limits in".into()))?;
    for m in measured {
        let (Some((lo, hi)), Some(entry)) =
            (m.limits_deg, robot.servo.map.iter().find(|e| e.id == m.id))
        else {
            continue;
        };
        let Some(leg) = legs
            .iter_mut()
            .find(|t| t.get("number").and_then(Item::as_integer) == Some(i64::from(entry.leg)))
        else {
            continue;
        };
        let limits = leg
            .entry("limits_deg")
            .or_insert(value(InlineTable::new()))
            .as_inline_table_mut()
            .ok_or_else(|| {
                Error::Usage(format!(
                    "leg {}'s limits_deg is not an inline table",
                    entry.leg
                ))
            })?;
        let mut pair = Array::new();
        pair.push(rounded(lo));
        pair.push(rounded(hi));
        limits.insert(JOINT_NAMES[entry.joint.index()], Value::Array(pair));
    }
    Ok(())
}
