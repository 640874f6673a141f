//! `gait calibrate` as a person uses it: on a pseudo-terminal, against
//! `gait emulate` (X-series servos, Protocol 2.0), with a robot file whose
//! offsets are off by up to 20° and one of whose signs is wrong. The person
//! reads each prompt's position, types keys until the joint is at its true
//! zero (the shipped file's), then turns it a little the true positive way.
//! The file written has the true offsets within a tick and the true signs,
//! and keeps the comments and layout of the one given.

use std::process::Command;
use std::time::Duration;

use expectrl::{Regex, Session};
use gaitscript::robot::Robot;

use crate::common::*;

/// How far each servo's offset is put off, degrees: up to 20° either way.
fn error_deg(id: u8) -> f64 {
    [20.0, -20.0, 13.5, -7.25, 3.0, -16.0][usize::from(id) % 6]
}

#[test]
fn calibrate_corrects_wrong_offsets_and_a_wrong_sign_and_keeps_the_comments() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let true_path = root().join("robots/hexapod-xl430.toml");
    let truth = Robot::load_toml(&true_path).unwrap();
    let text = std::fs::read_to_string(&true_path).unwrap();
    // The wrong file: each map line's offset moved, servo 11's sign flipped.
    let mut wrong = String::new();
    for line in text.lines() {
        let mut l = line.to_string();
        if let Some(m) = truth
            .servo
            .map
            .iter()
            .find(|m| l.contains(&format!("id = {}, ", m.id)))
        {
            let from = format!("offset_deg = {:.1}", m.offset_deg);
            let to = format!("offset_deg = {:.2}", m.offset_deg + error_deg(m.id));
            assert!(l.contains(&from), "{l}");
            l = l.replace(&from, &to);
            if m.id == 11 {
                l = l.replace("sign = -1", "sign = 1 ");
            }
        }
        wrong.push_str(&l);
        wrong.push('\n');
    }
    let wrong_path = dir.join("wrong.toml");
    std::fs::write(&wrong_path, &wrong).unwrap();
    let out_path = dir.join("calibrated.toml");

    let link = dir.join("bus");
    let mut emu = spawn_emulator(&link, &["--family", "xl430"]);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_gait"));
    cmd.arg("calibrate")
        .arg("--robot")
        .arg(&link)
        .arg("--robot-file")
        .arg(&wrong_path)
        .arg("-o")
        .arg(&out_path)
        .args(["--torque", "on", "--bus-timeout", "250"]);
    let mut p = Session::spawn(cmd).unwrap();
    p.set_expect_timeout(Some(Duration::from_secs(30)));
    let ticks_per_deg: f64 = 4096.0 / 360.0;
    let wait = Duration::from_secs(30);
    let at = |p: &mut Session| -> i64 {
        let m = expect_quietly(p, Regex(r"at (\d+) ticks"), wait);
        std::str::from_utf8(&m[1]).unwrap().parse().unwrap()
    };
    let mut joints = truth.servo.map.clone();
    joints.sort_by_key(|m| (m.leg, m.joint.index()));
    for m in &joints {
        // The zero: keys until the servo is at the true offset's tick.
        let zero = (2048.0 + m.offset_deg * ticks_per_deg).round() as i64;
        let mut now = at(&mut p);
        while now != zero {
            let step = (zero - now).clamp(-100, 100);
            p.send_line(format!("{step:+}")).unwrap();
            now = at(&mut p);
        }
        p.send_line("").unwrap();
        // A little the positive way: up the ticks where the sign is +1.
        at(&mut p);
        p.send_line(if m.sign > 0 { "+8" } else { "-8" }).unwrap();
        at(&mut p);
        p.send_line("").unwrap();
    }
    expect_quietly(&mut p, "18 of 18 joints measured", wait);
    let status = p.get_process_mut().wait().unwrap();
    let _ = emu.kill();
    let _ = emu.wait();
    assert!(
        matches!(status, expectrl::WaitStatus::Exited(_, 0)),
        "{status:?}"
    );

    let calibrated = Robot::load_toml(&out_path).unwrap();
    for m in &truth.servo.map {
        let c = calibrated.servo.map.iter().find(|c| c.id == m.id).unwrap();
        assert_eq!(c.sign, m.sign, "servo {}", m.id);
        let off_ticks = (c.offset_deg - m.offset_deg).abs() * ticks_per_deg;
        assert!(
            off_ticks <= 1.0,
            "servo {}: {} vs {}",
            m.id,
            c.offset_deg,
            m.offset_deg
        );
    }
    let out = std::fs::read_to_string(&out_path).unwrap();
    for comment in text.lines().filter(|l| l.trim_start().starts_with('#')) {
        assert!(out.contains(comment), "lost: {comment}");
    }
    assert!(
        out.contains("  { id = 1,  leg = 1, joint = \"coxa\",  sign = 1,  offset_deg = 0.0 },"),
        "{out}"
    );
    assert_eq!(
        std::fs::read_to_string(&wrong_path).unwrap(),
        wrong,
        "the input is untouched"
    );
}

/// The file is not replaced unasked: in place without --force, or onto an
/// existing -o, is refused before the bus is opened (there is none here).
#[test]
fn calibrate_refuses_to_overwrite_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("mine.toml");
    std::fs::copy(root().join("robots/hexapod.toml"), &file).unwrap();
    let f = file.to_str().unwrap();
    let out = gait(&["calibrate", "--robot", "/nonexistent", "--robot-file", f]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("exists: give --force to replace it"),
        "{}",
        stderr(&out)
    );
    let out = gait(&["calibrate", "--robot", "/nonexistent"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("give --robot-file FILE.toml"),
        "{}",
        stderr(&out)
    );
}

/// A careless user's calibrations, refused before the bus is opened (there
/// is none), each saying what to do instead: the robot file in --robot, a
/// URDF to calibrate, an output that is not TOML.
#[test]
fn calibrate_says_where_the_robot_file_goes() {
    for (args, want) in [
        (
            vec!["--robot", "robots/hexapod.toml", "-o", "/tmp/never.toml"],
            "--robot takes the servos' port",
        ),
        (
            vec!["--robot", "/nonexistent", "--robot-file", "robots/x.urdf"],
            "import the URDF first (gait robot import robots/x.urdf -o mine.toml)",
        ),
        (
            vec![
                "--robot",
                "/nonexistent",
                "--robot-file",
                "robots/hexapod.toml",
                "-o",
                "x.urdf",
            ],
            "the calibrated robot file is TOML",
        ),
    ] {
        let mut all = vec!["calibrate"];
        all.extend(&args);
        let out = gait(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).contains(want), "{args:?}: {}", stderr(&out));
    }
}
