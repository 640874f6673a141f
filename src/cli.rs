//! The `gait` command line: arguments are parsed by clap, turned into a
//! command, run, and every error is printed once and mapped to an exit code.

use clap::Parser;

use crate::error::exit;
use crate::lang;
use crate::Error;

mod args;
mod args_drive;
mod args_robot;
mod batch;
mod calibrate;
mod check;
mod common;
mod drive;
mod import;
mod optimize;
mod robot;
mod robot_args;
mod robot_file;
mod run;
mod sweep_plan;
mod view;

pub use args::Cli;
use args::Command;
use batch::{compare, sweep, CompareArgs, SweepArgs};
use robot::{emulate, servos};

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Repl(c) => match crate::repl::main(&c.files) {
            0 => Ok(()),
            code => Err(Error::Reported(code)),
        },
        Command::Sweep(c) => sweep(
            &c.file,
            &c.vary,
            &c.set,
            c.robot,
            SweepArgs {
                launch: c.launch.launch()?,
                world: c.world.path,
                shard: c.shard,
                plan: c.plan,
                jobs: c.jobs,
                sort: c.sort,
                json: c.json,
                imu_sim: c.imu.sim(),
            },
        ),
        Command::Converge(c) => batch::converge(c),
        Command::Compare(c) => {
            let opts = lang::Options {
                robot: c.robot,
                overrides: c.set,
                source: None,
            };
            compare(
                &c.files,
                &opts,
                CompareArgs {
                    sort: c.sort,
                    paper: c.paper,
                    baseline: c.baseline,
                    write_baseline: c.write_baseline,
                    tolerance: c.tolerance,
                    json: c.json,
                    world: c.world.path,
                    imu_sim: c.imu.sim(),
                    partial: c.partial,
                    jobs: c.jobs,
                    launch: c.launch.launch()?,
                },
            )
        }
        Command::Emulate(c) => emulate(&c),
        Command::Run(c) => run::run_file(c),
        Command::Optimize(c) => optimize::optimize(c),
        Command::Import(args::ImportCmd::Openshc(c)) => import::import_openshc(&c),
        Command::Robot(args::RobotFileCmd::Show { file, overlay, svg }) => {
            robot_file::robot_show(&file, overlay.as_deref(), svg.as_deref())
        }
        Command::Robot(args::RobotFileCmd::Import {
            file,
            overlay,
            output,
        }) => robot_file::robot_import(&file, overlay.as_deref(), output.as_deref()),
        Command::Check(c) => {
            let opts = lang::Options {
                robot: c.robot,
                overrides: c.set,
                source: None,
            };
            check::check(&c.files, c.phases, &opts)
        }
        Command::Servos(c) => servos(&c.robot, c.robot_file.as_deref(), c.bus, c.json),
        Command::Stand(c) => robot::stand(c),
        Command::Calibrate(c) => calibrate::calibrate(&c),
        Command::View(c) => view::view(c),
        Command::Drive(c) => drive::drive(c),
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
            crate::errln!("error: {e}");
            e.exit_code()
        }
    }
}
