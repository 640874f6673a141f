//! The walking engine: the compiled program driven through the paper's
//! layered controller (§2.2, steps 1–11) on the ODE model.
//!
//! A run is a list of segments: a start-up stand, then for every `walk` its
//! walk (time T, measured) and a settle hold after it (all feet down, not
//! counted in T, ending where the distance is measured), and for every
//! `stand` a stand. Every control period, in this order:
//! 1. inclination: the trunk's attitude (the model's, turned to the IMU's
//!    roll and pitch when there is an IMU);
//! 2. contacts: which feet touched the ground, debounced over the period;
//! 3. CoG; 4. its error against the support polygon's centroid;
//! 5. and 6. the balance controller moves the trunk target (if `balance on`);
//! 7. footholds: a foot that has landed gets its world foothold from forward
//!    kinematics of the model;
//! 8. the walking controller: stance feet stay put, swing feet follow their
//!    trajectory to the new foothold (stride along the heading, plus turn);
//! 9. inverse kinematics for the 18 joint targets (out of reach: clamped,
//!    counted, reported with the phase's span);
//! 10. the targets drive the joint controllers for the period's physics steps.
//!
//! After start-up the tick allocates nothing: all state is in fixed arrays,
//! and the trace buffer is reserved for the whole run up front.

use std::rc::Rc;
use std::time::Instant;

use nalgebra::{Rotation2, Vector2, Vector3};

use crate::control::{Balance, Debounce, Swing};
use crate::lang::{LegState, PhaseKind, Program, Span, Step, Walk};
use crate::metrics::{Accumulator, WalkMetrics};
use crate::robot::{LegGeometry, Model, Robot, SimSettings};
pub use crate::run::{Outcome, Profile, RunReport, ServoReading, TraceRow, WalkWindow};
use crate::Error;

/// Settling on the feet before the program starts, s.
pub const STARTUP_S: f64 = 1.0;
/// The run ends as a fall when the trunk is lower than this fraction of its
/// stance height, or tilts more than `FALL_TILT_DEG`.
pub const FALL_HEIGHT_FRACTION: f64 = 0.5;
pub const FALL_TILT_DEG: f64 = 45.0;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunOptions {
    /// Keep one trace row per control period.
    pub trace: bool,
    /// Time the collision, step and control stages.
    pub profile: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Startup,
    /// Index into the program's steps.
    Walk(usize),
    Settle(usize),
    Stand,
}

/// What the control half of a period hands to the physics half.
#[derive(Debug, Clone, Copy)]
struct Tick {
    seg: Segment,
    /// The program step being walked, if any.
    walk: Option<usize>,
    phase_no: usize,
    push: Option<Vector3<f64>>,
}

#[derive(Debug, Clone, Copy)]
struct Segment {
    kind: Kind,
    periods: u64,
}

/// Per-walk state that lives from the walk's start to the end of its settle.
#[derive(Debug, Clone, Copy)]
struct WalkState {
    acc: Accumulator,
    start_pos: Vector3<f64>,
    heading_world: Vector2<f64>,
    yaw_turned: f64,
    energy0: f64,
    energy: f64,
    clamped: u32,
    clamp_reported: bool,
    cycle: u32,
    phase: usize,
    /// Target yaw at the start of the current cycle (steps are turned by it).
    cycle_yaw: f64,
    recovery_per_cycle: f64,
    fell: bool,
    /// Feet that lifted or touched down (debounced), period by period.
    contact_changes: u32,
    /// Legs lifted by the program: each explains one lift and one touchdown.
    swings: u32,
    /// When the walk started, s of the run.
    t0: f64,
}

/// The engine: a model, a program, and where the run is.
pub struct Engine {
    /// Shared, so that a period can read the program while it changes the
    /// engine's state (an `Rc` clone is a count, not an allocation).
    program: Rc<Program>,
    model: Model,
    legs: [LegGeometry; 6],
    stance_height: f64,
    ground_z: f64,
    control_period: f64,
    steps_per_period: u32,
    segments: Vec<Segment>,
    seg: usize,
    /// Period index within the segment.
    k: u64,
    t: f64,
    balance: Balance,
    balance_on: bool,
    trunk_target: Vector3<f64>,
    yaw_target: f64,
    last_yaw: f64,
    foothold: [Vector3<f64>; 6],
    swing: [Option<Swing>; 6],
    targets: [[f64; 3]; 6],
    debounce: Debounce,
    contacts: [bool; 6],
    walk: Option<WalkState>,
    /// For each walk step: for each phase, for each leg, the index of the
    /// place phase that ends the swing a lift in this phase starts.
    place_of: Vec<Vec<[usize; 6]>>,
    opts: RunOptions,
    report: RunReport,
    /// The state at the start of the latest period (what `--trace` writes).
    last: Option<TraceRow>,
    /// Control periods run so far.
    periods: u64,
    /// Step 11 in robot mode: the period's targets to the servos.
    hook: Option<Hook>,
    /// Step 1 with an IMU: its roll and pitch are applied to the model.
    imu: Option<Box<dyn crate::hw::imu::Imu>>,
}

/// The share of the difference between the IMU's roll/pitch and the
/// model's that step 1 applies each period (an observer gain: a time
/// constant of about three periods). Applying all of it turns the model
/// rigidly by the IMU's noise every period, and the feet off the pivot jump
/// into and out of the ground: with `--imu sim`, turn.gait's stability
/// margin fell from 73 to −116 mm at 1.0, and stayed within 1.5 mm at 0.3.
pub const IMU_GAIN: f64 = 0.3;

/// Called once per control period with the joint targets (robot mode: send
/// them to the servos, and return the servo read, if any, for the trace); an
/// error stops the run as a fault.
pub type Hook = Box<dyn FnMut(&[[f64; 3]; 6]) -> Result<Option<ServoReading>, String>>;

fn rot2(yaw: f64) -> Rotation2<f64> {
    Rotation2::new(yaw)
}

/// The engine's physics settings from the program (those of its first walk).
pub fn sim_settings(program: &Program) -> SimSettings {
    let s = program
        .walks()
        .next()
        .map_or(&program.settings, |w| &w.settings);
    SimSettings {
        dt: s.dt,
        iterations: s.iterations,
        erp: s.erp,
        cfm: s.cfm,
        mu: s.friction,
        kp: s.kp,
        ..SimSettings::default()
    }
}

impl Engine {
    pub fn new(program: &Program, robot: &Robot, opts: RunOptions) -> Result<Engine, Error> {
        let program = Rc::new(program.clone());
        let program = &program;
        let sim = sim_settings(program);
        let model = Model::build(robot, &sim)?;
        let first = program
            .walks()
            .next()
            .map_or(&program.settings, |w| &w.settings);
        let control_period = first.control_period;
        let steps_per_period = first.steps_per_period();
        let periods = |s: f64| (s / control_period).round().max(0.0) as u64;
        let mut segments = vec![Segment {
            kind: Kind::Startup,
            periods: periods(STARTUP_S),
        }];
        let mut windows = Vec::new();
        let mut place_of = vec![Vec::new(); program.steps.len()];
        let mut t = STARTUP_S;
        for (i, step) in program.steps.iter().enumerate() {
            match step {
                Step::Walk(w) => {
                    segments.push(Segment {
                        kind: Kind::Walk(i),
                        periods: periods(w.duration()),
                    });
                    segments.push(Segment {
                        kind: Kind::Settle(i),
                        periods: periods(w.settings.settle),
                    });
                    let mut boundaries = vec![0.0];
                    boundaries.extend(w.phases.iter().map(|p| p.end));
                    windows.push(WalkWindow {
                        gait: w.gait.clone(),
                        start: t,
                        cycle_time: w.cycle_time(),
                        cycles: w.cycles,
                        boundaries,
                    });
                    t += w.duration() + w.settings.settle;
                    place_of[i] = place_phases(w);
                }
                Step::Stand { seconds, .. } => {
                    segments.push(Segment {
                        kind: Kind::Stand,
                        periods: periods(*seconds),
                    });
                    t += seconds;
                }
            }
        }
        let total_periods: u64 = segments.iter().map(|s| s.periods).sum();
        let legs = std::array::from_fn(|i| robot.leg_geometry(i as u8 + 1));
        let targets = model.joint_angles();
        let mut engine = Engine {
            program: Rc::clone(program),
            legs,
            stance_height: robot.stance.trunk_height_m,
            ground_z: robot.foot.radius_m,
            control_period,
            steps_per_period,
            segments,
            seg: 0,
            k: 0,
            t: 0.0,
            balance: Balance { kx: 0.0, ky: 0.0 },
            balance_on: false,
            trunk_target: Vector3::zeros(),
            yaw_target: 0.0,
            last_yaw: 0.0,
            foothold: [Vector3::zeros(); 6],
            swing: [None; 6],
            targets,
            debounce: Debounce::default(),
            contacts: [false; 6],
            walk: None,
            place_of,
            opts,
            report: RunReport {
                walks: Vec::new(),
                outcome: Outcome::Completed,
                sim_time: 0.0,
                trace: Vec::with_capacity(if opts.trace {
                    total_periods as usize + 1
                } else {
                    0
                }),
                windows,
                profile: opts.profile.then(Profile::default),
                clamps: Vec::new(),
            },
            model,
            last: None,
            periods: 0,
            hook: None,
            imu: None,
        };
        engine.capture_pose();
        engine.apply_settings(first);
        Ok(engine)
    }

    /// Takes the trunk's current pose as its target and every foot's
    /// current position as its foothold (all feet are down).
    fn capture_pose(&mut self) {
        let p = self.model.trunk_position();
        self.trunk_target = Vector3::new(p.x, p.y, self.stance_height);
        self.yaw_target = self.model.trunk_attitude()[2];
        self.last_yaw = self.yaw_target;
        for i in 0..6 {
            self.foothold[i] = self.foot_fk(i);
            self.foothold[i].z = self.ground_z;
        }
    }

    fn apply_settings(&mut self, s: &crate::lang::Settings) {
        let (kx, ky) = s.gains();
        self.balance = Balance { kx, ky };
        self.balance_on = s.balance;
    }

    /// Step 7: a foot's world position from the model's trunk pose and joint
    /// angles (forward kinematics).
    fn foot_fk(&self, leg: usize) -> Vector3<f64> {
        let q = self.model.joint_angles()[leg];
        self.model.trunk_position() + self.model.trunk_rotation() * self.legs[leg].forward(q)
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The state at the start of the latest period: time, segment, walk and
    /// phase, CoG, support centroid, error, trunk pose, joints, contacts.
    pub fn last(&self) -> Option<&TraceRow> {
        self.last.as_ref()
    }

    /// The control period, s.
    pub fn control_period(&self) -> f64 {
        self.control_period
    }

    /// Installs an IMU: each period starts by turning the model toward its
    /// roll and pitch (step 1, by [`IMU_GAIN`]); a failed or NaN reading
    /// stops the run as a fault.
    pub fn set_imu(&mut self, imu: Box<dyn crate::hw::imu::Imu>) {
        self.imu = Some(imu);
    }

    /// Installs step 11 (robot mode).
    pub fn set_hook(&mut self, hook: Hook) {
        self.hook = Some(hook);
    }

    /// The joint targets of the latest period (at first: the stance).
    pub fn targets(&self) -> [[f64; 3]; 6] {
        self.targets
    }

    /// Control periods run so far.
    pub fn periods(&self) -> u64 {
        self.periods
    }

    /// Walks measured so far.
    pub fn walks(&self) -> &[WalkMetrics] {
        &self.report.walks
    }

    /// How the run stands: completed (so far) or fallen.
    pub fn outcome(&self) -> &Outcome {
        &self.report.outcome
    }

    /// Whether the run is over (completed or fallen).
    pub fn finished(&self) -> bool {
        self.seg >= self.segments.len() || self.report.outcome != Outcome::Completed
    }

    /// Runs to the end and returns the report.
    pub fn run(mut self) -> RunReport {
        while !self.finished() {
            self.period();
        }
        self.finish()
    }

    /// The report so far (after `run`, or after a fall, a fault or an
    /// interruption).
    pub fn finish(mut self) -> RunReport {
        self.report.sim_time = self.t;
        if let Some(ws) = self.walk.take() {
            // Its settle hold did not end: report what was walked.
            self.close_walk(ws, true);
        }
        self.report
    }

    /// One control period. Does nothing once the run is finished.
    pub fn period(&mut self) {
        if self.finished() {
            return;
        }
        // 1. Inclination: with an IMU, its roll and pitch become the model's.
        if let Some(imu) = self.imu.as_mut() {
            let reading = imu
                .read(&self.model, self.control_period)
                .and_then(|[r, p]| {
                    if r.is_finite() && p.is_finite() {
                        Ok([r, p])
                    } else {
                        Err(format!("the IMU reads roll {r}, pitch {p}"))
                    }
                });
            match reading {
                Ok([roll, pitch]) => {
                    let [r, p, _] = self.model.trunk_attitude();
                    self.model
                        .tilt_to(r + IMU_GAIN * (roll - r), p + IMU_GAIN * (pitch - p));
                }
                Err(reason) => {
                    self.report.outcome = Outcome::Fault { t: self.t, reason };
                    return;
                }
            }
        }
        let tick = self.control();
        self.physics(tick);
        self.periods += 1;
    }

    /// Steps 1–9 of a period on their own, without the physics: for the
    /// control-tick benchmark. (Repeating it without [`Engine::period`]
    /// re-applies the same period's corrections.)
    pub fn control_only(&mut self) {
        if !self.finished() {
            let _ = self.control();
        }
    }

    /// Steps 1–9: from the model's state to the 18 joint targets.
    fn control(&mut self) -> Tick {
        let started = self.opts.profile.then(Instant::now);
        let seg = self.segments[self.seg];
        let program = Rc::clone(&self.program);
        if self.k == 0 {
            self.enter(seg.kind);
        }
        let local = self.k as f64 * self.control_period;
        let walk = match seg.kind {
            Kind::Walk(i) => match &program.steps[i] {
                Step::Walk(w) => Some((i, w)),
                Step::Stand { .. } => None,
            },
            _ => None,
        };

        // 1. Inclination: the model's trunk (turned to the IMU's reading, if
        // there is one, in `period`).
        let attitude = self.model.trunk_attitude();
        let yaw_step = wrap(attitude[2] - self.last_yaw);
        self.last_yaw = attitude[2];
        if let Some(ws) = self.walk.as_mut() {
            ws.yaw_turned += yaw_step;
        }
        // 2. Contacts, debounced over the last period.
        if self.k > 0 || self.seg > 0 {
            let before = self.contacts;
            self.contacts = self.debounce.take();
            if let Some(ws) = self.walk.as_mut() {
                let changed = before.iter().zip(&self.contacts).filter(|(a, b)| a != b);
                ws.contact_changes += changed.count() as u32;
            }
        }
        // 3–4. CoG and its error against the support polygon.
        let cog3 = self.model.cog();
        let cog = Vector2::new(cog3.x, cog3.y);
        let mut feet = [Vector2::zeros(); 6];
        let mut n = 0;
        let positions = self.model.foot_positions();
        for (c, p) in self.contacts.iter().zip(&positions) {
            if *c {
                feet[n] = Vector2::new(p.x, p.y);
                n += 1;
            }
        }
        let error = Balance::error(cog, &feet[..n]);
        // 5–6. Balance: move the trunk target against the error.
        if let (true, Some(e)) = (self.balance_on, &error) {
            let c = self.balance.correction(e);
            self.trunk_target.x += c.x;
            self.trunk_target.y += c.y;
        }
        let mut phase_no = 0;
        if let Some((i, w)) = walk {
            if let Some(e) = &error {
                if let Some(ws) = self.walk.as_mut() {
                    ws.acc.sample(e.d_euc, e.margin, self.control_period);
                }
            }
            // 7–8. The walking controller.
            phase_no = self.schedule(i, w, local) + 1;
        }
        // 7. Feet whose swing has ended are down: foothold from kinematics.
        for leg in 0..6 {
            if let Some(s) = self.swing[leg] {
                if self.t >= s.t1 - 1e-9 {
                    self.foothold[leg] = self.foot_fk(leg);
                    self.foothold[leg].z = self.ground_z;
                    self.swing[leg] = None;
                }
            }
        }
        // 9. Inverse kinematics against the target trunk pose.
        let clamped = self.inverse_kinematics(walk.map(|(_, w)| (w, phase_no)));
        if clamped {
            if let Some(ws) = self.walk.as_mut() {
                ws.clamped += 1;
            }
        }
        if let Some(t0) = started {
            if let Some(p) = self.report.profile.as_mut() {
                p.control += t0.elapsed();
                p.periods += 1;
            }
        }
        self.trace_row(seg.kind, phase_no, cog, &error, attitude);
        let push = walk.and_then(|(_, w)| self.push_force(w, local));
        Tick {
            seg,
            walk: walk.map(|(i, _)| i),
            phase_no,
            push,
        }
    }

    /// Step 10: the period's physics steps with the targets, then the fall
    /// check and the clock.
    fn physics(&mut self, tick: Tick) {
        let Tick {
            seg,
            walk,
            phase_no,
            push,
        } = tick;
        let program = Rc::clone(&self.program);
        let walk = walk.and_then(|i| match &program.steps[i] {
            Step::Walk(w) => Some((i, w)),
            Step::Stand { .. } => None,
        });
        for n in 0..self.steps_per_period {
            if let Some(f) = push {
                self.model.push_trunk(f);
            }
            let stepped = if n + 1 == self.steps_per_period {
                // Joint power is sampled once per period (see Model).
                self.model
                    .step_sampling_power(&self.targets, self.control_period)
            } else if let Some(p) = self.report.profile.as_mut() {
                let a = Instant::now();
                self.model.drive_and_collide(&self.targets);
                let b = Instant::now();
                let r = self.model.advance();
                p.collide += b - a;
                p.step += b.elapsed();
                p.physics_steps += 1;
                r
            } else {
                self.model.step(&self.targets)
            };
            self.debounce.record(&self.model.feet_in_contact());
            if let Err(e) = stepped {
                self.fall(
                    format!("the physics engine failed: {e}"),
                    walk.map(|(i, _)| i),
                    None,
                );
                return;
            }
        }
        // 11. Robot mode: the same targets to the servos.
        if let Some(hook) = self.hook.as_mut() {
            match hook(&self.targets) {
                Ok(Some(reading)) => {
                    if let Some(row) = self.last.as_mut() {
                        row.servo = Some(reading);
                    }
                    if let Some(row) = self.report.trace.last_mut() {
                        if row.t == self.t {
                            row.servo = Some(reading);
                        }
                    }
                }
                Ok(None) => {}
                Err(reason) => {
                    self.report.outcome = Outcome::Fault { t: self.t, reason };
                    return;
                }
            }
        }
        self.t += self.control_period;
        if let Some(ws) = self.walk.as_mut() {
            ws.energy = self.model.energy();
        }
        if let Some(reason) = self.fallen() {
            let span =
                walk.and_then(|(_, w)| w.phases.get(phase_no.wrapping_sub(1)).map(|p| p.span));
            self.fall(reason, walk.map(|(i, _)| i), span);
            return;
        }
        self.k += 1;
        if self.k >= seg.periods {
            self.leave(seg.kind);
            self.seg += 1;
            self.k = 0;
        }
    }

    fn enter(&mut self, kind: Kind) {
        match kind {
            Kind::Startup => {}
            Kind::Walk(i) => {
                let program = Rc::clone(&self.program);
                let Step::Walk(w) = &program.steps[i] else {
                    return;
                };
                self.apply_settings(&w.settings);
                self.capture_pose();
                let yaw = self.model.trunk_attitude()[2];
                let h = w.settings.heading + yaw;
                self.walk = Some(WalkState {
                    acc: Accumulator::default(),
                    start_pos: self.model.trunk_position(),
                    heading_world: Vector2::new(h.cos(), h.sin()),
                    yaw_turned: 0.0,
                    energy0: self.model.energy(),
                    energy: self.model.energy(),
                    clamped: 0,
                    clamp_reported: false,
                    cycle: u32::MAX,
                    phase: 0,
                    cycle_yaw: self.yaw_target,
                    recovery_per_cycle: w
                        .phases
                        .iter()
                        .filter(|p| p.kind == PhaseKind::Recovery)
                        .map(|p| p.duration())
                        .sum(),
                    fell: false,
                    contact_changes: 0,
                    swings: 0,
                    t0: self.t,
                });
            }
            Kind::Settle(_) | Kind::Stand => {}
        }
    }

    fn leave(&mut self, kind: Kind) {
        match kind {
            Kind::Walk(_) => {
                // The last place phase has ended: every foot is down.
                for leg in 0..6 {
                    if self.swing[leg].take().is_some() {
                        self.foothold[leg] = self.foot_fk(leg);
                        self.foothold[leg].z = self.ground_z;
                    }
                }
                if let Some(ws) = self.walk.as_mut() {
                    ws.energy = self.model.energy();
                }
            }
            Kind::Settle(_) => {
                if let Some(ws) = self.walk.take() {
                    self.close_walk(ws, false);
                }
            }
            Kind::Startup | Kind::Stand => {}
        }
    }

    /// Steps 7–8 for a walk at time `local` from its start: phase entries,
    /// new swings, and the trunk's feed-forward motion. Returns the phase index.
    fn schedule(&mut self, step: usize, w: &Walk, local: f64) -> usize {
        let tc_len = w.cycle_time();
        let cycle = ((local / tc_len).floor() as u32).min(w.cycles.saturating_sub(1));
        let tc = local - f64::from(cycle) * tc_len;
        let Some(mut ws) = self.walk else { return 0 };
        if ws.cycle != cycle {
            ws.cycle = cycle;
            ws.phase = 0;
            ws.cycle_yaw = self.yaw_target;
            ws.swings += self.enter_phase(step, w, 0, cycle, ws.cycle_yaw);
        }
        while ws.phase + 1 < w.phases.len() && tc >= w.phases[ws.phase].end - 1e-9 {
            ws.phase += 1;
            ws.swings += self.enter_phase(step, w, ws.phase, cycle, ws.cycle_yaw);
        }
        let phase = &w.phases[ws.phase];
        let s = &w.settings;
        // The trunk's feed-forward motion: a standard gait's recovery phase
        // pulls it by the stride (and turn); a balanced gait turns evenly.
        if phase.kind == PhaseKind::Recovery && ws.recovery_per_cycle > 0.0 {
            let f = self.control_period / ws.recovery_per_cycle;
            let advance =
                rot2(ws.cycle_yaw) * Vector2::new(s.heading.cos(), s.heading.sin()) * s.stride * f;
            self.trunk_target.x += advance.x;
            self.trunk_target.y += advance.y;
            self.yaw_target += s.turn * f;
        } else if ws.recovery_per_cycle == 0.0 && s.balance {
            self.yaw_target += s.turn * self.control_period / tc_len;
        }
        let phase_index = ws.phase;
        self.walk = Some(ws);
        phase_index
    }

    /// Entering phase `k` of cycle `cycle`: every leg it lifts starts its
    /// swing. Returns how many legs it lifted.
    fn enter_phase(&mut self, step: usize, w: &Walk, k: usize, cycle: u32, cycle_yaw: f64) -> u32 {
        let walk_start = self.t - self.k as f64 * self.control_period;
        let cycle_start = walk_start + f64::from(cycle) * w.cycle_time();
        let mut lifted = 0;
        for leg in 0..6 {
            if w.phases[k].legs[leg] != LegState::Lift {
                continue;
            }
            lifted += 1;
            let from = match self.swing[leg].take() {
                // Lifted again before touchdown was registered: from where it is.
                Some(_) => self.foot_fk(leg),
                None => self.foothold[leg],
            };
            let st = w.steps[leg];
            let d = rot2(cycle_yaw) * Vector2::new(st[0], st[1]);
            let to = Vector3::new(from.x + d.x, from.y + d.y, self.ground_z);
            let place = self.place_of[step][k][leg].min(w.phases.len() - 1);
            self.swing[leg] = Some(Swing {
                from,
                to,
                t0: cycle_start + w.phases[k].start,
                t_place: cycle_start + w.phases[place].start,
                t1: cycle_start + w.phases[place].end,
                clearance: w.settings.clearance,
            });
        }
        lifted
    }

    /// Step 9: joint targets for the feet's targets, against the level trunk
    /// target pose. Returns whether some target had to be clamped.
    fn inverse_kinematics(&mut self, walk: Option<(&Walk, usize)>) -> bool {
        let inv = rot2(-self.yaw_target);
        let mut clamped = false;
        for leg in 0..6 {
            let world = match &self.swing[leg] {
                Some(s) => s.at(self.t),
                None => self.foothold[leg],
            };
            let rel = world - self.trunk_target;
            let xy = inv * Vector2::new(rel.x, rel.y);
            let local = Vector3::new(xy.x, xy.y, rel.z);
            match self.legs[leg].inverse(local) {
                Ok(q) => self.targets[leg] = q,
                Err(u) => {
                    self.targets[leg] = u.clamped;
                    clamped = true;
                    if let (Some((w, phase_no)), Some(ws)) = (walk, self.walk.as_mut()) {
                        if !ws.clamp_reported {
                            ws.clamp_reported = true;
                            let span = w
                                .phases
                                .get(phase_no.wrapping_sub(1))
                                .map_or(w.span, |p| p.span);
                            self.report
                                .clamps
                                .push((leg + 1, span, u.reason.to_string()));
                        }
                    }
                }
            }
        }
        clamped
    }

    fn push_force(&self, w: &Walk, local: f64) -> Option<Vector3<f64>> {
        let s = &w.settings;
        let active =
            s.push > 0.0 && local >= s.push_at - 1e-9 && local < s.push_at + s.push_duration - 1e-9;
        active.then(|| {
            let dir = self.yaw_target + s.push_direction;
            Vector3::new(dir.cos(), dir.sin(), 0.0) * s.push
        })
    }

    /// Why the robot counts as fallen or the model as diverged, if it does.
    fn fallen(&self) -> Option<String> {
        let p = self.model.trunk_position();
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Some("the simulation diverged (the trunk position is not finite)".into());
        }
        if self.model.max_joint_error() > 0.01 {
            return Some(format!(
                "the simulation diverged (a joint came {:.1} mm apart)",
                self.model.max_joint_error() * 1e3
            ));
        }
        if p.z < FALL_HEIGHT_FRACTION * self.stance_height {
            return Some(format!(
                "the trunk dropped to {:.1} mm above the ground (stance {:.1} mm)",
                p.z * 1e3,
                self.stance_height * 1e3
            ));
        }
        let tilt = self.model.tilt().to_degrees();
        if tilt > FALL_TILT_DEG {
            return Some(format!("the trunk tilted {tilt:.0} deg"));
        }
        None
    }

    fn fall(&mut self, reason: String, walk: Option<usize>, span: Option<Span>) {
        if let Some(ws) = self.walk.as_mut() {
            ws.fell = true;
        }
        self.report.outcome = Outcome::Fell {
            t: self.t,
            reason,
            walk,
            span,
        };
    }

    /// The walk's row of Table 2. `interrupted`: the run stopped before the
    /// settle hold ended, so T is the time walked (never more than planned).
    fn close_walk(&mut self, ws: WalkState, interrupted: bool) {
        let program = Rc::clone(&self.program);
        let Some(Step::Walk(w)) = self.walk_step_index().map(|i| &program.steps[i]) else {
            return;
        };
        let moved = self.model.trunk_position() - ws.start_pos;
        let distance = Vector2::new(moved.x, moved.y).dot(&ws.heading_world);
        let t = if interrupted {
            (self.t - ws.t0).clamp(0.0, w.duration())
        } else {
            w.duration()
        };
        let cycles_walked = if interrupted && w.cycle_time() > 0.0 {
            t / w.cycle_time()
        } else {
            f64::from(w.cycles)
        };
        let energy = ws.energy - ws.energy0;
        let weight = self.model.total_mass() * 9.81;
        self.report.walks.push(WalkMetrics {
            gait: w.gait.clone(),
            file: w.file.display().to_string(),
            cycles: w.cycles,
            duration_s: t,
            distance_mm: distance * 1e3,
            velocity_mm_s: if t > 0.0 { distance / t * 1e3 } else { 0.0 },
            nominal_velocity_mm_s: w.nominal_velocity() * 1e3,
            mean_error_mm: ws.acc.mean_mm(),
            rms_error_mm: ws.acc.rms_mm(),
            area_mm_s: ws.acc.area_mm_s(),
            max_error_mm: ws.acc.max_mm(),
            min_stability_margin_mm: ws.acc.min_margin_mm(),
            turn_deg: ws.yaw_turned.to_degrees(),
            energy_j: energy,
            cost_of_transport: if distance > 0.0 {
                energy / (weight * distance)
            } else {
                0.0
            },
            clamped_periods: ws.clamped,
            contact_changes: ws.contact_changes,
            swings: ws.swings,
            balance: w.settings.balance,
            fell: ws.fell,
            interrupted,
            cycles_walked,
        });
    }

    /// The index of the program step being measured: the walk or settle
    /// segment just passed.
    fn walk_step_index(&self) -> Option<usize> {
        self.segments[..=self.seg.min(self.segments.len() - 1)]
            .iter()
            .rev()
            .find_map(|s| match s.kind {
                Kind::Walk(i) | Kind::Settle(i) => Some(i),
                _ => None,
            })
    }

    fn trace_row(
        &mut self,
        kind: Kind,
        phase_no: usize,
        cog: Vector2<f64>,
        e: &Option<crate::control::balance::BalanceError>,
        attitude: [f64; 3],
    ) {
        let p = self.model.trunk_position();
        let walk_no = self.report.walks.len() + usize::from(self.walk.is_some());
        let (centroid, d, d_euc, margin) = match e {
            Some(e) => (
                [e.centroid.x, e.centroid.y],
                [e.d.x, e.d.y],
                e.d_euc,
                e.margin,
            ),
            None => ([f64::NAN; 2], [f64::NAN; 2], f64::NAN, f64::NAN),
        };
        let row = TraceRow {
            t: self.t,
            segment: match kind {
                Kind::Startup => 0,
                Kind::Walk(_) => 1,
                Kind::Settle(_) => 2,
                Kind::Stand => 3,
            },
            walk: if self.walk.is_some() {
                walk_no as u16
            } else {
                0
            },
            phase: phase_no as u16,
            cog: [cog.x, cog.y],
            centroid,
            d,
            d_euc,
            margin,
            trunk: [p.x, p.y, p.z, attitude[0], attitude[1], attitude[2]],
            targets: self.targets,
            angles: self.model.joint_angles(),
            contacts: self.contacts,
            servo: None,
        };
        self.last = Some(row);
        if self.opts.trace && self.report.trace.len() < self.report.trace.capacity() {
            self.report.trace.push(row);
        }
    }
}

/// For each phase, for each leg lifted in it, the index of the phase that
/// puts it down (the check guarantees one exists in the cycle).
fn place_phases(w: &Walk) -> Vec<[usize; 6]> {
    let n = w.phases.len();
    let mut out = vec![[n.saturating_sub(1); 6]; n];
    let mut next = [n.saturating_sub(1); 6];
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

fn wrap(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a < -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// Runs a whole program on the simulated model.
pub fn run(program: &Program, robot: &Robot, opts: RunOptions) -> Result<RunReport, Error> {
    Ok(Engine::new(program, robot, opts)?.run())
}
