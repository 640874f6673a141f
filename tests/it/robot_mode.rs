//! Robot mode against the AX-12 bus emulator. Most of it runs in process
//! (`hw::local`): the link talks to the emulator directly on a manual clock,
//! so start-up, the stand-up, pacing, timeouts and every injected fault run
//! without a pseudo-terminal and without real time. A few tests stay end to
//! end, `gait emulate` on a pseudo-terminal and `gait run --robot` against
//! it in real time: the tripod's 2 cycles with one SYNC_WRITE per control
//! period and the simulation's metrics, the bus disappearing (the trace kept
//! up to the fault), Ctrl-C, a fall of the model, and `gait servos`.

use crate::common::*;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// The client's `--bus-timeout` here, 250 ms a try where a real bus gets 30:
/// the emulator, on a pseudo-terminal of a shared 2-core machine, has been
/// seen to stall 265 ms, and one stall past 3 × 30 ms on a clean CI machine
/// failed a test with a timeout that no fault had injected. The faults'
/// own detection does not depend on it (the `delay` fault is set to 1 s).
/// With it, the end-to-end tests passed with three CPU hogs on the 2 cores,
/// so they run beside each other and beside the rest: each pair uses a
/// tenth of a core.
const BUS_TIMEOUT: [&str; 2] = ["--bus-timeout", "250"];

struct Emulator {
    child: Child,
    link: PathBuf,
    stats: PathBuf,
}

/// A temporary folder, removed even when the test fails.
fn scratch(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("gaitscript-robot-{name}-"))
        .tempdir()
        .unwrap()
}

fn emulate(dir: &Path, faults: &[&str]) -> Emulator {
    let link = dir.join("bus");
    let stats = dir.join("stats.json");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_gait"));
    cmd.args(["emulate", "--link"])
        .arg(&link)
        .arg("--stats")
        .arg(&stats)
        .stderr(Stdio::null());
    for f in faults {
        cmd.args(["--fault", f]);
    }
    let child = cmd.spawn().unwrap();
    let t = Instant::now();
    while !link.exists() {
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "the emulator made no link"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    Emulator { child, link, stats }
}

impl Emulator {
    /// Stops it (SIGTERM, as Ctrl-C) and reads the statistics it writes.
    fn stop(mut self) -> Value {
        let _ = Command::new("kill")
            .arg("-TERM")
            .arg(self.child.id().to_string())
            .status();
        let _ = self.child.wait();
        serde_json::from_str(&std::fs::read_to_string(&self.stats).unwrap()).unwrap()
    }
}

/// Runs `cmd` in the project root and sends it a SIGINT (Ctrl-C) `after`.
fn interrupted_after(mut cmd: Command, after: Duration) -> std::process::Output {
    let child = cmd
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    let _ = Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status();
    child.wait_with_output().unwrap()
}

/// `gait run FILE --robot LINK --json` with the tests' bus timeout.
fn run_robot(file: &Path, link: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run",
        file.to_str().unwrap(),
        "--robot",
        link.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(&BUS_TIMEOUT);
    args.extend_from_slice(extra);
    gait(&args)
}

/// The shipped tripod, cut to 2 cycles (6 s of walking in real time: the
/// 5 of the file add nothing the bus or the metrics can show).
pub(crate) fn two_cycle_tripod(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    let two = text.replace("walk tripod 5 cycles", "walk tripod 2 cycles");
    assert_ne!(two, text);
    let file = dir.join("tripod.gait");
    std::fs::write(&file, two).unwrap();
    file
}

#[test]
fn the_tripod_walks_two_cycles_on_the_emulated_bus() {
    let tmp = scratch("walk");
    let dir = tmp.path();
    let emu = emulate(dir, &[]);
    let trace = dir.join("trace.csv");
    let file = two_cycle_tripod(dir);
    let args = ["--trace", trace.to_str().unwrap(), "--stats", "--realtime"];
    let out = run_robot(&file, &emu.link, &args);
    let stats = emu.stop();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    servo_readings_are_in_the_trace(&trace);
    let robot: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    let w = &robot["walks"][0];
    assert_eq!(w["cycles"], 2);
    assert_eq!(robot["fell"], false);

    // One SYNC_WRITE per control period (stand-up, walk, sit-down), plus the
    // one that turns the torque off: 1,200 periods were seen, of which the
    // settle and the walk are 850 (the trace's rows) and the stand-up and
    // the sit-down the rest.
    let periods = robot["robot"]["periods"].as_u64().unwrap();
    assert!(periods > 1150, "{periods} periods");
    // --realtime says what the system granted (or why not: the walk goes on
    // either way); --stats how late the periods started, every one counted.
    let err = stderr(&out);
    assert!(err.lines().any(|l| l.starts_with("realtime: ")), "{err}");
    let lateness = &robot["robot"]["lateness"];
    assert_eq!(lateness["periods"].as_u64(), Some(periods), "{lateness}");
    let (median, p99, max) = (
        lateness["median_ms"].as_f64().unwrap(),
        lateness["p99_ms"].as_f64().unwrap(),
        lateness["max_ms"].as_f64().unwrap(),
    );
    assert!(0.0 <= median && median <= p99 && p99 <= max, "{lateness}");
    let timing = format!("timing: {periods} periods; started late by median {median:.3} ms");
    assert!(err.contains(&timing), "{err}");
    // Every servo read kept within 5° of its goal (the fault limit is 20°).
    let following = robot["robot"]["worst_following_error_deg"]
        .as_f64()
        .unwrap();
    assert!(following < 5.0, "{following}°");
    assert_eq!(stats["packets"]["SYNC_WRITE"].as_u64(), Some(periods + 1));
    assert_eq!(robot["robot"]["sync_writes"].as_u64(), Some(periods));

    // Every goal position the servos received is inside the limits they were
    // given at start-up, and there are 18 of them.
    every_goal_is_inside_its_limits(&stats);
    for (id, g) in stats["goals"].as_object().unwrap() {
        assert!(g["count"].as_u64().unwrap() >= periods, "servo {id}");
    }

    // The metrics are those of the simulation alone, within 1 %.
    let sim = gait(&["run", file.to_str().unwrap(), "--json"]);
    let sim: Value = serde_json::from_str(stdout(&sim).trim()).unwrap();
    table2_within(&robot, &sim, 0.01, "AX-12");
}

/// Every period of the trace has the reading of one servo, in turn (ids 1,
/// 2, ... 18, 1, ...), at the emulator's 12.0 V and 35 °C, and where the
/// servo was sent: the emulator turns each servo at the robot file's
/// no-load speed (59 rpm, 3.5° per 10 ms period), so a reading taken right
/// after the SYNC_WRITE lags its goal a little (2.3° at most, seen); 5°
/// allows that, and a wrong sign, offset or tick scale is off by tens.
/// The emulator's stats: 18 servos got goals, every one inside the angle
/// limits written at start-up.
pub(crate) fn every_goal_is_inside_its_limits(stats: &Value) {
    let goals = stats["goals"].as_object().unwrap();
    assert_eq!(goals.len(), 18);
    for (id, g) in goals {
        let limits = &stats["limits"][id];
        let (lo, hi) = (limits[0].as_u64().unwrap(), limits[1].as_u64().unwrap());
        let (min, max) = (g["min"].as_u64().unwrap(), g["max"].as_u64().unwrap());
        assert!(
            lo <= min && max <= hi,
            "servo {id}: goals {min}..{max} outside {lo}..{hi}"
        );
    }
}

fn servo_readings_are_in_the_trace(trace: &Path) {
    let text = std::fs::read_to_string(trace).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (id_col, angle_col) = (col("servo_id"), col("servo_angle_deg"));
    let (volt_col, temp_col) = (col("servo_voltage_v"), col("servo_temp_c"));
    let mut previous: Option<u32> = None;
    let mut rows = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let id: u32 = f[id_col]
            .parse()
            .unwrap_or_else(|_| panic!("no servo in {line}"));
        if let Some(p) = previous {
            assert_eq!(id, p % 18 + 1, "round robin broken at {line}");
        }
        previous = Some(id);
        let (leg, joint) = (
            (id - 1) / 3 + 1,
            ["coxa", "femur", "tibia"][(id as usize - 1) % 3],
        );
        let target: f64 = f[col(&format!("target_{leg}_{joint}_deg"))]
            .parse()
            .unwrap();
        let angle: f64 = f[angle_col].parse().unwrap();
        assert!(
            (angle - target).abs() < 5.0,
            "servo {id} at {angle}°, sent {target}°"
        );
        assert_eq!((f[volt_col], f[temp_col]), ("12.0", "35"));
        rows += 1;
    }
    assert!(rows > 800, "{rows} rows");
}

/// Runs the tripod against an emulator with `fault` and checks the outcome:
/// exit 2, `expected` in the message, and the trace written up to the fault
/// (its last row within 2 control periods of the fault's time).
fn fault_case(name: &str, fault: &str, expected: &str) {
    let tmp = scratch(name);
    let dir = tmp.path();
    let emu = emulate(dir, &[fault]);
    let trace = dir.join("trace.csv");
    let tripod = root().join("gaits/tripod.gait");
    let out = run_robot(&tripod, &emu.link, &["--trace", trace.to_str().unwrap()]);
    let stats = emu.stop();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{name}: {err}");
    // --on-fault hold: the servos that can still hear keep their torque (a
    // vanished bus leaves them as they were, which the emulator cannot see).
    if name != "disappear" {
        assert_eq!(
            stats["torque_on"].as_array().map(Vec::len),
            Some(18),
            "{name}: {stats}"
        );
    }
    assert!(
        err.contains(expected),
        "{name}: expected `{expected}` in:\n{err}"
    );
    let json: Value = serde_json::from_str(stdout(&out).trim()).unwrap_or(Value::Null);
    assert_eq!(json["fell"], false);
    trace_ends_at_the_fault(name, &json, &trace);
}

/// The JSON's `fault` is a robot fault at some time t, and the trace's last
/// row is within 2 control periods before it.
fn trace_ends_at_the_fault(name: &str, json: &Value, trace: &Path) {
    let fault = json["fault"].as_str().unwrap_or_default();
    let t_fault: f64 = fault
        .split_once(" at t = ")
        .and_then(|(_, rest)| rest.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{name}: fault `{fault}`"));
    let last = last_trace_time(trace);
    assert!(
        t_fault - last <= 0.02 + 1e-9 && last <= t_fault + 1e-9,
        "{name}: trace ends {last}, fault {t_fault}"
    );
}

#[test]
fn the_bus_disappears() {
    fault_case("disappear", "disappear:after=4", "the servo bus is gone");
}

/// A robot file with a moving speed and a compliance, a SIGINT (Ctrl-C) 6 s
/// in (the walk starts after start-up and the 2 s stand-up, under 3 s even on
/// a loaded machine, and lasts 17.5 s), and `--on-fault torque-off`: every goal went out with its speed, the
/// compliance reached every servo, the walk stopped within 2 periods of the
/// signal, interrupted (exit 130), the trace was kept, and every servo's
/// torque is off.
#[test]
fn ctrl_c_stops_a_walk_with_speeds_and_compliance_set_and_turns_the_torque_off() {
    let tmp = scratch("ctrl-c");
    let dir = tmp.path();
    let hexapod = std::fs::read_to_string(root().join("robots/hexapod.toml")).unwrap();
    let slow = hexapod.replace(
        "kp = 20.0",
        "kp = 20.0\nmoving_speed_rpm = 50.0\ncompliance = { margin_ticks = 2, slope_ticks = 64, punch = 50 }",
    );
    assert_ne!(slow, hexapod);
    std::fs::write(dir.join("slow.toml"), slow).unwrap();
    let tripod = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    let gait_file = dir.join("slow-tripod.gait");
    std::fs::write(&gait_file, format!("robot \"slow.toml\"\n{tripod}")).unwrap();
    let emu = emulate(dir, &[]);
    let trace = dir.join("trace.csv");
    let mut run = Command::new(env!("CARGO_BIN_EXE_gait"));
    run.args(["run", gait_file.to_str().unwrap(), "--robot"])
        .arg(&emu.link)
        .args(BUS_TIMEOUT)
        .args(["--on-fault", "torque-off", "--json", "--trace"])
        .arg(&trace);
    let out = interrupted_after(run, Duration::from_secs(6));
    let stats = emu.stop();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted (Ctrl-C or SIGTERM) at t = ")
            && err.contains("every output is kept; the torque is off"),
        "{err}"
    );
    let json: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    trace_ends_at_the_fault("ctrl-c", &json, &trace);
    // 50 rpm in 0.111 rpm units, to every servo, with every goal.
    let speeds = stats["moving_speeds"].as_object().unwrap();
    assert_eq!(speeds.len(), 18);
    assert!(speeds.values().all(|v| v == 450), "{speeds:?}");
    assert_eq!(stats["torque_on"], serde_json::json!([]));
    // The robot file's compliance was written to every servo at start-up
    // (the emulated ones leave the factory at 1, 32, 32).
    let compliance = stats["compliance"].as_object().unwrap();
    assert_eq!(compliance.len(), 18);
    assert!(
        compliance
            .values()
            .all(|c| c == &serde_json::json!([2, 64, 50])),
        "{compliance:?}"
    );
}

/// The model falls (a simulated 200 N push) while the real robot walks: a
/// fault like any other, exit 2, the servos told to hold, the trace kept.
#[test]
fn a_fall_of_the_model_is_a_robot_fault() {
    let tmp = scratch("fall");
    let dir = tmp.path();
    let emu = emulate(dir, &[]);
    let trace = dir.join("trace.csv");
    // The servo model's rotors make the pushed model fall some 3 s after
    // the push (docs/PHYSICS.md), by when its goals have run further from
    // the emulated servos than the robot file's following-error limit of
    // 20°, which stops the run first (as it should a real robot). This
    // robot allows any following error, so the fall is what stops it.
    let robot = dir.join("lax.toml");
    let base = std::fs::read_to_string(root().join("robots/hexapod.toml")).unwrap();
    let lax = base.replace(
        "max_following_error_deg = 20.0",
        "max_following_error_deg = 300.0",
    );
    assert_ne!(lax, base);
    std::fs::write(&robot, lax).unwrap();
    let gait_file = dir.join("tripod.gait");
    let tripod = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    std::fs::write(
        &gait_file,
        format!("robot \"{}\"\n{tripod}", robot.display()),
    )
    .unwrap();
    let mut extra = vec!["--trace", trace.to_str().unwrap()];
    extra.extend(FALLING_PUSH);
    let out = run_robot(&gait_file, &emu.link, &extra);
    let stats = emu.stop();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!(
            ": the model fell in the phase at {}:",
            gait_file.display()
        )) && err.contains("; the servos hold their last pose"),
        "{err}"
    );
    let json: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    assert_eq!(json["fell"], true);
    let last = last_trace_time(&trace);
    assert!(
        (last - json["sim_time_s"].as_f64().unwrap()).abs() <= 0.011,
        "trace ends at {last}"
    );
    assert_eq!(stats["torque_on"].as_array().map(Vec::len), Some(18));
}

/// `gait servos` reads every mapped servo and changes nothing: the 17 that
/// answer show the emulator's AX-12 at its centre (512 ticks: 0° for a coxa
/// or femur, −90° for a tibia, whose servo is offset by 90°), 12.0 V, 35 °C,
/// torque off; the silent one is named, and the exit code is 2.
#[test]
fn servos_lists_the_bus_and_names_the_servo_that_is_missing() {
    let tmp = scratch("servos");
    let dir = tmp.path();
    let emu = emulate(dir, &["drop:id=7"]);
    let out = gait(&[
        "servos",
        "--robot",
        emu.link.to_str().unwrap(),
        "--json",
        BUS_TIMEOUT[0],
        BUS_TIMEOUT[1],
    ]);
    let stats = emu.stop();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("1 of 18 servos are not as mapped; first: servo 7 (leg 3 coxa) does not answer (timeout), 3 tries"),
        "{}",
        stderr(&out)
    );
    let found: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    let found = found.as_array().unwrap();
    assert_eq!(found.len(), 18);
    for s in found {
        let id = s["id"].as_u64().unwrap();
        if id == 7 {
            assert!(s["model"].is_null() && s["error"].is_string(), "{s}");
            continue;
        }
        let tibia = s["joint"] == "tibia";
        assert_eq!(s["model"], 12, "{s}");
        assert_eq!(s["position_ticks"], 512, "{s}");
        assert_eq!(
            s["angle_deg"].as_f64(),
            Some(if tibia { -90.0 } else { 0.0 }),
            "{s}"
        );
        assert_eq!(
            (s["voltage_v"].as_f64(), &s["temperature_c"]),
            (Some(12.0), &Value::from(35))
        );
        assert_eq!(s["torque_on"], false);
    }
    // Only reads went out: nothing was written, no torque turned on.
    assert!(stats["packets"].get("WRITE_DATA").is_none(), "{stats}");
    assert!(stats["packets"].get("SYNC_WRITE").is_none(), "{stats}");
}

#[test]
fn no_bus_at_all_is_an_error_with_exit_2() {
    let out = gait(&[
        "run",
        "gaits/tripod.gait",
        "--robot",
        "/nonexistent/ttyUSB9",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).starts_with("error: robot: cannot open the servo bus /nonexistent/ttyUSB9: "),
        "{}",
        stderr(&out)
    );
}

/// Issue 10, bug 14: `gait emulate --link PATH` replaced a file at PATH with
/// its link, and the file was gone when the emulator stopped. Now it exits 2
/// at once, names the path, and the file is as it was.
#[test]
fn emulate_refuses_a_link_path_that_is_a_file() {
    let tmp = scratch("link-file");
    let file = tmp.path().join("notes.txt");
    std::fs::write(&file, "my notes").unwrap();
    // Before the fix it served on: give it 10 s, then stop it and fail.
    let out = emulate_exits(&["--link".as_ref(), file.as_os_str()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(
        stderr(&out).lines().last().unwrap_or_default(),
        format!(
            "error: {}: already exists (a file) and is not a link that `gait emulate` made; \
             not replaced: remove it or choose another --link",
            file.display()
        )
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "my notes");
}

/// `gait emulate` with `args`, expected to exit at once: its output, or,
/// if it serves on for 10 s, the output of it stopped (a failure to report).
fn emulate_exits(args: &[&std::ffi::OsStr]) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_gait"))
        .arg("emulate")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while child.try_wait().unwrap().is_none() && t.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    child.wait_with_output().unwrap()
}

/// Bug 18: a fault on a servo the robot does not have, on id 0, never
/// (`after=inf`) or at a NaN or negative time was accepted, and the
/// emulator served on without it. Each is refused with exit 2, at once,
/// before any link is made.
#[test]
fn emulate_refuses_a_fault_that_would_do_nothing() {
    let tmp = scratch("faults");
    let link = tmp.path().join("bus");
    let seconds = "after takes seconds, a finite number, 0 or more";
    let cases = [
        (
            "overload:id=99",
            "the robot has no servo 99 (ids 1-18)".to_string(),
        ),
        ("drop:id=0", "the robot has no servo 0 (ids 1-18)".into()),
        ("drop:after=nan", format!("`after=nan`: {seconds}")),
        ("drop:after=inf", format!("`after=inf`: {seconds}")),
        ("overheat:id=3:after=-1", format!("`after=-1`: {seconds}")),
    ];
    for (fault, want) in cases {
        let out = emulate_exits(&[
            "--link".as_ref(),
            link.as_os_str(),
            "--fault".as_ref(),
            fault.as_ref(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{fault}: {}", stderr(&out));
        assert_eq!(
            stderr(&out),
            format!("error: --fault {fault}: {want}\n"),
            "{fault}"
        );
        assert!(std::fs::symlink_metadata(&link).is_err(), "{fault}: a link");
    }
    // With --world the IMU answers too: a fault may be its.
    let out = emulate_exits(&[
        "--link".as_ref(),
        link.as_os_str(),
        "--world".as_ref(),
        root().join("worlds/flat.toml").as_os_str(),
        "--fault".as_ref(),
        "drop:id=7".as_ref(),
        "--fault".as_ref(),
        "drop:id=0".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(
        stderr(&out),
        "error: --fault drop:id=0: the robot has no servo 0 (ids 1-18; the IMU is 200)\n"
    );
}

/// Bug 6: a second `gait emulate --link L` took over a running emulator's
/// link, and removed it when it stopped, leaving the first emulator with no
/// link. Now it is refused (exit 2, the path and the process named) and the
/// first serves on; once that one is killed (kill -9: its link stays
/// behind), the stale link is replaced by the next emulator, as before.
#[test]
fn a_second_emulator_refuses_a_running_ones_link_and_replaces_a_stale_one() {
    let tmp = scratch("two");
    let mut first = emulate(tmp.path(), &[]);
    let link = first.link.clone();
    let target = std::fs::read_link(&link).unwrap();
    let out = emulate_exits(&["--link".as_ref(), link.as_os_str()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(
        stderr(&out),
        format!(
            "error: {}: the link of a running `gait emulate` (process {}, on {}); \
             not replaced: stop that emulator or choose another --link\n",
            link.display(),
            first.child.id(),
            target.display()
        )
    );
    let servos = || {
        gait(&[
            "servos",
            "--robot",
            link.to_str().unwrap(),
            BUS_TIMEOUT[0],
            BUS_TIMEOUT[1],
        ])
    };
    // The first keeps its link, and answers on it.
    assert_eq!(std::fs::read_link(&link).unwrap(), target);
    let o = servos();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Killed, it leaves its link: the next emulator replaces it.
    first.child.kill().unwrap();
    first.child.wait().unwrap();
    assert!(std::fs::symlink_metadata(&link).is_ok(), "the stale link");
    let mut second = Command::new(env!("CARGO_BIN_EXE_gait"))
        .args(["emulate", "--link"])
        .arg(&link)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Its first line comes once its link is in place.
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(second.stderr.take().unwrap()),
        &mut line,
    )
    .unwrap();
    assert!(line.starts_with("emulating 18 AX-12 servos at "), "{line}");
    let o = servos();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let _ = Command::new("kill")
        .arg("-TERM")
        .arg(second.id().to_string())
        .status();
    assert!(second.wait().unwrap().success());
    assert!(
        std::fs::symlink_metadata(&link).is_err(),
        "its link removed"
    );
}

pub(crate) mod in_process {
    //! The link and the emulator in one process on one manual clock.

    use std::sync::atomic::AtomicBool;
    use std::time::Duration;

    use gaitscript::hw::emulator::{Fault, Stats};
    use gaitscript::hw::local::{LocalBus, PERIOD_S};
    use gaitscript::hw::robot::{OnFault, ServoBus, BUS_TIMEOUT_MS};
    use gaitscript::robot::Robot;

    /// The real bus's timeout: in process nothing stalls, so the 250 ms the
    /// pseudo-terminal tests need would only hide a slow path.
    const TIMEOUT: Duration = Duration::from_millis(BUS_TIMEOUT_MS);

    /// Targets that keep every joint moving inside its limits: the coxas
    /// ±0.2 rad, the tibias ±0.5 rad (±29°) around −1.5 rad over a 3 s
    /// cycle, each leg a sixth of a cycle after the last. The fastest goal
    /// moves 1.05 rad/s, under a third of the servos' 59 rpm (6.2 rad/s).
    pub(crate) fn pose(t: f64) -> [[f64; 3]; 6] {
        std::array::from_fn(|leg| {
            let phase = std::f64::consts::TAU * (t / 3.0 + leg as f64 / 6.0);
            [0.2 * phase.sin(), 0.5, -1.5 + 0.5 * phase.cos()]
        })
    }

    /// Start-up, a 2 s stand-up into `pose(0)`, then periods of the moving
    /// pose until a fault (or `limit_s` of walking, a failure); `on_fault`
    /// then. The fault, the clock's time at it, and the emulator's stats.
    fn walk_until_fault(fault: &str, on_fault: OnFault, limit_s: f64) -> (String, f64, Stats) {
        let robot = Robot::default_hexapod();
        let bus = LocalBus::new(&robot, vec![Fault::parse(fault).unwrap()]);
        let mut link = bus.link(&robot, TIMEOUT);
        link.on_fault = on_fault;
        let e = (|| -> Result<(), gaitscript::hw::fault::BusFault> {
            link.start()?;
            link.move_to(&pose(0.0), 2.0)?;
            let mut t = 0.0;
            while t < limit_s {
                link.period(&pose(t))?;
                t += PERIOD_S;
            }
            Ok(())
        })();
        let e = e.expect_err("no fault");
        link.on_fault();
        (e.to_string(), bus.now().as_secs_f64(), bus.stats())
    }

    /// `fault` from `after` s on: the message names it and its servo; the
    /// walk stopped within one round of reads (18 periods) and one read's
    /// tries after it; the servos hold (every torque still on).
    fn fault_case(fault: &str, after: f64, expected: &str) {
        let (e, t, stats) = walk_until_fault(fault, OnFault::Hold, 10.0);
        assert_eq!(e, expected, "{fault}");
        let latest = after + 18.0 * PERIOD_S + 3.0 * TIMEOUT.as_secs_f64() + 0.01;
        assert!((after..=latest).contains(&t), "{fault}: stopped at {t} s");
        assert_eq!(stats.torque_on.len(), 18, "{fault}: {:?}", stats.torque_on);
    }

    #[test]
    fn a_dropped_reply() {
        fault_case(
            "drop:id=5:after=4",
            4.0,
            "servo 5 (leg 2 femur) does not answer (timeout), 3 tries",
        );
    }

    #[test]
    fn a_short_reply() {
        fault_case(
            "short:id=11:after=4",
            4.0,
            "servo 11 (leg 4 femur) answers 7 bytes to a read of 8 (a malformed status), 3 tries",
        );
    }

    #[test]
    fn a_corrupt_checksum() {
        fault_case(
            "corrupt:id=8:after=4",
            4.0,
            "servo 8 (leg 3 femur) answers with bad checksums, 3 tries",
        );
    }

    /// A reply 1 s late: past every try's timeout, whose wait the clock
    /// shows; the late replies are flushed, not read as the next answers.
    #[test]
    fn a_reply_past_the_timeout() {
        fault_case(
            "delay:id=13:after=4:ms=1000",
            4.0,
            "servo 13 (leg 5 coxa) does not answer (timeout), 3 tries",
        );
    }

    #[test]
    fn an_overload_bit() {
        fault_case(
            "overload:id=7:after=4",
            4.0,
            "servo 7 (leg 3 coxa) reports an error: overload",
        );
    }

    #[test]
    fn an_overheat_bit() {
        fault_case(
            "overheat:id=2:after=4",
            4.0,
            "servo 2 (leg 1 femur) reports an error: overheating",
        );
    }

    #[test]
    fn a_voltage_bit() {
        fault_case(
            "voltage:id=18:after=4",
            4.0,
            "servo 18 (leg 6 tibia) reports an error: input voltage",
        );
    }

    /// A joint that stops moving (blocked) with no error bit: its goal moves
    /// on (58° peak to peak) and a reading of it past 20° from its goal
    /// stops the walk, within the cycle (3 s) after it stuck.
    #[test]
    fn a_servo_that_stops_following() {
        let (e, t, stats) = walk_until_fault("stuck:id=6:after=4", OnFault::TorqueOff, 10.0);
        assert!(e.starts_with("servo 6 (leg 2 tibia) is "), "{e}");
        assert!(
            e.ends_with("° from its goal (limit 20°, servo.max_following_error_deg): blocked, or too weak for its load"),
            "{e}"
        );
        assert!((4.0..7.0).contains(&t), "stopped at {t} s");
        assert!(
            stats.torque_on.is_empty(),
            "torque-off: {:?}",
            stats.torque_on
        );
    }

    /// The stand-up is watched like the walk: an overload bit 1 s in (start-up
    /// takes a fraction of that) stops it part way, before any walking.
    #[test]
    fn a_fault_during_the_stand_up() {
        let robot = Robot::default_hexapod();
        let bus = LocalBus::new(&robot, vec![Fault::parse("overload:id=5:after=1").unwrap()]);
        let mut link = bus.link(&robot, TIMEOUT);
        link.start().unwrap();
        let e = link.move_to(&pose(0.0), 2.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "servo 5 (leg 2 femur) reports an error: overload"
        );
        // Part of the stand-up's 200 periods went out.
        let syncs = bus.stats().packets["SYNC_WRITE"];
        assert!((80..=120).contains(&syncs), "{syncs} SYNC_WRITEs");
    }

    /// Ctrl-C before start-up's turn of the first servo: it stops there, no
    /// torque was turned on, nothing was written.
    #[test]
    fn an_interrupt_during_start_up_turns_no_torque_on() {
        static STOP: AtomicBool = AtomicBool::new(true);
        let robot = Robot::default_hexapod();
        let bus = LocalBus::new(&robot, Vec::new());
        let mut link = bus.link(&robot, TIMEOUT).interrupted_by(&STOP);
        assert_eq!(
            link.start().unwrap_err().to_string(),
            "interrupted (Ctrl-C or SIGTERM) during start-up, before servo 1 (leg 1 coxa); \
             no torque was turned on"
        );
        let stats = bus.stats();
        assert!(stats.torque_on.is_empty());
        assert!(stats.packets.is_empty(), "{:?}", stats.packets);
    }

    /// A whole session on the bus, as `gait run --robot` drives it: start-up,
    /// stand-up, 600 walking periods, sit-down. One SYNC_WRITE per period and
    /// one to turn the torque off, every goal inside the limits start-up
    /// wrote, the servos within 5° of their goals (the fault is at 20°), and
    /// the pacer sleeping on the manual clock: no period overran, and the
    /// clock moved at least a period per period.
    #[test]
    fn one_sync_write_per_period_and_every_goal_inside_its_limits() {
        let robot = Robot::default_hexapod();
        let bus = LocalBus::new(&robot, Vec::new());
        let mut link = bus.link(&robot, TIMEOUT);
        link.start().unwrap();
        link.move_to(&pose(0.0), 2.0).unwrap();
        for k in 0..600 {
            link.period(&pose(f64::from(k) * PERIOD_S)).unwrap();
        }
        link.shut_down(&pose(0.0)).unwrap();
        let (ours, stats) = (link.stats().clone(), bus.stats());
        assert_eq!(ours.periods, 200 + 600 + 150);
        assert_eq!(ours.sync_writes, ours.periods);
        assert_eq!(stats.packets["SYNC_WRITE"], ours.periods + 1);
        assert!(ours.worst_following_error_deg < 5.0, "{ours:?}");
        assert_eq!(ours.overruns, 0);
        // On the manual clock a sleep ends exactly when due: every period
        // counted, none late.
        assert_eq!(ours.lateness.count(), ours.periods);
        assert_eq!(ours.lateness.max(), Duration::ZERO);
        assert!(bus.now().as_secs_f64() >= ours.periods as f64 * PERIOD_S);
        assert_eq!(stats.goals.len(), 18);
        for (id, g) in &stats.goals {
            let (lo, hi) = stats.limits[id];
            assert!(
                lo <= g.min && g.max <= hi,
                "servo {id}: {g:?} outside {lo}..{hi}"
            );
            assert_eq!(g.count, ours.periods, "servo {id}");
        }
        assert!(stats.torque_on.is_empty(), "the sit-down turns it off");
    }
}

/// Issue 21, bug 21: `gait stand --robot PORT --json` stopped by Ctrl-C 4 s
/// in (the 2 s stand-up, then the hold) still prints its JSON, marked
/// interrupted, with the time held so far, exits 130, and leaves the torque
/// off as `--on-fault torque-off` says.
#[test]
fn an_interrupted_stand_prints_its_json() {
    let tmp = scratch("stand-ctrl-c");
    let emu = emulate(tmp.path(), &[]);
    let mut stand = Command::new(env!("CARGO_BIN_EXE_gait"));
    stand
        .args(["stand", "--seconds", "600", "--json", "--robot"])
        .arg(&emu.link)
        .args(BUS_TIMEOUT)
        .args(["--on-fault", "torque-off"]);
    let out = interrupted_after(stand, Duration::from_secs(4));
    let stats = emu.stop();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted (Ctrl-C or SIGTERM) after "),
        "{err}"
    );
    let json: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    assert_eq!(json["interrupted"], true, "{json}");
    let held = json["seconds"].as_f64().unwrap();
    assert!(held > 0.0 && held < 600.0, "{json}");
    assert_eq!(stats["torque_on"], serde_json::json!([]));
}

/// Issue 22: a `pose` moves the robot in robot mode as it moves the model.
/// Against `gait emulate --world` (the plant behind the bus, its IMU read
/// as `--imu bus`), a pose 20 mm higher and rolled 5° raises the plant's
/// trunk 20 mm above a level pose's and tilts it 5°, each within 10 % (2
/// mm, 0.5°), as on the in-process plant. Both poses stand above the
/// stance, so the trunk's highest point is where each pose holds it, not
/// where the plant was built (92 mm, before it first settles).
#[test]
fn a_pose_moves_the_robot_on_the_emulated_plant() {
    let tmp = scratch("pose");
    let dir = tmp.path();
    let world = root().join("worlds/flat.toml");
    let run = |name: &str, program: &str| {
        let link = dir.join(format!("{name}.bus"));
        let stats = dir.join(format!("{name}.json"));
        let mut emu = spawn_emulator(
            &link,
            &[
                "--world",
                world.to_str().unwrap(),
                "--stats",
                stats.to_str().unwrap(),
            ],
        );
        let file = dir.join(format!("{name}.gait"));
        std::fs::write(&file, program).unwrap();
        let out = run_robot(&file, &link, &["--imu", "bus"]);
        let _ = Command::new("kill")
            .args(["-TERM", &emu.id().to_string()])
            .status();
        let _ = emu.wait();
        assert_eq!(out.status.code(), Some(0), "{name}: {}", stderr(&out));
        let stats: Value = serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
        let plant = &stats["plant"];
        assert_eq!(plant["fell"], Value::Null, "{name}: {plant}");
        (
            plant["max_height_mm"].as_f64().unwrap(),
            plant["max_tilt_deg"].as_f64().unwrap(),
        )
    };
    let (level, posed) = std::thread::scope(|s| {
        let level = s.spawn(|| run("level", "pose height 102 mm for 1 s\nstand 1 s\n"));
        let posed = run(
            "posed",
            "pose height 122 mm, roll 5 deg for 1 s\nstand 1 s\n",
        );
        (level.join().unwrap(), posed)
    });
    let rise = posed.0 - level.0;
    assert!(
        (rise - 20.0).abs() <= 2.0,
        "rose {rise:.2} mm of 20 ({level:?} → {posed:?})"
    );
    let tilt = posed.1 - level.1;
    assert!(
        (tilt - 5.0).abs() <= 0.5,
        "tilted {tilt:.2}° of 5 ({level:?} → {posed:?})"
    );
}
