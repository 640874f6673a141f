//! A servo's law as ODE's hinge motor row.
//!
//! Both laws are a damper on the joint's rate: the torque-speed line is
//! τ = D·(ω_cmd − ω), and the voltage law's τ = kt·(duty·vin − kt·ω)/R is
//! D·(vin·duty/kt − ω) with D = kt²/R. ODE's hinge motor is a damper when
//! its row is softened by a constraint force mixing of 1/D: it pulls the
//! rate towards its `Vel` with a torque proportional to the rate error, at
//! most `FMax`, solved implicitly with the rest of the step. The viscous
//! friction b·ω merges into the same row exactly: D·(v − ω) − b·ω =
//! (D + b)·(D·v/(D + b) − ω). The Coulomb friction is a row of its own
//! (`ode::Sim::add_friction`), and the armature is inertia of the link the
//! joint turns (`ode::Mass::with_axis_inertia`): docs/PHYSICS.md.

use crate::robot::actuator::{Dc, Law};
use crate::robot::description::Servo;

/// The speed over which the merged Coulomb friction rises to its full
/// torque, rad/s (tanh(1) = 76 % of it at this speed): well below the
/// joints' speeds in a walk (0.1–5 rad/s), so the friction is Coulomb's
/// wherever the joint moves; docs/PHYSICS.md measures it against a row of
/// its own.
pub const STICTION_RAD_S: f64 = 0.01;

/// The servo's own row in a step, before friction: a damper of `damping`
/// towards `vel`, at most `fmax`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    pub vel: f64,
    pub fmax: f64,
    pub damping: f64,
}

/// One step's motor row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// ODE's `Vel`, rad/s, the damping, N·m·s/rad (`Cfm` = 1/damping),
    /// and `FMax`, N·m.
    pub vel: f64,
    pub damping: f64,
    pub fmax: f64,
}

/// A servo's law in the motor row's terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoRow {
    law: Law,
    /// The row's damping, N·m·s/rad: the back-EMF's and the viscous
    /// friction's (CFM = 1 / damping).
    pub damping: f64,
    /// The viscous friction, N·m·s/rad (part of `damping`).
    viscous: f64,
    /// The torque at rest at full command, N·m.
    pub stall: f64,
    /// A speed limit on the command, rad/s (the AX-12's moving speed, or
    /// the torque-speed line's no-load speed).
    vmax: f64,
    /// The motor's torque constant (N·m/A) and winding resistance (Ω), for
    /// the electrical energy.
    pub electrical: (f64, f64),
    /// The rotor's inertia at the joint, kg·m², and the Coulomb friction, N·m.
    pub armature: f64,
    pub friction: f64,
}

impl ServoRow {
    /// A DC law's row, with no speed limit on its command.
    pub fn dc(dc: Dc) -> ServoRow {
        ServoRow {
            law: Law::Dc(dc),
            damping: dc.back_emf_damping() + dc.viscous,
            viscous: dc.viscous,
            stall: dc.stall_torque(),
            vmax: f64::INFINITY,
            electrical: (dc.kt, dc.r),
            armature: dc.armature,
            friction: dc.friction,
        }
    }

    pub fn of(servo: &Servo) -> ServoRow {
        let law = servo.law();
        match law {
            Law::TorqueSpeed { stall, damping } => ServoRow {
                law,
                damping,
                viscous: 0.0,
                stall,
                vmax: servo.max_speed(),
                electrical: servo.electrical(),
                armature: 0.0,
                friction: 0.0,
            },
            Law::Dc(dc) => ServoRow {
                vmax: servo
                    .moving_speed_rpm
                    .map_or(f64::INFINITY, |rpm| rpm * std::f64::consts::TAU / 60.0),
                ..ServoRow::dc(dc)
            },
        }
    }

    /// The servo's row for a P gain `kp` and an error of `error` rad: its
    /// velocity goal, damping and torque limit with nothing limiting it
    /// further. The P loop is explicit, on the error at the step's start,
    /// as the engine's always was; on the pendulum bench that costs 0.55°
    /// at 5 ms and 0.08° at 1 ms (docs/PHYSICS.md).
    pub fn goal(&self, kp: f64, error: f64) -> Goal {
        match self.law {
            Law::TorqueSpeed { stall, .. } => Goal {
                vel: (kp * error).clamp(-self.vmax, self.vmax),
                fmax: stall,
                damping: self.damping,
            },
            Law::Dc(dc) => {
                let v = (dc.duty(kp, error) * dc.vin / dc.kt).clamp(-self.vmax, self.vmax);
                Goal {
                    vel: v * dc.back_emf_damping() / self.damping,
                    fmax: 2.0 * self.stall,
                    damping: self.damping,
                }
            }
        }
    }

    /// The motor row for the servo's goal `vel` and torque limit `fmax`
    /// (from [`ServoRow::goal`], limited further by compliance or a fault)
    /// at the joint's rate `w` at the step's start.
    ///
    /// The Coulomb friction merges into the row, linearised: it is
    /// F(ω) = −fc·tanh(ω/ωs), a Coulomb torque smoothed over
    /// ωs = [`STICTION_RAD_S`], and over the step F(ω⁺) ≈ F(ω) − k·(ω⁺ − ω)
    /// with k = −F′(ω), so the row is the damper D·(v − ω⁺) + F(ω⁺) =
    /// (D + k)·(v′ − ω⁺), solved implicitly with the step like the servo's
    /// own damper; no row of its own. At rest k = fc/ωs holds the joint as
    /// stiction does: a load below fc creeps at less than ωs. A servo of no
    /// torque (limp) keeps its gearbox's friction: the row is the friction's
    /// alone. Under a finite torque limit (compliance, a weak servo) the
    /// limit bounds the motor and the friction together.
    pub fn row(&self, goal: Goal, w: f64) -> Row {
        let fc = self.friction;
        if fc == 0.0 {
            return Row {
                vel: goal.vel,
                damping: goal.damping,
                fmax: goal.fmax,
            };
        }
        let x = w / STICTION_RAD_S;
        let k = fc / STICTION_RAD_S / x.cosh().powi(2);
        let friction = k * w - fc * x.tanh();
        if goal.fmax == 0.0 {
            // The friction's row alone: at speed its slope k vanishes
            // (cosh² grows without bound), so it is held to a floor that
            // keeps the row's CFM finite; the floor's own damping is a
            // millionth of the friction's at rest.
            // Bounded by the friction itself: no friction gives more (an
            // unbounded row let ODE's solver diverge on a limp leg).
            let k = k.max(fc / STICTION_RAD_S * 1e-6);
            return Row {
                vel: w - fc * x.tanh() / k,
                damping: k,
                fmax: fc,
            };
        }
        let damping = goal.damping + k;
        Row {
            vel: (goal.damping * goal.vel + friction) / damping,
            damping,
            fmax: goal.fmax,
        }
    }

    /// The motor's torque (not the friction's) for the servo's `goal` at
    /// the rate `w`: what the solver enforced on the servo's row, less its
    /// viscous friction. (A row of no torque is no row: ODE drops it, and
    /// its viscous part.)
    pub fn torque(&self, goal: Goal, w: f64) -> f64 {
        if goal.fmax == 0.0 {
            return 0.0;
        }
        (goal.damping * (goal.vel - w)).clamp(-goal.fmax, goal.fmax) + self.viscous * w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::actuator::{named, Law};

    fn mx64() -> ServoRow {
        match named("mx64", 0.0, 1.0, 0.0) {
            Some(Law::Dc(dc)) => ServoRow::dc(dc),
            other => panic!("mx64 is a DC model, got {other:?}"),
        }
    }

    /// The torque a row gives at the rate `w` it starts the step at.
    fn force(r: &Row, w: f64) -> f64 {
        (r.damping * (r.vel - w)).clamp(-r.fmax, r.fmax)
    }

    /// Found by a plant world of six limp legs: a limp servo's row is its
    /// friction's alone, and at speed the linearised friction's slope
    /// vanished, so the row's velocity was 0/0 and ODE aborted on a NaN.
    /// Now the row is finite at any speed and resists with the Coulomb
    /// torque (to 0.1 %).
    #[test]
    fn a_limp_servos_friction_row_is_finite_at_any_speed() {
        let servo = mx64();
        let limp = Goal {
            fmax: 0.0,
            ..servo.goal(20.0, 0.0)
        };
        for w in [0.0, 1e-3, 0.5, 30.0, 1e3, 1e6, -1e6] {
            let r = servo.row(limp, w);
            assert!(
                r.vel.is_finite() && r.damping.is_finite() && r.damping > 0.0,
                "{w}: {r:?}"
            );
            if w.abs() >= 0.5 {
                let f = force(&r, w);
                assert!(
                    (f + servo.friction * w.signum()).abs() < 1e-3 * servo.friction,
                    "{w}: {f}"
                );
            }
        }
    }

    /// Merged into a driving servo's row, the friction takes fc off the
    /// motor's torque when the joint moves, and nothing at rest with no
    /// command.
    #[test]
    fn merged_friction_takes_the_coulomb_torque_off_a_moving_joint() {
        let servo = mx64();
        let goal = servo.goal(32.0, 0.1);
        let w = 2.0;
        let motor = servo.torque(goal, w) - servo.viscous * w;
        let merged = force(&servo.row(goal, w), w);
        assert!(
            (merged - (motor - servo.friction)).abs() < 1e-9,
            "{merged} vs {motor}"
        );
        let rest = servo.row(servo.goal(32.0, 0.0), 0.0);
        assert_eq!(force(&rest, 0.0), 0.0);
    }
}
