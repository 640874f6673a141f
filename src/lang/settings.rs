//! The settings a gait file, `--set` or the REPL can change: their names,
//! dimensions, defaults and valid ranges, and the resolved [`Settings`].

use std::path::PathBuf;

use super::ast::{Setting, Value};
use super::diagnostic::{did_you_mean, Diagnostic};
use super::span::Span;
use super::units::{self, Dim};
use crate::number::readable;

/// Every setting, resolved to SI units (m, rad, s, N).
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Physics step, s.
    pub dt: f64,
    /// Control period of the balance and walking controllers, s.
    pub control_period: f64,
    /// QuickStep solver iterations.
    pub iterations: u32,
    /// The rough ground's seed (0: the world file's).
    pub seed: u64,
    /// How far below its planned foothold a swinging foot goes on down
    /// looking for the ground, m.
    pub search_depth: f64,
    /// Which ODE stepper advances the world.
    pub solver: Solver,
    /// Foot–ground contact stiffness, N/m, and damping, N·s/m: turned into
    /// the contact's ERP and CFM for the `dt` in use, so the contact is the
    /// same spring and damper whatever the step.
    pub contact_stiffness: f64,
    pub contact_damping: f64,
    pub erp: f64,
    pub cfm: f64,
    /// Foot–ground friction coefficient.
    pub friction: f64,
    /// Joint P gain, 1/s; `None` keeps the robot file's `servo.kp`.
    pub kp: Option<f64>,
    /// Balance gains: the fraction of the CoG error the trunk target moves
    /// per control period (so they depend on `control_period`).
    pub kx: f64,
    pub ky: f64,
    /// `balance off` runs the standard gait: no balance controller.
    pub balance: bool,
    /// One phase transition, the default phase duration, s.
    pub transition: f64,
    /// Foot displacement per cycle, m.
    pub stride: f64,
    /// Walking direction, rad, counter-clockwise from +x (90 deg = forward).
    pub heading: f64,
    /// Swing height of a lifted foot, m.
    pub clearance: f64,
    /// Rotation of the body per cycle about the vertical, rad (CCW positive).
    pub turn: f64,
    /// Hold after the last walk before distance is measured, s.
    pub settle: f64,
    /// Static stability margin below which the checker warns, m.
    pub margin_warning: f64,
    /// External push on the trunk: force N, start time s (from the walk's
    /// start), duration s, direction rad (CCW from +x). Force 0 = no push.
    pub push: f64,
    pub push_at: f64,
    pub push_duration: f64,
    pub push_direction: f64,
    /// Robot description file (file level only), relative to the gait file.
    pub robot: Option<PathBuf>,
    /// The body's pose where a setting gives it (`body_height` etc.);
    /// what is not set follows the program's `pose` statements.
    pub body: BodyPose,
}

/// The trunk's pose over its footholds: height above the ground (m), roll,
/// pitch and yaw (rad). `None`: not given here (the robot's stance height,
/// level, facing its walk).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyPose {
    pub height: Option<f64>,
    pub roll: Option<f64>,
    pub pitch: Option<f64>,
    pub yaw: Option<f64>,
    /// The body's shift over its feet across (+x) and along (+y), m.
    pub x: Option<f64>,
    pub y: Option<f64>,
}

impl BodyPose {
    /// The settings' names of the pose's six values, in the order of
    /// [`BodyPose::values`].
    pub const NAMES: [&'static str; 6] = [
        "body_height",
        "body_roll",
        "body_pitch",
        "body_yaw",
        "body_x",
        "body_y",
    ];

    pub fn values(&self) -> [Option<f64>; 6] {
        [self.height, self.roll, self.pitch, self.yaw, self.x, self.y]
    }

    fn slot(&mut self, name: &str) -> Option<&mut Option<f64>> {
        Some(match name {
            "body_height" => &mut self.height,
            "body_roll" => &mut self.roll,
            "body_pitch" => &mut self.pitch,
            "body_yaw" => &mut self.yaw,
            "body_x" => &mut self.x,
            "body_y" => &mut self.y,
            _ => return None,
        })
    }

    /// The pose in full, what is not given here the stance's (its height,
    /// level, not shifted): height, roll, pitch, yaw, x, y.
    pub fn or_stance(&self, stance_height: f64) -> [f64; 6] {
        let v = self.values();
        std::array::from_fn(|i| v[i].unwrap_or(if i == 0 { stance_height } else { 0.0 }))
    }

    /// Each value given here, over `under`'s.
    pub fn over(&self, under: &BodyPose) -> BodyPose {
        BodyPose {
            height: self.height.or(under.height),
            roll: self.roll.or(under.roll),
            pitch: self.pitch.or(under.pitch),
            yaw: self.yaw.or(under.yaw),
            x: self.x.or(under.x),
            y: self.y.or(under.y),
        }
    }
}

/// Largest body roll, pitch or yaw a setting takes, rad (20°): under the
/// 45° at which a run calls the trunk fallen, with room for the walk's own
/// sway; the reach check refuses what the legs cannot do at smaller angles.
pub const MAX_BODY_ANGLE: f64 = 20.0 * std::f64::consts::PI / 180.0;
/// Largest body shift, m: a third of the hexapod's 150 mm half-width.
pub const MAX_BODY_SHIFT: f64 = 0.05;

impl Default for Settings {
    fn default() -> Self {
        Settings {
            dt: 0.005,
            control_period: 0.010,
            iterations: 20,
            seed: 0,
            search_depth: 0.03,
            solver: Solver::Exact,
            contact_stiffness: 2e6,
            contact_damping: 8000.0,
            erp: 0.2,
            cfm: 1e-5,
            friction: 1.0,
            kp: None,
            kx: 0.05,
            ky: 0.05,
            balance: true,
            transition: 0.5,
            stride: 0.030,
            heading: std::f64::consts::FRAC_PI_2,
            clearance: 0.025,
            turn: 0.0,
            settle: 1.5,
            margin_warning: 0.010,
            push: 0.0,
            push_at: 0.0,
            push_duration: 0.1,
            push_direction: 0.0,
            robot: None,
            body: BodyPose::default(),
        }
    }
}

/// ODE's two steppers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// `dWorldQuickStep`: iterative (projected Gauss–Seidel), `iterations` sweeps.
    Quick,
    /// `dWorldStep`: the exact big-matrix solver, the default (docs/PHYSICS.md).
    #[default]
    Exact,
}

impl Solver {
    pub const NAMES: &'static [&'static str] = &["quick", "exact"];

    pub fn name(self) -> &'static str {
        match self {
            Solver::Quick => "quick",
            Solver::Exact => "exact",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Quantity(Dim),
    /// A whole number ≥ 1.
    Count,
    Switch,
    Path,
    /// One of these words.
    Choice(&'static [&'static str]),
}

/// Where a setting may be written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    Anywhere,
    FileOnly,
}

/// One row of the settings table (also the source of docs/LANGUAGE.md's table).
pub struct Spec {
    pub name: &'static str,
    pub kind: Kind,
    pub scope: Scope,
    pub default: &'static str,
    pub about: &'static str,
}

use Kind::*;
pub const SPECS: &[Spec] = &[
    Spec { name: "transition", kind: Quantity(Dim::Time), scope: Scope::Anywhere, default: "0.5 s", about: "one phase transition; a phase without `for` takes one" },
    Spec { name: "stride", kind: Quantity(Dim::Length), scope: Scope::Anywhere, default: "30 mm", about: "foot displacement per cycle" },
    Spec { name: "heading", kind: Quantity(Dim::Angle), scope: Scope::Anywhere, default: "90 deg", about: "walking direction, counter-clockwise from +x (90 deg is forward)" },
    Spec { name: "clearance", kind: Quantity(Dim::Length), scope: Scope::Anywhere, default: "25 mm", about: "swing height of a lifted foot" },
    Spec { name: "search_depth", kind: Quantity(Dim::Length), scope: Scope::Anywhere, default: "30 mm", about: "how far below its planned foothold a foot that has not touched down at the end of its swing goes on down, looking for the ground" },
    Spec { name: "turn", kind: Quantity(Dim::Angle), scope: Scope::Anywhere, default: "0 deg", about: "body rotation per cycle, counter-clockwise positive" },
    Spec { name: "balance", kind: Switch, scope: Scope::Anywhere, default: "on", about: "`off` runs the standard gait, without the balance controller" },
    Spec { name: "kx", kind: Quantity(Dim::Number), scope: Scope::Anywhere, default: "0.05", about: "balance gain across (x): fraction of the CoG error corrected per control period, 0 to 1" },
    Spec { name: "ky", kind: Quantity(Dim::Number), scope: Scope::Anywhere, default: "0.05", about: "balance gain along (y), as kx" },
    Spec { name: "kp", kind: Quantity(Dim::Number), scope: Scope::Anywhere, default: "robot file", about: "the servos' P gain: 1/s for the ax12 and torque-speed models (unloaded velocity = kp x angle error), the firmware's gain for the identified ones (docs/ROBOTS.md)" },
    Spec { name: "dt", kind: Quantity(Dim::Time), scope: Scope::Anywhere, default: "5 ms", about: "physics step" },
    Spec { name: "control_period", kind: Quantity(Dim::Time), scope: Scope::Anywhere, default: "10 ms", about: "period of the balance and walking controllers, a whole number of dt" },
    Spec { name: "iterations", kind: Count, scope: Scope::Anywhere, default: "20", about: "QuickStep solver iterations (with `solver quick`)" },
    Spec { name: "solver", kind: Choice(Solver::NAMES), scope: Scope::Anywhere, default: "exact", about: "ODE stepper: `exact` (dWorldStep) or `quick` (QuickStep, `iterations` sweeps: faster per step, not converged on this robot; docs/PHYSICS.md)" },
    Spec { name: "contact_stiffness", kind: Quantity(Dim::Number), scope: Scope::Anywhere, default: "2e6", about: "foot-ground contact stiffness, N/m (ERP and CFM follow from it and dt)" },
    Spec { name: "contact_damping", kind: Quantity(Dim::Number), scope: Scope::Anywhere, default: "8000", about: "foot-ground contact damping, N s/m" },
    Spec { name: "erp", kind: Quantity(Dim::Number), scope: Scope::Anywhere, default: "0.2", about: "ODE error reduction parameter of the joints, above 0 and at most 1" },
    Spec { name: "cfm", kind: Quantity(Dim::Number), scope: Scope::Anywhere, default: "1e-5", about: "ODE constraint force mixing of the joints, 0 or more" },
    Spec { name: "seed", kind: Quantity(Dim::Number), scope: Scope::Anywhere, default: "0", about: "seed of the world's rough ground (0: the world file's own)" },
    Spec { name: "friction", kind: Quantity(Dim::Number), scope: Scope::Anywhere, default: "1.0", about: "foot-ground friction coefficient (a world's `friction` replaces it)" },
    Spec { name: "settle", kind: Quantity(Dim::Time), scope: Scope::Anywhere, default: "1.5 s", about: "all-feet-down hold after the walk, before the distance is measured" },
    Spec { name: "margin_warning", kind: Quantity(Dim::Length), scope: Scope::Anywhere, default: "10 mm", about: "warn when a phase's static stability margin is below this" },
    Spec { name: "push", kind: Quantity(Dim::Force), scope: Scope::Anywhere, default: "0 N", about: "external force on the trunk during the walk (0: none; with --plant, on the plant's)" },
    Spec { name: "push_at", kind: Quantity(Dim::Time), scope: Scope::Anywhere, default: "0 s", about: "when the push starts, from the walk's start" },
    Spec { name: "push_duration", kind: Quantity(Dim::Time), scope: Scope::Anywhere, default: "100 ms", about: "how long the push lasts" },
    Spec { name: "push_direction", kind: Quantity(Dim::Angle), scope: Scope::Anywhere, default: "0 deg", about: "direction of the push, counter-clockwise from +x" },
    Spec { name: "body_height", kind: Quantity(Dim::Length), scope: Scope::Anywhere, default: "robot file", about: "the body's height above the ground (the trunk's centre over its footholds' plane); more than 0 mm" },
    Spec { name: "body_roll", kind: Quantity(Dim::Angle), scope: Scope::Anywhere, default: "0 deg", about: "the body's roll about +x, as the trace's roll_deg: positive raises the front (+y); within 20 deg" },
    Spec { name: "body_pitch", kind: Quantity(Dim::Angle), scope: Scope::Anywhere, default: "0 deg", about: "the body's pitch about +y, as the trace's pitch_deg: positive lowers the right side (+x); within 20 deg" },
    Spec { name: "body_x", kind: Quantity(Dim::Length), scope: Scope::Anywhere, default: "0 mm", about: "the body's shift over its feet across (+x, to the right), within 50 mm: the balance controller holds the CoG this far off the support's centroid (with balance off, the trunk moves by it)" },
    Spec { name: "body_y", kind: Quantity(Dim::Length), scope: Scope::Anywhere, default: "0 mm", about: "the body's shift along (+y, forward), within 50 mm, as body_x" },
    Spec { name: "body_yaw", kind: Quantity(Dim::Angle), scope: Scope::Anywhere, default: "0 deg", about: "the body's yaw over its feet, counter-clockwise positive, within 20 deg" },
    Spec { name: "robot", kind: Path, scope: Scope::FileOnly, default: "built-in hexapod", about: "robot description file, relative to this gait file" },
];

pub fn spec(name: &str) -> Option<&'static Spec> {
    SPECS.iter().find(|s| s.name == name)
}

/// A quantity's value in SI units, checked against `dim`.
pub fn quantity_si(q: &super::ast::Quantity, dim: Dim, what: &str) -> Result<f64, Diagnostic> {
    if !q.value.is_finite() {
        return Err(Diagnostic::error(
            q.span,
            format!("{what}: the number is too large"),
        ));
    }
    match (&q.unit, dim) {
        (None, Dim::Number) => Ok(q.value),
        (None, d) => Err(
            Diagnostic::error(q.span, format!("{what} needs a unit: {}", d.units()))
                .label(format!("{d} without a unit"))
                .help(format!(
                    "write e.g. `{} {}`",
                    readable(q.value),
                    first_unit(d)
                )),
        ),
        (Some(u), d) => match units::lookup(&u.node) {
            None => Err(
                Diagnostic::error(u.span, format!("unknown unit `{}`", u.node))
                    .help(format!("{what} is {d}: use {}", d.units())),
            ),
            Some((_, _)) if d == Dim::Number => Err(Diagnostic::error(
                u.span,
                format!("{what} is a plain number, it takes no unit"),
            )
            .help(format!("write `{}`", q.value))),
            Some((got, factor)) if got == d => Ok(q.value * factor),
            Some((got, _)) => Err(Diagnostic::error(
                q.span,
                format!("{what} must be {d}, but `{}` is {got}", u.node),
            )
            .label(format!("{got}"))
            .help(format!("use {}", d.units()))),
        },
    }
}

fn first_unit(d: Dim) -> &'static str {
    match d {
        Dim::Length => "mm",
        Dim::Angle => "deg",
        Dim::Time => "s",
        Dim::Force => "N",
        Dim::Number => "",
    }
}

impl Settings {
    /// Applies one setting as written, checking its name, kind and range.
    pub fn apply(&mut self, s: &Setting, at_file_level: bool) -> Result<(), Diagnostic> {
        let name = s.name.node.as_str();
        let Some(spec) = spec(name) else {
            let mut d = Diagnostic::error(s.name.span, format!("unknown setting `{name}`"))
                .label("not a setting");
            if let Some(m) = did_you_mean(name, SPECS.iter().map(|s| s.name)) {
                d = d.help(format!("did you mean `{m}`?"));
            }
            return Err(d);
        };
        if spec.scope == Scope::FileOnly && !at_file_level {
            return Err(Diagnostic::error(
                s.span,
                format!("`{name}` can only be set at file level, outside gait blocks"),
            ));
        }
        let vspan = s.value.span;
        let what = format!("`{name}`");
        match (&s.value.node, spec.kind) {
            (Value::Switch(on), Kind::Switch) => {
                self.balance = *on;
                Ok(())
            }
            (Value::Word(w), Kind::Choice(names)) if names.contains(&w.as_str()) => {
                self.solver = if w == "exact" {
                    Solver::Exact
                } else {
                    Solver::Quick
                };
                Ok(())
            }
            (Value::Text(t), Kind::Path) => {
                self.robot = Some(PathBuf::from(t));
                Ok(())
            }
            (Value::Quantity(q), Kind::Count) => {
                let v = quantity_si(q, Dim::Number, &what)?;
                if v.fract() != 0.0 || !(1.0..=1000.0).contains(&v) {
                    return Err(Diagnostic::error(
                        vspan,
                        format!(
                            "{what} must be a whole number from 1 to 1000, got {}",
                            readable(v)
                        ),
                    ));
                }
                self.iterations = v as u32;
                Ok(())
            }
            (Value::Quantity(q), Kind::Quantity(dim)) => {
                let v = quantity_si(q, dim, &what)?;
                self.set_number(name, v, vspan)
            }
            (_, kind) => Err(Diagnostic::error(
                vspan,
                format!("{what} takes {}", kind_text(kind)),
            )),
        }
    }

    fn set_number(&mut self, name: &str, v: f64, span: Span) -> Result<(), Diagnostic> {
        let range_err = |rule: &str| Diagnostic::error(span, format!("`{name}` {rule}"));
        let positive = |v: f64| {
            if v > 0.0 {
                Ok(v)
            } else {
                Err(range_err(&format!(
                    "must be above zero, got {}",
                    shown(name, v)
                )))
            }
        };
        let non_negative = |v: f64| {
            if v >= 0.0 {
                Ok(v)
            } else {
                Err(range_err(&format!(
                    "must not be negative, got {}",
                    shown(name, v)
                )))
            }
        };
        match name {
            "transition" => self.transition = positive(v)?,
            "stride" => self.stride = non_negative(v)?,
            "heading" => self.heading = v,
            "clearance" => self.clearance = non_negative(v)?,
            "turn" => self.turn = v,
            "kx" | "ky" => {
                if !(0.0..=1.0).contains(&v) {
                    return Err(range_err(&format!(
                        "must be from 0 to 1 (a fraction per control period), got {}",
                        readable(v)
                    )));
                }
                if name == "kx" {
                    self.kx = v
                } else {
                    self.ky = v
                }
            }
            "kp" => self.kp = Some(positive(v)?),
            "dt" => self.dt = positive(v)?,
            "control_period" => self.control_period = positive(v)?,
            "erp" => {
                if !(v > 0.0 && v <= 1.0) {
                    return Err(range_err(&format!(
                        "must be above 0 and at most 1, got {}",
                        readable(v)
                    )));
                }
                self.erp = v
            }
            "cfm" => self.cfm = non_negative(v)?,
            "contact_stiffness" => self.contact_stiffness = positive(v)?,
            "contact_damping" => self.contact_damping = non_negative(v)?,
            "friction" => self.friction = non_negative(v)?,
            "search_depth" => self.search_depth = non_negative(v)?,
            "seed" => {
                if v.fract() != 0.0 || !(0.0..=9.0e15).contains(&v) {
                    return Err(range_err(&format!(
                        "must be a whole number from 0 to 9e15, got {}",
                        readable(v)
                    )));
                }
                self.seed = v as u64
            }
            "settle" => self.settle = non_negative(v)?,
            "margin_warning" => self.margin_warning = non_negative(v)?,
            "push" => self.push = non_negative(v)?,
            "push_at" => self.push_at = non_negative(v)?,
            "push_duration" => self.push_duration = positive(v)?,
            "push_direction" => self.push_direction = v,
            "body_height" => self.body.height = Some(positive(v)?),
            body if body.starts_with("body_") => {
                let (limit, limit_shown) = match body {
                    "body_x" | "body_y" => (MAX_BODY_SHIFT, "50 mm"),
                    _ => (MAX_BODY_ANGLE, "20 deg"),
                };
                if v.is_nan() || v.abs() > limit {
                    return Err(range_err(&format!(
                        "must be within {limit_shown} either way, got {}",
                        shown(name, v)
                    )));
                }
                if let Some(slot) = self.body.slot(body) {
                    *slot = Some(v);
                }
            }
            other => unreachable!("settings table and set_number disagree on `{other}`"),
        }
        Ok(())
    }

    /// A number setting's value in SI units, by name (`None` for a setting
    /// that is not a number, or `kp` and `body_height` left to the robot
    /// file).
    pub fn number(&self, name: &str) -> Option<f64> {
        Some(match name {
            "transition" => self.transition,
            "stride" => self.stride,
            "heading" => self.heading,
            "clearance" => self.clearance,
            "turn" => self.turn,
            "kx" => self.kx,
            "ky" => self.ky,
            "kp" => self.kp?,
            "dt" => self.dt,
            "control_period" => self.control_period,
            "erp" => self.erp,
            "cfm" => self.cfm,
            "contact_stiffness" => self.contact_stiffness,
            "contact_damping" => self.contact_damping,
            "friction" => self.friction,
            "search_depth" => self.search_depth,
            "seed" => self.seed as f64,
            "settle" => self.settle,
            "margin_warning" => self.margin_warning,
            "push" => self.push,
            "push_at" => self.push_at,
            "push_duration" => self.push_duration,
            "push_direction" => self.push_direction,
            "body_height" => self.body.height?,
            "body_roll" => self.body.roll.unwrap_or(0.0),
            "body_pitch" => self.body.pitch.unwrap_or(0.0),
            "body_yaw" => self.body.yaw.unwrap_or(0.0),
            "body_x" => self.body.x.unwrap_or(0.0),
            "body_y" => self.body.y.unwrap_or(0.0),
            _ => return None,
        })
    }

    /// Checks between settings, once all are applied: the control period is
    /// a whole number of physics steps.
    pub fn check_consistency(&self, span: Span) -> Result<(), Diagnostic> {
        let ratio = self.control_period / self.dt;
        if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-6 {
            return Err(Diagnostic::error(
                span,
                format!(
                    "`control_period` ({} ms) must be a whole number of `dt` steps ({} ms)",
                    readable(self.control_period * 1e3),
                    readable(self.dt * 1e3)
                ),
            ));
        }
        Ok(())
    }

    /// Effective balance gains (zero when balance is off).
    pub fn gains(&self) -> (f64, f64) {
        if self.balance {
            (self.kx, self.ky)
        } else {
            (0.0, 0.0)
        }
    }

    /// Physics steps per control period.
    pub fn steps_per_period(&self) -> u32 {
        (self.control_period / self.dt).round().max(1.0) as u32
    }
}

fn shown(name: &str, v: f64) -> String {
    match spec(name).map(|s| s.kind) {
        Some(Kind::Quantity(Dim::Length)) => format!("{} mm", readable(v * 1e3)),
        Some(Kind::Quantity(Dim::Time)) => format!("{} s", readable(v)),
        // Rounded past the degrees-radians round trip's last bits (30 deg
        // came back as 29.999999999999996).
        Some(Kind::Quantity(Dim::Angle)) => {
            format!("{} deg", readable((v.to_degrees() * 1e9).round() / 1e9))
        }
        Some(Kind::Quantity(Dim::Force)) => format!("{} N", readable(v)),
        _ => readable(v).to_string(),
    }
}

fn kind_text(kind: Kind) -> String {
    match kind {
        Kind::Quantity(Dim::Number) => "a plain number".into(),
        Kind::Quantity(d) => format!("{d} ({})", d.units()),
        Kind::Count => "a whole number".into(),
        Kind::Switch => "`on` or `off`".into(),
        Kind::Path => "a quoted path like \"robots/hexapod.toml\"".into(),
        Kind::Choice(names) => {
            let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
            format!("one of {}", quoted.join(", "))
        }
    }
}
