//! `gait emulate`: a servo bus on a pseudo-terminal. It answers like the
//! robot's 18 servos of one family (src/hw/family.rs): Dynamixel Protocol
//! 1.0 (AX-12) or 2.0 (X-series: CRC-16, byte stuffing, 4-byte registers,
//! SYNC_READ), or Feetech's (STS, SCS) — control table, PING, READ,
//! WRITE, REG_WRITE/ACTION, SYNC_WRITE, RESET, checksums, status error bits
//! (Protocol 2.0's error numbers and alert, with the hardware error status
//! behind it), status return level, return delay, position and torque
//! limits, and a first-order motion at the moving speed — and injects
//! faults on request.
//!
//! With a [`Physics`] (`gait emulate --world`), the servos move as a
//! simulated robot's joints do instead: their positions and loads are the
//! plant's, and a virtual IMU device on the bus ([`protocol::imu_reg`])
//! answers with the plant's trunk roll and pitch.

use std::collections::BTreeMap;
use std::time::Duration;

use serde::Serialize;

use super::family::{Family, FamilyName, Reg, Wire};
use super::protocol::{self, error_bit, imu_reg, instr, reg, Parsed};
use super::protocol2;

mod faults;
mod wire;
pub use faults::{Fault, FaultKind, DEFAULT_DELAY_MS};
use wire::{error_code, status_packet, Request};

const fn span(addr: u8, len: u8) -> Reg {
    Reg { addr, len }
}

/// Goal positions one servo received.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Goals {
    pub count: u64,
    pub min: u16,
    pub max: u16,
}

pub use crate::seam::{Physics, PhysicsState};

/// What `--stats` writes on exit.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Stats {
    pub packets: BTreeMap<String, u64>,
    pub bytes_in: u64,
    pub bytes_out: u64,
    pub checksum_errors: u64,
    pub goals: BTreeMap<u8, Goals>,
    /// The angle limits each servo was given (CW, CCW ticks).
    pub limits: BTreeMap<u8, (u16, u16)>,
    /// The moving speed each servo was last given (0.111 rpm units).
    pub moving_speeds: BTreeMap<u8, u32>,
    /// The servos whose torque was on when the emulator stopped.
    pub torque_on: Vec<u8>,
    /// Each servo's compliance when it stopped: CW margin, CW slope, punch.
    pub compliance: BTreeMap<u8, (u8, u8, u16)>,
    /// With a plant: what it reports of itself (whether it fell, and why).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plant: Option<serde_json::Value>,
}

struct Servo {
    family: &'static Family,
    table: Vec<u8>,
    /// Present position, ticks (fractional while moving).
    pos: f64,
    registered: Option<(u8, Vec<u8>)>,
}

/// Whether a write of `len` bytes at `addr` covers the register `r` whole.
fn covers(addr: usize, len: usize, r: Reg) -> bool {
    let a = usize::from(r.addr);
    addr <= a && addr + len >= a + usize::from(r.len)
}

impl Servo {
    fn new(family: &'static Family, id: u8) -> Servo {
        let t = family.bus();
        let mut s = Servo {
            family,
            table: vec![0; usize::from(t.len)],
            pos: f64::from(family.center),
            registered: None,
        };
        s.set(span(t.model_number, 2), u32::from(family.models[0]));
        s.table[usize::from(t.firmware)] = 24;
        s.table[usize::from(t.id)] = id;
        s.table[usize::from(t.return_delay)] = 250; // 500 µs
        s.set(t.min_position, 0);
        s.set(t.max_position, family.ticks - 1);
        if let Some((r, full)) = t.torque_limit {
            s.set(r, u32::from(full));
        }
        s.set(t.goal_position, family.center);
        s.set(t.present_position, family.center);
        s.set(t.present_voltage, (family.supply_v.1 * 10.0) as u32); // 0.1 V units
        s.table[usize::from(t.present_temperature)] = 35; // °C
        if let Some(level) = t.status_return_level {
            s.table[usize::from(level)] = 2; // answer everything
        }
        let (at, limit) = t.temperature_limit;
        s.table[usize::from(at)] = limit;
        if family.wire == Wire::Dxl1 {
            // The AX-12's: 1 Mbps, 6 to 14 V, the full torque,
            // compliance margins and slopes (CW, CCW) and the punch.
            let t = &mut s.table;
            t[usize::from(reg::BAUD_RATE)] = 1;
            t[usize::from(reg::MIN_VOLTAGE)] = 60;
            t[usize::from(reg::MAX_VOLTAGE)] = 140;
            let c = usize::from(reg::CW_COMPLIANCE_MARGIN);
            t[c..c + 4].copy_from_slice(&[1, 1, 32, 32]);
            s.set(span(reg::MAX_TORQUE, 2), 1023);
            s.set(span(reg::PUNCH, 2), 32);
        }
        s
    }

    fn get(&self, r: Reg) -> u32 {
        self.family.get(&self.table, usize::from(r.addr), r.len)
    }

    fn set(&mut self, r: Reg, v: u32) {
        let a = usize::from(r.addr);
        self.family.put(&mut self.table[a..], r.len, v);
    }

    fn torque_on(&self) -> bool {
        self.table[usize::from(self.family.bus().torque_enable)] != 0
    }

    fn present(&self) -> u16 {
        self.get(self.family.bus().present_position) as u16
    }

    /// Moves towards the goal at the moving speed for `dt` seconds, never
    /// faster than `top_rpm` (the servo's no-load speed).
    fn advance(&mut self, dt: f64, top_rpm: f64) {
        if !self.torque_on() {
            return; // torque off: limp
        }
        let t = *self.family.bus();
        let goal = f64::from(self.get(t.goal_position));
        // 0 = as fast as it goes; AX-12 keeps 10 bits, Feetech 15 (bit 15 the sign).
        let rpm = match t.moving_speed {
            Some((r, unit, top)) => match self.get(r) & top {
                0 => top_rpm,
                v => (f64::from(v) * unit).min(top_rpm),
            },
            None => top_rpm,
        };
        let ticks_per_s = rpm * 6.0 * f64::from(self.family.ticks) / self.family.range_deg;
        let step = ticks_per_s * dt;
        self.pos += (goal - self.pos).clamp(-step, step);
        self.set(t.present_position, self.pos.round() as u32);
        if self.family.wire == Wire::Dxl1 {
            self.table[usize::from(reg::MOVING)] = u8::from((goal - self.pos).abs() > 0.5);
        }
    }

    /// Writes `data` at `addr`; returns the error bits (range, angle limit).
    fn write(&mut self, addr: usize, data: &[u8], stats: &mut Stats) -> u8 {
        let t = *self.family.bus();
        // The model number and firmware are read only.
        if addr + data.len() > self.table.len() || addr < usize::from(t.id) {
            return error_bit::RANGE;
        }
        let mut err = 0;
        let id = self.table[usize::from(t.id)];
        let at = |r: Reg| self.family.get(data, usize::from(r.addr) - addr, r.len);
        if covers(addr, data.len(), t.goal_position) {
            let goal = at(t.goal_position) as u16;
            let (lo, hi) = (self.get(t.min_position), self.get(t.max_position));
            let g = stats.goals.entry(id).or_insert(Goals {
                count: 0,
                min: u16::MAX,
                max: 0,
            });
            g.count += 1;
            g.min = g.min.min(goal);
            g.max = g.max.max(goal);
            if u32::from(goal) < lo || u32::from(goal) > hi {
                err |= error_bit::ANGLE_LIMIT;
            }
        }
        self.table[addr..addr + data.len()].copy_from_slice(data);
        if let Some((r, _, _)) = t.moving_speed {
            if covers(addr, data.len(), r) {
                stats.moving_speeds.insert(id, self.get(r));
            }
        }
        // Any byte of the two position limits.
        let touches = |r: Reg| {
            let a = usize::from(r.addr);
            addr < a + usize::from(r.len) && addr + data.len() > a
        };
        if touches(t.min_position) || touches(t.max_position) {
            let (lo, hi) = (self.get(t.min_position), self.get(t.max_position));
            stats.limits.insert(id, (lo as u16, hi as u16));
        }
        err
    }
}

/// The emulator's state: 18 servos, the faults, the statistics. Its times
/// are those its caller gives [`Emulator::handle`] (a clock's), so it runs
/// as well on a pseudo-terminal in real time as in process on a manual clock.
pub struct Emulator {
    family: &'static Family,
    servos: BTreeMap<u8, Servo>,
    faults: Vec<Fault>,
    pub stats: Stats,
    /// When the first packet came, and when the servos last moved.
    started: Option<Duration>,
    last_motion: Option<Duration>,
    /// The time of the packets being handled.
    now: Duration,
    /// How long the replies of the packets being handled take: the return
    /// delays, and any `delay` fault.
    wait: Duration,
    /// The servos' no-load speed, rpm.
    top_rpm: f64,
    /// The plant that moves the servos, if any, and the virtual IMU's id
    /// and control table.
    physics: Option<Box<dyn Physics>>,
    imu: Option<(u8, [u8; imu_reg::TABLE_LEN as usize])>,
}

/// The no-load speed the emulated servos reach unless told otherwise: the
/// top of the AX-12's moving speed register (1023 × 0.111 rpm).
pub const DEFAULT_TOP_RPM: f64 = 113.6;

impl Emulator {
    /// Servos of `family` at `ids`, with `faults`.
    pub fn new(
        family: &'static Family,
        ids: impl IntoIterator<Item = u8>,
        faults: Vec<Fault>,
    ) -> Emulator {
        Emulator {
            family,
            servos: ids
                .into_iter()
                .map(|id| (id, Servo::new(family, id)))
                .collect(),
            faults,
            stats: Stats::default(),
            started: None,
            last_motion: None,
            now: Duration::ZERO,
            wait: Duration::ZERO,
            top_rpm: DEFAULT_TOP_RPM,
            physics: None,
            imu: None,
        }
    }

    /// Servos moved by `physics`, and its IMU on the bus at `imu_id`. The
    /// servos start as the plant stands: torque on, each holding its present
    /// position (a real servo starts limp; this robot was stood up before).
    pub fn with_physics(mut self, mut physics: Box<dyn Physics>, imu_id: u8) -> Emulator {
        let state = physics.advance(0.0, &[]);
        let t = *self.family.bus();
        // Torque on, each goal where the servo is; `apply` sets the rest.
        for &(id, pos, _) in &state.servos {
            if let Some(s) = self.servos.get_mut(&id) {
                s.table[usize::from(t.torque_enable)] = 1;
                s.set(t.goal_position, u32::from(pos));
            }
        }
        let mut table = [0u8; imu_reg::TABLE_LEN as usize];
        table[..2].copy_from_slice(&imu_reg::MODEL.to_le_bytes());
        table[usize::from(imu_reg::FIRMWARE)] = 1;
        table[usize::from(imu_reg::ID)] = imu_id;
        self.imu = Some((imu_id, table));
        self.physics = Some(physics);
        self.apply(&state);
        self
    }

    /// The plant's state into the servos' and the IMU's registers.
    fn apply(&mut self, state: &PhysicsState) {
        let ax = FamilyName::Ax12.family();
        for &(id, pos, load) in &state.servos {
            if let Some(s) = self.servos.get_mut(&id) {
                let t = *s.family.bus();
                s.pos = f64::from(pos);
                s.set(t.present_position, u32::from(pos));
                // The plant's load is the AX-12's reading.
                let raw = s.family.load_raw(ax.load_fraction(u32::from(load)));
                s.set(t.present_load, raw);
                if s.family.wire == Wire::Dxl1 {
                    let goal = f64::from(s.get(t.goal_position));
                    s.table[usize::from(reg::MOVING)] = u8::from((goal - s.pos).abs() > 0.5);
                }
            }
        }
        if let Some((_, t)) = &mut self.imu {
            // 0.01° and 0.1 °/s units, saturating at the i16's range.
            let put = |t: &mut [u8], at: u8, v: f64| {
                let v = v.round().clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16;
                let a = usize::from(at);
                t[a..a + 2].copy_from_slice(&v.to_le_bytes());
            };
            put(t, imu_reg::ROLL, state.attitude[0].to_degrees() * 100.0);
            put(t, imu_reg::PITCH, state.attitude[1].to_degrees() * 100.0);
            for (k, r) in state.rates.iter().enumerate() {
                put(t, imu_reg::RATES + 2 * k as u8, r.to_degrees() * 10.0);
            }
        }
    }

    /// Servos that turn no faster than `rpm` (a robot file's no-load speed).
    pub fn with_top_speed(mut self, rpm: f64) -> Emulator {
        self.top_rpm = rpm;
        self
    }

    /// The statistics, with the torque state at this moment.
    pub fn final_stats(&mut self) -> &Stats {
        self.stats.torque_on = self
            .servos
            .iter()
            .filter(|(_, s)| s.torque_on())
            .map(|(&id, _)| id)
            .collect();
        if self.family.wire == Wire::Dxl1 {
            self.stats.compliance = self
                .servos
                .iter()
                .map(|(&id, s)| {
                    let t = &s.table;
                    let margin = t[usize::from(reg::CW_COMPLIANCE_MARGIN)];
                    let slope = t[usize::from(reg::CW_COMPLIANCE_SLOPE)];
                    (id, (margin, slope, s.get(span(reg::PUNCH, 2)) as u16))
                })
                .collect();
        }
        if let Some(p) = &mut self.physics {
            self.stats.plant = Some(p.report());
        }
        &self.stats
    }

    /// Seconds since the first packet (0 before it).
    fn elapsed(&self, now: Duration) -> f64 {
        self.started
            .map_or(0.0, |s| now.saturating_sub(s).as_secs_f64())
    }

    fn active(&self, kind: FaultKind, id: u8) -> bool {
        let t = self.elapsed(self.now);
        self.faults
            .iter()
            .any(|f| f.kind == kind && f.id.is_none_or(|i| i == id) && t >= f.after_s)
    }

    /// How late an active `delay` makes `id`'s answer, in milliseconds.
    fn delay(&self, id: u8) -> Option<u64> {
        let t = self.elapsed(self.now);
        self.faults
            .iter()
            .filter(|f| f.kind == FaultKind::Delay && f.id.is_none_or(|i| i == id))
            .filter(|f| t >= f.after_s)
            .map(|f| f.delay_ms)
            .max()
    }

    /// Whether the link should close at `now` (`disappear`).
    pub fn gone(&self, now: Duration) -> bool {
        let t = self.elapsed(now);
        self.started.is_some()
            && self
                .faults
                .iter()
                .any(|f| f.kind == FaultKind::Disappear && t >= f.after_s)
    }

    /// Handles every whole packet in `buf` (consumed) at `now`, appending
    /// replies to `out`; returns how long after `now` the replies go out
    /// (each servo's return delay, and any `delay` fault), during which the
    /// emulator, like a servo, does nothing else.
    pub fn handle(&mut self, now: Duration, buf: &mut Vec<u8>, out: &mut Vec<u8>) -> Duration {
        let dt = now
            .saturating_sub(self.last_motion.unwrap_or(now))
            .as_secs_f64();
        self.last_motion = Some(now);
        self.now = now;
        self.wait = Duration::ZERO;
        self.move_servos(dt);
        loop {
            let parsed = match self.family.wire {
                Wire::Dxl2 => protocol2::parse(buf),
                _ => protocol::parse(buf),
            };
            match parsed {
                Parsed::Incomplete => return self.wait,
                Parsed::Garbage(n) => {
                    buf.drain(..n);
                }
                Parsed::BadChecksum(id, n) => {
                    buf.drain(..n);
                    self.stats.checksum_errors += 1;
                    self.stats.bytes_in += n as u64;
                    if self.servos.contains_key(&id) {
                        if let Some(e) = error_code(self.family.wire, error_bit::CHECKSUM) {
                            self.reply(id, e, &[], out);
                        }
                    }
                }
                Parsed::Packet(p, n) => {
                    buf.drain(..n);
                    self.started.get_or_insert(now);
                    self.stats.bytes_in += n as u64;
                    let name = match (self.family.wire, p.code) {
                        (Wire::Dxl2, protocol2::instr::REBOOT) => "REBOOT",
                        (Wire::Dxl2, protocol2::instr::SYNC_READ) => "SYNC_READ",
                        (_, code) => instr::name(code),
                    };
                    *self.stats.packets.entry(name.to_string()).or_default() += 1;
                    self.execute(&p, out);
                }
            }
        }
    }

    /// The servos' motion over the last `dt` s: the plant's, or each
    /// servo's towards its goal (a stuck one stays where it is).
    fn move_servos(&mut self, dt: f64) {
        let stuck: Vec<u8> = self
            .servos
            .keys()
            .copied()
            .filter(|&id| self.active(FaultKind::Stuck, id))
            .collect();
        let Some(physics) = &mut self.physics else {
            for (id, s) in self.servos.iter_mut() {
                if !stuck.contains(id) {
                    s.advance(dt, self.top_rpm);
                }
            }
            return;
        };
        if dt <= 0.0 {
            return;
        }
        // A stuck servo's goal is where it is: it holds there.
        let goals: Vec<(u8, u16, bool)> = self
            .servos
            .iter()
            .map(|(id, s)| {
                let goal = if stuck.contains(id) {
                    s.present()
                } else {
                    s.get(s.family.bus().goal_position) as u16
                };
                (*id, goal, s.torque_on())
            })
            .collect();
        let state = physics.advance(dt, &goals);
        self.apply(&state);
    }

    fn execute(&mut self, p: &protocol::Packet, out: &mut Vec<u8>) {
        let wire = self.family.wire;
        let request = Request::decode(wire, p);
        match request {
            Request::SyncWrite { addr, len, rest } => {
                for chunk in rest.chunks(len + 1) {
                    if let Some((&id, data)) = chunk.split_first() {
                        if let Some(s) = self.servos.get_mut(&id) {
                            s.write(addr, data, &mut self.stats);
                        }
                    }
                }
                return;
            }
            Request::Action => {
                for s in self.servos.values_mut() {
                    if let Some((addr, data)) = s.registered.take() {
                        s.write(usize::from(addr), &data, &mut self.stats);
                    }
                }
                return;
            }
            Request::SyncRead { addr, len, ids } => {
                // Each servo answers in the order of the ids, as if read alone.
                for &id in ids {
                    self.answer(id, &Request::Read { addr, len }, out);
                }
                return;
            }
            _ => {}
        }
        if let Some((imu_id, table)) = &self.imu {
            if p.id == *imu_id {
                let (id, table) = (*imu_id, *table);
                let (err, data) = match request {
                    Request::Ping => (0, Vec::new()),
                    Request::Read { addr, len } if addr + len <= table.len() => {
                        (0, table[addr..addr + len].to_vec())
                    }
                    Request::Read { .. } => (error_bit::RANGE, Vec::new()),
                    _ => (error_bit::INSTRUCTION, Vec::new()),
                };
                if let Some(e) = error_code(wire, err) {
                    self.reply(id, e, &data, out);
                }
                return;
            }
        }
        if p.id == protocol::BROADCAST {
            let ids: Vec<u8> = self.servos.keys().copied().collect();
            for id in ids {
                let mut sink = Vec::new();
                self.answer(id, &request, &mut sink);
            }
            // A broadcast PING is answered by every servo on Protocol 2.0.
            if wire == Wire::Dxl2 && matches!(request, Request::Ping) {
                let ids: Vec<u8> = self.servos.keys().copied().collect();
                for id in ids {
                    self.answer(id, &Request::Ping, out);
                }
            }
        } else {
            self.answer(p.id, &request, out);
        }
    }

    /// One servo's part of a request, and its status (if it gives one).
    fn answer(&mut self, id: u8, request: &Request, out: &mut Vec<u8>) {
        let wire = self.family.wire;
        let hardware = self.hardware_bits(id);
        let Some(s) = self.servos.get_mut(&id) else {
            return;
        };
        if let Some(at) = s.family.bus().hardware_error {
            s.table[usize::from(at)] = hardware;
        }
        let (err, data) = match *request {
            Request::Ping if wire == Wire::Dxl2 => {
                // Protocol 2.0's PING status: the model number and firmware.
                let mut d = s.table[..2].to_vec();
                d.push(s.table[usize::from(s.family.bus().firmware)]);
                (0, d)
            }
            Request::Ping => (0, Vec::new()),
            Request::Read { addr, len } if addr + len <= s.table.len() => {
                (0, s.table[addr..addr + len].to_vec())
            }
            Request::Read { .. } => (error_bit::RANGE, Vec::new()),
            Request::Write { addr, data } => (s.write(addr, data, &mut self.stats), Vec::new()),
            Request::RegWrite { addr, data } => match u8::try_from(addr) {
                Ok(a) => {
                    s.registered = Some((a, data.to_vec()));
                    (0, Vec::new())
                }
                Err(_) => (error_bit::RANGE, Vec::new()),
            },
            Request::Reset => {
                *s = Servo::new(s.family, id);
                (0, Vec::new())
            }
            Request::Reboot => {
                s.table[usize::from(s.family.bus().torque_enable)] = 0;
                (0, Vec::new())
            }
            _ => (error_bit::INSTRUCTION, Vec::new()),
        };
        // Status return level: 0 answers PING only, 1 PING and READ, 2 all.
        let level = s
            .family
            .bus()
            .status_return_level
            .map_or(2, |a| s.table[usize::from(a)]);
        let ping = matches!(request, Request::Ping);
        let read = matches!(request, Request::Read { .. });
        let answers = ping || level >= 2 || (level == 1 && read);
        let delay =
            Duration::from_micros(2 * u64::from(s.table[usize::from(s.family.bus().return_delay)]));
        if !answers {
            return;
        }
        let Some(err) = error_code(wire, err) else {
            return;
        };
        self.wait += delay;
        self.reply(id, err, &data, out);
    }

    /// The hardware faults active on `id`, as Protocol 2.0's hardware
    /// error status bits (and Protocol 1.0's and Feetech's status bits,
    /// which put them at the same places: voltage 0, heat 2, load 5).
    fn hardware_bits(&self, id: u8) -> u8 {
        [
            (FaultKind::Voltage, error_bit::INPUT_VOLTAGE),
            (FaultKind::Overheat, error_bit::OVERHEATING),
            (FaultKind::Overload, error_bit::OVERLOAD),
        ]
        .iter()
        .filter(|(k, _)| self.active(*k, id))
        .fold(0, |bits, (_, b)| bits | b)
    }

    fn reply(&mut self, id: u8, mut err: u8, data: &[u8], out: &mut Vec<u8>) {
        if self.active(FaultKind::Drop, id) {
            return;
        }
        let hardware = self.hardware_bits(id);
        if hardware != 0 {
            // Protocol 2.0 raises its alert bit; the others set the bits.
            err |= if self.family.wire == Wire::Dxl2 {
                0x80
            } else {
                hardware
            };
        }
        let data = match data.split_last() {
            Some((_, most)) if self.active(FaultKind::Short, id) => most,
            _ => data,
        };
        let mut packet = status_packet(self.family.wire, id, err, data);
        if self.active(FaultKind::Corrupt, id) {
            let last = packet.len() - 1;
            packet[last] ^= 0x5A;
        }
        if let Some(ms) = self.delay(id) {
            self.wait += Duration::from_millis(ms);
        }
        self.stats.bytes_out += packet.len() as u64;
        out.extend_from_slice(&packet);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn u16_at(t: &[u8], a: u8) -> u16 {
        let a = usize::from(a);
        u16::from_le_bytes([t[a], t[a + 1]])
    }

    fn run(e: &mut Emulator, bytes: Vec<u8>) -> Vec<u8> {
        run_at(e, Duration::ZERO, bytes)
    }

    fn run_at(e: &mut Emulator, now: Duration, bytes: Vec<u8>) -> Vec<u8> {
        let mut buf = bytes;
        let mut out = Vec::new();
        e.handle(now, &mut buf, &mut out);
        out
    }

    #[test]
    fn answers_ping_read_and_write_like_an_ax12() {
        let mut e = Emulator::new(FamilyName::Ax12.family(), 1..=18, Vec::new());
        e.servos.get_mut(&1).unwrap().table[5] = 0;
        assert_eq!(
            run(&mut e, protocol::packet(1, instr::PING, &[])),
            protocol::packet(1, 0, &[])
        );
        // Model number 12 at address 0.
        assert_eq!(
            run(&mut e, protocol::packet(1, instr::READ, &[0, 2])),
            protocol::packet(1, 0, &[12, 0])
        );
        // A goal outside the angle limits is flagged.
        run(
            &mut e,
            protocol::packet(1, instr::WRITE, &[6, 100, 0, 200, 0]),
        );
        let r = run(&mut e, protocol::packet(1, instr::WRITE, &[30, 0xF4, 0x01]));
        assert_eq!(r, protocol::packet(1, error_bit::ANGLE_LIMIT, &[]));
        // A broken checksum gets the checksum bit; unknown ids are silent.
        let mut bad = protocol::packet(1, instr::PING, &[]);
        bad[5] ^= 1;
        assert_eq!(
            run(&mut e, bad),
            protocol::packet(1, error_bit::CHECKSUM, &[])
        );
        assert!(run(&mut e, protocol::packet(40, instr::PING, &[])).is_empty());
        assert_eq!(e.stats.packets["PING"], 2);
    }

    #[test]
    fn sync_write_moves_servos_and_is_counted() {
        let mut e = Emulator::new(FamilyName::Ax12.family(), 1..=2, Vec::new());
        for s in e.servos.values_mut() {
            s.table[24] = 1;
        }
        let goal = 600u16.to_le_bytes();
        let items: [(u8, &[u8]); 2] = [(1, &goal), (2, &goal)];
        assert!(
            run(&mut e, protocol::sync_write(30, 2, &items)).is_empty(),
            "no status for a broadcast"
        );
        assert_eq!(e.stats.goals[&1].count, 1);
        run_at(&mut e, Duration::from_millis(100), Vec::new());
        // 113.6 rpm is 2327 ticks/s: 88 ticks away, there in 100 ms.
        assert_eq!(u16_at(&e.servos[&1].table, 36), 600);
    }

    #[test]
    fn a_stuck_servo_stays_where_it_was() {
        let mut e = Emulator::new(
            FamilyName::Ax12.family(),
            1..=2,
            vec![Fault::parse("stuck:id=2").unwrap()],
        );
        for s in e.servos.values_mut() {
            s.table[24] = 1;
        }
        let goal = 600u16.to_le_bytes();
        let items: [(u8, &[u8]); 2] = [(1, &goal), (2, &goal)];
        run(&mut e, protocol::sync_write(30, 2, &items));
        run_at(&mut e, Duration::from_millis(100), Vec::new());
        assert_eq!(u16_at(&e.servos[&1].table, 36), 600, "servo 1 moved");
        assert_eq!(u16_at(&e.servos[&2].table, 36), 512, "servo 2 did not");
    }

    #[test]
    fn faults_parse_and_act() {
        assert_eq!(
            Fault::parse("overload:id=7:after=2").unwrap(),
            Fault {
                kind: FaultKind::Overload,
                id: Some(7),
                after_s: 2.0,
                delay_ms: DEFAULT_DELAY_MS,
            }
        );
        assert_eq!(Fault::parse("delay:ms=900").unwrap().delay_ms, 900);
        assert!(Fault::parse("drop:ms=900")
            .unwrap_err()
            .contains("(for delay) ms=N"));
        assert!(Fault::parse("melt")
            .unwrap_err()
            .contains("unknown fault `melt`"));
        let mut e = Emulator::new(
            FamilyName::Ax12.family(),
            1..=2,
            vec![
                Fault::parse("overheat:id=2").unwrap(),
                Fault::parse("drop:id=1").unwrap(),
            ],
        );
        for s in e.servos.values_mut() {
            s.table[5] = 0;
        }
        assert!(run(&mut e, protocol::packet(1, instr::PING, &[])).is_empty());
        assert_eq!(
            run(&mut e, protocol::packet(2, instr::PING, &[])),
            protocol::packet(2, error_bit::OVERHEATING, &[])
        );
    }

    /// Issue bug 18: a fault that could do nothing was accepted: on a
    /// servo the robot does not have, on id 0, never (`after=inf`), at a
    /// NaN or a negative time. Each is refused, saying why.
    #[test]
    fn a_fault_that_would_do_nothing_is_refused() {
        for (spec, want) in [
            (
                "drop:after=nan",
                "`after=nan`: after takes seconds, a finite number, 0 or more",
            ),
            (
                "drop:after=inf",
                "`after=inf`: after takes seconds, a finite number, 0 or more",
            ),
            (
                "drop:after=-1",
                "`after=-1`: after takes seconds, a finite number, 0 or more",
            ),
            ("drop:id=254", "`id=254`: id must be 0 to 253"),
            (
                "disappear:id=3",
                "`id=3`: disappear closes the whole link, it takes no id",
            ),
            (
                "drop:x=1",
                "`x=1`: expected id=N, after=SECONDS or (for delay) ms=N",
            ),
        ] {
            assert_eq!(Fault::parse(spec).unwrap_err(), want, "{spec}");
        }
        assert_eq!(Fault::parse("drop:after=0").unwrap().after_s, 0.0);
        assert_eq!(Fault::parse("drop:after=1.5s").unwrap().after_s, 1.5);
        let servos: Vec<u8> = (1..=18).collect();
        let check = |spec: &str, imu| Fault::parse(spec).unwrap().check_id(&servos, imu);
        assert_eq!(
            check("overload:id=99", None).unwrap_err(),
            "the robot has no servo 99 (ids 1-18)"
        );
        assert_eq!(
            check("drop:id=0", Some(200)).unwrap_err(),
            "the robot has no servo 0 (ids 1-18; the IMU is 200)"
        );
        assert_eq!(check("drop:id=200", Some(200)), Ok(()));
        assert_eq!(check("drop:id=18", None), Ok(()));
        assert_eq!(check("drop", None), Ok(()));
        assert_eq!(faults::id_ranges(&[12, 1, 2, 3, 9, 11]), "1-3, 9, 11-12");
    }

    /// A plant that holds every servo at 600 ticks, loaded 100 clockwise,
    /// and leans 8.5° in roll; it remembers the goals it was given.
    struct Leaning(std::sync::Arc<std::sync::Mutex<Vec<(u8, u16, bool)>>>);

    impl Physics for Leaning {
        fn advance(&mut self, _dt: f64, goals: &[(u8, u16, bool)]) -> PhysicsState {
            if !goals.is_empty() {
                *self.0.lock().unwrap() = goals.to_vec();
            }
            PhysicsState {
                servos: vec![(1, 600, 0x400 | 100), (2, 600, 100)],
                attitude: [8.5f64.to_radians(), -0.25f64.to_radians()],
                rates: [0.0, 0.0, 0.1],
            }
        }
        fn report(&mut self) -> serde_json::Value {
            serde_json::json!({"fell": null})
        }
    }

    #[test]
    fn with_physics_the_plant_moves_the_servos_and_the_imu_answers() {
        let goals = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let mut e = Emulator::new(
            FamilyName::Ax12.family(),
            1..=2,
            vec![Fault::parse("stuck:id=2").unwrap()],
        )
        .with_physics(Box::new(Leaning(goals.clone())), 200);
        // The servos start holding the plant's pose, torque on.
        assert_eq!(
            run(&mut e, protocol::packet(1, instr::READ, &[24, 1])),
            protocol::packet(1, 0, &[1])
        );
        assert_eq!(
            run(&mut e, protocol::packet(1, instr::READ, &[36, 2])),
            protocol::packet(1, 0, &600u16.to_le_bytes())
        );
        assert_eq!(
            run(&mut e, protocol::packet(1, instr::READ, &[40, 2])),
            protocol::packet(1, 0, &(0x400u16 | 100).to_le_bytes())
        );
        // Goals go to the plant; a stuck servo's goal is where it is.
        let goal = 700u16.to_le_bytes();
        let items: [(u8, &[u8]); 2] = [(1, &goal), (2, &goal)];
        run(&mut e, protocol::sync_write(30, 2, &items));
        run_at(&mut e, Duration::from_millis(10), Vec::new());
        assert_eq!(*goals.lock().unwrap(), vec![(1, 700, true), (2, 600, true)]);
        // The IMU: its model number, roll 8.50° and pitch -0.25° in 0.01°.
        let model = imu_reg::MODEL.to_le_bytes();
        assert_eq!(
            run(&mut e, protocol::packet(200, instr::READ, &[0, 2])),
            protocol::packet(200, 0, &model)
        );
        let mut attitude = 850i16.to_le_bytes().to_vec();
        attitude.extend_from_slice(&(-25i16).to_le_bytes());
        assert_eq!(
            run(&mut e, protocol::packet(200, instr::READ, &[36, 4])),
            protocol::packet(200, 0, &attitude)
        );
        assert_eq!(
            run(&mut e, protocol::packet(200, instr::WRITE, &[36, 0])),
            protocol::packet(200, error_bit::INSTRUCTION, &[])
        );
        assert_eq!(
            run(&mut e, protocol::packet(200, instr::READ, &[44, 4])),
            protocol::packet(200, error_bit::RANGE, &[])
        );
        assert_eq!(
            e.final_stats().plant,
            Some(serde_json::json!({"fell": null}))
        );
    }
}
