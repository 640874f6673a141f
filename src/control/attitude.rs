//! The trunk's attitude from an IMU's gyro and accelerometer: a
//! complementary filter, for the real IMU and the simulated one alike.

/// The filter's time constant, s: how long the accelerometer takes to pull
/// the estimate back to gravity (α = τ / (τ + dt), 0.995 at 10 ms). Shorter
/// trusts an accelerometer that also feels the trunk's sway: with `--imu
/// sim` on the tripod, τ = 0.5 s (α = 0.98) erred by up to 2.1° against
/// the model's true roll and pitch, τ = 2 s by 0.74° (tests/imu.rs, on
/// samples recorded from that walk). Longer lets a gyro bias b offset the estimate by b·τ: 0.6° for
/// 0.005 rad/s left after the start-up calibration.
pub const FILTER_TIME_CONSTANT: f64 = 2.0;

/// Roll and pitch from gyro rates and accelerometer readings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComplementaryFilter {
    /// Time constant of the accelerometer's correction, s: each sample
    /// weighs the integrated gyro by α = τ / (τ + dt).
    pub tau: f64,
    pub roll: f64,
    pub pitch: f64,
    started: bool,
}

impl ComplementaryFilter {
    pub fn new(tau: f64) -> ComplementaryFilter {
        ComplementaryFilter {
            tau,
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
            let alpha = self.tau / (self.tau + dt);
            self.roll = alpha * (self.roll + gyro[0] * dt) + (1.0 - alpha) * roll_acc;
            self.pitch = alpha * (self.pitch + gyro[1] * dt) + (1.0 - alpha) * pitch_acc;
        }
        [self.roll, self.pitch]
    }
}
