//! The robot file's `[servo]`: the servos' figures, their model
//! (`actuator`, src/robot/actuator.rs) and the map from joints to servo ids.

use serde::{Deserialize, Serialize};

use super::actuator::{self, Law, Motor};
use crate::hw::family::{Family, FamilyName};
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
    pub map: Vec<ServoMapEntry>,
}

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
