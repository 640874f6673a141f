//! Worlds (`--world`): the shipped ones load, the flat file is the default
//! bit for bit, the balanced tripod walks on every one, terrain is followed,
//! rough ground is seeded, and bad world files are refused before anything
//! runs.

use crate::common::*;

fn run_json(args: &[&str]) -> serde_json::Value {
    let o = gait(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

/// Runs `args`, which must fail with `code` before anything runs, saying `says`.
fn refused(args: &[&str], code: i32, says: &str) {
    let o = gait(args);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {}", stderr(&o));
    assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    assert!(stdout(&o).is_empty(), "{args:?}");
}

fn shipped_worlds() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join("worlds"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| format!("worlds/{}", p.file_name().unwrap().to_str().unwrap()))
        .collect();
    v.sort();
    v
}

#[test]
fn worlds_flat_toml_is_the_default_bit_for_bit() {
    let plain = gait(&["run", "gaits/quadruped.gait", "--json"]);
    let flat = gait(&[
        "run",
        "gaits/quadruped.gait",
        "--json",
        "--world",
        "worlds/flat.toml",
    ]);
    assert_eq!(plain.status.code(), Some(0), "{}", stderr(&plain));
    assert_eq!(plain.stdout, flat.stdout);
}

/// The list of worlds is shipped, and on each the balanced tripod
/// walks its 5 cycles without a fall, at least 30 % of its nominal
/// distance forward (a limp leg, a tenth: it drags).
#[test]
fn the_balanced_tripod_walks_on_every_shipped_world() {
    let worlds = shipped_worlds();
    for w in [
        "flat",
        "slope-8-uphill",
        "slope-8-sideways",
        "steps-2cm",
        "rough-1cm",
        "payload-300g",
        "weak-servo",
        "limp-leg",
    ] {
        assert!(worlds.contains(&format!("worlds/{w}.toml")), "{worlds:?}");
    }
    for w in &worlds {
        let v = run_json(&["run", "gaits/tripod.gait", "--json", "--world", w]);
        let walk = &v["walks"][0];
        assert_eq!(walk["fell"], false, "{w}: {walk}");
        assert!(
            walk["min_stability_margin_mm"].as_f64().unwrap() > 0.0,
            "{w}: {walk}"
        );
        // A limp leg's foot drags on its planned foothold: 26 mm forward
        // (69 mm when each step was planned from where the feet landed,
        // which clamped 1,268 periods). Its bar is the tenth of the walk.
        let share = if w.ends_with("limp-leg.toml") {
            0.1
        } else {
            0.3
        };
        assert!(
            walk["distance_mm"].as_f64().unwrap() > share * 150.0,
            "{w}: {walk}"
        );
    }
}

/// On the steps the trunk climbs with the feet: its height target follows
/// the plane through the stance feet, so at the end it is well above where
/// it started (the front feet are two steps, 4 cm, up; the middle ones
/// one). Without that it would stay level and the front legs fold.
#[test]
fn the_trunk_climbs_the_steps_with_the_feet() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("t.csv");
    let o = gait(&[
        "run",
        "gaits/tripod.gait",
        "--world",
        "worlds/steps-2cm.toml",
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&trace).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let z = header.iter().position(|h| *h == "trunk_z_mm").unwrap();
    let seg = header.iter().position(|h| *h == "segment").unwrap();
    let rows: Vec<(String, f64)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[seg].to_string(), f[z].parse().unwrap())
        })
        .collect();
    let first = rows.iter().find(|r| r.0 == "walk").unwrap().1;
    let last = rows.last().unwrap().1;
    assert!(last > first + 10.0, "trunk from {first} to {last} mm");
}

/// The seed draws the rough ground: the same seed, the same walk; another
/// seed, another walk.
#[test]
fn rough_ground_follows_its_seed() {
    let mean = |seed: &str| {
        let v = run_json(&[
            "run",
            "gaits/quadruped.gait",
            "--json",
            "--world",
            "worlds/rough-1cm.toml",
            "--set",
            &format!("seed={seed}"),
        ]);
        v["walks"][0]["mean_error_mm"].as_f64().unwrap()
    };
    let (one, again, two) = (mean("1"), mean("0"), mean("2"));
    assert_eq!(one, again, "seed 0 is the file's own, 1");
    assert_ne!(one, two);
}

/// A bad world file, a missing one, or a world in robot mode: exit 2 with
/// the file and the field named, before anything runs (no table, no JSON).
#[test]
fn bad_worlds_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[[fault]]\nleg = 9\nkind = \"limp\"\n").unwrap();
    let bad = bad.to_str().unwrap();
    for args in [
        vec!["run", "gaits/tripod.gait", "--world", bad],
        vec!["compare", "gaits/tripod.gait", "--world", bad],
        vec![
            "sweep",
            "gaits/tripod.gait",
            "--vary",
            "kx=0.05,0.1",
            "--world",
            bad,
        ],
        vec!["stand", "--world", bad],
    ] {
        refused(&args, 2, "`fault[0].leg`: is 9");
        refused(&args, 2, "bad.toml");
    }
    refused(
        &["run", "gaits/tripod.gait", "--world", "worlds/none.toml"],
        2,
        "worlds/none.toml: cannot read it",
    );
    let robot_mode = ["run", "gaits/tripod.gait", "--robot", "/dev/null"];
    refused(
        &[&robot_mode[..], &["--world", "worlds/flat.toml"]].concat(),
        2,
        "--world is for the simulated robot",
    );
}

fn plant_run(gait_file: &str, world: &str, imu: &str) -> serde_json::Value {
    run_json(&[
        "run", gait_file, "--json", "--plant", "--world", world, "--imu", imu,
    ])
}

/// On the flat floor, the plant beside the model walks the model's walk:
/// its own measures within 1 % of the single-world run (the bound;
/// the two worlds are the same but for the plant stepping a period behind
/// the targets the model already used).
#[test]
fn on_the_flat_floor_the_plant_walks_as_the_model_alone() {
    let single = run_json(&["run", "gaits/tripod.gait", "--json"]);
    let with = plant_run("gaits/tripod.gait", "worlds/flat.toml", "none");
    let (s, p) = (&single["walks"][0], &with["plant"][0]);
    assert_eq!(p["fell"], false);
    for (a, b) in [
        ("mean_error_mm", "mean_error_mm"),
        ("rms_error_mm", "rms_error_mm"),
        ("max_error_mm", "max_error_mm"),
        ("min_stability_margin_mm", "min_stability_margin_mm"),
        ("distance_mm", "distance_mm"),
    ] {
        let (x, y) = (s[a].as_f64().unwrap(), p[b].as_f64().unwrap());
        assert!(((y - x) / x).abs() < 0.01, "{a}: alone {x}, plant {y}");
    }
}

/// The paper's IMU claim on the 8° uphill slope, with the plant: the
/// controller's model is on a flat floor, and only the IMU tells it of the
/// slope. With the IMU the balanced tripod keeps the plant's CoG much
/// nearer its support centroid and farther inside its polygon than with
/// the model's own inclination only (measured: mean error 7.8 against
/// 18.9 mm, margin 63.4 against 54.3 mm; docs/WORLDS.md). The bounds are
/// the claim's direction with room: at most 0.7 times the error, a larger
/// margin.
#[test]
fn on_the_uphill_slope_the_imu_balances_the_plant_better() {
    let off = plant_run("gaits/tripod.gait", "worlds/slope-8-uphill.toml", "none");
    let on = plant_run("gaits/tripod.gait", "worlds/slope-8-uphill.toml", "sim");
    let f = |v: &serde_json::Value, k: &str| v["plant"][0][k].as_f64().unwrap();
    assert_eq!(on["plant"][0]["fell"], false);
    assert!(
        f(&on, "mean_error_mm") < 0.7 * f(&off, "mean_error_mm"),
        "on {} off {}",
        f(&on, "mean_error_mm"),
        f(&off, "mean_error_mm")
    );
    assert!(f(&on, "min_stability_margin_mm") > f(&off, "min_stability_margin_mm"));
}

/// A plant that falls ends the run as a fall (exit 1) and says so; the
/// plant is refused in robot mode and with a real IMU.
#[test]
fn a_plant_that_falls_is_a_failed_walk_and_bad_plant_options_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let limp = dir.path().join("limp.toml");
    let faults: String = (1..=6)
        .map(|l| format!("[[fault]]\nleg = {l}\nkind = \"limp\"\n"))
        .collect();
    std::fs::write(&limp, format!("plant = true\n{faults}")).unwrap();
    let o = gait(&[
        "run",
        "gaits/tripod.gait",
        "--world",
        limp.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the plant fell at t = "),
        "{}",
        stderr(&o)
    );
    // Issue 21, bug 14: with --json the run fell (the plant did), the
    // plant's walk under way is there and fell, and the fault gives one
    // time, the plant's.
    let o = gait(&[
        "run",
        "gaits/tripod.gait",
        "--world",
        limp.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(j["fell"], true, "{j}");
    assert_eq!(j["plant"][0]["fell"], true, "{j}");
    let fault = j["fault"].as_str().unwrap();
    assert!(fault.starts_with("the plant fell at t = "), "{fault}");
    assert_eq!(fault.matches(" t = ").count(), 1, "{fault}");
    refused(
        &[
            "run",
            "gaits/tripod.gait",
            "--plant",
            "--robot",
            "/dev/null",
        ],
        2,
        "--plant is for the simulated robot",
    );
    refused(
        &[
            "run",
            "gaits/tripod.gait",
            "--plant",
            "--imu",
            "mpu6050:/dev/i2c-1",
        ],
        2,
        "with --plant, --imu is `sim`",
    );
}

/// With a plant, a walk's push pushes the plant and not the model: without
/// the IMU the model's own walk is the same bit for bit with the push or
/// without it, while the plant leans further under it.
#[test]
fn with_a_plant_the_push_pushes_the_plant_not_the_model() {
    let run = |push: &str| {
        run_json(&[
            "run",
            "gaits/tripod.gait",
            "--json",
            "--plant",
            "--set",
            &format!("push={push}"),
            "--set",
            "push_at=5s",
            "--set",
            "push_duration=0.5s",
        ])
    };
    let (calm, pushed) = (run("0N"), run("15N"));
    assert_eq!(calm["walks"], pushed["walks"]);
    let tilt = |v: &serde_json::Value| v["plant"][0]["max_tilt_deg"].as_f64().unwrap();
    assert!(
        tilt(&pushed) > tilt(&calm) + 0.05,
        "{} vs {}",
        tilt(&pushed),
        tilt(&calm)
    );
}

/// The batch commands walk a world that asks for a plant as `gait run`
/// does (issue 21, item 2): their tables carry the plant's rows under the
/// model's, their JSON the plant's walks. A sweep over rough-ground seeds
/// gives each seed its own plant walk (the model's stays on its flat floor)
/// and counts the variants whose plant did not fall; converge tabulates the
/// plant beside the model.
#[test]
fn batch_commands_walk_plant_worlds_and_report_the_plant() {
    let dir = tempfile::tempdir().unwrap();
    let tripod = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    let short = dir.path().join("tripod1.gait");
    std::fs::write(
        &short,
        tripod.replace("walk tripod 5 cycles", "settle 0.3 s\nwalk tripod 1 cycle"),
    )
    .unwrap();
    let short = short.to_str().unwrap();
    let w = dir.path().join("rough-plant.toml");
    std::fs::write(
        &w,
        "name = \"rough plant\"\nplant = true\n[ground]\nkind = \"rough\"\n\
         amplitude_m = 0.01\nwavelength_m = 0.05\nseed = 1\n",
    )
    .unwrap();
    let w = w.to_str().unwrap();

    let out = gait(&["sweep", short, "--vary", "seed=1..3/3", "--world", w]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("plant: 3 of 3 variants walked every walk without a fall"),
        "{err}"
    );
    let table = stdout(&out);
    let plant: Vec<&str> = table
        .lines()
        .skip_while(|l| !l.starts_with("plant "))
        .skip(1)
        .collect();
    assert_eq!(plant.len(), 3, "{table}");
    assert!(plant[0].starts_with("tripod [seed=1] "), "{table}");
    // Each seed is its own ground: the plant's rows differ, the model's not.
    assert_ne!(plant[0].split_at(17).1, plant[1].split_at(17).1, "{table}");

    let out = gait(&["sweep", short, "--vary", "seed=1,2", "--world", w, "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    for line in stdout(&out).lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(v["plant"].as_array().map(Vec::len), Some(1), "{v}");
        assert_eq!(v["variants"], 2, "{v}");
    }

    let out = gait(&["compare", short, "--world", w, "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    assert_eq!(v["plant"][0]["gait"], "tripod", "{v}");
    assert!(v["plant"][0]["max_tilt_deg"].as_f64().unwrap() > 0.0, "{v}");

    let out = gait(&[
        "converge",
        short,
        "--dt",
        "5",
        "--iterations",
        "exact",
        "--world",
        w,
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("the plant's `tripod`"),
        "{}",
        stdout(&out)
    );
}

/// Issue 21, bug 19: a world's `[imu]` is the plant's IMU; a run that does
/// not read it (no plant, or a plant with `--imu none`) says so, and one
/// that reads it does not.
#[test]
fn a_world_imu_that_is_not_read_is_warned_of() {
    let dir = tempfile::tempdir().unwrap();
    let tripod = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    let short = dir.path().join("t.gait");
    std::fs::write(
        &short,
        tripod.replace("walk tripod 5 cycles", "settle 0.3 s\nwalk tripod 1 cycle"),
    )
    .unwrap();
    let w = dir.path().join("imu.toml");
    std::fs::write(&w, "name = \"noisy\"\n[imu]\nnoise_deg = 0.2\n").unwrap();
    let (short, w) = (short.to_str().unwrap(), w.to_str().unwrap());
    let says = "warning: the world `noisy` gives an [imu]: that is the plant's IMU";
    for (args, warned) in [
        (vec!["run", short, "--world", w], true),
        (vec!["run", short, "--world", w, "--plant"], true),
        (
            vec!["run", short, "--world", w, "--plant", "--imu", "sim"],
            false,
        ),
    ] {
        let o = gait(&args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(
            stderr(&o).contains(says),
            warned,
            "{args:?}: {}",
            stderr(&o)
        );
    }
}

/// Bug 23: a huge number in a world file was printed in full (1e300 as 301
/// digits). Now it is in exponent form.
#[test]
fn a_huge_number_in_a_world_file_is_printed_readably() {
    let dir = tempfile::tempdir().unwrap();
    let w = dir.path().join("huge.toml");
    std::fs::write(&w, "[ground]\nkind = \"slope\"\nangle_deg = 1e300\n").unwrap();
    let o = gait(&["run", "gaits/tripod.gait", "--world", w.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        format!(
            "error: world file {}:3:1: field `ground.angle_deg`: is 1e300; it must be from \
             -30 to 30 deg\n",
            w.display()
        )
    );
}
