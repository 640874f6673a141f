//! Robot mode's servos as the engine and the rig see them, whatever drives
//! them: [`super::robot::RobotLink`] the bus families (Dynamixel Protocol
//! 1.0 and 2.0, Feetech's) over a serial port, [`super::pwm::PwmLink`]
//! PCA9685 boards over I2C. What to do on a fault is the same for both.

use serde::Serialize;

use super::fault::BusFault;
use crate::run::ServoReading;
use crate::seam::Body;

/// What to do when a fault stops the walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnFault {
    /// Keep the last goal positions: the servos hold the pose.
    Hold,
    /// Turn every servo's torque off.
    TorqueOff,
}

impl OnFault {
    /// What the servos do after a fault, for the message.
    pub fn outcome(self) -> &'static str {
        match self {
            OnFault::Hold => "the servos hold their last pose",
            OnFault::TorqueOff => "the torque is off",
        }
    }
}

/// Bus traffic and readings, reported by `gait run --robot --json`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct LinkStats {
    pub periods: u64,
    pub sync_writes: u64,
    pub reads: u64,
    pub retries: u64,
    pub checksum_errors: u64,
    /// Bytes sent and received (whole packets).
    pub bytes_out: u64,
    pub bytes_in: u64,
    /// The last reading of each servo: id, position (ticks), load, voltage (0.1 V), temperature (°C).
    pub last_status: Vec<(u8, u16, u16, u8, u8)>,
    /// Periods whose work (bus traffic, and the engine before it) ended after
    /// the period was due, and the latest of them, ms.
    pub overruns: u64,
    pub worst_overrun_ms: f64,
    /// How late each period's work started past its due time: the sleep's
    /// overshoot, or the overrun of a period that had no time to sleep.
    pub lateness: super::pacer::Lateness,
    /// The largest distance of a servo read from its goal, degrees, and its id.
    pub worst_following_error_deg: f64,
    pub worst_following_id: u8,
}

/// The robot's servos as the engine sees them: joint angles in radians,
/// leg-major (leg 1 coxa first), never a goal outside the joint limits.
pub trait ServoBus {
    /// Start-up: find every servo, check its model, write its return delay,
    /// angle and torque limits, turn its torque on (what each link can).
    fn start(&mut self) -> Result<(), BusFault>;
    /// Moves from the present positions to `targets` over `seconds`, paced.
    fn move_to(
        &mut self,
        targets: &crate::robot::JointAngles,
        seconds: f64,
    ) -> Result<(), BusFault>;
    /// Step 11: the period's targets to the servos, a servo's status read
    /// if the link reads any (one in turn), then the wait for the period's
    /// end.
    fn period(
        &mut self,
        targets: &crate::robot::JointAngles,
    ) -> Result<Option<ServoReading>, BusFault>;
    /// After a fault: hold the last pose, or turn the torque off.
    fn on_fault(&mut self);
    /// Sits down into `sit` and turns the torque off.
    fn shut_down(&mut self, sit: &crate::robot::JointAngles) -> Result<(), BusFault>;
    /// What the bus carried per control period, for `--profile`.
    fn bus_cost(&self) -> String;
    /// Traffic and readings so far, for `--json` (`robot`, `link`).
    fn report(&self) -> serde_json::Value;
    /// What robot mode says of these servos at its start, if anything (the
    /// PCA9685's: it runs open loop).
    fn note(&self) -> Option<&'static str> {
        None
    }
}

/// The servos robot mode drives: the bus, and the body the engine drives
/// period by period (step 11, and step 1's IMU on the bus).
pub trait Servos: ServoBus + Body {
    /// These servos as the engine's body (without trait upcasting, which
    /// the crate's Rust 1.85 lacks).
    fn body(&mut self) -> &mut dyn Body;
}

impl<T: ServoBus + Body> Servos for T {
    fn body(&mut self) -> &mut dyn Body {
        self
    }
}
