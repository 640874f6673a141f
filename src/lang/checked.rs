//! The checked program: what `check` hands to `compile`. Names are
//! resolved, settings applied, each phase's legs and duration known.

use super::program::{LegState, PhaseKind};
use super::settings::{BodyPose, Settings};
use super::span::Span;

/// Legs of the robot (the engine's arrays are fixed at six).
pub const LEGS: usize = 6;

/// A phase with its resolved legs and duration (s).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedPhase {
    pub kind: PhaseKind,
    pub legs: [LegState; LEGS],
    pub duration: f64,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct CheckedGait {
    pub name: String,
    pub module: usize,
    pub settings: Settings,
    pub phases: Vec<CheckedPhase>,
    pub span: Span,
    /// Where the gait's `stride` was set (its own, a file's or `--set`);
    /// `None` for the default.
    pub stride_span: Option<Span>,
}

/// Which time round a `repeat` block a step is: `index` of `of`, from 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Repetition {
    pub index: u32,
    pub of: u32,
}

#[derive(Debug, Clone, PartialEq)]
pub enum CheckedStep {
    Walk {
        gait: usize,
        cycles: u32,
        span: Span,
        /// The gait checked again with the walk's own settings, if it has any.
        variant: Option<Box<CheckedGait>>,
        /// The walk's own settings as its row shows them (empty: none).
        with: String,
        /// The `repeat` blocks around it, outermost first.
        repetition: Vec<Repetition>,
    },
    Stand {
        seconds: f64,
        span: Span,
        repetition: Vec<Repetition>,
    },
    /// `pose`: what it gives of the body's pose, and in how long (`None`:
    /// as fast as the pose may change).
    Pose {
        pose: BodyPose,
        seconds: Option<f64>,
        span: Span,
        repetition: Vec<Repetition>,
    },
}

impl CheckedStep {
    pub fn repetition_mut(&mut self) -> &mut Vec<Repetition> {
        match self {
            CheckedStep::Walk { repetition, .. }
            | CheckedStep::Stand { repetition, .. }
            | CheckedStep::Pose { repetition, .. } => repetition,
        }
    }
}

/// The checked program, ready to compile.
#[derive(Debug, Clone, PartialEq)]
pub struct Checked {
    pub file_settings: Settings,
    pub gaits: Vec<CheckedGait>,
    pub steps: Vec<CheckedStep>,
}
