//! A recording I2C bus for tests: it implements embedded-hal's
//! [`I2c`], answers at every address, and keeps
//! each write (with the time on a given clock) and the registers a PCA9685
//! at that address would hold after it: a write's first byte is the
//! register pointer, and the bytes after it go to the registers from there
//! on when MODE1's auto-increment bit is set, or all to that one register
//! when it is not (as the chip does). Told to, it fails every write from its
//! Nth on, as a board that stops answering. Clones share one record.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use embedded_hal::i2c::{ErrorKind, ErrorType, I2c, NoAcknowledgeSource, Operation};

use super::clock::Clock;

/// One write as the bus carried it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Write {
    /// The clock's time at the write (zero without a clock).
    pub t: Duration,
    pub address: u8,
    pub bytes: Vec<u8>,
}

/// One PCA9685 channel's history: how often its four LED registers were
/// written whole (its OFF_H last), the OFF counts a pulse ended at (the
/// shortest and the longest), and how many of the writes turned it full off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ChannelLog {
    pub writes: u64,
    pub min_off: Option<u16>,
    pub max_off: Option<u16>,
    pub full_off: u64,
}

/// What the bus has seen.
#[derive(Debug, Default)]
pub struct Record {
    pub writes: Vec<Write>,
    /// Each address's 256 registers.
    pub registers: BTreeMap<u8, [u8; 256]>,
    /// Per address and channel.
    pub channels: BTreeMap<(u8, u8), ChannelLog>,
    /// Writes from this one (counted from 0) on fail.
    fail_from: Option<usize>,
}

/// MODE1's auto-increment bit, and the first and last LED registers.
const MODE1: u8 = 0x00;
const AI: u8 = 0x20;
const LED0_ON_L: u8 = 0x06;
const LED15_OFF_H: u8 = 0x45;

impl Record {
    /// Register `r` at `address` (0 if never written).
    pub fn register(&self, address: u8, r: u8) -> u8 {
        self.registers
            .get(&address)
            .map_or(0, |regs| regs[usize::from(r)])
    }

    /// Channel `c`'s four LED registers at `address`: ON and OFF, each with
    /// its full-on or full-off bit (bit 12).
    pub fn channel(&self, address: u8, c: u8) -> (u16, u16) {
        let at = LED0_ON_L + 4 * c;
        let word =
            |r: u8| u16::from_le_bytes([self.register(address, r), self.register(address, r + 1)]);
        (word(at), word(at + 2))
    }

    fn write(&mut self, t: Duration, address: u8, bytes: &[u8]) {
        self.writes.push(Write {
            t,
            address,
            bytes: bytes.to_vec(),
        });
        let Some((&first, data)) = bytes.split_first() else {
            return;
        };
        let regs = self.registers.entry(address).or_insert([0; 256]);
        let mut at = first;
        for &b in data {
            regs[usize::from(at)] = b;
            if (LED0_ON_L..=LED15_OFF_H).contains(&at) && (at - LED0_ON_L) % 4 == 3 {
                let c = (at - LED0_ON_L) / 4;
                let off_l = regs[usize::from(at - 1)];
                let log = self.channels.entry((address, c)).or_default();
                log.writes += 1;
                if b & 0x10 != 0 {
                    log.full_off += 1;
                } else {
                    let off = u16::from_le_bytes([off_l, b & 0x0F]);
                    log.min_off = Some(log.min_off.map_or(off, |m| m.min(off)));
                    log.max_off = Some(log.max_off.map_or(off, |m| m.max(off)));
                }
            }
            if regs[usize::from(MODE1)] & AI != 0 {
                at = at.wrapping_add(1);
            }
        }
    }
}

/// The bus: a handle on a shared [`Record`].
#[derive(Clone, Default)]
pub struct FakeI2c {
    record: Arc<Mutex<Record>>,
    clock: Option<Arc<dyn Clock>>,
}

impl FakeI2c {
    pub fn new() -> FakeI2c {
        FakeI2c::default()
    }

    /// Stamps every write with `clock`'s time.
    pub fn with_clock(mut self, clock: Arc<dyn Clock>) -> FakeI2c {
        self.clock = Some(clock);
        self
    }

    /// Fails every write from the `n`th (counted from 0) on.
    pub fn failing_from(self, n: usize) -> FakeI2c {
        self.record().fail_from = Some(n);
        self
    }

    /// What the bus has seen so far.
    pub fn record(&self) -> MutexGuard<'_, Record> {
        self.record.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// A write the fake refused: no board acknowledged it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Nack {
    /// Which write it was, counted from 0.
    pub write: usize,
}

impl std::fmt::Display for Nack {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "no acknowledge (the test's device fails write {} on)",
            self.write
        )
    }
}

impl embedded_hal::i2c::Error for Nack {
    fn kind(&self) -> ErrorKind {
        ErrorKind::NoAcknowledge(NoAcknowledgeSource::Address)
    }
}

impl ErrorType for FakeI2c {
    type Error = Nack;
}

impl I2c for FakeI2c {
    fn transaction(&mut self, address: u8, ops: &mut [Operation<'_>]) -> Result<(), Nack> {
        let t = self.clock.as_ref().map_or(Duration::ZERO, |c| c.now());
        let mut r = self.record();
        let mut pointer = 0u8;
        for op in ops {
            match op {
                Operation::Write(bytes) => {
                    let n = r.writes.len();
                    if r.fail_from.is_some_and(|from| n >= from) {
                        return Err(Nack { write: n });
                    }
                    if let Some(&p) = bytes.first() {
                        pointer = p;
                    }
                    r.write(t, address, bytes);
                }
                Operation::Read(out) => {
                    for b in out.iter_mut() {
                        *b = r.register(address, pointer);
                        pointer = pointer.wrapping_add(1);
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without MODE1's auto-increment a write's bytes all land in its first
    /// register; with it they fill the registers from there, and a channel's
    /// OFF_H completes its write. From the 4th write on, every write fails.
    #[test]
    fn writes_follow_the_auto_increment_bit_and_fail_when_told() {
        let mut bus = FakeI2c::new().failing_from(3);
        bus.write(0x40, &[0x06, 1, 2, 3, 4]).unwrap();
        assert_eq!(bus.record().channel(0x40, 0), (4, 0), "all in LED0_ON_L");
        bus.write(0x40, &[MODE1, AI]).unwrap();
        bus.write(0x40, &[0x0A, 0, 0, 0x33, 0x01]).unwrap();
        assert_eq!(bus.record().channel(0x40, 1), (0, 0x133));
        let log = bus.record().channels[&(0x40, 1)];
        assert_eq!((log.writes, log.min_off, log.full_off), (1, Some(0x133), 0));
        assert_eq!(
            bus.write(0x41, &[0x06, 0, 0, 0, 0x10]),
            Err(Nack { write: 3 })
        );
        assert_eq!(bus.record().writes.len(), 3);
    }
}
