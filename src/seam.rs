//! The engine's seams: what it reads in step 1 ([`Imu`]) and what it drives
//! in step 11 ([`Body`]). The engine owns neither: the rig that puts a run
//! together hands them in (the IMU once, the body every period), so the
//! engine depends on no device, bus or plant.

use nalgebra::{Matrix3, Vector3};

use crate::robot::JointAngles;
use crate::run::{Fault, ServoReading};

/// The trunk's state a simulated IMU measures, taken from the model each
/// period: IMUs read a snapshot, never the model itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuInput {
    /// Trunk to world.
    pub rotation: Matrix3<f64>,
    /// World frame, m/s.
    pub velocity: Vector3<f64>,
    /// World frame, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// The gravity the trunk is in, world frame, m/s².
    pub gravity: Vector3<f64>,
}

/// A source of the trunk's inclination, read once per control period.
pub trait Imu {
    /// Roll and pitch, rad. `trunk` is the model's trunk (what `sim`
    /// measures), `dt` the time since the last reading, s.
    fn read(&mut self, trunk: &ImuInput, dt: f64) -> Result<[f64; 2], String>;
}

/// What the engine drives beside its model, period by period: the real
/// robot's servo bus, or a plant (a second simulation standing in for the
/// robot). Its start (stand-up) and its end (sit down, or hold after a
/// fault) are the rig's: the engine only calls these, in the period's order.
pub trait Body {
    /// Step 11: the period's joint targets, sent; the servo read this
    /// period, if any (robot mode reads one servo a period, in turn). An
    /// error stops the run with its cause.
    fn period(&mut self, targets: &JointAngles) -> Result<Option<ServoReading>, Fault>;

    /// Step 1: the trunk's roll and pitch (rad) as this body's own IMU reads
    /// them (the bus IMU, the plant's), or `None` when the body has no IMU
    /// the run reads (the engine's own IMU, if any, is read instead). `dt`
    /// is the time since the last reading, s.
    fn imu(&mut self, _dt: f64) -> Option<Result<[f64; 2], String>> {
        None
    }
}

/// A simulated robot that moves the emulated servos instead of their
/// kinematic motion: the plant behind the wire. `Send`, as the emulator is
/// (the plant's own physics may live on a thread of its own).
pub trait Physics: Send {
    /// Moves on `dt` s with each servo's goal (id, goal position in ticks,
    /// torque on) and returns what the bus reads afterwards.
    fn advance(&mut self, dt: f64, goals: &[(u8, u16, bool)]) -> PhysicsState;
    /// Statistics of its own for `--stats` (`"plant"`).
    fn report(&mut self) -> serde_json::Value;
}

/// What the bus reads of a [`Physics`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PhysicsState {
    /// Per servo: id, present position (ticks), present load (the AX-12's
    /// register: 10 bits of magnitude, bit 10 set when turning clockwise).
    pub servos: Vec<(u8, u16, u16)>,
    /// The IMU's roll and pitch, rad, and the trunk's rates, rad/s.
    pub attitude: [f64; 2],
    pub rates: [f64; 3],
}
