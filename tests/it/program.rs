//! Issue 22: settings of a walk's own (`walk tripod 150 mm heading 0
//! deg`) and `repeat N { ... }`, walked and measured from the JSON and the
//! trace.

use crate::common::*;

use std::path::Path;

use serde_json::Value;

const TRIPOD: &str = "gait tripod {
    phase 1-5-3 for 1 s
    phase 1n-5n-3n
    phase 6-2-4 for 1 s
    phase 6n-2n-4n
}
";

/// Runs `program` (after the tripod's definition) with --json and
/// --trace; returns the JSON and the trace's rows as (t, trunk x, trunk y).
fn walk(dir: &Path, name: &str, program: &str, extra: &[&str]) -> (Value, Vec<[f64; 3]>) {
    let file = dir.join(format!("{name}.gait"));
    std::fs::write(&file, format!("{TRIPOD}{program}")).unwrap();
    let trace = dir.join(format!("{name}.csv"));
    let mut args = vec![
        "run",
        file.to_str().unwrap(),
        "--json",
        "--trace",
        trace.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = gait(&args);
    assert_eq!(out.status.code(), Some(0), "{name}: {}", stderr(&out));
    let json: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (t, x, y) = (col("t_s"), col("trunk_x_mm"), col("trunk_y_mm"));
    let rows = lines
        .map(|l| {
            let f: Vec<f64> = l
                .split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect();
            [f[t], f[x], f[y]]
        })
        .collect();
    (json, rows)
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (a[1] - b[1]).hypot(a[2] - b[2])
}

/// The square: four sides of 150 mm, each a walk with its own
/// heading (the body does not turn, so the headings go round). It ends
/// within 15 mm of where it started (5.5 mm here at the time of writing;
/// each side's own velocity error is about 3 %, 5 mm of 150).
#[test]
fn a_square_of_headings_ends_where_it_started() {
    let tmp = tempfile::tempdir().unwrap();
    let (json, rows) = walk(
        tmp.path(),
        "square",
        "walk tripod 150 mm heading 90 deg
walk tripod 150 mm heading 180 deg
walk tripod 150 mm heading 270 deg
walk tripod 150 mm heading 0 deg
",
        &[],
    );
    let walks = json["walks"].as_array().unwrap();
    let with: Vec<&str> = walks.iter().map(|w| w["with"].as_str().unwrap()).collect();
    assert_eq!(
        with,
        [
            "heading 90 deg",
            "heading 180 deg",
            "heading 270 deg",
            "heading 0 deg"
        ]
    );
    // Each side is 150 mm long, within its 3 % velocity error and then some.
    for w in walks {
        let d = w["distance_mm"].as_f64().unwrap();
        assert!((d - 150.0).abs() < 10.0, "{w}");
    }
    let (first, last) = (rows.first().unwrap(), rows.last().unwrap());
    let off = distance(first, last);
    assert!(off < 15.0, "the square ends {off:.1} mm from its start");
    // And it went somewhere: its far corner is about 212 mm away.
    let far = rows.iter().map(|r| distance(first, r)).fold(0.0, f64::max);
    assert!(far > 180.0, "{far}");
}

/// A walk's settings are those of a gait that sets them itself, bit for
/// bit; `--set` goes over both.
#[test]
fn a_walks_settings_walk_as_the_gaits_own_and_set_goes_over_them() {
    let tmp = tempfile::tempdir().unwrap();
    let (own, _) = walk(
        tmp.path(),
        "own",
        "walk tripod 2 cycles heading 0 deg, stride 20 mm\n",
        &[],
    );
    let written = format!(
        "{}\nwalk tripod 2 cycles\n",
        TRIPOD.replace(
            "gait tripod {",
            "gait tripod {\n    heading 0 deg\n    stride 20 mm"
        )
    );
    let file = tmp.path().join("written.gait");
    std::fs::write(&file, written).unwrap();
    let out = gait(&["run", file.to_str().unwrap(), "--json"]);
    let gaits_own: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    let (a, b) = (&own["walks"][0], &gaits_own["walks"][0]);
    for m in gaitscript::metrics::NUMERIC {
        assert_eq!(a[m], b[m], "{m}");
    }
    assert_eq!(a["with"], "heading 0 deg, stride 20 mm");
    assert!(b.get("with").is_none(), "{b}");
    // 20 mm a 3 s cycle.
    assert!((a["nominal_velocity_mm_s"].as_f64().unwrap() - 20.0 / 3.0).abs() < 1e-9);

    let (set, _) = walk(
        tmp.path(),
        "set",
        "walk tripod 2 cycles heading 0 deg, stride 20 mm\n",
        &["--set", "stride=10mm"],
    );
    let v = set["walks"][0]["nominal_velocity_mm_s"].as_f64().unwrap();
    assert!((v - 10.0 / 3.0).abs() < 1e-9, "{v}");
    // The row says what the walk used of its own: not the stride `--set` replaced.
    assert_eq!(set["walks"][0]["with"], "heading 0 deg");
}

/// `repeat` unrolls its block, nested ones multiply, and each row says
/// which time round it is. Forth and back twice along x ends near the
/// start (2.8 mm seen; 10 mm is a third of a stride).
#[test]
fn repeat_walks_its_block_and_each_row_says_which_time_round() {
    let tmp = tempfile::tempdir().unwrap();
    let (json, rows) = walk(
        tmp.path(),
        "repeat",
        "repeat 2 {
    repeat 1 { walk tripod 1 cycle heading 0 deg }
    walk tripod 1 cycle heading 180 deg
}
",
        &[],
    );
    let walks = json["walks"].as_array().unwrap();
    let reps: Vec<Value> = walks.iter().map(|w| w["repetition"].clone()).collect();
    assert_eq!(
        reps,
        [
            serde_json::json!([[1, 2], [1, 1]]),
            serde_json::json!([[1, 2]]),
            serde_json::json!([[2, 2], [1, 1]]),
            serde_json::json!([[2, 2]]),
        ]
    );
    let off = distance(rows.first().unwrap(), rows.last().unwrap());
    assert!(off < 10.0, "{off:.1} mm from the start");
    // The table's rows.
    let file = tmp.path().join("repeat.gait");
    let out = gait(&["run", file.to_str().unwrap()]);
    let table = stdout(&out);
    assert!(
        table.contains("tripod x1 heading 0 deg [2/2 1/1] ")
            && table.contains("tripod x1 heading 180 deg [2/2] "),
        "{table}"
    );
}

/// Mean trunk height (mm) and roll (deg) over the last two thirds of the
/// walk's rows of a trace (the first third moves into the pose).
fn held(dir: &Path, name: &str, program: &str) -> (f64, f64) {
    let m = late_means(dir, name, program, &["trunk_z_mm", "roll_deg"]);
    (m[0], m[1])
}

/// The means of `columns` over the last two thirds of the walk's rows of
/// the trace of `program` (after the tripod's definition).
fn late_means(dir: &Path, name: &str, program: &str, columns: &[&str]) -> Vec<f64> {
    let file = dir.join(format!("{name}.gait"));
    std::fs::write(&file, format!("{TRIPOD}{program}")).unwrap();
    let trace = dir.join(format!("{name}.csv"));
    let out = gait(&[
        "run",
        file.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{name}: {}", stderr(&out));
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let seg = col("segment");
    let rows: Vec<Vec<&str>> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[seg] == "walk")
        .collect();
    let late = &rows[rows.len() / 3..];
    columns
        .iter()
        .map(|c| {
            let c = col(c);
            late.iter()
                .map(|f| f[c].parse::<f64>().unwrap())
                .sum::<f64>()
                / late.len() as f64
        })
        .collect()
}

/// Issue 22's pose: a `pose` raises the body 20 mm and rolls it 5°, and
/// the walk after it holds each within 10 % of the command, measured
/// against the same walk at the stance (whose trunk sags about 6 mm under
/// its 92 mm and rolls 0.03°). A walk's own settings do the same.
#[test]
fn a_raised_and_rolled_body_holds_its_pose() {
    let tmp = tempfile::tempdir().unwrap();
    let (z0, roll0) = held(tmp.path(), "stance", "walk tripod 3 cycles\n");
    for (name, program) in [
        (
            "statement",
            "pose height 112 mm, roll 5 deg for 1 s\nwalk tripod 3 cycles\n",
        ),
        (
            "settings",
            "walk tripod 3 cycles body_height 112 mm, body_roll 5 deg\n",
        ),
    ] {
        let (z, roll) = held(tmp.path(), name, program);
        let rise = z - z0;
        assert!(
            (rise - 20.0).abs() <= 2.0,
            "{name}: rose {rise:.2} mm of 20"
        );
        let rolled = roll - roll0;
        assert!(
            (rolled - 5.0).abs() <= 0.5,
            "{name}: rolled {rolled:.2}° of 5"
        );
    }
}

/// On the plant (with the simulated IMU) the same pose holds within 10 %
/// too: its trunk's mean height over the walk rises 21.9 mm above the
/// level walk's (85.8 mm), and its largest tilt is 5.08°, where the level
/// walk's own sway reaches 0.67°.
#[test]
fn the_plant_takes_the_pose_too() {
    let tmp = tempfile::tempdir().unwrap();
    let plant = |name: &str, program: &str| {
        let file = tmp.path().join(format!("{name}.gait"));
        std::fs::write(&file, format!("{TRIPOD}{program}")).unwrap();
        let out = gait(&[
            "run",
            file.to_str().unwrap(),
            "--plant",
            "--imu",
            "sim",
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let json: Value = serde_json::from_str(stdout(&out).trim()).unwrap();
        json["plant"][0].clone()
    };
    let level = plant("level", "walk tripod 3 cycles\n");
    let posed = plant(
        "posed",
        "pose height 112 mm, roll 5 deg for 1 s\nwalk tripod 3 cycles\n",
    );
    let height = |p: &Value| p["mean_height_mm"].as_f64().unwrap();
    let rise = height(&posed) - height(&level);
    assert!(
        (rise - 20.0).abs() <= 2.0,
        "the plant rose {rise:.2} mm of 20"
    );
    let tilt = posed["max_tilt_deg"].as_f64().unwrap();
    assert!((tilt - 5.0).abs() <= 0.5, "the plant tilted {tilt:.2}°");
}

/// A body shifted 20 mm across: the balance controller holds the CoG that
/// far off the support's centroid, within 10 %, against the level walk's
/// own offset (0.1 mm seen; 20.0 mm more with the shift).
#[test]
fn a_shifted_body_holds_the_cog_off_the_centroid() {
    let tmp = tempfile::tempdir().unwrap();
    let offset = |name: &str, program: &str| {
        let m = late_means(tmp.path(), name, program, &["cog_x_mm", "centroid_x_mm"]);
        m[0] - m[1]
    };
    let level = offset("level", "walk tripod 3 cycles\n");
    let shifted = offset("shifted", "walk tripod 3 cycles body_x 20 mm\n");
    let moved = shifted - level;
    assert!(
        (moved - 20.0).abs() <= 2.0,
        "the CoG moved {moved:.2} mm of 20"
    );
}
