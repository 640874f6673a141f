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
        file: file.to_path_buf(),
        location: None,
        field: String::new(),
        problem,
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
/// notes) and the overlay's path and text, if any.
pub fn from_urdf_str(
    text: &str,
    path: &Path,
    overlay: Option<(&Path, &str)>,
) -> Result<(Robot, String, Vec<String>), DescriptionError> {
    let err = |file: &Path, problem: String| DescriptionError {
        kind: FileKind::Robot,
        file: file.to_path_buf(),
        location: None,
        field: String::new(),
        problem,
    };
    // An error in the overlay's own text or fields.
    let overlay_err = |o: &Path, location, field: String, problem: String| DescriptionError {
        kind: FileKind::Overlay(path.to_path_buf()),
        file: o.to_path_buf(),
        location,
        field,
        problem,
    };
    let (overlay, otext) = match overlay {
        Some((o, t)) => (Some(o), t),
        None => (None, ""),
    };
    // The overlay's [urdf] table is for the import: where the foot is.
    let mut ov: Option<toml::Value> = None;
    let mut foot = None;
    if let Some(o) = overlay {
        let mut v: toml::Value = toml::from_str(otext).map_err(|e| {
            let at = e.span().map(|s| line_col(otext, s.start));
            let problem = format!("invalid TOML: {}", e.message().trim());
            overlay_err(o, at, String::new(), problem)
        })?;
        if let Some(u) = v.as_table_mut().and_then(|t| t.remove("urdf")) {
            let at: Option<[f64; 3]> = u.get("foot_m").and_then(|f| f.clone().try_into().ok());
            let r = u.get("foot_radius_m").and_then(toml::Value::as_float);
            let size = urdf::ABSURD;
            match (at, r) {
                (Some(at), Some(r))
                    if r > 0.0
                        && r <= size
                        && at.iter().all(|v| v.is_finite() && v.abs() <= size) =>
                {
                    foot = Some((at, r))
                }
                _ => {
                    return Err(overlay_err(
                        o,
                        locate_table(otext, "urdf"),
                        "urdf".into(),
                        "needs foot_m = [x, y, z] (m, in the tibia link's frame, each within ±1e6) and foot_radius_m, above 0 and at most 1e6".into(),
                    ))
                }
            }
        }
        ov = Some(v);
    }
    let (toml_text, mut notes) = urdf::to_toml(text, foot).map_err(|p| err(path, p))?;
    // A guess the overlay replaces is no longer one.
    let sets = |t: &str| ov.as_ref().is_some_and(|v| v.get(t).is_some());
    notes.retain(|n| {
        !(n.starts_with("the stance is guessed") && sets("stance")
            || n.starts_with("servo ids are guessed") && sets("servo"))
    });
    let mut value: toml::Value = toml_text.parse().map_err(|e| {
        err(
            path,
            format!("the import made TOML that does not parse: {e}"),
        )
    })?;
    let mut toml_text = toml_text;
    let import = value.clone();
    if let (Some(o), Some(ov)) = (overlay, &ov) {
        urdf::merge(&mut value, ov);
        toml_text = format!(
            "# Imported from {} with the overlay {} by `gait robot import`.\n{}",
            path.display(),
            o.display(),
            toml::to_string(&value).map_err(|e| overlay_err(
                o,
                None,
                String::new(),
                e.to_string()
            ))?
        );
    }
    let robot = Robot::from_toml_str(&toml_text, path).map_err(|mut e| {
        // A field the overlay gives (or a table it alone makes) is the
        // overlay's error, at its line.
        if let (Some(o), Some(ov)) = (overlay, &ov) {
            if let Some(f) = urdf::overlay_field(&import, ov, &value, &e.field) {
                return overlay_err(o, locate_table(otext, &f), f, e.problem);
            }
        }
        // Else the import's: no line of the URDF to point at.
        e.location = None;
        e.problem += match overlay {
            None => " (in the robot file the URDF makes: `gait robot import` prints it)",
            Some(_) => {
                " (in the robot file the URDF and its overlay make: `gait robot import` prints it)"
            }
        };
        e
    })?;
    Ok((robot, toml_text, notes))
}
