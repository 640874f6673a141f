//! The real robot: Dynamixel AX-12 servos on a Protocol 1.0 bus, the IMU,
//! and an AX-12 bus emulator on a pseudo-terminal to test robot mode on.
pub mod emulator;
pub mod imu;
pub mod protocol;
pub mod robot;
pub mod servo_map;
