//! Per-leg geometry: a leg's own lengths, masses and limits, a mount with a
//! height and a tilt. The kinematics, the ODE model and the robot file agree
//! on them, and today's robot files mean what they meant.

use crate::common::*;
use gaitscript::robot::Robot;
use gaitscript::sim::{Model, SimSettings};
use nalgebra::Vector3;
use std::path::Path;

/// The default hexapod with leg 1 (front right) its own: mounted 10 mm up,
/// rolled 10° and pitched −15°, a 130 mm tibia of 70 g, a narrower femur range.
fn odd_leg_toml() -> String {
    let base = std::fs::read_to_string(root().join("robots/hexapod.toml")).unwrap();
    let one = "number = 1\nname = \"front-right\"\nmount_m = [0.06, 0.08]\n";
    assert!(base.contains(one), "robots/hexapod.toml's leg 1 moved");
    base.replace(
        one,
        "number = 1\nname = \"front-right\"\nmount_m = [0.06, 0.08, 0.01]\nroll_deg = 10.0\n\
         pitch_deg = -15.0\ntibia = { width_m = 0.03, length_m = 0.13, mass_kg = 0.07 }\n\
         limits_deg = { femur = [-70.0, 80.0] }\n",
    )
}

fn odd_leg() -> Robot {
    Robot::from_toml_str(&odd_leg_toml(), Path::new("odd.toml")).unwrap()
}

#[test]
fn a_legs_own_values_replace_the_robots_for_that_leg_only() {
    let (r, d) = (odd_leg(), Robot::default_hexapod());
    assert_eq!(r.link(1, 2).length_m, 0.13);
    assert_eq!(r.link(2, 2), d.link(2, 2));
    assert_eq!(r.limits_deg(1, 1), [-70.0, 80.0]);
    assert_eq!(r.limits_deg(1, 2), d.limits_deg(1, 2));
    assert_eq!(r.limits_deg(2, 1), d.limits_deg(2, 1));
    // 20 g more tibia; sums of a few decimal masses: 1e-12 kg is round-off.
    assert!((r.total_mass() - d.total_mass() - 0.02).abs() < 1e-12);
    assert!(r.per_leg() && !d.per_leg());
    let g = r.leg_geometry(1);
    assert_eq!(g.mount, Vector3::new(0.06, 0.08, 0.01));
    // The tilt turns the coxa axis off vertical by the two angles' combined
    // tilt: cos θ = cos(roll)·cos(pitch).
    let want = (10f64.to_radians().cos() * 15f64.to_radians().cos()).acos();
    assert!((g.up().z.acos() - want).abs() < 1e-12);
}

/// The stance foot of the tilted leg is where the file says (reach out from
/// the mount seen from above, on the ground), and the inverse kinematics
/// reach it exactly. 1e-12 m: a few trigonometric operations' round-off.
#[test]
fn the_tilted_leg_reaches_its_stance_foot() {
    let r = odd_leg();
    let g = r.leg_geometry(1);
    let foot = r.stance_foot(1);
    assert!((foot.z - (r.foot.radius_m - r.stance.trunk_height_m)).abs() < 1e-15);
    let out = Vector3::new(foot.x - g.mount.x, foot.y - g.mount.y, 0.0);
    assert!((out.norm() - r.stance.foot_reach_m).abs() < 1e-12);
    let q = g.inverse(foot).unwrap();
    assert!((g.forward(q) - foot).norm() < 1e-12, "{q:?}");
}

/// The ODE model's hinges are the kinematics' axes: leg 1 (tilted, its own
/// tibia) lifted and turned in the air, its foot, measured in the trunk's
/// frame, is where forward kinematics of the measured angles put it. 0.5 mm:
/// the solver lets a hinge's halves part by micrometres, and the trunk moves
/// while the leg swings; a wrong axis or length is off by centimetres.
#[test]
fn the_models_leg_moves_as_its_kinematics_say() {
    let r = odd_leg();
    let mut m = Model::build(&r, &SimSettings::default()).unwrap();
    let mut targets = m.joint_angles();
    targets[0][0] += 0.3;
    targets[0][1] += 0.4;
    targets[0][2] -= 0.3;
    for _ in 0..300 {
        m.step(&targets).unwrap();
    }
    let q = m.joint_angles();
    assert!((q[0][0] - targets[0][0]).abs() < 0.02, "{q:?}");
    let rot = m.trunk_rotation();
    let foot = rot.transpose() * (m.foot_positions()[0] - m.trunk_position());
    let fk = r.leg_geometry(1).forward(q[0]);
    assert!((foot - fk).norm() < 5e-4, "{foot:?} vs {fk:?}");
}

/// The robot walks on a leg of its own: the tripod, no fall, and the
/// robot file's table shows the leg's values.
#[test]
fn the_tripod_walks_on_a_robot_with_a_leg_of_its_own() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("odd.toml");
    std::fs::write(&path, odd_leg_toml()).unwrap();
    let p = path.to_str().unwrap();
    let o = gait(&["run", "gaits/tripod.gait", "--robot", p, "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(v["walks"][0]["fell"], false);
    let o = gait(&["robot", "show", p]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("Each leg (some have"), "{out}");
    let row = out
        .lines()
        .find(|l| l.trim_start().starts_with("1 ") && l.contains("130.0"))
        .unwrap_or_else(|| panic!("no leg-1 row with its 130 mm tibia: {out}"));
    assert!(
        row.contains("-70 to 80") && row.contains("10.0") && row.contains("-15.0"),
        "{row}"
    );
}

/// A bad per-leg value names the leg's field, exit 2.
#[test]
fn bad_per_leg_values_name_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        (
            "mount_m = [0.06, 0.08, 0.01]",
            "mount_m = [0.06]",
            "field `legs[0].mount_m`: must be [x, y] or [x, y, z]",
        ),
        (
            "roll_deg = 10.0",
            "roll_deg = 95.0",
            "field `legs[0].roll_deg`: must be between -90 and 90",
        ),
        (
            "length_m = 0.13, mass_kg = 0.07",
            "length_m = 0.13, mass_kg = -1.0",
            "field `legs[0].tibia.mass_kg`: must be positive",
        ),
        (
            "femur = [-70.0, 80.0]",
            "femur = [80.0, -70.0]",
            "field `legs[0].limits_deg.femur`: must be [min, max]",
        ),
        (
            "femur = [-70.0, 80.0]",
            "femur = [-70.0, 80.0, 3.0]",
            "field `legs[0].limits_deg.femur`: invalid length 3, expected an array of 2 numbers",
        ),
    ];
    for (from, to, want) in cases {
        let text = odd_leg_toml();
        assert!(text.contains(from), "{from}");
        let path = tmp.path().join("bad.toml");
        let bad = text.replace(from, to);
        std::fs::write(&path, &bad).unwrap();
        let o = gait(&["robot", "show", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{to}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(want),
            "{to}: `{want}` not in {}",
            stderr(&o)
        );
        // The line of the value (a key in an inline table: the table's line).
        let line = bad.lines().position(|l| l.contains(to)).unwrap() + 1;
        assert!(
            stderr(&o).contains(&format!("bad.toml:{line}:")),
            "{to}: line {line} not in {}",
            stderr(&o)
        );
    }
}
