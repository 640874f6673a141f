//! The robot file's `[servo]`: the servos' figures, their model
//! (`actuator`, src/robot/actuator.rs) and the map from joints to servo ids.

use serde::{Deserialize, Serialize};

use super::actuator::{self, Law, Motor};
use crate::hw::family::{Family, FamilyName, Wire};
use crate::number::readable;

/// Which joint of a leg a servo turns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    Coxa,
    Femur,
    Tibia,
}

impl JointKind {
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Where one joint's servo is and how its angle maps to the kinematic one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoMapEntry {
    pub id: u8,
    pub leg: u8,
    pub joint: JointKind,
    /// +1 or −1: servo angle = sign · kinematic angle + offset.
    pub sign: i8,
    pub offset_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Servo {
    /// Which servos robot mode speaks to (src/hw/family.rs). Absent: AX-12s.
    #[serde(default, skip_serializing_if = "FamilyName::is_default")]
    pub family: FamilyName,
    pub model: String,
    pub stall_torque_nm: f64,
    pub no_load_speed_rpm: f64,
    pub range_deg: f64,
    pub ticks: u32,
    pub center_tick: u32,
    /// The serial bus's baud rate (a bus family's, required); a PCA9685's
    /// I2C bus has none (its clock is the kernel's).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub baud: u32,
    /// Joint P gain, 1/s.
    pub kp: f64,

    /// A speed limit for every servo, rpm: sent with the goal positions in
    /// robot mode (the AX-12's moving speed) and obeyed by the model. Absent:
    /// the servos move at full speed and only goals are sent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moving_speed_rpm: Option<f64>,
    /// The AX-12's compliance, written to every servo at start-up in robot
    /// mode and modelled by the simulated servos. Absent: the model's
    /// servos are stiff and the real ones keep their own settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compliance: Option<Compliance>,
    /// Robot mode: a servo read this far from its goal, degrees, is a fault
    /// (a blocked joint, or a servo too weak for its load).
    #[serde(default = "default_following_error_deg")]
    pub max_following_error_deg: f64,
    /// The current at stall, A, and the supply voltage, V: with the stall
    /// torque they give the motor's torque constant and winding resistance
    /// (the electrical energy estimate: docs/PHYSICS.md). Absent: an
    /// AX-12's 1.5 A at 12 V.
    #[serde(default = "default_stall_current")]
    pub stall_current_a: f64,
    #[serde(default = "default_supply_voltage")]
    pub supply_voltage_v: f64,
    /// The servo's physics, one of [`actuator::NAMES`] (docs/PHYSICS.md,
    /// "Servo models"). Absent: `torque-speed`, the model of every result
    /// before the identified models, so an old file gives its old numbers.
    #[serde(default = "default_actuator")]
    pub actuator: String,
    /// Numbers that override the named model's (a DC model only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor: Option<Motor>,
    /// The PCA9685 boards (`servo.family = "pca9685"` only). Absent there:
    /// [`PwmBoards::default`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pwm: Option<PwmBoards>,
    pub map: Vec<ServoMapEntry>,
}

fn is_zero(v: &u32) -> bool {
    *v == 0
}

/// `[servo.pwm]`: the PCA9685 boards' I2C addresses and PWM frequency. A
/// servo's map id is its channel counted across the boards: board id / 16
/// (its address the list's), channel id % 16.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PwmBoards {
    #[serde(default = "default_addresses")]
    pub addresses: Vec<u8>,
    /// Hz: the chip makes 24 to 1526; hobby servos take 50.
    #[serde(default = "default_frequency")]
    pub frequency_hz: f64,
}

/// Two boards, the first with no address jumper, the second with A0.
fn default_addresses() -> Vec<u8> {
    vec![0x40, 0x41]
}

fn default_frequency() -> f64 {
    50.0
}

impl Default for PwmBoards {
    fn default() -> PwmBoards {
        PwmBoards {
            addresses: default_addresses(),
            frequency_hz: default_frequency(),
        }
    }
}

/// The PWM frequencies a PCA9685 makes, Hz: its prescale's 255 and 3 at
/// the 25 MHz internal clock (the datasheet's 24 and 1526).
pub const PWM_FREQUENCY_HZ: (f64, f64) = (24.0, 1526.0);

/// Channels a PCA9685 board has.
pub const PWM_CHANNELS: u16 = 16;

fn default_actuator() -> String {
    "torque-speed".into()
}

fn default_stall_current() -> f64 {
    1.5
}

fn default_supply_voltage() -> f64 {
    12.0
}

/// Twice the span over which an AX-12 at its factory compliance (slope 32
/// ticks, 9.4°) ramps up to its stall torque: a servo past it is not holding
/// its goal. On the emulated bus the servos stay within 2.3° over the tripod
/// walk; the goals of a joint span 15° to 53° over it, so a servo that stops
/// moving is caught within a cycle.
fn default_following_error_deg() -> f64 {
    20.0
}

/// AX-12 compliance: no torque within `margin_ticks` of the goal, then a
/// torque that grows from `punch` (of 1023, the stall torque) to the full
/// stall torque over `slope_ticks`. An AX-12 leaves the factory at 1, 32, 32.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Compliance {
    pub margin_ticks: u8,
    /// One of 2, 4, 8, 16, 32, 64, 128 (the servo keeps only the top bit).
    pub slope_ticks: u8,
    pub punch: u16,
}

/// One unit of the AX-12's moving speed register, rpm (1023 units: 113.6 rpm).
pub const AX_SPEED_UNIT_RPM: f64 = 0.111;

impl Servo {
    /// The servo model and its numbers.
    pub(super) fn validate_law(&self) -> Result<(), (String, String)> {
        let law = self
            .resolve_law()
            .map_err(|(field, e)| (field.to_string(), e))?;
        let Law::Dc(dc) = law else { return Ok(()) };
        for (name, v, range) in actuator::fields(&dc) {
            if !range.holds(v) {
                return Err((
                    format!("servo.motor.{name}"),
                    format!("{}, got {}", range.rule(), readable(v)),
                ));
            }
        }
        Ok(())
    }

    /// Top speed, rad/s: the moving speed if one is set, else the no-load speed.
    pub fn max_speed(&self) -> f64 {
        let rpm = self
            .moving_speed_rpm
            .map_or(self.no_load_speed_rpm, |m| m.min(self.no_load_speed_rpm));
        rpm * std::f64::consts::TAU / 60.0
    }

    /// The motor's back-EMF as a damping, N·m·s/rad: a DC motor's torque
    /// falls from the stall torque at rest to zero at the no-load speed.
    pub fn back_emf_damping(&self) -> f64 {
        self.stall_torque_nm / (self.no_load_speed_rpm * std::f64::consts::TAU / 60.0)
    }

    /// The motor's torque constant at the output shaft, N·m/A (the gearing
    /// included: stall torque over stall current), and its winding
    /// resistance, Ω (supply voltage over stall current).
    pub fn electrical(&self) -> (f64, f64) {
        (
            self.stall_torque_nm / self.stall_current_a,
            self.supply_voltage_v / self.stall_current_a,
        )
    }

    /// The servo's law: its model with the file's overrides (validated at
    /// load; a file that was not falls back to the torque-speed line).
    pub fn law(&self) -> Law {
        self.resolve_law().unwrap_or(Law::TorqueSpeed {
            stall: self.stall_torque_nm,
            damping: self.back_emf_damping(),
        })
    }

    fn resolve_law(&self) -> Result<Law, (&'static str, String)> {
        actuator::resolve(
            &self.actuator,
            self.motor.as_ref(),
            self.stall_torque_nm,
            self.no_load_speed_rpm * std::f64::consts::TAU / 60.0,
            self.supply_voltage_v,
        )
    }

    /// The family's figures and tables.
    pub fn family(&self) -> &'static Family {
        self.family.family()
    }

    /// The PCA9685 boards: the file's `[servo.pwm]`, or the default.
    pub fn pwm_boards(&self) -> PwmBoards {
        self.pwm.clone().unwrap_or_default()
    }

    /// The bus a family needs (a baud rate) and a PCA9685's boards
    /// (`[servo.pwm]`, for it alone): addresses a PCA9685 can have, once
    /// each, and a frequency it makes.
    pub(super) fn validate_wiring(&self) -> Result<(), (String, String)> {
        let family = self.family();
        let err = |field: &str, problem: String| Err((field.to_string(), problem));
        if family.wire != Wire::Pwm {
            if self.pwm.is_some() {
                return err(
                    "servo.pwm",
                    format!(
                        "is for PCA9685 boards (servo.family = \"pca9685\"); the {} is on a \
                         serial bus: leave it out",
                        family.label
                    ),
                );
            }
            if self.baud == 0 {
                return err(
                    "servo.baud",
                    format!(
                        "the {} bus needs a baud rate ({} from the factory)",
                        family.label, family.baud
                    ),
                );
            }
            return Ok(());
        }
        if self.baud != 0 {
            return err(
                "servo.baud",
                "a PCA9685 has no serial bus: leave it out (its I2C clock is the \
                 kernel's: dtparam=i2c_arm_baudrate on a Raspberry Pi)"
                    .into(),
            );
        }
        let boards = self.pwm_boards();
        if boards.addresses.is_empty() {
            return err(
                "servo.pwm.addresses",
                "lists no board: give at least one (0x40 with no address jumper set)".into(),
            );
        }
        for (k, &a) in boards.addresses.iter().enumerate() {
            let at = format!("servo.pwm.addresses[{k}]");
            if !(0x40..=0x7F).contains(&a) || a == 0x70 {
                return err(
                    &at,
                    format!(
                        "0x{a:02X} is not a PCA9685 board's address: 0x40 to 0x7F (the A0-A5 \
                         jumpers), but not 0x70 (every board's All Call address)"
                    ),
                );
            }
            if let Some(first) = boards.addresses[..k].iter().position(|&b| b == a) {
                return err(
                    &at,
                    format!("0x{a:02X} is already servo.pwm.addresses[{first}]"),
                );
            }
        }
        let (lo, hi) = PWM_FREQUENCY_HZ;
        let f = boards.frequency_hz;
        if !(f.is_finite() && (lo..=hi).contains(&f)) {
            return err(
                "servo.pwm.frequency_hz",
                format!(
                    "must be from {lo} to {hi} Hz (what the PCA9685 makes), got {}",
                    readable(f)
                ),
            );
        }
        Ok(())
    }

    /// The map ids this family's servos can have: a bus's 1 to 253, or the
    /// PCA9685 boards' channels, 0 to 16 × boards − 1. The problem, if `id`
    /// is not one of them.
    pub(super) fn id_problem(&self, id: u8) -> Option<String> {
        if self.family().wire != Wire::Pwm {
            return (id == 0 || id > 253).then(|| format!("must be 1 to 253, got {id}"));
        }
        let boards = self.pwm_boards().addresses;
        let channels = PWM_CHANNELS * boards.len() as u16;
        (u16::from(id) >= channels).then(|| {
            let list: Vec<String> = boards.iter().map(|a| format!("0x{a:02X}")).collect();
            format!(
                "must be a channel 0 to {} of the {} board{} (servo.pwm.addresses {}; board \
                 id / 16, channel id % 16), got {id}",
                channels - 1,
                boards.len(),
                if boards.len() == 1 { "" } else { "s" },
                list.join(", ")
            )
        })
    }

    /// These servos as `name`'s: its ticks, range and centre (the map's
    /// offsets are degrees, so they hold), without the settings it lacks.
    pub fn with_family(mut self, name: FamilyName) -> Servo {
        let f = name.family();
        self.family = name;
        (self.ticks, self.range_deg, self.center_tick) = (f.ticks, f.range_deg, f.center);
        let table = f.table;
        if table.and_then(|t| t.compliance).is_none() {
            self.compliance = None;
        }
        if table.and_then(|t| t.moving_speed).is_none() {
            self.moving_speed_rpm = None;
        }
        // A PCA9685 has boards and no baud rate; a bus family the reverse.
        if f.wire == Wire::Pwm {
            self.baud = 0;
        } else {
            self.pwm = None;
            if self.baud == 0 {
                self.baud = f.baud;
            }
        }
        self
    }

    /// The moving speed register's value, if a moving speed is set (and
    /// the family has one: validated at load).
    pub fn moving_speed_units(&self) -> Option<u32> {
        let (_, unit, top) = self.family().table.and_then(|t| t.moving_speed)?;
        self.moving_speed_rpm
            .map(|rpm| (rpm / unit).round().clamp(1.0, f64::from(top)) as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Robot;
    use std::path::Path;

    const FREENOVE: &str = include_str!("../../robots/freenove.toml");

    /// robots/freenove.toml with `from` replaced by `to`: the field and the
    /// problem its load reports (or the robot).
    fn freenove_with(from: &str, to: &str) -> Result<Robot, (String, String)> {
        assert!(FREENOVE.contains(from), "{from}");
        Robot::from_toml_str(&FREENOVE.replace(from, to), Path::new("f.toml"))
            .map_err(|e| (e.field, e.problem))
    }

    #[test]
    fn the_freenove_robot_is_on_two_boards_at_50_hz() {
        let r = freenove_with("", "").unwrap();
        let b = r.servo.pwm_boards();
        assert_eq!((b.addresses, b.frequency_hz), (vec![0x41, 0x40], 50.0));
        assert_eq!(r.servo.baud, 0);
        // Leg 3's tibia is channel 15 of the second board (0x40).
        let tibia3 = r
            .servo
            .map
            .iter()
            .find(|m| m.leg == 3 && m.joint == JointKind::Tibia);
        assert_eq!(tibia3.map(|m| m.id), Some(31));
    }

    /// Each PCA9685 rule, and the rules a bus family keeps, name the field.
    #[test]
    fn boards_channels_and_frequency_are_validated() {
        let cases = [
            (
                "id = 31,",
                "id = 32,",
                "servo.map[8].id",
                "must be a channel 0 to 31 of the 2 boards",
            ),
            (
                "[0x41, 0x40]",
                "[0x41]",
                "servo.map[8].id",
                "channel 0 to 15 of the 1 board (servo.pwm.addresses 0x41;",
            ),
            (
                "[0x41, 0x40]",
                "[0x41, 0x70]",
                "servo.pwm.addresses[1]",
                "0x70 is not a PCA9685 board's address",
            ),
            (
                "[0x41, 0x40]",
                "[0x41, 0x41]",
                "servo.pwm.addresses[1]",
                "0x41 is already servo.pwm.addresses[0]",
            ),
            (
                "[0x41, 0x40]",
                "[]",
                "servo.pwm.addresses",
                "lists no board",
            ),
            (
                "frequency_hz = 50",
                "frequency_hz = 20",
                "servo.pwm.frequency_hz",
                "must be from 24 to 1526 Hz",
            ),
            // A 2 ms period, and pulses up to 2650 µs.
            (
                "frequency_hz = 50",
                "frequency_hz = 500",
                "servo.pwm.frequency_hz",
                "at 500 Hz a PWM period is 2000 µs",
            ),
            (
                "kp = 20.0",
                "kp = 20.0\nbaud = 1000000",
                "servo.baud",
                "a PCA9685 has no serial bus",
            ),
        ];
        for (from, to, field, problem) in cases {
            let (f, p) = freenove_with(from, to).expect_err(to);
            assert_eq!(f, field, "{to}: {p}");
            assert!(p.contains(problem), "{to}: {p}");
        }
        // Board 0 channel 0 is an id there, unlike on a bus.
        assert!(freenove_with("id = 15,", "id = 0,").is_ok());
        let hexapod = crate::robot::description::DEFAULT_ROBOT_TOML;
        let on_bus = |text: &str| {
            Robot::from_toml_str(text, Path::new("h.toml"))
                .map_err(|e| (e.field, e.problem))
                .expect_err(text)
        };
        let (f, p) = on_bus(&format!("{hexapod}\n[servo.pwm]\n"));
        assert_eq!(f, "servo.pwm", "{p}");
        let (f, p) = on_bus(&hexapod.replace("baud = 1000000\n", ""));
        assert_eq!(
            (f.as_str(), p.as_str()),
            (
                "servo.baud",
                "the AX-12 bus needs a baud rate (1000000 from the factory)"
            )
        );
    }
}
