//! The bus emulator in process: a serial port whose other end is an
//! [`Emulator`] called directly, on a [`ManualClock`] the link shares, so
//! robot mode's start-up, pacing, timeouts and faults run in a test as on a
//! bus, without a pseudo-terminal and without waiting in real time.
//!
//! A status packet is ready at the time the emulator handled its request
//! (no earlier than the end of its previous reply: a servo answers one at a
//! time) plus the reply's delay. A read waits for it up to the port's
//! timeout, moving the clock on; a reply later than that is a timeout, and
//! it stays on the wire for the client's flush, as on a real bus.

use std::collections::VecDeque;
use std::io;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use super::clock::{Clock, ManualClock};
use super::emulator::{Emulator, Fault, Stats};
use super::robot::{BusSettings, OnFault, RobotLink};
use crate::robot::Robot;

/// An emulated bus and its clock, for tests: [`LocalBus::link`] talks to it.
pub struct LocalBus {
    emulator: Arc<Mutex<Emulator>>,
    clock: Arc<ManualClock>,
}

/// The control period [`LocalBus::link`] paces to: the language's default.
pub const PERIOD_S: f64 = 0.01;

impl LocalBus {
    /// The robot file's servos (their ids and no-load speed), with `faults`.
    pub fn new(robot: &Robot, faults: Vec<Fault>) -> LocalBus {
        let ids = robot.servo.map.iter().map(|m| m.id);
        let emulator = Emulator::new(robot.servo.family(), ids, faults)
            .with_top_speed(robot.servo.no_load_speed_rpm);
        LocalBus {
            emulator: Arc::new(Mutex::new(emulator)),
            clock: Arc::new(ManualClock::new()),
        }
    }

    /// The robot file's servos moved by `physics`, its IMU at `imu_id`.
    pub fn with_physics(
        robot: &Robot,
        physics: Box<dyn super::emulator::Physics>,
        imu_id: u8,
    ) -> LocalBus {
        let ids = robot.servo.map.iter().map(|m| m.id);
        let emulator =
            Emulator::new(robot.servo.family(), ids, Vec::new()).with_physics(physics, imu_id);
        LocalBus {
            emulator: Arc::new(Mutex::new(emulator)),
            clock: Arc::new(ManualClock::new()),
        }
    }

    pub fn clock(&self) -> Arc<ManualClock> {
        Arc::clone(&self.clock)
    }

    /// The time on the shared clock.
    pub fn now(&self) -> Duration {
        self.clock.now()
    }

    /// A port onto the bus, whose reads give up after `timeout`.
    pub fn port(&self, timeout: Duration) -> LocalPort {
        LocalPort {
            emulator: Arc::clone(&self.emulator),
            clock: Arc::clone(&self.clock) as Arc<dyn Clock>,
            pending: Vec::new(),
            replies: VecDeque::new(),
            busy_until: Duration::ZERO,
            timeout,
        }
    }

    /// Robot mode's link on this bus: the robot file's baud rate, `timeout`
    /// a try, the servos holding on a fault, [`PERIOD_S`] a period.
    pub fn link(&self, robot: &Robot, timeout: Duration) -> RobotLink {
        let bus = BusSettings {
            timeout,
            ..BusSettings::for_robot(robot)
        };
        let port = Box::new(self.port(timeout));
        RobotLink::on_port(
            port,
            bus,
            robot,
            OnFault::Hold,
            PERIOD_S,
            self.clock.clone(),
        )
    }

    /// What `gait emulate --stats` would write now.
    pub fn stats(&self) -> Stats {
        lock(&self.emulator).final_stats().clone()
    }
}

fn lock(e: &Mutex<Emulator>) -> MutexGuard<'_, Emulator> {
    e.lock().unwrap_or_else(|p| p.into_inner())
}

/// The client's end of a [`LocalBus`].
pub struct LocalPort {
    emulator: Arc<Mutex<Emulator>>,
    clock: Arc<dyn Clock>,
    /// Bytes written that do not make a whole packet yet.
    pending: Vec<u8>,
    /// Replies on the wire: when each is ready, and its bytes not yet read.
    replies: VecDeque<(Duration, Vec<u8>)>,
    /// When the emulator finishes its last reply.
    busy_until: Duration,
    timeout: Duration,
}

impl LocalPort {
    fn gone(&self) -> bool {
        lock(&self.emulator).gone(self.clock.now())
    }
}

impl io::Write for LocalPort {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        // As on a pseudo-terminal whose master closed: the bytes go
        // nowhere, and the next read fails.
        if self.gone() {
            return Ok(buf.len());
        }
        let at = self.clock.now().max(self.busy_until);
        self.pending.extend_from_slice(buf);
        let mut out = Vec::new();
        let wait = lock(&self.emulator).handle(at, &mut self.pending, &mut out);
        if !out.is_empty() {
            self.busy_until = at + wait;
            self.replies.push_back((self.busy_until, out));
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl io::Read for LocalPort {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if self.gone() {
            // EIO, what a pseudo-terminal's slave reads once its master is gone.
            return Err(io::Error::from_raw_os_error(5));
        }
        let now = self.clock.now();
        let Some((ready, bytes)) = self.replies.front_mut() else {
            self.clock.sleep(self.timeout);
            return Err(io::ErrorKind::TimedOut.into());
        };
        if *ready > now + self.timeout {
            self.clock.sleep(self.timeout);
            return Err(io::ErrorKind::TimedOut.into());
        }
        self.clock.sleep(ready.saturating_sub(now));
        let n = buf.len().min(bytes.len());
        buf[..n].copy_from_slice(&bytes[..n]);
        bytes.drain(..n);
        if bytes.is_empty() {
            self.replies.pop_front();
        }
        Ok(n)
    }
}

fn unsupported<T>() -> serialport::Result<T> {
    Err(serialport::Error::new(
        serialport::ErrorKind::Unknown,
        "not supported by the in-process bus",
    ))
}

impl serialport::SerialPort for LocalPort {
    fn name(&self) -> Option<String> {
        Some("in-process emulator".into())
    }
    fn baud_rate(&self) -> serialport::Result<u32> {
        Ok(1_000_000)
    }
    fn data_bits(&self) -> serialport::Result<serialport::DataBits> {
        Ok(serialport::DataBits::Eight)
    }
    fn flow_control(&self) -> serialport::Result<serialport::FlowControl> {
        Ok(serialport::FlowControl::None)
    }
    fn parity(&self) -> serialport::Result<serialport::Parity> {
        Ok(serialport::Parity::None)
    }
    fn stop_bits(&self) -> serialport::Result<serialport::StopBits> {
        Ok(serialport::StopBits::One)
    }
    fn timeout(&self) -> Duration {
        self.timeout
    }
    fn set_baud_rate(&mut self, _: u32) -> serialport::Result<()> {
        Ok(())
    }
    fn set_data_bits(&mut self, _: serialport::DataBits) -> serialport::Result<()> {
        Ok(())
    }
    fn set_flow_control(&mut self, _: serialport::FlowControl) -> serialport::Result<()> {
        Ok(())
    }
    fn set_parity(&mut self, _: serialport::Parity) -> serialport::Result<()> {
        Ok(())
    }
    fn set_stop_bits(&mut self, _: serialport::StopBits) -> serialport::Result<()> {
        Ok(())
    }
    fn set_timeout(&mut self, timeout: Duration) -> serialport::Result<()> {
        self.timeout = timeout;
        Ok(())
    }
    fn write_request_to_send(&mut self, _: bool) -> serialport::Result<()> {
        Ok(())
    }
    fn write_data_terminal_ready(&mut self, _: bool) -> serialport::Result<()> {
        Ok(())
    }
    fn read_clear_to_send(&mut self) -> serialport::Result<bool> {
        Ok(true)
    }
    fn read_data_set_ready(&mut self) -> serialport::Result<bool> {
        Ok(true)
    }
    fn read_ring_indicator(&mut self) -> serialport::Result<bool> {
        Ok(false)
    }
    fn read_carrier_detect(&mut self) -> serialport::Result<bool> {
        Ok(true)
    }
    /// The bytes of the replies that are on the wire by now.
    fn bytes_to_read(&self) -> serialport::Result<u32> {
        let now = self.clock.now();
        let n: usize = self
            .replies
            .iter()
            .take_while(|(ready, _)| *ready <= now)
            .map(|(_, b)| b.len())
            .sum();
        Ok(n as u32)
    }
    fn bytes_to_write(&self) -> serialport::Result<u32> {
        Ok(0)
    }
    fn clear(&self, _: serialport::ClearBuffer) -> serialport::Result<()> {
        unsupported()
    }
    fn try_clone(&self) -> serialport::Result<Box<dyn serialport::SerialPort>> {
        unsupported()
    }
    fn set_break(&self) -> serialport::Result<()> {
        unsupported()
    }
    fn clear_break(&self) -> serialport::Result<()> {
        unsupported()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::protocol::{self, instr};
    use std::io::{Read, Write};

    /// A PING's status is ready after the emulated servo's return delay
    /// (500 µs, the factory's), and a read waits for it on the clock; with
    /// nothing to answer, a read times out and the clock moves by the timeout.
    #[test]
    fn a_read_waits_on_the_clock_for_the_reply_or_times_out() {
        let robot = Robot::default_hexapod();
        let bus = LocalBus::new(&robot, Vec::new());
        let mut port = bus.port(Duration::from_millis(30));
        port.write_all(&protocol::packet(1, instr::PING, &[]))
            .unwrap();
        let mut got = [0; 6];
        port.read_exact(&mut got).unwrap();
        assert_eq!(got.to_vec(), protocol::packet(1, 0, &[]));
        assert_eq!(bus.now(), Duration::from_micros(500));
        let e = port.read(&mut got).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::TimedOut);
        assert_eq!(bus.now(), Duration::from_micros(30_500));
    }
}
