//! The pendulum bench: one servo swinging a mass on an arm along a goal
//! trajectory, in ODE with the engine's own servo row (sim/servo_row.rs), the
//! way Rhoban's BAM identifies servos (arXiv 2410.08650): 0.567 kg at
//! 0.105 m, a 1 Hz sine of ±1 rad. `examples/pendulum.rs` prints it as
//! CSV; `tests/it/pendulum.rs` checks it against the equations integrated
//! by RK4.

use ode::{Mass, OdeError, Param, Sim, Solver, WorldConfig};

use super::servo_row::ServoRow;
use crate::robot::actuator::Dc;
use crate::robot::GRAVITY;

/// The bob's radius, m: a sphere of the bench's mass, its own inertia
/// (2/5·m·r², 0.4 % of m·l² at the bench's) part of the pendulum's.
pub const BOB_RADIUS_M: f64 = 0.01;

/// A bench run: the pendulum, the servo's gain and the goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pendulum {
    pub mass_kg: f64,
    pub length_m: f64,
    /// The servo's P gain (BAM's firmware kp).
    pub kp: f64,
    /// Goal: amplitude × sin(2π·frequency·t), rad.
    pub amplitude_rad: f64,
    pub frequency_hz: f64,
    pub duration_s: f64,
    /// Physics step, s.
    pub dt: f64,
    pub solver: Solver,
    /// The Coulomb friction as a row of its own (ODE's angular motor at
    /// zero velocity, `FMax` = the friction) instead of merged into the
    /// servo's row.
    pub friction_row: bool,
}

impl Default for Pendulum {
    /// BAM's bench, at the engine's default step and solver.
    fn default() -> Self {
        Pendulum {
            mass_kg: 0.567,
            length_m: 0.105,
            kp: 32.0,
            amplitude_rad: 1.0,
            frequency_hz: 1.0,
            duration_s: 5.0,
            dt: 0.005,
            solver: Solver::Exact,
            friction_row: false,
        }
    }
}

impl Pendulum {
    /// The goal at `t`, rad.
    pub fn goal(&self, t: f64) -> f64 {
        self.amplitude_rad * (std::f64::consts::TAU * self.frequency_hz * t).sin()
    }

    /// The pendulum's inertia about the hinge without the armature, kg·m².
    pub fn inertia(&self) -> f64 {
        self.mass_kg * (self.length_m.powi(2) + 0.4 * BOB_RADIUS_M.powi(2))
    }
}

/// One step's state: time, goal, angle (0 hanging down), rate, and the
/// motor's torque over the step (not the friction's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub goal: f64,
    pub q: f64,
    pub w: f64,
    pub torque: f64,
}

/// Runs the bench for the servo `dc`, from rest hanging down: a sample at
/// t = 0 and after each step.
pub fn run(p: &Pendulum, dc: Dc) -> Result<Vec<Sample>, OdeError> {
    let cfg = WorldConfig {
        gravity: [0.0, 0.0, -GRAVITY],
        ..WorldConfig::default()
    };
    let mut sim = Sim::new(&cfg, p.solver)?;
    let mut servo = ServoRow::dc(dc);
    // The hinge turns about x; the bob hangs at −z.
    let mass =
        Mass::sphere(p.mass_kg, BOB_RADIUS_M).with_axis_inertia([1.0, 0.0, 0.0], dc.armature);
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let bob = sim.add_body([0.0, 0.0, -p.length_m], identity, &mass);
    let hinge = sim.add_hinge(bob, None, [0.0; 3], [1.0, 0.0, 0.0]);
    sim.set_hinge_param(hinge, Param::Cfm, 1.0 / servo.damping);
    if p.friction_row {
        sim.add_friction(hinge, servo.friction);
        servo.friction = 0.0;
    }
    let steps = (p.duration_s / p.dt).round() as usize;
    let mut out = Vec::with_capacity(steps + 1);
    out.push(Sample {
        t: 0.0,
        goal: p.goal(0.0),
        q: 0.0,
        w: 0.0,
        torque: 0.0,
    });
    for k in 0..steps {
        let t = k as f64 * p.dt;
        let (q, w) = (sim.hinge_angle(hinge), sim.hinge_rate(hinge));
        let goal = servo.goal(p.kp, p.goal(t) - q);
        let row = servo.row(goal, w);
        sim.set_hinge_param(hinge, Param::Vel, row.vel);
        sim.set_hinge_param(hinge, Param::Cfm, 1.0 / row.damping);
        sim.set_hinge_param(hinge, Param::FMax, row.fmax);
        sim.step(p.dt)?;
        let w = sim.hinge_rate(hinge);
        let t = (k + 1) as f64 * p.dt;
        out.push(Sample {
            t,
            goal: p.goal(t),
            q: sim.hinge_angle(hinge),
            w,
            torque: servo.torque(goal, w),
        });
    }
    Ok(out)
}
