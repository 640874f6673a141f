//! The real robot: Dynamixel AX-12 servos on a Protocol 1.0 bus, the IMU,
//! and an AX-12 bus emulator, served on a pseudo-terminal (`gait emulate`)
//! or in process (tests).
pub mod calibrate;
pub mod clock;
pub mod emulator;
pub mod family;
pub mod fault;
pub mod imu;
pub mod local;
pub mod pacer;
pub mod protocol;
pub mod protocol2;
pub mod pty;
pub mod robot;
pub use crate::robot::servo_map;
pub mod survey;
