//! The session without a terminal: each test drives a [`Session`] as the
//! prompt would and checks what it printed and what it left behind.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use rustyline::completion::Completer;
use rustyline::history::DefaultHistory;

use super::editor::ReplHelper;
use super::{Session, Status};
use crate::engine::{self, RunOptions};
use crate::lang;
use crate::metrics::WalkMetrics;

/// A tripod of 4 phases of one transition each: 2 s a cycle, 10 mm/s.
const TRI: &str = "gait tri {\n  stride 20 mm\n  phase 1-5-3\n  phase 1n-5n-3n\n  phase 6-2-4\n  phase 6n-2n-4n\n}\n";

/// A file of its own settings and groups, for `:load`.
const LOADED: &str = "stride 20 mm\nclearance 30 mm\ngroup right = 1-5-3\n\
    gait lg {\n  phase right\n  phase right.n\n  phase 6-2-4\n  phase 6n-2n-4n\n}\n";

fn session(dir: &Path) -> Session {
    Session::new(dir, Arc::new(AtomicBool::new(false)))
}

/// Executes `input`; returns its status and what it printed.
fn exec(s: &mut Session, input: &str) -> (Status, String) {
    let mut out = String::new();
    let status = s.execute(input, &mut out);
    (status, out)
}

/// Executes `input` and asserts that it succeeded.
fn ok(s: &mut Session, input: &str) -> String {
    let (status, out) = exec(s, input);
    assert_eq!(status, Status::Ok, "`{input}` failed:\n{out}");
    out
}

/// A walk's metrics without the name of the file its gait came from (the
/// session's `<repl>` against the saved file's path): every number.
fn numbers(walks: &[WalkMetrics]) -> Vec<WalkMetrics> {
    walks
        .iter()
        .map(|w| WalkMetrics {
            file: String::new(),
            ..w.clone()
        })
        .collect()
}

// Issue 10, bug 2: `:set stride = 25 mm` went to the saved file's file
// level, where the gait's own `stride 20 mm` won: the file walked 8.41 mm/s
// where the session had walked 10.59.
#[test]
fn a_saved_session_walks_bit_for_bit_as_the_session_did() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("loaded.gait"), LOADED).unwrap();
    let mut s = session(dir.path());
    ok(&mut s, ":load loaded.gait");
    ok(&mut s, TRI);
    ok(&mut s, ":set stride = 25 mm");
    ok(&mut s, "kx 0.1");
    ok(&mut s, "walk tri 1 cycle; walk lg 1 cycle");
    ok(&mut s, ":save saved.gait");
    let session_walks = numbers(&s.last_report.as_ref().unwrap().walks);
    assert_eq!(session_walks.len(), 2);
    // The overrides made a difference: 25 mm a cycle of 2 s is 12.5 mm/s.
    assert_eq!(session_walks[0].nominal_velocity_mm_s, 12.5);

    let a = lang::analyze_file(
        &dir.path().join("saved.gait"),
        &lang::Options::default(),
        &crate::import::load_robot,
    )
    .unwrap();
    assert_eq!(a.errors(), 0, "{}", a.render());
    assert_eq!(a.warnings(), 0, "{}", a.render());
    let program = a.program.unwrap();
    let opts = RunOptions {
        trace: true,
        profile: false,
    };
    let report = engine::run(&program, &a.robot, opts).unwrap();
    // Exactly equal: the simulation is deterministic, so the same program
    // walks the same to the last bit.
    assert_eq!(numbers(&report.walks), session_walks);
}

// Issue 10, bug 15: `:save FILE` replaced an existing file without a word.
#[test]
fn save_refuses_an_existing_file_unless_asked_with_a_bang() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("tripod.gait");
    let tripod = std::fs::read_to_string("gaits/tripod.gait").unwrap();
    std::fs::write(&target, &tripod).unwrap();
    let mut s = session(dir.path());
    let (status, out) = exec(&mut s, ":save tripod.gait");
    assert_eq!(status, Status::Failed);
    assert_eq!(
        out,
        "error: `tripod.gait` already exists; `:save! tripod.gait` replaces it\n"
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap(), tripod);
    assert_eq!(ok(&mut s, ":save! tripod.gait"), "ok: saved tripod.gait\n");
    assert_eq!(std::fs::read_to_string(&target).unwrap(), s.saved_file());
    // Nothing but the file itself: the temporary was renamed onto it.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    let (status, out) = exec(&mut s, ":run! tri");
    assert_eq!(status, Status::Failed);
    assert!(
        out.contains("only `:save!`, `:plot!`, `:trace!` and `:view!` take a `!`"),
        "{out}"
    );
}

// Issue 10, bug 15: `:plot` and `:trace` wrote over existing files too.
#[test]
fn plot_and_trace_refuse_an_existing_file_unless_asked_with_a_bang() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    ok(&mut s, TRI);
    ok(&mut s, "walk tri 1 cycle");
    for (cmd, file, starts) in [
        ("plot", "p.svg", "<svg"),
        ("trace", "t.csv", "t"),
        ("view", "v.html", "<!DOCTYPE html>"),
    ] {
        let path = dir.path().join(file);
        std::fs::write(&path, "keep me").unwrap();
        let (status, out) = exec(&mut s, &format!(":{cmd} {file}"));
        assert_eq!(status, Status::Failed, "{out}");
        assert!(
            out.contains(&format!("`:{cmd}! {file}` replaces it")),
            "{out}"
        );
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "keep me");
        ok(&mut s, &format!(":{cmd}! {file}"));
        let written = std::fs::read_to_string(&path).unwrap();
        assert!(
            written.starts_with(starts),
            "{cmd}: {}",
            &written[..40.min(written.len())]
        );
    }
    // The trace and the view hold every period of the run, and the trace
    // names each phase's line in the session.
    let trace = std::fs::read_to_string(dir.path().join("t.csv")).unwrap();
    let rows = trace.lines().count() - 1;
    assert_eq!(rows, s.last_report.as_ref().unwrap().trace.len());
    let walking = trace.lines().find(|l| l.contains(",walk,1,1,")).unwrap();
    let at = walking.rsplit(',').next().unwrap();
    assert!(
        at.rsplit_once(':')
            .is_some_and(|(_, line)| line.parse::<u32>().is_ok()),
        "{at}"
    );
    let view = std::fs::read_to_string(dir.path().join("v.html")).unwrap();
    assert!(view.contains("\"robot\":\"hexapod\""), "the view's robot");
}

// Issue 10, bug 3: Ctrl-C during `walk g 300 cycles` printed `x300`, T =
// the planned 600 s, and the distance so far over that T.
#[test]
fn an_interrupted_walk_reports_the_time_and_cycles_walked() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    ok(&mut s, TRI);
    // 800 periods of 10 ms: the 1 s start-up, then 7 s of walking.
    s.interrupt_after(800);
    let out = ok(&mut s, "walk tri 300 cycles");
    let w = &s.last_report.as_ref().unwrap().walks[0];
    assert!(w.interrupted && !w.fell);
    assert_eq!(w.cycles, 300);
    // Within float rounding of 800 sums of 10 ms (1e-9 s is far above it
    // and far below a period).
    assert!((w.duration_s - 7.0).abs() < 1e-9, "{}", w.duration_s);
    assert!((w.cycles_walked - 3.5).abs() < 1e-9, "{}", w.cycles_walked);
    assert_eq!(w.velocity_mm_s, w.distance_mm / 1e3 / w.duration_s * 1e3);
    // It walked near its nominal 10 mm/s, not the distance over 600 s.
    assert!((w.velocity_mm_s - 10.0).abs() < 2.0, "{}", w.velocity_mm_s);
    assert!(
        out.starts_with("interrupted at t = 8.00 s; the walk so far:\n"),
        "{out}"
    );
    let row = out.lines().nth(2).unwrap();
    assert!(row.starts_with("tri x3.50 of 300 interrupted "), "{row}");
    assert!(
        row.contains(&format!(" {:.1} ", w.duration_s)),
        "T is the time walked: {row}"
    );
}

// Issue 10, bug 10: `:step` restarted from t = 0 and showed `d_euc NaN mm`,
// and so did `:show polygon`.
#[test]
fn step_goes_on_from_where_the_run_stopped_and_never_shows_nan() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    ok(&mut s, TRI);
    s.interrupt_after(250);
    ok(&mut s, "walk tri 300 cycles");
    // The state after 250 periods is that of the start of period 250.
    let line = ok(&mut s, ":step");
    assert!(line.starts_with("t = 2.500 s, walk 1 phase 4,"), "{line}");
    let line = ok(&mut s, ":step 10");
    assert!(line.starts_with("t = 2.600 s,"), "{line}");
    for _ in 0..4 {
        ok(&mut s, ":back");
    }
    let line = ok(&mut s, ":back");
    assert!(line.starts_with("t = 0.000 s, start-up,"), "{line}");
    assert!(line.contains("no support polygon yet"), "{line}");
    let polygon = ok(&mut s, ":show polygon");
    assert_eq!(
        polygon,
        "t = 0.000 s: no support polygon yet (0 feet down), so no CoG error\n"
    );
    for text in [line, polygon] {
        assert!(!text.contains("NaN"), "{text}");
    }
}

// Issue 10, bug 10: after a completed run, `:step` says the run is over
// rather than starting it again.
#[test]
fn step_after_a_completed_run_stays_at_its_end() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    ok(&mut s, TRI);
    ok(&mut s, "walk tri 1 cycle");
    let end = s.last_report.as_ref().unwrap().trace.last().unwrap().t;
    let out = ok(&mut s, ":step");
    assert!(
        out.starts_with(&format!("t = {end:.3} s, settle,")),
        "{out}"
    );
    assert!(out.contains("(end of the run)\nthe run is over"), "{out}");
}

// Issue 10, bug 10: locations like `<repl>:14:13` matched nothing typed.
#[test]
fn a_diagnostic_names_the_entry_and_its_own_line() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    ok(&mut s, TRI);
    ok(&mut s, "group front = 1-6");
    // The second gait's error: line 3 of what was typed, not of the session.
    let (status, out) = exec(&mut s, "gait two {\n  phase front\n  phase 9\n}\n");
    assert_eq!(status, Status::Failed);
    assert!(out.contains(" --> <gait two>:3:9\n"), "{out}");
    assert!(out.contains("3 |   phase 9\n"), "{out}");
    assert!(!out.contains("<repl>"), "{out}");
    // A second definition points at the first, by its entry.
    let (_, out) = exec(&mut s, "use \"x.gait\"");
    assert!(!out.contains("<repl>"), "{out}");
    std::fs::write(dir.path().join("dup.gait"), TRI).unwrap();
    let (status, out) = exec(&mut s, ":load dup.gait");
    assert_eq!(status, Status::Failed);
    assert!(out.contains("first defined at <gait tri>:1:6"), "{out}");
    // A walk's error is in the input just typed.
    let (_, out) = exec(&mut s, "walk tir 1 cycle");
    assert!(out.contains(" --> <input>:1:6\n"), "{out}");
}

// Issue 10, bug 10: `:help walk` printed the general help as if asked for.
#[test]
fn help_on_an_unknown_topic_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    let out = ok(&mut s, ":help walk");
    assert!(
        out.starts_with("`walk` is a statement of the language")
            && out.contains("walk GAIT 5 cycles [heading 45 deg, stride 20 mm]"),
        "{out}"
    );
    let out = ok(&mut s, ":help repeat");
    assert!(out.contains("repeat 4 { ... }"), "{out}");
    let out = ok(&mut s, ":help sve");
    assert!(
        out.starts_with("no command `:sve`; did you mean `:save`?\n"),
        "{out}"
    );
    assert_eq!(ok(&mut s, ":help save").lines().count(), 2);
    assert!(!ok(&mut s, ":help").contains("no command"));
}

// Issue 10, bug 10: `:show gaits` after `:load` said none.
#[test]
fn show_gaits_lists_the_loaded_files_gaits() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("loaded.gait"), LOADED).unwrap();
    let mut s = session(dir.path());
    ok(&mut s, ":load loaded.gait");
    assert_eq!(
        ok(&mut s, ":show gaits"),
        "gaits defined here: none\ngaits of loaded.gait: lg\n"
    );
}

// Issue 10, bug 10: `:set kx 0.1` was refused; only `:set kx = 0.1` worked.
#[test]
fn set_takes_a_value_with_or_without_equals() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    assert_eq!(ok(&mut s, ":set kx 0.1"), "ok: kx = 0.1\n");
    assert_eq!(ok(&mut s, ":set stride = 25 mm"), "ok: stride = 25 mm\n");
    assert_eq!(s.overrides["kx"], "0.1");
    assert_eq!(s.overrides["stride"], "25 mm");
    let (status, out) = exec(&mut s, ":set kx");
    assert_eq!(status, Status::Failed);
    assert!(out.contains("`:set` takes NAME = VALUE"), "{out}");
}

/// What Tab offers at the end of `line`.
fn completions(helper: &ReplHelper, line: &str) -> Vec<String> {
    let history = DefaultHistory::new();
    let ctx = rustyline::Context::new(&history);
    let (_, found) = helper.complete(line, line.len(), &ctx).unwrap();
    found.into_iter().map(|p| p.replacement).collect()
}

// Issue 10, bug 10: after `:reset`, Tab still offered the forgotten gaits and
// not the new ones: the editor kept the old session's names.
#[test]
fn completion_follows_the_live_session_across_reset() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("loaded.gait"), LOADED).unwrap();
    let mut s = session(dir.path());
    let helper = ReplHelper::new(s.names());
    ok(&mut s, TRI);
    ok(&mut s, ":load loaded.gait");
    assert_eq!(
        completions(&helper, "walk t"),
        ["transition", "transitions", "tri", "turn"]
    );
    assert_eq!(completions(&helper, "walk l"), ["lg"], "a loaded gait");
    ok(&mut s, ":reset");
    assert_eq!(
        completions(&helper, "walk t"),
        ["transition", "transitions", "turn"]
    );
    ok(&mut s, "gait fresh {\n  phase 1\n  phase 1n\n}");
    assert_eq!(completions(&helper, "walk fr"), ["fresh", "friction"]);
}

/// A file-level group used only by a duty-factor gait's `offsets`.
const DUTY: &str = "group right = 1-5-3\n\
    gait dt {\n  duty 1/2\n  offsets right:0 6-2-4:1/2\n}\n";

// Issue 22, item 5: the duty-factor form in the REPL: typed, completed,
// helped, and saved with the file-level group its offsets use.
#[test]
fn a_duty_factor_gait_is_typed_completed_and_saved() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("duty.gait"), DUTY).unwrap();
    let mut s = session(dir.path());
    let helper = ReplHelper::new(s.names());
    assert_eq!(completions(&helper, "du"), ["duty"]);
    assert_eq!(completions(&helper, "off"), ["off", "offsets"]);
    let out = ok(&mut s, ":help duty");
    assert!(
        out.starts_with("`duty` is a statement of the language") && out.contains("duty 1/2"),
        "{out}"
    );
    ok(&mut s, ":load duty.gait");
    // An override brings the loaded gait into the saved file, with the
    // file-level groups it uses.
    ok(&mut s, ":set kx 0.1");
    ok(&mut s, "walk dt 1 cycle");
    let walked = numbers(&s.last_report.as_ref().unwrap().walks);
    // Duty 1/2 and swings of three 0.5 s transitions: a 3 s cycle, and 30
    // mm in it (to the rounding of 30 mm / 3 s).
    let v = walked[0].nominal_velocity_mm_s;
    assert!((v - 10.0).abs() < 1e-9, "{v}");
    ok(&mut s, ":save saved.gait");
    let saved = std::fs::read_to_string(dir.path().join("saved.gait")).unwrap();
    assert!(saved.contains("    group right = 1-5-3\n"), "{saved}");
    let a = lang::analyze_file(
        &dir.path().join("saved.gait"),
        &lang::Options::default(),
        &crate::import::load_robot,
    )
    .unwrap();
    assert_eq!(a.errors(), 0, "{}", a.render());
    let opts = RunOptions {
        trace: true,
        profile: false,
    };
    let report = engine::run(&a.program.unwrap(), &a.robot, opts).unwrap();
    assert_eq!(numbers(&report.walks), walked, "walks as the session did");
}

/// The README's REPL section names every command `:help` lists, and the
/// `!` that replaces a file.
#[test]
fn the_readme_lists_every_command() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let start = readme.find("### `gait repl").unwrap();
    let section = &readme[start..start + readme[start + 4..].find("\n### ").unwrap()];
    for (name, _, _) in super::COMMANDS {
        assert!(section.contains(&format!("`{name}")), "README lacks {name}");
    }
    assert!(section.contains("`:save! FILE`"));
}

/// `:world FILE` walks the next runs in that world (the same walk on an
/// 8° slope is not the flat one), `:world flat` goes back to the floor,
/// and a bad world file is an error that names the file and field, with
/// the world unchanged.
#[test]
fn world_changes_where_the_walks_are_walked() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("slope.toml"),
        "[ground]\nkind = \"slope\"\nangle_deg = 8.0\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("bad.toml"), "[ground]\nkind = \"ice\"\n").unwrap();
    let mut s = session(dir.path());
    ok(&mut s, TRI);
    let walk = |s: &mut Session| {
        ok(s, "walk tri 1 cycle");
        s.last_report.as_ref().unwrap().walks[0].clone()
    };
    let flat = walk(&mut s);
    assert!(ok(&mut s, ":world slope.toml").contains("ok: the world is slope"));
    let sloped = walk(&mut s);
    assert_ne!(flat.mean_error_mm, sloped.mean_error_mm);
    let (status, out) = exec(&mut s, ":world bad.toml");
    assert_eq!(status, Status::Failed);
    assert!(
        out.contains("bad.toml") && out.contains("`ground.kind`"),
        "{out}"
    );
    assert!(ok(&mut s, ":world").contains("the world is slope"));
    assert!(ok(&mut s, ":save s.gait").contains("--world slope.toml"));
    // Issue 21, bug 9: the note is of the world the saved walks walked in,
    // not the one chosen after them.
    ok(&mut s, ":world flat");
    assert!(ok(&mut s, ":save t.gait").contains("--world slope.toml"));
    assert_eq!(walk(&mut s).mean_error_mm, flat.mean_error_mm);
    assert!(!ok(&mut s, ":save u.gait").contains("--world"));
}

/// Issue 21, item 2: a world that asks for a plant is walked beside one, as
/// `gait run --world` walks it: the model on the flat floor (its Table 2 is
/// the flat run's, bit for bit), the plant's rows under it, and a plant
/// that falls is a failed walk.
#[test]
fn world_with_a_plant_walks_the_plant_beside_the_model() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("p.toml"),
        "plant = true\n[ground]\nkind = \"slope\"\nangle_deg = 8.0\n",
    )
    .unwrap();
    let mut s = session(dir.path());
    ok(&mut s, TRI);
    let flat = ok(&mut s, "walk tri 1 cycle");
    assert!(ok(&mut s, ":world p.toml").contains("beside a plant"));
    let out = ok(&mut s, "walk tri 1 cycle");
    let (model, plant) = out.split_once("plant ").expect("a plant table");
    assert_eq!(model, flat, "the model walks the flat floor");
    assert!(plant.contains("\ntri "), "{out}");
    let faults: String = (1..=6)
        .map(|l| format!("[[fault]]\nleg = {l}\nkind = \"limp\"\n"))
        .collect();
    std::fs::write(
        dir.path().join("limp.toml"),
        format!("plant = true\n{faults}"),
    )
    .unwrap();
    ok(&mut s, ":world limp.toml");
    let (status, out) = exec(&mut s, "walk tri 1 cycle");
    assert_eq!(status, Status::Failed);
    assert!(out.contains("error: the plant fell at t = "), "{out}");
}

/// Issue 21, bug 9: `:step` and `:back` go on in the world the last walk
/// walked, not the one `:world` chose after it.
#[test]
fn stepping_replays_the_last_walk_in_its_own_world() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("slope.toml"),
        "[ground]\nkind = \"slope\"\nangle_deg = 8.0\n",
    )
    .unwrap();
    let stepped = |change_world: bool| {
        let mut s = session(dir.path());
        ok(&mut s, TRI);
        ok(&mut s, "walk tri 1 cycle");
        if change_world {
            ok(&mut s, ":world slope.toml");
        }
        ok(&mut s, ":back") + &ok(&mut s, ":back")
    };
    assert_eq!(stepped(true), stepped(false));
}

/// Issue 21, bug 8: Ctrl-C stops a long `:step` where it is, and the REPL
/// says so (a million periods would take minutes).
#[test]
fn ctrl_c_stops_a_long_step() {
    let dir = tempfile::tempdir().unwrap();
    let flag = Arc::new(AtomicBool::new(false));
    let mut s = Session::new(dir.path(), Arc::clone(&flag));
    ok(&mut s, TRI);
    // The walk itself stops after 5 s, as at Ctrl-C; `:step` goes on.
    s.interrupt_after(500);
    ok(&mut s, "walk tri 100000 cycles");
    let press = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_millis(300));
        flag.store(true, std::sync::atomic::Ordering::SeqCst);
    });
    let start = std::time::Instant::now();
    let out = ok(&mut s, ":step 1000000");
    press.join().unwrap();
    assert!(out.starts_with("interrupted: stopped here\n"), "{out}");
    assert!(start.elapsed() < std::time::Duration::from_secs(60));
}

/// Issue 21, bug 11: `:load` of a folder or a device says what it is.
#[test]
fn load_says_why_a_path_is_not_a_gait_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let mut s = session(dir.path());
    let (status, out) = exec(&mut s, ":load sub");
    assert_eq!(status, Status::Failed);
    assert!(
        out.contains("cannot read `sub`: it is a folder, not a gait file"),
        "{out}"
    );
    let (status, out) = exec(&mut s, ":load /dev/zero");
    assert_eq!(status, Status::Failed);
    assert!(
        out.contains("it is not a regular file (a device or a pipe)"),
        "{out}"
    );
    let (_, out) = exec(&mut s, ":load nothing.gait");
    assert!(out.contains("no such file"), "{out}");
}

/// The states of `walk tri 10 cycles` run straight through, one a period.
fn straight_trace(dir: &Path) -> Vec<engine::TraceRow> {
    let mut s = session(dir);
    ok(&mut s, TRI);
    ok(&mut s, "walk tri 10 cycles");
    let report = s.last_report.take().unwrap();
    assert_eq!(report.trace_dropped, 0);
    report.trace
}

/// The state the paused simulation shows, and the periods it shows.
fn shown(s: &Session) -> (String, u64) {
    let st = s.stepper.as_ref().unwrap();
    (format!("{:?}", st.row().unwrap()), st.periods())
}

/// Issue 21, bug 8: `:back` replayed the walk from the start, so its cost
/// grew with the walk. Within the last `history` periods it now simulates
/// nothing (not even just after the walk), beyond them it replays, and
/// every state it shows is the straight run's, to the last bit.
#[test]
fn back_shows_the_straight_runs_states_and_replays_only_beyond_its_history() {
    let dir = tempfile::tempdir().unwrap();
    let straight = straight_trace(dir.path());
    let same = |s: &Session| {
        let (row, n) = shown(s);
        assert_eq!(row, format!("{:?}", straight[n as usize - 1]), "after {n}");
        n
    };
    let mut s = session(dir.path());
    s.history = 300;
    ok(&mut s, TRI);
    s.interrupt_after(900);
    ok(&mut s, "walk tri 10 cycles");
    // Back from where Ctrl-C stopped the walk: from its trace, no replay.
    let line = ok(&mut s, ":back");
    let mut at = same(&s);
    assert!(at < 900, "{at}");
    assert_eq!(s.stepper.as_ref().unwrap().simulated, 0, "{line}");
    // Past the walk's end: the simulation replays to 900, then goes on.
    ok(&mut s, ":step 400");
    assert_eq!(same(&s), at + 400);
    at += 400;
    let end = s.stepper.as_ref().unwrap().end();
    let simulated = s.stepper.as_ref().unwrap().simulated;
    assert!(simulated >= 900, "{simulated}");
    // Back phase by phase: the cursor moves within the last 300 periods
    // without simulating one.
    let mut backs = 0;
    loop {
        ok(&mut s, ":back");
        let n = same(&s);
        assert!(n < at, "{n} after {at}");
        at = n;
        if s.stepper.as_ref().unwrap().simulated > simulated {
            break;
        }
        backs += 1;
    }
    assert!(backs >= 3, "only {backs} backs before a replay");
    // Replayed from the start for a state before the 300 kept.
    assert!(at - 1 < end - 300, "{at} of {end}");
    // The replay refilled the history: back once more and forward again,
    // by `:phase` and `:step`, without simulating a period.
    let simulated = s.stepper.as_ref().unwrap().simulated;
    ok(&mut s, ":back");
    let back = same(&s);
    assert!(back < at, "{back}");
    ok(&mut s, ":phase");
    assert_eq!(same(&s), at, "`:phase` returns to where `:back` left");
    ok(&mut s, ":step 1");
    assert_eq!(same(&s), at + 1);
    assert_eq!(s.stepper.as_ref().unwrap().simulated, simulated + 1);
    ok(&mut s, ":back");
    ok(&mut s, ":step 5");
    assert_eq!(same(&s), at + 5);
    // And back to the start-up: the first state of the run.
    for _ in 0..40 {
        ok(&mut s, ":back");
    }
    assert_eq!(same(&s), 1);
}

/// Issue 21, bug 8: the history is bounded: after many periods the
/// stepper keeps `history` states, not one a period.
#[test]
fn the_steppers_history_is_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    s.history = 50;
    ok(&mut s, TRI);
    s.interrupt_after(100);
    ok(&mut s, "walk tri 100 cycles");
    ok(&mut s, ":step 400");
    let st = s.stepper.as_ref().unwrap();
    assert_eq!(st.periods(), 500);
    // 50 states, and the phase starts among them and the two before
    // (one every 50 periods here: ten in 500 periods).
    let (rows, phases) = st.kept();
    assert_eq!(rows, 50);
    assert!(phases <= 3, "{phases}");
    // `:help back` and the README give the bound in force.
    let bound = super::step::HISTORY.to_string();
    let back = super::COMMANDS.iter().find(|c| c.0 == ":back").unwrap();
    assert!(back.2.contains(&bound), "{}", back.2);
    let readme = std::fs::read_to_string("README.md").unwrap();
    assert!(readme.contains(&format!("within the last {bound} periods")));
}

// Issue 22: a line with only a pose (or a stand) printed Table 2's header
// over no row.
#[test]
fn a_pose_alone_says_how_long_it_stood_and_prints_no_empty_table() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session(dir.path());
    let out = ok(&mut s, "pose height 110 mm for 1 s");
    assert!(!out.contains("mean mm"), "{out}");
    // The 1 s start-up, then the pose's 1 s.
    assert_eq!(out, "stood to t = 2.00 s (no walk, so no Table 2 row)\n");
}
