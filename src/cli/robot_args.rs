//! Robot mode's arguments, shared by `run`, `stand` and `servos`: what
//! `--robot` names, and how the servo bus is driven.

use std::path::PathBuf;
use std::str::FromStr;

/// `--robot X`: a robot description when X names a `.toml` or `.urdf` file,
/// else the port of the real robot's servos (robot mode): a serial port, or
/// PCA9685 boards' I2C bus.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum RobotArg {
    File(PathBuf),
    Port(String),
}

impl FromStr for RobotArg {
    type Err = std::convert::Infallible;

    fn from_str(s: &str) -> Result<RobotArg, Self::Err> {
        Ok(if s.ends_with(".toml") || s.ends_with(".urdf") {
            RobotArg::File(PathBuf::from(s))
        } else {
            RobotArg::Port(s.to_string())
        })
    }
}

/// `--robot PORT` of `servos` and `calibrate`, which take the robot file as
/// `--robot-file`: a robot file given there is a usage error that says so.
pub(super) fn port_not_file(port: &str) -> Result<(), crate::Error> {
    if port.ends_with(".toml") || port.ends_with(".urdf") {
        return Err(crate::Error::Usage(format!(
            "--robot {port}: --robot takes the servos' port (a serial port such as \
             /dev/ttyUSB0, or /dev/i2c-1 for PCA9685 boards); give the robot file as \
             --robot-file {port}"
        )));
    }
    Ok(())
}

impl RobotArg {
    /// The description file and the port, whichever was given.
    pub(super) fn split(arg: Option<RobotArg>) -> (Option<PathBuf>, Option<String>) {
        match arg {
            Some(RobotArg::File(f)) => (Some(f), None),
            Some(RobotArg::Port(p)) => (None, Some(p)),
            None => (None, None),
        }
    }
}

/// How robot mode drives the servo bus (`run`, `stand`, `servos`).
#[derive(clap::Args, Debug, Clone, Copy)]
pub(super) struct BusArgs {
    /// Robot mode: the serial bus's baud rate (default: the robot file's `servo.baud`).
    #[arg(long)]
    pub(super) baud: Option<u32>,
    /// Robot mode: how long a servo may take to answer before the read is tried
    /// again (3 tries, then a fault), in milliseconds (1 to 10000).
    #[arg(
        long = "bus-timeout",
        value_name = "MS",
        default_value_t = crate::hw::robot::BUS_TIMEOUT_MS,
        value_parser = clap::value_parser!(u64).range(1..=10_000)
    )]
    pub(super) bus_timeout: u64,
}

impl BusArgs {
    /// `--bus-timeout`.
    pub(super) fn timeout(self) -> std::time::Duration {
        std::time::Duration::from_millis(self.bus_timeout)
    }

    /// `--baud`, else the robot file's `servo.baud`; `--bus-timeout`.
    pub(super) fn settings(self, robot: &crate::robot::Robot) -> crate::hw::robot::BusSettings {
        crate::hw::robot::BusSettings {
            baud: self.baud.unwrap_or(robot.servo.baud),
            timeout: std::time::Duration::from_millis(self.bus_timeout),
        }
    }
}
