//! `gait import openshc` on OpenSHC's own gait file (../shared/real, read
//! in place: the project keeps no copy): each of its four gaits imports,
//! checks clean and walks 5 cycles at the nominal velocity worked out here
//! by hand from OpenSHC's ratios, every swing whole.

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
/// that. The ripple has a swing under way at every moment of its step, so
/// one of its swings (leg 5's) crosses the cycle's end; it is imported
/// whole, not cut.
#[test]
fn openshcs_four_gaits_import_check_and_walk_at_their_nominal_velocity() {
    let yaml = openshc_gaits();
    let tmp = tempfile::tempdir().unwrap();
    for (name, nominal, carried) in [
        ("wave", 5.0, &[][..]),
        ("tripod", 15.0, &[][..]),
        ("ripple", 10.0, &[5][..]),
        ("amble", 10.0, &[][..]),
    ] {
        let o = gait(&["import", "openshc", yaml.to_str().unwrap(), "--gait", name]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        assert_eq!(stderr(&o), "", "{name}: no swing is cut, no note");
        let text = stdout(&o);
        for leg in 1..=6 {
            assert_eq!(
                text.contains(&format!("# Leg {leg} (")),
                carried.contains(&leg),
                "{name}: {text}"
            );
        }
        let file = tmp.path().join(format!("{name}.gait"));
        std::fs::write(&file, &o.stdout).unwrap();
        let check = gait(&["check", file.to_str().unwrap()]);
        assert_eq!(check.status.code(), Some(0), "{name}: {}", stderr(&check));
        assert!(
            !stderr(&check).contains("warning"),
            "{name}: {}",
            stderr(&check)
        );
        let trace = tmp.path().join(format!("{name}.csv"));
        let run = gait(&[
            "run",
            file.to_str().unwrap(),
            "--json",
            "--trace",
            trace.to_str().unwrap(),
        ]);
        assert_eq!(run.status.code(), Some(0), "{name}: {}", stderr(&run));
        let v: Value = serde_json::from_str(stdout(&run).trim()).unwrap();
        let w = &v["walks"][0];
        assert_eq!(
            (w["gait"].as_str(), w["cycles"].as_u64()),
            (Some(name), Some(5))
        );
        assert_eq!(w["fell"], false, "{name}");
        assert_eq!(w["swings"], 30, "{name}: each leg once a cycle");
        let n = w["nominal_velocity_mm_s"].as_f64().unwrap();
        assert!(
            (n - nominal).abs() < 1e-9,
            "{name}: nominal {n}, by hand {nominal}"
        );
        let t = w["duration_s"].as_f64().unwrap();
        assert!((t - 150.0 / nominal).abs() < 1e-9, "{name}: T {t} s");
        let walked = walked_from_trace(&std::fs::read_to_string(&trace).unwrap());
        // 2 %: the feet land on the walk's plan, each leg's few-mm landing
        // error (the servos' lag and the legs' give) made up at its next
        // swing, so the feet walk the stride a cycle.
        let vel = walked.feet_mm / t;
        assert!(
            (vel - nominal).abs() <= 0.02 * nominal,
            "{name}: the feet walk {vel} mm/s"
        );
        // Table 2's velocity, the trunk's settled over the last footholds,
        // within 2 % too: wave +1.86 %, tripod −0.60, ripple −0.73, amble
        // +1.61. (Planned from where the feet landed, the ripple's middle
        // feet landed 3.5 mm short a swing and its rear ones 3.5 mm long,
        // nothing pulled them back, and its trunk walked +4.5 %.)
        let table2 = w["velocity_mm_s"].as_f64().unwrap();
        assert!(
            (table2 - nominal).abs() <= 0.02 * nominal,
            "{name}: {table2} mm/s"
        );
        for (leg, swings) in walked.swings.iter().enumerate() {
            assert_eq!(swings.len(), 5, "{name}: leg {}: {swings:?}", leg + 1);
            // Off the ground from the period the foot has risen clear of
            // the contact's give to the one it is back on it, at the end of
            // its place phase: 0.83 to 0.92 s of each 1 s swing. A swing cut
            // to fit the cycle (0.5 s) or shortened in the first or last
            // cycle is at most 0.75 s; none lasts longer than planned.
            for &(up, down) in swings {
                assert!(
                    (0.8..=1.0).contains(&(down - up)),
                    "{name}: leg {} is off the ground {up} s to {down} s",
                    leg + 1
                );
            }
        }
        // A swing carried across the last cycle's end lands after it, in
        // the walk's tail (0.5 s for the ripple's leg 5).
        for &leg in carried {
            let last = walked.swings[leg - 1].last().unwrap().1 - walked.start;
            assert!(
                last > t && last < t + 0.55,
                "{name}: leg {leg} lands at {last} s"
            );
        }
    }
}

/// What a run's trace shows of its one walk.
struct Walked {
    /// Time of the walk's first row, s.
    start: f64,
    /// The mean advance of the six feet along the heading (y), from the
    /// walk's first row to its settle hold's last, mm.
    feet_mm: f64,
    /// Each leg's times off the ground (lost contact, regained it), s.
    swings: Vec<Vec<(f64, f64)>>,
}

fn walked_from_trace(csv: &str) -> Walked {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, segment, contacts) = (col("t_s"), col("segment"), col("contacts"));
    let rows: Vec<Vec<&str>> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|r| r[segment] == "walk" || r[segment] == "settle")
        .collect();
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    let num = |r: &Vec<&str>, c: usize| r[c].parse::<f64>().unwrap();
    let feet_mm = (1..=6)
        .map(|leg| {
            let c = col(&format!("foot_{leg}_y_mm"));
            num(last, c) - num(first, c)
        })
        .sum::<f64>()
        / 6.0;
    let mut swings = vec![Vec::new(); 6];
    let mut up: [Option<f64>; 6] = [None; 6];
    for r in &rows {
        for (leg, c) in r[contacts].chars().enumerate() {
            match (c, up[leg]) {
                ('0', None) => up[leg] = Some(num(r, t)),
                ('1', Some(at)) => {
                    swings[leg].push((at, num(r, t)));
                    up[leg] = None;
                }
                _ => {}
            }
        }
    }
    assert!(
        up.iter().all(Option::is_none),
        "every foot is down at the end"
    );
    Walked {
        start: num(first, t),
        feet_mm,
        swings,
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
             longest that fits is 116.0 mm\n"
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
