//! Robot mode's commands: the bus options, standing up before a walk and
//! sitting down after it, `gait stand --robot`, `gait servos` and
//! `gait emulate`.

use std::path::Path;

use super::args::BusArgs;
use super::args::RobotArg;
use super::batch::write_output;
use super::common::{load_robot, load_world, print};
use crate::hw::robot::{RobotLink, Servos};
use crate::input::files::Overwrite;
use crate::lang;
use crate::rig::sit_pose;
use crate::robot::Robot;
use crate::sim::SimSettings;
use crate::Error;

fn hardware(e: crate::hw::fault::BusFault) -> Error {
    Error::Hardware(e.to_string())
}

/// Opens the bus on `port` for `robot`, paced to `period` s.
fn open(
    port: &str,
    bus: BusArgs,
    robot: &Robot,
    on_fault: crate::hw::robot::OnFault,
    period: f64,
) -> Result<RobotLink, Error> {
    RobotLink::open(port, bus.settings(robot), robot, on_fault, period).map_err(hardware)
}

/// Start-up's checks and settings. It fails before any torque is on, or
/// while turning it on: `on_fault` then turns it off again if so asked.
fn start_up(link: &mut dyn Servos) -> Result<(), Error> {
    if let Some(note) = link.note() {
        crate::errln!("{note}");
    }
    link.start().map_err(|e| {
        link.on_fault();
        hardware(e)
    })
}

/// `gait stand --robot PORT`: start-up checks, stand up over 2 s, hold the
/// stance (paced, with the same fault checks as a walk), sit down, torque off.
/// `gait stand --robot PORT`'s options.
pub(super) struct StandArgs {
    pub(super) bus: BusArgs,
    pub(super) seconds: f64,
    pub(super) on_fault: crate::hw::robot::OnFault,
    pub(super) imu: crate::hw::imu::ImuSpec,
    pub(super) json: bool,
}

/// What the IMU read while the robot held its stance, degrees.
#[derive(Debug, Default, serde::Serialize)]
struct Tilt {
    roll_deg: f64,
    pitch_deg: f64,
    /// The largest of |roll| and |pitch| over the hold.
    max_deg: f64,
}

pub(super) fn stand_robot(robot: &Robot, port: &str, args: StandArgs) -> Result<(), Error> {
    let period = lang::Settings::default().control_period;
    crate::interrupt::catch();
    let bus = crate::rig::BusConfig {
        port: port.to_string(),
        baud: args.bus.baud,
        timeout: args.bus.timeout(),
        on_fault: args.on_fault,
        realtime: None,
    };
    let link = crate::rig::open_servos(&bus, robot, period, &args.imu)?;
    let imu = match args.imu {
        crate::hw::imu::ImuSpec::Bus { .. } => None, // opened on the link
        ref spec => crate::rig::open_imu(spec).map_err(Error::Hardware)?,
    };
    print(&stand_on(robot, link, imu, port, &args)?)
}

/// The stand on open servos (the bus IMU attached, with `--imu bus`): what
/// `gait stand --robot` prints.
fn stand_on(
    robot: &Robot,
    mut link: Box<dyn Servos>,
    imu: Option<Box<dyn crate::hw::imu::Imu>>,
    port: &str,
    args: &StandArgs,
) -> Result<String, Error> {
    let model = crate::sim::Model::build(robot, &SimSettings::default())?;
    let stance = model.joint_angles();
    let period = lang::Settings::default().control_period;
    let mut imu = imu;
    start_up(link.as_mut())?;
    let reads_imu = imu.is_some() || matches!(args.imu, crate::hw::imu::ImuSpec::Bus { .. });
    let mut tilt = reads_imu.then(Tilt::default);
    let up = link.move_to(&stance, 2.0);
    let mut held = 0u64;
    let stood = up.map_err(crate::run::Fault::from).and_then(|()| {
        for _ in 0..(args.seconds / period).round() as u64 {
            crate::hw::robot::ServoBus::period(link.as_mut(), &stance)?;
            held += 1;
            if let Some(t) = tilt.as_mut() {
                let read = match imu.as_mut() {
                    Some(imu) => imu.read(&crate::hw::imu::ImuInput::of(&model), period),
                    // The bus IMU, attached when the bus was opened.
                    None => link
                        .imu(period)
                        .unwrap_or_else(|| Err("no IMU is attached to the bus".into())),
                };
                let [r, p] = read.map_err(crate::run::Fault::Imu)?;
                if !(r.is_finite() && p.is_finite()) {
                    return Err(crate::run::Fault::Imu(format!(
                        "the IMU reads roll {r}, pitch {p}"
                    )));
                }
                (t.roll_deg, t.pitch_deg) = (r.to_degrees(), p.to_degrees());
                t.max_deg = t.max_deg.max(t.roll_deg.abs()).max(t.pitch_deg.abs());
            }
        }
        Ok(())
    });
    let seconds = held as f64 * period;
    match stood {
        Err(e @ crate::run::Fault::Interrupted(_)) => {
            // Ctrl-C: no sitting down, the servos hold (or go limp); what
            // was held is printed all the same.
            link.on_fault();
            let text = stand_report(robot, port, args, seconds, link.as_ref(), tilt, true);
            print(&text)?;
            crate::errln!(
                "{e} after {seconds:.2} s of the hold; {}",
                args.on_fault.outcome()
            );
            return Err(Error::Reported(crate::run::EXIT_INTERRUPTED));
        }
        Err(e) => {
            link.on_fault();
            return Err(Error::Hardware(format!("{e}; {}", args.on_fault.outcome())));
        }
        Ok(()) => {}
    }
    if let Err(e) = link.shut_down(&sit_pose(robot)) {
        link.on_fault();
        return Err(Error::Hardware(format!(
            "{e} while sitting down; {}",
            args.on_fault.outcome()
        )));
    }
    Ok(stand_report(
        robot,
        port,
        args,
        seconds,
        link.as_ref(),
        tilt,
        false,
    ))
}

/// What `gait stand --robot` prints: the hold's time, the bus's cost and the
/// IMU's last reading, as text or JSON.
fn stand_report(
    robot: &Robot,
    port: &str,
    args: &StandArgs,
    seconds: f64,
    link: &dyn Servos,
    tilt: Option<Tilt>,
    interrupted: bool,
) -> String {
    if args.json {
        let mut v = serde_json::json!({
            "robot": robot.name,
            "port": port,
            "seconds": seconds,
            "link": link.report(),
            "imu": tilt,
        });
        if interrupted {
            v["interrupted"] = true.into();
        }
        return v.to_string() + "\n";
    }
    let imu_line = tilt.map_or(String::new(), |t| {
        format!(
            "IMU at the end of the hold: roll {:.1}°, pitch {:.1}° (largest {:.1}°)\n",
            t.roll_deg, t.pitch_deg, t.max_deg
        )
    });
    let how = if interrupted {
        "was interrupted"
    } else {
        "sat down"
    };
    format!(
        "{} stood {seconds:.1} s on {port} and {how}; {}\n{imu_line}",
        robot.name,
        link.bus_cost()
    )
}

/// `gait servos`: what each mapped servo answers, as a table or JSON.
pub(super) fn servos(
    port: &str,
    robot_file: Option<&Path>,
    bus: BusArgs,
    json: bool,
) -> Result<(), Error> {
    super::robot_args::port_not_file(port)?;
    let robot = load_robot(robot_file)?;
    let family = robot.servo.family();
    if family.table.is_none() {
        let file = robot_file.map_or(String::new(), |f| format!(" --robot-file {}", f.display()));
        return Err(Error::Usage(format!(
            "{}'s servos are on PCA9685 boards (servo.family = \"{}\"): PWM servos cannot be \
             listed, as they give no readings; `gait stand --robot {port}{file}` stands them up",
            robot.name, family.name
        )));
    }
    let period = lang::Settings::default().control_period;
    let link = open(port, bus, &robot, crate::hw::robot::OnFault::Hold, period)?;
    let (text, result) = survey_on(link, port, json);
    print(&text)?;
    result
}

/// The survey on an open link: the table (or JSON) to print, and whether
/// every servo answered as mapped.
fn survey_on(mut link: RobotLink, port: &str, json: bool) -> (String, Result<(), Error>) {
    let found = link.survey();
    let family = link.family();
    let text = if json {
        serde_json::to_string(&found).expect("survey serialises") + "\n"
    } else {
        let mut t = format!(
            "{:>5}  {:<12} {:<10} {:>18}  {:>7}  {:>5}  {}\n",
            "servo", "joint", "model", "position", "supply", "temp", "torque"
        );
        for s in &found {
            let joint = format!("leg {} {}", s.leg, s.joint);
            match (&s.error, s.model) {
                (Some(e), None) => t += &format!("{:>5}  {joint:<12} {e}\n", s.id),
                _ => {
                    // The model's name where the family has it (the AX-12
                    // family's two by their own), else its number.
                    let model = match s.model {
                        Some(18) if family.name == "ax12" => "AX-18A".to_string(),
                        Some(m) if family.models.contains(&m) => family.label.to_string(),
                        Some(m) => format!("model {m}"),
                        None => String::new(),
                    };
                    t += &format!(
                        "{:>5}  {joint:<12} {model:<10} {:>4} ({:>7.1} deg)  {:>5.1} V  {:>2} °C  {}\n",
                        s.id,
                        s.position_ticks.unwrap_or_default(),
                        s.angle_deg.unwrap_or_default(),
                        s.voltage_v.unwrap_or_default(),
                        s.temperature_c.unwrap_or_default(),
                        if s.torque_on == Some(true) { "on" } else { "off" }
                    );
                }
            }
            for n in &s.notes {
                t += &format!("{:>5}  note: {n}\n", "");
            }
        }
        let ok = found.iter().filter(|s| s.error.is_none()).count();
        t += &format!(
            "{ok} of {} servos answer as mapped on {port} at {} baud\n",
            found.len(),
            link.baud
        );
        t
    };
    let bad: Vec<&String> = found.iter().filter_map(|s| s.error.as_ref()).collect();
    let result = match bad.first() {
        None => Ok(()),
        Some(first) => Err(Error::Hardware(format!(
            "{} of {} servos are not as mapped; first: {first}",
            bad.len(),
            found.len()
        ))),
    };
    (text, result)
}

pub(super) fn emulate(c: &super::args::EmulateCmd) -> Result<(), Error> {
    crate::input::files::Io::new()
        .input_if("the robot file", c.robot_file.as_deref())
        .input_if("the world file", c.world.as_deref())
        .input("the --link", &c.link)
        .output("--stats", c.stats.as_deref())
        .check()
        .map_err(Error::Usage)?;
    let mut robot = load_robot(c.robot_file.as_deref())?;
    if let Some(name) = c.family {
        robot.servo = robot.servo.with_family(name);
    }
    let family = robot.servo.family();
    if family.table.is_none() {
        let given = match c.family {
            Some(_) => format!("--family {}", family.name),
            None => format!("{}'s servo.family = \"{}\"", robot.name, family.name),
        };
        return Err(Error::Usage(format!(
            "{given}: {} boards take pulses over I2C, not a serial bus, so there is no \
             bus to emulate; robot mode drives them open loop (--robot /dev/i2c-N)",
            family.label
        )));
    }
    let imu_id = c.imu_id.unwrap_or(crate::hw::protocol::imu_reg::DEFAULT_ID);
    // A fault must act on something: a servo of the robot, or the IMU that
    // answers with --world.
    let servos: Vec<u8> = robot.servo.map.iter().map(|m| m.id).collect();
    let imu = c.world.is_some().then_some(imu_id);
    let faults = c
        .faults
        .iter()
        .map(|f| {
            crate::hw::emulator::Fault::parse(f)
                .and_then(|fault| fault.check_id(&servos, imu).map(|()| fault))
                .map_err(|e| Error::Usage(format!("--fault {f}: {e}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let plant = match &c.world {
        Some(path) => {
            let world = crate::world::World::load(path)?;
            if robot.servo.map.iter().any(|m| m.id == imu_id) {
                return Err(Error::Usage(format!(
                    "--imu-id {imu_id}: a servo of {} has that id; give the IMU another",
                    robot.name
                )));
            }
            Some((
                crate::sim::plant::WirePlant::spawn(&robot, &world)?,
                world.name,
            ))
        }
        None => None,
    };
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = std::sync::Arc::clone(&stop);
    let _ = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst));
    let ids = robot.servo.map.iter().map(|m| m.id);
    let mut emu = crate::hw::emulator::Emulator::new(family, ids, faults)
        .with_top_speed(robot.servo.no_load_speed_rpm);
    let what = match plant {
        Some((p, world)) => {
            emu = emu.with_physics(Box::new(p), imu_id);
            format!(
                ", moving a simulated {} in `{world}`, with its IMU at id {imu_id}",
                robot.name
            )
        }
        None => String::new(),
    };
    let clock = crate::hw::clock::SystemClock::new();
    let link = &c.link;
    let ready = || {
        crate::errln!(
            "emulating {} {} servos at {}{what} (Ctrl-C to stop)",
            robot.servo.map.len(),
            family.label,
            link.display()
        )
    };
    crate::hw::pty::serve(link, &mut emu, &stop, &clock, ready).map_err(|e| match e {
        crate::hw::pty::ServeError::LinkTaken { .. }
        | crate::hw::pty::ServeError::LinkLive { .. } => Error::Usage(e.to_string()),
        crate::hw::pty::ServeError::Failed(m) => Error::Hardware(m),
    })?;
    if let Some(path) = &c.stats {
        let json = serde_json::to_string_pretty(emu.final_stats()).expect("stats serialise") + "\n";
        // Naming the file asks for it: an older one is replaced, atomically.
        write_output(path, Overwrite::Yes, json.as_bytes())?;
    }
    Ok(())
}

/// `gait stand`: the simulated robot, or the real one with `--robot PORT`.
pub(super) fn stand(c: super::args::StandCmd) -> Result<(), Error> {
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
    let report = crate::sim::stand::stand_in(&robot, &SimSettings::default(), &world, c.seconds)?;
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

#[cfg(test)]
mod tests {
    //! `gait stand --robot` and `gait servos` on the in-process bus.

    use super::*;
    use crate::hw::emulator::Fault;
    use crate::hw::local::LocalBus;
    use crate::hw::robot::{OnFault, BUS_TIMEOUT_MS};
    use std::time::Duration;

    const TIMEOUT: Duration = Duration::from_millis(BUS_TIMEOUT_MS);
    const HEXAPOD: &str = include_str!("../../robots/hexapod.toml");

    /// The shipped hexapod with `from` in its file replaced by `to`.
    fn hexapod_with(from: &str, to: &str) -> Robot {
        assert!(HEXAPOD.contains(from), "{from}");
        let text = HEXAPOD.replace(from, to);
        Robot::from_toml_str(&text, Path::new("test.toml")).unwrap()
    }

    fn stand_args(seconds: f64, on_fault: OnFault, json: bool) -> StandArgs {
        StandArgs {
            bus: BusArgs {
                baud: None,
                bus_timeout: BUS_TIMEOUT_MS,
            },
            seconds,
            on_fault,
            imu: crate::hw::imu::ImuSpec::None,
            json,
        }
    }

    /// Issue 10, bug 13: `--baud` had a literal default and the robot file's
    /// `servo.baud` was never read. Now the file's is the default.
    #[test]
    fn the_baud_rate_comes_from_the_robot_file_unless_given() {
        let robot = hexapod_with("baud = 1000000", "baud = 57600");
        let bus = |baud| BusArgs {
            baud,
            bus_timeout: 30,
        };
        assert_eq!(bus(None).settings(&robot).baud, 57_600);
        assert_eq!(bus(Some(115_200)).settings(&robot).baud, 115_200);
        let emulated = LocalBus::new(&robot, Vec::new());
        let (text, result) = survey_on(emulated.link(&robot, TIMEOUT), "bus", false);
        assert!(result.is_ok());
        assert!(
            text.ends_with("18 of 18 servos answer as mapped on bus at 57600 baud\n"),
            "{text}"
        );
    }

    /// 2 s up, 1 s hold, 1.5 s down at 10 ms: 450 SYNC_WRITEs, then the one
    /// that turns the torque off; the simulated IMU on the level model reads
    /// gravity alone, about 0° (0.1° is far below a mounting error).
    #[test]
    fn stand_stands_up_holds_and_sits_down() {
        let robot = Robot::default_hexapod();
        let bus = LocalBus::new(&robot, Vec::new());
        let imu = crate::rig::open_imu(&crate::hw::imu::ImuSpec::Sim).unwrap();
        let args = stand_args(1.0, OnFault::Hold, true);
        let text = stand_on(
            &robot,
            Box::new(bus.link(&robot, TIMEOUT)),
            imu,
            "bus",
            &args,
        )
        .unwrap();
        let json: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
        assert_eq!(json["link"]["sync_writes"].as_u64(), Some(450));
        let tilt = json["imu"]["max_deg"].as_f64().unwrap();
        assert!(tilt.abs() < 0.1, "{tilt}°");
        let stats = bus.stats();
        assert_eq!(stats.packets["SYNC_WRITE"], 451);
        assert!(stats.torque_on.is_empty());
    }

    /// A tibia 15° outside its joint's limits at start-up (the emulated
    /// servos sit at their centre, −90° for a tibia): nothing moves, no
    /// torque goes on, and the message says which servo and what to do.
    #[test]
    fn start_up_refuses_a_servo_far_outside_its_limits() {
        let robot = hexapod_with("tibia = [-160.0, 0.0]", "tibia = [-160.0, -105.0]");
        let bus = LocalBus::new(&robot, Vec::new());
        let args = stand_args(1.0, OnFault::Hold, false);
        let e = stand_on(
            &robot,
            Box::new(bus.link(&robot, TIMEOUT)),
            None,
            "bus",
            &args,
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "robot: servo 3 (leg 1 tibia) is at -90.0°, 14.9° outside its joint's limits \
             (-160.0 to -104.9°): move the leg inside them by hand (no torque was turned on)"
        );
        let stats = bus.stats();
        assert!(stats.torque_on.is_empty());
        assert!(!stats.packets.contains_key("SYNC_WRITE"));
    }

    /// 5° outside (within the 10° allowed): the stand-up starts from the
    /// nearest limit, so no goal ever leaves the limits, and the tibias'
    /// goals reach their new limit (−95°).
    #[test]
    fn a_servo_a_little_outside_its_limits_starts_from_the_nearest() {
        let robot = hexapod_with("tibia = [-160.0, 0.0]", "tibia = [-160.0, -95.0]");
        let bus = LocalBus::new(&robot, Vec::new());
        let args = stand_args(1.0, OnFault::Hold, false);
        stand_on(
            &robot,
            Box::new(bus.link(&robot, TIMEOUT)),
            None,
            "bus",
            &args,
        )
        .unwrap();
        let stats = bus.stats();
        for (id, g) in &stats.goals {
            let (lo, hi) = stats.limits[id];
            assert!(
                lo <= g.min && g.max <= hi,
                "servo {id}: {g:?} outside {lo}..{hi}"
            );
        }
        assert_eq!(stats.goals[&3].max, stats.limits[&3].1);
    }

    /// A fault while the robot stands, with `--on-fault torque-off`: named,
    /// and every servo limp.
    #[test]
    fn a_fault_while_standing_turns_the_torque_off() {
        let robot = Robot::default_hexapod();
        let faults = vec![Fault::parse("overload:id=3:after=4").unwrap()];
        let bus = LocalBus::new(&robot, faults);
        let mut link = bus.link(&robot, TIMEOUT);
        link.on_fault = OnFault::TorqueOff;
        let args = stand_args(3.0, OnFault::TorqueOff, false);
        let e = stand_on(&robot, Box::new(link), None, "bus", &args).unwrap_err();
        assert_eq!(e.exit_code(), crate::error::exit::USAGE_IO_HARDWARE);
        assert_eq!(
            e.to_string(),
            "robot: servo 3 (leg 1 tibia) reports an error: overload; the torque is off"
        );
        assert!(bus.stats().torque_on.is_empty());
    }
}
