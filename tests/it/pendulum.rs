//! The pendulum bench (src/sim/bench.rs) against the same equations
//! integrated here by RK4: BAM's voltage law and friction m1 for the
//! MX-64, BAM's bench (0.567 kg at 0.105 m, kp 32, 15 V, 1 Hz ±1 rad).
use gaitscript::robot::actuator::{self, Dc, Law};
use gaitscript::robot::GRAVITY;
use gaitscript::sim::bench::{self, Pendulum};

fn mx64() -> Dc {
    match actuator::named("mx64", 0.0, 1.0, 0.0) {
        Some(Law::Dc(dc)) => dc,
        other => panic!("mx64 is a DC model, got {other:?}"),
    }
}

/// J·q̈ = τ_motor(duty(goal − q), q̇) − m·g·l·sin q − b·q̇ − fc·sgn(q̇), with
/// Coulomb's stiction: a joint at rest stays there while the other torques
/// are within fc. RK4 at `h`, the friction's direction held over a step; a
/// step across q̇ = 0 ends at rest, where stiction is checked. Returns q at
/// every multiple of `every` s.
fn reference(p: &Pendulum, dc: &Dc, h: f64, every: f64) -> Vec<f64> {
    let j = p.inertia() + dc.armature;
    let mgl = p.mass_kg * GRAVITY * p.length_m;
    let drive = |t: f64, q: f64, w: f64| {
        dc.torque(dc.duty(p.kp, p.goal(t) - q), w) - mgl * q.sin() - dc.viscous * w
    };
    let (mut q, mut w, mut t) = (0.0f64, 0.0f64, 0.0f64);
    let n = (p.duration_s / h).round() as usize;
    let per = (every / h).round() as usize;
    let mut out = vec![0.0];
    for k in 0..n {
        let dir = if w != 0.0 {
            w.signum()
        } else {
            let free = drive(t, q, 0.0);
            if free.abs() <= dc.friction {
                0.0 // stuck
            } else {
                free.signum()
            }
        };
        if dir != 0.0 {
            let f = |t: f64, q: f64, w: f64| (drive(t, q, w) - dc.friction * dir) / j;
            let (k1q, k1w) = (w, f(t, q, w));
            let (k2q, k2w) = (
                w + 0.5 * h * k1w,
                f(t + 0.5 * h, q + 0.5 * h * k1q, w + 0.5 * h * k1w),
            );
            let (k3q, k3w) = (
                w + 0.5 * h * k2w,
                f(t + 0.5 * h, q + 0.5 * h * k2q, w + 0.5 * h * k2w),
            );
            let (k4q, k4w) = (w + h * k3w, f(t + h, q + h * k3q, w + h * k3w));
            q += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
            let w1 = w + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
            // Friction reverses at rest: a step that crosses it stops there.
            w = if w1 * dir < 0.0 { 0.0 } else { w1 };
        }
        t = (k + 1) as f64 * h;
        if (k + 1) % per == 0 {
            out.push(q);
        }
    }
    out
}

fn worst_gap_deg(p: &Pendulum, dc: Dc) -> f64 {
    let bench = bench::run(p, dc).unwrap();
    let exact = reference(p, &dc, 1e-5, p.dt);
    assert_eq!(bench.len(), exact.len());
    bench
        .iter()
        .zip(&exact)
        .map(|(s, q)| (s.q - q).abs().to_degrees())
        .fold(0.0, f64::max)
}

/// The bar is 0.5° over 5 s. The bench's error is the step's: it
/// falls with dt (0.55° at the engine's default 5 ms, 0.22° at 2.5 ms,
/// 0.08° at 1 ms, measured), so the bar holds at 2.5 ms and below; at
/// 5 ms it is missed by 0.05°, which docs/PHYSICS.md reports, and the
/// bound of 0.6° there only catches a regression. The RK4 reference at
/// 10 µs is converged far below all of these (halving its step moves q by
/// under 0.001°, checked). The bench swings the full ±1 rad: the goal is
/// followed, not sat out.
#[test]
fn the_bench_follows_the_rk4_integration_of_the_mx64_within_half_a_degree() {
    let dc = mx64();
    let at = |dt: f64| {
        worst_gap_deg(
            &Pendulum {
                dt,
                ..Pendulum::default()
            },
            dc,
        )
    };
    let (fine, bar, default) = (at(0.001), at(0.0025), at(0.005));
    assert!(bar < 0.5, "at 2.5 ms the bench is {bar:.3}° from RK4");
    assert!(fine < 0.1, "at 1 ms the bench is {fine:.3}° from RK4");
    assert!(default < 0.6, "at 5 ms the bench is {default:.3}° from RK4");
    let p = Pendulum::default();
    let swing = bench::run(&p, dc)
        .unwrap()
        .iter()
        .map(|s| s.q.abs())
        .fold(0.0, f64::max);
    assert!(swing > 0.8, "the pendulum swung only {swing:.2} rad");
    let finer = reference(&p, &dc, 5e-6, p.dt);
    let coarse = reference(&p, &dc, 1e-5, p.dt);
    let moved = finer
        .iter()
        .zip(&coarse)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        moved.to_degrees() < 1e-3,
        "the reference moved {:.5}°",
        moved.to_degrees()
    );
}

/// The Coulomb friction merged into the servo's row (smoothed over
/// 0.01 rad/s, sim/servo_row.rs) against a row of its own (ODE's angular motor,
/// the exact Coulomb law in the LCP): measured, they part by 0.12° at most
/// over the 5 s, while the friction itself moves the swing by 0.33°. The
/// check: the merging's error is under half the friction's effect, so the
/// merged friction is friction, and under 0.2°.
#[test]
fn merged_friction_swings_as_a_friction_row_does() {
    let p = Pendulum::default();
    let dc = mx64();
    let merged = bench::run(&p, dc).unwrap();
    let row = bench::run(
        &Pendulum {
            friction_row: true,
            ..p
        },
        dc,
    )
    .unwrap();
    let frictionless = bench::run(
        &p,
        Dc {
            friction: 0.0,
            ..dc
        },
    )
    .unwrap();
    let gap = |a: &[bench::Sample], b: &[bench::Sample]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x.q - y.q).abs().to_degrees())
            .fold(0.0, f64::max)
    };
    let (merging, friction) = (gap(&merged, &row), gap(&row, &frictionless));
    assert!(
        merging < 0.2,
        "merged against a friction row: {merging:.3}°"
    );
    assert!(
        merging < friction / 2.0,
        "merging {merging:.3}°, the friction itself {friction:.3}°"
    );
}
