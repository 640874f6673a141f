//! The serial bus link as the engine's body: the goals each period, and
//! with `--imu bus` the IMU device on the bus (`gait emulate --world`'s),
//! read with the servo reads' retries and faults.

use super::protocol::imu_reg;
use super::robot::{word, RobotLink, ServoBus};
use crate::robot::JointAngles;
use crate::run::{Fault, ServoReading};
use crate::seam::Body;

impl RobotLink {
    /// `--imu bus[:ID]`: the IMU device on the servo bus at `id` (see
    /// [`imu_reg`]), once it has answered with its model number; from then
    /// on [`Body::imu`] reads its roll and pitch every control period, 4
    /// bytes, with the servo read's retries and faults.
    pub fn attach_imu(&mut self, id: u8) -> Result<(), String> {
        let model = self
            .read(id, imu_reg::MODEL_NUMBER, 2)
            .map_err(|e| format!("no IMU answers at id {id} on the bus ({e})"))?;
        let model = word(&model, 0);
        if model != imu_reg::MODEL {
            return Err(format!(
                "the device at id {id} is model {model}, not a bus IMU (model {}): \
                 give --imu bus:ID the IMU's own id",
                imu_reg::MODEL
            ));
        }
        self.imu_id = Some(id);
        Ok(())
    }

    /// The bus IMU's roll and pitch, rad (after [`RobotLink::attach_imu`]).
    pub fn read_imu(&mut self) -> Result<[f64; 2], String> {
        let id = self.imu_id.ok_or("no IMU is attached to the bus")?;
        let d = self
            .read(id, imu_reg::ROLL, 4)
            .map_err(|e| format!("the bus IMU at id {id}: {e}"))?;
        let deg = |at: usize| f64::from(word(&d, at) as i16) / 100.0;
        Ok([deg(0).to_radians(), deg(2).to_radians()])
    }
}

/// Robot mode: the engine drives the servos (step 11) and, with `--imu
/// bus`, reads the bus IMU (step 1).
impl Body for RobotLink {
    fn period(&mut self, targets: &JointAngles) -> Result<Option<ServoReading>, Fault> {
        ServoBus::period(self, targets).map_err(Fault::from)
    }

    fn imu(&mut self, _dt: f64) -> Option<Result<[f64; 2], String>> {
        self.imu_id.map(|_| self.read_imu())
    }
}
