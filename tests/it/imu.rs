//! Step 1 with an IMU: its roll and pitch incline the model's vertical, a failed
//! reading stops the run as a fault, and the simulated IMU walks the tripod
//! like the model's own inclination does.

use crate::common::*;

use gaitscript::control::attitude::{ComplementaryFilter, FILTER_TIME_CONSTANT};
use gaitscript::engine::{Engine, Fault, Outcome, RunOptions, IMU_GAIN};
use gaitscript::lang::{analyze_file, Options};
use gaitscript::robot::Robot;
use gaitscript::seam::Imu;
use gaitscript::sim::imu::SimImu;
use gaitscript::sim::{Model, SimSettings};

/// An IMU that reads a fixed roll and pitch, and fails from a given period on.
struct Fixed {
    roll_pitch: [f64; 2],
    fail_from: Option<u32>,
    reads: u32,
}

impl Imu for Fixed {
    fn read(
        &mut self,
        _trunk: &gaitscript::hw::imu::ImuInput,
        _dt: f64,
    ) -> Result<[f64; 2], String> {
        self.reads += 1;
        match self.fail_from {
            Some(n) if self.reads > n => {
                Err("the IMU: I2C read of register 0x3b: timed out".into())
            }
            _ => Ok(self.roll_pitch),
        }
    }
}

fn engine(file: &str, trace: bool) -> Engine {
    let a = analyze_file(
        &root().join(file),
        &Options::default(),
        &gaitscript::import::load_robot,
    )
    .unwrap();
    let program = a.program.clone().unwrap();
    let opts = RunOptions {
        trace,
        profile: false,
    };
    Engine::new(&program, &a.robot, opts).unwrap()
}

/// `incline` turns the model's gravity by a roll and a pitch, and nothing
/// else: the bodies, the joints and the floor stay where they are.
#[test]
fn incline_turns_the_models_gravity_and_nothing_else() {
    let robot = Robot::default_hexapod();
    let mut m = Model::build(&robot, &SimSettings::default()).unwrap();
    let (joints, pose) = (m.joint_angles(), m.trunk_position());
    m.incline(0.05, -0.03);
    let g = m.gravity();
    assert!((g.norm() - 9.81).abs() < 1e-12);
    // up = Ry(pitch)·Rx(roll)·z = (sin p cos r, −sin r, cos p cos r).
    let up = -g / g.norm();
    assert!(((-up.y).asin() - 0.05).abs() < 1e-12, "{up:?}");
    assert!((up.x.atan2(up.z) + 0.03).abs() < 1e-12, "{up:?}");
    assert_eq!(m.joint_angles(), joints);
    assert_eq!(m.trunk_position(), pose);
}

/// Each period, step 1 turns the model's vertical by the gain's share of
/// the difference between the IMU's reading and the trunk's attitude
/// against that vertical: from level, a reading of (3°, −2°) inclines the
/// vertical by −0.3 × (3°, −2°) in one period, and after 60 periods the
/// model trunk leans against its vertical by the reading within 0.1°
/// (0.7^60 of the difference is left; the trunk's own sway on its floor
/// is under 0.05°).
#[test]
fn each_period_inclines_the_models_vertical_part_of_the_way_to_the_imu() {
    let mut e = engine("gaits/tripod.gait", false);
    let (roll, pitch) = (3f64.to_radians(), -2f64.to_radians());
    e.set_imu(Box::new(Fixed {
        roll_pitch: [roll, pitch],
        fail_from: None,
        reads: 0,
    }));
    let [r0, p0, _] = e.model().trunk_attitude();
    e.period();
    let up = -e.model().gravity().normalize();
    let (vr, vp) = ((-up.y).asin(), up.x.atan2(up.z));
    assert!(
        (vr - -IMU_GAIN * (roll - r0)).abs() < 1e-9,
        "roll of the vertical {vr}"
    );
    assert!(
        (vp - -IMU_GAIN * (pitch - p0)).abs() < 1e-9,
        "pitch of the vertical {vp}"
    );
    for _ in 0..59 {
        e.period();
    }
    let g = e.model().gravity().normalize();
    let rot = e.model().trunk_rotation();
    let r = rot.transpose() * -g;
    let (ar, ap) = (r.y.atan2(r.z), (-r.x).asin());
    assert!(
        (ar - roll).abs() < 0.1f64.to_radians(),
        "{}",
        ar.to_degrees()
    );
    assert!(
        (ap - pitch).abs() < 0.1f64.to_radians(),
        "{}",
        ap.to_degrees()
    );
}

#[test]
fn a_failed_imu_reading_stops_the_run_as_a_fault_and_keeps_the_trace() {
    let mut e = engine("gaits/tripod.gait", true);
    e.set_imu(Box::new(Fixed {
        roll_pitch: [0.0, 0.0],
        fail_from: Some(20),
        reads: 0,
    }));
    let report = e.run();
    match &report.outcome {
        Outcome::Fault {
            t,
            fault: Fault::Imu(reason),
        } => {
            // 20 periods of 10 ms ran; the 21st read failed before its control.
            assert!((t - 0.2).abs() < 1e-9, "t = {t}");
            assert!(
                reason.contains("IMU") && reason.contains("0x3b"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(report.trace.len(), 20);
}

#[test]
fn a_nan_from_the_imu_is_a_fault_not_a_turn_of_the_model() {
    let mut e = engine("gaits/tripod.gait", false);
    e.set_imu(Box::new(Fixed {
        roll_pitch: [f64::NAN, 0.0],
        fail_from: None,
        reads: 0,
    }));
    let report = e.run();
    match &report.outcome {
        Outcome::Fault {
            t,
            fault: Fault::Imu(reason),
        } => {
            assert_eq!(*t, 0.0);
            assert_eq!(reason, "the IMU reads roll NaN, pitch 0");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_simulated_imu_walks_the_tripod_like_the_models_own_inclination() {
    let plain = engine("gaits/tripod.gait", false).run();
    let mut e = engine("gaits/tripod.gait", false);
    e.set_imu(Box::new(SimImu::new()));
    let with_imu = e.run();
    assert_eq!(with_imu.outcome, Outcome::Completed);
    let (a, b) = (&plain.walks[0], &with_imu.walks[0]);
    // The filter's estimate is off the model's true tilt by up to 0.8°
    // (the accelerometer feels the trunk's sway), applied at IMU_GAIN per
    // period: the mean error moved 1.2 % (8.55 → 8.65 mm) and the distance
    // 0.9 %. 5 % catches a wrong sign or axis, or the gain at 1.0 (tripod
    // mean 9.4 mm, margin 60 → 12 mm).
    for (name, x, y) in [
        ("mean error", a.mean_error_mm, b.mean_error_mm),
        ("RMS error", a.rms_error_mm, b.rms_error_mm),
        ("distance", a.distance_mm, b.distance_mm),
    ] {
        assert!(
            ((y - x) / x).abs() < 0.05,
            "{name}: {x} without the IMU, {y} with it"
        );
    }
    assert!(b.min_stability_margin_mm > 0.5 * a.min_stability_margin_mm);
}

#[cfg(not(feature = "mpu"))]
#[test]
fn an_mpu_without_the_feature_is_a_clear_error_with_exit_2() {
    let out = gait(&["run", "gaits/tripod.gait", "--imu", "mpu6050:/dev/i2c-1"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains("MPU-6050 on /dev/i2c-1") && err.contains("--features mpu"),
        "{err}"
    );
    let out = gait(&["run", "gaits/tripod.gait", "--imu", "mpu6050"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("expected `none`, `sim`"));
}

/// Samples of the simulated IMU on the tripod's walk (t, gyro, accelerometer
/// and the model's true roll and pitch), recorded once into
/// tests/data/imu-tripod.csv; `GAIT_BLESS=1` (never under `CI=true`)
/// records them again, and the test then fails so that the change is seen.
fn recorded_tripod_samples() -> Vec<[f64; 9]> {
    let path = root().join("tests/data/imu-tripod.csv");
    if bless_allowed() {
        let mut e = engine("gaits/tripod.gait", false);
        let mut sensor = SimImu::new();
        let dt = e.control_period();
        let mut csv = String::from("t_s,gx,gy,gz,ax,ay,az,roll,pitch\n");
        while !e.finished() {
            e.period();
            let (g, a) = sensor.sample(&gaitscript::hw::imu::ImuInput::of(e.model()), dt);
            let [roll, pitch, _] = e.model().trunk_attitude();
            let row = [e.time(), g[0], g[1], g[2], a[0], a[1], a[2], roll, pitch];
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.6e}")).collect();
            csv += &(cells.join(",") + "\n");
        }
        let old = std::fs::read_to_string(&path).unwrap_or_default();
        if old != csv {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &csv).unwrap();
            panic!(
                "{} recorded again, check the change:\n{}",
                path.display(),
                line_diff(&old, &csv)
            );
        }
    }
    let text = std::fs::read_to_string(&path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            std::array::from_fn(|k| v[k])
        })
        .collect()
}

/// The worst roll or pitch error, deg, of a filter with time constant `tau`
/// over the samples after the first second (the stand-up drop).
fn worst_error_deg(samples: &[[f64; 9]], tau: f64) -> f64 {
    let mut f = ComplementaryFilter::new(tau);
    let mut worst: f64 = 0.0;
    for s in samples {
        let [roll, pitch] = f.update([s[1], s[2], s[3]], [s[4], s[5], s[6]], 0.01);
        if s[0] > 1.0 {
            worst = worst.max((roll - s[7]).abs()).max((pitch - s[8]).abs());
        }
    }
    worst.to_degrees()
}

#[test]
fn the_filter_follows_the_tripods_recorded_walk_within_a_degree() {
    let samples = recorded_tripod_samples();
    assert!(samples.len() > 1700, "{} samples", samples.len());
    // The walk's true tilt stays within about ±0.7°; the accelerometer also
    // feels the trunk's sway. With the default 2 s time constant the worst
    // error is 0.74° on this recording; 1° bounds it. A 0.49 s constant
    // (α = 0.98 at 100 Hz) trusts the swaying accelerometer and errs by
    // 2.07°: the reason for the default.
    let default = worst_error_deg(&samples, FILTER_TIME_CONSTANT);
    assert!(default < 1.0, "{default:.2} deg");
    let short = worst_error_deg(&samples, 0.49);
    assert!(short > 1.5, "{short:.2} deg");
}
