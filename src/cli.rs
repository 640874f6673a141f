//! The `gait` command line: arguments are parsed by clap, turned into a
//! command, run, and every error is printed once and mapped to an exit code.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use crate::error::exit;
use crate::lang;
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
    /// Check gait files: syntax, names, units, legs, support polygon and reach.
    #[command(
        after_help = "Examples:\n  gait check gaits/*.gait\n  gait check --phases gaits/tripod.gait\n\n\
        Prints the diagnostics on stderr and one line per file. Exit code 0 when no file\n\
        has errors (warnings allowed), 1 when one has, 2 when a file cannot be read."
    )]
    Check {
        /// Gait files to check.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<PathBuf>,
        /// Also print each file's compiled phase table.
        #[arg(long)]
        phases: bool,
        /// Robot description (TOML) to check against, instead of the file's `robot`.
        #[arg(long, value_name = "FILE")]
        robot: Option<PathBuf>,
        /// Override a setting of every gait, e.g. --set stride=20mm (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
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

fn plural(n: usize, word: &str) -> String {
    format!("{n} {word}{}", if n == 1 { "" } else { "s" })
}

/// `gait check`: every file is checked, each gets a summary line.
fn check(files: &[PathBuf], phases: bool, opts: &lang::Options) -> Result<(), Error> {
    let mut failed = 0;
    let mut io_error = None;
    for file in files {
        let analysis = match lang::analyze_file(file, opts) {
            Ok(a) => a,
            Err(e @ Error::Io { .. }) => {
                eprintln!("error: {e}");
                io_error = Some(e);
                continue;
            }
            Err(e) => return Err(e),
        };
        let mut err = std::io::stderr().lock();
        let _ = err.write_all(analysis.render().as_bytes());
        let (errors, warnings) = (analysis.errors(), analysis.warnings());
        if errors > 0 {
            failed += 1;
            let mut line = format!("{}: {}", file.display(), plural(errors, "error"));
            if warnings > 0 {
                line += &format!(", {}", plural(warnings, "warning"));
            }
            let _ = writeln!(err, "{line}");
        } else {
            drop(err);
            let mut line = format!("{}: ok", file.display());
            if warnings > 0 {
                line += &format!(", {}", plural(warnings, "warning"));
            }
            line.push('\n');
            if phases {
                if let Some(p) = &analysis.program {
                    line += &p.to_string();
                }
            }
            print(&line)?;
        }
    }
    match (io_error, failed) {
        (Some(e), _) => Err(Error::Reported(e.exit_code())),
        (None, 0) => Ok(()),
        (None, n) => Err(Error::Script(n)),
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Check {
            files,
            phases,
            robot,
            set,
        } => {
            let opts = lang::Options {
                robot,
                overrides: set,
            };
            check(&files, phases, &opts)
        }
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
        Err(e @ (Error::Script(_) | Error::Reported(_))) => e.exit_code(),
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}
