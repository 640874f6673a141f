//! `gait servos`: every mapped servo's control table, read and changed in
//! nothing, against the robot file's map.

use serde::Serialize;

use super::fault::BusFault;
use super::protocol::reg;
use super::robot::RobotLink;
use super::servo_map::ServoJoint;
use crate::robot::kinematics::JOINT_NAMES;

/// One servo as `gait servos` finds it: what it answers to a read of its
/// control table, against the robot file's map.
#[derive(Debug, Clone, Serialize)]
pub struct ServoSurvey {
    pub id: u8,
    pub leg: usize,
    pub joint: &'static str,
    /// Why it could not be read (no answer, an error bit); the rest is empty then.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    pub model: Option<u16>,
    pub firmware: Option<u8>,
    pub position_ticks: Option<u16>,
    /// The present position as the joint's kinematic angle.
    pub angle_deg: Option<f64>,
    pub voltage_v: Option<f64>,
    pub temperature_c: Option<u8>,
    pub torque_on: Option<bool>,
    /// What is worth a look but does not stop a walk.
    pub notes: Vec<String>,
}

/// The AX-12's supply range, V (below it the servo flags a voltage error).
const SUPPLY_V: (f64, f64) = (9.0, 12.6);

impl RobotLink {
    /// Reads every mapped servo's control table (addresses 0–49, one READ
    /// each) without changing anything: `gait servos`.
    pub fn survey(&mut self) -> Vec<ServoSurvey> {
        let joints = self.map.joints.clone();
        joints.iter().map(|j| self.survey_one(j)).collect()
    }

    fn survey_one(&mut self, j: &ServoJoint) -> ServoSurvey {
        let mut s = ServoSurvey {
            id: j.id,
            leg: j.leg + 1,
            joint: JOINT_NAMES[j.joint],
            error: None,
            model: None,
            firmware: None,
            position_ticks: None,
            angle_deg: None,
            voltage_v: None,
            temperature_c: None,
            torque_on: None,
            notes: Vec::new(),
        };
        let t = match self.read(j.id, 0, reg::TABLE_LEN) {
            Ok(t) => t,
            Err(e) => {
                s.error = Some(e.to_string());
                return s;
            }
        };
        let byte = |a: u8| t[usize::from(a)];
        let word = |a: u8| u16::from_le_bytes([byte(a), byte(a + 1)]);
        let model = word(reg::MODEL_NUMBER);
        if model != 12 && model != 18 {
            let servo = self.name(j.id);
            s.error = Some(BusFault::WrongModel { servo, model }.to_string());
        }
        let position = word(reg::PRESENT_POSITION);
        let volts = f64::from(byte(reg::PRESENT_VOLTAGE)) / 10.0;
        let (lo, hi) = self.map.limit_ticks(j);
        if !(lo..=hi).contains(&position) {
            s.notes.push(format!(
                "at {position} ticks, outside its joint's limits ({lo}..{hi}): the stand-up moves it in slowly"
            ));
        }
        if !(SUPPLY_V.0..=SUPPLY_V.1).contains(&volts) {
            s.notes.push(format!(
                "supply {volts:.1} V, outside the AX-12's {:.1}..{:.1} V",
                SUPPLY_V.0, SUPPLY_V.1
            ));
        }
        let (temp, limit) = (byte(reg::PRESENT_TEMPERATURE), byte(reg::TEMPERATURE_LIMIT));
        if temp >= limit {
            s.notes.push(format!("{temp} °C, at its {limit} °C limit"));
        }
        s.model = Some(model);
        s.firmware = Some(byte(reg::FIRMWARE));
        s.position_ticks = Some(position);
        // `+ 0.0` turns a mirrored joint's −0.0 into 0.0.
        s.angle_deg = Some(self.map.to_angle(j, position).to_degrees() + 0.0);
        s.voltage_v = Some(volts);
        s.temperature_c = Some(temp);
        s.torque_on = Some(byte(reg::TORQUE_ENABLE) != 0);
        s
    }
}
