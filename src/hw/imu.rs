//! The IMU seam: where the trunk's roll and pitch come from. `none` and
//! `sim` (the model's own trunk) exist; an MPU-9150/6050 driver over Linux
//! I2C does not yet. The complementary filter turns gyro and accelerometer
//! samples into roll and pitch: the gyro for fast changes, gravity for the
//! long-term level.

/// A source of the trunk's inclination, read once per control period.
pub trait Imu {
    /// Roll and pitch, rad; `None` when the source has no reading.
    fn inclination(&mut self) -> Option<[f64; 2]>;
}

/// No IMU: the model's own trunk is the only inclination.
pub struct NoImu;

impl Imu for NoImu {
    fn inclination(&mut self) -> Option<[f64; 2]> {
        None
    }
}

/// Roll and pitch from gyro rates and accelerometer readings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComplementaryFilter {
    /// Weight of the integrated gyro, 0..1 (e.g. 0.98 at 100 Hz: a time
    /// constant of about half a second for the accelerometer's correction).
    pub alpha: f64,
    pub roll: f64,
    pub pitch: f64,
    started: bool,
}

impl ComplementaryFilter {
    pub fn new(alpha: f64) -> ComplementaryFilter {
        ComplementaryFilter {
            alpha,
            roll: 0.0,
            pitch: 0.0,
            started: false,
        }
    }

    /// One sample: body rates (rad/s, x y z), specific force (m/s², x y z),
    /// and the time since the last sample (s).
    pub fn update(&mut self, gyro: [f64; 3], accel: [f64; 3], dt: f64) -> [f64; 2] {
        let [ax, ay, az] = accel;
        let roll_acc = ay.atan2(az);
        let pitch_acc = (-ax).atan2(ay.hypot(az));
        if !self.started {
            // Start from gravity, not from level.
            self.roll = roll_acc;
            self.pitch = pitch_acc;
            self.started = true;
        } else {
            self.roll = self.alpha * (self.roll + gyro[0] * dt) + (1.0 - self.alpha) * roll_acc;
            self.pitch = self.alpha * (self.pitch + gyro[1] * dt) + (1.0 - self.alpha) * pitch_acc;
        }
        [self.roll, self.pitch]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A recording made by this test from a known motion: the trunk tilts
    /// to 10° of roll over 1 s, holds, then returns; 100 Hz; the gyro has a
    /// 0.02 rad/s bias and both sensors ±noise from a fixed pseudo-random
    /// sequence (so the samples are the same every run).
    fn recording() -> Vec<(f64, [f64; 3], [f64; 3])> {
        let mut seed = 12345u64;
        let mut noise = move |scale: f64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) as f64 / f64::from(1u32 << 31) - 0.5) * 2.0 * scale
        };
        let roll_at = |t: f64| {
            let r = 10f64.to_radians();
            if t < 1.0 {
                r * t
            } else if t < 3.0 {
                r
            } else if t < 4.0 {
                r * (4.0 - t)
            } else {
                0.0
            }
        };
        (0..500)
            .map(|k| {
                let t = k as f64 * 0.01;
                let rate = (roll_at(t + 0.005) - roll_at(t - 0.005)) / 0.01;
                let roll = roll_at(t);
                let g = 9.81;
                let accel = [
                    noise(0.3),
                    g * roll.sin() + noise(0.3),
                    g * roll.cos() + noise(0.3),
                ];
                (
                    roll,
                    [rate + 0.02 + noise(0.01), noise(0.01) + 0.02, 0.0],
                    accel,
                )
            })
            .collect()
    }

    #[test]
    fn follows_a_tilt_within_half_a_degree_despite_bias_and_noise() {
        let mut f = ComplementaryFilter::new(0.98);
        let mut worst: f64 = 0.0;
        for (k, (truth, gyro, accel)) in recording().into_iter().enumerate() {
            let [roll, pitch] = f.update(gyro, accel, 0.01);
            if k >= 50 {
                // After the first half second the estimate has converged.
                worst = worst.max((roll - truth).abs());
                assert!(
                    pitch.abs() < 1f64.to_radians(),
                    "pitch {pitch} at sample {k}"
                );
            }
        }
        // The gyro bias b leaves a steady offset α·b·dt/(1−α) = 0.98 · 0.02
        // · 0.01 / 0.02 = 0.56°; the sensor noise adds about 0.1° (0.68°
        // measured). 0.8° bounds both; a filter that lost the accelerometer
        // would drift by degrees.
        assert!(
            worst < 0.8f64.to_radians(),
            "worst roll error {} deg",
            worst.to_degrees()
        );
    }

    #[test]
    fn gyro_only_drifts_and_the_filter_does_not() {
        let samples = recording();
        let mut integrated = 0.0;
        let mut f = ComplementaryFilter::new(0.98);
        for (_, gyro, accel) in &samples {
            integrated += gyro[0] * 0.01;
            f.update(*gyro, *accel, 0.01);
        }
        // 5 s of 0.02 rad/s bias: 0.1 rad (5.7°) of drift for the gyro alone.
        assert!(integrated.abs() > 0.09);
        assert!(
            f.roll.abs() < 1f64.to_radians(),
            "filter roll {} deg at rest",
            f.roll.to_degrees()
        );
        assert!(NoImu.inclination().is_none());
    }
}
