//! `gait run --profile`.

use crate::common::*;

/// The seconds a stage's line of the profile prints.
fn stage(profile: &str, name: &str) -> f64 {
    profile
        .lines()
        .find_map(|l| l.trim().strip_prefix(name))
        .and_then(|l| l.split_whitespace().next())
        .unwrap_or_else(|| panic!("no {name} in {profile}"))
        .parse()
        .unwrap()
}

/// Issue 10, bug 12: the profile left out each period's power-sampling
/// step, and with `control_period` equal to `dt` (every step samples)
/// collide and step printed 0.000. Every step is now timed, the sampling
/// has a line of its own, and what no stage counts is printed as `other`.
#[test]
fn the_profile_times_every_physics_step_and_the_power_sampling() {
    let out = gait(&[
        "run",
        "gaits/tripod.gait",
        "--set",
        "dt=1ms",
        "--set",
        "control_period=1ms",
        // The balance gain is per period: a tenth of the period, a tenth of it.
        "--set",
        "kx=0.005",
        "--set",
        "ky=0.005",
        "--profile",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let p = stderr(&out);
    // 10,000 or so steps of tens of microseconds each: well above the
    // printed millisecond, on any machine.
    assert!(stage(&p, "collide") > 0.0, "{p}");
    assert!(stage(&p, "step") > 0.0, "{p}");
    assert!(stage(&p, "power") > 0.0, "{p}");
    for name in ["control", "trace", "other", "output"] {
        assert!(stage(&p, name) >= 0.0, "{p}");
    }
    assert!(p.contains("peak memory"), "{p}");
}
