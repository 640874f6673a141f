//! From kinematic joint angles to servo ticks and back, by the robot file's
//! servo map: servo angle = sign · angle + offset; ticks = center + servo
//! angle · ticks / range. Every goal is clamped to the joint's limits first,
//! so no target outside them (and no NaN) ever reaches a servo.

use crate::robot::Robot;

/// One joint's servo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoJoint {
    pub id: u8,
    pub leg: usize,
    pub joint: usize,
    sign: f64,
    offset_rad: f64,
    /// Kinematic limits, rad.
    pub min: f64,
    pub max: f64,
}

/// The 18 servos, in leg-major order (leg 1 coxa first).
#[derive(Debug, Clone, PartialEq)]
pub struct ServoMap {
    pub joints: Vec<ServoJoint>,
    ticks_per_rad: f64,
    center: f64,
    /// The servo's ticks over its range (a PCA9685's: µs of pulse).
    pub ticks: u16,
}

impl ServoMap {
    pub fn new(robot: &Robot) -> ServoMap {
        let s = &robot.servo;
        let mut joints: Vec<ServoJoint> = s
            .map
            .iter()
            .map(|m| {
                let j = m.joint.index();
                let (min, max) = robot.limits_rad(m.leg, j);
                ServoJoint {
                    id: m.id,
                    leg: usize::from(m.leg) - 1,
                    joint: j,
                    sign: f64::from(m.sign),
                    offset_rad: m.offset_deg.to_radians(),
                    min,
                    max,
                }
            })
            .collect();
        joints.sort_by_key(|j| (j.leg, j.joint));
        ServoMap {
            joints,
            ticks_per_rad: f64::from(s.ticks) / s.range_deg.to_radians(),
            center: f64::from(s.center_tick),
            ticks: s.ticks as u16,
        }
    }

    /// Goal ticks for a kinematic angle: clamped to the joint's limits
    /// (a NaN becomes the middle of them, though robot mode refuses to send
    /// one: `RobotLink::period`), then to the servo's range.
    pub fn to_ticks(&self, j: &ServoJoint, angle: f64) -> u16 {
        let a = if angle.is_nan() {
            (j.min + j.max) / 2.0
        } else {
            angle.clamp(j.min, j.max)
        };
        self.raw_ticks(j, a)
    }

    /// The servo position of a kinematic angle, clamped to the servo's
    /// range only (what a servo pushed past its joint's limits reads).
    pub fn raw_ticks(&self, j: &ServoJoint, angle: f64) -> u16 {
        let t = self.center + (j.sign * angle + j.offset_rad) * self.ticks_per_rad;
        t.round().clamp(0.0, f64::from(self.ticks - 1)) as u16
    }

    /// The kinematic angle of a servo position.
    pub fn to_angle(&self, j: &ServoJoint, ticks: u16) -> f64 {
        ((f64::from(ticks) - self.center) / self.ticks_per_rad - j.offset_rad) / j.sign
    }

    /// +1 when the servo turns with the joint, −1 against it.
    pub fn sign(&self, j: &ServoJoint) -> f64 {
        j.sign
    }

    /// The joint's limits as ticks, (low, high).
    pub fn limit_ticks(&self, j: &ServoJoint) -> (u16, u16) {
        let (a, b) = (self.to_ticks(j, j.min), self.to_ticks(j, j.max));
        (a.min(b), a.max(b))
    }

    /// The servo `id` as messages name it: `servo 5 (leg 2 femur)`, or
    /// `servo 5` when the map has no such servo.
    pub fn name(&self, id: u8) -> crate::hw::fault::ServoName {
        crate::hw::fault::ServoName {
            id,
            joint: self
                .joints
                .iter()
                .find(|j| j.id == id)
                .map(|j| (j.leg + 1, crate::robot::kinematics::JOINT_NAMES[j.joint])),
        }
    }

    /// The first joint whose target is not a number (a NaN would become the
    /// middle of its limits: a jump), if any.
    pub fn not_finite(&self, targets: &crate::robot::JointAngles) -> Option<(u8, f64)> {
        self.joints
            .iter()
            .find(|j| !targets[j.leg][j.joint].is_finite())
            .map(|j| (j.id, targets[j.leg][j.joint]))
    }

    /// Goal ticks of all 18 joints for the engine's targets.
    pub fn goals(&self, targets: &crate::robot::JointAngles) -> [(u8, u16); 18] {
        let mut out = [(0, 0); 18];
        for (slot, j) in out.iter_mut().zip(&self.joints) {
            *slot = (j.id, self.to_ticks(j, targets[j.leg][j.joint]));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_angles_to_ticks_by_sign_and_offset_and_clamps() {
        let robot = Robot::default_hexapod();
        let m = ServoMap::new(&robot);
        assert_eq!(m.joints.len(), 18);
        let coxa1 = m.joints[0];
        assert_eq!((coxa1.id, coxa1.leg, coxa1.joint), (1, 0, 0));
        // 0 rad at the centre; 1024 ticks over 300°: 30° is 102.4 ticks.
        assert_eq!(m.to_ticks(&coxa1, 0.0), 512);
        assert_eq!(m.to_ticks(&coxa1, 30f64.to_radians()), 614);
        // Past the ±60° coxa limit: clamped to it (60° = 204.8 ticks).
        assert_eq!(m.to_ticks(&coxa1, 2.0), 717);
        assert_eq!(m.to_ticks(&coxa1, f64::NAN), 512);
        // A left tibia: sign −1, offset −90°: −90° kinematic is the centre.
        let tibia4 = m.joints.iter().find(|j| j.id == 12).unwrap();
        assert_eq!(m.to_ticks(tibia4, -90f64.to_radians()), 512);
        assert!((m.to_angle(tibia4, 512) + 90f64.to_radians()).abs() < 1e-12);
        let (lo, hi) = m.limit_ticks(tibia4);
        assert!(lo < hi && hi <= 1023);
    }
}
