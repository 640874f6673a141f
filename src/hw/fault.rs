//! What goes wrong on the servo bus, and the words for it.

use std::fmt;

/// A servo as the messages name it: `servo 5 (leg 2 femur)`, or `servo 5`
/// when the robot file's map does not have it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServoName {
    pub id: u8,
    /// Leg (from 1) and joint name.
    pub joint: Option<(usize, &'static str)>,
}

impl fmt::Display for ServoName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.joint {
            Some((leg, joint)) => write!(f, "servo {} (leg {leg} {joint})", self.id),
            None => write!(f, "servo {}", self.id),
        }
    }
}

/// A fault of robot mode: the bus, a servo, or the walk's targets. Every
/// one stops new motion; `Display` is the message the user reads.
#[derive(Debug, Clone, PartialEq)]
pub enum BusFault {
    /// The serial port could not be opened.
    Open {
        path: String,
        error: String,
    },
    /// No status packet within the timeout.
    Timeout(ServoName),
    Checksum(ServoName),
    /// A status with the wrong number of data bytes.
    Malformed {
        servo: ServoName,
        got: usize,
        asked: u8,
    },
    /// Another protocol error, in the client library's words.
    Protocol {
        servo: ServoName,
        detail: String,
    },
    /// The port failed: unplugged, or the emulator stopped.
    Gone(String),
    /// The servo's status has error bits set.
    ErrorBits {
        servo: ServoName,
        names: Vec<&'static str>,
    },
    /// A read that failed every try; the last try's fault.
    Retried {
        last: Box<BusFault>,
        tries: u32,
    },
    /// The SYNC_WRITE of a period's goals failed.
    Write(Box<BusFault>),
    TorqueOff(String),
    /// A servo read too far from its goal, degrees.
    Following {
        servo: ServoName,
        deg: f64,
        limit_deg: f64,
    },
    /// Too many checksum errors in the last 100 periods.
    ChecksumRate {
        count: usize,
        limit: u32,
        last: ServoName,
    },
    /// Ctrl-C or SIGTERM; during start-up, before this servo's turn.
    Interrupted {
        before: Option<ServoName>,
    },
    /// A servo of another model than the family's (`family`: their names
    /// and numbers, for the message).
    WrongModel {
        servo: ServoName,
        model: u16,
        family: String,
    },
    /// At start-up, the first servo does not answer at all: likely the
    /// wrong family, baud rate or wiring (`family`, `baud`: the file's).
    NothingAnswers {
        last: Box<BusFault>,
        family: String,
        baud: u32,
    },
    /// At start-up, a servo too far outside its joint's limits, degrees.
    OutsideLimits {
        servo: ServoName,
        at_deg: f64,
        outside_deg: f64,
        limits_deg: (f64, f64),
    },
    /// The engine asked for a target that is not a number.
    BadTarget {
        servo: ServoName,
        value: f64,
    },
    /// An I2C write to a PCA9685 board failed: the board's address, what
    /// the write carried (its channels and their servos, or a register), and
    /// the device's error.
    I2c {
        address: u8,
        what: String,
        error: String,
    },
}

impl fmt::Display for BusFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BusFault::Open { path, error } => {
                write!(f, "cannot open the servo bus {path}: {error}")
            }
            BusFault::Timeout(s) => write!(f, "{s} does not answer (timeout)"),
            BusFault::Checksum(s) => write!(f, "{s} answers with bad checksums"),
            BusFault::Malformed { servo, got, asked } => write!(
                f,
                "{servo} answers {got} bytes to a read of {asked} (a malformed status)"
            ),
            BusFault::Protocol { servo, detail } => write!(f, "{servo}: {detail}"),
            BusFault::Gone(why) => write!(f, "the servo bus is gone ({why})"),
            BusFault::ErrorBits { servo, names } => {
                write!(f, "{servo} reports an error: {}", names.join(", "))
            }
            BusFault::Retried { last, tries } => write!(f, "{last}, {tries} tries"),
            BusFault::Write(e) => write!(f, "cannot write to the servo bus: {e}"),
            BusFault::TorqueOff(e) => write!(f, "cannot turn the torque off: {e}"),
            BusFault::Following {
                servo,
                deg,
                limit_deg,
            } => write!(
                f,
                "{servo} is {deg:.1}° from its goal (limit {limit_deg}°, \
                 servo.max_following_error_deg): blocked, or too weak for its load"
            ),
            BusFault::ChecksumRate { count, limit, last } => write!(
                f,
                "{count} checksum errors in the last 100 periods (limit {limit}), last from {last}"
            ),
            BusFault::Interrupted { before: None } => f.write_str("interrupted (Ctrl-C or SIGTERM)"),
            BusFault::Interrupted { before: Some(s) } => write!(
                f,
                "interrupted (Ctrl-C or SIGTERM) during start-up, before {s}; no torque was turned on"
            ),
            BusFault::WrongModel {
                servo,
                model,
                family,
            } => write!(
                f,
                "{servo} is model {model}, not an {family}: is servo.family right?"
            ),
            BusFault::NothingAnswers { last, family, baud } => write!(
                f,
                "{last}, and it is the first servo asked: check the robot file's servo.family \
                 ({family}), the baud rate ({baud}: servo.baud or --baud), the power and the wiring"
            ),
            BusFault::OutsideLimits {
                servo,
                at_deg,
                outside_deg,
                limits_deg: (a, b),
            } => write!(
                f,
                "{servo} is at {at_deg:.1}°, {outside_deg:.1}° outside its joint's limits \
                 ({a:.1} to {b:.1}°): move the leg inside them by hand (no torque was turned on)"
            ),
            BusFault::BadTarget { servo, value } => write!(
                f,
                "the engine's target for {servo} is {value}; nothing was sent"
            ),
            BusFault::I2c {
                address,
                what,
                error,
            } => write!(
                f,
                "I2C write to the PCA9685 at 0x{address:02X} failed ({what}): {error}"
            ),
        }
    }
}

impl std::error::Error for BusFault {}

/// A bus fault as the engine carries it: Ctrl-C is an interruption, the
/// rest the bus's.
impl From<BusFault> for crate::run::Fault {
    fn from(e: BusFault) -> crate::run::Fault {
        match e {
            BusFault::Interrupted { .. } => crate::run::Fault::Interrupted(e.to_string()),
            _ => crate::run::Fault::Bus(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::protocol::error_bit;

    /// The messages are those robot mode printed when its errors were strings.
    #[test]
    fn faults_say_what_went_wrong_on_which_servo() {
        let s = ServoName {
            id: 5,
            joint: Some((2, "femur")),
        };
        let retried = BusFault::Retried {
            last: Box::new(BusFault::Timeout(s)),
            tries: 3,
        };
        assert_eq!(
            retried.to_string(),
            "servo 5 (leg 2 femur) does not answer (timeout), 3 tries"
        );
        let bits = BusFault::ErrorBits {
            servo: ServoName { id: 9, joint: None },
            names: error_bit::names(error_bit::OVERLOAD | error_bit::OVERHEATING),
        };
        assert_eq!(
            bits.to_string(),
            "servo 9 reports an error: overheating, overload"
        );
        let write = BusFault::Write(Box::new(BusFault::Gone("broken pipe".into())));
        assert_eq!(
            write.to_string(),
            "cannot write to the servo bus: the servo bus is gone (broken pipe)"
        );
    }
}
