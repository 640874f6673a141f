//! `gait stand`: the hexapod settles and holds its stance, deterministically.

use crate::common::*;

use serde_json::Value;

fn stand_json(seconds: &str) -> (String, Value) {
    let out = gait(&["stand", "--seconds", seconds, "--json"]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let text = stdout(&out);
    let v: Value = serde_json::from_str(&text).expect("stand --json prints JSON");
    (text, v)
}

fn all_finite(v: &Value) -> bool {
    match v {
        Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        Value::Array(a) => a.iter().all(all_finite),
        Value::Object(o) => o.values().all(all_finite),
        _ => true,
    }
}

#[test]
fn stands_ten_seconds_level_on_six_feet() {
    let (_, v) = stand_json("10");
    let h = &v["trunk_height_mm"];
    let f = |k: &str| h[k].as_f64().unwrap();
    assert_eq!(v["seconds"].as_f64(), Some(10.0));
    // The bar: ends within 5 mm of the settled height.
    assert!((f("end") - f("settled")).abs() < 5.0, "{h}");
    // And it stands where the robot file says, within the same 5 mm: the
    // feet sink into the soft contact and the joints give a little.
    assert!((f("end") - f("nominal")).abs() < 5.0, "{h}");
    assert!(f("min") <= f("end") && f("end") <= f("max"));
    assert_eq!(v["feet_in_contact"].as_u64(), Some(6));
    assert!(v["max_tilt_deg"].as_f64().unwrap() < 1.0, "{v}");
    assert!(all_finite(&v), "{v}");
}

#[test]
fn two_stands_print_identical_json() {
    let (a, _) = stand_json("3");
    let (b, _) = stand_json("3");
    assert_eq!(a, b);
}

#[test]
fn seconds_below_the_settling_time_is_a_usage_error() {
    let out = gait(&["stand", "--seconds", "0.2"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out),
        "error: --seconds must be a number above 1 (the settling time), got 0.2\n"
    );
}

/// With the AX-12's compliance modelled, a loaded joint gives way until the
/// torque it may use carries its load: a slope of 128 ticks (the softest an
/// AX-12 takes) stood 3.0 mm lower than the stiff servos after 3 s. Stiff
/// servos hold within 0.3 mm of their settled height, so 1.5 mm lower shows
/// the compliance acting; the robot still stands, level, on six feet.
#[test]
fn compliant_servos_give_way_under_the_load() {
    let stand = |robot: Option<&str>| -> Value {
        let mut args = vec!["stand", "--seconds", "3", "--json"];
        if let Some(r) = robot {
            args.extend(["--robot", r]);
        }
        let out = gait(&args);
        assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
        serde_json::from_str(&stdout(&out)).unwrap()
    };
    let (stiff, soft) = (stand(None), stand(Some("tests/robots/compliant.toml")));
    let end = |v: &Value| v["trunk_height_mm"]["end"].as_f64().unwrap();
    assert!(
        end(&soft) < end(&stiff) - 1.5,
        "{} vs {}",
        end(&soft),
        end(&stiff)
    );
    assert_eq!(soft["feet_in_contact"].as_u64(), Some(6));
    assert!(soft["max_tilt_deg"].as_f64().unwrap() < 1.0, "{soft}");
}

/// The robot-mode options of `gait stand` are refused in simulation, with
/// what to do instead, exit 2.
#[test]
fn robot_mode_options_without_a_port_are_a_usage_error() {
    for (args, says) in [
        (
            ["stand", "--imu", "sim"],
            "error: --imu is for robot mode (--robot PORT)",
        ),
        (
            ["stand", "--robot-file", "robots/hexapod.toml"],
            "error: --robot-file is for robot mode (--robot PORT); in simulation give the description as --robot FILE.toml",
        ),
    ] {
        let out = gait(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).starts_with(says), "{}", stderr(&out));
    }
}
