//! A request and its status on each family's wire: Protocol 1.0 and
//! Feetech put one-byte addresses and lengths where Protocol 2.0 puts
//! two-byte ones, and say errors by other bits or numbers.

use super::super::family::Wire;
use super::super::protocol::{self, error_bit, instr};
use super::super::protocol2;

/// A request, whatever its wire: Protocol 1.0 and Feetech put one-byte
/// addresses and lengths where Protocol 2.0 puts two-byte ones.
pub(super) enum Request<'a> {
    Ping,
    Read {
        addr: usize,
        len: usize,
    },
    Write {
        addr: usize,
        data: &'a [u8],
    },
    RegWrite {
        addr: usize,
        data: &'a [u8],
    },
    Action,
    Reset,
    Reboot,
    SyncWrite {
        addr: usize,
        len: usize,
        rest: &'a [u8],
    },
    SyncRead {
        addr: usize,
        len: usize,
        ids: &'a [u8],
    },
    Bad,
}

impl<'a> Request<'a> {
    pub(super) fn decode(wire: Wire, p: &'a protocol::Packet) -> Request<'a> {
        let v2 = wire == Wire::Dxl2;
        let w = if v2 { 2 } else { 1 };
        let num = |b: &[u8]| -> usize {
            if v2 {
                usize::from(u16::from_le_bytes([b[0], b[1]]))
            } else {
                usize::from(b[0])
            }
        };
        let prm = p.params.as_slice();
        match p.code {
            instr::PING => Request::Ping,
            instr::READ if prm.len() == 2 * w => Request::Read {
                addr: num(prm),
                len: num(&prm[w..]),
            },
            instr::WRITE if prm.len() > w => Request::Write {
                addr: num(prm),
                data: &prm[w..],
            },
            instr::REG_WRITE if prm.len() > w => Request::RegWrite {
                addr: num(prm),
                data: &prm[w..],
            },
            instr::ACTION => Request::Action,
            instr::RESET => Request::Reset,
            protocol2::instr::REBOOT if v2 => Request::Reboot,
            instr::SYNC_WRITE if prm.len() >= 2 * w => Request::SyncWrite {
                addr: num(prm),
                len: num(&prm[w..]),
                rest: &prm[2 * w..],
            },
            protocol2::instr::SYNC_READ if v2 && prm.len() >= 4 => Request::SyncRead {
                addr: num(prm),
                len: num(&prm[2..]),
                ids: &prm[4..],
            },
            _ => Request::Bad,
        }
    }
}

/// The error a status carries, by what went wrong: Protocol 1.0's bits,
/// Protocol 2.0's numbers. `None`: the servo does not answer (Feetech's
/// servos stay silent where ROBOTIS's report).
pub(super) fn error_code(wire: Wire, what: u8) -> Option<u8> {
    match (wire, what) {
        (Wire::Dxl2, error_bit::CHECKSUM) => Some(3),
        (Wire::Dxl2, error_bit::RANGE) | (Wire::Dxl2, error_bit::ANGLE_LIMIT) => Some(4),
        (Wire::Dxl2, error_bit::INSTRUCTION) => Some(2),
        (Wire::Feetech { .. }, error_bit::CHECKSUM | error_bit::INSTRUCTION) => None,
        (Wire::Feetech { .. }, error_bit::ANGLE_LIMIT | error_bit::RANGE) => Some(0),
        _ => Some(what),
    }
}

/// A status packet on `wire`.
pub(super) fn status_packet(wire: Wire, id: u8, err: u8, data: &[u8]) -> Vec<u8> {
    match wire {
        Wire::Dxl2 => protocol2::status(id, err, data),
        _ => protocol::packet(id, err, data),
    }
}
