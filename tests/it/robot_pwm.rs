//! Robot mode on PCA9685 boards (robots/freenove.toml), in process: the
//! rig's robot-mode run with the link on a recording I2C device
//! (`hw::fake_i2c`) and a manual clock, so the stand-up, the walk and the
//! sit-down take no real time. The shipped tripod, cut to 2 cycles.

use crate::common::*;

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::time::Duration;

use gaitscript::hw::clock::{Clock, ManualClock};
use gaitscript::hw::fake_i2c::FakeI2c;
use gaitscript::hw::imu::ImuSpec;
use gaitscript::hw::pwm::{PwmLink, OPEN_LOOP};
use gaitscript::hw::robot::{OnFault, ServoBus};
use gaitscript::lang::{analyze_text, Options, Program};
use gaitscript::rig::{sit_pose, BusConfig, Config, Ran, Rig};
use gaitscript::robot::servo_map::ServoMap;
use gaitscript::robot::Robot;
use gaitscript::run::{Fault, Outcome};
use gaitscript::world::World;

/// The shipped tripod, 2 cycles, on robots/freenove.toml.
fn tripod_on_freenove() -> (Program, Robot) {
    let text = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    let two = text.replace("walk tripod 5 cycles", "walk tripod 2 cycles");
    assert_ne!(two, text);
    let opts = Options {
        robot: Some(root().join("robots/freenove.toml")),
        ..Options::default()
    };
    let a = analyze_text(
        "tripod.gait",
        &two,
        &root().join("gaits"),
        &opts,
        &gaitscript::import::load_robot,
    )
    .unwrap();
    (a.program.clone().expect("the tripod compiles"), a.robot)
}

/// A run's configuration, the rows kept: robot mode with `on_fault` (the
/// port is never opened: the link is given), or the simulation alone.
fn config(robot_mode: Option<OnFault>) -> Config {
    let bus = robot_mode.map(|on_fault| BusConfig {
        port: "/dev/i2c-test".into(),
        baud: None,
        timeout: Duration::from_millis(30),
        on_fault,
        realtime: None,
    });
    let mut c = Config::new(World::flat(), false, false, bus, ImuSpec::None, false).unwrap();
    c.trace = true;
    c
}

/// Robot mode through the rig on `bus`, paced by `clock`, as `gait run
/// --robot /dev/i2c-N` runs it once it has opened the bus.
fn run_on(bus: &FakeI2c, clock: Arc<ManualClock>, on_fault: OnFault) -> (Ran, Robot) {
    let (program, robot) = tripod_on_freenove();
    let mut rig = Rig::build(&program, &robot, &config(Some(on_fault))).unwrap();
    let period = rig.engine.control_period();
    let link = PwmLink::on_device(
        bus.clone(),
        &robot,
        on_fault,
        period,
        clock,
        &sit_pose(&robot),
    );
    assert_eq!(link.note(), Some(OPEN_LOOP));
    rig.start_on(Box::new(link)).unwrap();
    (rig.run(), robot)
}

/// The channels each LED write carried: (address, channel) per write time.
fn channels_by_time(bus: &FakeI2c) -> BTreeMap<Duration, Vec<(u8, u8)>> {
    let mut out: BTreeMap<Duration, Vec<(u8, u8)>> = BTreeMap::new();
    for w in &bus.record().writes {
        let (reg, data) = (w.bytes[0], &w.bytes[1..]);
        if !(0x06..=0x45).contains(&reg) {
            continue; // MODE1, PRESCALE
        }
        assert_eq!((reg - 0x06) % 4, 0, "a write from a channel's start: {w:?}");
        assert_eq!(data.len() % 4, 0, "whole channels: {w:?}");
        let first = (reg - 0x06) / 4;
        let slot = out.entry(w.t).or_default();
        slot.extend((0..data.len() as u8 / 4).map(|k| (w.address, first + k)));
    }
    out
}

/// The robot's channels: (address, channel) of each map id.
fn mapped(robot: &Robot) -> BTreeSet<(u8, u8)> {
    let boards = robot.servo.pwm_boards().addresses;
    robot
        .servo
        .map
        .iter()
        .map(|m| (boards[usize::from(m.id / 16)], m.id % 16))
        .collect()
}

/// The whole session on the recording bus: start-up, the 2 s stand-up,
/// the walk, the sit-down. Table 2's metrics are the simulation's within
/// 1 % (the model is the same engine's, and nothing read feeds back: they
/// match to the bit, seen; 1 % is the bus walk's tolerance, kept); every
/// period writes each of the 18 mapped channels exactly once (start-up and
/// the final torque-off once more each, full off) and no other channel;
/// every pulse lies within its joint's limits' pulses (both rounded to
/// counts the same way, so exactly); the trace's servo columns are empty.
#[test]
fn the_tripod_walks_on_pca9685_boards_open_loop() {
    let clock = Arc::new(ManualClock::new());
    let bus = FakeI2c::new().with_clock(clock.clone());
    let (ran, robot) = run_on(&bus, clock.clone(), OnFault::Hold);
    assert_eq!(ran.report.outcome, Outcome::Completed);
    assert_eq!((ran.exit_code(), ran.shutdown.clone()), (0, Ok(())));
    let stats = ran.robot_stats.clone().unwrap();
    let periods = stats["periods"].as_u64().unwrap();
    // 200 up, the walk's rows, 150 down.
    assert_eq!(periods, 200 + ran.report.trace.len() as u64 + 150);
    assert!(clock.now().as_secs_f64() >= periods as f64 * 0.01);

    let (program, _) = tripod_on_freenove();
    let sim = Rig::build(&program, &robot, &config(None)).unwrap().run();
    let (w, s) = (&ran.report.walks[0], &sim.report.walks[0]);
    assert_eq!(w.cycles, 2);
    for (m, a, b) in [
        ("mean_error_mm", w.mean_error_mm, s.mean_error_mm),
        ("rms_error_mm", w.rms_error_mm, s.rms_error_mm),
        ("area_mm_s", w.area_mm_s, s.area_mm_s),
        ("max_error_mm", w.max_error_mm, s.max_error_mm),
        ("distance_mm", w.distance_mm, s.distance_mm),
        ("velocity_mm_s", w.velocity_mm_s, s.velocity_mm_s),
    ] {
        assert!(
            (a - b).abs() <= 0.01 * b.abs(),
            "{m}: robot {a}, simulation {b}"
        );
    }

    let want = mapped(&robot);
    assert_eq!(want.len(), 18);
    let groups = channels_by_time(&bus);
    assert_eq!(
        groups.len() as u64,
        periods + 2,
        "start-up, each period, the torque-off"
    );
    for (t, written) in &groups {
        let set: BTreeSet<(u8, u8)> = written.iter().copied().collect();
        assert_eq!(set.len(), written.len(), "a channel twice at {t:?}");
        assert_eq!(set, want, "at {t:?}");
    }
    let map = ServoMap::new(&robot);
    let counts = PwmLink::on_device(
        FakeI2c::new(),
        &robot,
        OnFault::Hold,
        0.01,
        clock,
        &sit_pose(&robot),
    );
    let record = bus.record();
    let boards = robot.servo.pwm_boards().addresses;
    for j in &map.joints {
        let at = (boards[usize::from(j.id / 16)], j.id % 16);
        let log = record.channels[&at];
        let (lo, hi) = map.limit_ticks(j);
        let (min, max) = (log.min_off.unwrap(), log.max_off.unwrap());
        assert!(
            counts.off_count(lo) <= min && max <= counts.off_count(hi),
            "servo {}: OFF {min}..{max} outside {}..{}",
            j.id,
            counts.off_count(lo),
            counts.off_count(hi)
        );
        assert_eq!(log.writes, periods + 2, "servo {}", j.id);
        assert_eq!(
            log.full_off, 2,
            "start-up's and the sit-down's, servo {}",
            j.id
        );
        // The sit-down ends limp: the last write is full off.
        assert_eq!(record.channel(at.0, at.1).1 & 0x1000, 0x1000);
    }
    drop(record);

    assert!(ran.report.trace.iter().all(|r| r.servo.is_none()));
    let mut csv = Vec::new();
    gaitscript::report::trace::write(
        &ran.report.trace,
        &gaitscript::report::trace::places(&program),
        &mut csv,
    )
    .unwrap();
    let text = String::from_utf8(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let servo_cols: Vec<usize> = (0..header.len())
        .filter(|&k| header[k].starts_with("servo_"))
        .collect();
    assert_eq!(servo_cols.len(), 5, "{header:?}");
    let mut rows = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert!(servo_cols.iter().all(|&k| f[k].is_empty()), "{line}");
        rows += 1;
    }
    assert!(rows > 600, "{rows} rows");
}

/// The bus fails from a write in the walk on (start-up's 10 writes, the
/// stand-up's 200 periods of 4, then 300 walking periods): the walk stops
/// there with the I2C fault, naming the board and its channels (the exit
/// code robot mode's 2), the trace kept up to the period it stopped in,
/// and with --on-fault hold nothing after it written (no sit-down).
#[test]
fn an_i2c_write_failure_midway_is_a_robot_fault() {
    let clock = Arc::new(ManualClock::new());
    let fail_at = 10 + 4 * 200 + 4 * 300;
    let bus = FakeI2c::new()
        .with_clock(clock.clone())
        .failing_from(fail_at);
    let (ran, _) = run_on(&bus, clock, OnFault::Hold);
    assert_eq!(ran.exit_code(), 2);
    let Outcome::Fault {
        t,
        fault: Fault::Bus(message),
    } = &ran.report.outcome
    else {
        panic!("{:?}", ran.report.outcome)
    };
    assert_eq!(
        message,
        &format!(
            "I2C write to the PCA9685 at 0x41 failed (channels 8 to 15, servo 8 (leg 3 femur) \
             to servo 15 (leg 1 coxa)): no acknowledge (the test's device fails write {fail_at} on)"
        )
    );
    // 300 periods of 10 ms into the engine's run, the last row's.
    let last = ran.report.trace.last().unwrap().t;
    assert!(
        (*t - 3.0).abs() < 0.011 && (last - t).abs() < 1e-9,
        "t = {t}, last row {last}"
    );
    assert_eq!(ran.report.trace.len(), 301);
    assert_eq!(bus.record().writes.len(), fail_at);
    assert_eq!(ran.robot_stats.unwrap()["periods"], 200 + 300);
}

/// The command line on a PCA9685 robot, with no hardware: `gait emulate` and
/// `gait servos` refuse it (no serial bus; PWM servos give no readings),
/// `--baud` and `--imu bus` have no
/// serial bus to act on, a missing I2C bus is named, and `--robot-file`
/// without a port is for robot mode. All exit 2, before anything moves.
#[test]
fn the_command_line_on_a_pca9685_robot() {
    let file = ["--robot-file", "robots/freenove.toml"];
    let cases: [(Vec<&str>, &str); 6] = [
        (
            vec!["emulate", "--link", "/nonexistent/link"],
            "error: freenove-big-hexapod's servo.family = \"pca9685\": PCA9685 PWM boards take \
             pulses over I2C, not a serial bus, so there is no bus to emulate",
        ),
        (
            vec!["servos", "--robot", "/dev/i2c-1"],
            "error: freenove-big-hexapod's servos are on PCA9685 boards (servo.family = \
             \"pca9685\"): PWM servos cannot be listed, as they give no readings; \
             `gait stand --robot /dev/i2c-1 --robot-file robots/freenove.toml` stands them up\n",
        ),
        (
            vec!["stand", "--robot", "/nonexistent/i2c-9", "--baud", "57600"],
            "error: --baud is for a serial servo bus; PCA9685 boards are on I2C, whose clock \
             is the kernel's\n",
        ),
        (
            vec![
                "run",
                "gaits/tripod.gait",
                "--robot",
                "/nonexistent/i2c-9",
                "--imu",
                "bus",
            ],
            "error: --imu bus is a device on a serial servo bus, and PCA9685 boards have none: \
             give another --imu (mpu6050:/dev/i2c-1, on the boards' I2C bus, say)\n",
        ),
        (
            vec!["run", "gaits/tripod.gait", "--robot", "/nonexistent/i2c-9"],
            "error: robot: cannot open the servo bus /nonexistent/i2c-9: ",
        ),
        (
            vec!["run", "gaits/tripod.gait"],
            "error: --robot-file is for robot mode (--robot PORT); in simulation give the \
             description as --robot FILE.toml\n",
        ),
    ];
    for (mut args, want) in cases {
        args.extend(file);
        let out = gait(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with(want), "{args:?}: {err}");
    }
}
