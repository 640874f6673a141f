//! Issue 21, bugs 1–3: one rule for every command's outputs. An output that
//! names an input (however the path is written) or another output is
//! refused with exit 2 before any work, and the input is left as it was;
//! an output that is a folder, or in a folder that does not exist, is
//! refused before any work too.

use std::path::Path;

use crate::common::*;

/// Copies a file into the scratch folder and returns its path.
fn copy(dir: &Path, from: &Path, name: &str) -> String {
    let to = dir.join(name);
    std::fs::copy(from, &to).unwrap();
    to.to_str().unwrap().to_string()
}

fn refused_keeping(args: &[&str], says: &str, kept: &[&str]) {
    let before: Vec<Vec<u8>> = kept.iter().map(|f| std::fs::read(f).unwrap()).collect();
    let out = gait(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(says), "{args:?}: {err}");
    assert!(stdout(&out).is_empty(), "{args:?}: nothing ran");
    for (f, b) in kept.iter().zip(before) {
        assert_eq!(std::fs::read(f).unwrap(), b, "{args:?} changed {f}");
    }
}

#[test]
fn an_output_that_is_an_input_is_refused_and_the_input_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let g = copy(dir, &root().join("gaits/tripod.gait"), "tripod.gait");
    let w = copy(
        dir,
        &root().join("worlds/slope-8-uphill.toml"),
        "slope.toml",
    );
    let r = copy(dir, &root().join("robots/hexapod.toml"), "hexapod.toml");
    let u = copy(dir, &real("pexod/pexod.urdf"), "pexod.urdf");
    // The same file written another way: through a subfolder and back.
    std::fs::create_dir(dir.join("sub")).unwrap();
    let g_other = dir.join("sub/../tripod.gait");
    let g_other = g_other.to_str().unwrap();
    let input = "an input: writing it would destroy it";
    refused_keeping(&["run", &g, "--trace", g_other], input, &[&g]);
    refused_keeping(&["run", &g, "--plot", &g], input, &[&g]);
    refused_keeping(&["run", &g, "--world", &w, "--view", &w], input, &[&w]);
    refused_keeping(&["run", &g, "--robot", &r, "--trace", &r], input, &[&r]);
    refused_keeping(&["robot", "import", &u, "-o", &u], input, &[&u]);
    refused_keeping(&["robot", "show", &r, "--svg", &r], input, &[&r]);
    refused_keeping(&["compare", &g, "--write-baseline", &g], input, &[&g]);
    let opt = [
        "optimize",
        &g,
        "--param",
        "kx=0..0.15",
        "--minimize",
        "mean_error_mm",
    ];
    refused_keeping(&[&opt[..], &["--plot", &g]].concat(), input, &[&g]);
    refused_keeping(
        &[&opt[..], &["--world", &w, "--write", &w]].concat(),
        input,
        &[&w],
    );
    refused_keeping(
        &[
            "emulate",
            "--link",
            dir.join("bus").to_str().unwrap(),
            "--world",
            &w,
            "--stats",
            &w,
        ],
        input,
        &[&w],
    );
    // A sweep's JSON lines given to compare, and written over by it.
    let s = dir.join("s.jsonl");
    let sweep = gait(&["sweep", &g, "--vary", "kx=0.05", "--json"]);
    std::fs::write(&s, stdout(&sweep)).unwrap();
    let s = s.to_str().unwrap();
    refused_keeping(&["compare", s, "--write-baseline", s], input, &[s]);
}

#[test]
fn two_outputs_of_one_file_and_outputs_nowhere_are_refused_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let g = copy(dir, &root().join("gaits/tripod.gait"), "tripod.gait");
    let a = dir.join("a").to_str().unwrap().to_string();
    let opt = [
        "optimize",
        &g,
        "--param",
        "kx=0..0.15",
        "--minimize",
        "mean_error_mm",
    ];
    let both = "both name";
    refused_keeping(
        &[&opt[..], &["--log", &a, "--write", &a]].concat(),
        both,
        &[],
    );
    refused_keeping(
        &[&opt[..], &["--log", &a, "--plot", &a]].concat(),
        both,
        &[],
    );
    refused_keeping(
        &[&opt[..], &["--plot", &a, "--write", &a]].concat(),
        both,
        &[],
    );
    refused_keeping(&["run", &g, "--trace", &a, "--view", &a], both, &[]);
    assert!(!Path::new(&a).exists());
    // A folder as an output, or a folder that is not there: before any run.
    let d = dir.to_str().unwrap();
    refused_keeping(
        &[&opt[..], &["--plot", d]].concat(),
        "is a folder, not a file",
        &[],
    );
    refused_keeping(
        &[&opt[..], &["--write", "/nonexistent/best.gait"]].concat(),
        "the folder /nonexistent does not exist",
        &[],
    );
    refused_keeping(
        &[
            "emulate",
            "--link",
            dir.join("bus").to_str().unwrap(),
            "--stats",
            d,
        ],
        "--stats",
        &[],
    );
    refused_keeping(&["run", &g, "--plot", d], "is a folder, not a file", &[]);
    let names: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(names.len(), 1, "no file left behind: {names:?}");
}
