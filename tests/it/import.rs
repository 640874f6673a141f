//! `gait import openshc` on OpenSHC's own gait file (../shared/real, read
//! in place: the project keeps no copy): each of its four gaits imports,
//! checks clean and walks 5 cycles at the nominal velocity worked out here
//! by hand from OpenSHC's ratios.

use crate::common::*;

use serde_json::Value;

/// OpenSHC's config/gait.yaml.
fn openshc_gaits() -> std::path::PathBuf {
    real("openshc/gait.yaml")
}

/// A swing lasts 1 / step_frequency = 1 s, a unit of the step 1 / swing_phase
/// of that; the stride is 30 mm a cycle:
/// - wave 10:2 → 12 units of 0.5 s, a 6 s cycle: 5 mm/s;
/// - tripod 2:2 → 4 units of 0.5 s, 2 s: 15 mm/s;
/// - ripple 4:2 → 6 units of 0.5 s, 3 s: 10 mm/s;
/// - amble 2:1 → 3 units of 1 s, 3 s: 10 mm/s.
///
/// The nominal velocity (stride / cycle, what the file says) is exactly
/// that. The walked one is within 10 % of it: a balanced trunk ends its
/// settle hold where its CoG balances over the last footholds, a few mm
/// either side of the strides' 150 mm (the ripple, whose one cut swing
/// lands early, walks 157.7 mm: +5 %).
#[test]
fn openshcs_four_gaits_import_check_and_walk_at_their_nominal_velocity() {
    let yaml = openshc_gaits();
    let tmp = tempfile::tempdir().unwrap();
    for (name, nominal) in [
        ("wave", 5.0),
        ("tripod", 15.0),
        ("ripple", 10.0),
        ("amble", 10.0),
    ] {
        let o = gait(&["import", "openshc", yaml.to_str().unwrap(), "--gait", name]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        let file = tmp.path().join(format!("{name}.gait"));
        std::fs::write(&file, &o.stdout).unwrap();
        // The ripple, alone, has a swing under way at every moment.
        assert_eq!(
            stderr(&o).contains("is cut to"),
            name == "ripple",
            "{name}: {}",
            stderr(&o)
        );
        let check = gait(&["check", file.to_str().unwrap()]);
        assert_eq!(check.status.code(), Some(0), "{name}: {}", stderr(&check));
        assert!(
            !stderr(&check).contains("warning"),
            "{name}: {}",
            stderr(&check)
        );
        let run = gait(&["run", file.to_str().unwrap(), "--json"]);
        assert_eq!(run.status.code(), Some(0), "{name}: {}", stderr(&run));
        let v: Value = serde_json::from_str(stdout(&run).trim()).unwrap();
        let w = &v["walks"][0];
        assert_eq!(
            (w["gait"].as_str(), w["cycles"].as_u64()),
            (Some(name), Some(5))
        );
        assert_eq!(w["fell"], false, "{name}");
        let n = w["nominal_velocity_mm_s"].as_f64().unwrap();
        assert!(
            (n - nominal).abs() < 1e-9,
            "{name}: nominal {n}, by hand {nominal}"
        );
        let vel = w["velocity_mm_s"].as_f64().unwrap();
        assert!(
            (vel - nominal).abs() <= 0.10 * nominal,
            "{name}: {vel} mm/s"
        );
    }
}

/// Files that are not OpenSHC gait files: exit 2, the file and field named.
#[test]
fn bad_openshc_files_name_the_file_and_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        ("garbage.yaml", "a: [1, 2\n", "not YAML"),
        ("empty.yaml", "x: 1\n", "field `syropod.gait_parameters`: missing"),
        (
            "noswing.yaml",
            "syropod:\n  gait_parameters:\n    g:\n      stance_phase: 2\n      phase_offset: 1\n      offset_multiplier: {AR: 0, BR: 1, CR: 0, CL: 1, BL: 0, AL: 1}\n",
            "field `syropod.gait_parameters.g.swing_phase`: missing",
        ),
    ];
    for (name, text, want) in cases {
        let path = tmp.path().join(name);
        std::fs::write(&path, text).unwrap();
        let o = gait(&["import", "openshc", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{name}");
        let err = stderr(&o);
        assert!(
            err.contains(&format!("OpenSHC gait file {}", path.display())),
            "{err}"
        );
        assert!(err.contains(want), "{name}: {err}");
        assert!(stdout(&o).is_empty());
    }
    let o = gait(&[
        "import",
        "openshc",
        openshc_gaits().to_str().unwrap(),
        "--gait",
        "gallop",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o)
            .contains("no gait `gallop`: it has wave_gait, tripod_gait, ripple_gait, amble_gait"),
        "{}",
        stderr(&o)
    );
}

/// `--stride 0` is refused (exit 2). Options and gaits that make a file
/// `gait check` rejects (a stride too long for the robot, more cycles than
/// a walk may have, all legs on one offset) print no file: the check's
/// errors go to stderr, exit 1 as for a gait program with errors. (All had
/// been exit 0 with a file that failed `gait check`.)
#[test]
fn an_import_that_does_not_check_is_not_printed() {
    let yaml = openshc_gaits();
    let y = yaml.to_str().unwrap();
    let o = gait(&["import", "openshc", y, "--gait", "tripod", "--stride", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        "error: --stride must be above zero and finite, got 0\n"
    );
    assert!(stdout(&o).is_empty());
    let not_printed = |source: &str, errors: &str| {
        format!(
            "error: the gait file imported from {source} does not check ({errors}, above, as \
             `gait check` would give them): it is not printed\n"
        )
    };

    let o = gait(&[
        "import", "openshc", y, "--gait", "tripod", "--cycles", "2000000",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    assert_eq!(
        stderr(&o),
        format!(
            "error: a walk lasts a whole number of cycles, from 1 to 1000000, got 2000000\n  \
             --> <import of {y}>:19:13\n   |\n19 | walk tripod 2000000 cycles\n   |             \
             ^^^^^^^^^^^^^^\n\n{}",
            not_printed(y, "1 error")
        )
    );

    let o = gait(&[
        "import", "openshc", y, "--gait", "tripod", "--stride", "1e9",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    let err = stderr(&o);
    assert!(
        err.starts_with(
            "error: the stride of `tripod` (1e9 mm) is too long for this robot: the \
             longest that fits is 187.0 mm\n"
        ),
        "{err}"
    );
    assert!(err.ends_with(&not_printed(y, "11 errors")), "{err}");

    let tmp = tempfile::tempdir().unwrap();
    let one = tmp.path().join("one.yaml");
    std::fs::write(
        &one,
        "syropod:\n  gait_parameters:\n    one_gait:\n      stance_phase: 2\n      swing_phase: 2\n      phase_offset: 1\n      offset_multiplier: {AR: 0, BR: 0, CR: 0, CL: 0, BL: 0, AL: 0}\n",
    )
    .unwrap();
    let o = gait(&["import", "openshc", one.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    let err = stderr(&o);
    assert_eq!(
        err.matches("error: only 0 feet on the ground in this phase\n")
            .count(),
        2,
        "{err}"
    );
    assert!(
        err.contains(&format!("--> <import of {}>:13:5\n", one.display())),
        "{err}"
    );
    assert!(
        err.ends_with(&not_printed(one.to_str().unwrap(), "2 errors")),
        "{err}"
    );
}
