//! The robot description (`robots/*.toml`): every dimension, mass, limit and
//! servo number of a robot, loaded with serde and validated before use.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::input::toml::{exactly, from_toml, locate, read_toml_text};
use crate::input::{DescriptionError, FileKind};

use super::kinematics::{LegGeometry, JOINT_NAMES};
pub use super::servo::{Compliance, JointKind, Servo, ServoMapEntry, AX_SPEED_UNIT_RPM};
use crate::number::readable;

/// One rigid link of a leg (coxa, femur or tibia).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// Side of the square cross-section, m (only the inertia depends on it).
    pub width_m: f64,
    pub length_m: f64,
    pub mass_kg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trunk {
    /// Box size: x (across), y (along), z (thickness), m.
    #[serde(deserialize_with = "exactly")]
    pub size_m: [f64; 3],
    pub mass_kg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Foot {
    pub radius_m: f64,
}

/// Kinematic joint limits, `[min, max]` in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    #[serde(deserialize_with = "exactly")]
    pub coxa: [f64; 2],
    #[serde(deserialize_with = "exactly")]
    pub femur: [f64; 2],
    #[serde(deserialize_with = "exactly")]
    pub tibia: [f64; 2],
}

/// [`exactly`] for a field that may be left out.
fn exactly_some<'de, D, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error>
where
    D: serde::Deserializer<'de>,
{
    exactly(d).map(Some)
}

impl Limits {
    /// Joint `j`'s (0 coxa, 1 femur, 2 tibia) limits.
    pub fn get(&self, j: usize) -> [f64; 2] {
        match j {
            0 => self.coxa,
            1 => self.femur,
            _ => self.tibia,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stance {
    /// Trunk centre above the ground, m.
    pub trunk_height_m: f64,
    /// Horizontal distance from the leg mount to the foot centre, m.
    pub foot_reach_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegMount {
    /// 1–6, clockwise from front right.
    pub number: u8,
    pub name: String,
    /// Coxa hinge on the trunk, `[x, y]` at the trunk's mid-height or
    /// `[x, y, z]` with z above it, m.
    pub mount_m: Vec<f64>,
    /// Direction of the leg at rest, counter-clockwise from +x, degrees.
    pub yaw_deg: f64,
    /// The mount's tilt, degrees: a roll about the leg's rest direction
    /// and a pitch about the axis to its left (positive tips the rest
    /// direction down). Zero: the coxa axis is vertical.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub roll_deg: f64,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub pitch_deg: f64,
    /// This leg's links and limits where they differ from the robot's
    /// `[coxa]`, `[femur]`, `[tibia]` and `[limits_deg]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coxa: Option<Link>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub femur: Option<Link>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tibia: Option<Link>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits_deg: Option<LegLimits>,
}

/// One leg's joint limits where they differ from the robot's, degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegLimits {
    #[serde(
        default,
        deserialize_with = "exactly_some",
        skip_serializing_if = "Option::is_none"
    )]
    pub coxa: Option<[f64; 2]>,
    #[serde(
        default,
        deserialize_with = "exactly_some",
        skip_serializing_if = "Option::is_none"
    )]
    pub femur: Option<[f64; 2]>,
    #[serde(
        default,
        deserialize_with = "exactly_some",
        skip_serializing_if = "Option::is_none"
    )]
    pub tibia: Option<[f64; 2]>,
}

/// A tilt of 0 is left out of a written robot file (it is the default).
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl LegMount {
    /// The mount point, trunk frame, m (validated: 2 or 3 coordinates).
    pub fn mount(&self) -> nalgebra::Vector3<f64> {
        let z = self.mount_m.get(2).copied().unwrap_or(0.0);
        nalgebra::Vector3::new(self.mount_m[0], self.mount_m[1], z)
    }
}

/// A whole robot description, validated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    pub name: String,
    pub trunk: Trunk,
    pub coxa: Link,
    pub femur: Link,
    pub tibia: Link,
    pub foot: Foot,
    pub limits_deg: Limits,
    pub stance: Stance,
    pub legs: Vec<LegMount>,
    pub servo: Servo,
    /// `gait drive --input gamepad`'s pad (the defaults without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive: Option<super::drive_map::DriveMap>,
}

/// The default robot, built in so that `gait` runs from any directory.
pub const DEFAULT_ROBOT_TOML: &str = include_str!("../../robots/hexapod.toml");

impl Robot {
    /// The paper's hexapod (`robots/hexapod.toml`).
    pub fn default_hexapod() -> Robot {
        Robot::from_toml_str(DEFAULT_ROBOT_TOML, Path::new("robots/hexapod.toml"))
            .expect("the built-in robots/hexapod.toml is valid (tested)")
    }

    /// Reads and validates a robot file (TOML): a regular file of at most
    /// [`limit::TOML`](crate::input::files::limit::TOML) bytes. A robot
    /// file of either kind, TOML or URDF, is read by
    /// [`crate::import::load_robot`].
    pub fn load_toml(path: &Path) -> Result<Robot, DescriptionError> {
        let text = read_toml_text(path)
            .map_err(|problem| DescriptionError::whole(FileKind::Robot, path.into(), problem))?;
        Robot::from_toml_str(&text, path)
    }

    /// Parses and validates TOML text; `path` is only used in errors.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Robot, DescriptionError> {
        let err = |(location, field, problem)| DescriptionError {
            kind: FileKind::Robot,
            file: path.to_path_buf(),
            location,
            field,
            problem,
        };
        let robot: Robot = from_toml(text).map_err(err)?;
        robot
            .validate()
            .map_err(|(field, problem)| err((locate(text, &field), field, problem)))?;
        Ok(robot)
    }

    /// Leg `n` (1–6).
    pub fn leg(&self, n: u8) -> &LegMount {
        &self.legs[usize::from(n) - 1]
    }

    /// Leg `n`'s (1–6) link `j` (0 coxa, 1 femur, 2 tibia): its own, or
    /// the robot's.
    pub fn link(&self, n: u8, j: usize) -> &Link {
        let leg = self.leg(n);
        let (own, all) = match j {
            0 => (&leg.coxa, &self.coxa),
            1 => (&leg.femur, &self.femur),
            _ => (&leg.tibia, &self.tibia),
        };
        own.as_ref().unwrap_or(all)
    }

    /// Leg `n`'s (1–6) limits of joint `j` (0 coxa, 1 femur, 2 tibia), degrees.
    pub fn limits_deg(&self, n: u8, j: usize) -> [f64; 2] {
        let own = self.leg(n).limits_deg.as_ref().and_then(|l| match j {
            0 => l.coxa,
            1 => l.femur,
            _ => l.tibia,
        });
        own.unwrap_or(self.limits_deg.get(j))
    }

    /// Leg `n`'s (1–6) limits of joint `j`, radians.
    pub fn limits_rad(&self, n: u8, j: usize) -> (f64, f64) {
        let l = self.limits_deg(n, j);
        (l[0].to_radians(), l[1].to_radians())
    }

    /// Whether any leg has links, limits or a mount tilt of its own.
    pub fn per_leg(&self) -> bool {
        self.legs.iter().any(|l| {
            l.coxa.is_some()
                || l.femur.is_some()
                || l.tibia.is_some()
                || l.limits_deg.is_some()
                || l.roll_deg != 0.0
                || l.pitch_deg != 0.0
                || l.mount_m.get(2).is_some_and(|z| *z != 0.0)
        })
    }

    /// The geometry of leg `n` (1–6), for kinematics.
    pub fn leg_geometry(&self, n: u8) -> LegGeometry {
        let leg = self.leg(n);
        LegGeometry {
            mount: leg.mount(),
            yaw: leg.yaw_deg.to_radians(),
            tilt: LegGeometry::tilt_of(leg.roll_deg.to_radians(), leg.pitch_deg.to_radians()),
            coxa: self.link(n, 0).length_m,
            femur: self.link(n, 1).length_m,
            tibia: self.link(n, 2).length_m,
            limits: [0, 1, 2].map(|j| self.limits_rad(n, j)),
        }
    }

    /// Leg `n`'s (1–6) foot centre in the nominal stance, trunk frame, m.
    pub fn stance_foot(&self, n: u8) -> nalgebra::Vector3<f64> {
        self.leg_geometry(n).stance_foot(
            self.stance.foot_reach_m,
            self.stance.trunk_height_m,
            self.foot.radius_m,
        )
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        let legs: f64 = (1..=6u8)
            .flat_map(|n| (0..3).map(move |j| (n, j)))
            .map(|(n, j)| self.link(n, j).mass_kg)
            .sum();
        self.trunk.mass_kg + legs
    }

    /// Checks what serde cannot: signs, ranges, uniqueness, reach, in
    /// that order (the first problem is reported).
    /// Returns the dotted field path and the problem.
    fn validate(&self) -> Result<(), (String, String)> {
        self.validate_bodies()?;
        self.validate_servo()?;
        self.validate_legs()?;
        self.validate_servo_map()?;
        self.validate_pwm_pulses()?;
        if let Some(d) = &self.drive {
            d.validate()?;
        }
        self.validate_reach()
    }

    /// Sizes and masses.
    fn validate_bodies(&self) -> Result<(), (String, String)> {
        for (i, s) in self.trunk.size_m.iter().enumerate() {
            positive(&format!("trunk.size_m[{i}]"), *s, "m")?;
        }
        positive("trunk.mass_kg", self.trunk.mass_kg, "kg")?;
        for (name, seg) in [
            ("coxa", &self.coxa),
            ("femur", &self.femur),
            ("tibia", &self.tibia),
        ] {
            positive(&format!("{name}.length_m"), seg.length_m, "m")?;
            positive(&format!("{name}.width_m"), seg.width_m, "m")?;
            positive(&format!("{name}.mass_kg"), seg.mass_kg, "kg")?;
        }
        for (i, leg) in self.legs.iter().enumerate() {
            for (name, seg) in [
                ("coxa", &leg.coxa),
                ("femur", &leg.femur),
                ("tibia", &leg.tibia),
            ] {
                if let Some(seg) = seg {
                    let f = |k: &str| format!("legs[{i}].{name}.{k}");
                    positive(&f("length_m"), seg.length_m, "m")?;
                    positive(&f("width_m"), seg.width_m, "m")?;
                    positive(&f("mass_kg"), seg.mass_kg, "kg")?;
                }
            }
        }
        positive("foot.radius_m", self.foot.radius_m, "m")?;
        positive("stance.trunk_height_m", self.stance.trunk_height_m, "m")?;
        positive("stance.foot_reach_m", self.stance.foot_reach_m, "m")
    }

    /// The servo's figures.
    fn validate_servo(&self) -> Result<(), (String, String)> {
        positive("servo.stall_torque_nm", self.servo.stall_torque_nm, "N·m")?;
        positive(
            "servo.no_load_speed_rpm",
            self.servo.no_load_speed_rpm,
            "rpm",
        )?;
        self.validate_family()?;
        if let Some(c) = &self.servo.compliance {
            if ![2, 4, 8, 16, 32, 64, 128].contains(&c.slope_ticks) {
                return Err((
                    "servo.compliance.slope_ticks".into(),
                    format!(
                        "must be 2, 4, 8, 16, 32, 64 or 128 (an AX-12 keeps only those), got {}",
                        c.slope_ticks
                    ),
                ));
            }
            if c.punch > 1023 {
                return Err((
                    "servo.compliance.punch".into(),
                    format!("must be 0 to 1023 (of the stall torque), got {}", c.punch),
                ));
            }
        }
        positive("servo.range_deg", self.servo.range_deg, "deg")?;
        let limit = self.servo.max_following_error_deg;
        if !(limit.is_finite() && limit > 0.0 && limit <= self.servo.range_deg) {
            return Err((
                "servo.max_following_error_deg".into(),
                format!(
                    "must be above 0 and at most servo.range_deg ({} deg), got {}",
                    readable(self.servo.range_deg),
                    readable(limit)
                ),
            ));
        }
        positive("servo.kp", self.servo.kp, "")?;
        self.servo.validate_law()?;
        self.servo.validate_wiring()?;
        self.validate_scale()
    }

    /// The position scale: the family's ticks, range and centre. A PCA9685's
    /// ticks are microseconds of pulse, and its servos' degrees per
    /// microsecond their own: its `range_deg` (the degrees of 3000 µs) is
    /// the file's.
    fn validate_scale(&self) -> Result<(), (String, String)> {
        let family = self.servo.family();
        if self.servo.ticks < 2 || self.servo.center_tick >= self.servo.ticks {
            return Err((
                "servo.center_tick".into(),
                format!(
                    "must lie inside 0..{} (servo.ticks), got {}",
                    self.servo.ticks, self.servo.center_tick
                ),
            ));
        }
        let pwm = family.wire == crate::hw::family::Wire::Pwm;
        for (field, got, want) in [
            (
                "servo.ticks",
                f64::from(self.servo.ticks),
                f64::from(family.ticks),
            ),
            ("servo.range_deg", self.servo.range_deg, family.range_deg),
            (
                "servo.center_tick",
                f64::from(self.servo.center_tick),
                f64::from(family.center),
            ),
        ] {
            if got != want && !(pwm && field == "servo.range_deg") {
                return Err((
                    field.into(),
                    format!(
                        "the {} (servo.family = \"{}\") has {}, got {}",
                        family.label,
                        family.name,
                        readable(want),
                        readable(got)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// What the servo family allows: its moving speed register, its
    /// and its compliance.
    fn validate_family(&self) -> Result<(), (String, String)> {
        let family = self.servo.family();
        if let Some(rpm) = self.servo.moving_speed_rpm {
            let Some((_, unit, top)) = family.table.and_then(|t| t.moving_speed) else {
                return Err((
                    "servo.moving_speed_rpm".into(),
                    format!(
                        "the {} has no moving speed register: leave it out",
                        family.label
                    ),
                ));
            };
            let top = f64::from(top) * unit;
            if !(rpm.is_finite() && rpm >= unit && rpm <= top) {
                return Err((
                    "servo.moving_speed_rpm".into(),
                    format!(
                        "must be from {} to {top:.1} rpm (the {}'s moving speed register), got {}",
                        readable(unit),
                        family.label,
                        readable(rpm)
                    ),
                ));
            }
        }
        if self.servo.compliance.is_some() && family.table.and_then(|t| t.compliance).is_none() {
            return Err((
                "servo.compliance".into(),
                format!(
                    "only AX-12s have a compliance; the {} does not: leave it out",
                    family.label
                ),
            ));
        }
        Ok(())
    }

    /// Joint limits and the list of legs.
    fn validate_legs(&self) -> Result<(), (String, String)> {
        let ordered = |field: String, [lo, hi]: [f64; 2]| {
            if lo < hi && lo >= -180.0 && hi <= 180.0 {
                Ok(())
            } else {
                Err((
                    field,
                    format!(
                        "must be [min, max] with -180 <= min < max <= 180, got [{}, {}]",
                        readable(lo),
                        readable(hi)
                    ),
                ))
            }
        };
        let all = &self.limits_deg;
        for (name, l) in JOINT_NAMES.iter().zip([all.coxa, all.femur, all.tibia]) {
            ordered(format!("limits_deg.{name}"), l)?;
        }

        if self.legs.len() != 6 {
            return Err((
                "legs".into(),
                format!("a hexapod has 6 legs, this file lists {}", self.legs.len()),
            ));
        }
        for (i, leg) in self.legs.iter().enumerate() {
            if usize::from(leg.number) != i + 1 {
                return Err((
                    format!("legs[{i}].number"),
                    format!(
                        "legs must be listed in order 1 to 6; entry {i} has number {}",
                        leg.number
                    ),
                ));
            }
            let m = &leg.mount_m;
            if !(2..=3).contains(&m.len()) || !m.iter().all(|v| v.is_finite()) {
                return Err((
                    format!("legs[{i}].mount_m"),
                    format!("must be [x, y] or [x, y, z] in m, got {m:?}"),
                ));
            }
            for (k, a) in [("roll_deg", leg.roll_deg), ("pitch_deg", leg.pitch_deg)] {
                if !(a.is_finite() && a.abs() < 90.0) {
                    return Err((
                        format!("legs[{i}].{k}"),
                        format!("must be between -90 and 90 degrees, got {}", readable(a)),
                    ));
                }
            }
            if let Some(l) = &leg.limits_deg {
                for (name, own) in JOINT_NAMES.iter().zip([l.coxa, l.femur, l.tibia]) {
                    if let Some(own) = own {
                        ordered(format!("legs[{i}].limits_deg.{name}"), own)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Every leg must reach the ground in the stance, inside its limits.
    fn validate_reach(&self) -> Result<(), (String, String)> {
        for n in 1..=6u8 {
            let g = self.leg_geometry(n);
            if let Err(why) = g.inverse(self.stance_foot(n)).map_err(|u| u.reason) {
                return Err((
                    format!("legs[{}]", n - 1),
                    format!(
                        "leg {n} ({}) cannot reach the ground in the stance \
                         (stance.trunk_height_m {} m, stance.foot_reach_m {} m): {why}",
                        self.leg(n).name,
                        self.stance.trunk_height_m,
                        self.stance.foot_reach_m
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A PCA9685's pulses fit in its PWM period: the longest a joint's
    /// limits ask for ends before the next period starts (else it would
    /// need an OFF count past the chip's 4095).
    fn validate_pwm_pulses(&self) -> Result<(), (String, String)> {
        if self.servo.family().wire != crate::hw::family::Wire::Pwm {
            return Ok(());
        }
        let f = self.servo.pwm_boards().frequency_hz;
        let period_us = 1e6 / f;
        let map = crate::robot::servo_map::ServoMap::new(self);
        for j in &map.joints {
            let (_, longest) = map.limit_ticks(j);
            if f64::from(longest) >= period_us {
                let i = self.servo.map.iter().position(|m| m.id == j.id);
                return Err((
                    "servo.pwm.frequency_hz".into(),
                    format!(
                        "at {} Hz a PWM period is {period_us:.0} µs, and servo.map[{}]'s joint \
                         limits need pulses up to {longest} µs: lower the frequency",
                        readable(f),
                        i.unwrap_or_default()
                    ),
                ));
            }
        }
        Ok(())
    }

    fn validate_servo_map(&self) -> Result<(), (String, String)> {
        let map = &self.servo.map;
        let mut seen_id: [Option<usize>; 256] = [None; 256];
        let mut seen_joint = [[None::<usize>; 3]; 6];
        let half_range = self.servo.range_deg / 2.0;
        for (i, s) in map.iter().enumerate() {
            let at = |f: &str| format!("servo.map[{i}].{f}");
            if let Some(problem) = self.servo.id_problem(s.id) {
                return Err((at("id"), problem));
            }
            if let Some(first) = seen_id[usize::from(s.id)] {
                return Err((
                    at("id"),
                    format!(
                        "duplicate servo id {}: already used by servo.map[{first}]",
                        s.id
                    ),
                ));
            }
            seen_id[usize::from(s.id)] = Some(i);
            if !(1..=6).contains(&s.leg) {
                return Err((at("leg"), format!("must be a leg 1 to 6, got {}", s.leg)));
            }
            let slot = &mut seen_joint[usize::from(s.leg) - 1][s.joint.index()];
            if let Some(first) = *slot {
                return Err((
                    at("joint"),
                    format!(
                        "leg {} {} is already mapped by servo.map[{first}]",
                        s.leg,
                        JOINT_NAMES[s.joint.index()]
                    ),
                ));
            }
            *slot = Some(i);
            if s.sign != 1 && s.sign != -1 {
                return Err((at("sign"), format!("must be 1 or -1, got {}", s.sign)));
            }
            let [lo, hi] = self.limits_deg(s.leg, s.joint.index());
            for kin in [lo, hi] {
                let servo = f64::from(s.sign) * kin + s.offset_deg;
                if !servo.is_finite() || servo.abs() > half_range + 1e-9 {
                    return Err((
                        at("offset_deg"),
                        format!(
                            "the joint limit {kin} deg maps to servo angle {servo} deg, \
                             outside the servo's ±{half_range} deg"
                        ),
                    ));
                }
            }
        }
        for (leg, joints) in seen_joint.iter().enumerate() {
            for (j, slot) in joints.iter().enumerate() {
                if slot.is_none() {
                    return Err((
                        "servo.map".into(),
                        format!("no servo for leg {} {}", leg + 1, JOINT_NAMES[j]),
                    ));
                }
            }
        }
        Ok(())
    }
}

fn positive(field: &str, v: f64, unit: &str) -> Result<(), (String, String)> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((
            field.into(),
            format!("must be positive, got {} {unit}", readable(v))
                .trim_end()
                .to_string(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_robot_is_valid_and_matches_design() {
        let r = Robot::default_hexapod();
        assert_eq!(r.legs.len(), 6);
        assert_eq!(r.servo.map.len(), 18);
        // DESIGN.md: 1.0 + 6 × (0.05 + 0.06 + 0.05) = 1.96 kg.
        assert!((r.total_mass() - 1.96).abs() < 1e-12);
        // id = 3(i−1)+j
        for s in &r.servo.map {
            assert_eq!(s.id, 3 * (s.leg - 1) + s.joint.index() as u8 + 1);
        }
    }

    /// The AX-12's 1.5 N·m and 1.5 A at 12 V: a torque constant of 1 N·m/A
    /// at the output and an 8 Ω winding, so that at stall I²R is the 18 W
    /// the supply gives (V·I).
    #[test]
    fn the_servos_electrical_constants_come_from_stall_torque_current_and_voltage() {
        let s = Robot::default_hexapod().servo;
        let (kt, r) = s.electrical();
        assert!(
            (kt - 1.0).abs() < 1e-12 && (r - 8.0).abs() < 1e-12,
            "{kt} {r}"
        );
        let stall = s.stall_torque_nm / kt;
        assert!((stall * stall * r - s.supply_voltage_v * s.stall_current_a).abs() < 1e-12);
    }
}
