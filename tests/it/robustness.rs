//! The checker never panics, whatever the input, and big or odd inputs
//! neither overflow the stack nor take long.
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use gaitscript::lang::{analyze_text, Options};
use proptest::prelude::*;

/// An empty directory, so `use` in random input finds nothing to read.
fn empty_dir() -> PathBuf {
    let d = std::env::temp_dir().join("gaitscript-robustness-empty");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the whole front end and checks its invariants.
fn check_never_panics(text: &str, dir: &Path) {
    match analyze_text(
        "fuzz.gait",
        text,
        dir,
        &Options::default(),
        &gaitscript::import::load_robot,
    ) {
        Ok(a) => {
            // A program exists exactly when there is no error, and every
            // diagnostic renders.
            assert_eq!(a.program.is_some(), a.errors() == 0);
            let _ = a.render();
            if let Some(p) = &a.program {
                let _ = p.to_string();
            }
        }
        // A `robot "..."` setting naming a file that is not there.
        Err(e) => assert!(e.to_string().contains("robot file"), "{e}"),
    }
}

const TOKENS: &[&str] = &[
    "gait",
    "phase",
    "recovery",
    "group",
    "walk",
    "stand",
    "repeat",
    "heading",
    ",",
    "use",
    "for",
    "{",
    "}",
    "\n",
    ";",
    " ",
    "-",
    "=",
    "1",
    "5",
    "3n",
    "7",
    "0",
    "-1",
    "1e9",
    "1e999",
    ".5",
    "mm",
    "deg",
    "s",
    "ms",
    "transitions",
    "cycles",
    "a",
    "a.n",
    "tripod",
    "stride",
    "kx",
    "balance",
    "off",
    "on",
    "robot",
    "\"x\"",
    "\"",
    "#",
    "\t",
    "é",
    "歩",
    "\r\n",
    "1-5-3",
    "1n-5n-3n",
    "6-2-4",
    "6n-2n-4n",
    "turn",
    "heading",
    "settle",
    "dt",
    "control_period",
    "duty",
    "offsets",
    ":",
    "/",
    "1/2",
    "5/6",
    "1/0",
    "0.1234567",
    "1-5-3:0",
    "6-2-4:1/2",
    "a:1/3",
];

const SHIPPED: &[&str] = &[
    include_str!("../../gaits/tripod.gait"),
    include_str!("../../gaits/quadruped.gait"),
    include_str!("../../gaits/pentapod.gait"),
    include_str!("../../gaits/standard-tripod.gait"),
    include_str!("../../gaits/ripple.gait"),
    include_str!("../../gaits/turn.gait"),
    include_str!("../../tests/data/duty/wave.gait"),
    include_str!("../../tests/data/duty/ripple.gait"),
];

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Insert(usize, usize),
    Replace(usize, char),
}

fn mutate(src: &str, muts: &[Mutation]) -> String {
    let mut s: Vec<char> = src.chars().collect();
    for m in muts {
        let n = s.len().max(1);
        match *m {
            Mutation::Delete(at, len) => {
                let at = at % n;
                let end = (at + len).min(s.len());
                s.drain(at.min(s.len())..end);
            }
            Mutation::Insert(at, tok) => {
                let at = (at % n).min(s.len());
                let t: Vec<char> = TOKENS[tok % TOKENS.len()].chars().collect();
                s.splice(at..at, t);
            }
            Mutation::Replace(at, c) => {
                if !s.is_empty() {
                    let at = at % s.len();
                    s[at] = c;
                }
            }
        }
    }
    s.into_iter().collect()
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 0usize..20).prop_map(|(a, l)| Mutation::Delete(a, l)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, t)| Mutation::Insert(a, t)),
        (any::<usize>(), any::<char>()).prop_map(|(a, c)| Mutation::Replace(a, c)),
    ]
}

fn input() -> impl Strategy<Value = String> {
    prop_oneof![
        // Token soup: mostly the language's own words, in any order.
        prop::collection::vec(0..TOKENS.len(), 0..60).prop_map(|v| v
            .into_iter()
            .map(|i| TOKENS[i])
            .collect::<Vec<_>>()
            .join(" ")),
        // A shipped gait with a few mutations: near-valid programs.
        (0..SHIPPED.len(), prop::collection::vec(mutation(), 1..6))
            .prop_map(|(g, m)| mutate(SHIPPED[g], &m)),
        // Arbitrary text.
        ".{0,200}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, failure_persistence: None, ..ProptestConfig::default() })]
    #[test]
    fn the_checker_never_panics(text in input()) {
        check_never_panics(&text, &empty_dir());
    }
}

/// A guard against blow-ups, not a measurement (benches/lang.rs is one;
/// `gait check` of this megabyte takes 0.2 s in release). In
/// this debug build the megabyte of phases takes about 0.5 s alone and
/// went to 1.16 s with the other tests on both cores; anything quadratic in
/// a megabyte would take minutes. So 4 s: four times the loaded time.
fn quick(label: &str, text: &str) {
    let t = Instant::now();
    check_never_panics(text, &empty_dir());
    let took = t.elapsed();
    assert!(took < Duration::from_secs(4), "{label}: {took:?}");
}

#[test]
fn deep_nesting_does_not_overflow_the_stack() {
    quick("braces", &"{".repeat(100_000));
    quick("gait blocks", &"gait a {\n".repeat(100_000));
    quick("closing", &"}".repeat(100_000));
}

#[test]
fn a_one_megabyte_file() {
    let mut text = String::from("gait big {\n    transition 1 ms\n");
    while text.len() < 1_000_000 {
        text.push_str("    phase 1-5-3\n    phase 1n-5n-3n\n    phase 6-2-4\n    phase 6n-2n-4n\n");
    }
    text.push_str("}\nwalk big 1 cycle\n");
    quick("1 MB of phases", &text);
    // And a megabyte of junk.
    quick("1 MB junk", &"x= ".repeat(350_000));
}

#[test]
fn a_line_of_100000_characters() {
    let legs = (0..50_001)
        .map(|i| ((i % 6) + 1).to_string())
        .collect::<Vec<_>>()
        .join("-");
    let text = format!("gait g {{\n    phase {legs}\n}}\n");
    assert!(text.len() > 100_000);
    quick("long leg list", &text);
    quick("long comment", &format!("# {}\n", "c".repeat(100_000)));
    quick(
        "long number",
        &format!("stride {} mm\n", "9".repeat(100_000)),
    );
}
