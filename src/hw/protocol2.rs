//! Dynamixel Protocol 2.0 framing, the servo side (the emulator's):
//! `FF FF FD 00 ID LEN_L LEN_H INSTR PARAMS… CRC_L CRC_H`, where LEN counts
//! the parameters and three more bytes, and the CRC-16 is that of
//! everything before it (polynomial 0x8005, as the e-manual's
//! `update_crc`). The device stuffs an extra 0xFD after every `FF FF FD`
//! inside the instruction and parameters; LEN and the CRC cover the
//! stuffed bytes. A status is instruction 0x55, the error byte, then its
//! parameters.

use super::protocol::{Packet, Parsed};

const HEADER: [u8; 4] = [0xFF, 0xFF, 0xFD, 0x00];
/// The instruction of a status packet.
pub const STATUS: u8 = 0x55;

/// Instruction codes beyond Protocol 1.0's (which keeps the same numbers
/// for PING, READ, WRITE, REG_WRITE, ACTION and the factory reset).
pub mod instr {
    pub const REBOOT: u8 = 0x08;
    pub const SYNC_READ: u8 = 0x82;
    pub const SYNC_WRITE: u8 = 0x83;
}

/// The e-manual's CRC-16: polynomial 0x8005, no reflection, start 0.
pub fn crc16(bytes: &[u8]) -> u16 {
    bytes.iter().fold(0u16, |mut crc, &b| {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x8005
            } else {
                crc << 1
            };
        }
        crc
    })
}

/// `body` with an 0xFD inserted after every `FF FF FD`.
fn stuff(body: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(body.len() + 2);
    for &b in body {
        out.push(b);
        let n = out.len();
        if n >= 3 && out[n - 3..] == [0xFF, 0xFF, 0xFD] {
            out.push(0xFD);
        }
    }
    out
}

/// `body` with the stuffed 0xFDs taken out again.
fn unstuff(body: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(body.len());
    let mut i = 0;
    while i < body.len() {
        out.push(body[i]);
        let n = out.len();
        if n >= 3 && out[n - 3..] == [0xFF, 0xFF, 0xFD] && body.get(i + 1) == Some(&0xFD) {
            i += 1;
        }
        i += 1;
    }
    out
}

/// A whole packet: `code` (instruction) then `params`, stuffed and framed.
pub fn packet(id: u8, code: u8, params: &[u8]) -> Vec<u8> {
    let mut body = vec![code];
    body.extend_from_slice(params);
    let body = stuff(&body);
    let len = (body.len() + 2) as u16;
    let mut p = Vec::with_capacity(body.len() + 9);
    p.extend_from_slice(&HEADER);
    p.push(id);
    p.extend_from_slice(&len.to_le_bytes());
    p.extend_from_slice(&body);
    let crc = crc16(&p);
    p.extend_from_slice(&crc.to_le_bytes());
    p
}

/// A status packet: instruction 0x55, the error byte, then `params`.
pub fn status(id: u8, error: u8, params: &[u8]) -> Vec<u8> {
    let mut all = vec![error];
    all.extend_from_slice(params);
    packet(id, STATUS, &all)
}

/// Parses the packet at the start of `buf` (an instruction: its code and
/// its unstuffed parameters).
pub fn parse(buf: &[u8]) -> Parsed {
    let Some(start) = buf.windows(4).position(|w| w == HEADER) else {
        // Keep what may be the start of a header.
        let keep = (1..=3.min(buf.len()))
            .rev()
            .find(|&k| buf[buf.len() - k..] == HEADER[..k])
            .unwrap_or(0);
        return match buf.len() - keep {
            0 => Parsed::Incomplete,
            n => Parsed::Garbage(n),
        };
    };
    if start > 0 {
        return Parsed::Garbage(start);
    }
    if buf.len() < 7 {
        return Parsed::Incomplete;
    }
    let id = buf[4];
    let len = usize::from(u16::from_le_bytes([buf[5], buf[6]]));
    if len < 3 {
        return Parsed::Garbage(4);
    }
    let total = 7 + len;
    if buf.len() < total {
        return Parsed::Incomplete;
    }
    let crc = u16::from_le_bytes([buf[total - 2], buf[total - 1]]);
    if crc16(&buf[..total - 2]) != crc {
        return Parsed::BadChecksum(id, total);
    }
    let body = unstuff(&buf[7..total - 2]);
    Parsed::Packet(
        Packet {
            id,
            code: body[0],
            params: body[1..].to_vec(),
        },
        total,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::protocol::tests::{hex, wire};
    use rustypot::DynamixelProtocolHandler;
    use std::io::{Read, Write};

    // The byte strings are the Protocol 2.0 e-manual's examples.

    #[test]
    fn ping_read_write_and_sync_write_are_the_manuals() {
        assert_eq!(packet(1, 0x01, &[]), hex("FF FF FD 00 01 03 00 01 19 4E"));
        assert_eq!(
            status(1, 0, &[0x06, 0x04, 0x26]),
            hex("FF FF FD 00 01 07 00 55 00 06 04 26 65 5D")
        );
        // Read the present position (132, 4 bytes) of id 1.
        assert_eq!(
            packet(1, 0x02, &[0x84, 0x00, 0x04, 0x00]),
            hex("FF FF FD 00 01 07 00 02 84 00 04 00 1D 15")
        );
        // Write 512 to the goal position (116) of id 1.
        assert_eq!(
            packet(1, 0x03, &[0x74, 0x00, 0x00, 0x02, 0x00, 0x00]),
            hex("FF FF FD 00 01 09 00 03 74 00 00 02 00 00 CA 89")
        );
        // Sync write of goal positions 150 and 170 to ids 1 and 2.
        assert_eq!(
            packet(
                0xFE,
                instr::SYNC_WRITE,
                &hex("74 00 04 00 01 96 00 00 00 02 AA 00 00 00")
            ),
            hex("FF FF FD 00 FE 11 00 83 74 00 04 00 01 96 00 00 00 02 AA 00 00 00 82 87")
        );
    }

    #[test]
    fn stuffing_round_trips_and_the_parser_checks_the_crc() {
        let params = [0xFF, 0xFF, 0xFD, 0x01];
        let p = packet(3, 0x03, &params);
        // One 0xFD stuffed in: LEN counts it.
        assert_eq!(u16::from_le_bytes([p[5], p[6]]), 3 + 4 + 1);
        let Parsed::Packet(got, n) = parse(&p) else {
            panic!("{:?}", parse(&p))
        };
        assert_eq!(
            (got.id, got.code, got.params.as_slice(), n),
            (3, 3, &params[..], p.len())
        );
        let mut bad = p.clone();
        bad[8] ^= 1;
        assert_eq!(parse(&bad), Parsed::BadChecksum(3, p.len()));
        assert_eq!(parse(&p[..6]), Parsed::Incomplete);
        let mut noisy = vec![0x00, 0xFF];
        noisy.extend_from_slice(&p);
        assert_eq!(parse(&noisy), Parsed::Garbage(2));
        assert_eq!(parse(&[0x12, 0xFF, 0xFF]), Parsed::Garbage(1));
        assert_eq!(parse(&[]), Parsed::Incomplete);
    }

    /// rustypot's Protocol 2.0 client, as the link calls it, reads what this
    /// codec's status says and writes what it parses.
    #[test]
    fn rustypot_v2_reads_and_writes_through_this_codec() {
        let (mut master, mut slave) = wire();
        let servo = std::thread::spawn(move || {
            let mut got = [0; 14];
            master.read_exact(&mut got).unwrap();
            master
                .write_all(&status(1, 0, &[0x00, 0x08, 0, 0]))
                .unwrap();
            (got, master)
        });
        let (data, st) = DynamixelProtocolHandler::v2()
            .read_with_error(&mut slave, 1, 132, 4)
            .unwrap();
        let (sent, _master) = servo.join().unwrap();
        assert_eq!(
            sent.to_vec(),
            hex("FF FF FD 00 01 07 00 02 84 00 04 00 1D 15")
        );
        assert_eq!((data, st.is_ok()), (vec![0x00, 0x08, 0, 0], true));
    }
}
