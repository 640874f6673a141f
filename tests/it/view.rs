//! The walk viewer in a real browser: Debian's chromium, headless (`make
//! deps` installs it). The page is loaded from the file, seeked through its
//! URL (`#t=SECONDS`), and read back through the data attributes it sets on
//! `<body>` (`--dump-dom`) and through screenshots.

use crate::common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

fn browser() -> PathBuf {
    for name in ["chromium", "chromium-headless-shell", "chromium-browser"] {
        for dir in std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default()) {
            let p = dir.join(name);
            if p.is_file() {
                return p;
            }
        }
    }
    panic!("the viewer's test needs Debian's chromium: `make deps` installs it (apt-get install chromium)");
}

/// Chromium headless on `page` with `extra` flags: its stdout.
fn headless(page: &Path, hash: &str, extra: &[&str]) -> String {
    let profile = tempfile::tempdir().unwrap();
    let o = Command::new(browser())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(extra)
        .arg(format!("file://{}#{hash}", page.display()))
        .output()
        .expect("chromium runs");
    assert!(o.status.success(), "chromium: {}", stderr(&o));
    stdout(&o)
}

/// The page's `<body>` data attribute `name` after seeking to `hash`.
fn body_attrs(page: &Path, hash: &str) -> std::collections::HashMap<String, String> {
    let dom = headless(page, hash, &["--dump-dom"]);
    let body = &dom[dom.find("<body").expect("a body")..];
    let body = &body[..body.find('>').unwrap()];
    let mut attrs = std::collections::HashMap::new();
    for part in body.split(" data-").skip(1) {
        let (k, v) = part.split_once("=\"").unwrap();
        attrs.insert(
            k.to_string(),
            v[..v.find('"').unwrap()].replace("&quot;", "\""),
        );
    }
    attrs
}

/// A trace's rows as name → value maps.
fn rows(csv: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

/// Pixels of a PNG that are strongly coloured (the legs, feet, polygon,
/// error curve: the page's frame and text are grey), and the PNG's size.
fn coloured_pixels(png: &Path) -> (usize, (u32, u32)) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let step = info.color_type.samples();
    let n = buf[..info.buffer_size()]
        .chunks(step)
        .filter(|p| {
            let (max, min) = (p[..3].iter().max().unwrap(), p[..3].iter().min().unwrap());
            max - min > 60
        })
        .count();
    (n, (info.width, info.height))
}

#[test]
fn the_view_of_a_five_cycle_tripod_is_its_trace() {
    let tmp = tempfile::tempdir().unwrap();
    let (csv, page) = (tmp.path().join("t.csv"), tmp.path().join("t.html"));
    let o = gait(&[
        "run",
        "gaits/tripod.gait",
        "--trace",
        csv.to_str().unwrap(),
        "--view",
        page.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // The bound for a 5-cycle tripod.
    let size = std::fs::metadata(&page).unwrap().len();
    assert!(size <= 2_000_000, "{size} bytes");
    let rows = rows(&csv);
    // Seeking to a row's time shows that row (also halfway to the next),
    // and its CoG and feet are the trace's. The page holds float32s of the
    // trace's f64 values, which the CSV rounds to 0.001 mm: 0.002 mm covers
    // both. The feet are drawn from forward kinematics of the joint angles;
    // 0.05 mm covers float32 angles and ODE's micrometre joint play.
    for (k, later) in [(137, 0.0), (811, 0.004), (1499, 0.0)] {
        let want = &rows[k];
        let t: f64 = want["t_s"].parse().unwrap();
        let b = body_attrs(&page, &format!("t={}", t + later));
        assert_eq!(b["frames"], rows.len().to_string());
        assert_eq!(b["frame"], k.to_string(), "at t = {t} + {later}");
        for (drawn, col) in [("cog-x-mm", "cog_x_mm"), ("cog-y-mm", "cog_y_mm")] {
            let d: f64 = b[drawn].parse().unwrap();
            let w: f64 = want[col].parse().unwrap();
            assert!(
                (d - w).abs() < 0.002,
                "t = {t}: {drawn} {d} against the trace's {w}"
            );
        }
        let feet: Vec<Vec<f64>> = serde_json::from_str(&b["feet"]).unwrap();
        for (l, f) in feet.iter().enumerate() {
            for (a, v) in ["x", "y", "z"].iter().zip(f) {
                let w: f64 = want[&format!("foot_{}_{a}_mm", l + 1)].parse().unwrap();
                assert!(
                    (v - w).abs() < 0.05,
                    "t = {t}: leg {} {a} {v} against {w}",
                    l + 1
                );
            }
        }
        assert_eq!(b["segment"], "walk");
        assert!(b["place"].contains("gaits/tripod.gait:"), "{}", b["place"]);
    }
    // A time a float32 cannot hold (0.1 s): its own frame, not the one before.
    let b = body_attrs(&page, "t=0.1");
    assert_eq!(
        (b["frame"].as_str(), b["segment"].as_str()),
        ("10", "start-up")
    );
    // Screenshots at three times are drawn, and differ as the robot walks.
    // A page whose script failed has only the legend's few swatches of
    // colour (about 600 pixels); a drawn one has tens of thousands.
    let mut counts = Vec::new();
    for t in ["3", "8.5", "14"] {
        let shot = tmp.path().join(format!("shot-{t}.png"));
        headless(
            &page,
            &format!("t={t}"),
            &[
                &format!("--screenshot={}", shot.display()),
                "--window-size=1280,1300",
            ],
        );
        let (n, size) = coloured_pixels(&shot);
        assert_eq!(size, (1280, 1300));
        assert!(n > 10_000, "t = {t}: {n} coloured pixels");
        counts.push(n);
    }
    assert!(
        counts[0] != counts[1] && counts[1] != counts[2],
        "{counts:?}"
    );
}

/// `gait view` makes the same page from the trace, and refuses what is not
/// a trace of this robot, exit 2, naming the file and line.
#[test]
fn gait_view_reads_a_trace_and_refuses_what_is_not_one() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("t.csv");
    // One cycle of the tripod: the same gait, a shorter walk.
    let gait_file = tmp.path().join("one.gait");
    let text = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    std::fs::write(
        &gait_file,
        text.replace("walk tripod 5 cycles", "walk tripod 1 cycle"),
    )
    .unwrap();
    let o = gait(&[
        "run",
        gait_file.to_str().unwrap(),
        "--trace",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let c = csv.to_str().unwrap();
    // Pages not looked at go here (never to /dev/null: a rename over it, as
    // root, made it a file; the output now writes into devices).
    let scratch = tmp.path().join("scratch.html");
    let out = scratch.to_str().unwrap();
    let o = gait(&["view", c]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let page = tmp.path().join("t.html");
    assert!(page.exists());
    let rows = rows(&csv).len();
    assert_eq!(body_attrs(&page, "t=1")["frames"], rows.to_string());
    // The page is not replaced unasked; -o replaces.
    let o = gait(&["view", c]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("already exists; -o"), "{}", stderr(&o));
    assert_eq!(
        gait(&["view", c, "-o", page.to_str().unwrap()])
            .status
            .code(),
        Some(0)
    );
    // The trace itself, however it is named, is never the page.
    std::fs::create_dir(tmp.path().join("sub")).unwrap();
    let link = tmp.path().join("link.html");
    std::os::unix::fs::symlink(&csv, &link).unwrap();
    let round = tmp.path().join("sub/../t.csv");
    for o_path in [round.to_str().unwrap(), link.to_str().unwrap()] {
        let o = gait(&["view", c, "-o", o_path]);
        assert_eq!(o.status.code(), Some(2), "{o_path}: {}", stderr(&o));
        assert!(stderr(&o).contains("is the trace itself"), "{}", stderr(&o));
    }
    assert!(std::fs::read_to_string(&csv).unwrap().starts_with("t_s,"));

    let text = std::fs::read_to_string(&csv).unwrap();
    let cut = &text[..text.len() - 40];
    let not_a_trace = "name,value\nstride,30\n".to_string();
    let other = "t_s,segment,walk,phase,cog_x_mm\n0,startup,0,0,1\n".to_string();
    let cases = [
        ("not-a-trace.csv", not_a_trace, ":1: not a gaitscript trace"),
        (
            "old.csv",
            other,
            ":1: a trace of another version of gaitscript",
        ),
        (
            "cut.csv",
            cut.to_string(),
            &format!(":{}: the last row is cut short", text.lines().count()),
        ),
        (
            "binary.csv",
            "\u{0}\u{1}garbage".into(),
            ":1: not a gaitscript trace",
        ),
        (
            "head.csv",
            text[..300].to_string(),
            ":1: the trace is cut short in its header",
        ),
    ];
    for (name, body, want) in cases {
        let p = tmp.path().join(name);
        std::fs::write(&p, body).unwrap();
        let o = gait(&["view", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains(&format!("trace {}", p.display())) && err.contains(want),
            "{name}: `{want}` not in {err}"
        );
        assert!(
            !tmp.path().join(name).with_extension("html").exists(),
            "{name}: a page was written"
        );
    }
    // A trace on the steps is not of the flat floor, nor the flat floor's
    // of a slope.
    let steps = tmp.path().join("steps.csv");
    // The shipped steps start ahead of the front feet, out of one cycle's
    // reach: these start under them.
    let world = tmp.path().join("steps.toml");
    let text = std::fs::read_to_string(root().join("worlds/steps-2cm.toml")).unwrap();
    assert!(text.contains("start_m = 0.20"));
    std::fs::write(&world, text.replace("start_m = 0.20", "start_m = 0.10")).unwrap();
    let w = world.to_str().unwrap();
    let o = gait(&[
        "run",
        gait_file.to_str().unwrap(),
        "--world",
        w,
        "--trace",
        steps.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = steps.to_str().unwrap();
    assert_eq!(
        gait(&["view", s, "-o", out, "--world", w]).status.code(),
        Some(0)
    );
    for (trace, world) in [(s, "worlds/flat.toml"), (c, "worlds/slope-8-uphill.toml")] {
        let o = gait(&["view", trace, "-o", out, "--world", world]);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{trace} in {world}: {}",
            stderr(&o)
        );
        assert!(
            stderr(&o).contains("a trace of another world"),
            "{}",
            stderr(&o)
        );
    }
    // Rough ground of another seed is another world; --seed gives the walk's.
    let rough = tmp.path().join("rough.csv");
    let o = gait(&[
        "run",
        gait_file.to_str().unwrap(),
        "--world",
        "worlds/rough-1cm.toml",
        "--set",
        "seed=2",
        "--trace",
        rough.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let r = rough.to_str().unwrap();
    let world = ["--world", "worlds/rough-1cm.toml"];
    let o = gait(&[&["view", r, "-o", out][..], &world, &["--seed", "2"]].concat());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = gait(&[&["view", r, "-o", out][..], &world].concat());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--seed N for rough ground"),
        "{}",
        stderr(&o)
    );
    // A trace of the default hexapod is not the PhantomX's.
    let o = gait(&["view", c, "-o", out, "--robot", "robots/phantomx.toml"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("a trace of another robot: at t = "),
        "{}",
        stderr(&o)
    );
}

/// An output that cannot be written stops the run before the walk, and two
/// outputs of one path are refused: neither loses the other.
#[test]
fn run_checks_its_outputs_before_it_walks() {
    let tmp = tempfile::tempdir().unwrap();
    let same = tmp.path().join("same");
    let s = same.to_str().unwrap();
    let o = gait(&["run", "gaits/tripod.gait", "--trace", s, "--view", s]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--trace and --view both name"),
        "{}",
        stderr(&o)
    );
    assert!(!same.exists());
    // However the one file is named.
    std::fs::create_dir(tmp.path().join("sub")).unwrap();
    let other = tmp.path().join("sub/../same");
    let o = gait(&[
        "run",
        "gaits/tripod.gait",
        "--trace",
        s,
        "--plot",
        other.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--trace and --plot both name"),
        "{}",
        stderr(&o)
    );
    // A folder is no page.
    let dir = tmp.path().to_str().unwrap();
    let o = gait(&["run", "gaits/tripod.gait", "--view", dir, "--json"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "it walked: {}", stdout(&o));
    let o = gait(&[
        "run",
        "gaits/tripod.gait",
        "--view",
        "/nonexistent/v.html",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "it walked: {}", stdout(&o));
    assert!(stderr(&o).contains("/nonexistent/v.html"), "{}", stderr(&o));
}

/// Bug 24: a NaN or an infinity in a trace was read as a number (a time of
/// 1e999 came out as "time goes back, from inf"). `gait view` now refuses
/// one, naming the file, the line and the column, before it compares the
/// times; an airborne period's balance columns, NaN all six, are a trace's.
#[test]
fn gait_view_refuses_a_number_that_is_not_finite() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("t.csv");
    let gait_file = tmp.path().join("one.gait");
    let text = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    std::fs::write(
        &gait_file,
        text.replace("walk tripod 5 cycles", "walk tripod 1 cycle"),
    )
    .unwrap();
    let o = gait(&[
        "run",
        gait_file.to_str().unwrap(),
        "--trace",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let head: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    // The trace with line `line`'s columns `cols` set to `to`.
    let with = |line: usize, cols: &[&str], to: &str| -> String {
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut fields: Vec<String> = lines[line - 1].split(',').map(String::from).collect();
        for c in cols {
            fields[head.iter().position(|h| h == c).unwrap()] = to.to_string();
        }
        lines[line - 1] = fields.join(",");
        lines.join("\n") + "\n"
    };
    let out = tmp.path().join("page.html");
    let view = |name: &str, body: String| {
        let p = tmp.path().join(name);
        std::fs::write(&p, body).unwrap();
        let o = gait(&["view", p.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        (p, o)
    };
    let cases = [
        (
            "inf.csv",
            with(12, &["t_s"], "1e999"),
            ":12: column `t_s` is `1e999`, not a finite number: a trace holds finite numbers",
        ),
        (
            "tibia.csv",
            with(30, &["angle_4_tibia_deg"], "inf"),
            ":30: column `angle_4_tibia_deg` is `inf`, not a finite number: a trace holds \
             finite numbers",
        ),
        (
            "cog.csv",
            with(12, &["cog_y_mm"], "NaN"),
            ":12: column `cog_y_mm` is NaN: a trace holds finite numbers (NaN only from \
             centroid_x_mm to margin_mm, all six, when no foot is on the ground)",
        ),
        (
            "d_euc.csv",
            with(12, &["d_euc_mm"], "NaN"),
            ":12: column `d_euc_mm` is NaN and `centroid_x_mm` is not: the balance columns, \
             centroid_x_mm to margin_mm, are NaN all six (no foot on the ground) or none",
        ),
    ];
    for (name, body, want) in cases {
        let (p, o) = view(name, body);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert_eq!(
            stderr(&o),
            format!("error: trace {}{want}\n", p.display()),
            "{name}"
        );
        assert!(!out.exists(), "{name}: a page was written");
    }
    // What a period with no foot on the ground writes.
    let balance = [
        "centroid_x_mm",
        "centroid_y_mm",
        "dx_mm",
        "dy_mm",
        "d_euc_mm",
        "margin_mm",
    ];
    let (_, o) = view("airborne.csv", with(12, &balance, "NaN"));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Issue 22: the viewer draws the body at its pose. After `pose height 112
/// mm, roll 5 deg`, the trunk box drawn at a time is the trace's: the mean
/// of its eight corners is the trunk's position (0.002 mm, as above), and
/// the tilt of its sides is the trace's roll and pitch (0.01°: float32
/// angles and corners rounded to 0.001 mm over a box 100 mm wide).
#[test]
fn the_view_draws_the_body_at_its_pose() {
    let tmp = tempfile::tempdir().unwrap();
    let (file, csv, page) = (
        tmp.path().join("pose.gait"),
        tmp.path().join("pose.csv"),
        tmp.path().join("pose.html"),
    );
    let program = format!(
        "use \"{}\"\npose height 112 mm, roll 5 deg for 1 s\nwalk tripod 1 cycles\n",
        root().join("gaits/tripod.gait").display()
    );
    std::fs::write(&file, program).unwrap();
    let o = gait(&[
        "run",
        file.to_str().unwrap(),
        "--trace",
        csv.to_str().unwrap(),
        "--view",
        page.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows = rows(&csv);
    // Half a second into the walk that follows the pose (the trace's rows
    // are the walk's and the segments before it).
    let k = rows
        .iter()
        .position(|r| r["segment"] == "walk")
        .expect("a walk")
        + 50;
    let want = &rows[k];
    let t: f64 = want["t_s"].parse().unwrap();
    let b = body_attrs(&page, &format!("t={t}"));
    assert_eq!(b["frame"], k.to_string());
    let corners: Vec<[f64; 3]> = serde_json::from_str(&b["trunk"]).unwrap();
    assert_eq!(corners.len(), 8);
    for (a, col) in ["trunk_x_mm", "trunk_y_mm", "trunk_z_mm"]
        .iter()
        .enumerate()
    {
        let mean = corners.iter().map(|c| c[a]).sum::<f64>() / 8.0;
        let w: f64 = want[*col].parse().unwrap();
        assert!(
            (mean - w).abs() < 0.002,
            "t = {t}: {col} drawn {mean}, traced {w}"
        );
    }
    // Corners 1 and 2 are the top face's (+x, -y) and (+x, +y): the side
    // between them is the trunk's y axis, whose rise is cos(pitch) sin(roll);
    // corners 0 and 1, its x axis, falls by sin(pitch).
    let unit = |p: [f64; 3], q: [f64; 3]| {
        let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        d.map(|v| v / n)
    };
    let pitch = (-unit(corners[0], corners[1])[2]).asin();
    let roll = (unit(corners[1], corners[2])[2] / pitch.cos()).asin();
    let traced = |c: &str| want[c].parse::<f64>().unwrap();
    assert!(
        traced("roll_deg") > 4.5,
        "the trace's roll: {}",
        traced("roll_deg")
    );
    for (drawn, col) in [(roll, "roll_deg"), (pitch, "pitch_deg")] {
        let (d, w) = (drawn.to_degrees(), traced(col));
        assert!((d - w).abs() < 0.01, "t = {t}: {col} drawn {d}, traced {w}");
    }
}
