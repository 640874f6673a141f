//! Issue 10, bug 17: `walk tripod 1000000 cycles` with `--trace` aborted,
//! "memory allocation of 141600118472 bytes failed": the trace was reserved
//! whole up front (even 1,000 cycles reserved 142 MB). Now rows stream to
//! their file and the plot keeps a bounded share of them.

use crate::common::*;

/// The shipped tripod (3 s cycles, 300 control periods each): 100 cycles
/// are 300 s of walking, 30,000 periods. The physics steps at 10 ms, one
/// step a period instead of the default two: the rows and the memory they
/// would take are the same, the test takes half the time, and the tripod
/// walks at 10 ms as at 5 (docs/PHYSICS.md). (A faster tripod of 20 ms
/// transitions needed 2 ms steps not to fall, and took the test 2.5 times
/// as long.)
fn tripod(cycles: u32) -> String {
    let text = std::fs::read_to_string(root().join("gaits/tripod.gait")).unwrap();
    assert!(text.contains("walk tripod 5 cycles"));
    text.replace(
        "walk tripod 5 cycles",
        &format!("walk tripod {cycles} cycles"),
    )
}

/// Runs `CYCLES` cycles with --trace, --plot and --profile; returns the
/// peak memory --profile printed (MB) and the trace's data rows.
fn walk(dir: &std::path::Path, cycles: u32) -> (f64, usize) {
    let file = dir.join(format!("tripod{cycles}.gait"));
    std::fs::write(&file, tripod(cycles)).unwrap();
    let (trace, plot) = (dir.join("t.csv"), dir.join("p.svg"));
    let out = gait(&[
        "run",
        file.to_str().unwrap(),
        "--set",
        "settle=0s",
        "--set",
        "dt=10ms",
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
    let (long_peak, long_rows) = walk(dir.path(), 100);
    // A row per period, through the last: 3 s per cycle, 300 periods.
    assert_eq!(long_rows - short_rows, (100 - 10) * 300);
    // 27,000 rows more: the trace alone would be 10.8 MB in memory (400
    // bytes a row). The bound is the 20 MB; the growth allowed, 4
    // MB, is the plot's points (at most 8,192 rows of the whole walk) and
    // its SVG text, with room for the allocator's rounding: well under half
    // of what keeping the rows would take.
    assert!(long_peak < 20.0, "peak {long_peak} MB");
    assert!(
        long_peak < short_peak + 4.0,
        "{short_peak} MB for 10 cycles, {long_peak} MB for 100"
    );
}
