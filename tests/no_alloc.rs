//! After start-up, the engine's tick allocates nothing: dhat's heap
//! statistics see no new allocation in 1,000 control periods of the tripod
//! walk, with the trace streaming as CSV (as `--trace` does, to a sink that
//! discards it here). (ODE's own memory comes from C's malloc and its
//! step arena, which it reuses between steps; this counts Rust's heap.)
//! The only test in this binary, so nothing else allocates meanwhile.
use gaitscript::engine::{Engine, RunOptions};
use gaitscript::lang::{analyze_file, Options};

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

#[test]
fn a_thousand_control_periods_allocate_nothing() {
    let _profiler = dhat::Profiler::builder().testing().build();
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("gaits/tripod.gait");
    let a = analyze_file(&file, &Options::default(), &gaitscript::import::load_robot).unwrap();
    let program = a.program.unwrap();
    let mut engine = Engine::new(
        &program,
        &a.robot,
        RunOptions {
            trace: false,
            profile: false,
        },
    )
    .unwrap();
    let csv = gaitscript::report::trace::Csv::new(std::io::sink());
    engine.set_trace_sink(Box::new(csv));
    // Start-up (1 s) and the first half second of the walk: buffers warm.
    for _ in 0..150 {
        engine.period();
    }
    let before = dhat::HeapStats::get().total_blocks;
    for _ in 0..1000 {
        engine.period();
    }
    let after = dhat::HeapStats::get().total_blocks;
    assert!(
        !engine.finished(),
        "still walking: the periods measured were walk periods"
    );
    assert_eq!(after - before, 0, "allocations in 1,000 control periods");
    // The statistics do count: a Vec is one block.
    let v = vec![1u8; 10];
    assert_eq!(dhat::HeapStats::get().total_blocks - after, 1);
    drop(v);
}
