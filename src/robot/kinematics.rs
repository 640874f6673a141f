//! Closed-form kinematics of one 3-joint leg (coxa, femur, tibia) in the
//! trunk frame: origin at the trunk centre, x right, y forward, z up.
//!
//! Angles (radians): the coxa turns about the mount's up axis (+z unless the
//! mount is tilted), counter-clockwise from the leg's rest direction `yaw`;
//! the femur's angle is its elevation above the mount's plane; the tibia's is
//! measured from the femur's line, positive up.
//! Of the two inverse solutions the knee-up one (tibia angle ≤ 0) is used,
//! which keeps the leg's shape for every leg, left or right.

use crate::number::readable;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::PI;
use std::fmt;

pub const JOINT_NAMES: [&str; 3] = ["coxa", "femur", "tibia"];

/// Dimensions and limits of one leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGeometry {
    /// Coxa hinge on the trunk, trunk frame, m.
    pub mount: Vector3<f64>,
    /// Rest direction of the leg, counter-clockwise from +x, rad.
    pub yaw: f64,
    /// The mount's tilt in the leg's rest frame (x out along `yaw`, y to
    /// its left, z up), applied before the yaw; `None` for a level mount,
    /// which keeps the level formulas (the same floating-point operations
    /// as before tilts existed, so level robots walk bit for bit as before).
    pub tilt: Option<Matrix3<f64>>,
    pub coxa: f64,
    pub femur: f64,
    pub tibia: f64,
    /// `(min, max)` per joint, rad.
    pub limits: [(f64, f64); 3],
}

/// Why a foot target could not be reached exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reach {
    /// The target is further from the femur hinge than the stretched leg.
    TooFar { distance: f64, max: f64 },
    /// The target is closer to the femur hinge than the folded leg.
    TooClose { distance: f64, min: f64 },
    /// A joint would pass its limit.
    JointLimit {
        joint: usize,
        angle: f64,
        min: f64,
        max: f64,
    },
    /// The target has a NaN or infinite coordinate.
    NotFinite,
}

impl fmt::Display for Reach {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Reach::TooFar { distance, max } => write!(
                f,
                "the foot is {:.1} mm from the femur joint, the leg reaches {:.1} mm",
                readable(distance * 1e3),
                readable(max * 1e3)
            ),
            Reach::TooClose { distance, min } => write!(
                f,
                "the foot is {:.1} mm from the femur joint, the folded leg needs {:.1} mm",
                readable(distance * 1e3),
                readable(min * 1e3)
            ),
            Reach::JointLimit {
                joint,
                angle,
                min,
                max,
            } => write!(
                f,
                "the {} would be at {:.1} deg, its limits are {:.1} to {:.1} deg",
                JOINT_NAMES[joint],
                readable(angle.to_degrees()),
                readable(min.to_degrees()),
                readable(max.to_degrees())
            ),
            Reach::NotFinite => write!(f, "the foot target is not a finite point"),
        }
    }
}

/// The nearest joint angles the leg can take, and why the target was not reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unreachable {
    pub clamped: [f64; 3],
    pub reason: Reach,
}

fn wrap(a: f64) -> f64 {
    let mut a = a % (2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    } else if a <= -PI {
        a += 2.0 * PI;
    }
    a
}

impl LegGeometry {
    /// The tilt matrix of a mount rolled about the leg's rest direction and
    /// pitched about the axis to its left (right-handed, radians: a positive
    /// pitch tips the rest direction down); `None` when both are zero.
    pub fn tilt_of(roll: f64, pitch: f64) -> Option<Matrix3<f64>> {
        (roll != 0.0 || pitch != 0.0)
            .then(|| *Rotation3::from_euler_angles(roll, pitch, 0.0).matrix())
    }

    /// A vector of the leg's rest frame in the trunk frame.
    fn leg_to_trunk(&self, v: Vector3<f64>) -> Vector3<f64> {
        let t = self.tilt.map_or(v, |t| t * v);
        let (s, c) = self.yaw.sin_cos();
        Vector3::new(c * t.x - s * t.y, s * t.x + c * t.y, t.z)
    }

    /// A trunk-frame vector in the leg's rest frame.
    fn trunk_to_leg(&self, v: Vector3<f64>) -> Vector3<f64> {
        let (s, c) = self.yaw.sin_cos();
        let r = Vector3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z);
        self.tilt.map_or(r, |t| t.transpose() * r)
    }

    /// The leg's rest frame in the trunk frame, row-major: its columns are
    /// the rest direction, the axis to its left and the coxa's axis.
    pub fn rest_frame(&self) -> [f64; 9] {
        let [x, y, z] = [Vector3::x(), Vector3::y(), Vector3::z()].map(|v| self.leg_to_trunk(v));
        [x.x, y.x, z.x, x.y, y.y, z.y, x.z, y.z, z.z]
    }

    /// Unit vector of the leg's direction at coxa angle `q1`, in the
    /// mount's plane (horizontal for a level mount).
    pub fn direction(&self, q1: f64) -> Vector3<f64> {
        match self.tilt {
            None => {
                let a = self.yaw + q1;
                Vector3::new(a.cos(), a.sin(), 0.0)
            }
            Some(_) => self.leg_to_trunk(Vector3::new(q1.cos(), q1.sin(), 0.0)),
        }
    }

    /// The coxa's axis, trunk frame: +z for a level mount.
    pub fn up(&self) -> Vector3<f64> {
        match self.tilt {
            None => Vector3::z(),
            Some(_) => self.leg_to_trunk(Vector3::z()),
        }
    }

    /// The femur's and tibia's hinge axis at coxa angle `q1`: positive
    /// rotation about it lifts them.
    pub fn lift_axis(&self, q1: f64) -> Vector3<f64> {
        self.direction(q1).cross(&self.up())
    }

    /// Foot centre (tibia tip) in the trunk frame.
    pub fn forward(&self, q: [f64; 3]) -> Vector3<f64> {
        let u = self.direction(q[0]);
        let knee = q[1] + q[2];
        let reach = self.coxa + self.femur * q[1].cos() + self.tibia * knee.cos();
        let height = self.femur * q[1].sin() + self.tibia * knee.sin();
        self.mount + u * reach + self.up() * height
    }

    /// The three joint positions (coxa–femur hinge, femur–tibia hinge, foot)
    /// in the trunk frame, for building a model or drawing the leg.
    pub fn joints(&self, q: [f64; 3]) -> [Vector3<f64>; 3] {
        let u = self.direction(q[0]);
        let z = self.up();
        let hip = self.mount + u * self.coxa;
        let knee = hip + (u * q[1].cos() + z * q[1].sin()) * self.femur;
        let foot = knee + (u * (q[1] + q[2]).cos() + z * (q[1] + q[2]).sin()) * self.tibia;
        [hip, knee, foot]
    }

    /// The foot of the nominal stance: `reach` out from the mount along the
    /// rest direction seen from above, the foot sphere (radius `r`) on the
    /// ground `height` below the trunk centre.
    pub fn stance_foot(&self, reach: f64, height: f64, r: f64) -> Vector3<f64> {
        let (s, c) = self.yaw.sin_cos();
        let out = match self.tilt {
            None => self.direction(0.0),
            Some(_) => Vector3::new(c, s, 0.0),
        };
        let mut foot = self.mount + out * reach;
        foot.z = r - height;
        foot
    }

    /// Joint angles that put the foot centre at `p` (trunk frame), knee up.
    /// A target out of reach or past a limit gives the nearest angles the leg
    /// can take (never NaN) and the reason.
    pub fn inverse(&self, p: Vector3<f64>) -> Result<[f64; 3], Unreachable> {
        if !p.iter().all(|c| c.is_finite()) {
            let clamped = [0, 1, 2].map(|j| 0.0f64.clamp(self.limits[j].0, self.limits[j].1));
            return Err(Unreachable {
                clamped,
                reason: Reach::NotFinite,
            });
        }
        let d = p - self.mount;
        let (d, yaw) = match self.tilt {
            None => (d, self.yaw),
            Some(_) => (self.trunk_to_leg(d), 0.0),
        };
        let rho = d.x.hypot(d.y);
        let q1 = if rho > 1e-12 {
            wrap(d.y.atan2(d.x) - yaw)
        } else {
            0.0
        };
        let x = rho - self.coxa;
        let z = d.z;
        let (lf, lt) = (self.femur, self.tibia);
        let dist = x.hypot(z);
        let cos3 = (dist * dist - lf * lf - lt * lt) / (2.0 * lf * lt);
        let mut reason = None;
        if cos3 > 1.0 {
            reason = Some(Reach::TooFar {
                distance: dist,
                max: lf + lt,
            });
        } else if cos3 < -1.0 {
            reason = Some(Reach::TooClose {
                distance: dist,
                min: (lf - lt).abs(),
            });
        }
        let q3 = -cos3.clamp(-1.0, 1.0).acos();
        let q2 = z.atan2(x) - (lt * q3.sin()).atan2(lf + lt * q3.cos());
        let mut q = [q1, wrap(q2), q3];
        for (j, angle) in q.iter_mut().enumerate() {
            let (min, max) = self.limits[j];
            if *angle < min || *angle > max {
                reason.get_or_insert(Reach::JointLimit {
                    joint: j,
                    angle: *angle,
                    min,
                    max,
                });
                *angle = angle.clamp(min, max);
            }
        }
        match reason {
            None => Ok(q),
            Some(reason) => Err(Unreachable { clamped: q, reason }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn leg() -> LegGeometry {
        LegGeometry {
            mount: Vector3::new(0.06, 0.08, 0.0),
            yaw: 45f64.to_radians(),
            tilt: None,
            coxa: 0.05,
            femur: 0.08,
            tibia: 0.12,
            limits: [(-1.2, 1.2), (-1.5, 1.6), (-2.7, 0.0)],
        }
    }

    #[test]
    fn stretched_horizontal_leg() {
        let g = leg();
        let p = g.forward([0.0, 0.0, 0.0]);
        let expect = g.mount + Vector3::new(1.0, 1.0, 0.0).normalize() * 0.25;
        assert!((p - expect).norm() < 1e-15);
    }

    #[test]
    fn tibia_hanging_down_from_a_level_femur() {
        let g = leg();
        let q = g
            .inverse(g.mount + g.direction(0.0) * 0.13 - Vector3::z() * 0.12)
            .unwrap();
        assert!(q[0].abs() < 1e-12 && q[1].abs() < 1e-12);
        assert!((q[2] + PI / 2.0).abs() < 1e-12, "{q:?}");
    }

    #[test]
    fn out_of_reach_is_clamped_not_nan() {
        let g = leg();
        let err = g
            .inverse(g.mount + Vector3::new(1.0, 1.0, -0.1))
            .unwrap_err();
        assert!(matches!(err.reason, Reach::TooFar { .. }));
        assert!(err.clamped.iter().all(|a| a.is_finite()));
        let err = g.inverse(g.mount + g.direction(0.0) * 0.05).unwrap_err();
        assert!(matches!(err.reason, Reach::TooClose { .. }), "{err:?}");
        let err = g.inverse(Vector3::new(f64::NAN, 0.0, 0.0)).unwrap_err();
        assert!(err.clamped.iter().all(|a| a.is_finite()), "{err:?}");
    }

    proptest! {
        /// IK∘FK is the identity over the reachable workspace. The samples keep
        /// away from the two singular shapes (tibia folded onto or stretched
        /// along the femur, and the foot right under the coxa axis), where the
        /// angles are not unique; 1e-9 rad is far above f64 round-off (~1e-15)
        /// for these few trigonometric operations.
        #[test]
        fn ik_inverts_fk(q1 in -1.2f64..1.2, q2 in -1.5f64..1.6, q3 in -2.6f64..-0.05) {
            let g = leg();
            let p = g.forward([q1, q2, q3]);
            // The foot must be out along the leg's direction, not behind the coxa axis.
            prop_assume!((p - g.mount).dot(&g.direction(q1)) > 1e-3);
            let q = g.inverse(p).unwrap();
            prop_assert!((q[0] - q1).abs() < 1e-9 && (q[1] - q2).abs() < 1e-9 && (q[2] - q3).abs() < 1e-9,
                "{:?} vs {:?}", q, [q1, q2, q3]);
        }

        /// The same on a mount with a height and a tilt, the coxa axis up to
        /// 0.5 rad off vertical: the tilt goes in and out exactly.
        #[test]
        fn ik_inverts_fk_on_a_tilted_mount(q1 in -1.2f64..1.2, q2 in -1.5f64..1.6, q3 in -2.6f64..-0.05,
                                           roll in -0.5f64..0.5, pitch in -0.5f64..0.5) {
            let mut g = leg();
            g.mount.z = 0.01;
            g.tilt = LegGeometry::tilt_of(roll, pitch);
            let p = g.forward([q1, q2, q3]);
            prop_assume!((p - g.mount).dot(&g.direction(q1)) > 1e-3);
            let q = g.inverse(p).unwrap();
            prop_assert!((q[0] - q1).abs() < 1e-9 && (q[1] - q2).abs() < 1e-9 && (q[2] - q3).abs() < 1e-9,
                "{:?} vs {:?}", q, [q1, q2, q3]);
            // The joints end at the foot, and the hinge axis is square to the coxa's.
            prop_assert!((g.joints([q1, q2, q3])[2] - p).norm() < 1e-12);
            prop_assert!(g.lift_axis(q1).dot(&g.up()).abs() < 1e-12);
        }
    }
}
