//! The robot of a URDF's six legs: the links and limits most legs share,
//! each leg's own where they differ, the trunk, and the guesses (the
//! stance, the servos), each with its note.

use std::collections::HashSet;

use crate::robot::description::{
    Foot, JointKind, LegLimits, LegMount, Limits, Link, Servo, ServoMapEntry, Stance, Trunk,
};
use crate::robot::Robot;

use super::chain::{joint_signs, link_mass, segment_lengths, zero_angles, Chain};
use super::numbers::round;
use super::tree::Tree;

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
pub(super) fn robot(
    urdf: &urdf_rs::Robot,
    tree: &Tree,
    chains: &[Chain],
    notes: &mut Vec<String>,
) -> Robot {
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
        drive: None,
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
pub(super) const LEG_NAMES: [&str; 6] = [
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
        family: Default::default(),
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
        // An AX-12A's figures are guessed: its estimated model with them.
        actuator: "ax12".into(),
        motor: None,
        pwm: None,
        map,
    }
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
