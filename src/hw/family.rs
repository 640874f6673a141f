//! The servo families robot mode speaks, named by the robot file's
//! `servo.family`: each one's wire (Dynamixel Protocol 1.0 or 2.0,
//! Feetech's, or PWM pulses from a PCA9685), its model numbers, position
//! scale, and the control-table addresses the link writes and reads and
//! the emulator serves. One table for both sides, so they cannot disagree.
//!
//! Sources: the ROBOTIS e-manuals (AX-12A, XL430-W250, XM430-W350,
//! XL330-M288 control tables), Feetech's STS3215 and SCS0009 memory tables
//! (as rustypot's definitions give them), NXP's PCA9685 datasheet.

use serde::{Deserialize, Serialize};

/// The byte stream a family speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wire {
    /// Dynamixel Protocol 1.0: `FF FF ID LEN INSTR … CHECKSUM`.
    Dxl1,
    /// Dynamixel Protocol 2.0: `FF FF FD 00 ID LEN_L LEN_H INSTR … CRC_L CRC_H`.
    Dxl2,
    /// Feetech's: Protocol 1.0's framing, its own control table and status
    /// bits; the SCS series keeps its words big-endian.
    Feetech { big_endian: bool },
    /// PWM pulses from PCA9685 boards over I2C: no bus, no readings.
    Pwm,
}

/// A register: address and width in bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reg {
    pub addr: u8,
    pub len: u8,
}

const fn reg(addr: u8, len: u8) -> Reg {
    Reg { addr, len }
}

/// How a family's present load reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadCode {
    /// 10 bits of magnitude, bit 10 set when turning clockwise (AX-12, Feetech).
    SignBit10,
    /// A two's-complement 16-bit value (X-series' load or current).
    Signed16,
}

/// The addresses a bus family's link uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table {
    pub model_number: u8,
    pub firmware: u8,
    pub id: u8,
    pub return_delay: u8,
    /// The position limits, low then high (the AX-12's CW and CCW).
    pub min_position: Reg,
    pub max_position: Reg,
    /// The torque limit register, and the value that is the full torque.
    pub torque_limit: Option<(Reg, u16)>,
    pub torque_enable: u8,
    pub goal_position: Reg,
    /// The speed limit sent with each goal: its register, its unit in rpm,
    /// and its largest value.
    pub moving_speed: Option<(Reg, f64, u32)>,
    /// The block a control period reads, and the fields inside it.
    pub status: Reg,
    pub present_position: Reg,
    pub present_load: Reg,
    pub present_voltage: Reg,
    pub present_temperature: u8,
    /// Protocol 2.0's hardware error status, read when a status has its
    /// alert bit set.
    pub hardware_error: Option<u8>,
    /// Compliance margins, slopes and punch (the AX-12's only).
    pub compliance: Option<(u8, u8)>,
    /// The temperature limit (°C, a byte), and the limit a servo leaves the
    /// factory with.
    pub temperature_limit: (u8, u8),
    /// A Dynamixel's status return level (0 answers PING only, 1 PING and
    /// READ, 2 everything); Feetech's servos answer everything.
    pub status_return_level: Option<u8>,
    /// The operating mode register and its position-control value, where
    /// the servo has modes (the X-series').
    pub position_mode: Option<(u8, u8)>,
    /// How many bytes the table has.
    pub len: u8,
}

/// One servo family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Family {
    /// `servo.family`'s name for it.
    pub name: &'static str,
    /// What messages call it.
    pub label: &'static str,
    pub wire: Wire,
    /// The model numbers it answers with; the first is the emulator's.
    pub models: &'static [u16],
    /// Position ticks over `range_deg`, centred on `center`: what the robot
    /// file's `servo.ticks`, `range_deg` and `center_tick` must say.
    /// For the PCA9685, ticks are microseconds of pulse.
    pub ticks: u32,
    pub range_deg: f64,
    pub center: u32,
    /// The factory's baud rate.
    pub baud: u32,
    /// The no-load speed the emulator turns at, rpm.
    pub no_load_rpm: f64,
    /// The supply: lowest, nominal (the emulator's) and highest, V.
    pub supply_v: (f64, f64, f64),
    pub load: LoadCode,
    /// The present load's full scale (the stall), in its own units.
    pub load_full_scale: f64,
    /// `None` for the PCA9685.
    pub table: Option<Table>,
}

/// The AX-12's table: Protocol 1.0's classic layout.
const AX_TABLE: Table = Table {
    model_number: 0,
    firmware: 2,
    id: 3,
    return_delay: 5,
    min_position: reg(6, 2),
    max_position: reg(8, 2),
    torque_limit: Some((reg(34, 2), 1023)),
    torque_enable: 24,
    goal_position: reg(30, 2),
    moving_speed: Some((reg(32, 2), 0.111, 1023)),
    status: reg(36, 8),
    present_position: reg(36, 2),
    present_load: reg(40, 2),
    present_voltage: reg(42, 1),
    present_temperature: 43,
    hardware_error: None,
    compliance: Some((26, 48)),
    temperature_limit: (11, 70),
    status_return_level: Some(16),
    position_mode: None,
    len: 50,
};

/// The X-series' table (XL430, XM430, XL330 share it): 4-byte positions;
/// address 126 is the load (XL430) or the current (XM430, XL330).
const X_TABLE: Table = Table {
    model_number: 0,
    firmware: 6,
    id: 7,
    return_delay: 9,
    min_position: reg(52, 4),
    max_position: reg(48, 4),
    torque_limit: None,
    torque_enable: 64,
    goal_position: reg(116, 4),
    // Profile velocity, 0.229 rpm units (0: as fast as it goes).
    moving_speed: Some((reg(112, 4), 0.229, 32767)),
    // Present load/current (126), velocity (128), position (132), the two
    // trajectories (136, 140), input voltage (144), temperature (146).
    status: reg(126, 21),
    present_position: reg(132, 4),
    present_load: reg(126, 2),
    present_voltage: reg(144, 2),
    present_temperature: 146,
    hardware_error: Some(70),
    compliance: None,
    temperature_limit: (31, 80),
    status_return_level: Some(68),
    position_mode: Some((11, 3)),
    len: 147,
};

/// Feetech's STS and SCS table.
const FEETECH_TABLE: Table = Table {
    model_number: 3,
    firmware: 0,
    id: 5,
    return_delay: 7,
    min_position: reg(9, 2),
    max_position: reg(11, 2),
    torque_limit: Some((reg(48, 2), 1000)),
    torque_enable: 40,
    goal_position: reg(42, 2),
    // Goal speed, steps/s (0: as fast as it goes): 60/4096 rpm a unit.
    moving_speed: Some((reg(46, 2), 60.0 / 4096.0, 32767)),
    status: reg(56, 8),
    present_position: reg(56, 2),
    present_load: reg(60, 2),
    present_voltage: reg(62, 1),
    present_temperature: 63,
    hardware_error: None,
    compliance: None,
    temperature_limit: (13, 70),
    status_return_level: None,
    position_mode: None,
    len: 70,
};

/// Every family, `ax12` first (a robot file without `servo.family`).
pub const FAMILIES: [Family; 7] = [
    Family {
        name: "ax12",
        label: "AX-12",
        wire: Wire::Dxl1,
        models: &[12, 18],
        ticks: 1024,
        range_deg: 300.0,
        center: 512,
        baud: 1_000_000,
        no_load_rpm: 59.0,
        supply_v: (9.0, 12.0, 12.6),
        load: LoadCode::SignBit10,
        load_full_scale: 1023.0,
        table: Some(AX_TABLE),
    },
    Family {
        name: "xl430",
        label: "XL430-W250",
        wire: Wire::Dxl2,
        models: &[1060],
        ticks: 4096,
        range_deg: 360.0,
        center: 2048,
        baud: 57_600,
        no_load_rpm: 57.0,
        // Present load, 0.1 % of the stall.
        supply_v: (6.5, 12.0, 12.0),
        load: LoadCode::Signed16,
        load_full_scale: 1000.0,
        table: Some(X_TABLE),
    },
    Family {
        name: "xm430",
        label: "XM430-W350",
        wire: Wire::Dxl2,
        models: &[1020, 1030],
        ticks: 4096,
        range_deg: 360.0,
        center: 2048,
        baud: 57_600,
        no_load_rpm: 46.0,
        // Present current, 2.69 mA units; 2.3 A at stall (12 V).
        supply_v: (10.0, 12.0, 14.8),
        load: LoadCode::Signed16,
        load_full_scale: 855.0,
        table: Some(X_TABLE),
    },
    Family {
        name: "xl330",
        label: "XL330-M288",
        wire: Wire::Dxl2,
        models: &[1200, 1190],
        ticks: 4096,
        range_deg: 360.0,
        center: 2048,
        baud: 57_600,
        no_load_rpm: 81.0,
        // Present current, 1 mA units; 1.47 A at stall (5 V).
        supply_v: (3.7, 5.0, 6.0),
        load: LoadCode::Signed16,
        load_full_scale: 1470.0,
        table: Some(X_TABLE),
    },
    Family {
        name: "sts3215",
        label: "STS3215",
        wire: Wire::Feetech { big_endian: false },
        models: &[777],
        ticks: 4096,
        range_deg: 360.0,
        center: 2048,
        baud: 1_000_000,
        no_load_rpm: 45.0,
        supply_v: (4.8, 7.4, 8.4),
        load: LoadCode::SignBit10,
        load_full_scale: 1000.0,
        table: Some(FEETECH_TABLE),
    },
    Family {
        name: "scs0009",
        label: "SCS0009",
        wire: Wire::Feetech { big_endian: true },
        models: &[1284],
        ticks: 1024,
        range_deg: 300.0,
        center: 512,
        baud: 1_000_000,
        no_load_rpm: 60.0,
        supply_v: (4.8, 6.0, 6.0),
        load: LoadCode::SignBit10,
        load_full_scale: 1000.0,
        // No torque limit register, and a goal speed in other units.
        table: Some(Table {
            torque_limit: None,
            moving_speed: None,
            ..FEETECH_TABLE
        }),
    },
    Family {
        name: "pca9685",
        label: "PCA9685 PWM",
        wire: Wire::Pwm,
        models: &[],
        // Microseconds of pulse: 1500 µs is the centre, 11.1 µs a degree
        // (500 to 2500 µs over 180°, the common hobby servo).
        ticks: 3000,
        range_deg: 270.0,
        center: 1500,
        baud: 0,
        no_load_rpm: 60.0,
        supply_v: (4.8, 6.0, 6.0),
        load: LoadCode::SignBit10,
        load_full_scale: 1.0,
        table: None,
    },
];

/// `servo.family`'s value: which of [`FAMILIES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum FamilyName {
    #[default]
    Ax12,
    Xl430,
    Xm430,
    Xl330,
    Sts3215,
    Scs0009,
    Pca9685,
}

impl FamilyName {
    pub fn family(self) -> &'static Family {
        &FAMILIES[self as usize]
    }

    pub fn is_default(&self) -> bool {
        *self == FamilyName::Ax12
    }
}

impl Family {
    /// The bus table (every family but the PCA9685's).
    pub fn bus(&self) -> &Table {
        self.table.as_ref().expect("a bus family")
    }

    /// Reads an unsigned register of `len` bytes from `bytes` (its first byte
    /// at `at`), in the family's byte order.
    pub fn get(&self, bytes: &[u8], at: usize, len: u8) -> u32 {
        let b = &bytes[at..at + usize::from(len)];
        let big = matches!(self.wire, Wire::Feetech { big_endian: true });
        let fold = |acc: u32, &x: &u8| (acc << 8) | u32::from(x);
        if big {
            b.iter().fold(0, fold)
        } else {
            b.iter().rev().fold(0, fold)
        }
    }

    /// Writes `v` as `len` bytes into `out`, in the family's byte order.
    pub fn put(&self, out: &mut [u8], len: u8, v: u32) {
        let le = v.to_le_bytes();
        let n = usize::from(len);
        out[..n].copy_from_slice(&le[..n]);
        if matches!(self.wire, Wire::Feetech { big_endian: true }) {
            out[..n].reverse();
        }
    }

    /// `v` as the bytes of a `len`-byte register.
    pub fn bytes(&self, len: u8, v: u32) -> Vec<u8> {
        let mut out = vec![0; usize::from(len)];
        self.put(&mut out, len, v);
        out
    }

    /// A present-load reading as a fraction of the stall, signed (negative:
    /// turning clockwise, negative servo angles).
    pub fn load_fraction(&self, raw: u32) -> f64 {
        let magnitude = match self.load {
            LoadCode::SignBit10 => {
                let m = f64::from(raw & 0x3FF);
                if raw & 0x400 != 0 {
                    -m
                } else {
                    m
                }
            }
            LoadCode::Signed16 => f64::from(raw as u16 as i16),
        };
        magnitude / self.load_full_scale
    }

    /// A fraction of the stall as this family's present-load reading.
    pub fn load_raw(&self, fraction: f64) -> u32 {
        let v = (fraction * self.load_full_scale).round();
        match self.load {
            LoadCode::SignBit10 => {
                let m = v.abs().min(1023.0) as u32;
                if v < 0.0 {
                    m | 0x400
                } else {
                    m
                }
            }
            LoadCode::Signed16 => u32::from(v.clamp(-32768.0, 32767.0) as i16 as u16),
        }
    }

    /// The present voltage register's volts per unit (0.1 V on all of them).
    pub fn volts(&self, raw: u32) -> f64 {
        f64::from(raw) / 10.0
    }

    /// The model numbers, for messages: `AX-12 (12, 18)`.
    pub fn models_text(&self) -> String {
        let m: Vec<String> = self.models.iter().map(u16::to_string).collect();
        format!("{} ({})", self.label, m.join(", "))
    }

    /// The names of a status's error bits: Protocol 1.0's and Feetech's
    /// bitfields, or Protocol 2.0's error number and alert.
    pub fn error_names(&self, byte: u8) -> Vec<&'static str> {
        let bits: &[(u8, &str)] = match self.wire {
            Wire::Dxl1 => &[
                (1 << 0, "input voltage"),
                (1 << 1, "angle limit"),
                (1 << 2, "overheating"),
                (1 << 3, "range"),
                (1 << 4, "checksum"),
                (1 << 5, "overload"),
                (1 << 6, "instruction"),
            ],
            Wire::Feetech { .. } => &[
                (1 << 0, "input voltage"),
                (1 << 1, "sensor"),
                (1 << 2, "overheating"),
                (1 << 3, "current"),
                (1 << 5, "overload"),
            ],
            Wire::Dxl2 => {
                let mut names = Vec::new();
                let number = [
                    "",
                    "result fail",
                    "instruction error",
                    "CRC error",
                    "data range error",
                    "data length error",
                    "data limit error",
                    "access error",
                ];
                if let Some(n) = number
                    .get(usize::from(byte & 0x7F))
                    .filter(|n| !n.is_empty())
                {
                    names.push(*n);
                } else if byte & 0x7F != 0 {
                    names.push("unknown error");
                }
                if byte & 0x80 != 0 {
                    names.push("hardware alert");
                }
                return names;
            }
            Wire::Pwm => &[],
        };
        bits.iter()
            .filter(|(b, _)| byte & b != 0)
            .map(|(_, n)| *n)
            .collect()
    }
}

/// Protocol 2.0's hardware error status bits (address 70), by name.
pub fn hardware_error_names(bits: u8) -> Vec<&'static str> {
    [
        (1 << 0, "input voltage"),
        (1 << 2, "overheating"),
        (1 << 3, "motor encoder"),
        (1 << 4, "electrical shock"),
        (1 << 5, "overload"),
    ]
    .iter()
    .filter(|(b, _)| bits & b != 0)
    .map(|(_, n)| *n)
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_names_index_the_table_and_words_keep_the_byte_order() {
        for (k, f) in FAMILIES.iter().enumerate() {
            let name: FamilyName = serde_json::from_value(serde_json::json!(f.name)).expect(f.name);
            assert_eq!(name as usize, k, "{}", f.name);
            if let Some(t) = &f.table {
                // Every field the link reads lies inside the status block.
                let (s, e) = (t.status.addr, t.status.addr + t.status.len);
                for r in [t.present_position, t.present_load, t.present_voltage] {
                    assert!(s <= r.addr && r.addr + r.len <= e, "{}", f.name);
                }
                assert!(e <= t.len && t.goal_position.addr + t.goal_position.len <= t.len);
            }
        }
        let scs = FamilyName::Scs0009.family();
        assert_eq!(scs.bytes(2, 0x0102), vec![1, 2]);
        assert_eq!(scs.get(&[1, 2], 0, 2), 0x0102);
        let x = FamilyName::Xl430.family();
        assert_eq!(x.bytes(4, 2048), vec![0, 8, 0, 0]);
        assert_eq!(x.get(&[0, 8, 0, 0], 0, 4), 2048);
        // Loads: -25 % both ways.
        for f in [x, FamilyName::Ax12.family(), scs] {
            assert!(
                (f.load_fraction(f.load_raw(-0.25)) + 0.25).abs() < 2e-3,
                "{}",
                f.name
            );
        }
        assert_eq!(
            x.error_names(0x80 | 4),
            vec!["data range error", "hardware alert"]
        );
        assert_eq!(
            FamilyName::Ax12.family().error_names(0x24),
            vec!["overheating", "overload"]
        );
    }

    /// The table against rustypot's own servo definitions (written from the
    /// vendors' manuals by others): every address and width the link uses,
    /// the resolution, the byte order and the model numbers.
    #[test]
    fn the_tables_are_rustypots_definitions() {
        use rustypot::servo::{dynamixel, feetech, ServoDefinition, WordOrder};
        let check = |name: FamilyName, def: &ServoDefinition, load: &str, volts: &str| {
            let f = name.family();
            let t = f.bus();
            let at = |reg: &str| {
                let r = def.registers.iter().find(|r| r.name == reg);
                let r = r.unwrap_or_else(|| panic!("{}: no {reg}", f.name));
                Reg {
                    addr: r.addr,
                    len: r.size,
                }
            };
            let (min, max) = match f.wire {
                Wire::Dxl1 => ("cw_angle_limit", "ccw_angle_limit"),
                _ => ("min_position_limit", "max_position_limit"),
            };
            assert_eq!(
                at("model_number"),
                Reg {
                    addr: t.model_number,
                    len: 2
                },
                "{}",
                f.name
            );
            assert_eq!(at("return_delay_time").addr, t.return_delay, "{}", f.name);
            assert_eq!(at(min), t.min_position, "{}", f.name);
            assert_eq!(at(max), t.max_position, "{}", f.name);
            assert_eq!(at("torque_enable").addr, t.torque_enable, "{}", f.name);
            assert_eq!(at("goal_position"), t.goal_position, "{}", f.name);
            assert_eq!(at("present_position"), t.present_position, "{}", f.name);
            assert_eq!(at(load), t.present_load, "{}", f.name);
            assert_eq!(at(volts), t.present_voltage, "{}", f.name);
            assert_eq!(
                at("present_temperature").addr,
                t.present_temperature,
                "{}",
                f.name
            );
            if let Some((r, _, _)) = t.moving_speed {
                let speed = ["moving_speed", "profile_velocity", "goal_speed"]
                    .into_iter()
                    .map(at_opt(def))
                    .find(|r| r.is_some_and(|r| r.addr == t.moving_speed.unwrap().0.addr));
                assert_eq!(speed.flatten(), Some(r), "{}", f.name);
            }
            if let Some((r, _)) = t.torque_limit {
                assert_eq!(at("torque_limit"), r, "{}", f.name);
            }
            assert_eq!(def.info.resolution, Some(f.ticks), "{}", f.name);
            let big = matches!(f.wire, Wire::Feetech { big_endian: true });
            assert_eq!(def.info.word_order == WordOrder::Big, big, "{}", f.name);
            let v2 = f.wire == Wire::Dxl2;
            assert_eq!(def.protocol == 2, v2, "{}", f.name);
            assert!(
                def.models.iter().any(|(_, m)| f.models.contains(m)),
                "{}: {:?}",
                f.name,
                def.models
            );
        };
        check(
            FamilyName::Ax12,
            &dynamixel::ax::DEFINITION,
            "present_load",
            "present_voltage",
        );
        check(
            FamilyName::Xl430,
            &dynamixel::xl430::DEFINITION,
            "present_current",
            "present_input_voltage",
        );
        check(
            FamilyName::Xl330,
            &dynamixel::xl330::DEFINITION,
            "present_current",
            "present_input_voltage",
        );
        check(
            FamilyName::Sts3215,
            &feetech::sts3215::DEFINITION,
            "present_load",
            "present_voltage",
        );
        check(
            FamilyName::Scs0009,
            &feetech::scs0009::DEFINITION,
            "present_load",
            "present_voltage",
        );
    }

    fn at_opt(def: &rustypot::servo::ServoDefinition) -> impl Fn(&str) -> Option<Reg> + '_ {
        move |reg| {
            def.registers.iter().find(|r| r.name == reg).map(|r| Reg {
                addr: r.addr,
                len: r.size,
            })
        }
    }
}
