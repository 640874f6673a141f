//! Robots from URDFs: the resibots Pexod and the PhantomX of
//! ../shared/real (read in place), and URDFs made wrong on purpose.

use crate::common::*;

use serde_json::Value;

/// `gait robot show pexod.urdf` gives the file's numbers: 1.031 kg of
/// trunk and 6 × (0.02 + 0.184 + 0.04) kg of legs, 2.495 kg; the coxa
/// 0.06 m and femur 0.0835 m (the joint origins), the tibia to its foot
/// sphere's centre, (0.038, −0.10) m: 107.0 mm; the mounts (0.12, ±0.0595)
/// and (0, ±0.0995) in ROS's x forward, y left, so (∓59.5, 120) mm and
/// (∓99.5, 0) in ours, numbered clockwise from the front right.
#[test]
fn the_pexod_shows_its_urdfs_numbers() {
    let tmp = tempfile::tempdir().unwrap();
    let svg = tmp.path().join("pexod.svg");
    let o = gait(&[
        "robot",
        "show",
        real("pexod/pexod.urdf").to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // The drawing: six feet from above and six from the side.
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(
        drawing.starts_with("<svg"),
        "{}",
        &drawing[..60.min(drawing.len())]
    );
    assert_eq!(drawing.matches("<circle").count(), 12, "the feet");
    let t = stdout(&o);
    for want in [
        "2.495 kg in all, trunk 1.031 kg",
        "coxa     60.0 mm   0.020 kg",
        "femur    83.5 mm   0.184 kg",
        "tibia   107.0 mm   0.040 kg",
        "foot radius 20.0 mm",
        "   1  front-right         59.5       120.0",
        "   2  middle-right        99.5         0.0",
        "   3  rear-right          59.5      -120.0",
        "   4  rear-left          -59.5      -120.0",
        "   5  middle-left        -99.5         0.0",
        "   6  front-left         -59.5       120.0",
        "note: the stance is guessed",
    ] {
        assert!(t.contains(want), "`{want}` not in:\n{t}");
    }
}

/// Every shipped gait walks on the Pexod, from its URDF, without a fall,
/// but the crab: its 30 mm sideways stride clamped 8 periods there (before
/// `gait check` rehearsed the engine's plan), and the check now refuses it
/// at its stride, with the stride that walks.
#[test]
fn every_shipped_gait_walks_on_the_pexod() {
    let urdf = real("pexod/pexod.urdf");
    let crab = gait(&[
        "check",
        "gaits/crab.gait",
        "--robot",
        urdf.to_str().unwrap(),
    ]);
    assert_eq!(crab.status.code(), Some(1), "{}", stderr(&crab));
    assert!(
        stderr(&crab).contains(
            "the stride of `crab` (30.0 mm) is too long for this robot: the longest that fits is"
        ),
        "{}",
        stderr(&crab)
    );
    let mut gaits: Vec<String> = std::fs::read_dir(root().join("gaits"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "gait") && !p.ends_with("crab.gait"))
        .map(|p| rel(&p))
        .collect();
    gaits.sort();
    let mut args = vec!["compare", "--json", "--robot", urdf.to_str().unwrap()];
    args.extend(gaits.iter().map(String::as_str));
    let o = gait(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let walks = v["walks"].as_array().unwrap();
    assert!(walks.len() >= gaits.len(), "{} walks", walks.len());
    for w in walks {
        assert_eq!(w["fell"], false, "{} fell on the Pexod", w["gait"]);
        assert!(
            w["distance_mm"].as_f64().unwrap().abs() > 5.0
                || w["turn_deg"].as_f64().unwrap().abs() > 45.0,
            "{w}"
        );
    }
}

/// The PhantomX URDF has placeholder masses and no foot: alone it is
/// refused, naming the leg and what to give; with robots/phantomx.overlay.toml
/// it stands and walks, and its placeholder masses are still flagged.
#[test]
fn the_phantomx_needs_its_overlay_and_then_walks() {
    let urdf = real("phantomx/phantomX.urdf");
    let u = urdf.to_str().unwrap();
    let o = gait(&["robot", "show", u]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("has no foot: no collision sphere on its tibia"),
        "{}",
        stderr(&o)
    );
    let shown = gait(&[
        "robot",
        "show",
        u,
        "--overlay",
        "robots/phantomx.overlay.toml",
    ]);
    assert_eq!(shown.status.code(), Some(0), "{}", stderr(&shown));
    let t = stdout(&shown);
    assert!(t.contains("32 of 32 links have placeholder masses"), "{t}");
    assert!(
        t.contains("head_pan_joint`: a chain of 2 revolute joints without a foot, not a leg"),
        "{t}"
    );
    assert!(
        t.contains("coxa     52.0 mm") && t.contains("tibia   133.0 mm"),
        "{t}"
    );
    // The shipped robot file is that import.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("px.toml");
    let i = gait(&[
        "robot",
        "import",
        u,
        "--overlay",
        "robots/phantomx.overlay.toml",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(i.status.code(), Some(0), "{}", stderr(&i));
    let shipped = std::fs::read_to_string(root().join("robots/phantomx.toml")).unwrap();
    let made = std::fs::read_to_string(&out).unwrap();
    let body = |s: &str| {
        s.lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(
        body(&shipped),
        body(&made),
        "robots/phantomx.toml is not the import"
    );
    let stand = gait(&[
        "stand",
        "--robot",
        "robots/phantomx.toml",
        "--seconds",
        "2",
        "--json",
    ]);
    assert_eq!(stand.status.code(), Some(0), "{}", stderr(&stand));
    let run = gait(&[
        "run",
        "gaits/tripod.gait",
        "--robot",
        "robots/phantomx.toml",
        "--json",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let v: Value = serde_json::from_str(stdout(&run).trim()).unwrap();
    assert_eq!(v["walks"][0]["fell"], false);
}

/// A hexapod URDF of `legs` legs of `joints` revolute joints each, each
/// ending in a foot sphere; `limits` false leaves the first joint's out.
fn hexapod_urdf(legs: usize, joints: usize, limits: bool) -> String {
    let mut s = String::from("<robot name=\"t\">\n<link name=\"base\"><inertial><mass value=\"1\"/><inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.001\"/></inertial></link>\n");
    for l in 0..legs {
        let a = std::f64::consts::TAU * l as f64 / legs as f64;
        let mut parent = "base".to_string();
        for j in 0..joints {
            let child = format!("l{l}_{j}");
            let (xyz, rpy, axis) = if j == 0 {
                (
                    format!("{} {} 0", 0.1 * a.cos(), 0.1 * a.sin()),
                    format!("0 0 {a}"),
                    "0 0 1",
                )
            } else {
                ("0.05 0 0".to_string(), "0 0 0".to_string(), "0 1 0")
            };
            let limit = if limits || j > 0 {
                "<limit lower=\"-2\" upper=\"2\" effort=\"1.5\" velocity=\"6\"/>"
            } else {
                ""
            };
            s += &format!("<joint name=\"j{l}_{j}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{child}\"/><origin xyz=\"{xyz}\" rpy=\"{rpy}\"/><axis xyz=\"{axis}\"/>{limit}</joint>\n");
            let foot = if j + 1 == joints {
                "<collision><origin xyz=\"0.08 0 0\"/><geometry><sphere radius=\"0.01\"/></geometry></collision>"
            } else {
                ""
            };
            s += &format!("<link name=\"{child}\"><inertial><mass value=\"0.05\"/><inertia ixx=\"1e-5\" ixy=\"0\" ixz=\"0\" iyy=\"1e-5\" iyz=\"0\" izz=\"1e-5\"/></inertial>{foot}</link>\n");
            parent = child;
        }
    }
    s + "</robot>\n"
}

/// `text` with `from` replaced by `to` on the lines that start with `start`,
/// for each `(start, from, to)`.
fn edit_lines(text: &str, edits: &[(&str, &str, &str)]) -> String {
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            edits
                .iter()
                .filter(|(start, _, _)| l.starts_with(start))
                .fold(l.to_string(), |l, (_, from, to)| l.replace(from, to))
        })
        .collect();
    lines.join("\n")
}

/// `text` as `dir/odd.urdf`, imported: the path and the TOML; the import
/// notes that one link of the legs is a leg's own.
fn import_one_odd_leg(dir: &std::path::Path, text: &str) -> (std::path::PathBuf, String) {
    let path = dir.join("odd.urdf");
    std::fs::write(&path, text).unwrap();
    let o = gait(&["robot", "import", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("the legs differ: 1 of their links"), "{err}");
    (path, stdout(&o))
}

/// Bad URDFs: exit 2, the file and the element named.
#[test]
fn bad_urdfs_name_the_element() {
    let tmp = tempfile::tempdir().unwrap();
    let good = hexapod_urdf(6, 3, true);
    let looped = good.replace(
        "</robot>",
        "<joint name=\"back\" type=\"fixed\"><parent link=\"l0_2\"/><child link=\"l1_0\"/></joint>\n</robot>",
    );
    let cases = [
        ("not-xml.urdf", "this is not XML <<".to_string(), "not a URDF"),
        ("five.urdf", hexapod_urdf(5, 3, true), "5 legs (chains of revolute joints from the base"),
        ("four-joints.urdf", hexapod_urdf(6, 4, true), "has 4 revolute joints (j0_0, j0_1, j0_2, j0_3)"),
        ("no-limits.urdf", hexapod_urdf(6, 3, false), "joint `j0_0` has no limits"),
        ("loop.urdf", looped, "link `l1_0` has two parents"),
        (
            "no-parent.urdf",
            good.replacen("<parent link=\"l0_0\"/>", "<parent link=\"nope\"/>", 1),
            "joint `j0_1`: its parent link `nope` is not in the file",
        ),
        ("other-xml.urdf", "<foo/>".to_string(), "not a URDF"),
        (
            "no-base.urdf",
            "<robot name=\"t\"><link name=\"a\"/><link name=\"b\"/><joint name=\"ab\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint><joint name=\"ba\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>".to_string(),
            "no base link",
        ),
    ];
    for (name, text, want) in cases {
        let path = tmp.path().join(name);
        std::fs::write(&path, text).unwrap();
        let o = gait(&["robot", "show", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains(&format!("robot file {}", path.display())),
            "{name}: {err}"
        );
        assert!(err.contains(want), "{name}: `{want}` not in {err}");
    }
    // The good one imports.
    let path = tmp.path().join("good.urdf");
    std::fs::write(&path, good).unwrap();
    let o = gait(&["robot", "show", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Legs that differ (one longer tibia, one mount 10 mm up) import with the
/// leg's own values in its `[[legs]]` entry, and the robot stands on them.
#[test]
fn a_leg_of_its_own_imports_with_its_own_values() {
    let tmp = tempfile::tempdir().unwrap();
    // The last leg's (chain j5, not the first in our order) foot 10 mm
    // further out and its coxa joint 10 mm up.
    let odd = edit_lines(
        &hexapod_urdf(6, 3, true),
        &[
            (
                "<link name=\"l5_2\">",
                "xyz=\"0.08 0 0\"",
                "xyz=\"0.09 0 0\"",
            ),
            ("<joint name=\"j5_0\"", " 0\" rpy=", " 0.01\" rpy="),
        ],
    );
    assert!(odd.contains("0.09 0 0") && odd.contains(" 0.01\" rpy="));
    let (path, toml) = import_one_odd_leg(tmp.path(), &odd);
    // Leg 2's (chain j5's) own tibia, and its mount's height.
    let leg2 = toml.split("\n[[legs]]\n").nth(2).unwrap();
    assert!(
        leg2.contains("\n[legs.tibia]\nwidth_m = 0.03\nlength_m = 0.09\nmass_kg = 0.05\n"),
        "{toml}"
    );
    assert!(
        leg2.contains("mount_m = [0.086603, 0.05, 0.01]\n"),
        "the mount's height: {toml}"
    );
    assert_eq!(toml.matches("[legs.").count(), 1, "{toml}");
    let o = gait(&["stand", "--robot", path.to_str().unwrap(), "--seconds", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// A link without `<inertial>` weighs its collision geometry's volume at
/// 1,000 kg/m³, with a note naming it: a 100 × 200 × 40 mm base box is
/// 0.8 kg, and with the 18 segments' 0.05 kg the robot is 1.7 kg.
#[test]
fn a_link_without_inertial_weighs_its_collision_volume() {
    let tmp = tempfile::tempdir().unwrap();
    let good = hexapod_urdf(6, 3, true);
    let base = "<link name=\"base\"><inertial><mass value=\"1\"/><inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.001\"/></inertial></link>";
    assert!(good.contains(base));
    let text = good.replace(
        base,
        "<link name=\"base\"><collision><geometry><box size=\"0.1 0.2 0.04\"/></geometry></collision></link>",
    );
    let path = tmp.path().join("boxes.urdf");
    std::fs::write(&path, text).unwrap();
    let o = gait(&["robot", "show", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("1.700 kg in all, trunk 0.800 kg"),
        "{}",
        stdout(&o)
    );
    assert!(
        stdout(&o).contains("1 link has no mass (no <inertial>, or a mass of 0); its mass is its collision geometry's volume at 1000 kg/m³"),
        "{}",
        stdout(&o)
    );
    assert!(
        stdout(&o).contains("(a leg's own link in its [[legs]] entry, by number): base (0.8 kg)"),
        "{}",
        stdout(&o)
    );
}

/// The robot's links are those most legs share: the first leg in our order
/// (chain j0, straight ahead) with a longer tibia is the one leg with its
/// own. An overlay's `[[legs]]` entry merges into the leg of its number.
#[test]
fn the_odd_leg_out_is_the_one_with_its_own_and_the_overlay_reaches_it() {
    let tmp = tempfile::tempdir().unwrap();
    let odd = edit_lines(
        &hexapod_urdf(6, 3, true),
        &[(
            "<link name=\"l0_2\">",
            "xyz=\"0.08 0 0\"",
            "xyz=\"0.09 0 0\"",
        )],
    );
    let (path, toml) = import_one_odd_leg(tmp.path(), &odd);
    assert!(
        toml.contains("[tibia]\nwidth_m = 0.03\nlength_m = 0.08\n"),
        "{toml}"
    );
    assert_eq!(toml.matches("[legs.tibia]").count(), 1, "{toml}");
    let leg = toml
        .split("\n[[legs]]\n")
        .position(|e| e.contains("[legs.tibia]"))
        .unwrap();
    assert_eq!(leg, 1, "the first leg's own tibia: {toml}");
    let overlay = tmp.path().join("odd.overlay.toml");
    std::fs::write(
        &overlay,
        format!("[[legs]]\nnumber = {leg}\ntibia = {{ mass_kg = 0.2 }}\n"),
    )
    .unwrap();
    let o = gait(&["robot", "show", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // 1 kg of base, 17 segments of 0.05 kg and the one tibia of 0.2 kg.
    assert!(stdout(&o).contains("2.050 kg in all"), "{}", stdout(&o));
}

/// `text` as `dir/NAME.urdf`, shown: exit 2 and stderr exactly the one
/// error about the file.
fn refused(dir: &std::path::Path, name: &str, text: &str, problem: &str) {
    let path = dir.join(format!("{name}.urdf"));
    std::fs::write(&path, text).unwrap();
    let o = gait(&["robot", "show", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
    assert_eq!(
        stderr(&o),
        format!("error: robot file {}: {problem}\n", path.display()),
        "{name}"
    );
    assert!(stdout(&o).is_empty(), "{name}");
}

/// A number the import reads that is NaN, infinite, of the wrong sign or
/// absurd (past 1e6 m, kg, kg·m², rad, N·m or rad/s), and a zero axis, are
/// refused naming the link or joint and the attribute. (A NaN mass had
/// become 1 g, a negative one a placeholder; NaN, inf, 1e308 and a zero
/// axis had made TOML that did not parse: `NaN.0`.)
#[test]
fn bad_numbers_in_a_urdf_name_the_link_or_joint_and_the_attribute() {
    let tmp = tempfile::tempdir().unwrap();
    let good = hexapod_urdf(6, 3, true);
    let base_box = |size: &str| {
        good.replacen(
            "</inertial></link>",
            &format!("</inertial><collision><geometry><box size=\"{size}\"/></geometry></collision></link>"),
            1,
        )
    };
    let cases: [(&str, String, &str); 16] = [
        (
            "nan-mass",
            edit_lines(&good, &[("<link name=\"l1_2\"", "mass value=\"0.05\"", "mass value=\"NaN\"")]),
            "link `l1_2`: <mass value> is NaN: a mass must be a positive finite number",
        ),
        (
            "negative-mass",
            edit_lines(&good, &[("<link name=\"l1_2\"", "mass value=\"0.05\"", "mass value=\"-0.05\"")]),
            "link `l1_2`: <mass value> is -0.05: a mass must be a positive finite number",
        ),
        (
            "inf-mass",
            edit_lines(&good, &[("<link name=\"base\"", "mass value=\"1\"", "mass value=\"inf\"")]),
            "link `base`: <mass value> is inf: a mass must be a positive finite number",
        ),
        (
            "huge-mass",
            edit_lines(&good, &[("<link name=\"l1_2\"", "mass value=\"0.05\"", "mass value=\"1e308\"")]),
            "link `l1_2`: <mass value> is 1e308: a mass must be at most 1e6 kg (a hexapod's link is far less)",
        ),
        (
            "zero-axis",
            edit_lines(&good, &[("<joint name=\"j1_1\"", "axis xyz=\"0 1 0\"", "axis xyz=\"0 0 0\"")]),
            "joint `j1_1`: <axis xyz> is 0 0 0: an axis must be a direction, not 0 0 0",
        ),
        (
            "nan-axis",
            edit_lines(&good, &[("<joint name=\"j0_0\"", "axis xyz=\"0 0 1\"", "axis xyz=\"0 0 NaN\"")]),
            "joint `j0_0`: <axis xyz> is 0 0 NaN: a coordinate must be a finite number",
        ),
        (
            "nan-origin",
            edit_lines(&good, &[("<joint name=\"j1_1\"", "origin xyz=\"0.05 0 0\"", "origin xyz=\"NaN 0 0\"")]),
            "joint `j1_1`: <origin xyz> is NaN 0 0: a coordinate must be a finite number",
        ),
        (
            "far-origin",
            edit_lines(&good, &[("<joint name=\"j1_1\"", "origin xyz=\"0.05 0 0\"", "origin xyz=\"1e9 0 0\"")]),
            "joint `j1_1`: <origin xyz> is 1e9 0 0: a coordinate must be within ±1e6 m (a hexapod's is far less)",
        ),
        (
            "inf-rpy",
            edit_lines(&good, &[("<joint name=\"j2_0\"", "rpy=\"0 0 ", "rpy=\"-inf 0 ")]),
            "joint `j2_0`: <origin rpy> is -inf 0 2.0943951023931953: an angle must be a finite number",
        ),
        (
            "inf-effort",
            edit_lines(&good, &[("<joint name=\"j0_0\"", "effort=\"1.5\"", "effort=\"inf\"")]),
            "joint `j0_0`: <limit effort> is inf: an effort must be a finite number of 0 or more",
        ),
        (
            "negative-velocity",
            edit_lines(&good, &[("<joint name=\"j0_0\"", "velocity=\"6\"", "velocity=\"-6\"")]),
            "joint `j0_0`: <limit velocity> is -6: a velocity must be a finite number of 0 or more",
        ),
        (
            "nan-limit",
            edit_lines(&good, &[("<joint name=\"j2_1\"", "upper=\"2\"", "upper=\"NaN\"")]),
            "joint `j2_1`: <limit upper> is NaN: a limit must be a finite number",
        ),
        (
            "huge-inertia",
            edit_lines(&good, &[("<link name=\"l3_0\"", "izz=\"1e-5\"", "izz=\"1e7\"")]),
            "link `l3_0`: <inertia izz> is 1e7: an inertia must be within ±1e6 kg·m² (a hexapod's is far less)",
        ),
        (
            "nan-foot",
            edit_lines(&good, &[("<link name=\"l4_2\"", "sphere radius=\"0.01\"", "sphere radius=\"NaN\"")]),
            "link `l4_2`: <collision><sphere radius> is NaN: a size must be a positive finite number",
        ),
        (
            "huge-box",
            base_box("0.1 1e7 0.04"),
            "link `base`: <collision><box size> is 0.1 1e7 0.04: a size must be at most 1e6 m (a hexapod's is far less)",
        ),
        (
            "zero-coxa",
            edit_lines(&good, &[("<joint name=\"j1_1\"", "origin xyz=\"0.05 0 0\"", "origin xyz=\"0 0 0.05\"")]),
            "joint `j1_1` (the femur's) is right above, below or at the coxa joint `j1_0`: a coxa of 0 mm gives the leg no direction",
        ),
    ];
    for (name, text, problem) in cases {
        assert_ne!(text, good, "{name}: the edit did not apply");
        refused(tmp.path(), name, &text, problem);
    }
    // A base box of sensible numbers imports.
    let path = tmp.path().join("box.urdf");
    std::fs::write(&path, base_box("0.1 0.2 0.04")).unwrap();
    let o = gait(&["robot", "show", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// URDF 1.2 reads an omitted effort or velocity as infinite: that is no
/// figure given, so the servo's are the AX-12A's (1.5 N·m, 59 rpm), as for
/// a URDF 1.0 without them; a written `inf` in URDF 1.0 is refused (above).
#[test]
fn a_urdf_1_2s_omitted_effort_and_velocity_are_not_given() {
    let tmp = tempfile::tempdir().unwrap();
    let text = hexapod_urdf(6, 3, true)
        .replace("<robot name=\"t\">", "<robot name=\"t\" version=\"1.2\">")
        .replace(" effort=\"1.5\" velocity=\"6\"", "");
    let path = tmp.path().join("v12.urdf");
    std::fs::write(&path, text).unwrap();
    let o = gait(&["robot", "show", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("servo AX-12A: stall 1.5 N·m, 59 rpm"),
        "{}",
        stdout(&o)
    );
}

/// A leg without its tibia is a chain of 2 revolute joints and no foot:
/// with five legs besides, the error names that chain, by its first joint
/// and link, and its joints of the 3 needed (it had said "5 legs (...)").
/// A chain of 2 that ends in a foot sphere is a leg of 2 joints, named so.
#[test]
fn a_leg_of_two_joints_is_named_with_its_joints() {
    let tmp = tempfile::tempdir().unwrap();
    let good = hexapod_urdf(6, 3, true);
    let lines: Vec<&str> = good
        .lines()
        .filter(|l| !l.starts_with("<joint name=\"j5_2\"") && !l.starts_with("<link name=\"l5_2\""))
        .collect();
    assert_eq!(lines.len() + 2, good.lines().count());
    refused(
        tmp.path(),
        "no-tibia",
        &lines.join("\n"),
        "the chain from joint `j5_0` (first link `l5_0`) has 2 revolute joints (j5_0, j5_1) \
         where 3 are needed (coxa, femur, tibia), and no foot sphere; 5 legs (chains of revolute \
         joints from the base: j0_0, j1_0, j2_0, j3_0, j4_0); a hexapod has 6",
    );
    refused(
        tmp.path(),
        "two-joints",
        &hexapod_urdf(6, 2, true),
        "the leg from joint `j0_0` (first link `l0_0`) has 2 revolute joints (j0_0, j0_1) \
         where 3 are needed (coxa, femur, tibia)",
    );
}

/// An overlay's own mistakes (an unknown field, a wrong type, a bad value,
/// a table of its own missing a field) are the overlay's: the error names
/// the overlay file, the field as the overlay has it (its own `[[legs]]`
/// entry) and its line:col, for --overlay and NAME.overlay.toml beside
/// the URDF alike. (They had been blamed on the URDF.) What the import and
/// the overlay make together stays the URDF's, saying so.
#[test]
fn an_overlays_mistakes_name_the_overlay_and_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let urdf = tmp.path().join("t.urdf");
    std::fs::write(&urdf, hexapod_urdf(6, 3, true)).unwrap();
    let u = urdf.to_str().unwrap();
    let cases = [
        (
            "[stance]\ntrunk_height_m = 0.09\nfoot_reach_m = 0.1\nbogus = 3\n",
            "4:1: field `stance.bogus`: unknown field `bogus`, expected `trunk_height_m` or `foot_reach_m`",
        ),
        (
            "[trunk]\nmass_kg = 1.0\n\n[bogus]\nx = 1\n",
            "4:1: field `bogus`: unknown field `bogus`, expected one of `name`, `trunk`, `coxa`, \
             `femur`, `tibia`, `foot`, `limits_deg`, `stance`, `legs`, `servo`, `drive`",
        ),
        (
            "[[legs]]\nnumber = 5\nyaw_deg = 180.0\n\n[[legs]]\nnumber = 2\ntibia = { masss_kg = 0.2 }\n",
            "7:1: field `legs[1].tibia.masss_kg`: unknown field `masss_kg`, expected one of \
             `width_m`, `length_m`, `mass_kg`",
        ),
        (
            "[servo]\nkp = \"x\"\n",
            "2:1: field `servo.kp`: invalid type: string \"x\", expected f64",
        ),
        (
            "[servo]\nkp = -1.0\n",
            "2:1: field `servo.kp`: must be positive, got -1",
        ),
        (
            "[servo]\nmap = [\n  { id = 1, leg = 1, joint = \"coxa\", sign = 1 },\n]\n",
            "3:3: field `servo.map[0].offset_deg`: is missing",
        ),
        (
            "[urdf]\nfoot_m = [0.08, 0, 0]\nfoot_radius_m = inf\n",
            "1:1: field `urdf`: needs foot_m = [x, y, z] (m, in the tibia link's frame, each \
             within ±1e6) and foot_radius_m, above 0 and at most 1e6",
        ),
    ];
    for (i, (text, problem)) in cases.iter().enumerate() {
        let o = tmp.path().join(format!("o{i}.toml"));
        std::fs::write(&o, text).unwrap();
        let out = gait(&["robot", "show", u, "--overlay", o.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{text}");
        assert_eq!(
            stderr(&out),
            format!(
                "error: overlay file {}:{problem} (the overlay over {u})\n",
                o.display()
            ),
            "{text}"
        );
    }
    // Beside the URDF, read by --robot.
    let beside = tmp.path().join("t.overlay.toml");
    std::fs::write(&beside, "[trunk]\nmas_kg = 1.0\n").unwrap();
    let out = gait(&["stand", "--robot", u, "--seconds", "1"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(
        stderr(&out),
        format!(
            "error: overlay file {}:2:1: field `trunk.mas_kg`: unknown field `mas_kg`, expected \
             `size_m` or `mass_kg` (the overlay over {u})\n",
            beside.display()
        )
    );
    // A stance the legs cannot reach: the import's and the overlay's together.
    std::fs::write(
        &beside,
        "[stance]\ntrunk_height_m = 0.5\nfoot_reach_m = 0.1\n",
    )
    .unwrap();
    let out = gait(&["robot", "show", u]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(
        stderr(&out),
        format!(
            "error: robot file {u}: field `legs[0]`: leg 1 (front-right) cannot reach the ground \
             in the stance (stance.trunk_height_m 0.5 m, stance.foot_reach_m 0.1 m): the foot is \
             492.5 mm from the femur joint, the leg reaches 130.0 mm (in the robot file the URDF \
             and its overlay make: `gait robot import` prints it)\n"
        )
    );
}

/// A robot's name with a quote and a backslash, and a joint's with a
/// newline (`&#10;`), import: the name is a TOML string, the joint's in the
/// header's comment on one line. (Both had made TOML that did not parse.)
#[test]
fn names_with_quotes_and_newlines_import() {
    let tmp = tempfile::tempdir().unwrap();
    let text = hexapod_urdf(6, 3, true)
        .replace("<robot name=\"t\">", "<robot name=\"a&quot;b\\c\">")
        .replace("name=\"j1_0\"", "name=\"j1&#10;x\"");
    let path = tmp.path().join("names.urdf");
    std::fs::write(&path, text).unwrap();
    let o = gait(&["robot", "show", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stdout(&o).starts_with(&format!("a\"b\\c ({}): ", path.display())),
        "{}",
        stdout(&o)
    );
    let o = gait(&["robot", "import", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("\n#   6 front-left: j1 x, j1_1, j1_2\n"),
        "{}",
        stdout(&o)
    );
}

/// The import writes the robot it makes through `Serialize`, each number
/// rounded to 1e-6 first: the text read back is that robot, number for
/// number. And the shipped imports are the import's robots, whatever their
/// comments: robots/pexod.toml the Pexod's, robots/phantomx.toml the
/// PhantomX's with its overlay.
#[test]
fn the_imports_text_reads_back_as_the_robot_it_made() {
    use gaitscript::import::{load_urdf, urdf};
    use gaitscript::robot::Robot;
    let pexod = std::fs::read_to_string(real("pexod/pexod.urdf")).unwrap();
    let made = urdf::import(&pexod, None).unwrap().robot;
    let (text, _) = urdf::to_toml(&pexod, None).unwrap();
    let back = Robot::from_toml_str(&text, std::path::Path::new("pexod.toml")).unwrap();
    assert_eq!(back, made, "{text}");
    assert!(text.contains("\nlength_m = 0.106977\n"), "{text}");
    for (file, overlay, shipped) in [
        ("pexod/pexod.urdf", None, "robots/pexod.toml"),
        (
            "phantomx/phantomX.urdf",
            Some(root().join("robots/phantomx.overlay.toml")),
            "robots/phantomx.toml",
        ),
    ] {
        let (robot, _, _) = load_urdf(&real(file), overlay.as_deref()).unwrap();
        assert_eq!(
            robot,
            Robot::load_toml(&root().join(shipped)).unwrap(),
            "{shipped} is not the import of {file}"
        );
    }
}
