//! ODE steps per second for the standing hexapod: the 18 servos, collision,
//! the step and the emptied contact group, as in the plain C loop of
//! ../shared/peers/ode_bench.c. Two settings: the peers' (QuickStep 20, dt
//! 1 ms), so the two figures compare the wrapper's cost, and the defaults
//! (dWorldStep, dt 5 ms: docs/PHYSICS.md). Criterion's throughput line is
//! in steps/s ("elem/s"); multiply by dt for the real-time factor.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gaitscript::robot::Robot;
use gaitscript::sim::{Model, SimSettings};

const STEPS: u64 = 1000;

fn stand(c: &mut Criterion, name: &str, settings: &SimSettings) {
    let robot = Robot::default_hexapod();
    let mut model = Model::build(&robot, settings).unwrap();
    let targets = model.joint_angles();
    // Settle first (1 s), so the bench measures the steady stance (6 contacts).
    for _ in 0..(1.0 / settings.dt).round() as usize {
        model.step(&targets).unwrap();
    }
    let mut g = c.benchmark_group("physics");
    g.throughput(Throughput::Elements(STEPS));
    g.bench_function(name, |b| {
        b.iter(|| {
            for _ in 0..STEPS {
                model.step(&targets).unwrap();
            }
        })
    });
    g.finish();
    assert_eq!(
        model.feet_in_contact(),
        [true; 6],
        "still standing after the bench"
    );
}

fn standing(c: &mut Criterion) {
    let peers = SimSettings {
        dt: 0.001,
        solver: ode::Solver::Quick,
        iterations: 20,
        ..SimSettings::default()
    };
    stand(c, "stand_quickstep20_1ms_1000_steps", &peers);
    stand(
        c,
        "stand_default_exact_5ms_1000_steps",
        &SimSettings::default(),
    );
}

criterion_group!(benches, standing);
criterion_main!(benches);
