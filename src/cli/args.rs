//! The command line as clap parses it: one `Args` struct per subcommand.
//! What the values mean is checked where they are used (cli.rs and its
//! rooms), once, into the types the commands take.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use super::common::load_world;
use crate::rig::Config;
use crate::Error;

pub(super) use super::robot_args::{BusArgs, RobotArg};

#[derive(Debug, Parser)]
#[command(
    name = "gait",
    version,
    about = "A gait scripting interpreter for six-legged robots, balanced by an ODE model",
    after_help = "Exit codes: 0 success; 1 the gait program has errors or the walk failed; \
                  2 usage, I/O, robot or world file, or hardware error; 130 stopped by \
                  Ctrl-C or SIGTERM (what was done is kept)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub(super) command: Command,
}

#[derive(Debug, Subcommand)]
pub(super) enum Command {
    /// Check gait files: syntax, names, units, legs, support polygon and reach.
    #[command(
        after_help = "Examples:\n  gait check gaits/*.gait\n  gait check --phases gaits/tripod.gait\n\n\
        Prints the diagnostics on stderr and one line per file. Exit code 0 when no file\n\
        has errors (warnings allowed), 1 when one has, 2 when a file cannot be read."
    )]
    Check(CheckCmd),
    /// Run a gait program on the simulated robot (or the real one) and print Table 2 per walk.
    #[command(after_help = "Examples:\n  gait run gaits/tripod.gait\n  \
        gait run gaits/tripod.gait --set kx=0.1 --json\n  \
        gait run gaits/tripod.gait --trace tripod.csv --plot tripod.svg --profile\n\n\
        The robot stands up, runs the program, and holds each walk's last stance for\n\
        `settle` before measuring its distance. Exit code 1 when the gait file has\n\
        errors or the simulated robot falls (the trace is still written), 2 for usage,\n\
        I/O or hardware, and in robot mode (--robot PORT) for every fault: the bus, a servo,\n\
        the IMU, the model falling (the servos hold, or go limp); 130 for Ctrl-C or\n\
        SIGTERM (the walks so far printed, the outputs kept).\n\
        JSON schema: see the README.")]
    Run(RunCmd),
    /// Run several gait programs and compare their walks, in Table 2's layout.
    #[command(
        after_help = "Examples:\n  gait compare gaits/tripod.gait gaits/standard-tripod.gait --paper\n  \
        gait compare gaits/*.gait --write-baseline base.json\n  \
        gait compare gaits/*.gait --baseline base.json --tolerance 2\n  \
        gait compare shard-0.jsonl shard-1.jsonl      (merge `gait sweep --json` shards)\n\n\
        With --baseline, exits 1 and names every metric that drifted past the tolerance,\n\
        every walk of the baseline that did not run (missing:) and every walk run that is\n\
        not in it (new:). Walks match by gait and file name, however the path is typed.\n\
        Shards of another sweep, or a shard missing (named), are exit 2 (--partial: merge\n\
        what there is). --launcher: docs/CLUSTER.md."
    )]
    Compare(CompareCmd),
    /// Run one gait file over every combination of some settings' values, in parallel.
    #[command(
        after_help = "Examples:\n  gait sweep gaits/tripod.gait --vary kx=0.02,0.05,0.1 --vary ky=0.02,0.05,0.1\n  \
        gait sweep gaits/tripod.gait --vary stride=20mm..40mm/5 --json > stride.jsonl\n  \
        gait sweep gaits/tripod.gait --vary kx=0.01..0.15/15 --shard $SLURM_ARRAY_TASK_ID/8 --json > kx-$SLURM_ARRAY_TASK_ID.jsonl\n  \
        gait compare kx-*.jsonl\n  \
        gait sweep gaits/tripod.gait --vary kx=0.01..0.15/15 --plan 8 > kx.sbatch   (a Slurm array job)\n  \
        salloc -n 16 gait sweep gaits/tripod.gait --vary kx=0.01..0.15/15 --jobs 16 --launcher \"srun --exclusive -N1 -n1 -c1\"\n\n\
        Variant k (from 0, the first --vary varying slowest) runs on shard k mod N.\n\
        Every variant is checked before any runs: exit 1 if one has errors. A variant\n\
        that falls is a result (FELL in the table, \"fell\" in its JSON), not a failure.\n\
        JSON: one line per variant, {index, label, set, walks, variants, sweep, shard?,\n\
        fault?, error?}. A child the launcher lost is retried --retries times, then its\n\
        variant failed with the reason (exit 1). docs/CLUSTER.md."
    )]
    Sweep(SweepCmd),
    /// Tune a gait's numbers (CMA-ES) to minimise a metric under constraints, in parallel.
    #[command(
        after_help = "Example:\n  gait optimize gaits/tripod.gait --param stride=20mm..60mm --param transition=0.25s..1s \\\n    \
        --param clearance=10mm..40mm --param kx=0..0.15 --param ky=0..0.15 \\\n    \
        --minimize cost_of_transport --subject-to \"velocity_mm_s >= 10\" \\\n    \
        --subject-to \"min_stability_margin_mm >= 20\" --budget 300 --log tripod.jsonl \\\n    \
        --write tripod-best.gait --plot convergence.svg\n\n\
        Parameters: any number setting (NAME=LO..HI, with the setting's unit) and the\n\
        duration of a gait's phase ([GAIT.]phaseN=LO..HI, N from 1). Every variant is the\n\
        file with the values written in, run in a child `gait run` (a world each, with\n\
        --world); a walk that falls, a run that fails and a broken constraint make a\n\
        variant infeasible: it ranks after every feasible one, the less infeasible first.\n\
        Deterministic for a seed: the same variants, the same best, at any --jobs.\n\
        --log writes one JSON line per evaluation; --resume LOG reruns the same search,\n\
        taking the evaluations the log holds instead of running them, and goes on\n\
        appending to it. Ctrl-C stops after the running evaluations, keeps the log,\n\
        prints the best so far (and writes --write, --plot) and exits with 130.\n\
        --launcher \"srun --exclusive -N1 -n1 -c1\" --jobs $SLURM_NTASKS runs the children\n\
        through srun, the same search bit for bit (docs/CLUSTER.md).\n\
        Exit codes: 0 done; 1 the file has errors, or no variant met the constraints;\n\
        2 usage or I/O error; 130 interrupted."
    )]
    Optimize(OptimizeCmd),
    /// Robot descriptions: `gait robot show FILE` prints one, `gait robot import FILE.urdf` writes its TOML.
    #[command(subcommand)]
    Robot(RobotFileCmd),
    /// Import other people's gaits: `gait import openshc GAIT.yaml` prints a .gait file.
    #[command(subcommand)]
    Import(ImportCmd),
    /// A convergence study of the physics settings: every metric of each file over
    /// physics steps × solver iterations, against the exact solver at the smallest step.
    #[command(
        after_help = "Examples:\n  gait converge gaits/tripod.gait gaits/quadruped.gait gaits/pentapod.gait\n  \
        gait converge gaits/tripod.gait --dt 5,2.5,1 --iterations 10,20 --reference-dt 0.25\n\n\
        Each cell runs in its own process (`gait run --json`), --jobs at a time. The table\n\
        (Markdown) gives each metric with its difference from the reference in percent,\n\
        the contact changes beside the swings' share (two per swing), the run's wall time\n\
        and real-time factor. Wall times are of whole processes on a shared machine: take\n\
        speed claims from `gait run --profile` or farm-bench. Exit 1 if a cell could not run\n\
        (with --launcher, after its retries: docs/CLUSTER.md).\n\
        JSON: one line per walk and cell, {gait, file, cell, fell, values, diff_pct, ...}."
    )]
    Converge(ConvergeCmd),
    /// Explore and edit gaits at a prompt (or run a script piped to stdin).
    #[command(
        after_help = "Examples:\n  gait repl gaits/tripod.gait\n  gait repl < session.txt\n\n\
        Type statements of the language, `walk GAIT N cycles`, or commands (`:help`).\n\
        History is kept in $GAIT_HISTORY, else $XDG_DATA_HOME/gaitscript/history\n\
        (~/.local/share/gaitscript/history). With stdin piped, the exit code is 1 if\n\
        any input failed."
    )]
    Repl(ReplCmd),
    /// Emulate the robot's servo bus (AX-12s, or --family F) on a pseudo-terminal, to try robot mode.
    #[command(
        after_help = "Examples:\n  gait emulate --link /tmp/hexapod --stats bus.json &\n  \
        gait run gaits/tripod.gait --robot /tmp/hexapod\n  \
        gait emulate --link /tmp/x --family xl430 &\n  \
        gait run gaits/tripod.gait --robot /tmp/x --robot-file robots/hexapod-xl430.toml\n\n\
        Families: ax12 (Protocol 1.0), xl430, xm430, xl330 (Protocol 2.0), sts3215, scs0009\n\
        (Feetech); the robot file's servo.family by default.\n\n\
        Faults (repeatable): KIND[:id=N][:after=SECONDS], KIND one of drop (no reply),\n\
        corrupt (bad checksums), short (a data byte missing), delay (200 ms late, or\n\
        delay:ms=N for N ms: past the client's --bus-timeout and its 3 tries),\n\
        overload, overheat, voltage (error bits), disappear (close the link, no id), stuck\n\
        (stop moving, no error bit); N a servo of the robot (or, with --world, the IMU),\n\
        every servo without; SECONDS 0 or more after the first packet. Runs until Ctrl-C\n\
        or SIGTERM, then writes --stats.\n\n\
        With --world, the servos are a simulated robot's standing in that world (its\n\
        ground, payload and faults; 5 ms physics steps in real time): their positions\n\
        and loads are the plant's, and an IMU device on the bus (id 200, --imu-id)\n\
        answers with its trunk's roll and pitch, read with --imu bus:\n  \
        gait emulate --link /tmp/hexapod --world worlds/slope-8-uphill.toml &\n  \
        gait run gaits/tripod.gait --robot /tmp/hexapod --imu bus"
    )]
    Emulate(EmulateCmd),
    /// Watch a trace (`gait run --trace`) in a browser: writes one self-contained HTML page.
    #[command(
        after_help = "Examples:\n  gait run gaits/tripod.gait --trace tripod.csv\n  gait view tripod.csv\n  \
        gait view tripod.csv -o walk.html --robot robots/phantomx.toml --world worlds/steps-2cm.toml\n\n\
        Writes TRACE.html beside the trace, or -o OUT.html; without -o an existing page is\n\
        not replaced. The robot must be the one the trace was recorded with (its legs are\n\
        drawn from the trace's joint angles): a trace whose feet are not where this robot's\n\
        legs put them is refused, and so is one whose feet do not stand on the world's\n\
        ground. Exit code 2 for a file that is not a trace, a truncated one, one with a\n\
        number that is not finite (NaN or inf), another robot's or world's, or an I/O error."
    )]
    View(ViewCmd),
    /// List the servos on the real robot's bus, against the robot file's servo map.
    #[command(after_help = "Example:\n  gait servos --robot /dev/ttyUSB0\n\n\
        Reads each mapped servo's control table (changing nothing): model, firmware,\n\
        position (ticks and the joint's angle), supply voltage, temperature, torque.\n\
        Exit code 2 when a servo does not answer, reports an error bit or is not a\n\
        model of the robot file's servo.family; notes (a position outside the joint\n\
        limits, a supply outside the family's range, a servo at its temperature limit)\n\
        do not change it. PWM servos on PCA9685 boards\n\
        (servo.family = \"pca9685\") give no readings: exit code 2.")]
    Servos(ServosCmd),
    /// Stand the robot (simulated, or real with --robot PORT) and report how it holds its stance.
    #[command(after_help = "Example:\n  gait stand --seconds 10 --json\n\n\
        JSON fields: robot, world, seconds, trunk_height_mm {nominal, start, settled, min, max, end},\n\
        feet_in_contact, max_tilt_deg, max_joint_error_mm (see README). In robot mode\n\
        (--robot PORT): robot, port, seconds, link (the bus's traffic and readings; on\n\
        PCA9685 boards the I2C writes, none read),\n\
        imu (roll_deg, pitch_deg, max_deg with --imu, else null).\n\
        Exit code 2 for a fault in robot mode (the servos hold, or go limp).")]
    Stand(StandCmd),
    /// Calibrate a new robot's servos: each joint's zero, the way it turns and (with
    /// --limits) how far it goes, written into the robot file.
    #[command(
        after_help = "Examples:\n  gait calibrate --robot /dev/ttyUSB0 --robot-file robots/mine.toml --force\n  \
        gait calibrate --robot /dev/ttyUSB0 --robot-file robots/mine.toml -o robots/mine-calibrated.toml --torque on\n\n\
        Put the robot on a stand, its legs free. One joint at a time: move it to its zero\n\
        (coxa straight out along the leg's yaw, femur level, tibia straight on from the\n\
        femur) and press Enter, then a little the positive way (coxa counter-clockwise\n\
        seen from above, femur and tibia up) and Enter. With --torque off (the default on a\n\
        serial bus) you move the joint by hand; with --torque on the keys do: + or - a\n\
        tick, ++ or -- ten, +N or -N, then Enter. s skips a joint (its numbers stay), q stops (what was\n\
        measured is written). PCA9685 channels have no readings: the keys set the pulse.\n\
        The offsets, signs (and limits) go into the robot file, comments kept, written\n\
        atomically; an existing file is replaced only with --force. The torque is off at\n\
        the end. Exit code 2 for a bus fault or a file that cannot be written, 130 for\n\
        Ctrl-C (what was measured is written)."
    )]
    Calibrate(CalibrateCmd),
    /// Steer the balanced walk live: from the keys, a gamepad, or JSON lines on stdin (docs/DRIVE.md).
    #[command(after_help = super::args_drive::DRIVE_HELP)]
    Drive(super::args_drive::DriveCmd),
}

/// `gait check`.
#[derive(Debug, Args)]
pub(super) struct CheckCmd {
    /// Gait files to check.
    #[arg(required = true, value_name = "FILE")]
    pub(super) files: Vec<PathBuf>,
    /// Also print each file's compiled phase table.
    #[arg(long)]
    pub(super) phases: bool,
    /// Robot description (TOML) to check against, instead of the file's `robot`.
    #[arg(long, value_name = "FILE")]
    pub(super) robot: Option<PathBuf>,
    /// Override a setting of every gait, e.g. --set stride=20mm (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub(super) set: Vec<String>,
}

/// `gait run`.
#[derive(Debug, Args)]
pub(super) struct RunCmd {
    /// The gait program.
    #[arg(value_name = "FILE")]
    pub(super) file: PathBuf,
    /// Override a setting of every gait, e.g. --set kx=0.1 (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub(super) set: Vec<String>,
    /// A robot description (a FILE.toml, or a FILE.urdf imported: docs/ROBOTS.md),
    /// instead of the file's `robot`, or the serial PORT of the real robot's servo
    /// bus (robot mode, e.g. /dev/ttyUSB0; for PCA9685 boards, servo.family =
    /// "pca9685", their I2C bus, e.g. /dev/i2c-1).
    #[arg(long, value_name = "FILE.toml|FILE.urdf|PORT")]
    pub(super) robot: Option<RobotArg>,
    /// Robot mode: the robot description (servo family, map, stance) instead of
    /// the file's `robot`, as --robot FILE.toml gives it in simulation.
    #[arg(long = "robot-file", value_name = "FILE.toml")]
    pub(super) robot_file: Option<PathBuf>,
    #[command(flatten)]
    pub(super) rig: RigArgs,
    /// Read the program's text from this file instead, as if it were FILE's
    /// (its `use` and `robot` paths from FILE's folder): gait optimize's
    /// variants of FILE.
    #[arg(long, value_name = "VARIANT.gait", hide = true)]
    pub(super) source: Option<PathBuf>,
    /// A batch command's child run (batch::child): stop, as at Ctrl-C, when
    /// the standard input closes (the parent stopped it, or is gone).
    #[arg(long, hide = true)]
    pub(super) child: bool,
    /// Robot mode: after the walk, print the control period's timing on stderr:
    /// how late periods started (median, 99th percentile, largest) and overruns.
    #[arg(long)]
    pub(super) stats: bool,
    /// Print the result as JSON.
    #[arg(long)]
    pub(super) json: bool,
    /// Write one CSV row per control period, as the run goes (an existing file
    /// is replaced at the end, through a temporary file).
    #[arg(long, value_name = "OUT.csv")]
    pub(super) trace: Option<PathBuf>,
    /// Write an SVG plot of the error over each walk and over one cycle, each
    /// above a footfall diagram (when each foot was on the ground; an existing
    /// file is replaced).
    #[arg(long, value_name = "OUT.svg")]
    pub(super) plot: Option<PathBuf>,
    /// Write the walk as one self-contained HTML page to watch in a browser:
    /// top and side views, a timeline, the error, the footfalls and a servo's
    /// angles (in robot mode, also as read on the bus) (docs/VIEW.md; an
    /// existing file is replaced).
    #[arg(long, value_name = "OUT.html")]
    pub(super) view: Option<PathBuf>,
    /// Print the time spent in collision, step, power sampling, control, trace and
    /// output, the real-time factor and the peak memory.
    #[arg(long)]
    pub(super) profile: bool,
}

/// What `gait run` and `gait drive` walk the model beside: a world (and its
/// plant), or the robot's bus, and the IMU.
#[derive(Debug, Args)]
pub(super) struct RigArgs {
    #[command(flatten)]
    pub(super) world: WorldArg,
    /// Put the world in a plant beside the model (as a world with `plant =
    /// true`): the controller's model stays on the flat floor and sees of the
    /// plant its servos and, with --imu sim, its IMU.
    #[arg(long)]
    pub(super) plant: bool,
    #[command(flatten)]
    pub(super) bus: BusArgs,
    /// Robot mode: on a fault, hold the last pose or turn the torque off.
    #[arg(long, value_enum, default_value = "hold")]
    pub(super) on_fault: crate::hw::robot::OnFault,
    /// Robot mode: run the control loop in SCHED_FIFO with the memory locked.
    /// Where the system refuses, `try` (the default) says why and goes on;
    /// `require` stops before anything moves (exit 2).
    #[arg(long, value_enum, value_name = "MODE", num_args = 0..=1, require_equals = true,
          default_missing_value = "try")]
    pub(super) realtime: Option<crate::hw::realtime::Realtime>,
    /// Where the trunk's measured roll and pitch come from (step 1): none (the
    /// model's own), sim (an IMU simulated on the model), bus[:ID] (robot mode:
    /// an IMU device on the servo bus, id 200 by default, as `gait emulate
    /// --world` serves), or an MPU on Linux I2C, mpu6050:/dev/i2c-N[@0xAA] or
    /// mpu9150:... (a build with --features mpu).
    #[arg(long, value_name = "SOURCE", default_value = "none")]
    pub(super) imu: crate::hw::imu::ImuSpec,
}

impl RigArgs {
    /// The run's configuration: the world, the plant, the bus on `port`
    /// (robot mode), the IMU, the profile.
    pub(super) fn config(&self, port: Option<String>, profile: bool) -> Result<Config, Error> {
        let world = load_world(self.world.path.as_deref())?;
        let bus = port.map(|port| crate::rig::BusConfig {
            port,
            baud: self.bus.baud,
            timeout: self.bus.timeout(),
            on_fault: self.on_fault,
            realtime: self.realtime,
        });
        Config::new(
            world,
            self.world.path.is_some(),
            self.plant,
            bus,
            self.imu.clone(),
            profile,
        )
    }
}

/// `gait view`.
#[derive(Debug, Args)]
pub(super) struct ViewCmd {
    /// The trace (`gait run --trace`, `:trace` in the REPL).
    #[arg(value_name = "TRACE.csv")]
    pub(super) trace: PathBuf,
    /// The page to write (replaced if it exists); TRACE.html by default, never replaced.
    #[arg(short, long, value_name = "OUT.html")]
    pub(super) output: Option<PathBuf>,
    /// The robot the trace was recorded with (a FILE.toml or FILE.urdf); the default hexapod.
    #[arg(long, value_name = "FILE.toml|FILE.urdf")]
    pub(super) robot: Option<PathBuf>,
    /// The world the trace was recorded in (worlds/*.toml), for its ground; the
    /// flat floor by default. Its payload and faults are not drawn.
    #[arg(long, value_name = "FILE.toml")]
    pub(super) world: Option<PathBuf>,
    /// The rough ground's seed the walk had (`--set seed=N`), if not the world file's.
    #[arg(long, value_name = "N")]
    pub(super) seed: Option<u64>,
}

/// `--world`, for the commands that walk the simulated robot.
#[derive(Debug, Args)]
pub(super) struct WorldArg {
    /// A world file (worlds/*.toml): the ground, a payload, plant faults; the
    /// flat floor by default.
    #[arg(long = "world", value_name = "FILE.toml")]
    pub(super) path: Option<PathBuf>,
}

/// `--imu` for the commands whose children walk the simulated robot.
#[derive(Debug, Args)]
pub(super) struct SimImuArg {
    /// Where each run's trunk roll and pitch come from (step 1): none (the
    /// model's own) or sim (an IMU simulated on the model; with a plant
    /// world, the plant's IMU, with the world's bias and noise).
    #[arg(long = "imu", value_enum, default_value = "none")]
    pub(super) imu: SimImu,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum SimImu {
    None,
    Sim,
}

impl SimImuArg {
    /// Whether the children run with `--imu sim`.
    pub(super) fn sim(&self) -> bool {
        self.imu == SimImu::Sim
    }
}

/// `--launcher` and `--retries`, for the commands whose children may run
/// past this machine (docs/CLUSTER.md).
#[derive(Debug, Args)]
pub(super) struct LaunchArg {
    /// Start every child run through this command, e.g. "srun --exclusive -N1
    /// -n1 -c1" inside a Slurm allocation: its words (split as the shell splits
    /// them, nothing expanded), then the child's `gait run ...`. --jobs is then
    /// the children in flight, not this machine's cores (docs/CLUSTER.md).
    #[arg(long, value_name = "\"CMD ...\"")]
    pub(super) launcher: Option<String>,
    /// With --launcher: how many times a child that the launcher lost (no
    /// result: the node died, the step was cancelled, the launcher failed) is
    /// started again before it counts as failed, with its reason [default: 2].
    #[arg(long, value_name = "N", requires = "launcher")]
    pub(super) retries: Option<u32>,
}

/// `gait compare`.
#[derive(Debug, Args)]
pub(super) struct CompareCmd {
    /// Gait programs to run (each in its own simulation, in parallel), and
    /// `gait sweep --json` outputs (.jsonl) to read, in variant order.
    #[arg(required = true, value_name = "FILE")]
    pub(super) files: Vec<PathBuf>,
    /// Put the paper's measured Table 2 rows beside the simulated ones.
    #[arg(long)]
    pub(super) paper: bool,
    /// Compare every metric with this stored baseline.
    #[arg(long, value_name = "FILE")]
    pub(super) baseline: Option<PathBuf>,
    /// Store the walks as a baseline (replacing FILE, through a temporary file).
    #[arg(long, value_name = "FILE")]
    pub(super) write_baseline: Option<PathBuf>,
    /// Allowed drift from the baseline, in percent of each metric.
    #[arg(long, default_value_t = 5.0, value_name = "PCT")]
    pub(super) tolerance: f64,
    /// Print the walks as JSON (as `gait run --json`, all files together).
    #[arg(long)]
    pub(super) json: bool,
    /// Merge the `.jsonl` shards given even if some of the sweep's variants
    /// are in none of them (warned of, by shard), instead of refusing.
    #[arg(long)]
    pub(super) partial: bool,
    /// Runs at a time (default: one per core).
    #[arg(long, value_name = "N")]
    pub(super) jobs: Option<usize>,
    #[command(flatten)]
    pub(super) launch: LaunchArg,
    /// Order the walks by a metric, e.g. mean_error_mm (`-` first: descending;
    /// walks that fell come last).
    #[arg(long, value_name = "[-]METRIC", allow_hyphen_values = true)]
    pub(super) sort: Option<crate::batch::compare::SortKey>,
    /// Override a setting of every gait (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub(super) set: Vec<String>,
    /// Robot description (TOML), instead of each file's `robot`.
    #[arg(long, value_name = "FILE")]
    pub(super) robot: Option<PathBuf>,
    #[command(flatten)]
    pub(super) world: WorldArg,
    #[command(flatten)]
    pub(super) imu: SimImuArg,
}

/// `gait sweep`.
#[derive(Debug, Args)]
pub(super) struct SweepCmd {
    /// The gait program.
    #[arg(value_name = "FILE")]
    pub(super) file: PathBuf,
    /// A setting and its values: NAME=V1,V2,... or NAME=FROM..TO/COUNT (repeatable).
    #[arg(long = "vary", value_name = "NAME=VALUES", required = true)]
    pub(super) vary: Vec<crate::batch::sweep::Axis>,
    /// Override a setting in every variant (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub(super) set: Vec<String>,
    /// Robot description (TOML), instead of the file's `robot`.
    #[arg(long, value_name = "FILE")]
    pub(super) robot: Option<PathBuf>,
    #[command(flatten)]
    pub(super) world: WorldArg,
    #[command(flatten)]
    pub(super) imu: SimImuArg,
    /// Run only shard I of N (0 <= I < N): the variants k with k mod N = I.
    #[arg(long, value_name = "I/N", default_value = "0/1")]
    pub(super) shard: crate::batch::sweep::Shard,
    /// Run nothing: check every variant, then print a Slurm array job of N
    /// shards (an sbatch script, one task a shard, --jobs CPUs each; N at most
    /// the count of variants) and, on stderr, the count of variants.
    #[arg(long, value_name = "N", conflicts_with_all = ["shard", "json", "sort", "launcher"])]
    pub(super) plan: Option<usize>,
    /// Runs at a time (default: one per core).
    #[arg(long, value_name = "N")]
    pub(super) jobs: Option<usize>,
    #[command(flatten)]
    pub(super) launch: LaunchArg,
    /// Order the table by a metric, e.g. mean_error_mm (`-` first: descending;
    /// walks that fell come last). JSON lines stay in variant order.
    #[arg(long, value_name = "[-]METRIC", allow_hyphen_values = true)]
    pub(super) sort: Option<crate::batch::compare::SortKey>,
    /// Print one JSON line per variant instead of the table.
    #[arg(long)]
    pub(super) json: bool,
}

/// `gait robot`.
#[derive(Debug, Subcommand)]
pub(super) enum RobotFileCmd {
    /// Print a robot (FILE.toml, or a FILE.urdf imported) as gaitscript sees it.
    #[command(
        after_help = "Example:\n  gait robot show robots/hexapod.toml\n  gait robot show ../shared/real/pexod/pexod.urdf\n\n\
        A URDF's NAME.overlay.toml beside it is merged in, as with --robot FILE.urdf.\n\
        Exit 2 for a robot file or URDF that cannot be used (the element named)."
    )]
    Show {
        #[arg(value_name = "FILE.toml|FILE.urdf")]
        file: PathBuf,
        /// A TOML overlay over a URDF's import (instead of NAME.overlay.toml).
        #[arg(long, value_name = "O.toml")]
        overlay: Option<PathBuf>,
        /// Also draw the robot in its stance, from above and from the side (SVG).
        #[arg(long, value_name = "OUT.svg")]
        svg: Option<PathBuf>,
    },
    /// Write a URDF's robot description as TOML (stdout, or -o FILE).
    #[command(
        after_help = "Example:\n  gait robot import pexod.urdf -o robots/my-pexod.toml\n\n\
        Six chains of three revolute joints from the base link become legs 1-6\n\
        (clockwise from the front right, ROS's x forward / y left turned to our x\n\
        right / y forward); lengths from the joint origins, the foot from the tibia's\n\
        collision sphere, masses from <inertial>, limits, effort and velocity from\n\
        <limit>. What had to be guessed (the stance, servo ids, the servo's\n\
        electrics) is printed as notes on stderr; --overlay O.toml sets it."
    )]
    Import {
        #[arg(value_name = "FILE.urdf")]
        file: PathBuf,
        /// A TOML overlay merged over the import, table by table.
        #[arg(long, value_name = "O.toml")]
        overlay: Option<PathBuf>,
        /// Write the TOML here (replaced if it exists) instead of stdout.
        #[arg(short = 'o', long = "output", value_name = "OUT.toml")]
        output: Option<PathBuf>,
    },
}

/// `gait import`.
#[derive(Debug, Subcommand)]
pub(super) enum ImportCmd {
    /// OpenSHC's gait.yaml (syropod_highlevel_controller): its gaits as a .gait file on stdout.
    #[command(
        after_help = "Example:\n  gait import openshc gait.yaml --gait tripod_gait > openshc-tripod.gait\n  \
        gait run openshc-tripod.gait\n\n\
        OpenSHC's legs AR, BR, CR, CL, BL, AL are legs 1-6. A step is stance_phase +\n\
        swing_phase units; leg i's swing starts stance_phase / 2 - offset_multiplier[i] x\n\
        phase_offset units into it and lasts 1 / step_frequency s, whole: a gait with a\n\
        swing under way at every moment (OpenSHC's ripple) has it cross the cycle's end,\n\
        put down early in the next (a comment in the file). Exit 2 for a file that is not an\n\
        OpenSHC gait file (the field named). The file made is checked as `gait check`\n\
        checks it; one that does not check is not printed: its errors on stderr, exit 1."
    )]
    Openshc(OpenshcCmd),
}

/// `gait import openshc`.
#[derive(Debug, Args)]
pub(super) struct OpenshcCmd {
    /// OpenSHC's gait file (config/gait.yaml).
    #[arg(value_name = "GAIT.yaml")]
    pub(super) file: PathBuf,
    /// Only this gait (its key, e.g. tripod_gait, or without `_gait`); all by default.
    #[arg(long, value_name = "NAME")]
    pub(super) gait: Option<String>,
    /// OpenSHC's step_frequency, Hz: a swing lasts 1 / f s (OpenSHC's default 1).
    #[arg(long, default_value_t = crate::import::openshc::DEFAULT_STEP_FREQUENCY, value_name = "HZ", allow_negative_numbers = true)]
    pub(super) step_frequency: f64,
    /// The stride written into each gait, mm (above 0).
    #[arg(
        long,
        default_value_t = 30.0,
        value_name = "MM",
        allow_negative_numbers = true
    )]
    pub(super) stride: f64,
    /// The swing height written as each gait's clearance, mm (OpenSHC's default 20).
    #[arg(
        long,
        default_value_t = 20.0,
        value_name = "MM",
        allow_negative_numbers = true
    )]
    pub(super) clearance: f64,
    /// Cycles each gait's `walk` takes.
    #[arg(long, default_value_t = 5, value_name = "N")]
    pub(super) cycles: u32,
}

/// `gait optimize`.
#[derive(Debug, Args)]
pub(super) struct OptimizeCmd {
    /// The gait program to tune.
    #[arg(value_name = "FILE")]
    pub(super) file: PathBuf,
    /// A parameter and its bounds: NAME=LO..HI (repeatable).
    #[arg(long = "param", value_name = "NAME=LO..HI", required = true)]
    pub(super) params: Vec<crate::batch::optimize::Param>,
    /// The metric to minimise (as in --json, e.g. cost_of_transport).
    #[arg(long, value_name = "METRIC")]
    pub(super) minimize: String,
    /// A constraint every world's walks must keep: "METRIC >= X" or
    /// "METRIC <= X" (repeatable).
    #[arg(long = "subject-to", value_name = "\"METRIC >= X\"")]
    pub(super) subject_to: Vec<crate::batch::optimize::Constraint>,
    /// Evaluations at most (whole CMA-ES generations).
    #[arg(long, default_value_t = 100, value_name = "N")]
    pub(super) budget: usize,
    /// The search's seed.
    #[arg(long, default_value_t = 1, value_name = "S")]
    pub(super) seed: u64,
    /// Runs at a time (default: one per core).
    #[arg(long, value_name = "N")]
    pub(super) jobs: Option<usize>,
    #[command(flatten)]
    pub(super) launch: LaunchArg,
    /// A world to walk every variant in (repeatable; the flat floor by default).
    #[arg(long = "world", value_name = "FILE.toml")]
    pub(super) worlds: Vec<PathBuf>,
    #[command(flatten)]
    pub(super) imu: SimImuArg,
    /// With several worlds: the objective is their mean or their worst.
    #[arg(long, value_enum, default_value = "mean")]
    pub(super) aggregate: crate::batch::optimize::Aggregate,
    /// Robot description (TOML), instead of the file's `robot`.
    #[arg(long, value_name = "FILE")]
    pub(super) robot: Option<PathBuf>,
    /// Write every evaluation to this JSON-lines log (refused if it exists:
    /// --resume it).
    #[arg(long, value_name = "LOG.jsonl")]
    pub(super) log: Option<PathBuf>,
    /// Go on with the search a log holds, appending to it.
    #[arg(long, value_name = "LOG.jsonl", conflicts_with = "log")]
    pub(super) resume: Option<PathBuf>,
    /// Write the best variant's file here (replaced if it exists; never FILE).
    #[arg(long, value_name = "BEST.gait")]
    pub(super) write: Option<PathBuf>,
    /// Draw the objective per evaluation and the best so far, as SVG.
    #[arg(long, value_name = "OUT.svg")]
    pub(super) plot: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub(super) json: bool,
}

/// `gait converge`.
#[derive(Debug, Args)]
pub(super) struct ConvergeCmd {
    /// Gait programs to study.
    #[arg(required = true, value_name = "FILE")]
    pub(super) files: Vec<PathBuf>,
    /// Physics steps, ms.
    #[arg(long, value_delimiter = ',', value_name = "MS,...", default_values_t = [5.0, 2.5, 2.0, 1.0, 0.5, 0.25, 0.125])]
    pub(super) dt: Vec<f64>,
    /// QuickStep iterations, or `exact` for ODE's exact stepper (dWorldStep).
    #[arg(long, value_delimiter = ',', value_name = "N|exact,...", default_values_t = [crate::batch::converge::Solver::Exact, crate::batch::converge::Solver::Quick(10), crate::batch::converge::Solver::Quick(20), crate::batch::converge::Solver::Quick(50), crate::batch::converge::Solver::Quick(100)])]
    pub(super) iterations: Vec<crate::batch::converge::Solver>,
    /// The reference's physics step, ms, under the exact solver (default: the smallest --dt).
    #[arg(long, value_name = "MS")]
    pub(super) reference_dt: Option<f64>,
    /// Runs at a time (default: one per core).
    #[arg(long, value_name = "N")]
    pub(super) jobs: Option<usize>,
    #[command(flatten)]
    pub(super) launch: LaunchArg,
    /// Override a setting of every gait in every cell (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub(super) set: Vec<String>,
    /// Robot description (TOML), instead of each file's `robot`.
    #[arg(long, value_name = "FILE")]
    pub(super) robot: Option<PathBuf>,
    #[command(flatten)]
    pub(super) world: WorldArg,
    #[command(flatten)]
    pub(super) imu: SimImuArg,
    /// Print JSON lines instead of the table.
    #[arg(long)]
    pub(super) json: bool,
}

/// `gait repl`.
#[derive(Debug, Args)]
pub(super) struct ReplCmd {
    /// Gait files whose gaits and groups to load first.
    #[arg(value_name = "FILE")]
    pub(super) files: Vec<PathBuf>,
}

pub(super) use super::args_robot::*;

impl LaunchArg {
    /// How the command starts its children; a launcher that cannot run is a
    /// usage error before anything runs.
    pub(super) fn launch(&self) -> Result<crate::batch::launch::Launch, crate::Error> {
        crate::batch::launch::Launch::of(self.launcher.as_deref(), self.retries)
            .map_err(crate::Error::Usage)
    }
}
