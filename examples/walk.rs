//! Loads a gait file, runs it on the simulated model and prints each walk's
//! Table 2 metrics, through the library's API.
//!
//!     cargo run --release --example walk -- gaits/tripod.gait
use std::path::PathBuf;

use gaitscript::engine::{self, Outcome, RunOptions};
use gaitscript::lang::{analyze_file, Options};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let file = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "gaits/tripod.gait".into()),
    );
    let analysis = analyze_file(&file, &Options::default(), &gaitscript::import::load_robot)?;
    eprint!("{}", analysis.render());
    let program = analysis.program.ok_or("the gait file has errors")?;
    let report = engine::run(&program, &analysis.robot, RunOptions::default())?;
    for w in &report.walks {
        println!(
            "{} ({} cycles): mean {:.2} mm, RMS {:.2} mm, area {:.1} mm·s, max {:.2} mm, \
             velocity {:.2} mm/s (nominal {:.2}), distance {:.1} mm",
            w.gait,
            w.cycles,
            w.mean_error_mm,
            w.rms_error_mm,
            w.area_mm_s,
            w.max_error_mm,
            w.velocity_mm_s,
            w.nominal_velocity_mm_s,
            w.distance_mm
        );
    }
    if let Outcome::Fell { t, reason, .. } = &report.outcome {
        return Err(format!("the robot fell at {t:.2} s: {reason}").into());
    }
    Ok(())
}
