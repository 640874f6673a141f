//! The servo's physics: how a goal becomes a torque at the joint.
//!
//! A robot file's `[servo] actuator` names one of [`NAMES`]; a
//! `[servo.motor]` table may override any of that model's numbers. Two laws:
//!
//! - `torque-speed`, the model of every result before these models: a DC
//!   motor's torque-speed line under P control, τ = D·(kp·e − ω) with
//!   D = stall torque / no-load speed, at most the stall torque; no rotor
//!   inertia, no friction.
//! - The voltage law of Rhoban's BAM (Duclusaud and Passault, arXiv
//!   2410.08650; `bam/actuator.py`): the firmware's P loop sets a PWM duty,
//!   duty = clip(error_gain·kp·e, ±max_pwm), and the motor gives
//!   τ = kt·(duty·vin − kt·ω)/R, with the rotor's inertia through the
//!   gearbox (armature) and BAM's friction model m1 (a Coulomb torque and a
//!   viscous one) on the joint.
//!
//! The identified models are BAM's m1 parameters for each actuator
//! (Apache-2.0, `bam/params/*/m1.json`), with BAM's firmware constants
//! (vin, error_gain, max_pwm) for it. The AX-12 was not identified; its
//! model is an estimate: see [`ax12`].

use serde::{Deserialize, Serialize};

/// The servo models a robot file may name.
pub const NAMES: [&str; 7] = [
    "torque-speed",
    "ax12",
    "mx64",
    "mx106",
    "xl320",
    "xl330",
    "sts3215",
];

/// A `[servo.motor]` table: numbers that override the named model's.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Motor {
    /// Torque constant at the output, N·m/A (= back-EMF constant, V·s/rad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kt_nm_per_a: Option<f64>,
    /// Winding resistance, Ω.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub r_ohm: Option<f64>,
    /// Supply voltage, V.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vin_v: Option<f64>,
    /// Duty per radian of error per unit of `kp`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_gain: Option<f64>,
    /// Largest duty, 0–1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_pwm: Option<f64>,
    /// The rotor's inertia seen at the joint, kg·m².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub armature_kgm2: Option<f64>,
    /// Coulomb friction, N·m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_nm: Option<f64>,
    /// Viscous friction, N·m·s/rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viscous_nm_s: Option<f64>,
}

/// A voltage-controlled geared DC motor (BAM's `VoltageControlledActuator`)
/// with friction m1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dc {
    pub kt: f64,
    pub r: f64,
    pub vin: f64,
    pub error_gain: f64,
    pub max_pwm: f64,
    pub armature: f64,
    pub friction: f64,
    pub viscous: f64,
}

/// Where a model's numbers come from, for `gait robot show`.
pub fn source(name: &str) -> &'static str {
    match name {
        "torque-speed" => "the line from the stall torque to the no-load speed, the model before the identified ones",
        "ax12" => "estimated from the AX-12A's datasheet: docs/PHYSICS.md, Servo models",
        _ => "identified by Rhoban's BAM, arXiv 2410.08650, model m1, Apache-2.0",
    }
}

impl Dc {
    /// The back-EMF's damping, kt²/R, N·m·s/rad.
    pub fn back_emf_damping(&self) -> f64 {
        self.kt * self.kt / self.r
    }

    /// Torque at rest at full duty, N·m.
    pub fn stall_torque(&self) -> f64 {
        self.kt * self.vin * self.max_pwm / self.r
    }

    /// Speed at full duty without load or friction, rad/s.
    pub fn no_load_speed(&self) -> f64 {
        self.vin * self.max_pwm / self.kt
    }

    /// The firmware's duty for a P gain `kp` and an error of `error` rad.
    pub fn duty(&self, kp: f64, error: f64) -> f64 {
        (self.error_gain * kp * error).clamp(-self.max_pwm, self.max_pwm)
    }

    /// The motor's torque at `duty` turning at `w` rad/s, N·m.
    pub fn torque(&self, duty: f64, w: f64) -> f64 {
        self.kt * (duty * self.vin - self.kt * w) / self.r
    }

    fn overridden(mut self, m: &Motor) -> Dc {
        let set = |v: &mut f64, o: Option<f64>| {
            if let Some(o) = o {
                *v = o;
            }
        };
        set(&mut self.kt, m.kt_nm_per_a);
        set(&mut self.r, m.r_ohm);
        set(&mut self.vin, m.vin_v);
        set(&mut self.error_gain, m.error_gain);
        set(&mut self.max_pwm, m.max_pwm);
        set(&mut self.armature, m.armature_kgm2);
        set(&mut self.friction, m.friction_nm);
        set(&mut self.viscous, m.viscous_nm_s);
        self
    }
}

/// A servo's law, resolved from the robot file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// τ = D·(kp·e − ω), at most `stall` N·m; `damping` is D.
    TorqueSpeed {
        stall: f64,
        damping: f64,
    },
    Dc(Dc),
}

/// BAM's firmware constants of the Dynamixel MX series (`MXActuator`).
const MX: (f64, f64, f64) = (15.0, 0.158, 0.9625);

/// A BAM-identified model: m1's kt, R, armature, friction_base and
/// friction_viscous, with the actuator's (vin, error_gain, max_pwm).
fn bam(m1: [f64; 5], firmware: (f64, f64, f64)) -> Dc {
    let [kt, r, armature, friction, viscous] = m1;
    let (vin, error_gain, max_pwm) = firmware;
    Dc {
        kt,
        r,
        vin,
        error_gain,
        max_pwm,
        armature,
        friction,
        viscous,
    }
}

/// The AX-12A, estimated; it has no identified model. From its datasheet
/// figures in the robot file (stall torque τs and no-load speed ω0 at the
/// supply voltage V) by the voltage law's own equations at full duty:
/// ω0 = V/kt and τs = kt·V/R, so kt = V/ω0 and R = kt·V/τs (at 1.5 N·m and
/// 59 rpm at 12 V: kt = 1.94 N·m/A, R = 15.5 Ω; the torque-speed line is
/// then the datasheet's, D = kt²/R = τs/ω0). The error gain is kt/V, so
/// that `kp` keeps its meaning of the other law (unloaded, velocity =
/// kp × error, 1/s). Armature and friction are estimates by stall torque
/// between the two identified Dynamixels that bracket it (XL-320, 0.39 N·m,
/// and MX-64, 5.9 N·m): armature = 0.0011·(τs/0.39)^0.875 kg·m² (the power
/// law through both, 0.0036 at 1.5 N·m), friction = the MX-64's m1 scaled
/// by τs/5.9 (0.023 N·m and 0.0030 N·m·s/rad at 1.5 N·m).
pub fn ax12(stall_nm: f64, no_load_rad_s: f64, supply_v: f64) -> Dc {
    let kt = supply_v / no_load_rad_s;
    let r = kt * supply_v / stall_nm;
    let mx64 = mx64();
    let share = stall_nm / mx64.stall_torque();
    Dc {
        kt,
        r,
        vin: supply_v,
        error_gain: kt / supply_v,
        max_pwm: 1.0,
        armature: 0.0011 * (stall_nm / 0.39).powf(0.875),
        friction: mx64.friction * share,
        viscous: mx64.viscous * share,
    }
}

fn mx64() -> Dc {
    bam(
        [
            1.6224667906987444,
            3.949433673232461,
            0.011951238325312509,
            0.09038677246291783,
            0.011691602145974832,
        ],
        MX,
    )
}

/// The named model's numbers for a servo of `stall_nm` N·m and
/// `no_load_rad_s` rad/s at `supply_v` V (the robot file's datasheet
/// figures, which only `torque-speed` and `ax12` use), or `None` for a name
/// not in [`NAMES`].
pub fn named(name: &str, stall_nm: f64, no_load_rad_s: f64, supply_v: f64) -> Option<Law> {
    let dc = match name {
        "torque-speed" => {
            return Some(Law::TorqueSpeed {
                stall: stall_nm,
                damping: stall_nm / no_load_rad_s,
            })
        }
        "ax12" => ax12(stall_nm, no_load_rad_s, supply_v),
        "mx64" => mx64(),
        "mx106" => bam(
            [
                2.1913757006745245,
                2.9649903987776804,
                0.026609234235148084,
                0.10352026623606064,
                0.03520238029013507,
            ],
            MX,
        ),
        // BAM's XL320Actuator: 7.5 V, error gain 0.05048199, max PWM 1.
        "xl320" => bam(
            [
                0.9869471336819953,
                35.609097347319235,
                0.0011189506223419352,
                0.027514504332133573,
                0.003317607576942647,
            ],
            (7.5, 0.05048199, 1.0),
        ),
        // BAM's XL330Actuator: 7.5 V; error gain (4096/2π)/(256·885).
        "xl330" => bam(
            [
                0.3866957639281311,
                4.017129222290597,
                0.0018141672784458866,
                0.01283272036582759,
                0.003661672282824312,
            ],
            (7.5, 4096.0 / std::f64::consts::TAU / (256.0 * 885.0), 1.0),
        ),
        // BAM's STS3215Actuator at 7.4 V: error gain 0.166, max PWM 0.97.
        "sts3215" => bam(
            [
                1.21164135295077,
                2.6761663274455603,
                0.02840336348682085,
                0.05239296084748866,
                0.05908515565091076,
            ],
            (7.4, 0.166, 0.97),
        ),
        _ => return None,
    };
    Some(Law::Dc(dc))
}

/// The law of `name` with `motor`'s overrides, or the field that is wrong
/// (`servo.actuator` or `servo.motor`) and what is wrong with it.
pub fn resolve(
    name: &str,
    motor: Option<&Motor>,
    stall_nm: f64,
    no_load_rad_s: f64,
    supply_v: f64,
) -> Result<Law, (&'static str, String)> {
    let law = named(name, stall_nm, no_load_rad_s, supply_v).ok_or_else(|| {
        (
            "servo.actuator",
            format!(
                "unknown servo model \"{name}\"; the models are {}",
                NAMES.join(", ")
            ),
        )
    })?;
    match (law, motor) {
        (law, None) => Ok(law),
        (Law::TorqueSpeed { .. }, Some(_)) => Err((
            "servo.motor",
            "the torque-speed model has no motor numbers: name a DC model (e.g. \"ax12\") to set them"
                .into(),
        )),
        (Law::Dc(dc), Some(m)) => Ok(Law::Dc(dc.overridden(m))),
    }
}

/// What a motor number may be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// Finite and above 0.
    Positive,
    /// Finite, 0 or more.
    NonNegative,
    /// Above 0, at most 1.
    Share,
}

impl Range {
    pub fn holds(self, v: f64) -> bool {
        match self {
            Range::Positive => v.is_finite() && v > 0.0,
            Range::NonNegative => v.is_finite() && v >= 0.0,
            Range::Share => v > 0.0 && v <= 1.0,
        }
    }

    pub fn rule(self) -> &'static str {
        match self {
            Range::Positive => "must be above 0",
            Range::NonNegative => "must be 0 or more",
            Range::Share => "must be above 0 and at most 1",
        }
    }
}

/// Each of the DC law's numbers with its `[servo.motor]` field name and
/// range, for validation.
pub fn fields(dc: &Dc) -> [(&'static str, f64, Range); 8] {
    [
        ("kt_nm_per_a", dc.kt, Range::Positive),
        ("r_ohm", dc.r, Range::Positive),
        ("vin_v", dc.vin, Range::Positive),
        ("error_gain", dc.error_gain, Range::Positive),
        ("max_pwm", dc.max_pwm, Range::Share),
        ("armature_kgm2", dc.armature, Range::NonNegative),
        ("friction_nm", dc.friction, Range::NonNegative),
        ("viscous_nm_s", dc.viscous, Range::NonNegative),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AX-12 estimate keeps the datasheet's torque-speed line: its
    /// stall torque and no-load speed are the file's, to rounding.
    #[test]
    fn the_ax12_estimate_has_the_datasheets_stall_torque_and_no_load_speed() {
        let w0 = 59.0 * std::f64::consts::TAU / 60.0;
        let dc = ax12(1.5, w0, 12.0);
        assert!((dc.stall_torque() - 1.5).abs() < 1e-12);
        assert!((dc.no_load_speed() - w0).abs() < 1e-12);
        assert!((dc.back_emf_damping() - 1.5 / w0).abs() < 1e-12);
        // kp keeps its meaning: unloaded, the duty's speed is kp × error.
        let (kp, e) = (20.0, 0.01);
        assert!((dc.duty(kp, e) * dc.vin / dc.kt - kp * e).abs() < 1e-12);
        assert!((dc.armature - 0.0036).abs() < 0.0001, "{}", dc.armature);
    }

    /// BAM's MX-64 at its bench (15 V): stall torque 5.9 N·m, as ROBOTIS
    /// gives 6.0 N·m at 12 V and 7.3 at 14.8 V, within the spread of
    /// identification against datasheet (±25 %: the datasheet's figures are
    /// at other voltages).
    #[test]
    fn the_identified_models_are_in_their_datasheets_range() {
        let Some(Law::Dc(mx)) = named("mx64", 0.0, 1.0, 0.0) else {
            panic!("mx64 is a DC model")
        };
        assert!(
            (mx.stall_torque() - 6.0).abs() < 1.5,
            "{}",
            mx.stall_torque()
        );
        for name in NAMES {
            assert!(named(name, 1.5, 6.0, 12.0).is_some(), "{name}");
        }
        let (field, problem) = resolve("ax-12", None, 1.5, 6.0, 12.0).unwrap_err();
        assert_eq!(field, "servo.actuator");
        assert!(
            problem.contains("the models are torque-speed, ax12"),
            "{problem}"
        );
    }

    #[test]
    fn a_motor_table_overrides_the_named_models_numbers() {
        let m = Motor {
            armature_kgm2: Some(0.5),
            ..Motor::default()
        };
        let Ok(Law::Dc(dc)) = resolve("mx64", Some(&m), 0.0, 1.0, 0.0) else {
            panic!("mx64 is a DC model")
        };
        assert_eq!(dc.armature, 0.5);
        assert_eq!(dc.kt, mx64().kt);
        assert!(resolve("torque-speed", Some(&m), 1.5, 6.0, 12.0).is_err());
    }
}
