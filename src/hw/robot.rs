//! Robot mode on a serial bus: the engine's 18 joint targets go to the
//! servos (AX-12s on Protocol 1.0, X-series on 2.0, Feetech's; rustypot over
//! serialport), paced to the control period.
//! Start-up pings and checks every servo, writes its limits and stands the
//! robot up slowly; every period sends one SYNC_WRITE of 18 goal positions
//! and reads one servo's position, load, voltage and temperature (round
//! robin); any fault stops new motion, holds or turns the torque off, and
//! says what happened on which servo.

use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use rustypot::{CommunicationErrorKind, DynamixelProtocolHandler};
use serialport::SerialPort;

use super::clock::{Clock, SystemClock};
use super::family::{hardware_error_names, Family, Wire};
use super::fault::{BusFault, ServoName};
use super::pacer::Pacer;
use super::servo_map::{ServoJoint, ServoMap};
pub use super::servos::{LinkStats, OnFault, ServoBus, Servos};
use crate::robot::description::Compliance;
use crate::robot::Robot;
use crate::run::ServoReading;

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

impl BusSettings {
    /// The robot file's baud rate (`servo.baud`) and the default timeout.
    pub fn for_robot(robot: &Robot) -> BusSettings {
        BusSettings {
            baud: robot.servo.baud,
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

/// A packet's bytes besides its parameters: Protocol 1.0's (and
/// Feetech's) header, id, length, instruction and checksum, or Protocol
/// 2.0's header, id, two length bytes, instruction and CRC.
fn framing(wire: Wire) -> u64 {
    if wire == Wire::Dxl2 {
        10
    } else {
        6
    }
}

/// An address or a length: one byte on Protocol 1.0, two on 2.0.
fn field(wire: Wire) -> u64 {
    if wire == Wire::Dxl2 {
        2
    } else {
        1
    }
}

pub struct RobotLink {
    pub(super) family: &'static Family,
    port: Box<dyn SerialPort>,
    dph: DynamixelProtocolHandler,
    pub(super) map: ServoMap,
    pub on_fault: OnFault,
    pub baud: u32,
    period: Duration,
    next_read: usize,
    recent_checksum: Vec<u64>,
    pacer: Pacer,
    pub(super) clock: Arc<dyn Clock>,
    /// Set by Ctrl-C: the next write fails ([`crate::interrupt::STOP`]
    /// unless a test gives its own).
    interrupt: &'static AtomicBool,
    pub stats: LinkStats,
    /// The SYNC_WRITE's ids and per-servo data (the goal, and the moving
    /// speed if set, at their places from `sync_addr`), kept between
    /// periods: a period allocates none of them.
    sync_ids: Vec<u8>,
    sync_data: Vec<Vec<u8>>,
    sync_addr: u8,
    /// The moving speed register's value, sent with every goal, if set.
    moving_speed: Option<u32>,
    /// Written to every servo at start-up, if the robot file sets it.
    compliance: Option<Compliance>,
    /// Degrees per position tick, and the following error that is a fault.
    deg_per_tick: f64,
    max_following_error_deg: f64,
    /// The bus IMU's id, once attached ([`RobotLink::attach_imu`]).
    pub(super) imu_id: Option<u8>,
}

pub(super) fn word(bytes: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([bytes[at], bytes[at + 1]])
}

/// Where a period's SYNC_WRITE starts and how many bytes it gives each
/// servo: the goal position, and with a moving speed the span that holds
/// both (the AX-12's speed follows its goal, the X-series' profile velocity
/// comes before it, Feetech's goal speed 2 bytes after).
fn sync_span(family: &Family, with_speed: bool) -> (u8, usize) {
    let t = family.bus();
    let g = t.goal_position;
    match t.moving_speed.filter(|_| with_speed) {
        Some((s, _, _)) => {
            let start = g.addr.min(s.addr);
            let end = (g.addr + g.len).max(s.addr + s.len);
            (start, usize::from(end - start))
        }
        None => (g.addr, usize::from(g.len)),
    }
}

impl RobotLink {
    /// Opens the serial port at the bus's baud rate and timeout, paced by
    /// the machine's clock.
    pub fn open(
        path: &str,
        bus: BusSettings,
        robot: &Robot,
        on_fault: OnFault,
        period: f64,
    ) -> Result<RobotLink, BusFault> {
        let port = serialport::new(path, bus.baud)
            .timeout(bus.timeout)
            .open()
            .map_err(|e| BusFault::Open {
                path: path.to_string(),
                error: e.to_string(),
            })?;
        Ok(RobotLink::on_port(
            port,
            bus,
            robot,
            on_fault,
            period,
            Arc::new(SystemClock::new()),
        ))
    }

    /// A link over any port (a serial port, or [`super::local::LocalPort`]'s
    /// in-process emulator), paced by `clock`.
    pub fn on_port(
        mut port: Box<dyn SerialPort>,
        bus: BusSettings,
        robot: &Robot,
        on_fault: OnFault,
        period: f64,
        clock: Arc<dyn Clock>,
    ) -> RobotLink {
        // A port opened with its timeout already has it; a given one gets it.
        let _ = port.set_timeout(bus.timeout);
        let map = ServoMap::new(robot);
        let family = robot.servo.family();
        let moving_speed = robot.servo.moving_speed_units();
        let (sync_addr, per_servo) = sync_span(family, moving_speed.is_some());
        RobotLink {
            family,
            port,
            dph: if family.wire == Wire::Dxl2 {
                DynamixelProtocolHandler::v2()
            } else {
                DynamixelProtocolHandler::v1()
            },
            sync_ids: map.joints.iter().map(|j| j.id).collect(),
            sync_data: vec![vec![0; per_servo]; map.joints.len()],
            sync_addr,
            map,
            on_fault,
            baud: bus.baud,
            period: Duration::from_secs_f64(period),
            next_read: 0,
            recent_checksum: Vec::new(),
            pacer: Pacer::new(Duration::from_secs_f64(period)),
            clock,
            interrupt: &crate::interrupt::STOP,
            stats: LinkStats::default(),
            moving_speed,
            compliance: robot.servo.compliance,
            deg_per_tick: robot.servo.range_deg / f64::from(robot.servo.ticks),
            max_following_error_deg: robot.servo.max_following_error_deg,
            imu_id: None,
        }
    }

    /// Stops at the next write when `flag` is set, instead of at Ctrl-C.
    pub fn interrupted_by(mut self, flag: &'static AtomicBool) -> RobotLink {
        self.interrupt = flag;
        self
    }

    /// The servo as messages name it.
    pub(super) fn name(&self, id: u8) -> ServoName {
        self.map.name(id)
    }

    fn comm_fault(&self, id: u8, e: &(dyn std::error::Error + 'static)) -> BusFault {
        let servo = self.name(id);
        if let Some(c) = e.downcast_ref::<CommunicationErrorKind>() {
            return match c {
                CommunicationErrorKind::TimeoutError => BusFault::Timeout(servo),
                CommunicationErrorKind::ChecksumError => BusFault::Checksum(servo),
                other => BusFault::Protocol {
                    servo,
                    detail: other.to_string(),
                },
            };
        }
        if let Some(io) = e.downcast_ref::<io::Error>() {
            if io.kind() == io::ErrorKind::TimedOut {
                return BusFault::Timeout(servo);
            }
            return BusFault::Gone(io.to_string());
        }
        if let Some(se) = e.downcast_ref::<serialport::Error>() {
            return BusFault::Gone(se.to_string());
        }
        BusFault::Protocol {
            servo,
            detail: e.to_string(),
        }
    }

    /// Reads `len` bytes at `addr` of `id`, retrying up to the budget.
    pub(super) fn read(&mut self, id: u8, addr: u8, len: u8) -> Result<Vec<u8>, BusFault> {
        let mut last = BusFault::Timeout(self.name(id));
        for attempt in 0..RETRY_BUDGET {
            if attempt > 0 {
                self.stats.retries += 1;
            }
            self.stats.reads += 1;
            self.stats.bytes_out += self.read_bytes();
            match self.dph.read_with_error(self.port.as_mut(), id, addr, len) {
                Ok((data, _)) if data.len() != usize::from(len) => {
                    // A malformed status: retried like a bad checksum.
                    self.stats.bytes_in += self.status_bytes(data.len());
                    last = BusFault::Malformed {
                        servo: self.name(id),
                        got: data.len(),
                        asked: len,
                    };
                }
                Ok((data, status)) => {
                    self.stats.bytes_in += self.status_bytes(data.len());
                    if !status.is_ok() {
                        return Err(self.error_bits(id, status.byte()));
                    }
                    return Ok(data);
                }
                Err(e) => {
                    // A port that is gone is final; a timeout is retried.
                    if e.downcast_ref::<io::Error>()
                        .is_some_and(|io| io.kind() != io::ErrorKind::TimedOut)
                    {
                        return Err(self.comm_fault(id, e.as_ref()));
                    }
                    if matches!(
                        e.downcast_ref::<CommunicationErrorKind>(),
                        Some(CommunicationErrorKind::ChecksumError)
                    ) {
                        self.stats.checksum_errors += 1;
                        self.recent_checksum.push(self.stats.periods);
                    }
                    last = self.comm_fault(id, e.as_ref());
                }
            }
        }
        Err(BusFault::Retried {
            last: Box::new(last),
            tries: RETRY_BUDGET,
        })
    }

    pub(super) fn write(&mut self, id: u8, addr: u8, data: &[u8]) -> Result<(), BusFault> {
        let wire = self.family.wire;
        self.stats.bytes_out += framing(wire) + field(wire) + data.len() as u64;
        let status = self
            .dph
            .write_with_error(self.port.as_mut(), id, addr, data)
            .map_err(|e| self.comm_fault(id, e.as_ref()))?;
        self.stats.bytes_in += self.status_bytes(0);
        if !status.is_ok() {
            return Err(self.error_bits(id, status.byte()));
        }
        Ok(())
    }

    /// A status's error byte as a fault: Protocol 2.0's alert names the
    /// hardware error status it then reads (once, without retries).
    fn error_bits(&mut self, id: u8, byte: u8) -> BusFault {
        let mut names = self.family.error_names(byte);
        let hardware = self.family.bus().hardware_error;
        if let (Some(at), true) = (hardware, byte & 0x80 != 0) {
            if let Ok((d, _)) = self.dph.read_with_error(self.port.as_mut(), id, at, 1) {
                if let Some(&bits) = d.first() {
                    names.retain(|n| *n != "hardware alert");
                    names.extend(hardware_error_names(bits));
                }
            }
        }
        BusFault::ErrorBits {
            servo: self.name(id),
            names,
        }
    }

    /// A READ's bytes: its framing, an address and a length.
    fn read_bytes(&self) -> u64 {
        framing(self.family.wire) + 2 * field(self.family.wire)
    }

    /// A status's bytes with `data` bytes of data (Protocol 2.0's has an
    /// error byte beside its instruction).
    fn status_bytes(&self, data: usize) -> u64 {
        framing(self.family.wire) + u64::from(self.family.wire == Wire::Dxl2) + data as u64
    }

    /// One paced control period on the bus: the goals in one SYNC_WRITE,
    /// one servo's status read (round robin) and checked (error bits,
    /// following error, the checksum error rate), then the wait for the
    /// period's end. The walk, the stand-up and the sit-down all go through it.
    fn step(&mut self, goals: &[(u8, u16); 18]) -> Result<ServoReading, BusFault> {
        self.send(goals)?;
        let joint = self.map.joints[self.next_read];
        let id = joint.id;
        self.next_read = (self.next_read + 1) % self.map.joints.len();
        // The status block: position, load, voltage, temperature among it.
        let t = *self.family.bus();
        let status = self.read(id, t.status.addr, t.status.len)?;
        let get = |r: super::family::Reg| {
            self.family
                .get(&status, usize::from(r.addr - t.status.addr), r.len)
        };
        let pos = get(t.present_position) as u16;
        let load_raw = get(t.present_load);
        let load = load_raw as u16;
        let volts = get(t.present_voltage) as u8;
        let temp = status[usize::from(t.present_temperature - t.status.addr)];
        match self.stats.last_status.iter_mut().find(|s| s.0 == id) {
            Some(s) => *s = (id, pos, load, volts, temp),
            None => self.stats.last_status.push((id, pos, load, volts, temp)),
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
            return Err(BusFault::Following {
                servo: self.name(id),
                deg: following,
                limit_deg: self.max_following_error_deg,
            });
        }
        let window = self.stats.periods.saturating_sub(100);
        self.recent_checksum.retain(|&p| p >= window);
        if self.recent_checksum.len() as u32 > CHECKSUM_LIMIT {
            return Err(BusFault::ChecksumRate {
                count: self.recent_checksum.len(),
                limit: CHECKSUM_LIMIT,
                last: self.name(id),
            });
        }
        self.pace();
        // The present load as a fraction of the stall, negative turning
        // clockwise (negative servo angles).
        Ok(ServoReading {
            id,
            angle: self.map.to_angle(&joint, pos),
            load: self.family.load_fraction(load_raw) * self.map.sign(&joint),
            voltage: self.family.volts(u32::from(volts)),
            temperature: f64::from(temp),
        })
    }

    /// The goals (address 30), each followed by the moving speed (32) if
    /// set, in one SYNC_WRITE, through the buffers kept for it.
    fn send(&mut self, goals: &[(u8, u16); 18]) -> Result<(), BusFault> {
        if self.interrupt.load(Ordering::SeqCst) {
            return Err(BusFault::Interrupted { before: None });
        }
        let t = self.family.bus();
        let at = |r: super::family::Reg| usize::from(r.addr - self.sync_addr);
        for ((id, data), g) in self.sync_ids.iter_mut().zip(&mut self.sync_data).zip(goals) {
            *id = g.0;
            let goal = t.goal_position;
            self.family
                .put(&mut data[at(goal)..], goal.len, u32::from(g.1));
            if let (Some(speed), Some((r, _, _))) = (self.moving_speed, t.moving_speed) {
                self.family.put(&mut data[at(r)..], r.len, speed);
            }
        }
        self.dph
            .sync_write(
                self.port.as_mut(),
                &self.sync_ids,
                self.sync_addr,
                &self.sync_data,
            )
            .map_err(|e| {
                // A broadcast has no servo to time out: a write that times
                // out is a port that takes no more data (a pseudo-terminal
                // whose other end is closing, an adapter unplugged).
                BusFault::Write(Box::new(match self.comm_fault(0, e.as_ref()) {
                    BusFault::Timeout(_) => {
                        BusFault::Gone("it takes no data: the write timed out".into())
                    }
                    other => other,
                }))
            })?;
        self.stats.sync_writes += 1;
        self.stats.bytes_out += self.sync_write_bytes();
        Ok(())
    }

    /// Sleeps until the next control period is due.
    fn pace(&mut self) {
        self.pacer
            .pace(self.clock.as_ref(), &mut self.stats.lateness);
        self.stats.periods += 1;
        self.stats.overruns = self.pacer.overruns;
        self.stats.worst_overrun_ms = self.pacer.worst_overrun.as_secs_f64() * 1e3;
    }

    /// Torque off on every servo: a SYNC_WRITE, which no servo answers (a
    /// broadcast WRITE would leave the client waiting for a status).
    pub(super) fn torque_off(&mut self) -> Result<(), BusFault> {
        let ids: Vec<u8> = self.map.joints.iter().map(|j| j.id).collect();
        let data = vec![vec![0u8]; ids.len()];
        let wire = self.family.wire;
        self.stats.bytes_out += framing(wire) + 2 * field(wire) + 2 * ids.len() as u64;
        let at = self.family.bus().torque_enable;
        self.dph
            .sync_write(self.port.as_mut(), &ids, at, &data)
            .map_err(|e| BusFault::TorqueOff(e.to_string()))
    }

    /// One SYNC_WRITE of 18 goals: framing, address and data length, and
    /// each servo's id and data.
    fn sync_write_bytes(&self) -> u64 {
        let wire = self.family.wire;
        let per_servo = 1 + self.sync_data.first().map_or(0, Vec::len) as u64;
        framing(wire) + 2 * field(wire) + per_servo * self.sync_data.len() as u64
    }

    /// The family as messages name it: `"xl430", XL430-W250 on Dynamixel
    /// Protocol 2.0`.
    pub(super) fn family_text(&self) -> String {
        let wire = match self.family.wire {
            Wire::Dxl1 => "Dynamixel Protocol 1.0",
            Wire::Dxl2 => "Dynamixel Protocol 2.0",
            Wire::Feetech { .. } => "Feetech's protocol",
            Wire::Pwm => "PWM",
        };
        format!("\"{}\": {} on {wire}", self.family.name, self.family.label)
    }

    /// The servo answers with one of its family's model numbers.
    pub(super) fn check_model(&mut self, id: u8) -> Result<(), BusFault> {
        let at = self.family.bus().model_number;
        let model = self.family.get(&self.read(id, at, 2)?, 0, 2) as u16;
        if !self.family.models.contains(&model) {
            return Err(BusFault::WrongModel {
                servo: self.name(id),
                model,
                family: self.family.models_text(),
            });
        }
        Ok(())
    }

    /// Start-up's checks of one servo: its model, and its position inside
    /// (or within [`OUTSIDE_LIMITS_DEG`] of) its joint's limits.
    fn check_servo(&mut self, j: &ServoJoint) -> Result<(), BusFault> {
        self.check_model(j.id)?;
        let t = *self.family.bus();
        let (lo, hi) = self.map.limit_ticks(j);
        let p = t.present_position;
        let present = self.family.get(&self.read(j.id, p.addr, p.len)?, 0, p.len) as u16;
        let outside = f64::from(lo.saturating_sub(present).max(present.saturating_sub(hi)));
        if outside * self.deg_per_tick > OUTSIDE_LIMITS_DEG {
            let deg = |ticks: u16| self.map.to_angle(j, ticks).to_degrees();
            return Err(BusFault::OutsideLimits {
                servo: self.name(j.id),
                at_deg: deg(present),
                outside_deg: outside * self.deg_per_tick,
                limits_deg: (deg(lo).min(deg(hi)), deg(lo).max(deg(hi))),
            });
        }
        Ok(())
    }

    /// Start-up's settings of one servo: return delay, position limits,
    /// torque limit (where the family has one), the X-series' position
    /// control mode, and the AX-12's compliance if the robot file sets it.
    fn configure_servo(&mut self, j: &ServoJoint) -> Result<(), BusFault> {
        let t = *self.family.bus();
        self.write(j.id, t.return_delay, &[5])?; // 10 µs
        if let Some((at, position)) = t.position_mode {
            self.write(j.id, at, &[position])?;
        }
        let (lo, hi) = self.map.limit_ticks(j);
        for (r, v) in [(t.min_position, lo), (t.max_position, hi)] {
            let bytes = self.family.bytes(r.len, u32::from(v));
            self.write(j.id, r.addr, &bytes)?;
        }
        if let Some((r, full)) = t.torque_limit {
            let bytes = self.family.bytes(r.len, u32::from(full));
            self.write(j.id, r.addr, &bytes)?;
        }
        if let (Some(c), Some((margins, punch))) = (self.compliance, t.compliance) {
            // CW and CCW margins, CW and CCW slopes; then the punch.
            let (m, sl) = (c.margin_ticks, c.slope_ticks);
            self.write(j.id, margins, &[m, m, sl, sl])?;
            self.write(j.id, punch, &c.punch.to_le_bytes())?;
        }
        Ok(())
    }

    /// The present position of `id`, ticks.
    pub(super) fn present_ticks(&mut self, id: u8) -> Result<u16, BusFault> {
        let p = self.family.bus().present_position;
        Ok(self.family.get(&self.read(id, p.addr, p.len)?, 0, p.len) as u16)
    }

    /// Torque on or off on one servo.
    pub(super) fn set_torque(&mut self, id: u8, on: bool) -> Result<(), BusFault> {
        let at = self.family.bus().torque_enable;
        self.write(id, at, &[u8::from(on)])
    }

    /// The family the link speaks to.
    pub fn family(&self) -> &'static Family {
        self.family
    }
}

impl ServoBus for RobotLink {
    /// Finds every servo of the map, checks its model (the family's: AX-12
    /// 12, AX-18A 18, ...), writes its return delay, position and torque
    /// limits (and the compliance, if the robot file sets it), and turns
    /// its torque on.
    fn start(&mut self) -> Result<(), BusFault> {
        let joints = self.map.joints.clone();
        for j in &joints {
            // Ctrl-C before the torque goes on: stop here, nothing moves.
            if self.interrupt.load(Ordering::SeqCst) {
                return Err(BusFault::Interrupted {
                    before: Some(self.name(j.id)),
                });
            }
            match self.check_servo(j) {
                Err(e @ BusFault::Retried { .. }) if j.id == joints[0].id => {
                    return Err(BusFault::NothingAnswers {
                        last: Box::new(e),
                        family: self.family_text(),
                        baud: self.baud,
                    })
                }
                other => other?,
            }
            self.configure_servo(j)?;
        }
        for j in &joints {
            self.set_torque(j.id, true)?;
        }
        Ok(())
    }

    /// Moves from the servos' present positions to `targets` over `seconds`,
    /// one SYNC_WRITE per control period (the stand-up).
    fn move_to(
        &mut self,
        targets: &crate::robot::JointAngles,
        seconds: f64,
    ) -> Result<(), BusFault> {
        let goals = self.map.goals(targets);
        let mut start = [0.0f64; 18];
        for (k, (id, _)) in goals.iter().enumerate() {
            let p = self.present_ticks(*id)?;
            // From inside the limits: a servo a little outside them (start-up
            // allows OUTSIDE_LIMITS_DEG) goes to the nearest one first.
            let (lo, hi) = self.map.limit_ticks(&self.map.joints[k]);
            start[k] = f64::from(p.clamp(lo, hi));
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
    fn period(
        &mut self,
        targets: &crate::robot::JointAngles,
    ) -> Result<Option<ServoReading>, BusFault> {
        // A NaN would become the middle of the joint's range (see
        // `ServoMap::to_ticks`): a jump. Nothing is sent instead.
        if let Some((id, value)) = self.map.not_finite(targets) {
            return Err(BusFault::BadTarget {
                servo: self.name(id),
                value,
            });
        }
        let goals = self.map.goals(targets);
        self.step(&goals).map(Some)
    }

    /// After a fault: hold the last pose, or turn the torque off.
    fn on_fault(&mut self) {
        if self.on_fault == OnFault::TorqueOff {
            let _ = self.torque_off();
        }
    }

    /// Sits down (the trunk lowered onto its belly over 1.5 s) and turns
    /// the torque off.
    fn shut_down(&mut self, sit: &crate::robot::JointAngles) -> Result<(), BusFault> {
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

    fn report(&self) -> serde_json::Value {
        serde_json::to_value(&self.stats).expect("stats serialise")
    }
}

impl RobotLink {
    /// Traffic and readings so far.
    pub fn stats(&self) -> &LinkStats {
        &self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A NaN target is a fault before anything goes out: the emulated bus
    /// sees the start-up and the stand-up, and no SYNC_WRITE after them.
    #[test]
    fn a_nan_target_sends_nothing() {
        let robot = Robot::default_hexapod();
        let bus = super::super::local::LocalBus::new(&robot, Vec::new());
        let mut l = bus.link(&robot, Duration::from_millis(30));
        l.start().unwrap();
        let mut targets = [[0.0, 0.5, -1.5]; 6];
        l.move_to(&targets, 0.05).unwrap();
        targets[3][1] = f64::NAN;
        let e = ServoBus::period(&mut l, &targets).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the engine's target for servo 11 (leg 4 femur) is NaN; nothing was sent"
        );
        // The stand-up's 5 periods, and not one more.
        assert_eq!(bus.stats().packets.get("SYNC_WRITE").copied(), Some(5));
    }

    /// Each period writes its goals into the buffers kept from the first:
    /// the same allocations, period after period.
    #[test]
    fn send_keeps_its_buffers_between_periods() {
        let robot = Robot::default_hexapod();
        let bus = super::super::local::LocalBus::new(&robot, Vec::new());
        let mut l = bus.link(&robot, Duration::from_millis(30));
        let at = |l: &RobotLink| -> Vec<*const u8> {
            std::iter::once(l.sync_ids.as_ptr())
                .chain(l.sync_data.iter().map(|d| d.as_ptr()))
                .collect()
        };
        let before = at(&l);
        assert_eq!(before.len(), 19, "the ids and 18 servos' data");
        let mut goals = l.map.goals(&[[0.0, 0.5, -1.5]; 6]);
        l.send(&goals).unwrap();
        goals[4].1 += 3;
        l.send(&goals).unwrap();
        assert_eq!(at(&l), before);
        assert_eq!(
            word(&l.sync_data[4], 0),
            goals[4].1,
            "the new goal went out"
        );
        assert_eq!(l.stats.sync_writes, 2);
    }
}
