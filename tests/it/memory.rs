//! Issue 10, bug 17: `walk tripod 1000000 cycles` with `--trace` aborted,
//! "memory allocation of 141600118472 bytes failed": the trace was reserved
//! whole up front (even 1,000 cycles reserved 142 MB). Now rows stream to
//! their file and the plot keeps a bounded share of them.

use crate::common::*;

/// A tripod of 20 ms transitions and 2 mm strides: 2,500 cycles are 300 s
/// of walking, 30,000 control periods, at dt = 2 ms (at 5 ms this fast a
/// tripod falls after 146 s). (At 10 ms
/// transitions, faster than the AX-12's torque-speed line lets the legs
/// follow, the feet land off their plan, the footholds follow where they
/// landed, and the robot falls after 84 s.)
const FAST: &str = "gait fast {
    transition 20 ms
    stride     2 mm
    clearance  5 mm
    phase 1-5-3    for 2 transitions
    phase 1n-5n-3n
    phase 6-2-4    for 2 transitions
    phase 6n-2n-4n
}
walk fast CYCLES cycles
";

/// Runs `CYCLES` cycles with --trace, --plot and --profile; returns the
/// peak memory --profile printed (MB) and the trace's data rows.
fn walk(dir: &std::path::Path, cycles: u32) -> (f64, usize) {
    let file = dir.join(format!("fast{cycles}.gait"));
    std::fs::write(&file, FAST.replace("CYCLES", &cycles.to_string())).unwrap();
    let (trace, plot) = (dir.join("t.csv"), dir.join("p.svg"));
    let out = gait(&[
        "run",
        file.to_str().unwrap(),
        "--set",
        "dt=2ms",
        "--set",
        "settle=0s",
        "--trace",
        trace.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
        "--profile",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let err = stderr(&out);
    let peak: f64 = err
        .lines()
        .find_map(|l| l.trim().strip_prefix("peak memory "))
        .and_then(|l| l.strip_suffix(" MB"))
        .unwrap_or_else(|| panic!("no peak memory in {err}"))
        .parse()
        .unwrap();
    let rows = std::fs::read_to_string(&trace).unwrap().lines().count() - 1;
    assert!(std::fs::metadata(&plot).unwrap().len() > 0);
    (peak, rows)
}

#[test]
fn a_walk_of_thirty_thousand_periods_streams_its_trace_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let (short_peak, short_rows) = walk(dir.path(), 10);
    let (long_peak, long_rows) = walk(dir.path(), 2_500);
    // A row per period, through the last: 0.12 s per cycle, 12 periods.
    assert_eq!(long_rows - short_rows, (2_500 - 10) * 12);
    // 250 times the walk: the trace alone would be 12 MB in memory (400
    // bytes a row). The bound is the 20 MB; the growth allowed, 4
    // MB, is the plot's points (at most 8,192 rows of the whole walk) and
    // its SVG text, with room for the allocator's rounding: a third of
    // what keeping the rows would take.
    assert!(long_peak < 20.0, "peak {long_peak} MB");
    assert!(
        long_peak < short_peak + 4.0,
        "{short_peak} MB for 10 cycles, {long_peak} MB for 2,500"
    );
}
