//! ODE steps per second for the standing hexapod (QuickStep 20, dt 1 ms):
//! the 18 P joint controllers, collision, the step and the emptied contact
//! group, as in the plain C loop of ../shared/peers/ode_bench.c, so the two
//! figures compare the wrapper's cost. Criterion's throughput line is in
//! steps/s ("elem/s").
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gaitscript::robot::{Model, Robot, SimSettings};

const STEPS: u64 = 1000;

fn standing(c: &mut Criterion) {
    let robot = Robot::default_hexapod();
    let settings = SimSettings::default();
    let mut model = Model::build(&robot, &settings).unwrap();
    let targets = model.joint_angles();
    // Settle first, so the bench measures the steady stance (6 contacts).
    for _ in 0..1000 {
        model.step(&targets).unwrap();
    }
    let mut g = c.benchmark_group("physics");
    g.throughput(Throughput::Elements(STEPS));
    g.bench_function("stand_quickstep20_1000_steps", |b| {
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

criterion_group!(benches, standing);
criterion_main!(benches);
