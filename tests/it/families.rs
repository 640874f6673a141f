//! Every bus family (Dynamixel Protocol 1.0 and 2.0, Feetech STS and SCS)
//! in process, the link against the emulator on one manual clock: a whole
//! session (start-up, stand-up, walking periods, sit-down) and the faults
//! that must stop a walk. The end-to-end walks, `gait emulate --family F`
//! on a pseudo-terminal, are in `family_walks` below.

use std::time::Duration;

use gaitscript::hw::emulator::Fault;
use gaitscript::hw::family::{FamilyName, FAMILIES};
use gaitscript::hw::local::{LocalBus, PERIOD_S};
use gaitscript::hw::robot::{OnFault, ServoBus, BUS_TIMEOUT_MS};
use gaitscript::robot::Robot;

use crate::robot_mode::in_process::pose;

const TIMEOUT: Duration = Duration::from_millis(BUS_TIMEOUT_MS);

/// The bus families: all but the PCA9685's.
fn bus_families() -> Vec<FamilyName> {
    FAMILIES
        .iter()
        .filter(|f| f.table.is_some())
        .map(|f| serde_json::from_value(serde_json::json!(f.name)).unwrap())
        .collect()
}

/// The default hexapod with `name`'s servos.
fn robot_of(name: FamilyName) -> Robot {
    let mut robot = Robot::default_hexapod();
    robot.servo = robot.servo.with_family(name);
    robot
}

/// A session as `gait run --robot` drives it, for each family: one
/// SYNC_WRITE a period (and one for the torque off), every goal inside the
/// limits start-up wrote, every reading within 5° of its target (the fault
/// is at 20°; a wrong byte order, width or address is off by far more), at
/// the family's nominal supply (the emulator's) and 35 °C, and each
/// family's own model number accepted.
#[test]
fn every_bus_family_walks_a_session() {
    for name in bus_families() {
        let robot = robot_of(name);
        let bus = LocalBus::new(&robot, Vec::new());
        let mut link = bus.link(&robot, TIMEOUT);
        link.start().unwrap_or_else(|e| panic!("{name:?}: {e}"));
        link.move_to(&pose(0.0), 2.0).unwrap();
        for k in 0..300 {
            let t = f64::from(k) * PERIOD_S;
            let r = link.period(&pose(t)).unwrap().expect("a bus servo reads");
            let target = pose(t)[usize::from(r.id - 1) / 3][usize::from(r.id - 1) % 3];
            assert!(
                (r.angle - target).abs().to_degrees() < 5.0,
                "{name:?}: servo {} at {}°, sent {}°",
                r.id,
                r.angle.to_degrees(),
                target.to_degrees()
            );
            let volts = robot.servo.family().supply_v.1;
            assert_eq!((r.voltage, r.temperature), (volts, 35.0), "{name:?}");
        }
        link.shut_down(&pose(0.0)).unwrap();
        let (ours, stats) = (link.stats().clone(), bus.stats());
        assert_eq!(ours.periods, 200 + 300 + 150, "{name:?}");
        assert_eq!(stats.packets["SYNC_WRITE"], ours.periods + 1, "{name:?}");
        assert_eq!(stats.goals.len(), 18, "{name:?}");
        for (id, g) in &stats.goals {
            let (lo, hi) = stats.limits[id];
            assert!(lo <= g.min && g.max <= hi, "{name:?} servo {id}: {g:?}");
            assert_eq!(g.count, ours.periods, "{name:?} servo {id}");
        }
        assert!(
            stats.torque_on.is_empty(),
            "{name:?}: the sit-down turns it off"
        );
    }
}

/// Start-up, the stand-up, then walking until a fault, which must come.
fn fault_of(name: FamilyName, fault: &str) -> String {
    let robot = robot_of(name);
    let bus = LocalBus::new(&robot, vec![Fault::parse(fault).unwrap()]);
    let mut link = bus.link(&robot, TIMEOUT);
    link.on_fault = OnFault::Hold;
    let e = (|| {
        link.start()?;
        link.move_to(&pose(0.0), 2.0)?;
        for k in 0..1000 {
            link.period(&pose(f64::from(k) * PERIOD_S))?;
        }
        Ok::<(), gaitscript::hw::fault::BusFault>(())
    })();
    e.expect_err("no fault").to_string()
}

/// A silent servo, an error bit and a vanished bus stop every family with
/// the message robot mode prints (exit 2 is `gait run`'s for any of them:
/// the end-to-end tests check it). Protocol 2.0 has one alert bit for every
/// hardware fault; the link reads the hardware error status to name it.
#[test]
fn a_silent_servo_an_error_bit_and_a_vanished_bus_stop_every_family() {
    for name in bus_families() {
        assert_eq!(
            fault_of(name, "drop:id=5:after=3"),
            "servo 5 (leg 2 femur) does not answer (timeout), 3 tries",
            "{name:?}"
        );
        assert_eq!(
            fault_of(name, "overload:id=7:after=3"),
            "servo 7 (leg 3 coxa) reports an error: overload",
            "{name:?}"
        );
        assert_eq!(
            fault_of(name, "overheat:id=2:after=3"),
            "servo 2 (leg 1 femur) reports an error: overheating",
            "{name:?}"
        );
        let gone = fault_of(name, "disappear:after=3");
        assert!(gone.contains("the servo bus is gone"), "{name:?}: {gone}");
    }
}

/// `gait servos` on each family: every servo's whole control table read,
/// its model, its position at the centre (the emulator's start) as the
/// joint's angle through the map, the nominal supply and 35 °C, the torque
/// off, and no note (the supply inside the family's range, no temperature
/// at its limit).
#[test]
fn servos_lists_every_family() {
    for name in bus_families() {
        let robot = robot_of(name);
        let family = robot.servo.family();
        let bus = LocalBus::new(&robot, Vec::new());
        let mut link = bus.link(&robot, TIMEOUT);
        let found = link.survey();
        assert_eq!(found.len(), 18, "{name:?}");
        for s in found {
            assert_eq!(s.error, None, "{name:?}");
            assert_eq!(s.model, Some(family.models[0]), "{name:?}");
            assert_eq!(s.position_ticks, Some(family.center as u16), "{name:?}");
            let volts = family.supply_v.1;
            assert_eq!(
                (s.voltage_v, s.temperature_c),
                (Some(volts), Some(35)),
                "{name:?}"
            );
            assert_eq!(s.torque_on, Some(false), "{name:?}");
            let m = robot.servo.map.iter().find(|m| m.id == s.id).unwrap();
            let want = -f64::from(m.sign) * m.offset_deg;
            assert!(
                (s.angle_deg.unwrap() - want).abs() < 1e-9,
                "{name:?} servo {}",
                s.id
            );
            assert!(s.notes.is_empty(), "{name:?}: {:?}", s.notes);
        }
    }
}

/// A robot file of one family against servos of another: start-up stops
/// at the first servo, before any torque, and says which model it found.
#[test]
fn servos_of_another_model_are_refused_at_start_up() {
    let robot = robot_of(FamilyName::Xm430);
    let bus = LocalBus::new(&robot_of(FamilyName::Xl430), Vec::new());
    let mut link = bus.link(&robot, TIMEOUT);
    assert_eq!(
        link.start().unwrap_err().to_string(),
        "servo 1 (leg 1 coxa) is model 1060, not an XM430-W350 (1020, 1030): is servo.family right?"
    );
    assert!(bus.stats().torque_on.is_empty());
}

mod family_walks {
    //! `gait run gaits/tripod.gait --robot PTY --robot-file F` against
    //! `gait emulate --family F`, for each bus family at once (each pair
    //! takes a tenth of a core, the walk 2 cycles in real time).

    use std::path::{Path, PathBuf};
    use std::process::Command;

    use serde_json::Value;

    use crate::common::*;
    use crate::robot_mode::{every_goal_is_inside_its_limits, two_cycle_tripod};

    /// The X-series hexapod's file as `family`'s: the same robot, with the
    /// family's ticks where they differ (the SCS0009's 1024 over 300°).
    fn robot_file(dir: &Path, family: &str) -> PathBuf {
        let text = std::fs::read_to_string(root().join("robots/hexapod-xl430.toml")).unwrap();
        let mut text = text.replace("family = \"xl430\"", &format!("family = \"{family}\""));
        if family == "scs0009" {
            text = text
                .replace("range_deg = 360.0", "range_deg = 300.0")
                .replace("ticks = 4096", "ticks = 1024")
                .replace("center_tick = 2048", "center_tick = 512")
                .replace("# moving_speed_rpm", "# (no moving speed on an SCS0009)");
        }
        let path = dir.join(format!("{family}.toml"));
        std::fs::write(&path, text).unwrap();
        path
    }

    /// One family's walk, with `fault` injected if any: the emulator's
    /// statistics and the run's output.
    fn walk(
        dir: &Path,
        family: &str,
        gait_file: &Path,
        fault: Option<&str>,
    ) -> (Value, std::process::Output, PathBuf) {
        let robot = robot_file(dir, family);
        let name = format!("{family}{}", if fault.is_some() { "-fault" } else { "" });
        let link = dir.join(format!("{name}.bus"));
        let stats = dir.join(format!("{name}.json"));
        let (r, st) = (robot.to_str().unwrap(), stats.to_str().unwrap());
        let mut args = vec!["--family", family, "--robot-file", r, "--stats", st];
        if let Some(f) = fault {
            args.extend(["--fault", f]);
        }
        let mut emu = spawn_emulator(&link, &args);
        let out = gait(&[
            "run",
            gait_file.to_str().unwrap(),
            "--robot",
            link.to_str().unwrap(),
            "--robot-file",
            robot.to_str().unwrap(),
            "--json",
            "--bus-timeout",
            "250",
        ]);
        let _ = Command::new("kill")
            .arg("-TERM")
            .arg(emu.id().to_string())
            .status();
        let _ = emu.wait();
        let stats = serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
        (stats, out, robot)
    }

    /// Each family walks the tripod's 2 cycles: exit 0, one SYNC_WRITE a
    /// period, every goal inside the limits, the servos within 5° of their
    /// goals, and Table 2 within 1 % of the simulated walk of the same
    /// robot file (the model the engine runs is the same; the bus only
    /// carries its targets, so more than 1 % would be a lost or late period).
    #[test]
    fn every_bus_family_walks_the_tripod_on_its_emulator() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let gait_file = two_cycle_tripod(dir);
        let families = ["xl430", "xm430", "xl330", "sts3215", "scs0009"];
        // And beside them, a silent servo, an error bit and a vanished bus
        // on three protocols' emulators: each stops the walk with exit 2.
        let faults = [
            (
                "xl430",
                "drop:id=5:after=3",
                "servo 5 (leg 2 femur) does not answer (timeout), 3 tries",
            ),
            (
                "sts3215",
                "overload:id=7:after=3",
                "servo 7 (leg 3 coxa) reports an error: overload",
            ),
            ("scs0009", "disappear:after=3", "the servo bus is gone"),
        ];
        let (runs, faulted): (Vec<_>, Vec<_>) = std::thread::scope(|s| {
            let walks: Vec<_> = families
                .iter()
                .map(|f| s.spawn(|| walk(dir, f, &gait_file, None)))
                .collect();
            let faults: Vec<_> = faults
                .iter()
                .map(|(f, fault, _)| s.spawn(|| walk(dir, f, &gait_file, Some(fault))))
                .collect();
            let join = |v: Vec<std::thread::ScopedJoinHandle<'_, _>>| {
                v.into_iter().map(|h| h.join().unwrap()).collect::<Vec<_>>()
            };
            (join(walks), join(faults))
        });
        for ((family, fault, want), (_, out, _)) in faults.iter().zip(faulted) {
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(2), "{family} {fault}: {err}");
            assert!(err.contains(want), "{family} {fault}: {err}");
        }
        // One simulation for all: the files differ in their servos' wire
        // and ticks, which the model does not have.
        let xl430 = robot_file(dir, "xl430");
        let sim = gait(&[
            "run",
            gait_file.to_str().unwrap(),
            "--robot",
            xl430.to_str().unwrap(),
            "--json",
        ]);
        let sim: Value = serde_json::from_str(stdout(&sim).trim()).unwrap();
        for (family, (stats, out, _)) in families.iter().zip(runs) {
            assert_eq!(out.status.code(), Some(0), "{family}: {}", stderr(&out));
            let json: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
            let periods = json["robot"]["periods"].as_u64().unwrap();
            assert!(periods > 1150, "{family}: {periods} periods");
            assert_eq!(
                stats["packets"]["SYNC_WRITE"].as_u64(),
                Some(periods + 1),
                "{family}"
            );
            let following = json["robot"]["worst_following_error_deg"].as_f64().unwrap();
            assert!(following < 5.0, "{family}: {following}°");
            every_goal_is_inside_its_limits(&stats);
            table2_within(&json, &sim, 0.01, family);
        }
    }
}
