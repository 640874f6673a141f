//! ROBOTIS's Dynamixel SDK (Python, `dynamixel-sdk`) against `gait
//! emulate`, Protocol 2.0 (X-series) and 1.0 (AX-12): an independent client
//! pings, reads, sync-writes, sync-reads (2.0) and turns the torque on, and
//! the emulator answers as the servos do. `make test` installs the SDK in
//! target/sdk-venv and names its Python in GAIT_SDK_PYTHON; a bare `cargo
//! test` without it says so and checks nothing here.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

use crate::common::*;

fn sdk_python() -> Option<String> {
    let python = std::env::var("GAIT_SDK_PYTHON").ok();
    if python.is_none() {
        eprintln!("GAIT_SDK_PYTHON is not set (make test sets it): the SDK checks are not run");
    }
    python
}

/// The SDK's script against `gait emulate --family FAMILY`; what it saw.
fn sdk_against(python: &str, family: &str, protocol: &str, ids: &[u8]) -> Value {
    let tmp = tempfile::tempdir().unwrap();
    let link = tmp.path().join("bus");
    let mut emu = spawn_emulator(&link, &["--family", family]);
    let script = root().join("tests/sdk/check.py");
    let mut cmd = Command::new(python);
    cmd.arg(&script).arg(Path::new(&link)).arg(protocol);
    cmd.args(ids.iter().map(u8::to_string));
    let out = cmd.output().unwrap();
    let _ = emu.kill();
    let _ = emu.wait();
    assert!(out.status.success(), "{family}: {}", stderr(&out));
    serde_json::from_str(stdout(&out).trim()).unwrap()
}

/// What the SDK saw: each servo's model number, its position at the
/// centre, the goals it sync-wrote read back exactly (and sync-read back on
/// 2.0), and the servo at its goal once the torque is on (within 2 ticks:
/// the emulator's motion is rounded to a tick as it moves).
fn check(seen: &Value, model: u64, center: u64, ids: &[u8], sync_read: bool) {
    for id in ids {
        let k = id.to_string();
        assert_eq!(seen["ping"][&k], model, "{seen}");
        assert_eq!(seen["present"][&k], center, "{seen}");
        let goal = seen["goals"][&k].as_u64().unwrap();
        assert_eq!(seen["goal_read_back"][&k], goal, "{seen}");
        if sync_read {
            assert_eq!(seen["sync_read"][&k], goal, "{seen}");
        }
        let moved = seen["moved"][&k].as_u64().unwrap();
        assert!(
            moved.abs_diff(goal) <= 2,
            "servo {id} at {moved}, goal {goal}"
        );
    }
}

#[test]
fn robotis_sdk_protocol_2_talks_to_the_x_series_emulator() {
    let Some(python) = sdk_python() else { return };
    let ids = [1, 7, 18];
    let seen = sdk_against(&python, "xl430", "2.0", &ids);
    check(&seen, 1060, 2048, &ids, true);
}

#[test]
fn robotis_sdk_protocol_1_talks_to_the_ax12_emulator() {
    let Some(python) = sdk_python() else { return };
    let ids = [1, 18];
    let seen = sdk_against(&python, "ax12", "1.0", &ids);
    check(&seen, 12, 512, &ids, false);
}
