//! A robot from a URDF (through urdf-rs): six chains of three revolute
//! joints from the base link become the robot description's legs, in our
//! order and frames, written as the TOML a robot file has (so the same
//! validation applies), with a TOML overlay on top for what the URDF lacks.
//!
//! Frames: ROS has x forward, y left; ours x right, y forward (both z up):
//! ours = (−y, x, z). Legs are numbered clockwise seen from above from the
//! front right. From the joints' origins at zero angles:
//! - a mount is the coxa joint, its yaw the direction to the femur joint;
//! - the coxa is the horizontal distance coxa → femur joint, the femur the
//!   distance femur → tibia joint, the tibia the distance tibia joint →
//!   foot, a bent tibia's angle going into the tibia servo's offset;
//! - the foot is the tibia's (or a child's) collision sphere;
//! - masses come from `inertial`, or, for a link without one, from its
//!   collision geometry's volume at 1,000 kg/m³; links that are not on a leg are counted
//!   into the trunk;
//! - joint limits become kinematic limits, effort and velocity the servo's
//!   stall torque and no-load speed.
//!
//! What had to be guessed (the stance, the servo ids, the servo's electrics)
//! is returned as notes. The lengths, masses and limits most legs share are
//! the robot's; a leg whose own differ gets them in its `[[legs]]` entry, and a
//! mount above or below the base link's origin gets its height.

use std::collections::{HashMap, HashSet};

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::robot::description::{
    Foot, JointKind, LegLimits, LegMount, Limits, Link, Servo, ServoMapEntry, Stance, Trunk,
};
use crate::robot::Robot;

/// Below this a link's mass is a placeholder (a URDF made for kinematics).
pub const PLACEHOLDER_KG: f64 = 1e-3;

/// One leg as the URDF has it, in our frame, at zero joint angles.
#[derive(Debug, Clone)]
struct Chain {
    /// The three joints' names, coxa first.
    joints: [String; 3],
    /// Joint positions (coxa, femur, tibia) and the foot centre, our frame.
    at: [Vector3<f64>; 4],
    /// Joint axes, our frame.
    axis: [Vector3<f64>; 3],
    limits: [(f64, f64); 3],
    effort: f64,
    velocity: f64,
    /// Masses of the coxa, femur and tibia links (with their fixed children).
    mass: [f64; 3],
    foot_radius: f64,
    /// The links of the leg, for the trunk's count.
    links: Vec<String>,
}

/// Where the foot is when the URDF has no foot sphere: a point in the tibia
/// link's frame (ROS axes, m) and the foot's radius (the overlay's `[urdf]`
/// table: `foot_m = [x, y, z]`, `foot_radius_m`).
pub type FootOverride = ([f64; 3], f64);

/// The density a link without `<inertial>` is given, kg/m³: an AX-12 is
/// 54.6 g in 32 × 50 × 40 mm (850 kg/m³), ABS 1,050.
pub const GUESSED_DENSITY: f64 = 1000.0;

/// Links without a mass (no `<inertial>`: urdf-rs reads 0 kg) get their
/// collision geometry's volume at [`GUESSED_DENSITY`]; the notes say which.
fn masses_from_collisions(links: &mut [urdf_rs::Link]) -> Vec<String> {
    let mut guessed = Vec::new();
    for l in links.iter_mut().filter(|l| l.inertial.mass.value == 0.0) {
        let volume: f64 = l
            .collision
            .iter()
            .map(|c| match &c.geometry {
                urdf_rs::Geometry::Box { size } => size.0.iter().product(),
                urdf_rs::Geometry::Sphere { radius } => {
                    4.0 / 3.0 * std::f64::consts::PI * radius.powi(3)
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    std::f64::consts::PI * radius * radius * length
                }
                _ => 0.0,
            })
            .sum();
        if volume > 0.0 {
            l.inertial.mass.value = volume * GUESSED_DENSITY;
            guessed.push(format!("{} ({} kg)", l.name, num(l.inertial.mass.value)));
        }
    }
    if guessed.is_empty() {
        return Vec::new();
    }
    let n = guessed.len();
    vec![format!(
        "{n} {} no mass (no <inertial>, or a mass of 0); {} collision geometry's volume at {} kg/m³, \
         an upper bound (collision shapes bound the link, and overlaps count twice); set {} in the \
         overlay (a leg's own link in its [[legs]] entry, by number): {}",
        if n == 1 { "link has" } else { "links have" },
        if n == 1 {
            "its mass is its"
        } else {
            "their masses are their"
        },
        GUESSED_DENSITY,
        if n == 1 { "it" } else { "them" },
        guessed.join(", ")
    )]
}

/// The largest number a URDF's length (m), mass (kg), inertia (kg·m²),
/// angle (rad), effort (N·m) or velocity (rad/s) may be, as a size: past it
/// a number is a typo or a placeholder, not a hexapod's.
pub const ABSURD: f64 = 1e6;

/// A number as the user wrote it, near enough: `NaN`, `inf`, `1e308`, `0.05`.
fn shown(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// What a URDF number must be: `noun` (`a mass`) in `unit`, positive
/// (`Some(true)`), at least 0 (`Some(false)`) or of either sign (`None`),
/// and at most [`ABSURD`] in size.
struct Rule {
    noun: &'static str,
    unit: &'static str,
    sign: Option<bool>,
}

const LENGTH: Rule = Rule {
    noun: "a coordinate",
    unit: "m",
    sign: None,
};
const ANGLE: Rule = Rule {
    noun: "an angle",
    unit: "rad",
    sign: None,
};
const SIZE: Rule = Rule {
    noun: "a size",
    unit: "m",
    sign: Some(true),
};
const INERTIA: Rule = Rule {
    noun: "an inertia",
    unit: "kg·m²",
    sign: None,
};
const LIMIT: Rule = Rule {
    noun: "a limit",
    unit: "rad",
    sign: None,
};
const EFFORT: Rule = Rule {
    noun: "an effort",
    unit: "N·m",
    sign: Some(false),
};
const VELOCITY: Rule = Rule {
    noun: "a velocity",
    unit: "rad/s",
    sign: Some(false),
};

/// `values`, the attribute `attr` of `element`, as `rule` says, or the
/// error naming them: `joint `j1`: <origin xyz> is NaN 0 0: ...`.
fn number(element: &str, attr: &str, values: &[f64], rule: &Rule) -> Result<(), String> {
    let all: Vec<String> = values.iter().map(|v| shown(*v)).collect();
    let is = format!("{element}: {attr} is {}", all.join(" "));
    let (noun, unit) = (rule.noun, rule.unit);
    let kind = match rule.sign {
        Some(true) => "a positive finite number",
        Some(false) => "a finite number of 0 or more",
        None => "a finite number",
    };
    let bad_sign = |v: f64| match rule.sign {
        Some(true) => v <= 0.0,
        Some(false) => v < 0.0,
        None => false,
    };
    if values.iter().any(|v| !v.is_finite() || bad_sign(*v)) {
        return Err(format!("{is}: {noun} must be {kind}"));
    }
    if values.iter().any(|v| v.abs() > ABSURD) {
        let within = if rule.sign.is_some() {
            format!("at most {} {unit}", shown(ABSURD))
        } else {
            format!("within ±{} {unit}", shown(ABSURD))
        };
        return Err(format!(
            "{is}: {noun} must be {within} (a hexapod's is far less)"
        ));
    }
    Ok(())
}

/// Refuses a number the import reads that is not finite (NaN, inf), of the
/// wrong sign or absurdly large ([`ABSURD`]), naming the link or joint and
/// the attribute: origins, axes, limits, masses, inertias, collision
/// shapes. A URDF 1.2's omitted effort or velocity (read as infinite) is
/// taken as not given.
fn check_numbers(urdf: &mut urdf_rs::Robot) -> Result<(), String> {
    let v1_2 = urdf
        .version
        .as_deref()
        .and_then(|v| {
            let (major, minor) = v.trim().split_once('.')?;
            Some((major.parse::<u32>().ok()?, minor.parse::<u32>().ok()?))
        })
        .is_some_and(|v| v >= (1, 2));
    for l in &urdf.links {
        let at = format!("link `{}`", l.name);
        let m = l.inertial.mass.value;
        // 0 is no mass: a link without <inertial>.
        if !(m.is_finite() && m >= 0.0) {
            return Err(format!(
                "{at}: <mass value> is {}: a mass must be a positive finite number",
                shown(m)
            ));
        }
        if m > ABSURD {
            return Err(format!(
                "{at}: <mass value> is {}: a mass must be at most {} kg (a hexapod's link is far less)",
                shown(m),
                shown(ABSURD)
            ));
        }
        let i = &l.inertial.inertia;
        for (name, v) in [
            ("ixx", i.ixx),
            ("ixy", i.ixy),
            ("ixz", i.ixz),
            ("iyy", i.iyy),
            ("iyz", i.iyz),
            ("izz", i.izz),
        ] {
            number(&at, &format!("<inertia {name}>"), &[v], &INERTIA)?;
        }
        for c in &l.collision {
            number(&at, "<collision><origin xyz>", &c.origin.xyz.0, &LENGTH)?;
            number(&at, "<collision><origin rpy>", &c.origin.rpy.0, &ANGLE)?;
            match &c.geometry {
                urdf_rs::Geometry::Box { size } => {
                    number(&at, "<collision><box size>", &size.0, &SIZE)?
                }
                urdf_rs::Geometry::Sphere { radius } => {
                    number(&at, "<collision><sphere radius>", &[*radius], &SIZE)?
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    number(&at, "<collision><cylinder radius>", &[*radius], &SIZE)?;
                    number(&at, "<collision><cylinder length>", &[*length], &SIZE)?;
                }
                _ => {}
            }
        }
    }
    for j in &mut urdf.joints {
        let at = format!("joint `{}`", j.name);
        number(&at, "<origin xyz>", &j.origin.xyz.0, &LENGTH)?;
        number(&at, "<origin rpy>", &j.origin.rpy.0, &ANGLE)?;
        if !matches!(
            j.joint_type,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous
        ) {
            continue;
        }
        let axis = j.axis.xyz.0;
        number(&at, "<axis xyz>", &axis, &LENGTH)?;
        if axis.iter().map(|v| v * v).sum::<f64>() < 1e-12 {
            return Err(format!(
                "{at}: <axis xyz> is {}: an axis must be a direction, not 0 0 0",
                axis.map(shown).join(" ")
            ));
        }
        // An infinite limit is no limit (URDF 1.2 writes an omitted one so):
        // the leg's joints say so. NaN is not a number.
        for (name, v) in [("lower", j.limit.lower), ("upper", j.limit.upper)] {
            if !v.is_infinite() {
                number(&at, &format!("<limit {name}>"), &[v], &LIMIT)?;
            }
        }
        for (name, v, rule) in [
            ("effort", &mut j.limit.effort, &EFFORT),
            ("velocity", &mut j.limit.velocity, &VELOCITY),
        ] {
            if v1_2 && *v == f64::INFINITY {
                *v = 0.0;
            }
            number(&at, &format!("<limit {name}>"), &[*v], rule)?;
        }
    }
    Ok(())
}

/// A chain's link `j`'s mass, kg, at least the placeholder's.
fn link_mass(c: &Chain, j: usize) -> f64 {
    c.mass[j].max(PLACEHOLDER_KG)
}

/// How deep a URDF's elements may nest: urdf-rs walks the XML tree
/// recursively, so a file nested thousands deep (20,000: 140 KB) would
/// overflow the stack. A URDF's nest some 5 deep (robot, link, visual,
/// geometry, mesh).
pub const MAX_XML_DEPTH: usize = 100;

/// Whether the elements of XML `text` nest more than [`MAX_XML_DEPTH`]
/// deep, read as urdf-rs reads them (by its parser, RustyXML's, to the end
/// of the first element), event by event, without recursion. A text that is
/// not XML is left to urdf-rs to refuse.
fn nests_too_deep(text: &str) -> bool {
    let mut parser = rustyxml::Parser::new();
    parser.feed_str(text);
    let mut depth = 0usize;
    for event in parser {
        match event {
            Ok(rustyxml::Event::ElementStart(_)) => {
                depth += 1;
                if depth > MAX_XML_DEPTH {
                    return true;
                }
            }
            // The first element is the document; a stray end tag, an error.
            Ok(rustyxml::Event::ElementEnd(_)) if depth <= 1 => break,
            Ok(rustyxml::Event::ElementEnd(_)) => depth -= 1,
            Ok(_) => {}
            Err(_) => break,
        }
    }
    false
}

/// A URDF imported: the robot (not yet validated: the robot file's reader
/// does that, on the TOML written of it), the notes on what was guessed,
/// and each leg's joints as the URDF names them (coxa, femur, tibia).
#[derive(Debug, Clone)]
pub struct Imported {
    pub robot: Robot,
    pub notes: Vec<String>,
    pub joints: Vec<[String; 3]>,
}

/// The robot TOML of a URDF's text (with the [`header`] of "a URDF"), and
/// the notes on what was guessed.
pub fn to_toml(text: &str, foot: Option<FootOverride>) -> Result<(String, Vec<String>), String> {
    let i = import(text, foot)?;
    let body = body(&i.robot)?;
    Ok((header("a URDF", None, &i.notes, &i.joints) + &body, i.notes))
}

/// A robot (or an imported robot with an overlay merged in) as a robot
/// file's TOML, through `Serialize`.
pub fn body<T: serde::Serialize>(robot: &T) -> Result<String, String> {
    toml::to_string(robot).map_err(|e| format!("the import made a robot it cannot write: {e}"))
}

/// The robot of a URDF's text, and the notes on what was guessed.
pub fn import(text: &str, foot: Option<FootOverride>) -> Result<Imported, String> {
    let mut urdf = read(text)?;
    let mut notes = masses_from_collisions(&mut urdf.links);
    let tree = Tree::of(&urdf)?;
    let chains = legs(&urdf, &tree, foot, &mut notes)?;
    let mut placeholders: Vec<&str> = urdf
        .links
        .iter()
        .filter(|l| l.inertial.mass.value < PLACEHOLDER_KG)
        .map(|l| l.name.as_str())
        .collect();
    placeholders.sort();
    if !placeholders.is_empty() {
        notes.push(format!(
            "{} of {} links have placeholder masses (under {} kg): {}; give the trunk's and the \
             segments' masses in the overlay",
            placeholders.len(),
            urdf.links.len(),
            PLACEHOLDER_KG,
            placeholders.join(", ")
        ));
    }
    for l in &urdf.links {
        inertia_check(&l.name, l, &mut notes);
    }
    check_coxas(&chains, &mut notes)?;
    let robot = robot(&urdf, &tree, &chains, &mut notes);
    let joints = chains.iter().map(|c| c.joints.clone()).collect();
    Ok(Imported {
        robot,
        notes,
        joints,
    })
}

/// The URDF of `text`, its numbers checked ([`check_numbers`]).
fn read(text: &str) -> Result<urdf_rs::Robot, String> {
    if nests_too_deep(text) {
        return Err(format!(
            "not a URDF: its elements nest more than {MAX_XML_DEPTH} deep (a URDF's nest some 5 deep)"
        ));
    }
    let mut urdf = urdf_rs::read_from_string(text).map_err(|e| format!("not a URDF: {e}"))?;
    check_numbers(&mut urdf)?;
    Ok(urdf)
}

/// A URDF's links and joints as a tree: the links by name, the joints
/// under each link, and the base.
struct Tree<'a> {
    links: HashMap<&'a str, &'a urdf_rs::Link>,
    children: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    base: &'a str,
}

impl<'a> Tree<'a> {
    /// The tree of `urdf`, or why it is none: two links of a name, a joint
    /// to a link not in the file, a link of two parents, no base or more
    /// than one, a link not under the base.
    fn of(urdf: &'a urdf_rs::Robot) -> Result<Tree<'a>, String> {
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &urdf.joints {
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        if urdf.links.is_empty() {
            return Err("not a URDF: no <robot> with <link>s".into());
        }
        let mut links: HashMap<&str, &urdf_rs::Link> = HashMap::new();
        for l in &urdf.links {
            if links.insert(l.name.as_str(), l).is_some() {
                return Err(format!("two links are named `{}`", l.name));
            }
        }
        // The base: the one link that is no joint's child.
        let mut parent_of: HashMap<&str, &str> = HashMap::new();
        for j in &urdf.joints {
            for (what, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !links.contains_key(link.as_str()) {
                    return Err(format!(
                        "joint `{}`: its {what} link `{link}` is not in the file",
                        j.name
                    ));
                }
            }
            if let Some(p) = parent_of.insert(j.child.link.as_str(), j.parent.link.as_str()) {
                return Err(format!(
                    "link `{}` has two parents, `{p}` and `{}`: a loop of links",
                    j.child.link, j.parent.link
                ));
            }
        }
        let roots: Vec<&str> = urdf
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !parent_of.contains_key(l))
            .collect();
        let base = match roots.as_slice() {
            [one] => *one,
            [] => {
                return Err(
                    "no base link: every link is some joint's child (a loop of links)".into(),
                )
            }
            many => {
                return Err(format!(
                    "{} links have no parent: {}; a URDF has one base link",
                    many.len(),
                    many.join(", ")
                ))
            }
        };
        let tree = Tree {
            links,
            children,
            base,
        };
        // A loop not through the base: a link that cannot be reached from it.
        let reached = tree.under_base();
        if let Some(l) = urdf
            .links
            .iter()
            .find(|l| !reached.contains(l.name.as_str()))
        {
            return Err(format!(
                "link `{}` is on a loop of links, not under the base `{base}`",
                l.name
            ));
        }
        Ok(tree)
    }

    /// The links that can be reached from the base.
    fn under_base(&self) -> HashSet<&'a str> {
        let mut reached = HashSet::from([self.base]);
        let mut todo = vec![self.base];
        while let Some(link) = todo.pop() {
            for j in self.children.get(link).into_iter().flatten() {
                if reached.insert(j.child.link.as_str()) {
                    todo.push(j.child.link.as_str());
                }
            }
        }
        reached
    }

    /// The joints under `link`.
    fn under(&self, link: &str) -> impl Iterator<Item = &'a urdf_rs::Joint> + '_ {
        self.children.get(link).into_iter().flatten().copied()
    }
}

/// The six legs of the URDF, in our order (clockwise seen from above from
/// straight ahead), or why there are not six; a chain too short to be a
/// leg (a head) is a note.
fn legs(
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
        match chain(first, at, &tree.children, &tree.links, foot)? {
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
fn check_coxas(chains: &[Chain], notes: &mut Vec<String>) -> Result<(), String> {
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

/// The six legs' figures a robot is made of: each one's segment lengths,
/// joint signs and angles at the URDF's zero, and for each joint the leg
/// whose link (and the leg whose limits) most legs share.
struct Figures<'a> {
    chains: &'a [Chain],
    lengths: Vec<[f64; 3]>,
    signs: Vec<[f64; 3]>,
    zeros: Vec<[f64; 3]>,
    base_link: [usize; 3],
    base_limit: [usize; 3],
}

impl<'a> Figures<'a> {
    fn of(chains: &'a [Chain]) -> Figures<'a> {
        let mut f = Figures {
            chains,
            lengths: chains.iter().map(segment_lengths).collect(),
            signs: chains.iter().map(joint_signs).collect(),
            zeros: chains.iter().map(zero_angles).collect(),
            base_link: [0; 3],
            base_limit: [0; 3],
        };
        f.base_link = std::array::from_fn(|j| f.most(|a, b| f.same_link(a, b, j)));
        f.base_limit = std::array::from_fn(|j| f.most(|a, b| f.same_limit(a, b, j)));
        f
    }

    /// The leg most legs are `same` as (the first of those).
    fn most(&self, same: impl Fn(usize, usize) -> bool) -> usize {
        let n = self.chains.len();
        (0..n)
            .max_by_key(|&a| ((0..n).filter(|&b| same(a, b)).count(), std::cmp::Reverse(a)))
            .unwrap_or(0)
    }

    /// Whether legs `a` and `b` have the same link `j` (within 0.05 mm, 1 g).
    fn same_link(&self, a: usize, b: usize, j: usize) -> bool {
        (self.lengths[a][j] - self.lengths[b][j]).abs() <= 5e-5
            && (link_mass(&self.chains[a], j) - link_mass(&self.chains[b], j)).abs() <= 1e-3
    }

    /// Leg `i`'s kinematic limits of joint `j`, degrees.
    fn kin_limits(&self, i: usize, j: usize) -> [f64; 2] {
        let (s, z, (lo, hi)) = (self.signs[i][j], self.zeros[i][j], self.chains[i].limits[j]);
        let (a, b) = (s * lo + z, s * hi + z);
        [a.min(b).to_degrees(), a.max(b).to_degrees()]
    }

    /// Whether legs `a` and `b` have the same limits of joint `j` (within 0.5°).
    fn same_limit(&self, a: usize, b: usize, j: usize) -> bool {
        let (ka, kb) = (self.kin_limits(a, j), self.kin_limits(b, j));
        (ka[0] - kb[0]).abs() <= 0.5 && (ka[1] - kb[1]).abs() <= 0.5
    }

    /// Leg `i`'s link `j`, as written.
    fn link(&self, i: usize, j: usize) -> Link {
        Link {
            width_m: 0.03,
            length_m: round(self.lengths[i][j]),
            mass_kg: round(link_mass(&self.chains[i], j)),
        }
    }

    /// Leg `i`'s limits of joint `j`, as written.
    fn limits(&self, i: usize, j: usize) -> [f64; 2] {
        self.kin_limits(i, j).map(round)
    }
}

/// The robot of the URDF's six legs (`chains`, in our order): the links
/// and limits most legs share, each leg's own where it differs, the trunk
/// (every link not on a leg), and the guesses (the stance, the servos),
/// each with its note.
fn robot(urdf: &urdf_rs::Robot, tree: &Tree, chains: &[Chain], notes: &mut Vec<String>) -> Robot {
    let f = Figures::of(chains);
    let trunk = trunk(urdf, tree, chains, notes);
    let [coxa, femur, tibia] = [0, 1, 2].map(|j| f.link(f.base_link[j], j));
    let foot = chains[0].foot_radius;
    // The stance guessed: the femur level, the tibia hanging straight down.
    let [c, fe, t] = [0, 1, 2].map(|j| f.lengths[f.base_link[j]][j]);
    let (reach, height) = (c + fe, t + foot);
    notes.push(format!(
        "the stance is guessed: the femur level and the tibia straight down (trunk {:.1} mm high, feet {:.1} mm out); set [stance] in the overlay",
        height * 1e3,
        reach * 1e3
    ));
    notes.push("each segment's width (for its inertia) is set to 30 mm, not taken from the URDF's collision boxes".into());
    notes.push("servo ids are guessed in chain order (leg 1's coxa, femur, tibia are 1, 2, 3, ...), the servo's electrics and gains are the AX-12A's; set [servo] in the overlay".into());
    let (legs, own) = leg_mounts(&f);
    if own > 0 {
        notes.push(format!(
            "the legs differ: {own} of their links or limits are their own, written in their [[legs]] entries"
        ));
    }
    Robot {
        name: urdf.name.clone(),
        trunk,
        coxa,
        femur,
        tibia,
        foot: Foot {
            radius_m: round(foot),
        },
        limits_deg: Limits {
            coxa: f.limits(f.base_limit[0], 0),
            femur: f.limits(f.base_limit[1], 1),
            tibia: f.limits(f.base_limit[2], 2),
        },
        stance: Stance {
            trunk_height_m: round(height),
            foot_reach_m: round(reach),
        },
        legs,
        servo: servo(&f),
    }
}

/// The trunk: the base link's collision boxes (or the mounts' span), and
/// the mass of every link not on a leg.
fn trunk(urdf: &urdf_rs::Robot, tree: &Tree, chains: &[Chain], notes: &mut Vec<String>) -> Trunk {
    let leg_links: HashSet<&str> = chains
        .iter()
        .flat_map(|c| &c.links)
        .map(String::as_str)
        .collect();
    let mass_kg: f64 = urdf
        .links
        .iter()
        .filter(|l| !leg_links.contains(l.name.as_str()))
        .map(|l| l.inertial.mass.value)
        .sum();
    let others: Vec<&str> = urdf
        .links
        .iter()
        .filter(|l| l.name != tree.base && !leg_links.contains(l.name.as_str()))
        .map(|l| l.name.as_str())
        .collect();
    if !others.is_empty() {
        notes.push(format!(
            "{} links are not on a leg, counted into the trunk: {}",
            others.len(),
            others.join(", ")
        ));
    }
    let size = trunk_size(tree.links[tree.base]).unwrap_or_else(|| {
        notes.push("the base link has no collision box: the trunk's box spans the mounts".into());
        let (mut x, mut y) = (0.0f64, 0.0f64);
        for c in chains {
            x = x.max(c.at[0].x.abs());
            y = y.max(c.at[0].y.abs());
        }
        [2.0 * x, 2.0 * y, 0.04]
    });
    Trunk {
        size_m: size.map(round),
        mass_kg: round(mass_kg),
    }
}

/// The legs' names, in our order (clockwise from the front right).
const LEG_NAMES: [&str; 6] = [
    "front-right",
    "middle-right",
    "rear-right",
    "rear-left",
    "middle-left",
    "front-left",
];

/// The legs' entries: each one's mount, rest yaw, and its own links and
/// limits where they differ from those most legs share (by more than
/// 0.05 mm, 1 g or 0.5°); and how many of those there are.
fn leg_mounts(f: &Figures) -> (Vec<LegMount>, usize) {
    let mut own = 0;
    let mut legs = Vec::new();
    for (i, c) in f.chains.iter().enumerate() {
        let d = c.at[1] - c.at[0];
        let mut mount_m = vec![round(c.at[0].x), round(c.at[0].y)];
        if c.at[0].z.abs() > 5e-5 {
            mount_m.push(round(c.at[0].z));
        }
        let link = |j: usize| (!f.same_link(i, f.base_link[j], j)).then(|| f.link(i, j));
        let limit = |j: usize| (!f.same_limit(i, f.base_limit[j], j)).then(|| f.limits(i, j));
        let (links, limits) = ([0, 1, 2].map(link), [0, 1, 2].map(limit));
        own += links.iter().flatten().count() + limits.iter().flatten().count();
        let [coxa, femur, tibia] = links;
        let limits_deg = limits.iter().any(Option::is_some).then_some(LegLimits {
            coxa: limits[0],
            femur: limits[1],
            tibia: limits[2],
        });
        legs.push(LegMount {
            number: i as u8 + 1,
            name: LEG_NAMES[i].into(),
            mount_m,
            yaw_deg: round(d.y.atan2(d.x).to_degrees()),
            roll_deg: 0.0,
            pitch_deg: 0.0,
            coxa,
            femur,
            tibia,
            limits_deg,
        });
    }
    (legs, own)
}

/// The servos: the first leg's coxa joint's effort and velocity (else the
/// AX-12A's), the AX-12A's electrics and gain, and the map, ids in chain
/// order: servo angle = sign · kinematic angle + offset, the servo's 0 at
/// the URDF's 0 (kinematic = sign · urdf + zero).
fn servo(f: &Figures) -> Servo {
    let first = &f.chains[0];
    let mut map = Vec::new();
    for i in 0..f.chains.len() {
        for (j, joint) in [JointKind::Coxa, JointKind::Femur, JointKind::Tibia]
            .into_iter()
            .enumerate()
        {
            let (sign, zero) = (f.signs[i][j], f.zeros[i][j]);
            map.push(ServoMapEntry {
                id: (3 * i + j + 1) as u8,
                leg: i as u8 + 1,
                joint,
                sign: sign as i8,
                offset_deg: round(-sign * zero.to_degrees()),
            });
        }
    }
    Servo {
        model: "AX-12A".into(),
        stall_torque_nm: round(if first.effort > 0.0 {
            first.effort
        } else {
            1.5
        }),
        no_load_speed_rpm: round(if first.velocity > 0.0 {
            first.velocity * 60.0 / std::f64::consts::TAU
        } else {
            59.0
        }),
        range_deg: 300.0,
        ticks: 1024,
        center_tick: 512,
        baud: 1_000_000,
        kp: 20.0,
        moving_speed_rpm: None,
        compliance: None,
        max_following_error_deg: 20.0,
        stall_current_a: 1.5,
        supply_voltage_v: 12.0,
        map,
    }
}

/// The comment a robot file the import writes starts with: what it was
/// imported from (`source`, and the `overlay`), what was guessed (the
/// `notes`), and which of the URDF's joints each leg's are. Each line is
/// a comment, whatever the names hold.
pub fn header(
    source: &str,
    overlay: Option<&str>,
    notes: &[String],
    joints: &[[String; 3]],
) -> String {
    let (from, whose) = match overlay {
        Some(o) => (
            format!("{source} with the overlay {o}"),
            "the URDF's or the overlay's",
        ),
        None => (source.to_string(), "the URDF's"),
    };
    let mut s = wrap(
        "# ",
        "# ",
        &format!(
            "Imported from {from} by `gait robot import`: every number is {whose} unless a \
             note says it was guessed."
        ),
    );
    if !notes.is_empty() {
        s += "# The notes:\n";
        for n in notes {
            s += &wrap("#   - ", "#     ", n);
        }
    }
    s += "# The legs, from the URDF's joints (coxa, femur, tibia):\n";
    for (i, j) in joints.iter().enumerate() {
        let name = LEG_NAMES.get(i).unwrap_or(&"");
        s += &wrap(
            "#   ",
            "#     ",
            &format!("{} {name}: {}", i + 1, j.join(", ")),
        );
    }
    s + "\n"
}

/// `text` as comment lines of at most 90 columns (a longer word on a line
/// of its own), the first starting with `first`, the others with `rest`;
/// control characters (a name's newline) become spaces.
fn wrap(first: &str, rest: &str, text: &str) -> String {
    let text = comment(text);
    let mut out = String::new();
    let mut line = first.to_string();
    let mut empty = true;
    for word in text.split(' ').filter(|w| !w.is_empty()) {
        if !empty && line.chars().count() + 1 + word.chars().count() > 90 {
            out += &line;
            out.push('\n');
            line = rest.to_string();
            empty = true;
        }
        if !empty {
            line.push(' ');
        }
        line += word;
        empty = false;
    }
    out + &line + "\n"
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

fn chain(
    first: &urdf_rs::Joint,
    at: Iso,
    children: &HashMap<&str, Vec<&urdf_rs::Joint>>,
    links: &HashMap<&str, &urdf_rs::Link>,
    foot_override: Option<FootOverride>,
) -> Result<Found, String> {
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
        let next: Vec<&&urdf_rs::Joint> = children
            .get(j.child.link.as_str())
            .into_iter()
            .flatten()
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
    let has_sphere = |name: &str| {
        links.get(name).is_some_and(|l| {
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
    if joints.len() != 3 {
        return Err(format!(
            "the leg from joint `{}` (first link `{}`) has {} revolute joints ({}) where 3 are needed (coxa, femur, tibia)",
            first.name,
            first.child.link,
            joints.len(),
            joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", ")
        ));
    }
    // The tibia link and its fixed children: the foot is the lowest sphere.
    let mut foot: Option<(Vector3<f64>, f64)> = None;
    let mut leg_links: Vec<String> = Vec::new();
    let mut mass = [0.0; 3];
    for (k, jt) in joints.iter().enumerate() {
        let mut stack = vec![(jt.child.link.as_str(), frames[k])];
        while let Some((name, f)) = stack.pop() {
            let Some(l) = links.get(name) else { continue };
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
            for c in children.get(name).into_iter().flatten() {
                if c.joint_type == urdf_rs::JointType::Fixed {
                    stack.push((c.child.link.as_str(), f.then(&Iso::of(&c.origin))));
                }
            }
        }
    }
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
        joints: [
            joints[0].name.clone(),
            joints[1].name.clone(),
            joints[2].name.clone(),
        ],
        at: [
            ours(frames[0].t),
            ours(frames[1].t),
            ours(frames[2].t),
            ours(foot_at),
        ],
        axis: [axis(0), axis(1), axis(2)],
        limits: [
            (joints[0].limit.lower, joints[0].limit.upper),
            (joints[1].limit.lower, joints[1].limit.upper),
            (joints[2].limit.lower, joints[2].limit.upper),
        ],
        effort: joints[0].limit.effort,
        velocity: joints[0].limit.velocity,
        mass,
        foot_radius,
        links: leg_links,
    })))
}

/// Coxa (horizontal, coxa to femur joint), femur and tibia (to the foot).
fn segment_lengths(c: &Chain) -> [f64; 3] {
    let h = c.at[1] - c.at[0];
    [
        (h.x * h.x + h.y * h.y).sqrt(),
        (c.at[2] - c.at[1]).norm(),
        (c.at[3] - c.at[2]).norm(),
    ]
}

/// Each joint's sign: +1 when a positive URDF angle turns it our positive
/// way (coxa counter-clockwise about +z; femur and tibia lifting).
fn joint_signs(c: &Chain) -> [f64; 3] {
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
fn zero_angles(c: &Chain) -> [f64; 3] {
    let out = {
        let d = c.at[1] - c.at[0];
        Vector3::new(d.x, d.y, 0.0).normalize()
    };
    let elevation = |v: Vector3<f64>| v.z.atan2(v.dot(&out));
    let femur = elevation(c.at[2] - c.at[1]);
    let tibia = elevation(c.at[3] - c.at[2]) - femur;
    [0.0, femur, tibia]
}

/// The base link's collision boxes' extent, our axes.
fn trunk_size(l: &urdf_rs::Link) -> Option<[f64; 3]> {
    let mut ext: Option<[f64; 3]> = None;
    for c in &l.collision {
        if let urdf_rs::Geometry::Box { size } = &c.geometry {
            let [x, y, z] = size.0;
            let e = ext.get_or_insert([0.0; 3]);
            // ROS x along becomes our y; y across our x.
            e[0] = e[0].max(y);
            e[1] = e[1].max(x);
            e[2] = e[2].max(z);
        }
    }
    ext
}

/// An inertia that no body of the link's mass and size could have.
fn inertia_check(name: &str, l: &urdf_rs::Link, notes: &mut Vec<String>) {
    let i = &l.inertial.inertia;
    let (a, b, c) = (i.ixx, i.iyy, i.izz);
    if l.inertial.mass.value < PLACEHOLDER_KG || (a == 0.0 && b == 0.0 && c == 0.0) {
        return;
    }
    let triangle =
        a + b >= c * (1.0 - 1e-6) && b + c >= a * (1.0 - 1e-6) && a + c >= b * (1.0 - 1e-6);
    let size = l
        .collision
        .iter()
        .filter_map(|c| match &c.geometry {
            urdf_rs::Geometry::Box { size } => Some(size.0.iter().copied().fold(0.0, f64::max)),
            urdf_rs::Geometry::Sphere { radius } => Some(2.0 * radius),
            urdf_rs::Geometry::Cylinder { radius, length } => Some(length.max(2.0 * radius)),
            _ => None,
        })
        .fold(0.0, f64::max);
    // No moment past m·d² for a body within a span d (a thin shell at d/2 has m·d²/4).
    let too_big = size > 0.0 && a.max(b).max(c) > l.inertial.mass.value * size * size;
    if !triangle || a < 0.0 || b < 0.0 || c < 0.0 || too_big {
        notes.push(format!(
            "link `{name}`: its inertia ({a:.3e}, {b:.3e}, {c:.3e}) cannot belong to {} kg within {:.3} m",
            l.inertial.mass.value, size
        ));
    }
}

/// A URDF's name (or a note naming one) in a TOML comment: on one line (a
/// control character, as a newline written `&#10;`, would end the comment).
fn comment(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// `v` rounded to 1e-6, as the import writes its numbers: read back, it
/// is the number written (no `0.10697700000000001`), and never `-0.0`.
fn round(v: f64) -> f64 {
    (v * 1e6).round() / 1e6 + 0.0
}

/// A number in a note, as [`round`] writes it.
fn num(v: f64) -> String {
    let s = format!("{}", round(v));
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

/// `base` with `overlay`'s tables merged in, key by key. An array is
/// replaced whole (the servo map), but `[[legs]]` entries that each have a
/// `number` merge into the leg of that number.
pub fn merge(base: &mut toml::Value, overlay: &toml::Value) {
    match (base, overlay) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(existing) if existing.is_table() && v.is_table() => merge(existing, v),
                    // [[legs]] entries with a `number` merge into that leg's.
                    Some(toml::Value::Array(legs)) if k == "legs" && numbered(v) => {
                        for entry in v.as_array().into_iter().flatten() {
                            let n = entry.get("number");
                            match legs.iter_mut().find(|l| l.get("number") == n) {
                                Some(leg) => merge(leg, entry),
                                None => legs.push(entry.clone()),
                            }
                        }
                    }
                    _ => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, o) => *b = o.clone(),
    }
}

/// Whether the error at `field` of the robot file that `merge` made of
/// `import` and `overlay` (`merged`) is the overlay's: a value the overlay
/// gives, or a field inside a table or array that is the overlay's alone
/// (one the import has not, or an array it replaced whole). Then the field
/// as the overlay has it (its own `[[legs]]` entry's index), else `None`.
pub fn overlay_field(
    import: &toml::Value,
    overlay: &toml::Value,
    merged: &toml::Value,
    field: &str,
) -> Option<String> {
    if field.is_empty() {
        return None;
    }
    let mut out: Vec<String> = Vec::new();
    let (mut o, mut i, mut m) = (Some(overlay), Some(import), Some(merged));
    // The node reached is the overlay's alone: everything under it is too.
    let mut owned = false;
    let parts: Vec<&str> = field.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (*part, None),
        };
        let Some(ov) = o.and_then(|o| o.get(name)) else {
            // A field the overlay's own table lacks (one serde misses).
            if owned {
                out.extend(parts[k..].iter().map(|p| p.to_string()));
                return Some(out.join("."));
            }
            return None;
        };
        let iv = i.and_then(|i| i.get(name));
        let mv = m.and_then(|m| m.get(name));
        let merges = k == 0 && name == "legs" && numbered(ov) && iv.is_some_and(|v| v.is_array());
        owned |= iv.is_none() || !(ov.is_table() || merges);
        match index {
            Some(n) if merges => {
                // legs[n] of the merged file: the overlay's entry of its number.
                let entry = mv.and_then(|v| v.get(n));
                let number = entry.and_then(|e| e.get("number"));
                let ours = ov
                    .as_array()?
                    .iter()
                    .position(|e| e.get("number") == number)?;
                out.push(format!("{name}[{ours}]"));
                o = ov.get(ours);
                let theirs = iv
                    .and_then(|v| v.as_array())
                    .and_then(|a| a.iter().find(|e| e.get("number") == number));
                owned |= theirs.is_none();
                i = theirs;
                m = entry;
            }
            Some(n) => {
                out.push(format!("{name}[{n}]"));
                o = ov.get(n);
                i = None;
                m = mv.and_then(|v| v.get(n));
            }
            None => {
                out.push(name.to_string());
                o = Some(ov);
                i = iv;
                m = mv;
            }
        }
        if o.is_none() {
            return owned.then(|| out.join("."));
        }
    }
    owned.then(|| out.join("."))
}

/// An array of tables that each have a `number`.
fn numbered(v: &toml::Value) -> bool {
    v.as_array().is_some_and(|a| {
        a.iter()
            .all(|e| e.get("number").is_some_and(toml::Value::is_integer))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `overlay_field` on the import's `[stance]` and two legs, merged
    /// with `overlay`.
    fn blamed(overlay: &str, field: &str) -> Option<String> {
        let import: toml::Value = "[stance]\ntrunk_height_m = 0.09\nfoot_reach_m = 0.1\n\n\
             [[legs]]\nnumber = 1\nyaw_deg = 0.0\n\n[[legs]]\nnumber = 2\nyaw_deg = 0.0\n"
            .parse()
            .unwrap();
        let overlay: toml::Value = overlay.parse().unwrap();
        let mut merged = import.clone();
        merge(&mut merged, &overlay);
        overlay_field(&import, &overlay, &merged, field)
    }

    #[test]
    fn an_error_is_the_overlays_where_it_gives_the_field_or_its_table_alone() {
        // A value it gives, and a key of its own in a table it merges into.
        let stance = "[stance]\ntrunk_height_m = -1.0\nbogus = 1\n";
        assert_eq!(
            blamed(stance, "stance.trunk_height_m").as_deref(),
            Some("stance.trunk_height_m")
        );
        assert_eq!(
            blamed(stance, "stance.bogus").as_deref(),
            Some("stance.bogus")
        );
        // The table it merges into, and a field it does not give: the import's.
        assert_eq!(blamed(stance, "stance"), None);
        assert_eq!(blamed(stance, "stance.foot_reach_m"), None);
        // A numbered [[legs]] entry is the leg of its number: merged legs[1]
        // is the overlay's legs[0].
        let leg = "[[legs]]\nnumber = 2\ntibia = { mass_kg = 0.2 }\n";
        assert_eq!(
            blamed(leg, "legs[1].tibia.width_m").as_deref(),
            Some("legs[0].tibia.width_m")
        );
        assert_eq!(blamed(leg, "legs[0].yaw_deg"), None);
        assert_eq!(blamed(leg, "legs[1]"), None);
        // Legs without numbers replace the import's whole: all the overlay's.
        let whole = "[[legs]]\nyaw_deg = 0.0\n";
        assert_eq!(
            blamed(whole, "legs[0].number").as_deref(),
            Some("legs[0].number")
        );
        assert_eq!(blamed(whole, ""), None);
    }
    /// Found by feeding the `urdf` fuzz target a deeply nested file (its
    /// mutations of 32 KB at most had not): urdf-rs walks the XML tree
    /// recursively, so 20,000 nested elements (140 KB) overflowed the stack
    /// of `gait robot import` (an abort, not an error). The nesting is now
    /// measured first, without recursion, and a URDF nested deeper than
    /// any is refused.
    #[test]
    fn a_urdf_nested_deeper_than_any_is_refused_not_a_stack_overflow() {
        let n = 100_000;
        let deep = format!(
            "<robot name=\"t\"><link name=\"base\">{}{}</link></robot>",
            "<x>".repeat(n),
            "</x>".repeat(n)
        );
        let e = to_toml(&deep, None).unwrap_err();
        assert!(e.contains("nest more than 100 deep"), "{e}");
        // As deep as allowed: read (and refused for what it lacks).
        let k = MAX_XML_DEPTH - 2;
        let ok = format!(
            "<robot name=\"t\"><link name=\"base\">{}{}</link></robot>",
            "<x>".repeat(k),
            "</x>".repeat(k)
        );
        let e = to_toml(&ok, None).unwrap_err();
        assert!(!e.contains("nest"), "{e}");
    }
}
