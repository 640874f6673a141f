//! The run laid out once, before the first period, from the program and the
//! robot: its segments (start-up, each walk and its settle hold, stands),
//! each walk with what its periods look up, and the robot's fixed numbers.
//! Read-only while the run goes.

use nalgebra::Vector2;

use super::pose::Pose;
use crate::lang::settings::Solver;
use crate::lang::{LegState, PhaseKind, Program, Settings, Step, Walk};
use crate::robot::{LegGeometry, Robot, LEGS};
use crate::run::{Segment, WalkWindow, STARTUP_S};
use crate::sim::SimSettings;

/// One stretch of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Stretch {
    pub segment: Segment,
    /// The walk it belongs to (index into [`Plan::walks`]): walks and
    /// settles.
    pub walk: Option<usize>,
    pub periods: u64,
    /// A `pose`: the body's pose to move to, and each value's rate, per s.
    pub pose: Option<(Pose, [f64; 6])>,
}

/// A walk of the program and what its periods look up.
#[derive(Debug, Clone)]
pub(super) struct WalkPlan {
    pub walk: Walk,
    /// Its index among the program's steps.
    pub step: usize,
    /// For each phase, for each leg, the index of the place phase that ends
    /// the swing a lift in this phase starts: the phase count plus its
    /// index for a place in the next cycle (a swing across the cycle's end).
    pub place_of: Vec<[usize; LEGS]>,
    /// How long the walk goes on after its last cycle, s, for its carried
    /// swings to land ([`Walk::tail`]).
    pub tail: f64,
    /// Time per cycle spent in recovery phases, s (0: a balanced gait).
    pub recovery_per_cycle: f64,
    /// `gait drive`: the cycle under way's stride, heading, turn and
    /// clearance, in place of the walk's own.
    pub steer: Option<Steer>,
}

/// What `gait drive` sets for a cycle of its walk: the walk's stride,
/// heading, turn and clearance (the footholds follow from the first three,
/// as every walk's do).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steer {
    pub stride: f64,
    pub heading: f64,
    pub turn: f64,
    pub clearance: f64,
}

impl WalkPlan {
    /// The stride, heading and turn of the cycle under way, m and rad.
    pub fn motion(&self) -> (f64, f64, f64) {
        match &self.steer {
            Some(s) => (s.stride, s.heading, s.turn),
            None => {
                let s = &self.walk.settings;
                (s.stride, s.heading, s.turn)
            }
        }
    }

    /// The swing's clearance this cycle.
    pub fn clearance(&self) -> f64 {
        match &self.steer {
            Some(s) => s.clearance,
            None => self.walk.settings.clearance,
        }
    }
}

#[derive(Debug, Clone)]
pub(super) struct Plan {
    pub stretches: Vec<Stretch>,
    pub walks: Vec<WalkPlan>,
    pub windows: Vec<WalkWindow>,
    /// The settings the run starts with (those of the first walk).
    pub first: Settings,
    pub control_period: f64,
    pub steps_per_period: u32,
    pub legs: [LegGeometry; LEGS],
    /// Each leg's stance foothold in the feet's frame (x, y), m: where the
    /// walk's plan puts every foot it lands ([`crate::lang::compile::stance_feet`]).
    pub stance: [Vector2<f64>; LEGS],
    /// The most a joint turns in one control period at the servo's no-load
    /// speed, rad: a target step above it is faster than the servo turns.
    pub servo_step: f64,
    pub stance_height: f64,
    /// Height of a foot's centre standing on the ground, m.
    pub ground_z: f64,
    /// The body's pose after the last step (to time a `pose` pushed next).
    pub end_pose: Pose,
    /// Steps pushed so far.
    pub steps: usize,
}

/// The settings the run's physics is built with: those of its first walk.
pub fn first_settings(program: &Program) -> &Settings {
    program
        .walks()
        .next()
        .map_or(&program.settings, |w| &w.settings)
}

/// The engine's physics settings from the program (those of its first walk).
pub fn sim_settings(program: &Program) -> SimSettings {
    let s = first_settings(program);
    SimSettings {
        dt: s.dt,
        iterations: s.iterations,
        solver: match s.solver {
            Solver::Quick => ode::Solver::Quick,
            Solver::Exact => ode::Solver::Exact,
        },
        contact_stiffness: s.contact_stiffness,
        contact_damping: s.contact_damping,
        erp: s.erp,
        cfm: s.cfm,
        mu: s.friction,
        kp: s.kp,
        ..SimSettings::default()
    }
}

impl Plan {
    pub fn new(program: &Program, robot: &Robot) -> Plan {
        let first = first_settings(program).clone();
        let control_period = first.control_period;
        let stance = robot.stance.trunk_height_m;
        let mut plan = Plan {
            stretches: Vec::new(),
            walks: Vec::new(),
            windows: Vec::new(),
            steps_per_period: first.steps_per_period(),
            control_period,
            first,
            legs: std::array::from_fn(|i| robot.leg_geometry(i as u8 + 1)),
            stance: crate::lang::compile::stance_feet(robot),
            servo_step: robot.servo.no_load_speed_rpm * std::f64::consts::TAU / 60.0
                * control_period,
            stance_height: stance,
            ground_z: robot.foot.radius_m,
            end_pose: Pose::level(stance),
            steps: 0,
        };
        plan.stretches.push(Stretch {
            segment: Segment::Startup,
            walk: None,
            periods: plan.periods(STARTUP_S),
            pose: None,
        });
        let mut t = STARTUP_S;
        for s in &program.steps {
            t = plan.push(s, t);
        }
        plan
    }

    /// Whole control periods in `s` seconds.
    pub fn periods(&self, s: f64) -> u64 {
        (s / self.control_period).round().max(0.0) as u64
    }

    /// Appends a program step that starts at `t` s of the run; returns when
    /// it ends (as planned).
    pub fn push(&mut self, s: &Step, mut t: f64) -> f64 {
        let step = self.steps;
        self.steps += 1;
        let stance = self.stance_height;
        match s {
            Step::Walk(w) => {
                let i = self.walks.len();
                self.stretches.push(Stretch {
                    segment: Segment::Walk,
                    walk: Some(i),
                    periods: self.periods(w.duration() + w.tail()),
                    pose: None,
                });
                self.end_pose = Pose::of(&w.settings.body, stance);
                self.stretches.push(Stretch {
                    segment: Segment::Settle,
                    walk: Some(i),
                    periods: self.periods(w.settings.settle),
                    pose: None,
                });
                let mut boundaries = vec![0.0];
                boundaries.extend(w.phases.iter().map(|p| p.end));
                self.windows.push(WalkWindow {
                    gait: w.gait.clone(),
                    start: t,
                    cycle_time: w.cycle_time(),
                    cycles: w.cycles,
                    boundaries,
                });
                t += w.duration() + w.tail() + w.settings.settle;
                self.walks.push(WalkPlan {
                    place_of: place_phases(w),
                    tail: w.tail(),
                    recovery_per_cycle: w
                        .phases
                        .iter()
                        .filter(|p| p.kind == PhaseKind::Recovery)
                        .map(|p| p.duration())
                        .sum(),
                    walk: w.clone(),
                    step,
                    steer: None,
                });
            }
            Step::Stand { seconds, .. } => {
                self.stretches.push(Stretch {
                    segment: Segment::Stand,
                    walk: None,
                    periods: self.periods(*seconds),
                    pose: None,
                });
                t += seconds;
            }
            Step::Pose { pose, seconds, .. } => {
                let to = Pose::of(pose, stance);
                let (seconds, rate) = self.end_pose.move_to(&to, *seconds, self.control_period);
                self.stretches.push(Stretch {
                    segment: Segment::Stand,
                    walk: None,
                    periods: self.periods(seconds),
                    pose: Some((to, rate)),
                });
                self.end_pose = to;
                t += seconds;
            }
        }
        t
    }
}

/// For each phase, for each leg lifted in it, the index of the phase that
/// puts it down (the check guarantees one exists in the cycle): the next
/// one in the cycle, or, past the cycle's end, the phase count plus the
/// first one in the cycle.
fn place_phases(w: &Walk) -> Vec<[usize; LEGS]> {
    let n = w.phases.len();
    let first: [usize; LEGS] = std::array::from_fn(|leg| {
        w.phases
            .iter()
            .position(|p| p.legs[leg] == LegState::Place)
            .map_or(n.saturating_sub(1), |k| n + k)
    });
    let mut out = vec![[n.saturating_sub(1); LEGS]; n];
    let mut next = first;
    for k in (0..n).rev() {
        for (leg, slot) in next.iter_mut().enumerate() {
            if w.phases[k].legs[leg] == LegState::Place {
                *slot = k;
            }
        }
        out[k] = next;
    }
    out
}
