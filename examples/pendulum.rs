//! The pendulum bench (src/sim/bench.rs): one servo model swinging BAM's
//! bench pendulum (0.567 kg at 0.105 m, kp 32) along a 1 Hz ±1 rad sine for
//! 5 s, in ODE with the engine's servo row. Prints CSV: time, goal, angle,
//! rate and the motor's torque, to compare with BAM's own simulation of the
//! same model (`bam.simulate.Simulator`) or a log of a real servo.
//!
//!     cargo run --release --example pendulum -- [MODEL] [--dt S] [--friction-row]
//!
//! MODEL is one of the robot file's servo models (default mx64; not
//! torque-speed, which is not a DC model). The step is the engine's
//! default, 0.005 s, unless --dt gives another; --friction-row gives the
//! Coulomb friction a row of its own instead of merging it into the servo's.
use gaitscript::robot::actuator::{self, Law};
use gaitscript::sim::bench::{self, Pendulum};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut p = Pendulum::default();
    let mut model = String::from("mx64");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--dt" => {
                let v = args.next().ok_or("--dt needs a step in seconds")?;
                p.dt = v.parse().map_err(|_| format!("--dt: not a number: {v}"))?;
                if !(p.dt > 0.0 && p.dt <= 0.05) {
                    return Err(format!("--dt must be above 0 and at most 0.05 s, got {v}").into());
                }
            }
            "--friction-row" => p.friction_row = true,
            name if !name.starts_with('-') => model = name.into(),
            other => return Err(format!("unknown option {other}").into()),
        }
    }
    // Only `ax12` reads the datasheet figures: the default robot's AX-12A.
    let law = actuator::named(&model, 1.5, 59.0 * std::f64::consts::TAU / 60.0, 12.0).ok_or_else(
        || {
            format!(
                "unknown servo model {model}; the models are {}",
                actuator::NAMES.join(", ")
            )
        },
    )?;
    let Law::Dc(dc) = law else {
        return Err("torque-speed is not a DC model: name one of the others".into());
    };
    println!("t_s,goal_rad,q_rad,dq_rad_s,torque_nm");
    for s in bench::run(&p, dc)? {
        println!(
            "{:.4},{:.6},{:.6},{:.6},{:.6}",
            s.t, s.goal, s.q, s.w, s.torque
        );
    }
    Ok(())
}
