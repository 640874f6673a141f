//! An IMU simulated on a model's trunk (`--imu sim`, and a plant's own).

use nalgebra::Vector3;

use crate::control::attitude::{ComplementaryFilter, FILTER_TIME_CONSTANT};
use crate::seam::{Imu, ImuInput};

/// An IMU simulated on the model's trunk: what a perfect, bias-free sensor
/// fixed to it would read, through the complementary filter.
pub struct SimImu {
    filter: ComplementaryFilter,
    last_velocity: Option<Vector3<f64>>,
}

impl SimImu {
    pub fn new() -> SimImu {
        SimImu {
            filter: ComplementaryFilter::new(FILTER_TIME_CONSTANT),
            last_velocity: None,
        }
    }
}

impl Default for SimImu {
    fn default() -> SimImu {
        SimImu::new()
    }
}

impl SimImu {
    /// What the sensor reads now: body rates (rad/s) and specific force
    /// (m/s²: the trunk's acceleration over the last `dt` minus gravity),
    /// both in the trunk's axes.
    pub fn sample(&mut self, trunk: &ImuInput, dt: f64) -> ([f64; 3], [f64; 3]) {
        let r = trunk.rotation;
        let v = trunk.velocity;
        let a = self
            .last_velocity
            .map_or(Vector3::zeros(), |v0| (v - v0) / dt);
        self.last_velocity = Some(v);
        let gyro = r.transpose() * trunk.angular_velocity;
        let force = r.transpose() * (a - trunk.gravity);
        (gyro.into(), force.into())
    }
}

impl Imu for SimImu {
    fn read(&mut self, trunk: &ImuInput, dt: f64) -> Result<[f64; 2], String> {
        let (gyro, force) = self.sample(trunk, dt);
        Ok(self.filter.update(gyro, force, dt))
    }
}
