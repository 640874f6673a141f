//! The one error of robot and world files (and a URDF's overlay): which
//! file, where in it, which field, what is wrong.

use std::fmt;
use std::path::PathBuf;

/// Which kind of file a [`DescriptionError`] is about: its messages start
/// `robot file …`, `world file …` or `overlay file …`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FileKind {
    Robot,
    World,
    /// A URDF's overlay (`NAME.overlay.toml`): the URDF it is over.
    Overlay(PathBuf),
}

/// A robot or world file that cannot be used: which file, which field,
/// what is wrong. Written `KIND file PATH[:LINE:COL]: [field `F`: ]PROBLEM`.
#[derive(Debug, Clone, PartialEq)]
pub struct DescriptionError {
    pub kind: FileKind,
    pub file: PathBuf,
    /// `line:col` where the problem was found, when known.
    pub location: Option<(usize, usize)>,
    /// Dotted path of the field, e.g. `servo.map[3].id` or `fault[1].leg`;
    /// empty for the whole file.
    pub field: String,
    pub problem: String,
}

impl DescriptionError {
    /// A problem with the whole file (it cannot be read, it is not text).
    pub fn whole(kind: FileKind, file: PathBuf, problem: String) -> DescriptionError {
        DescriptionError {
            kind,
            file,
            location: None,
            field: String::new(),
            problem,
        }
    }
}

impl fmt::Display for DescriptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.kind {
            FileKind::Robot => "robot",
            FileKind::World => "world",
            FileKind::Overlay(_) => "overlay",
        };
        write!(f, "{kind} file {}", self.file.display())?;
        if let Some((line, col)) = self.location {
            write!(f, ":{line}:{col}")?;
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.problem)?;
        } else {
            write!(f, ": field `{}`: {}", self.field, self.problem)?;
        }
        match &self.kind {
            FileKind::Overlay(urdf) => write!(f, " (the overlay over {})", urdf.display()),
            FileKind::Robot | FileKind::World => Ok(()),
        }
    }
}

impl std::error::Error for DescriptionError {}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(kind: FileKind) -> DescriptionError {
        DescriptionError {
            kind,
            file: PathBuf::from("a.toml"),
            location: Some((3, 7)),
            field: "servo.map[3].id".into(),
            problem: "must be 1 to 253".into(),
        }
    }

    /// The three kinds read as robot, world and overlay files did before
    /// they shared this type.
    #[test]
    fn messages_name_the_kind_the_place_and_the_field() {
        assert_eq!(
            error(FileKind::Robot).to_string(),
            "robot file a.toml:3:7: field `servo.map[3].id`: must be 1 to 253"
        );
        assert_eq!(
            error(FileKind::World).to_string(),
            "world file a.toml:3:7: field `servo.map[3].id`: must be 1 to 253"
        );
        assert_eq!(
            error(FileKind::Overlay("r.urdf".into())).to_string(),
            "overlay file a.toml:3:7: field `servo.map[3].id`: must be 1 to 253 \
             (the overlay over r.urdf)"
        );
        let whole = DescriptionError::whole(FileKind::World, "w.toml".into(), "empty".into());
        assert_eq!(whole.to_string(), "world file w.toml: empty");
    }
}
