//! The robot-mode commands' arguments (`emulate`, `servos`, `stand`,
//! `calibrate`) and the options they share with `run`.

use std::path::PathBuf;

use clap::Args;

use super::robot_args::{BusArgs, RobotArg};

/// `gait emulate`.
#[derive(Debug, Args)]
pub(super) struct EmulateCmd {
    /// Where to put the link to the emulated bus (use it as --robot PORT). Refused
    /// if something other than an earlier, stopped emulator's link is there (a
    /// running emulator's link is refused too).
    #[arg(long, value_name = "PATH")]
    pub(super) link: PathBuf,
    /// A fault to inject (repeatable).
    #[arg(long = "fault", value_name = "SPEC")]
    pub(super) faults: Vec<String>,
    /// Write statistics on exit: packets per instruction, bytes, checksum errors, and
    /// per id the goals (count, min, max), angle limits, moving speed and torque state.
    #[arg(long, value_name = "FILE.json")]
    pub(super) stats: Option<PathBuf>,
    /// Robot description whose servos to emulate (their ids and no-load
    /// speed; with --world, the whole robot).
    #[arg(long = "robot-file", value_name = "FILE.toml")]
    pub(super) robot_file: Option<PathBuf>,
    /// The servos to emulate (default: the robot file's servo.family). The
    /// PCA9685 has no serial bus to emulate.
    #[arg(long, value_enum, value_name = "FAMILY")]
    pub(super) family: Option<crate::hw::family::FamilyName>,
    /// A world file (worlds/*.toml): the servos move a simulated robot
    /// standing in it, and an IMU device answers on the bus.
    #[arg(long, value_name = "FILE.toml")]
    pub(super) world: Option<PathBuf>,
    /// With --world: the bus id of the IMU device (0 to 253, not a servo's;
    /// 200 by default).
    #[arg(long = "imu-id", value_name = "ID", requires = "world",
          value_parser = clap::value_parser!(u8).range(0..=253))]
    pub(super) imu_id: Option<u8>,
}

/// `gait servos`.
#[derive(Debug, Args)]
pub(super) struct ServosCmd {
    /// The serial PORT of the servo bus, e.g. /dev/ttyUSB0.
    #[arg(long, value_name = "PORT")]
    pub(super) robot: String,
    /// Robot description whose servo map to check (the built-in hexapod by default).
    #[arg(long = "robot-file", value_name = "FILE.toml")]
    pub(super) robot_file: Option<PathBuf>,
    #[command(flatten)]
    pub(super) bus: BusArgs,
    /// Print one JSON object per servo, as an array.
    #[arg(long)]
    pub(super) json: bool,
}

/// `gait stand`.
#[derive(Debug, Args)]
pub(super) struct StandCmd {
    /// A robot description (FILE.toml; the built-in hexapod by default), or the
    /// serial PORT of the real robot's servo bus (for PCA9685 boards their I2C
    /// bus, /dev/i2c-N): stand up, hold, sit down.
    #[arg(long, value_name = "FILE.toml|FILE.urdf|PORT")]
    pub(super) robot: Option<RobotArg>,
    /// Robot mode: the robot description whose servo map and stance to use
    /// (the built-in hexapod by default).
    #[arg(long = "robot-file", value_name = "FILE.toml")]
    pub(super) robot_file: Option<PathBuf>,
    /// A world file (worlds/*.toml) to stand in, simulated; the flat floor by
    /// default.
    #[arg(long, value_name = "FILE.toml")]
    pub(super) world: Option<PathBuf>,
    /// Time to stand, in seconds.
    #[arg(long, default_value_t = 5.0, value_name = "S")]
    pub(super) seconds: f64,
    #[command(flatten)]
    pub(super) bus: BusArgs,
    /// Robot mode: on a fault, hold the last pose or turn the torque off.
    #[arg(long, value_enum, default_value = "hold")]
    pub(super) on_fault: crate::hw::robot::OnFault,
    /// Robot mode: an IMU to read while the robot holds its stance (as `gait
    /// run --imu`), to check its mounting before a walk: standing level,
    /// it should read about 0°.
    #[arg(long, value_name = "SOURCE", default_value = "none")]
    pub(super) imu: crate::hw::imu::ImuSpec,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub(super) json: bool,
}

/// Whether calibration holds the joints (the keys move them) or lets them go
/// (the user moves them by hand).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum Torque {
    On,
    Off,
}

/// `gait calibrate`.
#[derive(Debug, Args)]
pub(super) struct CalibrateCmd {
    /// The servo bus (a serial PORT such as /dev/ttyUSB0), or for PCA9685 boards
    /// the I2C bus (/dev/i2c-1).
    #[arg(long, value_name = "PORT")]
    pub(super) robot: String,
    /// The robot file to calibrate (its servo family and map). Without it the
    /// built-in hexapod's, written to -o.
    #[arg(long = "robot-file", value_name = "FILE.toml")]
    pub(super) robot_file: Option<PathBuf>,
    /// Write the calibrated robot file here instead of into --robot-file.
    #[arg(short = 'o', long = "output", value_name = "OUT.toml")]
    pub(super) output: Option<PathBuf>,
    /// Replace the file written (--robot-file itself, or an existing -o).
    #[arg(long)]
    pub(super) force: bool,
    /// on: the servos hold and the keys move them; off (the default on a serial
    /// bus): you move them by hand. PCA9685 boards: on only (no readings).
    #[arg(long, value_enum)]
    pub(super) torque: Option<Torque>,
    /// Also measure each joint's limits (as far as it goes each way), written
    /// into each leg's limits_deg.
    #[arg(long)]
    pub(super) limits: bool,
    #[command(flatten)]
    pub(super) bus: BusArgs,
}
