//! Robot mode on PCA9685 boards (`servo.family = "pca9685"`): the engine's
//! 18 joint targets become servo pulses, written over I2C each control
//! period and paced to it. A PWM servo says nothing back, so the link runs
//! open loop: no start-up check, no reading, no following error; the model
//! runs beside the robot, and the trace's servo columns stay empty.
//!
//! The registers are written here rather than through the pwm-pca9685
//! crate: its channel writes are one channel per transaction (18 a period,
//! 6 bytes each: about 10 ms at the Raspberry Pi's default 100 kHz I2C
//! clock, the whole period) or all 16 channels of a board at once (which
//! would drive channels the robot file does not map), and each driver owns
//! its bus (two boards on one bus would need a sharing wrapper). Here one
//! write per board and run of consecutive channels carries them all.
//! Registers: NXP's PCA9685 datasheet (rev. 4), section 7.3.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use embedded_hal::i2c::I2c;
use serde::Serialize;

use super::clock::Clock;
use super::fault::{BusFault, ServoName};
use super::pacer::Pacer;
use super::servo_map::ServoMap;
use super::servos::{OnFault, ServoBus};
use crate::robot::servo::PWM_CHANNELS;
use crate::robot::{JointAngles, Robot};
use crate::run::{Fault, ServoReading};
use crate::seam::Body;

/// The registers and bits the link writes.
pub mod reg {
    pub const MODE1: u8 = 0x00;
    /// LED0_ON_L; channel n's four registers (ON_L, ON_H, OFF_L, OFF_H)
    /// start at 0x06 + 4n.
    pub const LED0_ON_L: u8 = 0x06;
    pub const PRESCALE: u8 = 0xFE;
    /// MODE1: the register pointer moves on after each byte.
    pub const AUTO_INCREMENT: u8 = 0x20;
    /// MODE1: the oscillator off (the prescale can only be written then).
    pub const SLEEP: u8 = 0x10;
    /// OFF_H's bit 4: the output stays low, whatever the counts.
    pub const FULL_OFF: u8 = 0x10;
}

/// The internal oscillator, Hz.
pub const OSCILLATOR_HZ: f64 = 25e6;

/// What robot mode prints when it starts on PCA9685 boards.
pub const OPEN_LOOP: &str = "robot mode runs open loop: the PCA9685 gives no readings; \
     the model runs beside the servos, and the trace's servo columns are empty";

/// The prescale for a PWM frequency: round(25 MHz / (4096 × f)) − 1, held
/// to the chip's 3 to 255.
pub fn prescale(frequency_hz: f64) -> u8 {
    ((OSCILLATOR_HZ / (4096.0 * frequency_hz)).round() - 1.0).clamp(3.0, 255.0) as u8
}

/// A run of consecutive channels on one board: one write carries them.
#[derive(Debug, Clone)]
struct Run {
    address: u8,
    first: u8,
    /// The map's joints (their indices) on channels first, first + 1, ...
    joints: Vec<usize>,
}

/// The runs of the map's channels, board by board, and the first servo on
/// a board `addresses` does not list (a robot file's load refuses one; a
/// robot built in code is refused at start-up, and it is never written).
fn runs(map: &ServoMap, addresses: &[u8]) -> (Vec<Run>, Option<u8>) {
    let mut at: Vec<(usize, u8, usize)> = map
        .joints
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let id = u16::from(j.id);
            ((id / PWM_CHANNELS) as usize, (id % PWM_CHANNELS) as u8, k)
        })
        .collect();
    at.sort_unstable();
    let mut out: Vec<Run> = Vec::new();
    let mut unplaced = None;
    for (board, channel, k) in at {
        let Some(&address) = addresses.get(board) else {
            unplaced = unplaced.or(Some(map.joints[k].id));
            continue;
        };
        match out.last_mut() {
            Some(r) if r.address == address && r.first + r.joints.len() as u8 == channel => {
                r.joints.push(k)
            }
            _ => out.push(Run {
                address,
                first: channel,
                joints: vec![k],
            }),
        }
    }
    (out, unplaced)
}

/// I2C traffic, reported by `gait run --robot --json` (`robot`) and `gait
/// stand --robot --json` (`link`). There are no readings to report.
#[derive(Debug, Clone, Default, Serialize)]
pub struct PwmStats {
    pub periods: u64,
    pub i2c_writes: u64,
    /// Bytes on the bus, each write's address byte included.
    pub bytes_out: u64,
    /// The PWM frequency the prescale gives, Hz, and the prescale.
    pub frequency_hz: f64,
    pub prescale: u8,
    /// As [`super::servos::LinkStats`]'s.
    pub overruns: u64,
    pub worst_overrun_ms: f64,
    pub lateness: super::pacer::Lateness,
}

/// The robot's servos on PCA9685 boards, over any I2C bus: Linux's
/// `/dev/i2c-N` ([`open`]), or a test's device.
pub struct PwmLink<I> {
    i2c: I,
    addresses: Vec<u8>,
    map: ServoMap,
    runs: Vec<Run>,
    prescale: u8,
    pub on_fault: OnFault,
    period: Duration,
    pacer: Pacer,
    clock: Arc<dyn Clock>,
    interrupt: &'static AtomicBool,
    /// The pulses last sent, µs, in the map's order: at first those of the
    /// pose the robot is assumed to rest in, as no servo can be read.
    last: [u16; 18],
    stats: PwmStats,
    /// A run's write, kept between periods.
    buf: Vec<u8>,
    /// A servo on no listed board: start-up refuses to go on.
    unplaced: Option<u8>,
}

/// Opens `/dev/i2c-N` at `path` for `robot`'s boards, paced by the
/// machine's clock; `rest` is the pose the robot is assumed to be in.
#[cfg(target_os = "linux")]
pub fn open(
    path: &str,
    robot: &Robot,
    on_fault: OnFault,
    period: f64,
    rest: &JointAngles,
) -> Result<PwmLink<linux_embedded_hal::I2cdev>, BusFault> {
    let i2c = linux_embedded_hal::I2cdev::new(path).map_err(|e| BusFault::Open {
        path: path.to_string(),
        error: format!("{e} (an I2C bus: is I2C enabled, and are you in the i2c group?)"),
    })?;
    let clock = Arc::new(super::clock::SystemClock::new());
    Ok(PwmLink::on_device(
        i2c, robot, on_fault, period, clock, rest,
    ))
}

/// Linux I2C only: elsewhere there is nothing to open.
#[cfg(not(target_os = "linux"))]
pub fn open(
    path: &str,
    _robot: &Robot,
    _on_fault: OnFault,
    _period: f64,
    _rest: &JointAngles,
) -> Result<PwmLink<super::fake_i2c::FakeI2c>, BusFault> {
    Err(BusFault::Open {
        path: path.to_string(),
        error: "PCA9685 boards are driven through Linux's I2C devices only".into(),
    })
}

impl<I: I2c> PwmLink<I>
where
    I::Error: std::fmt::Display,
{
    /// A link over `i2c` for `robot`'s boards (`servo.pwm`) and servo map,
    /// paced by `clock`; `rest` is the pose the robot is assumed to be in
    /// when it starts (robot mode's sit pose): the stand-up ramps from its
    /// pulses.
    pub fn on_device(
        i2c: I,
        robot: &Robot,
        on_fault: OnFault,
        period: f64,
        clock: Arc<dyn Clock>,
        rest: &JointAngles,
    ) -> PwmLink<I> {
        let boards = robot.servo.pwm_boards();
        let map = ServoMap::new(robot);
        let prescale = prescale(boards.frequency_hz);
        let last = map.goals(rest).map(|(_, us)| us);
        let (runs, unplaced) = runs(&map, &boards.addresses);
        PwmLink {
            i2c,
            runs,
            unplaced,
            addresses: boards.addresses,
            map,
            prescale,
            on_fault,
            period: Duration::from_secs_f64(period),
            pacer: Pacer::new(Duration::from_secs_f64(period)),
            clock,
            interrupt: &crate::interrupt::STOP,
            last,
            stats: PwmStats {
                frequency_hz: OSCILLATOR_HZ / (4096.0 * (f64::from(prescale) + 1.0)),
                prescale,
                ..PwmStats::default()
            },
            buf: Vec::with_capacity(2 + 4 * usize::from(PWM_CHANNELS)),
        }
    }

    /// Stops at the next write when `flag` is set, instead of at Ctrl-C.
    pub fn interrupted_by(mut self, flag: &'static AtomicBool) -> PwmLink<I> {
        self.interrupt = flag;
        self
    }

    /// The OFF count that ends a pulse of `us` µs (the ON count is 0): one
    /// count is (prescale + 1) / 25 MHz, so round(us × f × 4096 / 10⁶) at
    /// the frequency the prescale gives.
    pub fn off_count(&self, us: u16) -> u16 {
        let counts = f64::from(us) * 1e-6 * OSCILLATOR_HZ / (f64::from(self.prescale) + 1.0);
        counts.round().min(4095.0) as u16
    }

    pub fn stats(&self) -> &PwmStats {
        &self.stats
    }

    /// The servo on channel `id` (counted across the boards), for messages.
    fn name(&self, id: u8) -> ServoName {
        self.map.name(id)
    }

    /// One write to the board at `address`; a failure names the board and
    /// `what` the write carried.
    fn write(
        &mut self,
        address: u8,
        bytes: &[u8],
        what: impl Fn(&Self) -> String,
    ) -> Result<(), BusFault> {
        self.i2c.write(address, bytes).map_err(|e| BusFault::I2c {
            address,
            what: what(self),
            error: e.to_string(),
        })?;
        self.stats.i2c_writes += 1;
        self.stats.bytes_out += 1 + bytes.len() as u64;
        Ok(())
    }

    /// Writes every run's channels: the ON count 0 and the OFF count of
    /// `pulses[k]` for the map's joint k, or (with `None`) the full-off bit.
    fn write_channels(&mut self, pulses: Option<&[u16; 18]>) -> Result<(), BusFault> {
        let mut buf = std::mem::take(&mut self.buf);
        let mut result = Ok(());
        for r in 0..self.runs.len() {
            let run = &self.runs[r];
            buf.clear();
            buf.push(reg::LED0_ON_L + 4 * run.first);
            for &k in &run.joints {
                let [off_l, off_h] = match pulses {
                    Some(p) => self.off_count(p[k]).to_le_bytes(),
                    None => [0, reg::FULL_OFF],
                };
                buf.extend_from_slice(&[0, 0, off_l, off_h]);
            }
            let address = run.address;
            result = self.write(address, &buf, |l| l.run_text(r));
            if result.is_err() {
                break;
            }
        }
        self.buf = buf;
        result
    }

    /// A run's channels and servos, for messages.
    fn run_text(&self, r: usize) -> String {
        let run = &self.runs[r];
        let id = |k: usize| self.map.joints[k].id;
        let (first, last) = (run.joints[0], run.joints[run.joints.len() - 1]);
        if first == last {
            return format!("channel {}, {}", run.first, self.name(id(first)));
        }
        format!(
            "channels {} to {}, {} to {}",
            run.first,
            run.first as usize + run.joints.len() - 1,
            self.name(id(first)),
            self.name(id(last))
        )
    }

    /// One paced period: the pulses to every channel, then the wait for
    /// the period's end.
    fn step(&mut self, pulses: &[u16; 18]) -> Result<(), BusFault> {
        if self.interrupt.load(Ordering::SeqCst) {
            return Err(BusFault::Interrupted { before: None });
        }
        self.write_channels(Some(pulses))?;
        self.last = *pulses;
        self.pacer
            .pace(self.clock.as_ref(), &mut self.stats.lateness);
        self.stats.periods += 1;
        self.stats.overruns = self.pacer.overruns;
        self.stats.worst_overrun_ms = self.pacer.worst_overrun.as_secs_f64() * 1e3;
        Ok(())
    }

    /// The full-off bit on every mapped channel: the servos get no pulse.
    fn torque_off(&mut self) -> Result<(), BusFault> {
        self.write_channels(None)
    }

    /// One period's writes: their count and bytes (the minimum a period
    /// takes; start-up's writes come on top once).
    fn period_bytes(&self) -> (usize, u64) {
        let bytes = self
            .runs
            .iter()
            .map(|r| 3 + 4 * r.joints.len() as u64)
            .sum();
        (self.runs.len(), bytes)
    }
}

impl<I: I2c> ServoBus for PwmLink<I>
where
    I::Error: std::fmt::Display,
{
    /// Sets every board's prescale for the frequency (asleep, as the chip
    /// requires), turns the mapped channels full off, and wakes the boards
    /// with auto-increment on (All Call off). There is nothing to check:
    /// a PCA9685 cannot tell whether a servo is plugged in, nor where it
    /// is; a board missing from the bus fails its first write, a fault.
    fn start(&mut self) -> Result<(), BusFault> {
        if self.interrupt.load(Ordering::SeqCst) {
            return Err(BusFault::Interrupted { before: None });
        }
        if let Some(id) = self.unplaced {
            return Err(BusFault::Protocol {
                servo: self.name(id),
                detail: format!(
                    "its channel is on board {}, and servo.pwm lists {} (no torque was turned on)",
                    u16::from(id) / PWM_CHANNELS + 1,
                    self.addresses.len()
                ),
            });
        }
        let p = self.prescale;
        let hz = self.stats.frequency_hz;
        for a in self.addresses.clone() {
            let sleep = [reg::MODE1, reg::SLEEP | reg::AUTO_INCREMENT];
            self.write(a, &sleep, |_| "MODE1, asleep to set the prescale".into())?;
            self.write(a, &[reg::PRESCALE, p], |_| {
                format!("PRESCALE {p}, {hz:.1} Hz")
            })?;
        }
        self.torque_off()?;
        for a in self.addresses.clone() {
            self.write(a, &[reg::MODE1, reg::AUTO_INCREMENT], |_| {
                "MODE1, awake".into()
            })?;
        }
        // The oscillator takes 500 µs to start (datasheet, 7.3.1).
        self.clock.sleep(Duration::from_micros(500));
        Ok(())
    }

    /// Ramps the pulses from the last sent (at first, the rest pose's: the
    /// robot is assumed to sit, as every run leaves it; from anywhere else
    /// its servos jump to that pose in the first period) to `targets` over
    /// `seconds`, one write of every channel per control period.
    fn move_to(&mut self, targets: &JointAngles, seconds: f64) -> Result<(), BusFault> {
        let goals = self.map.goals(targets).map(|(_, us)| us);
        let start = self.last;
        let n = (seconds / self.period.as_secs_f64()).round().max(1.0) as u32;
        for step in 1..=n {
            let f = f64::from(step) / f64::from(n);
            let pulses: [u16; 18] = std::array::from_fn(|k| {
                let (a, b) = (f64::from(start[k]), f64::from(goals[k]));
                (a + (b - a) * f).round() as u16
            });
            self.step(&pulses)?;
        }
        Ok(())
    }

    /// Step 11: the period's pulses to every channel, paced; nothing read.
    fn period(&mut self, targets: &JointAngles) -> Result<Option<ServoReading>, BusFault> {
        // A NaN would become the middle of the joint's range: a jump.
        if let Some((id, value)) = self.map.not_finite(targets) {
            return Err(BusFault::BadTarget {
                servo: self.name(id),
                value,
            });
        }
        let pulses = self.map.goals(targets).map(|(_, us)| us);
        self.step(&pulses)?;
        Ok(None)
    }

    /// Hold: the boards keep sending the last pulses. Torque off: every
    /// mapped channel full off (a servo without pulses goes limp; some
    /// digital servos hold their last position instead).
    fn on_fault(&mut self) {
        if self.on_fault == OnFault::TorqueOff {
            let _ = self.torque_off();
        }
    }

    /// Sits down over 1.5 s and turns every mapped channel full off.
    fn shut_down(&mut self, sit: &JointAngles) -> Result<(), BusFault> {
        self.move_to(sit, 1.5)?;
        self.torque_off()
            .map_err(|e| BusFault::TorqueOff(e.to_string()))
    }

    /// Bytes on the I2C bus per control period and their time at the common
    /// clocks (9 bits a byte), beside the minimum: one write per board and
    /// run of consecutive channels.
    fn bus_cost(&self) -> String {
        let periods = self.stats.periods.max(1) as f64;
        let bytes = self.stats.bytes_out as f64 / periods;
        let ms = |b: f64, hz: f64| b * 9.0 / hz * 1e3;
        let (writes, min) = self.period_bytes();
        format!(
            "i2c: {bytes:.1} bytes per control period, {:.2} ms at 100 kHz (the Raspberry Pi's \
             default) or {:.2} ms at 400 kHz (minimum: {writes} writes, one per board and run of \
             consecutive channels, {min} bytes)\n\
             pacing: {} of {} periods overran (worst {:.1} ms late)",
            ms(bytes, 100e3),
            ms(bytes, 400e3),
            self.stats.overruns,
            self.stats.periods,
            self.stats.worst_overrun_ms
        )
    }

    fn report(&self) -> serde_json::Value {
        serde_json::to_value(&self.stats).expect("stats serialise")
    }

    fn note(&self) -> Option<&'static str> {
        Some(OPEN_LOOP)
    }
}

/// Robot mode: the engine drives the servos (step 11) and reads nothing
/// back; the trunk's IMU, if any, is another device (`--imu`).
impl<I: I2c> Body for PwmLink<I>
where
    I::Error: std::fmt::Display,
{
    fn period(&mut self, targets: &JointAngles) -> Result<Option<ServoReading>, Fault> {
        ServoBus::period(self, targets).map_err(Fault::from)
    }
}

/// `gait calibrate` on PCA9685 boards: the keys set each channel's pulse
/// (a tick is a microsecond), and the pulse sent is the position, as
/// nothing can be read. A servo gets pulses from its first goal on; the
/// torque goes off for all at once, at the end.
impl<I: I2c> super::calibrate::Joints for PwmLink<I>
where
    I::Error: std::fmt::Display,
{
    fn torque(&mut self, _id: u8, on: bool) -> Result<(), String> {
        if on {
            return Ok(());
        }
        self.torque_off().map_err(|e| e.to_string())
    }

    fn goal(&mut self, id: u8, ticks: u16) -> Result<(), String> {
        let k = self
            .map
            .joints
            .iter()
            .position(|j| j.id == id)
            .ok_or_else(|| format!("channel {id} is not in the servo map"))?;
        // The other channels stay as they are: full off until their turn.
        self.last[k] = ticks;
        self.write_channel(k, ticks).map_err(|e| e.to_string())
    }

    fn present(&mut self, _id: u8) -> Result<Option<u16>, String> {
        Ok(None)
    }

    fn top(&self) -> u16 {
        self.map.ticks - 1
    }

    fn all_off(&mut self) -> Result<(), String> {
        self.torque_off().map_err(|e| e.to_string())
    }
}

impl<I: I2c> PwmLink<I>
where
    I::Error: std::fmt::Display,
{
    /// One channel's pulse (the map's joint `k`), alone.
    fn write_channel(&mut self, k: usize, us: u16) -> Result<(), BusFault> {
        let id = self.map.joints[k].id;
        let address = self.addresses[usize::from(u16::from(id) / PWM_CHANNELS)];
        let channel = (u16::from(id) % PWM_CHANNELS) as u8;
        let [off_l, off_h] = self.off_count(us).to_le_bytes();
        let bytes = [reg::LED0_ON_L + 4 * channel, 0, 0, off_l, off_h];
        self.write(address, &bytes, |l| {
            format!("channel {channel}, {}", l.name(id))
        })
    }

    /// Calibration's start: the boards set up and every channel full off.
    pub fn open_for_calibration(&mut self) -> Result<(), BusFault> {
        ServoBus::start(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::clock::ManualClock;
    use crate::hw::fake_i2c::FakeI2c;
    use crate::hw::family::FamilyName;

    /// The default hexapod on PCA9685 boards: ids 1 to 15 are channels 1 to
    /// 15 of the first board (0x40), 16 to 18 channels 0 to 2 of the second
    /// (0x41), at 50 Hz.
    fn robot() -> Robot {
        let mut r = Robot::default_hexapod();
        r.servo = r.servo.with_family(FamilyName::Pca9685);
        r
    }

    fn link(i2c: FakeI2c, robot: &Robot) -> PwmLink<FakeI2c> {
        let rest = crate::rig::sit_pose(robot);
        let clock = Arc::new(ManualClock::new());
        PwmLink::on_device(i2c, robot, OnFault::TorqueOff, 0.01, clock, &rest)
    }

    /// round(25 MHz / (4096 × 50 Hz)) − 1 = 121, a frequency of 50.03 Hz;
    /// the chip's ends are prescales 255 (23.84 Hz, the datasheet's 24) and
    /// 3 (1526 Hz), and 24 Hz itself is 253.
    #[test]
    fn the_prescale_for_50_hz_is_121() {
        assert_eq!(prescale(50.0), 121);
        assert_eq!((prescale(24.0), prescale(1526.0)), (253, 3));
        assert_eq!(prescale(23.84), 255);
        let l = link(FakeI2c::new(), &robot());
        assert!((l.stats().frequency_hz - 50.0).abs() < 0.05);
    }

    /// ON at 0 and OFF where the pulse ends, 4096 counts a 50.03 Hz period
    /// (4.88 µs a count): 1500 µs is 307.4 counts, 500 µs 102.5 and 2500 µs
    /// 512.3, rounded.
    #[test]
    fn pulse_widths_become_off_counts() {
        let l = link(FakeI2c::new(), &robot());
        assert_eq!(l.off_count(1500), 307);
        assert_eq!(l.off_count(500), 102);
        assert_eq!(l.off_count(2500), 512);
    }

    /// Start-up: each board asleep with auto-increment, its prescale, the
    /// mapped channels full off, then awake (MODE1 0x20), and nothing read.
    /// A period then writes every mapped channel once: ON 0 and the OFF
    /// count of its pulse, the servos on the second board (ids 16 to 18) at
    /// 0x41 from channel 0. With --on-fault torque-off, a fault turns every
    /// mapped channel full off (OFF_H bit 4), and no other channel.
    #[test]
    fn start_up_a_period_and_the_torque_off_write_the_registers() {
        let robot = robot();
        let bus = FakeI2c::new();
        let mut l = link(bus.clone(), &robot);
        l.start().unwrap();
        {
            let r = bus.record();
            for a in [0x40, 0x41] {
                assert_eq!(r.register(a, reg::PRESCALE), 121);
                assert_eq!(r.register(a, reg::MODE1), reg::AUTO_INCREMENT);
            }
            assert_eq!(r.writes[0].bytes, vec![reg::MODE1, 0x30]);
            assert_eq!(r.writes[1].bytes, vec![reg::PRESCALE, 121]);
            assert_eq!(r.channel(0x40, 5), (0, 0x1000), "full off before the wake");
            assert_eq!(r.writes.len(), 2 * 2 + 2 + 2);
        }
        // Every joint at 0: the coxas at the centre (1500 µs); leg 6's
        // tibia (id 18, sign −1, offset −90°) at −90° × 11.1 µs = 500 µs.
        ServoBus::period(&mut l, &[[0.0; 3]; 6]).unwrap();
        let r = bus.record();
        let period: Vec<_> = r.writes[8..].to_vec();
        assert_eq!(period.len(), 2, "one write per board: {period:?}");
        assert_eq!((period[0].address, period[0].bytes[0]), (0x40, 0x06 + 4));
        assert_eq!((period[1].address, period[1].bytes[0]), (0x41, 0x06));
        assert_eq!(period[1].bytes.len(), 1 + 3 * 4);
        assert_eq!(r.channel(0x40, 1), (0, 307), "servo 1, leg 1 coxa, at 0");
        assert_eq!(
            r.channel(0x41, 0),
            (0, 307),
            "servo 16, leg 6 coxa, on 0x41"
        );
        assert_eq!(r.channel(0x41, 2), (0, l.off_count(500)), "servo 18");
        for (&(a, c), log) in &r.channels {
            assert_eq!(
                log.writes, 2,
                "0x{a:02X} channel {c}: start-up and the period"
            );
        }
        assert_eq!(r.channels.len(), 18);
        drop(r);
        l.on_fault();
        let r = bus.record();
        assert_eq!(r.channels.len(), 18, "no unmapped channel written");
        for (&(a, c), log) in &r.channels {
            assert_eq!(r.channel(a, c).1 & 0x1000, 0x1000, "0x{a:02X} channel {c}");
            assert_eq!(log.full_off, 2, "start-up's and the fault's");
        }
    }

    /// The stand-up ramps from the rest pose's pulses (the robot cannot be
    /// read, so it is assumed to sit): its first period is 1/n of the way
    /// from them, its last the targets'.
    #[test]
    fn the_stand_up_ramps_from_the_rest_pose() {
        let robot = robot();
        let bus = FakeI2c::new();
        let mut l = link(bus.clone(), &robot);
        let rest = l.map.goals(&crate::rig::sit_pose(&robot));
        let stance = [[0.0, 0.3, -1.6]; 6];
        let goal = l.map.goals(&stance);
        l.start().unwrap();
        l.move_to(&stance, 0.1).unwrap();
        assert_eq!(l.stats().periods, 10);
        let r = bus.record();
        // Leg 1's femur, servo 2: channel 2 of 0x40, the first period's
        // first write's second channel (start-up wrote 8).
        let first = &r.writes[8].bytes[1 + 4..1 + 8];
        let expect = f64::from(rest[1].1) + (f64::from(goal[1].1) - f64::from(rest[1].1)) / 10.0;
        let off = u16::from_le_bytes([first[2], first[3]]);
        assert_eq!(off, l.off_count(expect.round() as u16));
        assert_eq!(r.channel(0x40, 2).1, l.off_count(goal[1].1));
        assert_ne!(rest[1].1, goal[1].1, "a ramp to see");
    }

    /// A robot built in code (not loaded, so not validated) whose servos 16
    /// to 18 are on a second board it does not list: start-up refuses it,
    /// and writes nothing.
    #[test]
    fn a_servo_on_no_listed_board_stops_the_start_up() {
        let mut robot = robot();
        robot.servo.pwm = Some(crate::robot::servo::PwmBoards {
            addresses: vec![0x40],
            frequency_hz: 50.0,
        });
        let bus = FakeI2c::new();
        let mut l = link(bus.clone(), &robot);
        assert_eq!(
            l.start().unwrap_err().to_string(),
            "servo 16 (leg 6 coxa): its channel is on board 2, and servo.pwm lists 1 \
             (no torque was turned on)"
        );
        assert!(bus.record().writes.is_empty());
    }

    /// A write that fails is a fault naming the board, its channels and
    /// their servos, and the device's words; nothing after it is written.
    #[test]
    fn a_failed_write_names_the_board_and_its_channels() {
        let robot = robot();
        let bus = FakeI2c::new().failing_from(9);
        let mut l = link(bus.clone(), &robot);
        l.start().unwrap();
        ServoBus::period(&mut l, &[[0.0; 3]; 6]).unwrap_err();
        let e = l.move_to(&[[0.0; 3]; 6], 0.05).unwrap_err();
        assert_eq!(
            e.to_string(),
            "I2C write to the PCA9685 at 0x40 failed (channels 1 to 15, servo 1 (leg 1 coxa) \
             to servo 15 (leg 5 tibia)): no acknowledge (the test's device fails write 9 on)"
        );
        assert_eq!(bus.record().writes.len(), 9);
        assert_eq!(l.stats().periods, 0);
    }

    /// `gait calibrate`'s session on PCA9685 boards: robots/freenove.toml
    /// with every offset off by up to 20°. Each joint starts at the file's
    /// zero pulse; the person's keys move it to the true centre (the
    /// shipped file's) a microsecond at a time, then a little the true
    /// positive way. The measured offsets give each true centre within 5 µs
    /// (exactly here: a tick is a microsecond), the signs are right, and
    /// each channel's last OFF count is its true centre's: within a count,
    /// 4.9 µs at 50 Hz, of the pulse asked for.
    #[test]
    fn calibration_finds_each_channels_centre_pulse() {
        use crate::hw::calibrate::{Ended, Joint, Options, Session};
        let truth = Robot::load_toml(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/robots/freenove.toml"
        )))
        .unwrap();
        let s = &truth.servo;
        let us_per_deg = f64::from(s.ticks) / s.range_deg;
        let centre = |off: f64| (f64::from(s.center_tick) + off * us_per_deg).round() as i64;
        let mut joints: Vec<Joint> = s
            .map
            .iter()
            .enumerate()
            .map(|(k, m)| Joint {
                id: m.id,
                leg: usize::from(m.leg),
                joint: m.joint.index(),
                sign: m.sign,
                offset_deg: m.offset_deg + [20.0, -20.0, 13.5, -7.25, 3.0, -16.0][k % 6],
            })
            .collect();
        joints.sort_by_key(|j| (j.leg, j.joint));
        let (tx, rx) = std::sync::mpsc::channel();
        for j in &joints {
            let truth = s.map.iter().find(|m| m.id == j.id).unwrap();
            let (mut at, want) = (centre(j.offset_deg), centre(truth.offset_deg));
            while at != want {
                let step = (want - at).clamp(-100, 100);
                tx.send(format!("{step:+}")).unwrap();
                at += step;
            }
            tx.send(String::new()).unwrap();
            tx.send(if truth.sign > 0 { "+8" } else { "-8" }.to_string())
                .unwrap();
            tx.send(String::new()).unwrap();
        }
        drop(tx);
        let bus = FakeI2c::new();
        let mut l = link(bus.clone(), &truth);
        l.open_for_calibration().unwrap();
        let (mut out, stop) = (Vec::new(), AtomicBool::new(false));
        let mut session = Session {
            joints: &mut l,
            lines: rx,
            out: &mut out,
            stop: &stop,
            opts: Options {
                torque_on: true,
                limits: false,
                ticks_per_deg: us_per_deg,
                center: s.center_tick as u16,
                poll: Duration::from_millis(1),
            },
        };
        let (measured, how) = session.run(&joints).unwrap();
        assert_eq!((how, measured.len()), (Ended::Done, 18));
        let r = bus.record();
        for m in &measured {
            let t = s.map.iter().find(|e| e.id == m.id).unwrap();
            assert_eq!(m.sign, t.sign, "channel {}", m.id);
            let off_us = (m.offset_deg - t.offset_deg).abs() * us_per_deg;
            assert!(off_us <= 5.0, "channel {}: {off_us} µs off", m.id);
            let address = [0x41, 0x40][usize::from(m.id) / 16];
            let want = l.off_count(centre(t.offset_deg) as u16);
            assert_eq!(r.channel(address, m.id % 16), (0, want), "channel {}", m.id);
        }
    }
}
