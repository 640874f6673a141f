//! The front end on its own: parse + check + compile (+ the geometry checks)
//! of the shipped gaits, and of generated gaits of 1,000 and 10,000 phases,
//! to show the time is linear in the size of the file.
use std::path::Path;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use gaitscript::lang::{analyze_text, Options};

/// One gait of `phases` phases (a tripod pattern, 1 ms each), walked once.
pub fn generated(phases: usize) -> String {
    let mut s = String::from("gait big {\n    transition 1 ms\n");
    let pattern = [
        "phase 1-5-3",
        "phase 1n-5n-3n",
        "phase 6-2-4",
        "phase 6n-2n-4n",
    ];
    for i in 0..phases {
        s.push_str("    ");
        s.push_str(pattern[i % 4]);
        s.push('\n');
    }
    s.push_str("}\nwalk big 1 cycle\n");
    s
}

fn shipped(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut g = c.benchmark_group("lang/shipped");
    for name in ["tripod", "quadruped", "pentapod", "wave", "turn"] {
        let text = std::fs::read_to_string(root.join(format!("gaits/{name}.gait"))).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| {
                let a = analyze_text(
                    "bench.gait",
                    &text,
                    root,
                    &Options::default(),
                    &gaitscript::import::load_robot,
                )
                .unwrap();
                assert!(a.program.is_some());
            })
        });
    }
    g.finish();
}

fn scaling(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut g = c.benchmark_group("lang/phases");
    g.sample_size(20);
    for n in [1_000usize, 10_000] {
        let text = generated(n);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
            b.iter(|| {
                let a = analyze_text(
                    "bench.gait",
                    text,
                    root,
                    &Options::default(),
                    &gaitscript::import::load_robot,
                )
                .unwrap();
                assert!(a.program.is_some(), "{}", a.render());
            })
        });
    }
    g.finish();
}

criterion_group!(benches, shipped, scaling);
criterion_main!(benches);
