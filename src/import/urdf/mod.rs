//! A robot from a URDF (through urdf-rs): six chains of three revolute
//! joints from the base link become the robot description's legs, in our
//! order and frames, a [`Robot`] written through `Serialize` as the TOML a
//! robot file has (so the same validation applies), with a TOML overlay on
//! top for what the URDF lacks.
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
//!
//! The files: `numbers.rs` refuses a URDF's numbers that are not a
//! hexapod's, `mass.rs` weighs links, `tree.rs` makes the links a tree
//! from the base, `chain.rs` finds the legs in it, `describe.rs` makes the
//! robot of them, and `overlay.rs` merges an overlay into what it writes.

mod chain;
mod describe;
mod mass;
mod numbers;
mod overlay;
mod tree;

pub use chain::FootOverride;
pub use mass::{GUESSED_DENSITY, PLACEHOLDER_KG};
pub use numbers::ABSURD;
pub use overlay::{merge, overlay_field};

use crate::robot::Robot;

use chain::{check_coxas, legs};
use describe::{robot, LEG_NAMES};
use mass::{inertia_check, masses_from_collisions, placeholders};
use numbers::check_numbers;
use tree::Tree;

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
    notes.extend(placeholders(&urdf.links));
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

/// A URDF's name (or a note naming one) in a TOML comment: on one line (a
/// control character, as a newline written `&#10;`, would end the comment).
fn comment(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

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
