//! Builds a gait in code, without a file: a `Program` is plain data. Here a
//! tetrapod gait (legs 1 and 4, then 2 and 5, then 3 and 6), 20 mm per
//! cycle, checked against the robot and run on the simulated model.
//!
//!     cargo run --release --example custom_gait
use gaitscript::engine::{self, Outcome, RunOptions};
use gaitscript::lang::compile::{cycle_steps, stance_feet};
use gaitscript::lang::verify::verify;
use gaitscript::lang::{LegState, Phase, PhaseKind, Program, Settings, Span, Step, Walk};
use gaitscript::robot::Robot;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = Robot::default_hexapod();
    let settings = Settings {
        stride: 0.020,
        transition: 0.4,
        ..Settings::default()
    };

    // Two phases per pair of legs: lift and carry (two transitions), put down (one).
    let mut phases = Vec::new();
    let mut t = 0.0;
    for pair in [[0, 3], [1, 4], [2, 5]] {
        for (state, transitions) in [(LegState::Lift, 2.0), (LegState::Place, 1.0)] {
            let mut legs = [LegState::Stance; 6];
            for leg in pair {
                legs[leg] = state;
            }
            let duration = transitions * settings.transition;
            phases.push(Phase {
                start: t,
                end: t + duration,
                kind: PhaseKind::Legs,
                legs,
                span: Span::default(),
                line: 0,
            });
            t += duration;
        }
    }
    let walk = Walk {
        with: String::new(),
        repetition: Vec::new(),
        gait: "tetrapod".into(),
        file: "(built in code)".into(),
        cycles: 4,
        steps: cycle_steps(
            &stance_feet(&robot),
            settings.stride,
            settings.heading,
            settings.turn,
        ),
        settings: settings.clone(),
        phases,
        span: Span::default(),
        gait_span: Span::default(),
    };
    let program = Program {
        settings,
        steps: vec![Step::Walk(walk)],
    };
    print!("{program}");

    // The same geometry checks `gait check` makes.
    let problems = verify(&program, &robot);
    if let Some(d) = problems.iter().find(|d| d.is_error()) {
        return Err(format!("the gait does not check: {}", d.message).into());
    }

    let report = engine::run(&program, &robot, RunOptions::default())?;
    if let Outcome::Fell { t, reason, .. } = &report.outcome {
        return Err(format!("the robot fell at {t:.2} s: {reason}").into());
    }
    let w = &report.walks[0];
    println!(
        "{}: mean error {:.2} mm, max {:.2} mm, {:.1} mm in {:.1} s ({:.2} mm/s, nominal {:.2})",
        w.gait,
        w.mean_error_mm,
        w.max_error_mm,
        w.distance_mm,
        w.duration_s,
        w.velocity_mm_s,
        w.nominal_velocity_mm_s
    );
    Ok(())
}
