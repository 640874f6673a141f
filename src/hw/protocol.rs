//! Dynamixel Protocol 1.0 framing: `FF FF ID LEN INSTR|ERR PARAMS… CHECKSUM`,
//! LEN = parameters + 2, CHECKSUM = !(ID + LEN + INSTR + Σ params). The
//! client side talks through rustypot; this codec is the emulator's (the
//! servo side) and the reference the tests check both against.

/// Broadcast id: every servo executes, none answers.
pub const BROADCAST: u8 = 0xFE;

/// Instruction codes.
pub mod instr {
    pub const PING: u8 = 0x01;
    pub const READ: u8 = 0x02;
    pub const WRITE: u8 = 0x03;
    pub const REG_WRITE: u8 = 0x04;
    pub const ACTION: u8 = 0x05;
    pub const RESET: u8 = 0x06;
    pub const SYNC_WRITE: u8 = 0x83;

    /// The instruction's name, for statistics and messages.
    pub fn name(code: u8) -> &'static str {
        match code {
            PING => "PING",
            READ => "READ_DATA",
            WRITE => "WRITE_DATA",
            REG_WRITE => "REG_WRITE",
            ACTION => "ACTION",
            RESET => "RESET",
            SYNC_WRITE => "SYNC_WRITE",
            _ => "UNKNOWN",
        }
    }
}

/// The AX-12's control table (e-manual, "Control Table"): the addresses the
/// link writes and reads and the emulator serves, named once for both.
pub mod reg {
    /// EEPROM: model number (2 bytes; 12 is an AX-12, 18 an AX-18A).
    pub const MODEL_NUMBER: u8 = 0;
    pub const FIRMWARE: u8 = 2;
    pub const ID: u8 = 3;
    pub const BAUD_RATE: u8 = 4;
    /// Return delay, in 2 µs units.
    pub const RETURN_DELAY: u8 = 5;
    /// CW then CCW angle limit, 2 bytes each.
    pub const CW_ANGLE_LIMIT: u8 = 6;
    pub const CCW_ANGLE_LIMIT: u8 = 8;
    pub const TEMPERATURE_LIMIT: u8 = 11;
    pub const MIN_VOLTAGE: u8 = 12;
    pub const MAX_VOLTAGE: u8 = 13;
    pub const MAX_TORQUE: u8 = 14;
    /// 0 answers PING only, 1 PING and READ, 2 everything.
    pub const STATUS_RETURN_LEVEL: u8 = 16;
    /// RAM: torque on (1) or off (0).
    pub const TORQUE_ENABLE: u8 = 24;
    /// CW and CCW compliance margins, then CW and CCW slopes, a byte each.
    pub const CW_COMPLIANCE_MARGIN: u8 = 26;
    pub const CW_COMPLIANCE_SLOPE: u8 = 28;
    pub const GOAL_POSITION: u8 = 30;
    pub const MOVING_SPEED: u8 = 32;
    pub const TORQUE_LIMIT: u8 = 34;
    /// Present position, speed and load (2 bytes each), voltage (0.1 V) and
    /// temperature (°C): the 8 bytes a control period reads.
    pub const PRESENT_POSITION: u8 = 36;
    pub const PRESENT_LOAD: u8 = 40;
    pub const PRESENT_VOLTAGE: u8 = 42;
    pub const PRESENT_TEMPERATURE: u8 = 43;
    pub const MOVING: u8 = 46;
    pub const PUNCH: u8 = 48;
    /// The table's length: addresses 0 to 49.
    pub const TABLE_LEN: u8 = 50;
}

/// The control table of gaitscript's virtual IMU, a device on the servo bus
/// with its own id (as ROBOTIS's OpenCR and CM boards put theirs), which
/// `gait emulate --world` serves and `--imu bus[:ID]` reads. It answers
/// PING and READ like a servo; everything else gets the instruction error.
pub mod imu_reg {
    /// Model number (2 bytes): [`MODEL`].
    pub const MODEL_NUMBER: u8 = 0;
    pub const FIRMWARE: u8 = 2;
    pub const ID: u8 = 3;
    /// Roll then pitch of the trunk (2 bytes each, signed, 0.01° units):
    /// the sensor's filtered estimate, the 4 bytes a control period reads.
    pub const ROLL: u8 = 36;
    pub const PITCH: u8 = 38;
    /// Roll, pitch and yaw rates (2 bytes each, signed, 0.1 °/s units).
    pub const RATES: u8 = 40;
    pub const TABLE_LEN: u8 = 46;
    /// The model number it answers with (no ROBOTIS model has it).
    pub const MODEL: u16 = 0x4A55;
    /// The id it answers at unless told otherwise (OpenCR's).
    pub const DEFAULT_ID: u8 = 200;
}

/// Status error bits (AX-12 e-manual, "Status Packet").
pub mod error_bit {
    pub const INPUT_VOLTAGE: u8 = 1 << 0;
    pub const ANGLE_LIMIT: u8 = 1 << 1;
    pub const OVERHEATING: u8 = 1 << 2;
    pub const RANGE: u8 = 1 << 3;
    pub const CHECKSUM: u8 = 1 << 4;
    pub const OVERLOAD: u8 = 1 << 5;
    pub const INSTRUCTION: u8 = 1 << 6;

    /// The names of the bits set in `e`.
    pub fn names(e: u8) -> Vec<&'static str> {
        let all = [
            (INPUT_VOLTAGE, "input voltage"),
            (ANGLE_LIMIT, "angle limit"),
            (OVERHEATING, "overheating"),
            (RANGE, "range"),
            (CHECKSUM, "checksum"),
            (OVERLOAD, "overload"),
            (INSTRUCTION, "instruction"),
        ];
        all.iter()
            .filter(|(b, _)| e & b != 0)
            .map(|(_, n)| *n)
            .collect()
    }
}

/// `!(sum of bytes) & 0xFF` over ID, LEN, INSTR/ERR and parameters.
pub fn checksum(body: &[u8]) -> u8 {
    !body.iter().fold(0u8, |a, &b| a.wrapping_add(b))
}

/// A whole packet: header, id, length, `code` (instruction or error), parameters, checksum.
pub fn packet(id: u8, code: u8, params: &[u8]) -> Vec<u8> {
    let mut p = Vec::with_capacity(params.len() + 6);
    p.extend_from_slice(&[0xFF, 0xFF, id, (params.len() + 2) as u8, code]);
    p.extend_from_slice(params);
    p.push(checksum(&p[2..]));
    p
}

/// A SYNC_WRITE of `len` bytes at `addr` for each `(id, data)`.
pub fn sync_write(addr: u8, len: u8, items: &[(u8, &[u8])]) -> Vec<u8> {
    let mut params = vec![addr, len];
    for (id, data) in items {
        params.push(*id);
        params.extend_from_slice(data);
    }
    packet(BROADCAST, instr::SYNC_WRITE, &params)
}

/// One packet read from a byte stream.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Packet {
    pub id: u8,
    /// Instruction (from a client) or error byte (from a servo).
    pub code: u8,
    pub params: Vec<u8>,
}

/// What the parser found at the front of a buffer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Parsed {
    /// A packet, and how many bytes it took.
    Packet(Packet, usize),
    /// A well-framed packet whose checksum is wrong, and its length.
    BadChecksum(u8, usize),
    /// Not enough bytes yet.
    Incomplete,
    /// Bytes to skip before the next possible header.
    Garbage(usize),
}

/// Parses the packet at the start of `buf`.
pub fn parse(buf: &[u8]) -> Parsed {
    let Some(start) = buf.windows(2).position(|w| w == [0xFF, 0xFF]) else {
        // Keep a trailing 0xFF: it may start the next header. Never skip 0.
        let keep = usize::from(buf.last() == Some(&0xFF));
        return match buf.len() - keep {
            0 => Parsed::Incomplete,
            n => Parsed::Garbage(n),
        };
    };
    if start > 0 {
        return Parsed::Garbage(start);
    }
    // A third 0xFF is a header byte repeated, not an id.
    if buf.len() > 2 && buf[2] == 0xFF {
        return Parsed::Garbage(1);
    }
    if buf.len() < 4 {
        return Parsed::Incomplete;
    }
    let (id, len) = (buf[2], usize::from(buf[3]));
    if len < 2 {
        return Parsed::Garbage(2);
    }
    let total = 4 + len;
    if buf.len() < total {
        return Parsed::Incomplete;
    }
    if checksum(&buf[2..total - 1]) != buf[total - 1] {
        return Parsed::BadChecksum(id, total);
    }
    Parsed::Packet(
        Packet {
            id,
            code: buf[4],
            params: buf[5..total - 1].to_vec(),
        },
        total,
    )
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use rustypot::DynamixelProtocolHandler;
    use serialport::SerialPort;
    use std::io::{Read, Write};
    use std::time::Duration;

    pub(in crate::hw) fn hex(s: &str) -> Vec<u8> {
        s.split_whitespace()
            .map(|b| u8::from_str_radix(b, 16).unwrap())
            .collect()
    }

    /// A pseudo-terminal pair: rustypot writes on one end, the test reads
    /// the bytes it put on the wire from the other.
    pub(in crate::hw) fn wire() -> (serialport::TTYPort, serialport::TTYPort) {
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
            .read_with_error(&mut slave, 1, reg::PRESENT_TEMPERATURE, 1)
            .unwrap();
        let (sent, _master) = servo.join().unwrap();
        assert_eq!(sent.to_vec(), hex("FF FF 01 04 02 2B 01 CC"));
        assert_eq!((data, status.is_ok()), (vec![0x20], true));
    }

    // The byte strings below are the examples of the ROBOTIS Protocol 1.0
    // e-manual (instruction and status packets of its PING, READ, WRITE,
    // RESET and SYNC_WRITE sections).

    #[test]
    fn ping_and_its_status() {
        assert_eq!(packet(1, instr::PING, &[]), hex("FF FF 01 02 01 FB"));
        assert_eq!(packet(1, 0, &[]), hex("FF FF 01 02 00 FC"));
    }

    #[test]
    fn read_the_temperature_and_its_status() {
        assert_eq!(
            packet(1, instr::READ, &[0x2B, 0x01]),
            hex("FF FF 01 04 02 2B 01 CC")
        );
        assert_eq!(packet(1, 0, &[0x20]), hex("FF FF 01 03 00 20 DB"));
    }

    #[test]
    fn write_an_id_by_broadcast() {
        assert_eq!(
            packet(BROADCAST, instr::WRITE, &[0x03, 0x01]),
            hex("FF FF FE 04 03 03 01 F6")
        );
    }

    #[test]
    fn reset() {
        assert_eq!(packet(0, instr::RESET, &[]), hex("FF FF 00 02 06 F7"));
    }

    #[test]
    fn sync_write_goal_positions_and_speeds_of_four_servos() {
        let items: [(u8, &[u8]); 4] = [
            (0, &[0x10, 0x00, 0x50, 0x01]),
            (1, &[0x20, 0x02, 0x60, 0x03]),
            (2, &[0x30, 0x00, 0x70, 0x01]),
            (3, &[0x20, 0x02, 0x80, 0x03]),
        ];
        assert_eq!(
            sync_write(0x1E, 4, &items),
            hex("FF FF FE 18 83 1E 04 00 10 00 50 01 01 20 02 60 03 02 30 00 70 01 03 20 02 80 03 12")
        );
    }

    #[test]
    fn parser_reads_frames_and_rejects_bad_checksums() {
        let mut bytes = hex("00 FF FF 01 04 02 2B 01 CC");
        assert_eq!(parse(&bytes), Parsed::Garbage(1));
        bytes.remove(0);
        assert_eq!(
            parse(&bytes),
            Parsed::Packet(
                Packet {
                    id: 1,
                    code: instr::READ,
                    params: vec![0x2B, 0x01]
                },
                8
            )
        );
        assert_eq!(parse(&bytes[..5]), Parsed::Incomplete);
        bytes[7] ^= 1;
        assert_eq!(parse(&bytes), Parsed::BadChecksum(1, 8));
        assert_eq!(error_bit::names(0x24), vec!["overheating", "overload"]);
        // Regression: an empty buffer or a lone 0xFF once made the caller
        // loop forever skipping nothing.
        assert_eq!(parse(&[]), Parsed::Incomplete);
        assert_eq!(parse(&[0xFF]), Parsed::Incomplete);
        assert_eq!(parse(&[7, 0xFF]), Parsed::Garbage(1));
    }
}
