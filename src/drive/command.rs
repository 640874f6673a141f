//! A drive's commands: one JSON object a line (`--input stdin`, a
//! `--replay` file), or what a key or a gamepad's stick sets. A command
//! sets what it names and leaves the rest as it was.

use serde::{Deserialize, Serialize};

/// One command. Velocities are the trunk's, in its own frame: forward is
/// +y, right is +x; a turn is counter-clockwise (to the left) positive.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Command {
    /// In a `--replay` file: the drive time it takes effect at, s (at the
    /// first control period starting then or later).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub forward_mm_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub right_mm_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_deg_s: Option<f64>,
    /// The body's pose, as the language's `pose` (height above the ground,
    /// roll, pitch, yaw, shift across and along).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_mm: Option<f64>,
    /// The swing's height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance_mm: Option<f64>,
    /// One of the file's gaits, from the next cycle's boundary.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gait: Option<String>,
    /// `true`: the file's next gait (after the last, the first).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub next_gait: bool,
    /// `true`: stop walking (at the cycle's end) and stand.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub stand: bool,
    /// `true`: stop, stand, and end the drive (the robot sits down).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub sit: bool,
}

impl Command {
    /// Reads one line; the error says what is wrong with it.
    pub fn parse(line: &str) -> Result<Command, String> {
        if !line.trim_start().starts_with('{') {
            return Err("not a JSON object: write one a line, e.g. {\"forward_mm_s\": 10}".into());
        }
        let mut de = serde_json::Deserializer::from_str(line);
        let c: Command = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let mut m = e.into_inner().to_string();
            // serde_json's "at line 1 column N" says where in the line.
            if let Some(i) = m.find(" at line ") {
                m.truncate(i);
            }
            match path.as_str() {
                "." | "" | "?" => m,
                _ if m.starts_with("unknown field") => m,
                field => format!("`{field}`: {m}"),
            }
        })?;
        de.end()
            .map_err(|_| "more after the object: one a line".to_string())?;
        for (name, v) in c.numbers() {
            if !v.is_finite() {
                return Err(format!("`{name}` is {v}, not a number"));
            }
        }
        if c.t.is_some_and(|t| t < 0.0) {
            return Err("`t` is before the drive's start".into());
        }
        Ok(c)
    }

    fn numbers(&self) -> Vec<(&'static str, f64)> {
        [
            ("t", self.t),
            ("forward_mm_s", self.forward_mm_s),
            ("right_mm_s", self.right_mm_s),
            ("turn_deg_s", self.turn_deg_s),
            ("height_mm", self.height_mm),
            ("roll_deg", self.roll_deg),
            ("pitch_deg", self.pitch_deg),
            ("yaw_deg", self.yaw_deg),
            ("x_mm", self.x_mm),
            ("y_mm", self.y_mm),
            ("clearance_mm", self.clearance_mm),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.map(|v| (n, v)))
        .collect()
    }

    /// Whether it sets anything of the body's pose.
    pub fn poses(&self) -> bool {
        self.height_mm.is_some()
            || self.roll_deg.is_some()
            || self.pitch_deg.is_some()
            || self.yaw_deg.is_some()
            || self.x_mm.is_some()
            || self.y_mm.is_some()
    }

    /// One line of JSON.
    pub fn to_line(&self) -> String {
        serde_json::to_string(self).expect("a command serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_sets_what_it_names() {
        let c = Command::parse(r#"{"forward_mm_s": 10, "turn_deg_s": 5}"#).unwrap();
        assert_eq!(c.forward_mm_s, Some(10.0));
        assert_eq!(c.turn_deg_s, Some(5.0));
        assert_eq!(c.right_mm_s, None);
        assert!(!c.stand && !c.poses());
        assert_eq!(Command::parse(&c.to_line()).unwrap(), c);
    }

    #[test]
    fn a_bad_line_says_what_is_wrong() {
        let e = Command::parse(r#"{"forwrd_mm_s": 10}"#).unwrap_err();
        assert!(
            e.starts_with("unknown field `forwrd_mm_s`, expected one of"),
            "{e}"
        );
        let e = Command::parse(r#"{"forward_mm_s": "fast"}"#).unwrap_err();
        assert_eq!(
            e,
            "`forward_mm_s`: invalid type: string \"fast\", expected f64"
        );
        assert_eq!(
            Command::parse("{").unwrap_err(),
            "EOF while parsing an object"
        );
        assert_eq!(
            Command::parse(r#"{"t": -1}"#).unwrap_err(),
            "`t` is before the drive's start"
        );
    }
}
