//! The walking engine: the compiled program driven through the paper's
//! layered controller (§2.2, steps 1–11) on the ODE model.
//!
//! A run is laid out once as a [`plan`]: a start-up stand, then for every
//! `walk` its walk (time T, measured) and a settle hold after it (all feet
//! down, not counted in T, ending where the distance is measured), and for
//! every `stand` a stand. Every control period, [`Engine::period`] runs, in
//! this order:
//! 1. inclination: the trunk's attitude (the model's, turned toward the
//!    IMU's roll and pitch when there is an IMU);
//! 2. contacts: which feet touched the ground, debounced over the period;
//! 3. CoG; 4. its error against the support polygon's centroid;
//! 5. and 6. the balance controller moves the trunk target (if `balance on`);
//! 7. footholds: a foot that has landed stands on the foothold the walk's
//!    plan gave it, at the height kinematics of the model finds
//!    ([`footholds`]);
//! 8. the walking controller: stance feet stay put, swing feet follow their
//!    trajectory to their stance foothold in the feet's frame of the next
//!    cycle (the plan moves by the stride along the heading, plus turn);
//! 9. inverse kinematics for the 18 joint targets (out of reach: clamped,
//!    counted, reported with the phase's span);
//! 10. the targets drive the joint controllers for the period's physics
//!     steps ([`physics`]);
//! 11. robot mode: the same targets to the servos (the hook).
//!
//! [`measure`] keeps each walk's Table 2 sums, the fall checks and the trace
//! rows. After start-up the tick allocates nothing: all state is in fixed
//! arrays, and trace rows go to a sink as they are made.

mod footholds;
mod measure;
mod physics;
mod plan;
mod pose;
mod steer;
mod walking;

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use nalgebra::{Vector2, Vector3};

use crate::control::{Balance, Debounce, Frame, Swing};
use crate::lang::{Program, Settings};
use crate::metrics::Accumulator;
use crate::metrics::WalkMetrics;
use crate::robot::{JointAngles, Robot, LEGS};
pub use crate::run::{
    Fault, Outcome, Profile, RunReport, Segment, ServoReading, TraceRow, TraceSink, WalkWindow,
    STARTUP_S,
};
pub use crate::seam::{Body, Imu, ImuInput};
use crate::sim::{Model, Work};
use crate::world::World;
use crate::Error;
pub use plan::{first_settings, sim_settings, Steer};
use plan::{Plan, Stretch};
pub use pose::Pose;

pub use crate::sim::model::{fall_of, FALL_HEIGHT_FRACTION, FALL_TILT_DEG};

/// The share of the difference between the IMU's roll/pitch and the
/// model trunk's (against the model's vertical) that step 1 applies to the
/// model's vertical each period (an observer gain: a time constant of
/// about three periods). Step 1 inclines the model's gravity, not its
/// bodies: turning the whole model rigidly (as this engine first did)
/// pushes the feet on one side through the floor, and on the 8° slope with
/// a plant the model fell within 1.4 s (docs/WORLDS.md).
pub const IMU_GAIN: f64 = 0.3;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunOptions {
    /// Keep every period's trace row in [`RunReport::trace`] (in memory, at
    /// most [`MAX_KEPT_ROWS`](crate::run::MAX_KEPT_ROWS); for long runs hand
    /// rows to a sink with [`Engine::set_trace_sink`]).
    pub trace: bool,
    /// Time the collision, step, power and control stages.
    pub profile: bool,
}

/// The engine: a plan, read-only, and the state of the run along it.
pub struct Engine {
    plan: Plan,
    st: State,
}

/// Where the run is: the model, the controllers' state, the clock, and what
/// has been measured.
struct State {
    model: Model,
    /// The stretch of the plan being run, and the period within it.
    stretch: usize,
    k: u64,
    t: f64,
    /// Control periods run so far.
    periods: u64,
    balance: Balance,
    balance_on: bool,
    trunk_target: Vector3<f64>,
    yaw_target: f64,
    last_yaw: f64,
    /// The body's pose over the trunk target, as commanded now, and the
    /// pose it moves to (the walk's), by at most [`pose::RATE`] a second.
    pose: pose::Pose,
    pose_goal: pose::Pose,
    pose_rate: [f64; 6],
    foothold: [Vector3<f64>; LEGS],
    /// The walks' pace (their planned advance over the stride's) and the
    /// turn a cycle adds to hold the heading, rad: learnt from how far and
    /// how far round the feet really go ([`footholds`]), and kept from walk
    /// to walk of the same gait and heading.
    pace: f64,
    heading: f64,
    /// The plan walk and heading the pace was learnt on.
    pace_of: Option<(usize, f64)>,
    /// Where each foot really was when it landed (forward kinematics), for
    /// the slip: the foothold is the plan's.
    landed: [Vector3<f64>; LEGS],
    swing: [Option<Swing>; LEGS],
    targets: JointAngles,
    /// The targets of the period before (for the target step).
    last_targets: JointAngles,
    debounce: Debounce,
    contacts: [bool; LEGS],
    walk: Option<WalkState>,
    opts: RunOptions,
    report: RunReport,
    /// The state at the start of the latest period (what `--trace` writes).
    last: Option<TraceRow>,
    sink: Option<Box<dyn TraceSink>>,
    /// Step 1 with an IMU: its roll and pitch are applied to the model.
    imu: Option<Box<dyn Imu>>,
    /// Step 1's estimate of the ground's inclination: the roll and pitch
    /// (rad) of the model's vertical against its floor.
    incline: [f64; 2],
    /// Whether the walks' pushes push the model (not with a plant: the
    /// plant is pushed, and the model knows of it only what the IMU says).
    push_model: bool,
    /// The world the model stands in (for the fall check's ground height).
    world: World,
    /// Set by a signal: the run stops at the start of the next period.
    stop: Option<&'static AtomicBool>,
}

/// Per-walk state that lives from the walk's start to the end of its settle.
#[derive(Debug, Clone, Copy)]
pub(super) struct WalkState {
    /// Index into the plan's walks.
    pub walk: usize,
    /// The body's commanded yaw over its feet at the walk's start: a change
    /// of it during the walk turns the trunk, not the walk.
    pub pose_yaw0: f64,
    pub acc: Accumulator,
    pub start_pos: Vector3<f64>,
    pub heading_world: Vector2<f64>,
    pub yaw_turned: f64,
    pub work0: Work,
    pub work: Work,
    pub clamped: u32,
    pub clamp_reported: bool,
    pub cycle: u32,
    pub phase: usize,
    /// The walk's plan ([`footholds`]): the feet's frame at the start of the
    /// cycle under way and the one planned for the cycle after (where the
    /// legs lifted in this one land), the cycle's motion (its advance,
    /// paced, and its turn, the heading loop's included: the trunk moves
    /// by it) and what the loops learn from at the next cycle's start.
    pub frame: Frame,
    pub next: Frame,
    pub motion: (Vector2<f64>, f64),
    pub start: footholds::CycleStart,
    /// Each landing's horizontal distance from its planned foothold: the
    /// largest, and the sum over `landings`, m.
    pub landing_max: f64,
    pub landing_sum: f64,
    pub landings: u32,
    /// The largest change of a joint target from one period to the next,
    /// rad, and the periods with a change above the servo's speed.
    pub max_target_step: f64,
    pub fast_periods: u32,
    pub fell: bool,
    /// Feet that lifted or touched down (debounced), period by period.
    pub contact_changes: u32,
    /// Largest horizontal distance of a stance foot from its foothold, m.
    pub max_slip: f64,
    /// Legs lifted by the program: each explains one lift and one touchdown.
    pub swings: u32,
    /// When the walk started, s of the run.
    pub t0: f64,
}

/// An angle in (-π, π].
fn wrap(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a < -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// What the control half of a period hands to the physics half.
#[derive(Debug, Clone, Copy)]
struct Tick {
    stretch: Stretch,
    /// The walk being walked (index into the plan's walks), if any.
    walk: Option<usize>,
    phase_no: usize,
    push: Option<Vector3<f64>>,
}

impl Engine {
    /// The engine for `program` on `robot` on the flat floor.
    pub fn new(program: &Program, robot: &Robot, opts: RunOptions) -> Result<Engine, Error> {
        Engine::new_in(program, robot, &World::flat(), opts)
    }

    /// The engine for `program` on `robot` in `world` (its rough ground's
    /// seed replaced by the program's `seed`, when set).
    pub fn new_in(
        program: &Program,
        robot: &Robot,
        world: &World,
        opts: RunOptions,
    ) -> Result<Engine, Error> {
        let plan = Plan::new(program, robot);
        let world = world.with_seed(plan.first.seed);
        let model = Model::build_in(robot, &sim_settings(program), &world)?;
        let targets = model.joint_angles();
        let mut st = State {
            model,
            stretch: 0,
            k: 0,
            t: 0.0,
            periods: 0,
            balance: Balance { kx: 0.0, ky: 0.0 },
            balance_on: false,
            trunk_target: Vector3::zeros(),
            yaw_target: 0.0,
            last_yaw: 0.0,
            pose: pose::Pose::level(plan.stance_height),
            pose_goal: pose::Pose::level(plan.stance_height),
            pose_rate: pose::RATE,
            foothold: [Vector3::zeros(); LEGS],
            landed: [Vector3::zeros(); LEGS],
            pace: 1.0,
            heading: 0.0,
            pace_of: None,
            swing: [None; LEGS],
            targets,
            last_targets: targets,
            debounce: Debounce::default(),
            contacts: [false; LEGS],
            walk: None,
            opts,
            report: RunReport {
                walks: Vec::new(),
                outcome: Outcome::Completed,
                sim_time: 0.0,
                trace: Vec::new(),
                trace_dropped: 0,
                windows: plan.windows.clone(),
                profile: opts.profile.then(Profile::default),
                clamps: Vec::new(),
            },
            last: None,
            sink: None,
            imu: None,
            incline: [0.0; 2],
            push_model: true,
            world,
            stop: None,
        };
        st.capture_pose(&plan);
        st.apply_settings(&plan.first);
        Ok(Engine { plan, st })
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.st.t
    }

    pub fn model(&self) -> &Model {
        &self.st.model
    }

    /// The state at the start of the latest period: time, segment, walk and
    /// phase, CoG, support centroid, error, trunk pose, joints, contacts.
    pub fn last(&self) -> Option<&TraceRow> {
        self.st.last.as_ref()
    }

    /// Where each walk sits in the run (for plots).
    pub fn windows(&self) -> &[WalkWindow] {
        &self.plan.windows
    }

    /// The control period, s.
    pub fn control_period(&self) -> f64 {
        self.plan.control_period
    }

    /// Installs an IMU: each period starts by turning the model toward its
    /// roll and pitch (step 1, by [`IMU_GAIN`]); a failed or NaN reading
    /// stops the run as a fault.
    pub fn set_imu(&mut self, imu: Box<dyn Imu>) {
        self.st.imu = Some(imu);
    }

    /// Whether the walks' pushes (`push` …) push the model: yes, unless a
    /// plant takes them.
    pub fn set_push_model(&mut self, on: bool) {
        self.st.push_model = on;
    }

    /// Stops the run at the start of the first period after `flag` is set
    /// (Ctrl-C: [`crate::interrupt::STOP`]), as an interrupted fault: the
    /// walk under way is closed as interrupted and every row so far kept.
    pub fn stop_on(&mut self, flag: &'static AtomicBool) {
        self.st.stop = Some(flag);
    }

    /// Hands every period's trace row to `sink` as the run goes (memory
    /// does not grow with the run's length).
    pub fn set_trace_sink(&mut self, sink: Box<dyn TraceSink>) {
        self.st.sink = Some(sink);
    }

    /// The joint targets of the latest period (at first: the stance).
    pub fn targets(&self) -> JointAngles {
        self.st.targets
    }

    /// Control periods run so far.
    pub fn periods(&self) -> u64 {
        self.st.periods
    }

    /// Walks measured so far.
    pub fn walks(&self) -> &[WalkMetrics] {
        &self.st.report.walks
    }

    /// How the run stands: completed (so far) or fallen.
    pub fn outcome(&self) -> &Outcome {
        &self.st.report.outcome
    }

    /// Whether the run is over (completed or fallen).
    pub fn finished(&self) -> bool {
        self.st.finished(&self.plan)
    }

    /// Runs to the end and returns the report.
    pub fn run(self) -> RunReport {
        self.run_with(None)
    }

    /// Runs to the end driving `body` beside the model (step 11, and its
    /// IMU in step 1), and returns the report.
    pub fn run_with(mut self, mut body: Option<&mut dyn Body>) -> RunReport {
        while !self.finished() {
            self.period_with(reborrow(&mut body));
        }
        self.finish()
    }

    /// The report so far (after `run`, or after a fall, a fault or an
    /// interruption).
    pub fn finish(self) -> RunReport {
        let Engine { plan, mut st } = self;
        st.report.sim_time = st.t;
        // A drive's walks grew as it went.
        st.report.windows.clone_from(&plan.windows);
        if let Some(ws) = st.walk.take() {
            // Its settle hold did not end: report what was walked.
            st.close_walk(&plan, ws, true);
        }
        st.report
    }

    /// One control period: steps 1–10, on the model alone. Does nothing
    /// once the run is finished.
    pub fn period(&mut self) {
        self.period_with(None);
    }

    /// One control period, steps 1–11, with `body` driven beside the model.
    pub fn period_with(&mut self, mut body: Option<&mut dyn Body>) {
        let Engine { plan, st } = self;
        if st.finished(plan) {
            return;
        }
        if st.stop.is_some_and(|f| f.load(Ordering::SeqCst)) {
            st.report.outcome = Outcome::Fault {
                t: st.t,
                fault: Fault::Interrupted("interrupted (Ctrl-C or SIGTERM)".into()),
            };
            return;
        }
        if let Err(reason) = st.inclination(plan.control_period, reborrow(&mut body)) {
            st.report.outcome = Outcome::Fault {
                t: st.t,
                fault: Fault::Imu(reason),
            };
            return;
        }
        let tick = st.control(plan);
        st.physics(plan, tick, body);
        st.emit_row();
        st.periods += 1;
    }

    /// Steps 2–9 of a period on their own, without the physics: for the
    /// control-tick benchmark. (Repeating it without [`Engine::period`]
    /// re-applies the same period's corrections.)
    pub fn control_only(&mut self) {
        let Engine { plan, st } = self;
        if !st.finished(plan) {
            let _ = st.control(plan);
        }
    }
}

/// The body again, for one call (a trait object behind `&mut` reborrowed
/// for a shorter lifetime).
fn reborrow<'a>(body: &'a mut Option<&mut dyn Body>) -> Option<&'a mut dyn Body> {
    match body {
        Some(b) => Some(&mut **b),
        None => None,
    }
}

impl State {
    fn finished(&self, plan: &Plan) -> bool {
        self.stretch >= plan.stretches.len() || self.report.outcome != Outcome::Completed
    }

    fn apply_settings(&mut self, s: &Settings) {
        let (kx, ky) = s.gains();
        self.balance = Balance { kx, ky };
        self.balance_on = s.balance;
    }

    /// Step 1 with an IMU: its roll and pitch become the model's, by
    /// [`IMU_GAIN`]. A failed or NaN reading is a fault.
    fn inclination(
        &mut self,
        control_period: f64,
        body: Option<&mut dyn Body>,
    ) -> Result<(), String> {
        let read = match (body.and_then(|b| b.imu(control_period)), self.imu.as_mut()) {
            (Some(read), _) => read,
            (None, Some(imu)) => imu.read(&ImuInput::of(&self.model), control_period),
            (None, None) => return Ok(()),
        };
        let [roll, pitch] = read?;
        if !(roll.is_finite() && pitch.is_finite()) {
            return Err(format!("the IMU reads roll {roll}, pitch {pitch}"));
        }
        let [r, p] = self.attitude_to_vertical();
        self.incline[0] -= IMU_GAIN * (roll - r);
        self.incline[1] -= IMU_GAIN * (pitch - p);
        self.model.incline(self.incline[0], self.incline[1]);
        Ok(())
    }

    /// The model trunk's roll and pitch against its own vertical (against
    /// its gravity, not its floor), rad: what an IMU on it would read.
    fn attitude_to_vertical(&self) -> [f64; 2] {
        let up = -self.model.gravity().normalize();
        let r = self.model.trunk_rotation().transpose() * up;
        [r.y.atan2(r.z), (-r.x).clamp(-1.0, 1.0).asin()]
    }

    /// Steps 2–9: from the model's state to the 18 joint targets.
    /// Steps 3–4's support: the feet in contact (the first `n` of the
    /// array), and the CoG projected onto them along the model's gravity
    /// (inclined by step 1).
    fn support(
        &self,
        positions: &[Vector3<f64>; LEGS],
    ) -> ([Vector2<f64>; LEGS], usize, Vector2<f64>) {
        let cog3 = self.model.cog();
        let mut feet = [Vector2::zeros(); LEGS];
        let mut n = 0;
        let mut feet_z = 0.0;
        for (c, p) in self.contacts.iter().zip(positions) {
            if *c {
                feet[n] = Vector2::new(p.x, p.y);
                feet_z += p.z;
                n += 1;
            }
        }
        let g = self.model.gravity();
        let cog = if (g.x != 0.0 || g.y != 0.0) && n > 0 {
            let drop = cog3.z - feet_z / n as f64;
            Vector2::new(cog3.x, cog3.y) + Vector2::new(g.x, g.y) * (drop / -g.z)
        } else {
            Vector2::new(cog3.x, cog3.y)
        };
        (feet, n, cog)
    }

    /// The largest change of a joint target since the period before, rad
    /// (and the targets kept for the next).
    fn target_step(&mut self) -> f64 {
        let mut step: f64 = 0.0;
        for (now, before) in self.targets.iter().zip(&self.last_targets) {
            for (a, b) in now.iter().zip(before) {
                step = step.max((a - b).abs());
            }
        }
        self.last_targets = self.targets;
        step
    }

    fn control(&mut self, plan: &Plan) -> Tick {
        let started = self.opts.profile.then(Instant::now);
        let stretch = plan.stretches[self.stretch];
        if self.k == 0 {
            self.enter(plan, stretch);
        }
        let local = self.k as f64 * plan.control_period;
        let walk = match stretch.segment {
            Segment::Walk => stretch.walk,
            _ => None,
        };
        // 1. Inclination: the model's trunk (turned toward the IMU's
        // reading, if there is one, in `inclination`).
        let attitude = self.model.trunk_attitude();
        let yaw_step = wrap(attitude[2] - self.last_yaw);
        self.last_yaw = attitude[2];
        if let Some(ws) = self.walk.as_mut() {
            ws.yaw_turned += yaw_step;
        }
        // 2. Contacts, debounced over the last period.
        if self.k > 0 || self.stretch > 0 {
            let before = self.contacts;
            self.contacts = self.debounce.take();
            if let Some(ws) = self.walk.as_mut() {
                let changed = before.iter().zip(&self.contacts).filter(|(a, b)| a != b);
                ws.contact_changes += changed.count() as u32;
            }
        }
        // 3–4. CoG and its error against the support polygon; with the
        // model's vertical inclined (step 1), the CoG projected onto the
        // support along its gravity.
        let positions = self.model.foot_positions();
        let (feet, n, cog) = self.support(&positions);
        let error = Balance::error(cog, &feet[..n]);
        if let (Some(ws), Some(_)) = (self.walk.as_mut(), walk) {
            for (leg, p) in positions.iter().enumerate() {
                if self.contacts[leg] && self.swing[leg].is_none() {
                    let d = p - self.landed[leg];
                    ws.max_slip = ws.max_slip.max(d.x.hypot(d.y));
                }
            }
        }
        // 5–6. Balance: move the trunk target against the error.
        if let (true, Some(e)) = (self.balance_on, &error) {
            // A shifted body: the CoG is held that far off the centroid.
            let c = if self.pose.shifted() {
                let shift = nalgebra::Rotation2::new(self.yaw_target)
                    * Vector2::new(self.pose.x, self.pose.y);
                Balance::error(cog - shift, &feet[..n])
                    .map_or(Vector2::zeros(), |e| self.balance.correction(&e))
            } else {
                self.balance.correction(e)
            };
            self.trunk_target.x += c.x;
            self.trunk_target.y += c.y;
        }
        let mut phase_no = 0;
        if let Some(i) = walk {
            if let Some(e) = &error {
                if let Some(ws) = self.walk.as_mut() {
                    ws.acc.sample(e.d_euc, e.margin, plan.control_period);
                }
            }
            // 7–8. The walking controller.
            phase_no = self.schedule(plan, i, local) + 1;
        }
        // 7. Feet that touched down (or ended their search) are down:
        // foothold from kinematics; the trunk's height follows them.
        self.land_swings(plan);
        self.follow_support(plan);
        // 9. Inverse kinematics against the target trunk pose, the body's
        // pose on it (moving towards the walk's).
        self.pose = self
            .pose
            .towards(&self.pose_goal, &self.pose_rate, plan.control_period);
        let clamped = self.inverse_kinematics(plan, walk.map(|i| (i, phase_no)));
        let step = self.target_step();
        if let Some(ws) = self.walk.as_mut() {
            ws.clamped += u32::from(clamped);
            ws.max_target_step = ws.max_target_step.max(step);
            // A hair over the servo's speed is rounding, not a fast step.
            ws.fast_periods += u32::from(step > plan.servo_step * (1.0 + 1e-9));
        }
        if let Some(t0) = started {
            if let Some(p) = self.report.profile.as_mut() {
                p.control += t0.elapsed();
                p.periods += 1;
            }
        }
        self.trace_row(stretch.segment, phase_no, cog, &error, attitude);
        let push = walk.and_then(|i| self.push_force(&plan.walks[i].walk, local));
        Tick {
            stretch,
            walk,
            phase_no,
            push,
        }
    }
}

/// Runs a whole program on the simulated model.
pub fn run(program: &Program, robot: &Robot, opts: RunOptions) -> Result<RunReport, Error> {
    Ok(Engine::new(program, robot, opts)?.run())
}
