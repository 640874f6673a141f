//! Robots and gaits from other projects' files: URDF robot descriptions
//! (`urdf`) and OpenSHC gait files (`openshc`); and the one reader of a
//! robot file of either kind, TOML or URDF ([`load_robot`]).

use std::path::Path;

use crate::input::toml::{line_col, locate_table, read_toml_text};
use crate::input::{DescriptionError, FileKind};
use crate::robot::Robot;

pub mod openshc;
pub mod urdf;

/// Reads and validates a robot file: a regular file of at most
/// [`limit::TOML`](crate::input::files::limit::TOML) bytes; a `.urdf` is
/// imported ([`load_urdf`], with `NAME.overlay.toml` beside it if
/// there is one), and what had to be guessed is printed as notes.
pub fn load_robot(path: &Path) -> Result<Robot, DescriptionError> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
    {
        let overlay = path.with_extension("overlay.toml");
        let overlay = overlay.exists().then_some(overlay);
        let (robot, _, mut notes) = load_urdf(path, overlay.as_deref())?;
        if let Some(o) = &overlay {
            notes.insert(0, format!("the overlay {} is merged in", o.display()));
        }
        for n in notes {
            crate::errln!("note: {}: {n}", path.display());
        }
        return Ok(robot);
    }
    Robot::load_toml(path)
}

/// A URDF as a robot: the robot file it makes (with `overlay`'s tables
/// merged in), the robot, and the notes on what was guessed. A URDF that
/// is not a hexapod is an error naming the element.
pub fn load_urdf(
    path: &Path,
    overlay: Option<&Path>,
) -> Result<(Robot, String, Vec<String>), DescriptionError> {
    let err = |file: &Path, problem: String, kind: FileKind| DescriptionError {
        kind,
        ..err_in(file, problem)
    };
    let bytes = crate::input::files::read_limited(path, crate::input::files::limit::URDF)
        .map_err(|e| err(path, format!("cannot read it: {e}"), FileKind::Robot))?;
    let text = crate::input::files::text_of(bytes)
        .map_err(|e| err(path, e.to_string(), FileKind::Robot))?;
    let otext = overlay
        .map(|o| read_toml_text(o).map_err(|p| err(o, p, FileKind::Overlay(path.to_path_buf()))))
        .transpose()?;
    from_urdf_str(&text, path, overlay.zip(otext.as_deref()))
}

/// [`load_urdf`] of texts: the URDF's `text` (`path` names it in errors and
/// notes) and the overlay's path and text, if any. The robot file made is
/// the imported robot written through `Serialize` (with the overlay's
/// tables merged in), after a header of where it is from and the notes.
pub fn from_urdf_str(
    text: &str,
    path: &Path,
    overlay: Option<(&Path, &str)>,
) -> Result<(Robot, String, Vec<String>), DescriptionError> {
    let err = |problem: String| err_in(path, problem);
    let ov = overlay.map(|(o, t)| read_overlay(o, t, path)).transpose()?;
    let foot = ov.as_ref().and_then(|(_, foot)| *foot);
    let urdf::Imported {
        robot,
        mut notes,
        joints,
    } = urdf::import(text, foot).map_err(err)?;
    // A guess the overlay replaces is no longer one.
    let sets = |t: &str| ov.as_ref().is_some_and(|(v, _)| v.get(t).is_some());
    notes.retain(|n| {
        !(n.starts_with("the stance is guessed") && sets("stance")
            || n.starts_with("servo ids are guessed") && sets("servo"))
    });
    let source = path.display().to_string();
    let Some(((o, otext), (ov, _))) = overlay.zip(ov) else {
        let body = urdf::body(&robot).map_err(err)?;
        let toml_text = urdf::header(&source, None, &notes, &joints) + &body;
        let robot = Robot::from_toml_str(&toml_text, path).map_err(|e| made_error(e, false))?;
        return Ok((robot, toml_text, notes));
    };
    let import = toml::Value::try_from(&robot).map_err(|e| err(e.to_string()))?;
    let mut value = import.clone();
    urdf::merge(&mut value, &ov);
    let body = urdf::body(&value).map_err(|e| DescriptionError {
        kind: FileKind::Overlay(path.to_path_buf()),
        ..err_in(o, e)
    })?;
    let header = urdf::header(&source, Some(&o.display().to_string()), &notes, &joints);
    let toml_text = header + &body;
    let robot = Robot::from_toml_str(&toml_text, path).map_err(|e| {
        // A field the overlay gives (or a table it alone makes) is the
        // overlay's error, at its line.
        match urdf::overlay_field(&import, &ov, &value, &e.field) {
            Some(f) => DescriptionError {
                kind: FileKind::Overlay(path.to_path_buf()),
                location: locate_table(otext, &f),
                field: f,
                problem: e.problem,
                ..err_in(o, String::new())
            },
            None => made_error(e, true),
        }
    })?;
    Ok((robot, toml_text, notes))
}

/// An error of `file`'s, at no place in it.
fn err_in(file: &Path, problem: String) -> DescriptionError {
    DescriptionError {
        kind: FileKind::Robot,
        file: file.to_path_buf(),
        location: None,
        field: String::new(),
        problem,
    }
}

/// An error in the robot file the import made (with an `overlay`, or
/// not): the URDF's, with no line of it to point at.
fn made_error(mut e: DescriptionError, overlay: bool) -> DescriptionError {
    e.location = None;
    e.problem += if overlay {
        " (in the robot file the URDF and its overlay make: `gait robot import` prints it)"
    } else {
        " (in the robot file the URDF makes: `gait robot import` prints it)"
    };
    e
}

/// The overlay `o`'s `text` (over the URDF at `urdf`) as TOML, without its
/// `[urdf]` table, and that table's foot, if it gives one.
fn read_overlay(
    o: &Path,
    text: &str,
    urdf: &Path,
) -> Result<(toml::Value, Option<urdf::FootOverride>), DescriptionError> {
    // An error in the overlay's own text or fields.
    let overlay_err = |location, field: String, problem: String| DescriptionError {
        kind: FileKind::Overlay(urdf.to_path_buf()),
        location,
        field,
        ..err_in(o, problem)
    };
    let mut v: toml::Value = toml::from_str(text).map_err(|e| {
        let at = e.span().map(|s| line_col(text, s.start));
        overlay_err(
            at,
            String::new(),
            format!("invalid TOML: {}", e.message().trim()),
        )
    })?;
    // The overlay's [urdf] table is for the import: where the foot is.
    let Some(u) = v.as_table_mut().and_then(|t| t.remove("urdf")) else {
        return Ok((v, None));
    };
    let at: Option<[f64; 3]> = u.get("foot_m").and_then(|f| f.clone().try_into().ok());
    let r = u.get("foot_radius_m").and_then(toml::Value::as_float);
    let size = urdf::ABSURD;
    match (at, r) {
        (Some(at), Some(r))
            if r > 0.0 && r <= size && at.iter().all(|v| v.is_finite() && v.abs() <= size) =>
        {
            Ok((v, Some((at, r))))
        }
        _ => Err(overlay_err(
            locate_table(text, "urdf"),
            "urdf".into(),
            "needs foot_m = [x, y, z] (m, in the tibia link's frame, each within ±1e6) and foot_radius_m, above 0 and at most 1e6".into(),
        )),
    }
}
