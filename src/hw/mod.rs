//! The real robot: its servos (the families of [`family`]: Dynamixel
//! Protocol 1.0 and 2.0, Feetech, PCA9685 PWM), the IMU, calibration, the
//! steady loop (`--realtime`), and the bus emulator, served on a
//! pseudo-terminal (`gait emulate`) or in process (tests).
pub mod bus_imu;
pub mod calibrate;
pub mod clock;
pub mod emulator;
pub mod fake_i2c;
pub mod family;
pub mod fault;
pub mod imu;
pub mod local;
pub mod pacer;
pub mod protocol;
pub mod protocol2;
pub mod pty;
pub mod pwm;
pub mod realtime;
pub mod robot;
pub use crate::robot::servo_map;
pub mod servos;
pub mod survey;
