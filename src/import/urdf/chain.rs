//! The legs in a URDF's tree: each chain of three revolute joints from the
//! base (through fixed joints) in our frame and order, at zero angles.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::mass::PLACEHOLDER_KG;
use super::tree::Tree;

/// Where the foot is when the URDF has no foot sphere: a point in the tibia
/// link's frame (ROS axes, m) and the foot's radius (the overlay's `[urdf]`
/// table: `foot_m = [x, y, z]`, `foot_radius_m`).
pub type FootOverride = ([f64; 3], f64);

/// One leg as the URDF has it, in our frame, at zero joint angles.
#[derive(Debug, Clone)]
pub(super) struct Chain {
    /// The three joints' names, coxa first.
    pub(super) joints: [String; 3],
    /// Joint positions (coxa, femur, tibia) and the foot centre, our frame.
    pub(super) at: [Vector3<f64>; 4],
    /// Joint axes, our frame.
    pub(super) axis: [Vector3<f64>; 3],
    pub(super) limits: [(f64, f64); 3],
    pub(super) effort: f64,
    pub(super) velocity: f64,
    /// Masses of the coxa, femur and tibia links (with their fixed children).
    pub(super) mass: [f64; 3],
    pub(super) foot_radius: f64,
    /// The links of the leg, for the trunk's count.
    pub(super) links: Vec<String>,
}

/// A chain's link `j`'s mass, kg, at least the placeholder's.
pub(super) fn link_mass(c: &Chain, j: usize) -> f64 {
    c.mass[j].max(PLACEHOLDER_KG)
}

/// The six legs of the URDF, in our order (clockwise seen from above from
/// straight ahead), or why there are not six; a chain too short to be a
/// leg (a head) is a note.
pub(super) fn legs(
    urdf: &urdf_rs::Robot,
    tree: &Tree,
    foot: Option<FootOverride>,
    notes: &mut Vec<String>,
) -> Result<Vec<Chain>, String> {
    // Each revolute joint under the base (through fixed joints) starts a leg.
    let mut starts: Vec<(&urdf_rs::Joint, Iso)> = Vec::new();
    let mut stack: Vec<(&str, Iso)> = vec![(tree.base, Iso::identity())];
    while let Some((link, at)) = stack.pop() {
        for j in tree.under(link) {
            let t = at.then(&Iso::of(&j.origin));
            match j.joint_type {
                urdf_rs::JointType::Fixed => stack.push((j.child.link.as_str(), t)),
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    starts.push((j, at))
                }
                _ => {}
            }
        }
    }
    starts.sort_by(|a, b| a.0.name.cmp(&b.0.name));
    let mut chains = Vec::new();
    // Chains too short to be legs: their joints' names.
    let mut short: Vec<Vec<String>> = Vec::new();
    for (first, at) in starts {
        match chain(first, at, tree, foot)? {
            Found::Leg(c) => chains.push(*c),
            Found::NotALeg(joints) => short.push(joints),
        }
    }
    if chains.len() != 6 {
        return Err(not_six(urdf, &chains, &short));
    }
    for joints in &short {
        notes.push(format!(
            "joint `{}`: a chain of {} revolute joint{} without a foot, not a leg (a head?): \
             its links are counted into the trunk",
            joints[0],
            joints.len(),
            if joints.len() == 1 { "" } else { "s" }
        ));
    }
    chains.sort_by(|a, b| {
        let angle = |c: &Chain| c.at[0].x.atan2(c.at[0].y).rem_euclid(std::f64::consts::TAU);
        angle(a).total_cmp(&angle(b))
    });
    Ok(chains)
}

/// Why `chains` (and the chains too `short` to be legs) are not a
/// hexapod's six legs.
fn not_six(urdf: &urdf_rs::Robot, chains: &[Chain], short: &[Vec<String>]) -> String {
    let names: Vec<&str> = chains.iter().map(|c| c.joints[0].as_str()).collect();
    let legs = format!(
        "{} legs (chains of revolute joints from the base: {}); a hexapod has 6",
        chains.len(),
        names.join(", ")
    );
    // Too few legs and chains too short to be one: a leg without its
    // tibia (or its foot) is such a chain, and the problem.
    if chains.len() > 6 || short.is_empty() {
        return legs;
    }
    let first_link = |j: &str| {
        urdf.joints
            .iter()
            .find(|x| x.name == j)
            .map_or("", |x| x.child.link.as_str())
    };
    let each: Vec<String> = short
        .iter()
        .map(|joints| {
            format!(
                "the chain from joint `{}` (first link `{}`) has {} revolute joint{} ({}) where 3 are needed (coxa, femur, tibia), and no foot sphere",
                joints[0],
                first_link(&joints[0]),
                joints.len(),
                if joints.len() == 1 { "" } else { "s" },
                joints.join(", ")
            )
        })
        .collect();
    format!("{}; {legs}", each.join("; "))
}

/// Refuses a leg whose coxa gives it no direction, or whose coxa axis is
/// not vertical; one a little off vertical is taken as vertical, noted.
pub(super) fn check_coxas(chains: &[Chain], notes: &mut Vec<String>) -> Result<(), String> {
    for c in chains {
        // The coxa's direction is the leg's (its yaw, its joints' signs).
        if segment_lengths(c)[0] < 1e-6 {
            return Err(format!(
                "joint `{}` (the femur's) is right above, below or at the coxa joint `{}`: \
                 a coxa of 0 mm gives the leg no direction",
                c.joints[1], c.joints[0]
            ));
        }
        let off = c.axis[0].z.abs().min(1.0).acos().to_degrees();
        if off > 0.1 && off < 2.56 {
            notes.push(format!(
                "joint `{}`: the coxa's axis is {off:.1}° from vertical, taken as vertical",
                c.joints[0]
            ));
        }
        if c.axis[0].z.abs() < 0.999 {
            return Err(format!(
                "joint `{}`: the coxa's axis is {:.0}° from vertical; the import takes vertical coxa axes \
                 only (a robot file can tilt a mount: docs/ROBOTS.md, roll_deg and pitch_deg)",
                c.joints[0],
                c.axis[0].z.abs().acos().to_degrees()
            ));
        }
    }
    Ok(())
}

/// A rigid transform: rotation then translation.
#[derive(Debug, Clone, Copy)]
struct Iso {
    r: Matrix3<f64>,
    t: Vector3<f64>,
}

impl Iso {
    fn identity() -> Iso {
        Iso {
            r: Matrix3::identity(),
            t: Vector3::zeros(),
        }
    }

    fn of(p: &urdf_rs::Pose) -> Iso {
        let [x, y, z] = p.xyz.0;
        let [roll, pitch, yaw] = p.rpy.0;
        Iso {
            r: *Rotation3::from_euler_angles(roll, pitch, yaw).matrix(),
            t: Vector3::new(x, y, z),
        }
    }

    fn then(&self, o: &Iso) -> Iso {
        Iso {
            r: self.r * o.r,
            t: self.t + self.r * o.t,
        }
    }

    fn point(&self, p: Vector3<f64>) -> Vector3<f64> {
        self.t + self.r * p
    }
}

/// ROS (x forward, y left) to ours (x right, y forward).
fn ours(v: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-v.y, v.x, v.z)
}

/// What a chain of revolute joints from the base is.
enum Found {
    Leg(Box<Chain>),
    /// Fewer than three joints and no foot: a head, a sensor mount (its
    /// joints' names).
    NotALeg(Vec<String>),
}

/// The chain of revolute joints from `first` (its parent's frame at `at`):
/// a leg, or a chain too short to be one.
fn chain(
    first: &urdf_rs::Joint,
    at: Iso,
    tree: &Tree,
    foot_override: Option<FootOverride>,
) -> Result<Found, String> {
    let (joints, frames) = walk(first, at, tree)?;
    let has_sphere = |name: &str| {
        tree.links.get(name).is_some_and(|l| {
            l.collision
                .iter()
                .any(|c| matches!(c.geometry, urdf_rs::Geometry::Sphere { .. }))
        })
    };
    let last = joints.last().map_or("", |j| j.child.link.as_str());
    if joints.len() < 3 && !has_sphere(last) {
        return Ok(Found::NotALeg(
            joints.iter().map(|j| j.name.clone()).collect(),
        ));
    }
    let (joints, frames): ([&urdf_rs::Joint; 3], [Iso; 3]) =
        match (joints.as_slice().try_into(), frames.as_slice().try_into()) {
            (Ok(j), Ok(f)) => (j, f),
            _ => {
                return Err(format!(
                    "the leg from joint `{}` (first link `{}`) has {} revolute joints ({}) where 3 are needed (coxa, femur, tibia)",
                    first.name,
                    first.child.link,
                    joints.len(),
                    joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", ")
                ))
            }
        };
    let (links, mass, mut foot) = segments(&joints, &frames, tree);
    if let Some((p, r)) = foot_override {
        foot = Some((frames[2].point(Vector3::from(p)), r));
    }
    let (foot_at, foot_radius) = foot.ok_or_else(|| {
        format!(
            "the leg from joint `{}` has no foot: no collision sphere on its tibia `{}`; give it in the overlay: [urdf] foot_m = [x, y, z] (in the tibia's frame) and foot_radius_m",
            first.name, joints[2].child.link
        )
    })?;
    let axis = |k: usize| ours(frames[k].r * Vector3::from(joints[k].axis.xyz.0).normalize());
    Ok(Found::Leg(Box::new(Chain {
        joints: joints.map(|j| j.name.clone()),
        at: [
            ours(frames[0].t),
            ours(frames[1].t),
            ours(frames[2].t),
            ours(foot_at),
        ],
        axis: [axis(0), axis(1), axis(2)],
        limits: joints.map(|j| (j.limit.lower, j.limit.upper)),
        effort: joints[0].limit.effort,
        velocity: joints[0].limit.velocity,
        mass,
        foot_radius,
        links,
    })))
}

/// The revolute joints from `first` on (four at most: a leg has three), and
/// their frames, each joint with its limits; a link that branches into two
/// revolute joints is no leg.
fn walk<'a>(
    first: &'a urdf_rs::Joint,
    at: Iso,
    tree: &Tree<'a>,
) -> Result<(Vec<&'a urdf_rs::Joint>, Vec<Iso>), String> {
    let mut joints = Vec::new();
    let mut frames = Vec::new();
    let mut j = first;
    let mut t = at;
    loop {
        if !(j.limit.upper > j.limit.lower
            && j.limit.lower.is_finite()
            && j.limit.upper.is_finite())
        {
            return Err(format!(
                "joint `{}` has no limits (a <limit> with lower < upper)",
                j.name
            ));
        }
        t = t.then(&Iso::of(&j.origin));
        joints.push(j);
        frames.push(t);
        let next: Vec<&urdf_rs::Joint> = tree
            .under(j.child.link.as_str())
            .filter(|c| {
                matches!(
                    c.joint_type,
                    urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous
                )
            })
            .collect();
        match next.as_slice() {
            [] => break,
            [one] => j = one,
            _ => {
                return Err(format!(
                    "link `{}` branches into {} revolute joints: a leg is one chain",
                    j.child.link,
                    next.len()
                ))
            }
        }
        if joints.len() > 3 {
            break;
        }
    }
    Ok((joints, frames))
}

/// A foot: its centre (our frame) and radius, m.
type Foot = (Vector3<f64>, f64);

/// A leg's segments: each joint's link with its fixed children (the leg's
/// links, and each segment's mass), and the foot, the lowest collision
/// sphere of the tibia's.
fn segments(
    joints: &[&urdf_rs::Joint; 3],
    frames: &[Iso; 3],
    tree: &Tree,
) -> (Vec<String>, [f64; 3], Option<Foot>) {
    let mut foot: Option<Foot> = None;
    let mut leg_links: Vec<String> = Vec::new();
    let mut mass = [0.0; 3];
    for (k, jt) in joints.iter().enumerate() {
        let mut stack = vec![(jt.child.link.as_str(), frames[k])];
        while let Some((name, f)) = stack.pop() {
            let Some(l) = tree.links.get(name) else {
                continue;
            };
            leg_links.push(name.to_string());
            mass[k] += l.inertial.mass.value;
            if k == 2 {
                for c in &l.collision {
                    if let urdf_rs::Geometry::Sphere { radius } = c.geometry {
                        let p = f.point(Vector3::from(c.origin.xyz.0));
                        if foot.is_none_or(|(q, _)| p.z < q.z) {
                            foot = Some((p, radius));
                        }
                    }
                }
            }
            for c in tree.under(name) {
                if c.joint_type == urdf_rs::JointType::Fixed {
                    stack.push((c.child.link.as_str(), f.then(&Iso::of(&c.origin))));
                }
            }
        }
    }
    (leg_links, mass, foot)
}

/// Coxa (horizontal, coxa to femur joint), femur and tibia (to the foot).
pub(super) fn segment_lengths(c: &Chain) -> [f64; 3] {
    let h = c.at[1] - c.at[0];
    [
        (h.x * h.x + h.y * h.y).sqrt(),
        (c.at[2] - c.at[1]).norm(),
        (c.at[3] - c.at[2]).norm(),
    ]
}

/// Each joint's sign: +1 when a positive URDF angle turns it our positive
/// way (coxa counter-clockwise about +z; femur and tibia lifting).
pub(super) fn joint_signs(c: &Chain) -> [f64; 3] {
    let out = {
        let d = c.at[1] - c.at[0];
        Vector3::new(d.x, d.y, 0.0).normalize()
    };
    let lift = |axis: Vector3<f64>, arm: Vector3<f64>| {
        // A positive turn moves the arm's end along axis × arm: up is lifting.
        if axis.cross(&arm).z >= 0.0 {
            1.0
        } else {
            -1.0
        }
    };
    [
        c.axis[0].z.signum(),
        lift(c.axis[1], out),
        lift(c.axis[2], out),
    ]
}

/// The kinematic angles at the URDF's zero: the femur's elevation, and the
/// tibia's angle from the femur's line (a bent tibia's bend).
pub(super) fn zero_angles(c: &Chain) -> [f64; 3] {
    let out = {
        let d = c.at[1] - c.at[0];
        Vector3::new(d.x, d.y, 0.0).normalize()
    };
    let elevation = |v: Vector3<f64>| v.z.atan2(v.dot(&out));
    let femur = elevation(c.at[2] - c.at[1]);
    let tibia = elevation(c.at[3] - c.at[2]) - femur;
    [0.0, femur, tibia]
}
