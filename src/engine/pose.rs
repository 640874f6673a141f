//! The body's pose on the trunk target: its height over the footholds'
//! plane, and its roll, pitch and yaw, as the walk's settings give them
//! (`body_height`, `body_roll`, `body_pitch`, `body_yaw`). The commanded
//! pose moves towards a walk's at a bounded rate, so a walk at another pose
//! than the last starts by moving the body there, its feet down or
//! stepping.

use nalgebra::Rotation3;

use crate::lang::settings::BodyPose;

/// Fastest change of the commanded pose: 20 mm/s in height and shift,
/// 10°/s in each angle (a 20 mm rise or a 5° roll in 1 s, well inside an
/// AX-12's speed).
pub const RATE: [f64; 6] = [0.02, DEG_10, DEG_10, DEG_10, 0.02, 0.02];
const DEG_10: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// A pose in full: height above the ground, m; roll, pitch, yaw, rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub height: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    /// Shift across (+x) and along (+y), m.
    pub x: f64,
    pub y: f64,
}

impl Pose {
    /// The robot's stance: its own height, level.
    pub fn level(stance_height: f64) -> Pose {
        Pose {
            height: stance_height,
            roll: 0.0,
            pitch: 0.0,
            yaw: 0.0,
            x: 0.0,
            y: 0.0,
        }
    }

    /// The settings' pose, what they leave out from the stance.
    pub fn of(body: &BodyPose, stance_height: f64) -> Pose {
        let [height, roll, pitch, yaw, x, y] = body.or_stance(stance_height);
        Pose {
            height,
            roll,
            pitch,
            yaw,
            x,
            y,
        }
    }

    fn values(&self) -> [f64; 6] {
        [self.height, self.roll, self.pitch, self.yaw, self.x, self.y]
    }

    /// Whether the body is shifted over its feet.
    pub fn shifted(&self) -> bool {
        self.x != 0.0 || self.y != 0.0
    }

    /// The time a `pose` takes from here to `to` (`seconds`, or as fast
    /// as [`RATE`] allows, in whole periods of `period` s and at least one),
    /// and each value's rate on the way, so that all arrive together.
    pub fn move_to(&self, to: &Pose, seconds: Option<f64>, period: f64) -> (f64, [f64; 6]) {
        let (a, b) = (self.values(), to.values());
        let fastest = (0..6)
            .map(|i| (b[i] - a[i]).abs() / RATE[i])
            .fold(0.0, f64::max);
        let t = seconds.unwrap_or(((fastest / period).ceil() * period).max(period));
        (t, std::array::from_fn(|i| (b[i] - a[i]).abs() / t))
    }

    /// One control period of `dt` s closer to `goal`, each value by at most
    /// its `rate` a second.
    pub fn towards(&self, goal: &Pose, rate: &[f64; 6], dt: f64) -> Pose {
        let (a, b) = (self.values(), goal.values());
        let v: [f64; 6] = std::array::from_fn(|i| {
            let step = rate[i] * dt;
            a[i] + (b[i] - a[i]).clamp(-step, step)
        });
        Pose {
            height: v[0],
            roll: v[1],
            pitch: v[2],
            yaw: v[3],
            x: v[4],
            y: v[5],
        }
    }

    /// The trunk's rotation in the world when the trunk target faces
    /// `yaw_target`: z–y–x Euler angles, as the trace's and the IMU's
    /// roll (about x), pitch (about y) and yaw.
    pub fn rotation(&self, yaw_target: f64) -> Rotation3<f64> {
        Rotation3::from_euler_angles(self.roll, self.pitch, yaw_target + self.yaw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn the_pose_moves_at_its_rate_and_stops_at_the_goal() {
        let mut p = Pose::level(0.092);
        let goal = Pose {
            height: 0.112,
            roll: 5f64.to_radians(),
            ..p
        };
        for _ in 0..50 {
            p = p.towards(&goal, &RATE, 0.01);
        }
        // Half a second: 10 mm of the 20, all of the 5° (10°/s).
        assert!((p.height - 0.102).abs() < 1e-12, "{}", p.height);
        assert!((p.roll - goal.roll).abs() < 1e-12);
        for _ in 0..100 {
            p = p.towards(&goal, &RATE, 0.01);
        }
        assert_eq!(p, goal);
    }

    #[test]
    fn a_positive_roll_raises_the_front_and_a_positive_pitch_lowers_the_right() {
        let p = Pose {
            roll: 0.1,
            pitch: 0.1,
            ..Pose::level(0.1)
        };
        // +y is forward, +x to the right.
        let front = Pose { pitch: 0.0, ..p }.rotation(0.0) * Vector3::y();
        assert!(front.z > 0.0, "{front}");
        let right = Pose { roll: 0.0, ..p }.rotation(0.0) * Vector3::x();
        assert!(right.z < 0.0, "{right}");
    }
}
