//! What a run produces, read by the engine that fills it, by report/ that
//! prints it and by hw/ that adds the servo readings: the trace's rows, the
//! walks' windows, the profile's counters, how the run ended.

use std::cell::RefCell;
use std::fmt;
use std::rc::Rc;
use std::time::Duration;

use crate::lang::Span;
use crate::metrics::WalkMetrics;
use crate::robot::JointAngles;

/// Settling on the feet before the program starts, s: the run's start-up
/// segment, and the settling time `gait stand` leaves out of its figures.
pub const STARTUP_S: f64 = 1.0;

/// Most rows [`RunReport::trace`] keeps in memory (1,000 s at 10 ms, some
/// 40 MB); the rest are counted in [`RunReport::trace_dropped`]. A trace
/// sink (`gait run --trace`) has no such limit: it streams.
pub const MAX_KEPT_ROWS: usize = 100_000;

/// The part of a run a control period belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Segment {
    /// Standing up before the program ([`STARTUP_S`]).
    #[default]
    Startup,
    /// A walk's time T, measured.
    Walk,
    /// The hold after a walk, all feet down, until its distance is measured.
    Settle,
    /// A `stand` of the program.
    Stand,
}

impl Segment {
    /// The name in the trace's `segment` column.
    pub fn csv(self) -> &'static str {
        match self {
            Segment::Startup => "startup",
            Segment::Walk => "walk",
            Segment::Settle => "settle",
            Segment::Stand => "stand",
        }
    }
}

impl fmt::Display for Segment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Segment::Startup => "start-up",
            Segment::Walk => "walk",
            Segment::Settle => "settle",
            Segment::Stand => "stand",
        })
    }
}

/// One control period of the trace (`--trace`): everything in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceRow {
    pub t: f64,
    pub segment: Segment,
    /// Walk number from 1 (0 outside walks) and phase number from 1.
    pub walk: u16,
    pub phase: u16,
    pub cog: [f64; 2],
    pub centroid: [f64; 2],
    pub d: [f64; 2],
    pub d_euc: f64,
    pub margin: f64,
    /// x, y, z, roll, pitch, yaw.
    pub trunk: [f64; 6],
    pub targets: JointAngles,
    pub angles: JointAngles,
    pub contacts: [bool; 6],
    /// Robot mode: the servo read this period (one per period, in turn).
    pub servo: Option<ServoReading>,
    /// The model's foot centres, world frame, m.
    pub feet: [[f64; 3]; 6],
}

/// One servo's status, read in robot mode (round robin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoReading {
    pub id: u8,
    /// Present position as the joint's kinematic angle, rad.
    pub angle: f64,
    /// Present load, a fraction of the stall torque, signed like the joint.
    pub load: f64,
    /// Supply voltage, V.
    pub voltage: f64,
    /// Internal temperature, °C.
    pub temperature: f64,
}

/// One walk of the run as the plant lived it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlantWalk {
    pub gait: String,
    /// Mean, RMS and largest distance of the plant's CoG from its support
    /// polygon's centroid over T, mm (Table 2's first columns, on the plant).
    pub mean_error_mm: f64,
    pub rms_error_mm: f64,
    pub max_error_mm: f64,
    /// The plant's smallest static stability margin over T, mm.
    pub min_stability_margin_mm: f64,
    /// The plant trunk's displacement along the walk's heading from the
    /// walk's start to the end of its settle hold, mm (as the model's).
    pub distance_mm: f64,
    /// The plant's largest trunk tilt over T, degrees.
    pub max_tilt_deg: f64,
    /// The plant trunk's mean height above the ground under it over T, mm
    /// (how it holds a body pose).
    #[serde(default)]
    pub mean_height_mm: f64,
    pub fell: bool,
}

/// The plant's numeric measures by their JSON names; a batch's metrics name
/// them `plant.NAME` (`plant.min_stability_margin_mm`).
pub const PLANT_NUMERIC: &[&str] = &[
    "mean_error_mm",
    "rms_error_mm",
    "max_error_mm",
    "min_stability_margin_mm",
    "distance_mm",
    "max_tilt_deg",
];

/// [`PLANT_NUMERIC`] as a batch's metrics name them.
pub const PLANT_METRICS: &[&str] = &[
    "plant.mean_error_mm",
    "plant.rms_error_mm",
    "plant.max_error_mm",
    "plant.min_stability_margin_mm",
    "plant.distance_mm",
    "plant.max_tilt_deg",
];

impl PlantWalk {
    /// A numeric measure by its JSON name ([`PLANT_NUMERIC`]).
    pub fn number(&self, name: &str) -> Option<f64> {
        Some(match name {
            "mean_error_mm" => self.mean_error_mm,
            "rms_error_mm" => self.rms_error_mm,
            "max_error_mm" => self.max_error_mm,
            "min_stability_margin_mm" => self.min_stability_margin_mm,
            "distance_mm" => self.distance_mm,
            "max_tilt_deg" => self.max_tilt_deg,
            _ => return None,
        })
    }
}

/// Where each walk sits in the run, for plots.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkWindow {
    pub gait: String,
    pub start: f64,
    pub cycle_time: f64,
    pub cycles: u32,
    /// Phase boundaries within a cycle, s (including 0 and the cycle time).
    pub boundaries: Vec<f64>,
}

/// Time spent per stage of a run (`--profile`), counted the way rapier's
/// `Counters` are: every physics step's collision and integration, the
/// joint-power sampling after it, and each control period's steps 1–9.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Profile {
    pub collide: Duration,
    pub step: Duration,
    /// Reading the joints' torques and rates for the energy (every step).
    pub power: Duration,
    pub control: Duration,
    /// Trace rows handed to their sink (the CSV writer, the plot's points).
    pub trace: Duration,
    pub periods: u64,
    pub physics_steps: u64,
}

impl Profile {
    /// Everything counted, s.
    pub fn total(&self) -> Duration {
        self.collide + self.step + self.power + self.control + self.trace
    }
}

/// Where trace rows go as the run makes them, one per control period: a
/// CSV file, a plot's points, a test's vector. Rows are handed over at the
/// end of their period (with the servo read in robot mode), and the last
/// row is the period a run stopped in.
pub trait TraceSink {
    fn row(&mut self, row: &TraceRow);
}

impl TraceSink for Vec<TraceRow> {
    fn row(&mut self, row: &TraceRow) {
        self.push(*row);
    }
}

/// Several sinks, each handed every row.
impl TraceSink for Vec<Box<dyn TraceSink>> {
    fn row(&mut self, row: &TraceRow) {
        for s in self.iter_mut() {
            s.row(row);
        }
    }
}

/// A sink shared with its owner, who reads it after the run.
impl<T: TraceSink> TraceSink for Rc<RefCell<T>> {
    fn row(&mut self, row: &TraceRow) {
        self.borrow_mut().row(row);
    }
}

/// Why a run stopped early other than by the model's fall: carried from
/// where it happened (the bus, the IMU, the plant, a signal) to the one
/// place that maps it to an exit code ([`Outcome::exit_code`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// Robot mode: the servo bus or a servo failed (step 11). Exit 2.
    Bus(String),
    /// The IMU's reading failed or was not a number (step 1). Exit 2.
    Imu(String),
    /// The plant beside the model fell, or its physics failed: a walk that
    /// failed, as a fall. Exit 1.
    Plant(String),
    /// Ctrl-C or SIGTERM (or, for a child run, its parent gone). Exit 130.
    Interrupted(String),
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::Bus(m) | Fault::Imu(m) | Fault::Plant(m) | Fault::Interrupted(m) => {
                f.write_str(m)
            }
        }
    }
}

/// The exit code of an interrupted run (128 + SIGINT, as a shell gives).
pub const EXIT_INTERRUPTED: i32 = 130;

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Completed,
    /// The run stopped at `t` for a cause other than the model's fall.
    Fault {
        t: f64,
        fault: Fault,
    },
    Fell {
        t: f64,
        reason: String,
        walk: Option<usize>,
        span: Option<Span>,
    },
}

impl Outcome {
    /// The process's exit code for this outcome: 0 completed, 1 a fall (the
    /// model's or the plant's), 2 a bus or IMU fault, 130 interrupted. In
    /// robot mode (`robot_mode`) a fall of the model is the robot's fault:
    /// 2, as every fault there but an interruption.
    pub fn exit_code(&self, robot_mode: bool) -> i32 {
        use crate::error::exit;
        match self {
            Outcome::Completed => exit::OK,
            Outcome::Fault {
                fault: Fault::Interrupted(_),
                ..
            } => EXIT_INTERRUPTED,
            _ if robot_mode => exit::USAGE_IO_HARDWARE,
            Outcome::Fell { .. }
            | Outcome::Fault {
                fault: Fault::Plant(_),
                ..
            } => exit::SCRIPT,
            Outcome::Fault { .. } => exit::USAGE_IO_HARDWARE,
        }
    }

    /// Whether the run was stopped by a signal.
    pub fn interrupted(&self) -> bool {
        matches!(
            self,
            Outcome::Fault {
                fault: Fault::Interrupted(_),
                ..
            }
        )
    }

    /// Whether something fell: the model, or the plant beside it.
    pub fn fell(&self) -> bool {
        matches!(
            self,
            Outcome::Fell { .. }
                | Outcome::Fault {
                    fault: Fault::Plant(_),
                    ..
                }
        )
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub walks: Vec<WalkMetrics>,
    pub outcome: Outcome,
    /// Simulated time, s.
    pub sim_time: f64,
    /// Every period's row with [`RunOptions::trace`](crate::engine::RunOptions)
    /// (kept in memory: tests and short runs; the CLI streams to a sink).
    pub trace: Vec<TraceRow>,
    /// Rows past [`MAX_KEPT_ROWS`], not kept in `trace`.
    pub trace_dropped: u64,
    pub windows: Vec<WalkWindow>,
    pub profile: Option<Profile>,
    /// The first out-of-reach target of each walk: (leg 1–6, phase span, reason).
    pub clamps: Vec<(usize, Span, String)>,
}
