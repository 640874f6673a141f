//! `gait drive`'s arguments.

use std::path::PathBuf;

use clap::Args;

use super::args::RigArgs;
use super::robot_args::RobotArg;

/// `gait drive --help`'s end.
pub(super) const DRIVE_HELP: &str = "Examples:
  gait drive                                    # the keys, on the simulated robot
  python3 examples/cmd_vel_bridge.py | gait drive --input stdin
  gait drive gaits/tripod.gait --replay drive.jsonl --trace drive.csv
  gait drive --robot /dev/ttyUSB0 --input stdin --record drive.jsonl

Commands (JSON, one a line; each sets what it names): forward_mm_s (+y), right_mm_s
(+x), turn_deg_s (counter-clockwise), height_mm, roll_deg, pitch_deg, yaw_deg, x_mm,
y_mm (the body's pose), clearance_mm, gait (one of the file's), next_gait, stand,
sit; in a --replay script, t (s). The velocity and turn take effect at the next cycle's start,
checked against the robot's reach at the pose and scaled down until they fit; the pose
moves at once, at its rates. Each cycle is checked (and scaled down) at twice its
stride and turn against the robot's reach. With no command for 0.5 s (stdin; not the
keys) the robot stands; at the input's end (a gamepad unplugged) it stands and sits down.

Gamepad (Linux's /dev/input/jsN; the robot file's [drive] maps it): the left stick
walks, the right stick's x turns, buttons 0 stand, 1 sit, 3 next gait, 4/5 body
down/up.

Keys: arrows or w/s (forward, back) a/d (left, right), q/e (turn), space (stop),
r/f (body up, down), g (next gait), t (stand), x, Esc or Ctrl-D (sit and end).

Exit codes: 0 done, 1 a gait file that does not check (or the simulated robot fell),
2 usage, I/O or a robot fault, 130 interrupted (Ctrl-C).";

/// Where a drive's commands come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DriveInput {
    /// The terminal's keys, with a status line.
    Keys,
    /// One JSON object a line on standard input, taken as it comes.
    Stdin,
    /// A gamepad through Linux's joystick device (--gamepad), mapped by the
    /// robot file's [drive] section.
    Gamepad,
}

/// `gait drive`.
#[derive(Debug, Args)]
pub(super) struct DriveCmd {
    /// The gaits to drive (a .gait file; its first gait is walked first, and
    /// its walks are not walked). Without it: the shipped tripod, wave and
    /// ripple.
    #[arg(value_name = "GAIT_FILE")]
    pub(super) file: Option<PathBuf>,
    /// Where the commands come from: keys (the default at a terminal), stdin
    /// (JSON lines; the default otherwise) or gamepad (--gamepad).
    #[arg(long, value_enum)]
    pub(super) input: Option<DriveInput>,
    /// --input gamepad: the pad's joystick device (/dev/input/js0 by default).
    #[arg(long, value_name = "DEVICE")]
    pub(super) gamepad: Option<PathBuf>,
    /// Drive from a script of timed commands (one JSON object a line with its
    /// `t`, as --record writes; `-` for standard input), as fast as the
    /// simulation goes; in robot mode at the robot's pace.
    #[arg(long, value_name = "COMMANDS.jsonl", conflicts_with = "input")]
    pub(super) replay: Option<PathBuf>,
    /// Write every command taken, with the time it took effect, as a script
    /// --replay reproduces bit for bit (an existing file is replaced).
    #[arg(long, value_name = "OUT.jsonl")]
    pub(super) record: Option<PathBuf>,
    /// Override a setting of every gait, e.g. --set kx=0.1 (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub(super) set: Vec<String>,
    /// A robot description (FILE.toml or FILE.urdf) instead of the file's
    /// `robot`, or the serial PORT of the real robot's bus (robot mode).
    #[arg(long, value_name = "FILE.toml|FILE.urdf|PORT")]
    pub(super) robot: Option<RobotArg>,
    /// Robot mode: the robot description instead of the file's `robot`.
    #[arg(long = "robot-file", value_name = "FILE.toml")]
    pub(super) robot_file: Option<PathBuf>,
    #[command(flatten)]
    pub(super) rig: RigArgs,
    /// Print the result as JSON: gait run's, and `drive` (the commands taken and
    /// refused, the cycles, the trunk's end).
    #[arg(long)]
    pub(super) json: bool,
    /// Write one CSV row per control period (as gait run's).
    #[arg(long, value_name = "OUT.csv")]
    pub(super) trace: Option<PathBuf>,
    /// Write the drive as one HTML page to watch in a browser (as gait run's).
    #[arg(long, value_name = "OUT.html")]
    pub(super) view: Option<PathBuf>,
}
