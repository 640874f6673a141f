//! Issue 22, item 5: the duty-factor form (`duty`, `offsets`) compiles to the
//! same phases as the hand-written form. The shipped tripod, wave and ripple,
//! rewritten in it (tests/data/duty/), give the same phase table and walk the
//! same Table 2, bit for bit: the expansion is exact, so nothing needs a
//! tolerance.

use crate::common::*;

use gaitscript::lang::{analyze_file, Options, Program};

/// (hand-written, duty-factor form, phases per cycle). The last is
/// OpenSHC's ripple, whose leg 5 swings across the cycle's end.
const PAIRS: [(&str, &str, usize); 4] = [
    ("gaits/tripod.gait", "tests/data/duty/tripod.gait", 4),
    ("gaits/wave.gait", "tests/data/duty/wave.gait", 12),
    ("gaits/ripple.gait", "tests/data/duty/ripple.gait", 6),
    (
        "tests/data/duty/ripple-across-hand.gait",
        "tests/data/duty/ripple-across.gait",
        12,
    ),
];

fn program(file: &str) -> Program {
    let a = analyze_file(
        &root().join(file),
        &Options::default(),
        &gaitscript::import::load_robot,
    )
    .unwrap();
    assert_eq!(a.diagnostics, vec![], "{}", a.render());
    a.program.expect("no errors, so a program")
}

/// `gait check --phases`'s table without what must differ: the file's name
/// and each phase's source line (the duty form's phases come from its
/// `offsets` line).
fn table(p: &Program, file: &str) -> String {
    let text = p
        .to_string()
        .replace(&root().join(file).display().to_string(), "FILE");
    text.lines()
        .map(|l| {
            let is_phase = l
                .split_whitespace()
                .next()
                .is_some_and(|w| w.parse::<usize>().is_ok());
            match l.trim_end().rsplit_once(' ') {
                Some((row, _line)) if is_phase => row.trim_end().to_string(),
                _ => l.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_duty_form_compiles_to_the_hand_written_phase_tables() {
    for (hand, duty, phases) in PAIRS {
        let (h, d) = (program(hand), program(duty));
        let (th, td) = (table(&h, hand), table(&d, duty));
        assert_eq!(th, td, "{duty} against {hand}");
        let (wh, wd) = (h.walks().next().unwrap(), d.walks().next().unwrap());
        assert_eq!(wd.phases.len(), phases, "{duty}");
        // Beyond the table's three decimals: every boundary to the bit.
        for (ph, pd) in wh.phases.iter().zip(&wd.phases) {
            assert_eq!(ph.start.to_bits(), pd.start.to_bits(), "{duty}");
            assert_eq!(ph.end.to_bits(), pd.end.to_bits(), "{duty}");
            assert_eq!((ph.kind, ph.legs), (pd.kind, pd.legs), "{duty}");
        }
        // The duty form's phases point at its `offsets` line.
        let offsets_line = std::fs::read_to_string(root().join(duty))
            .unwrap()
            .lines()
            .position(|l| l.trim_start().starts_with("offsets"))
            .unwrap()
            + 1;
        assert!(wd.phases.iter().all(|p| p.line == offsets_line), "{duty}");
    }
}

/// `gait run FILE --json`, every walk's `file` taken out.
fn metrics(file: &str) -> serde_json::Value {
    let out = gait(&["run", file, "--json"]);
    assert_eq!(out.status.code(), Some(0), "{file}: {}", stderr(&out));
    let mut v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let walks = v["walks"].as_array_mut().unwrap();
    assert_eq!(walks.len(), 1, "{file}");
    for w in walks {
        assert!(w["distance_mm"].as_f64().unwrap() > 50.0, "{file} walks");
        w.as_object_mut().unwrap().remove("file");
    }
    v
}

#[test]
fn the_duty_form_walks_the_same_table_2_bit_for_bit() {
    for (hand, duty, _) in PAIRS {
        // serde_json compares the numbers as f64s, read back exactly.
        assert_eq!(metrics(hand), metrics(duty), "{duty} against {hand}");
    }
}

// Swings that overlap: a leg lifted while another is still in the air
// makes that one `carry`; offsets between whole transitions make phases of
// half a transition; the cycle's rest after the last landing is a phase of
// all feet down.
#[test]
fn overlapping_swings_carry_and_the_cycle_ends_standing() {
    let src =
        "gait g {\n  duty 3/4\n  offsets 1:0 4:1/8 2:2/8 5:3/8 3:4/8 6:5/8\n}\nwalk g 1 cycle\n";
    let a = gaitscript::lang::analyze_text(
        "overlap.gait",
        src,
        &root(),
        &Options::default(),
        &gaitscript::import::load_robot,
    )
    .unwrap();
    assert_eq!(a.errors(), 0, "{}", a.render());
    let program = a.program.unwrap();
    let w = program.walks().next().unwrap();
    // A 12-transition (6 s) cycle, 3 / (1 - 3/4); a leg lifts every 1.5
    // transitions (1/8 of the cycle) and is in the air for 3.
    let rows: Vec<String> = w
        .phases
        .iter()
        .map(|p| {
            let legs: Vec<&str> = p.legs.iter().map(|l| l.name()).collect();
            format!("{} {} {}", p.start, p.end, legs.join(" "))
        })
        .collect();
    assert_eq!(
        rows,
        [
            "0 0.75 lift stance stance stance stance stance",
            "0.75 1 carry stance stance lift stance stance",
            "1 1.5 place stance stance carry stance stance",
            "1.5 1.75 stance lift stance carry stance stance",
            "1.75 2.25 stance carry stance place stance stance",
            "2.25 2.5 stance carry stance stance lift stance",
            "2.5 3 stance place stance stance carry stance",
            "3 3.25 stance stance lift stance carry stance",
            "3.25 3.75 stance stance carry stance place stance",
            "3.75 4 stance stance carry stance stance lift",
            "4 4.5 stance stance place stance stance carry",
            "4.5 4.75 stance stance stance stance stance carry",
            "4.75 5.25 stance stance stance stance stance place",
            "5.25 6 stance stance stance stance stance stance",
        ]
    );
}

/// An offset whose swing crosses the cycle's end is expanded across it: its
/// `n` early in the cycle, the leg carried from the cycle's start until then;
/// the table says so, and how long the walk goes on for it to land.
#[test]
fn a_swing_across_the_cycles_end_is_carried_in_the_phase_table() {
    let file = "tests/data/duty/ripple-across.gait";
    let p = program(file);
    let w = p.walks().next().unwrap();
    assert_eq!(w.carried(), [None, None, None, None, Some((10, 1)), None]);
    // Its place phase ends 3/2 transitions of 0.5 s into the next cycle.
    assert_eq!(w.tail(), 0.75);
    let t = table(&p, file);
    let leg5: Vec<&str> = t
        .lines()
        .filter(|l| l.starts_with("  ") && l.trim_start().starts_with(char::is_numeric))
        .map(|l| l.split_whitespace().nth(7).unwrap())
        .collect();
    assert_eq!(leg5[..3], ["carried", "place", "stance"], "{t}");
    assert_eq!(leg5[10..], ["lift", "carry"], "{t}");
    assert!(
        t.contains(
            "  leg 5 swings across the cycle's end: lifted in phase 11, put down in phase 2 of \
             the next cycle (down in the first cycle until the lift; the walk ends 0.750 s after \
             its last cycle, as it lands)\n"
        ),
        "{t}"
    );
}

/// A phase of the duty form is the offset that lifts in it: the 6-2-4
/// lift (with the 1-5-3 landing at the same time) is at line 4, where its
/// offset is written, not at the landing's line 3.
#[test]
fn a_phase_is_placed_at_the_offset_that_lifts_in_it() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("d.gait");
    std::fs::write(
        &file,
        "gait g {\n    duty 1/2\n    offsets 1-5-3:0\n    offsets 6-2-4:1/2\n}\nwalk g 1 cycle stride 500 mm\n",
    )
    .unwrap();
    let out = gait(&["check", file.to_str().unwrap()]);
    let err = stderr(&out);
    // The phase that stands on 1, 3, 5 is the one where 6-2-4 lift.
    let block = err
        .split("\n\n")
        .find(|b| b.contains("support polygon") && b.contains("feet down: 1, 3, 5"))
        .unwrap_or_else(|| panic!("no polygon error on feet 1, 3, 5 in {err}"));
    assert!(block.contains("d.gait:4:"), "{block}");
}
