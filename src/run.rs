//! What a run produces, read by the engine that fills it, by report/ that
//! prints it and by hw/ that adds the servo readings: the trace's rows, the
//! walks' windows, the profile's counters, how the run ended.

use std::time::Duration;

use crate::lang::Span;
use crate::metrics::WalkMetrics;

/// One control period of the trace (`--trace`): everything in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceRow {
    pub t: f64,
    /// Segment: 0 start-up, 1 walk, 2 settle, 3 stand.
    pub segment: u8,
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
    pub targets: [[f64; 3]; 6],
    pub angles: [[f64; 3]; 6],
    pub contacts: [bool; 6],
    /// Robot mode: the servo read this period (one per period, in turn).
    pub servo: Option<ServoReading>,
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

/// Time spent per stage (`--profile`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Profile {
    pub collide: Duration,
    pub step: Duration,
    pub control: Duration,
    pub periods: u64,
    pub physics_steps: u64,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Completed,
    /// Robot mode: the servo bus failed (step 11); exit code 2.
    Fault {
        t: f64,
        reason: String,
    },
    Fell {
        t: f64,
        reason: String,
        walk: Option<usize>,
        span: Option<Span>,
    },
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub walks: Vec<WalkMetrics>,
    pub outcome: Outcome,
    /// Simulated time, s.
    pub sim_time: f64,
    pub trace: Vec<TraceRow>,
    pub windows: Vec<WalkWindow>,
    pub profile: Option<Profile>,
    /// The first out-of-reach target of each walk: (leg 1–6, phase span, reason).
    pub clamps: Vec<(usize, Span, String)>,
}
