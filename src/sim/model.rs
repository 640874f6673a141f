//! The ODE model of a robot description: a trunk box, six legs of coxa,
//! femur and tibia bodies on hinges with limits, foot spheres, a ground plane,
//! and the 18 discrete P joint controllers that drive the hinge motors.
//!
//! The model is built in the stance pose, so ODE's hinge angle is zero there;
//! the kinematic angle is ODE's plus that build angle (`offset`).

use nalgebra::{Matrix3, Rotation3, Vector3};
use ode::{Body, Geom, Joint, Mass, OdeError, Param, Sim, Solver, Surface, WorldConfig};

use crate::world::{FaultKind, World};

use super::ground::add_ground;

use crate::robot::description::{Link, Robot};
use crate::robot::JointAngles;
use crate::seam::ImuInput;

use super::servo_row::{Goal, ServoRow};

/// Physics settings of a run (the language's `dt`, `erp`, `cfm`, … settings).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Physics step, s.
    pub dt: f64,
    pub solver: Solver,
    pub iterations: u32,
    pub erp: f64,
    pub cfm: f64,
    /// Foot–ground and trunk–ground friction coefficient.
    pub mu: f64,
    /// Foot–ground contact stiffness, N/m, and damping, N·s/m (ERP and CFM
    /// follow from them and `dt`: [`contact_surface`]).
    pub contact_stiffness: f64,
    pub contact_damping: f64,
    /// Joint P gain, 1/s (`None`: the robot file's `servo.kp`).
    pub kp: Option<f64>,
    /// Height the feet start above the ground, m, so the robot settles onto them.
    pub drop_height: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            dt: 0.005,
            solver: Solver::Exact,
            iterations: 20,
            erp: 0.2,
            cfm: 1e-5,
            mu: 1.0,
            contact_stiffness: 2e6,
            contact_damping: 8000.0,
            kp: None,
            drop_height: 0.002,
        }
    }
}

/// Number of rigid bodies: trunk + 6 × 3 segments.
pub const BODIES: usize = 19;

/// A robot in an ODE world standing on a plane.
///
/// Indices: `leg` 0–5 is leg number `leg + 1`; `joint` 0 coxa, 1 femur, 2 tibia.
pub struct Model {
    sim: Sim,
    trunk: Body,
    segments: [[Body; 3]; 6],
    joints: [[Joint; 3]; 6],
    feet: [Geom; 6],
    /// The ground's geoms are the first this many (static: plane, boxes,
    /// heightfield).
    ground_geoms: usize,
    trunk_geom: Geom,
    /// The world's payload, welded to the trunk, and its mass.
    payload: Option<(Body, f64)>,
    /// The world's plant faults, per leg and joint.
    faults: [[Option<FaultKind>; 3]; 6],
    /// Kinematic angle at ODE angle zero (the build pose), rad.
    offset: JointAngles,
    masses: [f64; BODIES],
    total_mass: f64,
    kp: f64,
    /// The servos' law as the hinge motors' rows.
    servo: ServoRow,
    /// Each servo's row in the current step.
    goal: [[Goal; 3]; 6],
    /// The servos' compliance, if the robot file models it.
    compliance: Option<ServoCompliance>,
    surface: Surface,
    dt: f64,
    contact: [bool; 6],
    trunk_contact: bool,
    work: Work,
    /// The world's gravity, m/s² (turned by step 1's inclination).
    gravity: Vector3<f64>,
    /// Joints whose servo's torque is off (limp), and whether any ever was
    /// (from then on every step sets every motor's torque limit).
    torque_off: [[bool; 3]; 6],
    torque_switched: bool,
}

/// An AX-12's compliance in the model's units: the motor's torque limit is
/// `stall · clamp((|error| − margin) / slope, punch, 1)`, so a loaded joint
/// gives way until the torque it may use carries the load.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ServoCompliance {
    /// rad
    margin: f64,
    /// rad
    slope: f64,
    /// Share of the stall torque at the margin's edge.
    punch: f64,
    /// N·m
    stall: f64,
}

/// Rotation whose columns are the body axes: x along `along`, y along `hinge`.
fn frame(along: Vector3<f64>, hinge: Vector3<f64>) -> [[f64; 3]; 3] {
    let x = along.normalize();
    let y = (hinge - x * x.dot(&hinge)).normalize();
    let z = x.cross(&y);
    let m = Matrix3::from_columns(&[x, y, z]);
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

fn link_mass(s: &Link) -> Mass {
    Mass::solid_box(s.mass_kg, s.length_m, s.width_m, s.width_m)
}

/// The AX-12's compliance in the joint's units, if the robot file sets it.
fn compliance_of(robot: &Robot) -> Option<ServoCompliance> {
    robot.servo.compliance.map(|c| {
        let tick = robot.servo.range_deg.to_radians() / f64::from(robot.servo.ticks);
        ServoCompliance {
            margin: f64::from(c.margin_ticks) * tick,
            slope: f64::from(c.slope_ticks) * tick,
            punch: f64::from(c.punch) / 1023.0,
            stall: robot.servo.stall_torque_nm,
        }
    })
}

/// Each body's mass, kg: the trunk, then per leg its coxa, femur, tibia.
fn body_masses(robot: &Robot) -> [f64; BODIES] {
    let mut masses = [0.0; BODIES];
    masses[0] = robot.trunk.mass_kg;
    for leg in 0..6 {
        for j in 0..3 {
            masses[1 + 3 * leg + j] = robot.link(leg as u8 + 1, j).mass_kg;
        }
    }
    masses
}

/// The contact's ERP and CFM for a spring of `stiffness` N/m and a damper of
/// `damping` N·s/m over a step of `dt` s (the ODE manual's recipe: ERP =
/// h·k / (h·k + c), CFM = 1 / (h·k + c)), so the contact is the same whatever
/// the step.
pub fn contact_surface(stiffness: f64, damping: f64, dt: f64, mu: f64) -> Surface {
    let hk = dt * stiffness;
    Surface {
        mu,
        soft_erp: hk / (hk + damping),
        soft_cfm: 1.0 / (hk + damping),
    }
}

/// The six legs' bodies, hinges and feet, built in the stance pose.
struct Legs {
    segments: [[Body; 3]; 6],
    joints: [[Joint; 3]; 6],
    feet: [Geom; 6],
    /// Kinematic angle at ODE angle zero (the build pose), rad.
    offset: JointAngles,
}

/// Adds the legs to `sim` on the trunk at `trunk_pos`: per leg a coxa,
/// femur and tibia (with the servo's armature about each hinge), the hinges
/// with their limits and motor rows, and the foot sphere.
fn add_legs(
    sim: &mut Sim,
    robot: &Robot,
    trunk: Body,
    trunk_pos: Vector3<f64>,
    servo: &ServoRow,
) -> Legs {
    let mut segments = [[trunk; 3]; 6];
    let mut joints = [[None; 3]; 6];
    let mut feet = [None; 6];
    let mut offset = [[0.0; 3]; 6];
    for leg in 0..6 {
        let g = robot.leg_geometry(leg as u8 + 1);
        let foot = robot.stance_foot(leg as u8 + 1);
        // Validated at load: the stance is reachable.
        let q = g.inverse(foot).unwrap_or_else(|u| u.clamped);
        offset[leg] = q;
        let [hip, knee, tip] = g.joints(q);
        let mount = trunk_pos + g.mount;
        let (hip, knee, tip) = (trunk_pos + hip, trunk_pos + knee, trunk_pos + tip);
        // Positive rotation about this axis lifts the femur and tibia.
        let lift_axis = g.lift_axis(q[0]);
        let ends = [(mount, hip), (hip, knee), (knee, tip)];
        let mut parent = trunk;
        for (j, (from, to)) in ends.into_iter().enumerate() {
            let axis = if j == 0 { g.up() } else { lift_axis };
            let rot = frame(to - from, lift_axis);
            // The servo's rotor turns with the link it drives: its
            // inertia about the hinge is the link's (sim/servo_row.rs).
            let local = Matrix3::from(rot).transpose() * axis;
            let mass = link_mass(robot.link(leg as u8 + 1, j))
                .with_axis_inertia(arr(local), servo.armature);
            let body = sim.add_body(arr((from + to) / 2.0), rot, &mass);
            let joint = sim.add_hinge(body, Some(parent), arr(from), arr(axis));
            let (lo, hi) = g.limits[j];
            sim.set_hinge_param(joint, Param::LoStop, lo - q[j]);
            sim.set_hinge_param(joint, Param::HiStop, hi - q[j]);
            sim.set_hinge_param(joint, Param::FMax, servo.goal(0.0, 0.0).fmax);
            // The motor row as a damper of `damping` N·m·s/rad towards
            // the servo law's velocity (ODE: CFM = 1 / damping).
            sim.set_hinge_param(joint, Param::Cfm, 1.0 / servo.damping);
            segments[leg][j] = body;
            joints[leg][j] = Some(joint);
            parent = body;
        }
        let tibia_half = g.tibia / 2.0;
        feet[leg] = Some(sim.add_sphere(
            robot.foot.radius_m,
            segments[leg][2],
            [tibia_half, 0.0, 0.0],
        ));
    }
    Legs {
        segments,
        joints: joints.map(|leg| leg.map(|j| j.expect("every joint was made above"))),
        feet: feet.map(|f| f.expect("every foot was made above")),
        offset,
    }
}

/// The servos' work so far, J: mechanical Σ∫|τ·ω| (absolute) and
/// Σ∫max(τ·ω, 0) (positive), and electrical Σ∫max(I²R + τ·ω, 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Work {
    pub absolute: f64,
    pub positive: f64,
    pub electrical: f64,
}

impl std::ops::Sub for Work {
    type Output = Work;
    fn sub(self, o: Work) -> Work {
        Work {
            absolute: self.absolute - o.absolute,
            positive: self.positive - o.positive,
            electrical: self.electrical - o.electrical,
        }
    }
}

fn arr(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl Model {
    /// Builds the robot in its stance on the flat floor, feet
    /// `settings.drop_height` above it.
    pub fn build(robot: &Robot, settings: &SimSettings) -> Result<Model, OdeError> {
        Model::build_in(robot, settings, &World::flat())
    }

    /// Builds the robot in its stance in `world`, at the origin, feet
    /// `settings.drop_height` above the ground there.
    pub fn build_in(
        robot: &Robot,
        settings: &SimSettings,
        world: &World,
    ) -> Result<Model, OdeError> {
        let cfg = WorldConfig {
            erp: settings.erp,
            cfm: settings.cfm,
            quickstep_iterations: settings.iterations,
            gravity: [0.0, 0.0, -crate::robot::GRAVITY],
            ..WorldConfig::default()
        };
        let mut sim = Sim::new(&cfg, settings.solver)?;
        let ground_geoms = add_ground(&mut sim, world)?;
        // Above the highest ground under a foot (on a slope, the uphill feet
        // would otherwise be built inside it), so the robot drops onto its feet.
        let under_feet = (1..=6u8)
            .map(|n| {
                let f = robot.stance_foot(n);
                world.height(f.x, f.y)
            })
            .fold(world.height(0.0, 0.0), f64::max);
        let h = robot.stance.trunk_height_m + settings.drop_height + under_feet;
        let trunk_pos = Vector3::new(0.0, 0.0, h);
        let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let t = &robot.trunk;
        let trunk = sim.add_body(
            arr(trunk_pos),
            identity,
            &Mass::solid_box(t.mass_kg, t.size_m[0], t.size_m[1], t.size_m[2]),
        );
        let trunk_geom = sim.add_box(t.size_m, trunk, [0.0; 3]);

        let servo = ServoRow::of(&robot.servo);
        let legs = add_legs(&mut sim, robot, trunk, trunk_pos, &servo);
        let Legs {
            segments,
            joints,
            feet,
            offset,
        } = legs;
        let payload = world.payload.filter(|p| p.mass_kg > 0.0).map(|p| {
            let side = 0.04;
            let at = trunk_pos + Vector3::from(p.position_m);
            let body = sim.add_body(
                arr(at),
                identity,
                &Mass::solid_box(p.mass_kg, side, side, side),
            );
            sim.fix(trunk, body);
            (body, p.mass_kg)
        });
        let faults = std::array::from_fn(|leg| world.leg_faults(leg));

        let masses = body_masses(robot);
        Ok(Model {
            sim,
            trunk,
            segments,
            joints,
            feet,
            ground_geoms,
            trunk_geom,
            payload,
            faults,
            offset,
            masses,
            total_mass: masses.iter().sum::<f64>() + payload.map_or(0.0, |(_, m)| m),
            kp: settings.kp.unwrap_or(robot.servo.kp),
            servo,
            goal: [[servo.goal(0.0, 0.0); 3]; 6],
            compliance: compliance_of(robot),
            surface: contact_surface(
                settings.contact_stiffness,
                settings.contact_damping,
                settings.dt,
                world.friction.unwrap_or(settings.mu),
            ),
            dt: settings.dt,
            contact: [false; 6],
            trunk_contact: false,
            work: Work::default(),
            gravity: Vector3::new(0.0, 0.0, -crate::robot::GRAVITY),
            torque_off: [[false; 3]; 6],
            torque_switched: false,
        })
    }

    /// Turns joint `j` of leg `leg`'s servo torque on or off (off: limp,
    /// as an AX-12 with TORQUE_ENABLE 0).
    pub fn set_torque(&mut self, leg: usize, j: usize, on: bool) {
        if self.torque_off[leg][j] == on {
            self.torque_off[leg][j] = !on;
            self.torque_switched = true;
        }
    }

    /// Physics step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Kinematic joint angles of all legs, rad.
    pub fn joint_angles(&self) -> JointAngles {
        let mut q = self.offset;
        for (leg, joints) in self.joints.iter().enumerate() {
            for (j, &joint) in joints.iter().enumerate() {
                q[leg][j] += self.sim.hinge_angle(joint);
            }
        }
        q
    }

    /// One physics step: the 18 P controllers (`vel = clamp(kp·err, ±vmax)`,
    /// `FMax` = stall torque, or less near the goal with compliance) towards
    /// `targets` (kinematic, rad), collision of feet and trunk with the
    /// ground, the ODE step, contacts emptied, and the joints' power over the
    /// step added to [`Model::energy`].
    pub fn step(&mut self, targets: &JointAngles) -> Result<(), OdeError> {
        self.drive_and_collide(targets);
        let stepped = self.advance();
        self.sample_power();
        stepped
    }

    /// The first part of [`Model::step`]: joint controllers and collision.
    pub fn drive_and_collide(&mut self, targets: &JointAngles) {
        self.drive(targets);
        self.collide();
    }

    fn drive(&mut self, targets: &JointAngles) {
        for (leg, row) in targets.iter().enumerate() {
            for (j, &commanded) in row.iter().enumerate() {
                let joint = self.joints[leg][j];
                let fault = self.faults[leg][j];
                let target = match fault {
                    Some(FaultKind::Locked) => self.offset[leg][j],
                    _ => commanded,
                };
                let error = target - (self.sim.hinge_angle(joint) + self.offset[leg][j]);
                let kp = match fault {
                    Some(FaultKind::Compliant { share }) => self.kp * share,
                    _ => self.kp,
                };
                let w = self.sim.hinge_rate(joint);
                let mut goal = self.servo.goal(kp, error);
                let fmax = &mut goal.fmax;
                if let Some(c) = &self.compliance {
                    let share = ((error.abs() - c.margin) / c.slope).clamp(c.punch, 1.0);
                    *fmax = c.stall * share;
                }
                match fault {
                    Some(FaultKind::Weak { share }) => *fmax = fmax.min(self.servo.stall) * share,
                    Some(FaultKind::Limp) => *fmax = 0.0,
                    Some(FaultKind::Backlash { rad }) if error.abs() < rad / 2.0 => *fmax = 0.0,
                    _ => {}
                }
                if self.torque_off[leg][j] {
                    *fmax = 0.0;
                }
                let row = self.servo.row(goal, w);
                self.sim.set_hinge_param(joint, Param::Vel, row.vel);
                let merged = self.servo.friction > 0.0;
                if merged {
                    self.sim
                        .set_hinge_param(joint, Param::Cfm, 1.0 / row.damping);
                }
                if merged || self.compliance.is_some() || fault.is_some() || self.torque_switched {
                    self.sim.set_hinge_param(joint, Param::FMax, row.fmax);
                }
                self.goal[leg][j] = goal;
            }
        }
    }

    fn collide(&mut self) {
        let n = self.ground_geoms;
        let surface = self.surface;
        let ground = |g: Geom| g.index() < n;
        // The ground collides with the trunk and the feet (the only other
        // geoms), not with itself: no self-collision.
        self.sim
            .collide(|a, b| (ground(a) != ground(b)).then_some(surface));
        self.contact = [false; 6];
        self.trunk_contact = false;
        for c in self.sim.contacts() {
            let other = if ground(c.geom1) { c.geom2 } else { c.geom1 };
            if other == self.trunk_geom {
                self.trunk_contact = true;
            } else if let Some(leg) = self.feet.iter().position(|&f| f == other) {
                self.contact[leg] = true;
            }
        }
    }

    /// The second part of [`Model::step`]: integrate `dt`, empty the contacts.
    pub fn advance(&mut self) -> Result<(), OdeError> {
        self.sim.step(self.dt)
    }

    /// The last part of [`Model::step`]: the motors' mechanical power Σ|τ·ω|
    /// in the step just taken, times `dt`, added to [`Model::energy`]. τ is
    /// the motor's torque over the step, clamp(damping · (goal velocity − ω),
    /// ±torque limit): the damper the solver enforced, at the rate ω the joint
    /// ended the step with. (ODE's joint feedback is not the motor's torque:
    /// its torque on a link also holds the moment of the hinge's anchor
    /// force about the link's centre of mass.)
    ///
    /// Beside it, in [`Model::work`]: the positive work Σ max(τ·ω, 0), and
    /// the electrical energy Σ max(I²R + τ·ω, 0) with I = |τ| / kt, what
    /// the supply gives the motors (no regeneration).
    pub fn sample_power(&mut self) {
        let (kt, r) = self.servo.electrical;
        let (mut power, mut positive, mut electrical) = (0.0, 0.0, 0.0);
        for leg in 0..6 {
            for j in 0..3 {
                let torque = self.motor_torque(leg, j);
                let w = self.sim.hinge_rate(self.joints[leg][j]);
                let p = torque * w;
                power += p.abs();
                positive += p.max(0.0);
                let current = torque / kt;
                electrical += (current * current * r + p).max(0.0);
            }
        }
        self.work.absolute += power * self.dt;
        self.work.positive += positive * self.dt;
        self.work.electrical += electrical * self.dt;
    }

    /// The joints' work so far, three ways.
    pub fn work(&self) -> Work {
        self.work
    }

    /// Joint `j` of leg `leg`'s torque in the last step as a share of the
    /// stall torque, signed like the joint (what an AX-12 reports as its
    /// load).
    pub fn joint_load(&self, leg: usize, j: usize) -> f64 {
        self.motor_torque(leg, j) / self.servo.stall
    }

    /// Joint `j` of leg `leg`'s motor torque over the last step, N·m: the
    /// servo row's at the rate the joint ended the step with.
    fn motor_torque(&self, leg: usize, j: usize) -> f64 {
        let w = self.sim.hinge_rate(self.joints[leg][j]);
        self.servo.torque(self.goal[leg][j], w)
    }

    /// Gravity in the model's world, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Step 1: the model's vertical turned by `roll` and `pitch` (rad), the
    /// inclination of the ground it stands on: its gravity turns, its floor
    /// and its bodies stay.
    pub fn incline(&mut self, roll: f64, pitch: f64) {
        let q = Rotation3::from_euler_angles(roll, pitch, 0.0);
        self.gravity = q * Vector3::new(0.0, 0.0, -crate::robot::GRAVITY);
        self.sim.set_gravity(arr(self.gravity));
    }

    /// Mechanical work of all joints so far, Σ∫|τ·ω| dt, J.
    pub fn energy(&self) -> f64 {
        self.work.absolute
    }

    /// Trunk roll, pitch and yaw (Z-Y-X), rad.
    pub fn trunk_attitude(&self) -> [f64; 3] {
        let r = self.trunk_rotation();
        [
            r[(2, 1)].atan2(r[(2, 2)]),
            (-r[(2, 0)]).clamp(-1.0, 1.0).asin(),
            r[(1, 0)].atan2(r[(0, 0)]),
        ]
    }

    /// Feet touching the ground in the last step.
    pub fn feet_in_contact(&self) -> [bool; 6] {
        self.contact
    }

    /// Whether the trunk touched the ground in the last step.
    pub fn trunk_in_contact(&self) -> bool {
        self.trunk_contact
    }

    pub fn trunk_position(&self) -> Vector3<f64> {
        Vector3::from(self.sim.body_position(self.trunk))
    }

    /// Trunk orientation (trunk axes to world).
    pub fn trunk_rotation(&self) -> Matrix3<f64> {
        let r = self.sim.body_rotation(self.trunk);
        Matrix3::new(
            r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
        )
    }

    /// Trunk angular velocity, world frame, rad/s.
    pub fn trunk_angular_velocity(&self) -> Vector3<f64> {
        Vector3::from(self.sim.body_angular_velocity(self.trunk))
    }

    /// Trunk linear velocity (centre of mass), world frame, m/s.
    pub fn trunk_velocity(&self) -> Vector3<f64> {
        Vector3::from(self.sim.body_linear_velocity(self.trunk))
    }

    /// Angle between the trunk's up axis and the world's, rad.
    pub fn tilt(&self) -> f64 {
        self.trunk_rotation()[(2, 2)].clamp(-1.0, 1.0).acos()
    }

    /// Centre of gravity: the mass-weighted mean of the body centres of mass
    /// (eq. 12–14), world frame.
    pub fn cog(&self) -> Vector3<f64> {
        let mut sum = self
            .sim
            .body_position(self.trunk)
            .map(|v| v * self.masses[0]);
        if let Some((b, m)) = self.payload {
            let p = self.sim.body_position(b);
            for k in 0..3 {
                sum[k] += p[k] * m;
            }
        }
        for (leg, segs) in self.segments.iter().enumerate() {
            for (j, &b) in segs.iter().enumerate() {
                let p = self.sim.body_position(b);
                let m = self.masses[1 + 3 * leg + j];
                for k in 0..3 {
                    sum[k] += p[k] * m;
                }
            }
        }
        Vector3::from(sum) / self.total_mass
    }

    /// Foot sphere centres, world frame.
    pub fn foot_positions(&self) -> [Vector3<f64>; 6] {
        self.feet.map(|g| Vector3::from(self.sim.geom_position(g)))
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// Pushes the trunk with `force` (N, world frame) during the next step.
    pub fn push_trunk(&mut self, force: Vector3<f64>) {
        self.sim.add_force(self.trunk, arr(force));
    }

    /// Largest distance between the two halves of any hinge's anchor, m: how
    /// far the solver lets the joints come apart.
    pub fn max_joint_error(&self) -> f64 {
        self.joints
            .iter()
            .flatten()
            .map(|&j| {
                let (a, b) = self.sim.hinge_anchors(j);
                (Vector3::from(a) - Vector3::from(b)).norm()
            })
            .fold(0.0, f64::max)
    }
}

/// The run ends as a fall when the trunk is lower than this fraction of its
/// stance height, or tilts more than `FALL_TILT_DEG`.
pub const FALL_HEIGHT_FRACTION: f64 = 0.5;
pub const FALL_TILT_DEG: f64 = 45.0;

/// Why `model`, standing in `world` with a stance `stance_height` m high,
/// counts as fallen or diverged, if it does: the engine's model and the
/// plant are judged alike.
pub fn fall_of(model: &Model, world: &World, stance_height: f64) -> Option<String> {
    let p = model.trunk_position();
    if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
        return Some("the simulation diverged (the trunk position is not finite)".into());
    }
    if model.max_joint_error() > 0.01 {
        return Some(format!(
            "the simulation diverged (a joint came {:.1} mm apart)",
            model.max_joint_error() * 1e3
        ));
    }
    let above = p.z - world.height(p.x, p.y);
    if above < FALL_HEIGHT_FRACTION * stance_height {
        return Some(format!(
            "the trunk dropped to {:.1} mm above the ground (stance {:.1} mm)",
            above * 1e3,
            stance_height * 1e3
        ));
    }
    let tilt = model.tilt().to_degrees();
    if tilt > FALL_TILT_DEG {
        return Some(format!("the trunk tilted {tilt:.0} deg"));
    }
    None
}

/// The trunk's state, for an IMU simulated on this model.
impl ImuInput {
    pub fn of(model: &Model) -> ImuInput {
        ImuInput {
            rotation: model.trunk_rotation(),
            velocity: model.trunk_velocity(),
            angular_velocity: model.trunk_angular_velocity(),
            gravity: model.gravity(),
        }
    }
}
