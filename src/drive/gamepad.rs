//! `gait drive --input gamepad`: a pad through Linux's joystick device
//! (/dev/input/jsN, the kernel's joydev: any pad it knows), read without a
//! crate: its events are 8 bytes (time, value, type, number). The sticks
//! set the velocity and turn, the buttons stand, sit, switch the gait and
//! move the body, as the robot file's `[drive]` maps them. The stick's
//! command is sent again every 0.1 s while the pad is there (a held stick
//! sends no events), so the deadman stands the robot only if the reader
//! stops; a pad unplugged (its device fails or ends) stands it and sits it
//! down.

use std::io::Read;
use std::sync::mpsc::{self, Receiver, TryRecvError};

use super::input::{Event, Input};
use super::Command;
use crate::robot::drive_map::DriveMap;

const BUTTON: u8 = 0x01;
const AXIS: u8 = 0x02;
/// Set on the events the device gives at open, its state then.
const INIT: u8 = 0x80;

/// The stick's command is repeated every this many control periods.
const REPEAT_PERIODS: u64 = 10;

/// One event of the joystick device.
#[derive(Debug, Clone, Copy, PartialEq)]
struct JsEvent {
    value: i16,
    kind: u8,
    number: u8,
}

impl JsEvent {
    fn of(b: [u8; 8]) -> JsEvent {
        JsEvent {
            value: i16::from_le_bytes([b[4], b[5]]),
            kind: b[6],
            number: b[7],
        }
    }
}

/// What the reader thread sends: the sticks' command or a button's.
enum Read_ {
    Sticks(Command),
    Button(Command),
    Lost(String),
}

pub struct Gamepad {
    rx: Receiver<Read_>,
    sticks: Command,
    last_sent: Option<u64>,
    changed: bool,
    done: bool,
}

impl Gamepad {
    /// Reads the device `from` (named `name`) with `map`; `stance_mm` is the
    /// body's height its buttons move from.
    pub fn spawn(
        mut from: impl Read + Send + 'static,
        name: String,
        map: DriveMap,
        stance_mm: f64,
    ) -> Gamepad {
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut axes = [0i16; 256];
            let mut height = stance_mm;
            let mut b = [0u8; 8];
            loop {
                if let Err(e) = from.read_exact(&mut b) {
                    let why = match e.kind() {
                        std::io::ErrorKind::UnexpectedEof => format!("the gamepad {name} ended"),
                        _ => format!("the gamepad {name} failed: {e} (unplugged?)"),
                    };
                    let _ = tx.send(Read_::Lost(why));
                    return;
                }
                let e = JsEvent::of(b);
                let sent = match e.kind & !INIT {
                    AXIS => {
                        axes[usize::from(e.number)] = e.value;
                        tx.send(Read_::Sticks(sticks(&map, &axes)))
                    }
                    // A press (not its release, nor the state at open).
                    BUTTON if e.value == 1 && e.kind & INIT == 0 => {
                        match button(&map, e.number, &mut height) {
                            Some(c) => tx.send(Read_::Button(c)),
                            None => Ok(()),
                        }
                    }
                    _ => Ok(()),
                };
                if sent.is_err() {
                    return;
                }
            }
        });
        Gamepad {
            rx,
            sticks: sticks(&DriveMap::default(), &[0; 256]),
            last_sent: None,
            changed: false,
            done: false,
        }
    }
}

/// The sticks' velocity and turn.
fn sticks(map: &DriveMap, axes: &[i16; 256]) -> Command {
    let axis = |n: u8, invert: bool| map.scale(axes[usize::from(n)], invert);
    Command {
        forward_mm_s: Some(axis(map.forward_axis, map.forward_invert) * map.max_forward_mm_s),
        right_mm_s: Some(axis(map.right_axis, map.right_invert) * map.max_right_mm_s),
        turn_deg_s: Some(axis(map.turn_axis, map.turn_invert) * map.max_turn_deg_s),
        ..Command::default()
    }
}

/// A button's command, if it has one.
fn button(map: &DriveMap, n: u8, height: &mut f64) -> Option<Command> {
    let mut c = Command::default();
    if n == map.stand_button {
        c.stand = true;
    } else if n == map.sit_button {
        c.sit = true;
    } else if n == map.gait_button {
        c.next_gait = true;
    } else if n == map.up_button || n == map.down_button {
        *height += if n == map.up_button { 5.0 } else { -5.0 };
        c.height_mm = Some(*height);
    } else {
        return None;
    }
    Some(c)
}

impl Input for Gamepad {
    fn poll(&mut self, period: u64) -> Vec<Event> {
        let (mut buttons, mut lost) = (Vec::new(), None);
        while !self.done {
            match self.rx.try_recv() {
                Ok(Read_::Sticks(c)) => {
                    self.changed |= c != self.sticks;
                    self.sticks = c;
                }
                Ok(Read_::Button(c)) => buttons.push(Event::Command(c)),
                Ok(Read_::Lost(why)) => {
                    self.done = true;
                    lost = Some(Event::Lost(why));
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => self.done = true,
            }
        }
        let mut out = Vec::new();
        let due = self.last_sent.is_none_or(|k| period >= k + REPEAT_PERIODS);
        // The sticks as they are, on a change and every 0.1 s; once more
        // when the pad's last events came with its end.
        if self.changed || (due && !self.done) {
            out.push(Event::Command(self.sticks.clone()));
            (self.last_sent, self.changed) = (Some(period), false);
        }
        out.extend(buttons);
        out.extend(lost);
        out
    }

    fn live(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A joystick device's event: time 0, `value`, `kind`, `number`.
    pub fn js(value: i16, kind: u8, number: u8) -> [u8; 8] {
        let v = value.to_le_bytes();
        [0, 0, 0, 0, v[0], v[1], kind, number]
    }

    #[test]
    fn the_left_stick_up_is_forward_at_full_scale_and_a_button_sits() {
        let mut bytes = Vec::new();
        bytes.extend(js(0, BUTTON | INIT, 1)); // the state at open: not a press
        bytes.extend(js(-32767, AXIS, 1)); // left stick up
        bytes.extend(js(1, BUTTON, 1)); // B: sit
        let mut g = Gamepad::spawn(
            std::io::Cursor::new(bytes),
            "js0".into(),
            DriveMap::default(),
            92.0,
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
        let got = g.poll(0);
        let Event::Command(sticks) = &got[0] else {
            panic!("{got:?}")
        };
        assert_eq!(sticks.forward_mm_s, Some(30.0));
        assert_eq!(sticks.turn_deg_s, Some(-0.0));
        assert!(matches!(&got[1], Event::Command(c) if c.sit), "{got:?}");
        assert_eq!(got[2], Event::Lost("the gamepad js0 ended".into()));
        assert_eq!(got.len(), 3);
    }

    #[test]
    fn a_stick_inside_the_deadzone_reads_zero_and_past_it_starts_from_zero() {
        let m = DriveMap::default();
        assert_eq!(m.scale(3000, false), 0.0); // 9 % of full scale
        let just_past = m.scale(3604, false); // 11 %
        assert!(just_past > 0.0 && just_past < 0.02, "{just_past}");
        assert_eq!(m.scale(32767, true), -1.0);
        assert_eq!(m.scale(i16::MIN, false), -1.0);
    }
}
