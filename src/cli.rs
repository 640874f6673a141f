//! The `gait` command line: arguments are parsed by clap, turned into a
//! command, run, and every error is printed once and mapped to an exit code.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use crate::error::exit;
use crate::robot::{Robot, SimSettings};
use crate::Error;

#[derive(Debug, Parser)]
#[command(
    name = "gait",
    version,
    about = "A gait scripting interpreter for six-legged robots, balanced by an ODE model",
    after_help = "Exit codes: 0 success; 1 the gait program has errors or the walk failed; \
                  2 usage, I/O, robot file or hardware error."
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Stand the robot in simulation and report how well it holds its stance.
    #[command(after_help = "Example:\n  gait stand --seconds 10 --json\n\n\
        JSON fields: robot, seconds, trunk_height_mm {nominal, start, settled, min, max, end},\n\
        feet_in_contact, max_tilt_deg, max_joint_error_mm (see README).")]
    Stand {
        /// Robot description (TOML); the built-in hexapod by default.
        #[arg(long, value_name = "FILE")]
        robot: Option<PathBuf>,
        /// Simulated time to stand, in seconds.
        #[arg(long, default_value_t = 5.0, value_name = "S")]
        seconds: f64,
        /// Print the result as one JSON object.
        #[arg(long)]
        json: bool,
    },
}

fn load_robot(path: Option<&Path>) -> Result<Robot, Error> {
    match path {
        Some(p) => Ok(Robot::load(p)?),
        None => Ok(Robot::default_hexapod()),
    }
}

/// Writes to stdout; a closed pipe (`gait … | head`) is not an error.
fn print(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::Io {
            path: PathBuf::from("<stdout>"),
            error: e,
        }),
        _ => Ok(()),
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Stand {
            robot,
            seconds,
            json,
        } => {
            let robot = load_robot(robot.as_deref())?;
            let report = crate::stand::stand(&robot, &SimSettings::default(), seconds)?;
            if json {
                let mut s = serde_json::to_string(&report).expect("report serialises");
                s.push('\n');
                print(&s)
            } else {
                print(&report.to_text())
            }
        }
    }
}

/// Runs the CLI with the process arguments and returns the exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() {
                exit::USAGE_IO_HARDWARE
            } else {
                exit::OK
            };
            let _ = e.print();
            return code;
        }
    };
    match run(cli) {
        Ok(()) => exit::OK,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}
