//! A bad robot file is refused with the file, the field and the problem, and
//! exit code 2, never a panic. One test per kind of mistake; the expected
//! stderr is literal.

use crate::common::*;

fn refused(file: &str) -> String {
    let path = format!("tests/robots/{file}");
    let out = gait(&["stand", "--robot", &path, "--seconds", "2"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(out.stdout.is_empty());
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn garbage_bytes() {
    let err = refused("garbage.toml");
    assert!(
        err.starts_with(
            "error: robot file tests/robots/garbage.toml: not a text file: invalid UTF-8 at byte "
        ),
        "{err}"
    );
}

#[test]
fn truncated_file() {
    assert_eq!(
        refused("truncated.toml"),
        "error: robot file tests/robots/truncated.toml:28:9: invalid TOML: expected `.`, `=`\n"
    );
}

#[test]
fn missing_field() {
    assert_eq!(
        refused("missing-field.toml"),
        "error: robot file tests/robots/missing-field.toml:13:1: field `trunk.mass_kg`: is missing\n"
    );
}

#[test]
fn wrong_type() {
    assert_eq!(
        refused("wrong-type.toml"),
        "error: robot file tests/robots/wrong-type.toml:15:11: field `trunk.mass_kg`: \
         invalid type: string \"heavy\", expected f64\n"
    );
}

#[test]
fn negative_mass() {
    assert_eq!(
        refused("negative-mass.toml"),
        "error: robot file tests/robots/negative-mass.toml:15:1: field `trunk.mass_kg`: \
         must be positive, got -1 kg\n"
    );
}

/// Bug 23: a huge number was printed in full, -1e300 as 302 characters.
#[test]
fn a_huge_number_is_printed_in_exponent_form() {
    assert_eq!(
        refused("huge-negative-mass.toml"),
        "error: robot file tests/robots/huge-negative-mass.toml:15:1: field `trunk.mass_kg`: \
         must be positive, got -1e300 kg\n"
    );
}

#[test]
fn duplicate_servo_id() {
    assert_eq!(
        refused("duplicate-servo-id.toml"),
        "error: robot file tests/robots/duplicate-servo-id.toml:103:3: field `servo.map[4].id`: \
         duplicate servo id 4: already used by servo.map[3]\n"
    );
}

#[test]
fn leg_that_cannot_reach_the_ground() {
    assert_eq!(
        refused("cannot-reach-ground.toml"),
        "error: robot file tests/robots/cannot-reach-ground.toml:48:1: field `legs[0]`: leg 1 \
         (front-right) cannot reach the ground in the stance (stance.trunk_height_m 0.5 m, \
         stance.foot_reach_m 0.12 m): the foot is 495.0 mm from the femur joint, the leg \
         reaches 200.0 mm\n"
    );
}

#[test]
fn servo_offset_that_puts_a_limit_outside_the_servo_range() {
    assert_eq!(
        refused("servo-offset-out-of-range.toml"),
        "error: robot file tests/robots/servo-offset-out-of-range.toml:110:3: field \
         `servo.map[11].offset_deg`: the joint limit -150 deg maps to servo angle 240 deg, \
         outside the servo's ±150 deg\n"
    );
}

#[test]
fn missing_file() {
    assert_eq!(
        refused("no-such-robot.toml"),
        "error: robot file tests/robots/no-such-robot.toml: cannot read it: \
         No such file or directory (os error 2)\n"
    );
}

#[test]
fn moving_speed_beyond_the_register() {
    assert_eq!(
        refused("moving-speed-too-fast.toml"),
        "error: robot file tests/robots/moving-speed-too-fast.toml:94:1: field `servo.moving_speed_rpm`: \
         must be from 0.111 to 113.6 rpm (the AX-12's moving speed register), got 200\n"
    );
}

#[test]
fn no_following_error_allowed_at_all() {
    assert_eq!(
        refused("following-error-zero.toml"),
        "error: robot file tests/robots/following-error-zero.toml:94:1: field `servo.max_following_error_deg`: \
         must be above 0 and at most servo.range_deg (300 deg), got 0\n"
    );
}

#[test]
fn compliance_slope_the_servo_cannot_take() {
    assert_eq!(
        refused("compliance-slope.toml"),
        "error: robot file tests/robots/compliance-slope.toml:94:1: field `servo.compliance.slope_ticks`: \
         must be 2, 4, 8, 16, 32, 64 or 128 (an AX-12 keeps only those), got 30\n"
    );
}

/// A robot written through `Serialize` reads back as the same robot: the
/// shipped robot files, tests/robots/compliant.toml (compliance, a moving
/// speed) and the default hexapod with a leg of its own (links, limits, a
/// tilt, a mount height), so the URDF import can write through it.
#[test]
fn a_robot_written_through_serialize_reads_back_the_same() {
    use gaitscript::robot::description::{LegLimits, Link};
    use gaitscript::robot::Robot;
    use std::path::Path;
    let mut robots = Vec::new();
    for f in [
        "robots/hexapod.toml",
        "robots/pexod.toml",
        "robots/phantomx.toml",
        "robots/freenove.toml",
        "tests/robots/compliant.toml",
    ] {
        robots.push(Robot::load_toml(&root().join(f)).unwrap());
    }
    let mut own = Robot::default_hexapod();
    let leg = &mut own.legs[2];
    leg.roll_deg = 4.5;
    leg.pitch_deg = -3.0;
    leg.mount_m.push(0.01);
    leg.tibia = Some(Link {
        width_m: 0.03,
        length_m: 0.105,
        mass_kg: 0.07,
    });
    leg.limits_deg = Some(LegLimits {
        coxa: None,
        femur: Some([-80.0, 85.0]),
        tibia: None,
    });
    robots.push(own);
    for r in robots {
        let text = toml::to_string(&r).unwrap();
        assert!(!text.contains("roll_deg = 0.0"), "{text}");
        let back = Robot::from_toml_str(&text, Path::new("written.toml"))
            .unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(back, r, "{text}");
    }
}

/// Every shipped robot file names its servo model (docs/ROBOTS.md, "The
/// servo's model"), and `gait robot show` prints it with its numbers: the
/// AX-12 robots' estimated model with its armature, the Freenove's
/// MG996R-class servos the torque-speed line.
#[test]
fn every_shipped_robot_names_its_servo_model_and_show_prints_it() {
    for entry in std::fs::read_dir(root().join("robots")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if !name.ends_with(".toml") || name.ends_with(".overlay.toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let model = text
            .lines()
            .find_map(|l| l.strip_prefix("actuator = \""))
            .and_then(|rest| rest.split('"').next())
            .unwrap_or_else(|| panic!("{name} names no servo model"));
        let out = gait(&["robot", "show", &format!("robots/{name}")]);
        let shown = stdout(&out);
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(
            shown.contains(&format!("servo model {model}, ")),
            "{name}: {shown}"
        );
        let detail = match model {
            "ax12" => "estimated from the AX-12A's datasheet",
            "torque-speed" => "no armature, no friction",
            other => panic!("{name}: a shipped robot with servo model {other}: say what it shows"),
        };
        assert!(shown.contains(detail), "{name}: {shown}");
        if model == "ax12" {
            assert!(shown.contains("armature 0.00"), "{name}: {shown}");
        }
    }
}

/// A servo model the program does not have, and a motor number out of its
/// range, are refused with the field named.
#[test]
fn an_unknown_servo_model_or_a_bad_motor_number_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(root().join("robots/hexapod.toml")).unwrap();
    let unknown = dir.path().join("unknown.toml");
    std::fs::write(
        &unknown,
        base.replace("actuator = \"ax12\"", "actuator = \"ax-12\""),
    )
    .unwrap();
    let out = gait(&[
        "stand",
        "--robot",
        unknown.to_str().unwrap(),
        "--seconds",
        "0.1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("field `servo.actuator`: unknown servo model \"ax-12\"; the models are torque-speed, ax12, mx64"), "{err}");
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        base.replace("[servo]\n", "[servo.motor]\nmax_pwm = 1.5\n\n[servo]\n"),
    )
    .unwrap();
    let out = gait(&[
        "stand",
        "--robot",
        bad.to_str().unwrap(),
        "--seconds",
        "0.1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains("field `servo.motor.max_pwm`: must be above 0 and at most 1, got 1.5"),
        "{err}"
    );
}

/// A robot file whose servos contradict its `servo.family` is refused,
/// naming the field: another family's ticks, a name that is no family, an
/// AX-12's compliance or a moving speed on servos that have none.
#[test]
fn a_servo_family_and_its_figures_must_agree() {
    let tmp = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(root().join("robots/hexapod.toml")).unwrap();
    let with = |name: &str, from: &str, to: &str| {
        let text = base.replacen(from, to, 1);
        assert_ne!(text, base, "{from}");
        let path = tmp.path().join(name);
        std::fs::write(&path, text).unwrap();
        let out = gait(&["stand", "--robot", path.to_str().unwrap(), "--seconds", "1"]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        stderr(&out)
    };
    let e = with("x.toml", "[servo]\n", "[servo]\nfamily = \"xl430\"\n");
    assert!(
        e.contains(
            "field `servo.ticks`: the XL430-W250 (servo.family = \"xl430\") has 4096, got 1024"
        ),
        "{e}"
    );
    let e = with("typo.toml", "[servo]\n", "[servo]\nfamily = \"xl440\"\n");
    assert!(e.contains("servo.family") && e.contains("xl430"), "{e}");
    let scs = "[servo]\nfamily = \"scs0009\"\nmoving_speed_rpm = 30.0\n";
    let e = with("scs.toml", "[servo]\n", scs);
    assert!(
        e.contains("the SCS0009 has no moving speed register"),
        "{e}"
    );
    let x = base
        .replacen("[servo]\n", "[servo]\nfamily = \"xm430\"\ncompliance = { margin_ticks = 1, slope_ticks = 32, punch = 32 }\n", 1)
        .replace("range_deg = 300.0", "range_deg = 360.0")
        .replace("ticks = 1024", "ticks = 4096")
        .replace("center_tick = 512", "center_tick = 2048");
    let path = tmp.path().join("xm.toml");
    std::fs::write(&path, x).unwrap();
    let out = gait(&["stand", "--robot", path.to_str().unwrap(), "--seconds", "1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("only AX-12s have a compliance; the XM430-W350 does not"),
        "{}",
        stderr(&out)
    );
}

/// Robot mode's options without a robot are usage errors, not ignored.
#[test]
fn robot_mode_options_without_a_robot_are_refused() {
    for (flag, want) in [
        ("--stats", "--stats is for robot mode (--robot PORT)"),
        ("--realtime", "--realtime is for robot mode (--robot PORT)"),
        (
            "--robot-file=robots/hexapod.toml",
            "--robot-file is for robot mode",
        ),
    ] {
        let out = gait(&["run", "gaits/tripod.gait", flag]);
        assert_eq!(out.status.code(), Some(2), "{flag}");
        assert!(stderr(&out).contains(want), "{flag}: {}", stderr(&out));
        assert!(out.stdout.is_empty(), "{flag}: nothing walked");
    }
}

/// `--realtime require` with a space reads `require` as the gait file:
/// the message says so and shows the `=`.
#[test]
fn realtime_with_a_space_is_told_to_take_an_equals() {
    let out = gait(&["run", "--robot", "/dev/ttyUSB9", "--realtime", "require"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("did you mean --realtime=require?"),
        "{}",
        stderr(&out)
    );
}
