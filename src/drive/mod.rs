//! `gait drive`: the balanced walk steered live. The driver keeps a
//! setpoint (velocity along and across, turn rate, body pose, clearance,
//! gait, stand or sit) from the commands it is given, and turns it into the
//! engine's plan between control periods:
//!
//! - at each cycle's start of the walk under way, that cycle's stride,
//!   heading and turn (the velocity times the cycle's time), checked by the
//!   language's own geometry checks (reach, joint limits, support) at the
//!   body's pose, and scaled down until they pass;
//! - the walk ends at a cycle's start when the setpoint stands, sits, or
//!   asks for another gait (which starts there, the feet where they are);
//! - the body's pose moves as soon as it is commanded, at the pose's rates,
//!   once the checks find the robot can stand at it.
//!
//! Every cycle starts and ends at the stance (the language's steps put each
//! foot back under the trunk where it stood), so any cycle that passes the
//! checks can follow any other: the velocity changes from one cycle to the
//! next, the pose at its own rates (well inside the servos' speed).

pub mod command;
pub mod gaits;
pub mod gamepad;
pub mod input;
pub mod keys;
mod run;

use nalgebra::Vector2;

use crate::engine::{Engine, Steer};
use crate::lang::compile::{cycle_steps, stance_feet};
use crate::lang::rehearse::rehearse;
use crate::lang::settings::BodyPose;
use crate::lang::verify::{pose_error, walk_error};
use crate::lang::{Step, Walk};
use crate::robot::Robot;
use crate::run::Segment;
pub use command::Command;
pub use run::{steer, Steering};

/// With no command for this long (drive time), an input that is not the
/// keys stands the robot: its walk ends at the next cycle's start.
pub const DEADMAN_S: f64 = 0.5;

/// How long a stand the driver plans at a time while the robot idles, s
/// (the next is planned as it ends).
const IDLE_S: f64 = 60.0;

/// Commands past these are taken as these (1 m/s, 180 deg/s) before the
/// checks scale them to the robot's.
const MAX_SPEED: f64 = 1.0;
const MAX_TURN: f64 = std::f64::consts::PI;

/// A scaled-down cycle is searched to a tenth of a millimetre of its
/// stride (and of a foot's travel in its turn).
const FIT_RESOLUTION_M: f64 = 1e-4;

/// A cycle is checked at twice its stride and its turn, by the same checks
/// as `gait check` (the geometry at the phases' ends, then the rehearsal of
/// the engine's plan). Both see a trunk that follows its plan or the
/// balance controller without the engine's lag, so the engine's feet reach
/// further than they see: the shipped tripod passes them up to a stride of
/// 116 mm, and its run clamps 334 periods there. At the cycle's own stride
/// and turn the tripod drove left at 42 mm/s with 30 periods' targets
/// faster than the servos, and turned at 15°/s with 234 clamped periods;
/// at twice, every drive tried walks clean.
const STRIDE_MARGIN: f64 = 2.0;
const TURN_MARGIN: f64 = 2.0;

/// What the setpoint asks of the walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Walk while the velocity or turn is not zero.
    Drive,
    /// Stand (a `stand` command, or the deadman), until a velocity comes.
    Stand,
    /// Stand, then end the drive: the robot sits down.
    Sit,
}

/// The driver: the file's gaits and the setpoint.
pub struct Driver {
    robot: Robot,
    /// One walk per gait of the file, as the language compiled it.
    gaits: Vec<Walk>,
    gait: usize,
    /// The gait of the walk under way.
    walking: Option<usize>,
    /// Velocity across (+x, right) and along (+y, forward), m/s.
    velocity: Vector2<f64>,
    /// Turn rate, rad/s, counter-clockwise.
    turn: f64,
    pose: BodyPose,
    clearance: Option<f64>,
    mode: Mode,
    deadman: Option<f64>,
    last_command: f64,
    /// What the driver last had to say: a refusal, a clamp, the deadman.
    pub note: String,
    /// The cycles walked and the commands taken and refused.
    pub tally: Tally,
    /// The last cycle fitted, and what it was fitted for.
    fitted: Option<(FitKey, Steer, Option<String>)>,
}

/// What decides a fitted cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FitKey {
    gait: usize,
    velocity: Vector2<f64>,
    turn: f64,
    pose: BodyPose,
    clearance: Option<f64>,
}

/// A drive's counts, for its JSON.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Tally {
    pub commands: u64,
    pub refused: u64,
    pub clamped_cycles: u64,
    pub cycles: u64,
    pub deadman_stops: u64,
}

impl Driver {
    /// `gaits`: one compiled walk per gait the drive may walk, the first
    /// walked first. `deadman`: [`DEADMAN_S`] for inputs that must keep
    /// talking, `None` for the keys.
    pub fn new(robot: Robot, gaits: Vec<Walk>, deadman: Option<f64>) -> Driver {
        assert!(!gaits.is_empty(), "a drive has a gait");
        Driver {
            robot,
            gaits,
            gait: 0,
            walking: None,
            velocity: Vector2::zeros(),
            turn: 0.0,
            pose: BodyPose::default(),
            clearance: None,
            mode: Mode::Drive,
            deadman,
            last_command: 0.0,
            note: String::new(),
            tally: Tally::default(),
            fitted: None,
        }
    }

    pub fn gait_names(&self) -> Vec<&str> {
        self.gaits.iter().map(|w| w.gait.as_str()).collect()
    }

    /// The gait walked, or to be walked next.
    pub fn gait(&self) -> &str {
        &self.gaits[self.gait].gait
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The commanded velocity (right, forward), mm/s, and turn, deg/s.
    pub fn command(&self) -> ([f64; 2], f64) {
        (
            [self.velocity.x * 1e3, self.velocity.y * 1e3],
            self.turn.to_degrees(),
        )
    }

    fn moving(&self) -> bool {
        self.mode == Mode::Drive && (self.velocity.norm() > 0.0 || self.turn != 0.0)
    }

    /// Takes a command at drive time `now`. A part the robot cannot do is
    /// refused (the rest is taken) and the error says why.
    pub fn apply(&mut self, c: &Command, now: f64, engine: &mut Engine) -> Result<(), String> {
        self.last_command = now;
        self.tally.commands += 1;
        let refused = self.take(c, engine);
        if let Err(e) = &refused {
            self.tally.refused += 1;
            self.note = format!("refused: {e}");
        }
        refused
    }

    fn take(&mut self, c: &Command, engine: &mut Engine) -> Result<(), String> {
        let mut refusals = Vec::new();
        if c.next_gait {
            self.gait = (self.gait + 1) % self.gaits.len();
        }
        if let Some(g) = &c.gait {
            match self.gaits.iter().position(|w| &w.gait == g) {
                Some(i) => self.gait = i,
                None => refusals.push(format!(
                    "no gait `{g}` to drive (the file has {})",
                    self.gait_names().join(", ")
                )),
            }
        }
        let mm = |v: f64| v / 1e3;
        if let Some(v) = c.right_mm_s {
            self.velocity.x = mm(v);
        }
        if let Some(v) = c.forward_mm_s {
            self.velocity.y = mm(v);
        }
        if let Some(v) = c.turn_deg_s {
            self.turn = v.to_radians();
        }
        // Past any legged robot's: the checks scale the rest down.
        // (hypot: a norm squared would overflow for a command of 1e200.)
        let speed = self.velocity.x.hypot(self.velocity.y);
        if speed > MAX_SPEED {
            self.velocity *= MAX_SPEED / speed;
        }
        self.turn = self.turn.clamp(-MAX_TURN, MAX_TURN);
        let moves = c.forward_mm_s.is_some() || c.right_mm_s.is_some() || c.turn_deg_s.is_some();
        if moves && self.mode == Mode::Stand {
            self.mode = Mode::Drive;
        }
        if c.poses() || c.clearance_mm.is_some() {
            if let Err(e) = self.take_pose(c, engine) {
                refusals.push(e);
            }
        }
        if c.stand && self.mode == Mode::Drive {
            self.mode = Mode::Stand;
            (self.velocity, self.turn) = (Vector2::zeros(), 0.0);
        }
        if c.sit {
            self.mode = Mode::Sit;
            self.note = "sit: standing, then sitting down".into();
        }
        match refusals.is_empty() {
            true => Ok(()),
            false => Err(refusals.join("; ")),
        }
    }

    /// A new pose or clearance, if the robot can stand at the pose and
    /// step with that clearance in place.
    fn take_pose(&mut self, c: &Command, engine: &mut Engine) -> Result<(), String> {
        let mut pose = self.pose;
        let set = |slot: &mut Option<f64>, v: Option<f64>, unit: f64| {
            if let Some(v) = v {
                *slot = Some(v * unit);
            }
        };
        set(&mut pose.height, c.height_mm, 1e-3);
        set(&mut pose.roll, c.roll_deg, 1f64.to_radians());
        set(&mut pose.pitch, c.pitch_deg, 1f64.to_radians());
        set(&mut pose.yaw, c.yaw_deg, 1f64.to_radians());
        set(&mut pose.x, c.x_mm, 1e-3);
        set(&mut pose.y, c.y_mm, 1e-3);
        let mut clearance = self.clearance;
        set(&mut clearance, c.clearance_mm, 1e-3);
        if pose.height.is_some_and(|h| h <= 0.0) {
            return Err("the body's height must be more than 0 mm".into());
        }
        if clearance.is_some_and(|h| h < 0.0) {
            return Err("the clearance cannot be below the ground".into());
        }
        let w = &self.gaits[self.gait];
        if let Some(e) = pose_error(&pose, &self.robot, w.span) {
            return Err(e);
        }
        // In place at that pose and clearance, the gait must still step.
        let still = self.cycle_walk(self.gait, 0.0, 0.0, 0.0, &pose, clearance);
        if let Some(e) = self.error(&still) {
            return Err(format!("{} at that pose: {e}", w.gait));
        }
        (self.pose, self.clearance) = (pose, clearance);
        engine.set_pose(&pose);
        Ok(())
    }

    /// The deadman and a lost input, checked at drive time `now`.
    fn watch(&mut self, now: f64) {
        if let Some(d) = self.deadman {
            if self.moving() && now - self.last_command > d + 1e-9 {
                (self.velocity, self.turn) = (Vector2::zeros(), 0.0);
                self.mode = Mode::Stand;
                self.tally.deadman_stops += 1;
                self.note = format!("no command for {d} s: standing (the deadman)");
            }
        }
    }

    /// The input is gone (the end of the stream, a gamepad unplugged): the
    /// robot stands, then sits down.
    /// The note is the same whatever the input was, so that a replay's
    /// JSON is its recording's; `why` is the caller's to say.
    pub fn input_lost(&mut self) {
        self.mode = Mode::Sit;
        self.note = "the input ended: standing, then sitting down".into();
    }

    /// Between two periods at drive time `now`: the plan's next part.
    /// Returns false once the drive is over (the engine has nothing left).
    pub fn before_period(&mut self, engine: &mut Engine, now: f64) -> bool {
        self.watch(now);
        match engine.segment() {
            None if self.mode == Mode::Sit => return false,
            None if self.moving() => self.start_walk(engine),
            None => self.idle(engine),
            Some(Segment::Startup) => {}
            Some(Segment::Walk) => {
                if engine.cycle_starting().is_some() {
                    if self.moving() && Some(self.gait) == self.walking {
                        let steer = self.fit(self.gait);
                        engine.steer(steer);
                        self.tally.cycles += 1;
                    } else {
                        engine.end_walk();
                        self.walking = None;
                    }
                }
            }
            Some(Segment::Settle | Segment::Stand) => {
                if self.moving() {
                    while matches!(engine.segment(), Some(Segment::Settle | Segment::Stand)) {
                        engine.cut();
                    }
                    self.start_walk(engine);
                } else if self.mode == Mode::Sit {
                    // The settle hold measures the walk: then the drive ends.
                    while engine.segment() == Some(Segment::Stand) {
                        engine.cut();
                    }
                } else if engine.stretches_after() == 0 {
                    self.idle(engine);
                }
            }
        }
        engine.segment().is_some()
    }

    fn idle(&mut self, engine: &mut Engine) {
        engine.push_step(&Step::Stand {
            seconds: IDLE_S,
            span: self.gaits[0].span,
        });
    }

    /// Starts a walk of the setpoint's gait (after the stand under way).
    fn start_walk(&mut self, engine: &mut Engine) {
        let steer = self.fit(self.gait);
        let mut w = self.cycle_walk(
            self.gait,
            steer.stride,
            steer.heading,
            steer.turn,
            &self.pose,
            self.clearance,
        );
        // Kept a cycle ahead: the driver ends it.
        w.cycles = 2;
        w.with = "drive".into();
        engine.push_step(&Step::Walk(w));
        self.idle(engine);
        self.walking = Some(self.gait);
        self.tally.cycles += 1;
    }

    /// One cycle of gait `g` with this motion, pose and clearance, as the
    /// language would compile it.
    fn cycle_walk(
        &self,
        g: usize,
        stride: f64,
        heading: f64,
        turn: f64,
        pose: &BodyPose,
        clearance: Option<f64>,
    ) -> Walk {
        let mut w = self.gaits[g].clone();
        let s = &mut w.settings;
        (s.stride, s.heading, s.turn) = (stride, heading, turn);
        if let Some(c) = clearance {
            s.clearance = c;
        }
        s.body = pose.over(&s.body);
        w.steps = cycle_steps(&stance_feet(&self.robot), stride, heading, turn);
        w.cycles = 1;
        w
    }

    /// The setpoint's motion for a cycle of gait `g`, scaled down until it
    /// passes the checks; the note says when it was. The same setpoint
    /// gives the same cycle, so a command repeated unchanged (a stream's,
    /// every 0.1 s) is not checked again: a scaled-down search costs tens
    /// of rehearsals, too long for a control period on a robot's computer.
    fn fit(&mut self, g: usize) -> Steer {
        let key = FitKey {
            gait: g,
            velocity: self.velocity,
            turn: self.turn,
            pose: self.pose,
            clearance: self.clearance,
        };
        let (steer, clamped) = match &self.fitted {
            Some((k, steer, clamped)) if *k == key => (*steer, clamped.clone()),
            _ => {
                let (steer, clamped) = self.search(g);
                self.fitted = Some((key, steer, clamped.clone()));
                (steer, clamped)
            }
        };
        if let Some(note) = clamped {
            self.tally.clamped_cycles += 1;
            self.note = note;
        }
        steer
    }

    /// Why a cycle cannot be walked, if it cannot: the language's checks at
    /// the phases' ends, then the rehearsal between them.
    fn error(&self, w: &Walk) -> Option<String> {
        // Rehearsed over two cycles: the second starts where the first left
        // the feet, as a drive's cycles follow each other.
        let two = Walk {
            cycles: 2,
            ..w.clone()
        };
        walk_error(w, &self.robot).or_else(|| rehearse(&two, &self.robot))
    }

    /// The search [`Driver::fit`] does: the cycle, and the note when it had
    /// to be scaled down (the same factor for the velocity and the turn).
    fn search(&self, g: usize) -> (Steer, Option<String>) {
        let tc = self.gaits[g].cycle_time();
        let v = self.velocity * tc;
        let (stride, heading) = (v.norm(), v.y.atan2(v.x));
        let heading = if stride > 0.0 {
            heading
        } else {
            self.gaits[g].settings.heading
        };
        let turn = self.turn * tc;
        let at = |f: f64, [ms, mt]: [f64; 2]| {
            let (stride, turn) = (stride * f * ms, turn * f * mt);
            self.cycle_walk(g, stride, heading, turn, &self.pose, self.clearance)
        };
        let check = |f: f64| {
            let w = at(f, [STRIDE_MARGIN, TURN_MARGIN]);
            // A step is at most a leg's reach, and a turn under half a
            // circle: past them the checks' geometry repeats itself.
            if w.settings.stride > self.robot.stance.foot_reach_m * 2.0 {
                return Some(format!(
                    "a stride of {:.0} mm is past any leg's reach",
                    w.settings.stride * 1e3
                ));
            }
            if w.settings.turn.abs() > std::f64::consts::FRAC_PI_2 {
                return Some(format!(
                    "a turn of {:.0}° a cycle is past any leg's reach",
                    w.settings.turn.to_degrees()
                ));
            }
            self.error(&w)
        };
        let (f, why) = match check(1.0) {
            None => (1.0, None),
            Some(why) => {
                // To a tenth of a millimetre of stride and of a foot's turn.
                let size = stride + turn.abs() * self.robot.stance.foot_reach_m;
                let (mut fits, mut fails) = (0.0, 1.0);
                for _ in 0..64 {
                    if (fails - fits) * size <= FIT_RESOLUTION_M {
                        break;
                    }
                    let mid = (fits + fails) / 2.0;
                    match check(mid) {
                        None => fits = mid,
                        Some(_) => fails = mid,
                    }
                }
                (fits, Some(why))
            }
        };
        let w = at(f, [1.0, 1.0]);
        let note = why.map(|why| {
            format!(
                "clamped to {:.0} % of the command ({:.1} mm/s, {:.1} deg/s): {why}",
                f * 100.0,
                stride * f / tc * 1e3,
                (turn * f / tc).to_degrees()
            )
        });
        let steer = Steer {
            stride: w.settings.stride,
            heading: w.settings.heading,
            turn: w.settings.turn,
            clearance: w.settings.clearance,
        };
        (steer, note)
    }
}
