//! Links' masses: guessed from their collision geometry when the URDF
//! gives none, and flagged when they are placeholders or their inertia
//! cannot be.

use super::numbers::num;

/// Below this a link's mass is a placeholder (a URDF made for kinematics).
pub const PLACEHOLDER_KG: f64 = 1e-3;

/// The density a link without `<inertial>` is given, kg/m³: an AX-12 is
/// 54.6 g in 32 × 50 × 40 mm (850 kg/m³), ABS 1,050.
pub const GUESSED_DENSITY: f64 = 1000.0;

/// Links without a mass (no `<inertial>`: urdf-rs reads 0 kg) get their
/// collision geometry's volume at [`GUESSED_DENSITY`]; the notes say which.
pub(super) fn masses_from_collisions(links: &mut [urdf_rs::Link]) -> Vec<String> {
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

/// An inertia that no body of the link's mass and size could have.
pub(super) fn inertia_check(name: &str, l: &urdf_rs::Link, notes: &mut Vec<String>) {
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

/// The note on `links` whose masses are placeholders (under
/// [`PLACEHOLDER_KG`]), if any are.
pub(super) fn placeholders(links: &[urdf_rs::Link]) -> Option<String> {
    let mut placeholders: Vec<&str> = links
        .iter()
        .filter(|l| l.inertial.mass.value < PLACEHOLDER_KG)
        .map(|l| l.name.as_str())
        .collect();
    placeholders.sort();
    (!placeholders.is_empty()).then(|| {
        format!(
            "{} of {} links have placeholder masses (under {} kg): {}; give the trunk's and the \
             segments' masses in the overlay",
            placeholders.len(),
            links.len(),
            PLACEHOLDER_KG,
            placeholders.join(", ")
        )
    })
}
