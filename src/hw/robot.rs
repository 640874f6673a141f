//! Robot mode: the engine's 18 joint targets go to the AX-12 servos over a
//! Protocol 1.0 bus (rustypot over serialport), paced to the control period.
//! Start-up pings and checks every servo, writes its limits and stands the
//! robot up slowly; every period sends one SYNC_WRITE of 18 goal positions
//! and reads one servo's position, load, voltage and temperature (round
//! robin); any fault stops new motion, holds or turns the torque off, and
//! says what happened on which servo.

use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rustypot::{CommunicationErrorKind, DynamixelProtocolHandler};
use serde::Serialize;
use serialport::SerialPort;

use super::protocol::error_bit;
use super::servo_map::ServoMap;
use crate::robot::description::Compliance;
use crate::robot::kinematics::JOINT_NAMES;
use crate::robot::Robot;
use crate::run::ServoReading;

/// What to do when a fault stops the walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnFault {
    /// Keep the last goal positions: the servos hold the pose.
    Hold,
    /// Turn every servo's torque off.
    TorqueOff,
}

impl OnFault {
    /// What the servos do after a fault, for the message.
    pub fn outcome(self) -> &'static str {
        match self {
            OnFault::Hold => "the servos hold their last pose",
            OnFault::TorqueOff => "the torque is off",
        }
    }
}

/// Bus traffic and readings, reported by `gait run --robot --json`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct LinkStats {
    pub periods: u64,
    pub sync_writes: u64,
    pub reads: u64,
    pub retries: u64,
    pub checksum_errors: u64,
    /// Bytes sent and received (whole packets).
    pub bytes_out: u64,
    pub bytes_in: u64,
    /// The last reading of each servo: id, position (ticks), load, voltage (0.1 V), temperature (°C).
    pub last_status: Vec<(u8, u16, u16, u8, u8)>,
    /// Periods whose work (bus traffic, and the engine before it) ended after
    /// the period was due, and the latest of them, ms.
    pub overruns: u64,
    pub worst_overrun_ms: f64,
    /// The largest distance of a servo read from its goal, degrees, and its id.
    pub worst_following_error_deg: f64,
    pub worst_following_id: u8,
}

/// Paces a loop to a fixed period: called when a period's work is done, it
/// returns how long to sleep until the period's end, and counts the periods
/// whose work ran past it. A late period is followed at once by the next,
/// which gets a whole period: the loop never hurries to catch up.
#[derive(Debug, Clone)]
pub struct Pacer {
    period: Duration,
    /// When the current period started (None before the first).
    start: Option<Instant>,
    pub overruns: u64,
    pub worst_overrun: Duration,
}

impl Pacer {
    pub fn new(period: Duration) -> Pacer {
        Pacer {
            period,
            start: None,
            overruns: 0,
            worst_overrun: Duration::ZERO,
        }
    }

    /// The end of a period's work at `now`: the sleep until the period ends
    /// (the first period ends a whole period after the first call).
    pub fn tick(&mut self, now: Instant) -> Duration {
        let end = self.start.unwrap_or(now) + self.period;
        if now > end {
            self.overruns += 1;
            self.worst_overrun = self.worst_overrun.max(now - end);
            self.start = Some(now);
            return Duration::ZERO;
        }
        self.start = Some(end);
        end - now
    }
}

/// One servo as `gait servos` finds it: what it answers to a read of its
/// control table, against the robot file's map.
#[derive(Debug, Clone, Serialize)]
pub struct ServoSurvey {
    pub id: u8,
    pub leg: usize,
    pub joint: &'static str,
    /// Why it could not be read (no answer, an error bit); the rest is empty then.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    pub model: Option<u16>,
    pub firmware: Option<u8>,
    pub position_ticks: Option<u16>,
    /// The present position as the joint's kinematic angle.
    pub angle_deg: Option<f64>,
    pub voltage_v: Option<f64>,
    pub temperature_c: Option<u8>,
    pub torque_on: Option<bool>,
    /// What is worth a look but does not stop a walk.
    pub notes: Vec<String>,
}

/// The AX-12's supply range, V (below it the servo flags a voltage error).
const SUPPLY_V: (f64, f64) = (9.0, 12.6);

/// How long to wait for a status packet by default (`--bus-timeout`). An
/// AX-12 answers within a millisecond (plus its return delay, 500 µs at the
/// factory's setting, and a USB adapter's latency timer); the emulator,
/// through a pseudo-terminal on a loaded machine, sometimes takes over 10 ms.
pub const BUS_TIMEOUT_MS: u64 = 30;

/// How the bus is driven: its baud rate, and how long a status packet may
/// take before the read is tried again (up to [`RETRY_BUDGET`] tries).
#[derive(Debug, Clone, Copy)]
pub struct BusSettings {
    pub baud: u32,
    pub timeout: Duration,
}

impl Default for BusSettings {
    fn default() -> Self {
        BusSettings {
            baud: 1_000_000,
            timeout: Duration::from_millis(BUS_TIMEOUT_MS),
        }
    }
}

/// How far outside its joint's limits a servo may be at start-up, degrees:
/// the stand-up moves it onto the nearest limit in its first period (at the
/// moving speed, under 30 ms for 10°). Further out, start-up refuses rather
/// than swing the leg.
pub const OUTSIDE_LIMITS_DEG: f64 = 10.0;

/// Tries per read before a servo counts as not answering.
pub const RETRY_BUDGET: u32 = 3;
/// More checksum errors than this in the last 100 periods is a fault.
pub const CHECKSUM_LIMIT: u32 = 3;

/// One SYNC_WRITE of 18 goal positions: header, id, length, instruction,
/// address, data length, 18 × (id + 2 bytes), checksum.
const SYNC_WRITE_BYTES: u64 = 8 + 18 * 3;
/// The same with each servo's moving speed after its goal (2 more bytes).
const SYNC_WRITE_SPEED_BYTES: u64 = 8 + 18 * 5;
const READ_BYTES: u64 = 8;
const STATUS_BYTES: u64 = 6;

/// The robot's servos as the engine sees them: joint angles in radians,
/// leg-major (leg 1 coxa first), never a goal outside the joint limits.
/// [`RobotLink`] is the Dynamixel Protocol 1.0 implementation (AX-12,
/// AX-12A, AX-18A over serialport, through rustypot).
pub trait ServoBus {
    /// Start-up: find every servo, check its model, write its return delay,
    /// angle and torque limits, turn its torque on.
    fn start(&mut self) -> Result<(), String>;
    /// Moves from the present positions to `targets` over `seconds`, paced.
    fn move_to(&mut self, targets: &[[f64; 3]; 6], seconds: f64) -> Result<(), String>;
    /// Step 11: the period's targets to the servos, one servo's status read
    /// (in turn), then the wait for the period's end.
    fn period(&mut self, targets: &[[f64; 3]; 6]) -> Result<ServoReading, String>;
    /// After a fault: hold the last pose, or turn the torque off.
    fn on_fault(&mut self);
    /// Sits down into `sit` and turns the torque off.
    fn shut_down(&mut self, sit: &[[f64; 3]; 6]) -> Result<(), String>;
    /// What the bus carried per control period, for `--profile`.
    fn bus_cost(&self) -> String;
    /// Traffic and readings so far, for `--json`.
    fn stats(&self) -> &LinkStats;
}

pub struct RobotLink {
    port: Box<dyn SerialPort>,
    dph: DynamixelProtocolHandler,
    map: ServoMap,
    pub on_fault: OnFault,
    pub baud: u32,
    period: Duration,
    next_read: usize,
    recent_checksum: Vec<u64>,
    pacer: Pacer,
    pub stats: LinkStats,
    last_goals: [(u8, u16); 18],
    /// The moving speed register's value, sent after every goal, if set.
    moving_speed: Option<u16>,
    /// Written to every servo at start-up, if the robot file sets it.
    compliance: Option<Compliance>,
    /// Degrees per position tick, and the following error that is a fault.
    deg_per_tick: f64,
    max_following_error_deg: f64,
}

/// Set by Ctrl-C (or SIGTERM) in robot mode: the next bus write fails.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Robot mode: Ctrl-C or SIGTERM becomes a fault at the next control period
/// (the walk stops, the servos hold or go limp, the trace is kept, exit 2)
/// instead of killing the process mid-packet.
pub fn catch_interrupts() {
    // A second call (a REPL session, a test) keeps the first handler.
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
}

fn describe(map: &ServoMap, id: u8) -> String {
    match map.joints.iter().find(|j| j.id == id) {
        Some(j) => format!("servo {id} (leg {} {})", j.leg + 1, JOINT_NAMES[j.joint]),
        None => format!("servo {id}"),
    }
}

impl RobotLink {
    /// Opens the serial port at the bus's baud rate and timeout.
    pub fn open(
        path: &str,
        bus: BusSettings,
        robot: &Robot,
        on_fault: OnFault,
        period: f64,
    ) -> Result<RobotLink, String> {
        let port = serialport::new(path, bus.baud)
            .timeout(bus.timeout)
            .open()
            .map_err(|e| format!("cannot open the servo bus {path}: {e}"))?;
        Ok(RobotLink {
            port,
            dph: DynamixelProtocolHandler::v1(),
            map: ServoMap::new(robot),
            on_fault,
            baud: bus.baud,
            period: Duration::from_secs_f64(period),
            next_read: 0,
            recent_checksum: Vec::new(),
            pacer: Pacer::new(Duration::from_secs_f64(period)),
            stats: LinkStats::default(),
            last_goals: [(0, 512); 18],
            moving_speed: robot.servo.moving_speed_units(),
            compliance: robot.servo.compliance,
            deg_per_tick: robot.servo.range_deg / f64::from(robot.servo.ticks),
            max_following_error_deg: robot.servo.max_following_error_deg,
        })
    }

    fn comm_error(&mut self, id: u8, e: &(dyn std::error::Error + 'static)) -> String {
        let who = describe(&self.map, id);
        if let Some(c) = e.downcast_ref::<CommunicationErrorKind>() {
            return match c {
                CommunicationErrorKind::TimeoutError => format!("{who} does not answer (timeout)"),
                CommunicationErrorKind::ChecksumError => {
                    format!("{who} answers with bad checksums")
                }
                other => format!("{who}: {other}"),
            };
        }
        if let Some(io) = e.downcast_ref::<io::Error>() {
            if io.kind() == io::ErrorKind::TimedOut {
                return format!("{who} does not answer (timeout)");
            }
            return format!("the servo bus is gone ({io})");
        }
        if let Some(se) = e.downcast_ref::<serialport::Error>() {
            return format!("the servo bus is gone ({se})");
        }
        format!("{who}: {e}")
    }

    /// Reads `len` bytes at `addr` of `id`, retrying up to the budget.
    fn read(&mut self, id: u8, addr: u8, len: u8) -> Result<Vec<u8>, String> {
        let mut last = String::new();
        for attempt in 0..RETRY_BUDGET {
            if attempt > 0 {
                self.stats.retries += 1;
            }
            self.stats.reads += 1;
            self.stats.bytes_out += READ_BYTES;
            match self.dph.read_with_error(self.port.as_mut(), id, addr, len) {
                Ok((data, _)) if data.len() != usize::from(len) => {
                    // A malformed status: retried like a bad checksum.
                    self.stats.bytes_in += STATUS_BYTES + data.len() as u64;
                    last = format!(
                        "{} answers {} bytes to a read of {len} (a malformed status)",
                        describe(&self.map, id),
                        data.len()
                    );
                }
                Ok((data, status)) => {
                    self.stats.bytes_in += STATUS_BYTES + data.len() as u64;
                    if !status.is_ok() {
                        let bits = error_bit::names(status.byte());
                        return Err(format!(
                            "{} reports an error: {}",
                            describe(&self.map, id),
                            bits.join(", ")
                        ));
                    }
                    return Ok(data);
                }
                Err(e) => {
                    // A port that is gone is final; a timeout is retried.
                    if e.downcast_ref::<io::Error>()
                        .is_some_and(|io| io.kind() != io::ErrorKind::TimedOut)
                    {
                        return Err(self.comm_error(id, e.as_ref()));
                    }
                    if matches!(
                        e.downcast_ref::<CommunicationErrorKind>(),
                        Some(CommunicationErrorKind::ChecksumError)
                    ) {
                        self.stats.checksum_errors += 1;
                        self.recent_checksum.push(self.stats.periods);
                    }
                    last = self.comm_error(id, e.as_ref());
                }
            }
        }
        Err(format!("{last}, {RETRY_BUDGET} tries"))
    }

    fn write(&mut self, id: u8, addr: u8, data: &[u8]) -> Result<(), String> {
        self.stats.bytes_out += 7 + data.len() as u64;
        self.dph
            .write(self.port.as_mut(), id, addr, data)
            .map_err(|e| self.comm_error(id, e.as_ref()))?;
        self.stats.bytes_in += STATUS_BYTES;
        Ok(())
    }

    /// One paced control period on the bus: the goals in one SYNC_WRITE,
    /// one servo's status read (round robin) and checked (error bits,
    /// following error, the checksum error rate), then the wait for the
    /// period's end. The walk, the stand-up and the sit-down all go through it.
    fn step(&mut self, goals: &[(u8, u16); 18]) -> Result<ServoReading, String> {
        self.send(goals)?;
        let joint = self.map.joints[self.next_read];
        let id = joint.id;
        self.next_read = (self.next_read + 1) % self.map.joints.len();
        let status = self.read(id, 36, 8)?;
        let (pos, load) = (
            u16::from_le_bytes([status[0], status[1]]),
            u16::from_le_bytes([status[4], status[5]]),
        );
        match self.stats.last_status.iter_mut().find(|s| s.0 == id) {
            Some(s) => *s = (id, pos, load, status[6], status[7]),
            None => self
                .stats
                .last_status
                .push((id, pos, load, status[6], status[7])),
        }
        // The servo had the last period to reach this goal (or the one
        // before it, one period's step away at most, under 1°).
        let goal = goals.iter().find(|g| g.0 == id).map_or(pos, |g| g.1);
        let following = f64::from(pos.abs_diff(goal)) * self.deg_per_tick;
        if following > self.stats.worst_following_error_deg {
            self.stats.worst_following_error_deg = following;
            self.stats.worst_following_id = id;
        }
        if following > self.max_following_error_deg {
            return Err(format!(
                "{} is {following:.1}° from its goal (limit {}°, servo.max_following_error_deg): blocked, or too weak for its load",
                describe(&self.map, id),
                self.max_following_error_deg
            ));
        }
        let window = self.stats.periods.saturating_sub(100);
        self.recent_checksum.retain(|&p| p >= window);
        if self.recent_checksum.len() as u32 > CHECKSUM_LIMIT {
            return Err(format!(
                "{} checksum errors in the last 100 periods (limit {CHECKSUM_LIMIT}), last from {}",
                self.recent_checksum.len(),
                describe(&self.map, id)
            ));
        }
        self.pace();
        // Present load: 10 bits of magnitude (of 1023, the stall torque),
        // bit 10 set when turning clockwise (negative servo angles).
        let magnitude = f64::from(load & 0x3FF) / 1023.0;
        let servo_sign = if load & 0x400 != 0 { -1.0 } else { 1.0 };
        Ok(ServoReading {
            id,
            angle: self.map.to_angle(&joint, pos),
            load: magnitude * servo_sign * self.map.sign(&joint),
            voltage: f64::from(status[6]) / 10.0,
            temperature: f64::from(status[7]),
        })
    }

    fn send(&mut self, goals: &[(u8, u16); 18]) -> Result<(), String> {
        if INTERRUPTED.load(Ordering::SeqCst) {
            return Err("interrupted (Ctrl-C or SIGTERM)".into());
        }
        let ids: Vec<u8> = goals.iter().map(|g| g.0).collect();
        // Goal position (address 30), then the moving speed (32) if set.
        let data: Vec<Vec<u8>> = goals
            .iter()
            .map(|g| {
                let mut d = g.1.to_le_bytes().to_vec();
                if let Some(speed) = self.moving_speed {
                    d.extend_from_slice(&speed.to_le_bytes());
                }
                d
            })
            .collect();
        self.dph
            .sync_write(self.port.as_mut(), &ids, 30, &data)
            .map_err(|e| {
                format!(
                    "cannot write to the servo bus: {}",
                    self.comm_error(0, e.as_ref())
                )
            })?;
        self.stats.sync_writes += 1;
        self.stats.bytes_out += self.sync_write_bytes();
        self.last_goals = *goals;
        Ok(())
    }

    /// Sleeps until the next control period is due.
    fn pace(&mut self) {
        std::thread::sleep(self.pacer.tick(Instant::now()));
        self.stats.periods += 1;
        self.stats.overruns = self.pacer.overruns;
        self.stats.worst_overrun_ms = self.pacer.worst_overrun.as_secs_f64() * 1e3;
    }

    /// Torque off on every servo: a SYNC_WRITE, which no servo answers (a
    /// broadcast WRITE would leave the client waiting for a status).
    fn torque_off(&mut self) -> Result<(), String> {
        let ids: Vec<u8> = self.map.joints.iter().map(|j| j.id).collect();
        let data = vec![vec![0u8]; ids.len()];
        self.stats.bytes_out += 8 + 2 * ids.len() as u64;
        self.dph
            .sync_write(self.port.as_mut(), &ids, 24, &data)
            .map_err(|e| format!("cannot turn the torque off: {e}"))
    }

    fn sync_write_bytes(&self) -> u64 {
        if self.moving_speed.is_some() {
            SYNC_WRITE_SPEED_BYTES
        } else {
            SYNC_WRITE_BYTES
        }
    }
}

impl RobotLink {
    /// Reads every mapped servo's control table (addresses 0–49, one READ
    /// each) without changing anything: `gait servos`.
    pub fn survey(&mut self) -> Vec<ServoSurvey> {
        let joints = self.map.joints.clone();
        joints
            .iter()
            .map(|j| {
                let mut s = ServoSurvey {
                    id: j.id,
                    leg: j.leg + 1,
                    joint: JOINT_NAMES[j.joint],
                    error: None,
                    model: None,
                    firmware: None,
                    position_ticks: None,
                    angle_deg: None,
                    voltage_v: None,
                    temperature_c: None,
                    torque_on: None,
                    notes: Vec::new(),
                };
                let t = match self.read(j.id, 0, 50) {
                    Ok(t) => t,
                    Err(e) => {
                        s.error = Some(e);
                        return s;
                    }
                };
                let word = |a: usize| u16::from_le_bytes([t[a], t[a + 1]]);
                let model = word(0);
                if model != 12 && model != 18 {
                    s.error = Some(format!(
                        "{} is model {model}, not an AX-12 (12) or AX-18A (18)",
                        describe(&self.map, j.id)
                    ));
                }
                let position = word(36);
                let volts = f64::from(t[42]) / 10.0;
                let (lo, hi) = self.map.limit_ticks(j);
                if !(lo..=hi).contains(&position) {
                    s.notes.push(format!(
                        "at {position} ticks, outside its joint's limits ({lo}..{hi}): the stand-up moves it in slowly"
                    ));
                }
                if !(SUPPLY_V.0..=SUPPLY_V.1).contains(&volts) {
                    s.notes.push(format!(
                        "supply {volts:.1} V, outside the AX-12's {:.1}..{:.1} V",
                        SUPPLY_V.0, SUPPLY_V.1
                    ));
                }
                if t[43] >= t[11] {
                    s.notes.push(format!("{} °C, at its {} °C limit", t[43], t[11]));
                }
                s.model = Some(model);
                s.firmware = Some(t[2]);
                s.position_ticks = Some(position);
                // `+ 0.0` turns a mirrored joint's −0.0 into 0.0.
                s.angle_deg = Some(self.map.to_angle(j, position).to_degrees() + 0.0);
                s.voltage_v = Some(volts);
                s.temperature_c = Some(t[43]);
                s.torque_on = Some(t[24] != 0);
                s
            })
            .collect()
    }
}

impl ServoBus for RobotLink {
    /// Pings every servo of the map, checks its model (AX-12: 12, AX-18A:
    /// 18), writes its return delay, angle and torque limits (and the
    /// compliance, if the robot file sets it), and turns its torque on.
    fn start(&mut self) -> Result<(), String> {
        let joints = self.map.joints.clone();
        for j in &joints {
            // Ctrl-C before the torque goes on: stop here, nothing moves.
            if INTERRUPTED.load(Ordering::SeqCst) {
                return Err(format!(
                    "interrupted (Ctrl-C or SIGTERM) during start-up, before {}; no torque was turned on",
                    describe(&self.map, j.id)
                ));
            }
            let model = self.read(j.id, 0, 2)?;
            let model = u16::from_le_bytes([model[0], model[1]]);
            if model != 12 && model != 18 {
                return Err(format!(
                    "{} is model {model}, not an AX-12 (12) or AX-18A (18)",
                    describe(&self.map, j.id)
                ));
            }
            let (lo, hi) = self.map.limit_ticks(j);
            let p = self.read(j.id, 36, 2)?;
            let present = u16::from_le_bytes([p[0], p[1]]);
            let outside = f64::from(lo.saturating_sub(present).max(present.saturating_sub(hi)));
            if outside * self.deg_per_tick > OUTSIDE_LIMITS_DEG {
                let deg = |ticks: u16| self.map.to_angle(j, ticks).to_degrees();
                let (a, b) = (deg(lo).min(deg(hi)), deg(lo).max(deg(hi)));
                return Err(format!(
                    "{} is at {:.1}°, {:.1}° outside its joint's limits ({a:.1} to {b:.1}°): \
                     move the leg inside them by hand (no torque was turned on)",
                    describe(&self.map, j.id),
                    deg(present),
                    outside * self.deg_per_tick
                ));
            }
            self.write(j.id, 5, &[5])?; // return delay 10 µs
            let mut limits = [0u8; 4];
            limits[..2].copy_from_slice(&lo.to_le_bytes());
            limits[2..].copy_from_slice(&hi.to_le_bytes());
            self.write(j.id, 6, &limits)?;
            self.write(j.id, 34, &1023u16.to_le_bytes())?; // torque limit: the full stall torque
            if let Some(c) = self.compliance {
                // CW and CCW margins, CW and CCW slopes; then the punch.
                let (m, sl) = (c.margin_ticks, c.slope_ticks);
                self.write(j.id, 26, &[m, m, sl, sl])?;
                self.write(j.id, 48, &c.punch.to_le_bytes())?;
            }
        }
        for j in &joints {
            self.write(j.id, 24, &[1])?;
        }
        Ok(())
    }

    /// Moves from the servos' present positions to `targets` over `seconds`,
    /// one SYNC_WRITE per control period (the stand-up).
    fn move_to(&mut self, targets: &[[f64; 3]; 6], seconds: f64) -> Result<(), String> {
        let goals = self.map.goals(targets);
        let mut start = [0.0f64; 18];
        for (k, (id, _)) in goals.iter().enumerate() {
            let p = self.read(*id, 36, 2)?;
            // From inside the limits: a servo a little outside them (start-up
            // allows OUTSIDE_LIMITS_DEG) goes to the nearest one first.
            let (lo, hi) = self.map.limit_ticks(&self.map.joints[k]);
            start[k] = f64::from(u16::from_le_bytes([p[0], p[1]]).clamp(lo, hi));
        }
        let n = (seconds / self.period.as_secs_f64()).round().max(1.0) as u32;
        for step in 1..=n {
            let f = f64::from(step) / f64::from(n);
            let mut g = goals;
            for (k, slot) in g.iter_mut().enumerate() {
                slot.1 = (start[k] + (f64::from(goals[k].1) - start[k]) * f).round() as u16;
            }
            self.step(&g)?;
        }
        Ok(())
    }

    /// Step 11 of a control period: one SYNC_WRITE of the targets, one
    /// servo's status read (round robin), then wait for the period's end.
    fn period(&mut self, targets: &[[f64; 3]; 6]) -> Result<ServoReading, String> {
        // A NaN would become the middle of the joint's range (see
        // `ServoMap::to_ticks`): a jump. Nothing is sent instead.
        if let Some(j) = self
            .map
            .joints
            .iter()
            .find(|j| !targets[j.leg][j.joint].is_finite())
        {
            return Err(format!(
                "the engine's target for {} is {}; nothing was sent",
                describe(&self.map, j.id),
                targets[j.leg][j.joint]
            ));
        }
        let goals = self.map.goals(targets);
        self.step(&goals)
    }

    /// After a fault: hold the last pose, or turn the torque off.
    fn on_fault(&mut self) {
        if self.on_fault == OnFault::TorqueOff {
            let _ = self.torque_off();
        }
    }

    /// Sits down (the trunk lowered onto its belly over 1.5 s) and turns
    /// the torque off.
    fn shut_down(&mut self, sit: &[[f64; 3]; 6]) -> Result<(), String> {
        self.move_to(sit, 1.5)?;
        self.torque_off()
    }

    /// Bytes on the wire per control period, and the time they take at the
    /// baud rate (10 bits a byte), beside the minimum: one SYNC_WRITE of 18
    /// goal positions (and moving speeds, when they are set).
    fn bus_cost(&self) -> String {
        let periods = self.stats.periods.max(1) as f64;
        let bytes = (self.stats.bytes_out + self.stats.bytes_in) as f64 / periods;
        let ms = |b: f64| b * 10.0 / f64::from(self.baud) * 1e3;
        let min = self.sync_write_bytes();
        let what = if self.moving_speed.is_some() {
            "goals and speeds"
        } else {
            "goals"
        };
        format!(
            "bus: {bytes:.1} bytes per control period, {:.3} ms at {} baud (minimum: one SYNC_WRITE of 18 {what}, {min} bytes, {:.3} ms)\n\
             pacing: {} of {} periods overran (worst {:.1} ms late)",
            ms(bytes),
            self.baud,
            ms(min as f64),
            self.stats.overruns,
            self.stats.periods,
            self.stats.worst_overrun_ms
        )
    }

    fn stats(&self) -> &LinkStats {
        &self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Read, Write};

    fn hex(s: &str) -> Vec<u8> {
        s.split_whitespace()
            .map(|b| u8::from_str_radix(b, 16).unwrap())
            .collect()
    }

    /// A pseudo-terminal pair: rustypot writes on one end, the test reads
    /// the bytes it put on the wire from the other.
    fn wire() -> (serialport::TTYPort, serialport::TTYPort) {
        let (mut master, mut slave) = serialport::TTYPort::pair().expect("a pseudo-terminal");
        master.set_timeout(Duration::from_secs(2)).unwrap();
        slave.set_timeout(Duration::from_secs(2)).unwrap();
        (master, slave)
    }

    /// The library the link delegates to, called as `RobotLink` calls it,
    /// writes the bytes of the e-manual's Protocol 1.0 SYNC_WRITE example
    /// (goal position and moving speed of ids 0 to 3).
    #[test]
    fn rustypot_sync_write_is_the_robotis_example() {
        let (mut master, mut slave) = wire();
        let data = vec![
            vec![0x10, 0x00, 0x50, 0x01],
            vec![0x20, 0x02, 0x60, 0x03],
            vec![0x30, 0x00, 0x70, 0x01],
            vec![0x20, 0x02, 0x80, 0x03],
        ];
        DynamixelProtocolHandler::v1()
            .sync_write(&mut slave, &[0, 1, 2, 3], 0x1E, &data)
            .unwrap();
        let want = hex(
            "FF FF FE 18 83 1E 04 00 10 00 50 01 01 20 02 60 03 02 30 00 70 01 03 20 02 80 03 12",
        );
        let mut got = vec![0; want.len()];
        master.read_exact(&mut got).unwrap();
        assert_eq!(got, want);
    }

    /// And its READ_DATA is the e-manual's (the temperature of id 1), and it
    /// takes the example's status packet apart: one byte, 0x20 (32 °C).
    #[test]
    fn rustypot_read_is_the_robotis_example() {
        let (mut master, mut slave) = wire();
        let servo = std::thread::spawn(move || {
            let mut got = [0; 8];
            master.read_exact(&mut got).unwrap();
            master.write_all(&hex("FF FF 01 03 00 20 DB")).unwrap();
            // Handed back, not dropped: a closed master end fails the read.
            (got, master)
        });
        let (data, status) = DynamixelProtocolHandler::v1()
            .read_with_error(&mut slave, 1, 0x2B, 1)
            .unwrap();
        let (sent, _master) = servo.join().unwrap();
        assert_eq!(sent.to_vec(), hex("FF FF 01 04 02 2B 01 CC"));
        assert_eq!((data, status.is_ok()), (vec![0x20], true));
    }

    /// A NaN target is a fault before anything goes out: the emulated bus
    /// sees the start-up and the stand-up, and no SYNC_WRITE after them.
    #[test]
    fn a_nan_target_sends_nothing() {
        use crate::hw::emulator::{serve, Emulator};
        use std::sync::Arc;
        let robot = Robot::default_hexapod();
        let link = std::env::temp_dir().join(format!("gaitscript-nan-{}", std::process::id()));
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let ids: Vec<u8> = robot.servo.map.iter().map(|m| m.id).collect();
        let path = link.clone();
        let bus = std::thread::spawn(move || {
            let mut emu = Emulator::new(ids, Vec::new());
            serve(&path, &mut emu, &flag).unwrap();
            emu.final_stats().packets.get("SYNC_WRITE").copied()
        });
        while !link.exists() {
            std::thread::sleep(Duration::from_millis(5));
        }
        let settings = BusSettings {
            timeout: Duration::from_millis(250),
            ..BusSettings::default()
        };
        let mut l = RobotLink::open(
            link.to_str().unwrap(),
            settings,
            &robot,
            OnFault::Hold,
            0.01,
        )
        .unwrap();
        l.start().unwrap();
        let mut targets = [[0.0, 0.5, -1.5]; 6];
        l.move_to(&targets, 0.05).unwrap();
        targets[3][1] = f64::NAN;
        let e = l.period(&targets).unwrap_err();
        assert_eq!(
            e,
            "the engine's target for servo 11 (leg 4 femur) is NaN; nothing was sent"
        );
        stop.store(true, Ordering::SeqCst);
        // The stand-up's 5 periods, and not one more.
        assert_eq!(bus.join().unwrap(), Some(5));
    }

    #[test]
    fn the_pacer_sleeps_to_each_periods_end_and_counts_late_ones() {
        let ms = Duration::from_millis;
        let t0 = Instant::now();
        let mut p = Pacer::new(ms(10));
        assert_eq!(p.tick(t0), ms(10), "the first period ends at t0 + 10");
        // 3 ms of work: sleep the other 7, to t0 + 20.
        assert_eq!(p.tick(t0 + ms(13)), ms(7));
        // 14 ms of work ends 4 ms past t0 + 30: counted, no sleep, and the
        // next period runs from now, t0 + 34, to t0 + 44.
        assert_eq!(p.tick(t0 + ms(34)), Duration::ZERO);
        assert_eq!((p.overruns, p.worst_overrun), (1, ms(4)));
        assert_eq!(p.tick(t0 + ms(39)), ms(5));
        assert_eq!(p.tick(t0 + ms(56)), Duration::ZERO, "2 ms late");
        assert_eq!((p.overruns, p.worst_overrun), (2, ms(4)));
        // Work always under the period: never late.
        let mut q = Pacer::new(ms(10));
        let mut now = t0 + q.tick(t0);
        for _ in 0..100 {
            now += ms(6);
            now += q.tick(now);
        }
        assert_eq!(q.overruns, 0);
    }
}
