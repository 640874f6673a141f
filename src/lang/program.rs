//! The compiled program: plain data the walking engine executes. Settings
//! are resolved, phases timed, each leg's state and step known, and every
//! phase keeps the span it came from so a run-time fault can point at it.

use std::fmt;
use std::path::PathBuf;

use super::settings::Settings;
use super::span::Span;

/// What one leg does during a phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegState {
    /// On the ground, holding its foothold.
    Stance,
    /// Listed in the phase (`1`): rises and starts towards its new foothold.
    Lift,
    /// In the air from an earlier phase, still moving towards the foothold.
    Carry,
    /// Listed with `n` (`1n`): comes down onto its new foothold.
    Place,
}

impl LegState {
    pub fn on_ground(self) -> bool {
        self == LegState::Stance
    }

    pub fn name(self) -> &'static str {
        match self {
            LegState::Stance => "stance",
            LegState::Lift => "lift",
            LegState::Carry => "carry",
            LegState::Place => "place",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PhaseKind {
    Legs,
    /// All feet down, the trunk pulled forward by the stride.
    Recovery,
}

/// One phase of a gait cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// Times from the start of the cycle, s.
    pub start: f64,
    pub end: f64,
    pub kind: PhaseKind,
    /// Leg `i` is leg number `i + 1`.
    pub legs: [LegState; 6],
    /// Where the phase was written, and its line there (for the table).
    pub span: Span,
    pub line: usize,
}

impl Phase {
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }

    pub fn feet_down(&self) -> usize {
        self.legs.iter().filter(|l| l.on_ground()).count()
    }
}

/// One `walk` statement: a gait repeated for whole cycles.
#[derive(Debug, Clone, PartialEq)]
pub struct Walk {
    pub gait: String,
    /// The file the gait is defined in.
    pub file: PathBuf,
    pub cycles: u32,
    pub settings: Settings,
    /// One cycle; the walk repeats it `cycles` times.
    pub phases: Vec<Phase>,
    /// Each leg's foothold displacement per cycle, in the trunk frame at the
    /// cycle's start (x, y), m: the stride along the heading plus the turn.
    pub steps: [[f64; 2]; 6],
    /// The `walk` statement.
    pub span: Span,
    /// The gait's name in its definition.
    pub gait_span: Span,
    /// The walk's own settings as its row shows them (empty: none).
    pub with: String,
    /// The `repeat` blocks around it, outermost first.
    pub repetition: Vec<super::checked::Repetition>,
}

impl Walk {
    pub fn cycle_time(&self) -> f64 {
        self.phases.last().map_or(0.0, |p| p.end)
    }

    pub fn duration(&self) -> f64 {
        self.cycle_time() * f64::from(self.cycles)
    }

    /// Stride per cycle over cycle time, m/s.
    pub fn nominal_velocity(&self) -> f64 {
        let t = self.cycle_time();
        if t > 0.0 {
            self.settings.stride / t
        } else {
            0.0
        }
    }

    /// For each leg whose swing crosses the cycle's end (lifted late in a
    /// cycle, put down early in the next): the phase that lifts it and the
    /// phase that puts it down, indices in the cycle.
    pub fn carried(&self) -> [Option<(usize, usize)>; 6] {
        std::array::from_fn(|i| {
            let first = self.phases.first()?.legs[i];
            if !matches!(first, LegState::Carry | LegState::Place) {
                return None;
            }
            let place = self
                .phases
                .iter()
                .position(|p| p.legs[i] == LegState::Place)?;
            let lift = self
                .phases
                .iter()
                .rposition(|p| p.legs[i] == LegState::Lift)?;
            Some((lift, place))
        })
    }

    /// How long the walk goes on after its last cycle, s: until the swings
    /// carried across the last cycle's end land (the end of their place
    /// phases in the cycle after it, which lifts no leg). 0 without them.
    pub fn tail(&self) -> f64 {
        self.carried()
            .iter()
            .flatten()
            .map(|&(_, place)| self.phases[place].end)
            .fold(0.0, f64::max)
    }

    /// Whether the trunk moves only in recovery phases (the standard gait).
    pub fn has_recovery(&self) -> bool {
        self.phases.iter().any(|p| p.kind == PhaseKind::Recovery)
    }
}

#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // a program has a handful of steps
pub enum Step {
    Walk(Walk),
    /// All feet down for a time, s (the balance controller keeps working).
    Stand {
        seconds: f64,
        span: Span,
    },
    /// All feet down, the body moved to `pose` (the `pose` statements so
    /// far; what they leave out is the stance) in `seconds`, or as fast as
    /// the pose may change.
    Pose {
        pose: super::settings::BodyPose,
        seconds: Option<f64>,
        span: Span,
    },
}

/// A checked, compiled gait program.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    /// The main file's file-level settings (robot, physics defaults).
    pub settings: Settings,
    pub steps: Vec<Step>,
}

impl Program {
    pub fn walks(&self) -> impl Iterator<Item = &Walk> {
        self.steps.iter().filter_map(|s| match s {
            Step::Walk(w) => Some(w),
            Step::Stand { .. } | Step::Pose { .. } => None,
        })
    }
}

impl fmt::Display for Walk {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.settings;
        writeln!(
            f,
            "walk {} x {} cycle{} ({}), cycle {:.3} s, stride {:.1} mm at {:.1} deg, turn {:.1} deg, \
             clearance {:.1} mm, nominal {:.2} mm/s, balance {}",
            self.gait,
            self.cycles,
            if self.cycles == 1 { "" } else { "s" },
            self.file.display(),
            self.cycle_time(),
            s.stride * 1e3,
            s.heading.to_degrees(),
            s.turn.to_degrees(),
            s.clearance * 1e3,
            self.nominal_velocity() * 1e3,
            if s.balance {
                format!("kx {} ky {}", s.kx, s.ky)
            } else {
                "off".to_string()
            }
        )?;
        writeln!(
            f,
            "  #   start     end  leg 1   leg 2   leg 3   leg 4   leg 5   leg 6   feet  line"
        )?;
        let carried = self.carried();
        for (i, p) in self.phases.iter().enumerate() {
            write!(f, "  {:<2} {:>6.3}  {:>6.3} ", i + 1, p.start, p.end)?;
            for (l, c) in p.legs.iter().zip(carried) {
                // In the air from the cycle before.
                let name = match c {
                    Some((_, place)) if i < place => "carried",
                    _ => l.name(),
                };
                write!(f, " {name:<7}")?;
            }
            let tag = if p.kind == PhaseKind::Recovery {
                "  recovery"
            } else {
                ""
            };
            writeln!(f, " {:<5} {}{tag}", p.feet_down(), p.line)?;
        }
        let mut pairs: Vec<(usize, usize)> = carried.iter().flatten().copied().collect();
        pairs.sort_unstable();
        pairs.dedup();
        for (lift, place) in pairs {
            let legs: Vec<String> = (0..6)
                .filter(|&i| carried[i] == Some((lift, place)))
                .map(|i| (i + 1).to_string())
                .collect();
            writeln!(
                f,
                "  leg{} {} {} the cycle's end: lifted in phase {}, put down in phase {} of the next cycle \
                 (down in the first cycle until the lift; the walk ends {:.3} s after its last cycle, as {} land{})",
                if legs.len() == 1 { "" } else { "s" },
                legs.join(", "),
                if legs.len() == 1 { "swings across" } else { "swing across" },
                lift + 1,
                place + 1,
                self.tail(),
                if legs.len() == 1 { "it" } else { "they" },
                if legs.len() == 1 { "s" } else { "" },
            )?;
        }
        write!(f, "  steps (x, y) mm:")?;
        for (i, st) in self.steps.iter().enumerate() {
            write!(f, " {}:({:.1}, {:.1})", i + 1, st[0] * 1e3, st[1] * 1e3)?;
        }
        writeln!(f)
    }
}

impl fmt::Display for Program {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for step in &self.steps {
            match step {
                Step::Walk(w) => w.fmt(f)?,
                Step::Stand { seconds, .. } => writeln!(f, "stand {seconds:.3} s")?,
                Step::Pose { pose, seconds, .. } => {
                    let shown = |v: Option<f64>, scale: f64| {
                        v.map_or("-".to_string(), |v| format!("{:.1}", v * scale))
                    };
                    let deg = 180.0 / std::f64::consts::PI;
                    write!(
                        f,
                        "pose height {} mm, roll {} deg, pitch {} deg, yaw {} deg",
                        shown(pose.height, 1e3),
                        shown(pose.roll, deg),
                        shown(pose.pitch, deg),
                        shown(pose.yaw, deg)
                    )?;
                    match seconds {
                        Some(t) => writeln!(f, " for {t:.3} s")?,
                        None => writeln!(f)?,
                    }
                }
            }
        }
        Ok(())
    }
}
