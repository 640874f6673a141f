//! A robot file's `[drive]` section: how `gait drive --input gamepad`
//! reads the pad (Linux's joystick device, /dev/input/jsN): which axis is
//! which command, at what full scale, and which button does what. Every
//! field has the default of a common pad (Xbox and PlayStation layouts:
//! the left stick walks, the right stick's x turns).

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriveMap {
    /// The axis for forward; pushed up, a Linux stick reads negative, so it
    /// is inverted.
    pub forward_axis: u8,
    pub forward_invert: bool,
    pub right_axis: u8,
    pub right_invert: bool,
    /// The axis for the turn; pushed right it reads positive, a clockwise
    /// turn, so it is inverted (counter-clockwise is positive).
    pub turn_axis: u8,
    pub turn_invert: bool,
    /// Full scale of each axis.
    pub max_forward_mm_s: f64,
    pub max_right_mm_s: f64,
    pub max_turn_deg_s: f64,
    /// A stick within this fraction of its centre reads zero.
    pub deadzone: f64,
    pub stand_button: u8,
    pub sit_button: u8,
    pub gait_button: u8,
    /// The body's height, 5 mm a press.
    pub down_button: u8,
    pub up_button: u8,
}

impl Default for DriveMap {
    fn default() -> DriveMap {
        DriveMap {
            forward_axis: 1,
            forward_invert: true,
            right_axis: 0,
            right_invert: false,
            turn_axis: 3,
            turn_invert: true,
            max_forward_mm_s: 30.0,
            max_right_mm_s: 30.0,
            max_turn_deg_s: 15.0,
            deadzone: 0.1,
            stand_button: 0,
            sit_button: 1,
            gait_button: 3,
            down_button: 4,
            up_button: 5,
        }
    }
}

impl DriveMap {
    /// The field that is wrong, and why.
    pub fn validate(&self) -> Result<(), (String, String)> {
        for (name, v) in [
            ("max_forward_mm_s", self.max_forward_mm_s),
            ("max_right_mm_s", self.max_right_mm_s),
            ("max_turn_deg_s", self.max_turn_deg_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err((
                    format!("drive.{name}"),
                    format!("must be 0 or more, not {v}"),
                ));
            }
        }
        if !(0.0..1.0).contains(&self.deadzone) {
            return Err((
                "drive.deadzone".into(),
                format!("must be at least 0 and below 1, not {}", self.deadzone),
            ));
        }
        let axes = [self.forward_axis, self.right_axis, self.turn_axis];
        if axes[0] == axes[1] || axes[0] == axes[2] || axes[1] == axes[2] {
            return Err((
                "drive.turn_axis".into(),
                format!("the forward, right and turn axes must differ, not {axes:?}"),
            ));
        }
        let buttons = [
            ("stand_button", self.stand_button),
            ("sit_button", self.sit_button),
            ("gait_button", self.gait_button),
            ("down_button", self.down_button),
            ("up_button", self.up_button),
        ];
        for (i, (name, b)) in buttons.iter().enumerate() {
            if let Some((other, _)) = buttons[..i].iter().find(|(_, o)| o == b) {
                return Err((
                    format!("drive.{name}"),
                    format!("button {b} is {other} already: each button does one thing"),
                ));
            }
        }
        Ok(())
    }

    /// An axis's reading (-32767 to 32767) as a fraction of its full scale,
    /// zero inside the deadzone.
    pub fn scale(&self, raw: i16, invert: bool) -> f64 {
        let v = (f64::from(raw) / 32767.0).clamp(-1.0, 1.0);
        let v = if v.abs() <= self.deadzone {
            0.0
        } else {
            // From the deadzone's edge, so the command starts at zero.
            v.signum() * (v.abs() - self.deadzone) / (1.0 - self.deadzone)
        };
        if invert {
            -v
        } else {
            v
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::robot::description::{Robot, DEFAULT_ROBOT_TOML};
    use std::path::Path;

    fn with(section: &str) -> Result<Robot, String> {
        let text = format!("{DEFAULT_ROBOT_TOML}\n[drive]\n{section}\n");
        Robot::from_toml_str(&text, Path::new("r.toml")).map_err(|e| e.to_string())
    }

    #[test]
    fn a_drive_section_maps_the_pad_and_a_wrong_one_names_its_field() {
        let r = with("max_turn_deg_s = 20\nturn_axis = 2").unwrap();
        let d = r.drive.unwrap();
        assert_eq!(
            (d.max_turn_deg_s, d.turn_axis, d.forward_axis),
            (20.0, 2, 1)
        );
        let e = with("deadzone = 1.5").unwrap_err();
        assert!(e.contains("drive.deadzone"), "{e}");
        assert!(e.contains("must be at least 0 and below 1, not 1.5"), "{e}");
        let e = with("turn_axis = 1").unwrap_err();
        assert!(
            e.contains("the forward, right and turn axes must differ"),
            "{e}"
        );
        let e = with("forward_axes = 1").unwrap_err();
        assert!(e.contains("forward_axes"), "{e}");
    }
}
