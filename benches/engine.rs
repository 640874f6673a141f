//! The engine's cost. `control_tick`: one control period's steps 1–9 on
//! their own (contacts, CoG, balance, schedule, FK, IK for 18 joints), no
//! physics; the target is under 5 µs. `tripod_walk`: the whole pipeline for
//! gaits/tripod.gait (build, stand-up, 15 s walk, 1.5 s settle: 17.5 s
//! simulated) on one core; throughput is in simulated milliseconds per
//! second, so "Kelem/s" reads directly as the real-time factor.
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gaitscript::engine::{self, Engine, RunOptions};
use gaitscript::lang::{analyze_file, Options};
use gaitscript::robot::Robot;

fn tripod() -> (gaitscript::lang::Program, Robot) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("gaits/tripod.gait");
    let a = analyze_file(&file, &Options::default(), &gaitscript::import::load_robot).unwrap();
    (a.program.unwrap(), a.robot)
}

fn control_tick(c: &mut Criterion) {
    let (program, robot) = tripod();
    let mut engine = Engine::new(&program, &robot, RunOptions::default()).unwrap();
    // Into the walk, mid-swing of the first tripod.
    for _ in 0..160 {
        engine.period();
    }
    c.bench_function("engine/control_tick", |b| b.iter(|| engine.control_only()));
}

fn tripod_walk(c: &mut Criterion) {
    let (program, robot) = tripod();
    let simulated_ms = {
        let r = engine::run(&program, &robot, RunOptions::default()).unwrap();
        (r.sim_time * 1e3).round() as u64
    };
    let mut g = c.benchmark_group("engine");
    g.sample_size(10);
    g.throughput(Throughput::Elements(simulated_ms));
    g.bench_function("tripod_walk_realtime_factor", |b| {
        b.iter(|| engine::run(&program, &robot, RunOptions::default()).unwrap())
    });
    g.finish();
}

criterion_group!(benches, control_tick, tripod_walk);
criterion_main!(benches);
