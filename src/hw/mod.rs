//! The real robot: servos on a serial bus (Dynamixel, Feetech) or PWM
//! servos on PCA9685 boards over I2C, the IMU, and a bus emulator, served on
//! a pseudo-terminal (`gait emulate`) or in process (tests), beside a
//! recording I2C device for the PCA9685's tests.
pub mod bus_imu;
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
pub mod robot;
pub use crate::robot::servo_map;
pub mod servos;
pub mod survey;
