//! `gait servos`: every mapped servo's control table, read and changed in
//! nothing, against the robot file's map.

use serde::Serialize;

use super::family::Reg;
use super::fault::BusFault;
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

impl RobotLink {
    /// Reads every mapped servo's control table (the whole of it, one READ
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
        let f = self.family();
        let tab = *f.bus();
        let t = match self.read(j.id, 0, tab.len) {
            Ok(t) => t,
            Err(e) => {
                s.error = Some(e.to_string());
                return s;
            }
        };
        let byte = |a: u8| t[usize::from(a)];
        let get = |r: Reg| f.get(&t, usize::from(r.addr), r.len);
        let model = get(Reg {
            addr: tab.model_number,
            len: 2,
        }) as u16;
        if !f.models.contains(&model) {
            let servo = self.name(j.id);
            let family = f.models_text();
            s.error = Some(
                BusFault::WrongModel {
                    servo,
                    model,
                    family,
                }
                .to_string(),
            );
        }
        let position = get(tab.present_position) as u16;
        let volts = f.volts(get(tab.present_voltage));
        let (lo, hi) = self.map.limit_ticks(j);
        if !(lo..=hi).contains(&position) {
            s.notes.push(format!(
                "at {position} ticks, outside its joint's limits ({lo}..{hi}): the stand-up moves it in slowly"
            ));
        }
        let (vlo, _, vhi) = f.supply_v;
        if !(vlo..=vhi).contains(&volts) {
            s.notes.push(format!(
                "supply {volts:.1} V, outside the {}'s {vlo:.1}..{vhi:.1} V",
                f.label
            ));
        }
        let temp = byte(tab.present_temperature);
        let limit = byte(tab.temperature_limit.0);
        if temp >= limit {
            s.notes.push(format!("{temp} °C, at its {limit} °C limit"));
        }
        s.model = Some(model);
        s.firmware = Some(byte(tab.firmware));
        s.position_ticks = Some(position);
        // `+ 0.0` turns a mirrored joint's −0.0 into 0.0.
        s.angle_deg = Some(self.map.to_angle(j, position).to_degrees() + 0.0);
        s.voltage_v = Some(volts);
        s.temperature_c = Some(temp);
        s.torque_on = Some(byte(tab.torque_enable) != 0);
        s
    }
}
