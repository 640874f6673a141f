//! A URDF's numbers: refused when they are not a hexapod's (NaN, infinite,
//! of the wrong sign, absurdly large), and rounded as the import writes them.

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
pub(super) fn check_numbers(urdf: &mut urdf_rs::Robot) -> Result<(), String> {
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

/// `v` rounded to 1e-6, as the import writes its numbers: read back, it
/// is the number written (no `0.10697700000000001`), and never `-0.0`.
pub(super) fn round(v: f64) -> f64 {
    (v * 1e6).round() / 1e6 + 0.0
}

/// A number in a note, as [`round`] writes it.
pub(super) fn num(v: f64) -> String {
    let s = format!("{}", round(v));
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}
