//! `gait calibrate`: each joint's zero (its servo's offset), the way it
//! turns (its sign) and, if asked, how far it goes (its limits), measured
//! one joint at a time with the user: by hand with the torque off, or with
//! the keys with the torque on. The servos it drives are behind [`Joints`]
//! (the serial bus families, and the PCA9685's channels, which have no
//! readings: there the pulse sent is the position).
//!
//! The keys are lines typed at the prompt: `+` or `-` one tick, `++` or
//! `--` ten, `+N` or `-N` N ticks (up to [`MAX_STEP`]), an empty line to
//! accept, `s` to skip the joint (keep the file's numbers), `q` to stop
//! (what was measured is kept).

use std::io::Write;
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::Duration;

use super::fault::BusFault;
use super::robot::RobotLink;
use crate::robot::kinematics::JOINT_NAMES;

/// The most ticks one key line moves a joint: 100 ticks is 29° of an AX-12
/// and 9° of an X-series servo, so a mistyped number cannot swing a leg.
pub const MAX_STEP: i32 = 100;

/// The servos as calibration drives them, in ticks.
pub trait Joints {
    /// Torque on or off on one servo.
    fn torque(&mut self, id: u8, on: bool) -> Result<(), String>;
    /// Sends a goal.
    fn goal(&mut self, id: u8, ticks: u16) -> Result<(), String>;
    /// Where the servo is (after the motion of its last goal, if any);
    /// `None` for servos that cannot say (PWM: the goal is the position).
    fn present(&mut self, id: u8) -> Result<Option<u16>, String>;
    /// The largest tick (`ticks - 1`).
    fn top(&self) -> u16;
    /// The end: every servo's torque off (PWM: every channel full off).
    fn all_off(&mut self) -> Result<(), String>;
}

/// One joint to calibrate.
#[derive(Debug, Clone, Copy)]
pub struct Joint {
    pub id: u8,
    /// Leg (from 1) and joint index (0 coxa, 1 femur, 2 tibia).
    pub leg: usize,
    pub joint: usize,
    /// The robot file's numbers, shown and kept when the joint is skipped.
    pub sign: i8,
    pub offset_deg: f64,
}

/// What one joint measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    pub id: u8,
    /// The servo's position at the joint's zero, ticks, and the offset it
    /// gives, degrees.
    pub zero_ticks: u16,
    pub offset_deg: f64,
    pub sign: i8,
    /// The kinematic limits, degrees, when asked for.
    pub limits_deg: Option<(f64, f64)>,
}

/// How calibration runs.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Torque on: the keys move the joints. Off: the user does, by hand.
    pub torque_on: bool,
    /// Also measure each joint's limits.
    pub limits: bool,
    /// The servos' ticks over their range, centred on `center`.
    pub ticks_per_deg: f64,
    pub center: u16,
    /// How long to wait for a line before looking at Ctrl-C again.
    pub poll: Duration,
}

/// How calibration ended: every joint done, or stopped part way (`q`, the
/// end of the input, Ctrl-C); what was measured is kept either way.
#[derive(Debug, Clone, PartialEq)]
pub enum Ended {
    Done,
    /// `q`.
    Quit,
    /// The input ended (no terminal, or Ctrl-D).
    InputEnded,
    Interrupted,
}

/// Where each joint's zero is, in the words the prompt uses.
pub const ZERO: [&str; 3] = [
    "the coxa pointing straight out from its mount (along the leg's yaw_deg)",
    "the femur level",
    "the tibia straight on from the femur (the leg stretched out)",
];

/// Which way is positive, per joint (docs: robots/hexapod.toml's frames).
pub const POSITIVE: [&str; 3] = [
    "counter-clockwise seen from above",
    "the femur up",
    "the tibia up (the knee opening)",
];

/// A line of the user's, or why there is none.
enum Line {
    Text(String),
    End,
    Interrupted,
}

/// The session: the joints, the lines typed, the prompt's output.
pub struct Session<'a> {
    pub joints: &'a mut dyn Joints,
    pub lines: Receiver<String>,
    pub out: &'a mut dyn Write,
    pub stop: &'a std::sync::atomic::AtomicBool,
    pub opts: Options,
}

/// What a key line asks.
#[derive(Debug, PartialEq)]
enum Key {
    Move(i32),
    Accept,
    Skip,
    Quit,
}

fn key(line: &str) -> Result<Key, String> {
    let l = line.trim();
    Ok(match l {
        "" => Key::Accept,
        "s" | "skip" => Key::Skip,
        "q" | "quit" => Key::Quit,
        "+" => Key::Move(1),
        "-" => Key::Move(-1),
        "++" => Key::Move(10),
        "--" => Key::Move(-10),
        _ => {
            let n: i32 = l
                .parse()
                .map_err(|_| format!("`{l}`: type + or - (a tick), ++ or -- (ten), +N or -N, Enter to accept, s to skip, q to stop"))?;
            if n == 0 || n.abs() > MAX_STEP {
                return Err(format!("`{l}`: move 1 to {MAX_STEP} ticks at a time"));
            }
            Key::Move(n)
        }
    })
}

impl Session<'_> {
    fn say(&mut self, text: &str) {
        let _ = writeln!(self.out, "{text}");
        let _ = self.out.flush();
    }

    fn next_line(&mut self) -> Line {
        loop {
            if self.stop.load(std::sync::atomic::Ordering::SeqCst) {
                return Line::Interrupted;
            }
            match self.lines.recv_timeout(self.opts.poll) {
                Ok(l) => return Line::Text(l),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return Line::End,
            }
        }
    }

    /// The servo's position: its reading, or the goal where it has none.
    fn position(&mut self, id: u8, goal: u16) -> Result<u16, String> {
        Ok(self.joints.present(id)?.unwrap_or(goal))
    }

    /// One step of a joint: the user moves it (by the keys or by hand) and
    /// accepts; the position then. `Err(Ended)` when the user stops.
    fn step(&mut self, j: &Joint, ask: &str, start: u16) -> Result<Option<u16>, Stop> {
        let mut goal = start;
        loop {
            let at = self.position(j.id, goal).map_err(Stop::Fault)?;
            let deg = (f64::from(at) - f64::from(self.opts.center)) / self.opts.ticks_per_deg;
            let text = format!("  {ask}: at {at} ticks (servo angle {deg:.1}°) > ");
            let _ = write!(self.out, "{text}");
            let _ = self.out.flush();
            let line = match self.next_line() {
                Line::Text(l) => l,
                Line::End => return Err(Stop::Ended(Ended::InputEnded)),
                Line::Interrupted => return Err(Stop::Ended(Ended::Interrupted)),
            };
            match key(&line) {
                Ok(Key::Accept) => {
                    let _ = writeln!(self.out);
                    return Ok(Some(self.position(j.id, goal).map_err(Stop::Fault)?));
                }
                Ok(Key::Skip) => return Ok(None),
                Ok(Key::Quit) => return Err(Stop::Ended(Ended::Quit)),
                Ok(Key::Move(n)) if self.opts.torque_on => {
                    let base = i32::from(self.position(j.id, goal).map_err(Stop::Fault)?);
                    let g = (base + n).clamp(0, i32::from(self.joints.top()));
                    goal = g as u16;
                    self.joints.goal(j.id, goal).map_err(Stop::Fault)?;
                }
                Ok(Key::Move(_)) => {
                    self.say("\n  the torque is off: move the joint by hand, then Enter")
                }
                Err(e) => self.say(&format!("\n  {e}")),
            }
        }
    }

    /// One joint: its zero, its sign, and its limits if asked.
    fn joint(&mut self, j: &Joint) -> Result<Option<Measured>, Stop> {
        let name = JOINT_NAMES[j.joint];
        self.say(&format!(
            "leg {} {name} (servo {}): file offset {:.2}°, sign {:+}",
            j.leg, j.id, j.offset_deg, j.sign
        ));
        let start = self.joints.present(j.id).map_err(Stop::Fault)?;
        // A servo without readings starts at the file's zero; one with them
        // where it is (torque on holds it there: nothing moves).
        let file_zero = (f64::from(self.opts.center) + j.offset_deg * self.opts.ticks_per_deg)
            .round()
            .clamp(0.0, f64::from(self.joints.top())) as u16;
        let start = start.unwrap_or(file_zero);
        if self.opts.torque_on {
            self.joints.goal(j.id, start).map_err(Stop::Fault)?;
            self.joints.torque(j.id, true).map_err(Stop::Fault)?;
        }
        let ask = format!("move it to its zero, {}", ZERO[j.joint]);
        let Some(zero) = self.step(j, &ask, start)? else {
            self.say("  skipped: the file's numbers stay");
            return Ok(None);
        };
        let sign = loop {
            let ask = format!("now a little the positive way, {}", POSITIVE[j.joint]);
            let Some(moved) = self.step(j, &ask, zero)? else {
                break j.sign;
            };
            match i32::from(moved) - i32::from(zero) {
                d if d.abs() < 2 => self.say("  it moved under 2 ticks: move it further"),
                d => break if d > 0 { 1 } else { -1 },
            }
        };
        let offset_deg = (f64::from(zero) - f64::from(self.opts.center)) / self.opts.ticks_per_deg;
        let tpd = self.opts.ticks_per_deg;
        let kinematic =
            move |ticks: u16| (f64::from(ticks) - f64::from(zero)) / tpd * f64::from(sign);
        let limits_deg = if self.opts.limits {
            let low = self.step(j, "now as far as it goes the negative way", zero)?;
            let high = self.step(j, "and as far as it goes the positive way", zero)?;
            match (low, high) {
                (Some(a), Some(b)) => {
                    let (a, b) = (kinematic(a), kinematic(b));
                    Some((a.min(b), a.max(b)))
                }
                _ => None,
            }
        } else {
            None
        };
        if self.opts.torque_on {
            // Back to the zero, where the next joints' are measured from.
            self.joints.goal(j.id, zero).map_err(Stop::Fault)?;
        }
        self.say(&format!(
            "  measured: offset {offset_deg:.2}°, sign {sign:+}{}",
            limits_deg.map_or(String::new(), |(a, b)| format!(
                ", limits {a:.1}° to {b:.1}°"
            ))
        ));
        Ok(Some(Measured {
            id: j.id,
            zero_ticks: zero,
            offset_deg,
            sign,
            limits_deg,
        }))
    }

    /// Every joint in turn; what was measured, and how it ended.
    pub fn run(&mut self, joints: &[Joint]) -> Result<(Vec<Measured>, Ended), String> {
        let mut done = Vec::new();
        for j in joints {
            match self.joint(j) {
                Ok(Some(m)) => done.push(m),
                Ok(None) => {}
                Err(Stop::Ended(how)) => return Ok((done, how)),
                Err(Stop::Fault(e)) => return Err(e),
            }
        }
        Ok((done, Ended::Done))
    }
}

/// Why a joint's steps stopped early.
enum Stop {
    Ended(Ended),
    Fault(String),
}

/// `gait calibrate` on the bus: goals are followed until the servo is
/// there (or a second has passed: a joint pushed against something stays
/// short of its goal, and its reading is what counts).
impl Joints for RobotLink {
    fn torque(&mut self, id: u8, on: bool) -> Result<(), String> {
        self.set_torque(id, on).map_err(|e| e.to_string())
    }

    fn goal(&mut self, id: u8, ticks: u16) -> Result<(), String> {
        let g = self.family.bus().goal_position;
        let bytes = self.family.bytes(g.len, u32::from(ticks));
        self.write(id, g.addr, &bytes).map_err(|e| e.to_string())?;
        for _ in 0..100 {
            let at = self.present_ticks(id).map_err(|e| e.to_string())?;
            if at.abs_diff(ticks) <= 1 {
                break;
            }
            self.clock.sleep(Duration::from_millis(10));
        }
        Ok(())
    }

    fn present(&mut self, id: u8) -> Result<Option<u16>, String> {
        self.present_ticks(id).map(Some).map_err(|e| e.to_string())
    }

    fn top(&self) -> u16 {
        (self.family.ticks - 1) as u16
    }

    fn all_off(&mut self) -> Result<(), String> {
        self.torque_off().map_err(|e| e.to_string())
    }
}

impl RobotLink {
    /// Calibration's start: every servo answers with its family's model,
    /// its torque goes off, and its position limits open to the whole range
    /// (a map with wrong offsets may have written limits that hold a joint
    /// away from its zero). `gait run` writes the joints' limits again.
    pub fn open_for_calibration(&mut self) -> Result<(), BusFault> {
        let joints = self.map.joints.clone();
        let t = *self.family.bus();
        for j in &joints {
            self.check_model(j.id)?;
            self.set_torque(j.id, false)?;
            for (r, v) in [(t.min_position, 0), (t.max_position, self.family.ticks - 1)] {
                let bytes = self.family.bytes(r.len, v);
                self.write(j.id, r.addr, &bytes)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;
    use std::sync::atomic::AtomicBool;

    /// Servos that go where they are sent.
    struct Obedient(BTreeMap<u8, u16>);

    impl Joints for Obedient {
        fn torque(&mut self, _: u8, _: bool) -> Result<(), String> {
            Ok(())
        }
        fn goal(&mut self, id: u8, ticks: u16) -> Result<(), String> {
            self.0.insert(id, ticks);
            Ok(())
        }
        fn present(&mut self, id: u8) -> Result<Option<u16>, String> {
            Ok(self.0.get(&id).copied())
        }
        fn top(&self) -> u16 {
            1023
        }
        fn all_off(&mut self) -> Result<(), String> {
            Ok(())
        }
    }

    fn session(
        lines: &[&str],
        servos: &mut Obedient,
        limits: bool,
    ) -> (Vec<Measured>, Ended, String) {
        let (tx, rx) = std::sync::mpsc::channel();
        for l in lines {
            tx.send(l.to_string()).unwrap();
        }
        drop(tx);
        let mut out = Vec::new();
        let stop = AtomicBool::new(false);
        let mut s = Session {
            joints: servos,
            lines: rx,
            out: &mut out,
            stop: &stop,
            opts: Options {
                torque_on: true,
                limits,
                ticks_per_deg: 1024.0 / 300.0,
                center: 512,
                poll: Duration::from_millis(10),
            },
        };
        let joints = [
            Joint {
                id: 1,
                leg: 1,
                joint: 0,
                sign: 1,
                offset_deg: 0.0,
            },
            Joint {
                id: 2,
                leg: 1,
                joint: 1,
                sign: 1,
                offset_deg: 0.0,
            },
        ];
        let (m, how) = s.run(&joints).unwrap();
        (m, how, String::from_utf8(out).unwrap())
    }

    /// Keys move the servo; Enter takes its position; the sign is the way
    /// the user then turned it; a bad key says what the keys are.
    #[test]
    fn the_keys_find_the_zero_and_the_sign() {
        let mut servos = Obedient(BTreeMap::from([(1, 512), (2, 512)]));
        let (m, how, out) = session(
            &[
                "++", "++", "+3", "", "-", "-4", "", "x", "-20", "", "--", "",
            ],
            &mut servos,
            false,
        );
        assert_eq!(how, Ended::Done);
        // Servo 1: 23 ticks up is its zero (6.74°), then 5 down: sign −1.
        assert_eq!(m[0].zero_ticks, 535);
        assert!((m[0].offset_deg - 23.0 * 300.0 / 1024.0).abs() < 1e-9);
        assert_eq!(m[0].sign, -1);
        // Servo 2: 20 down, then 10 further down: sign −1 too.
        assert_eq!((m[1].zero_ticks, m[1].sign), (492, -1));
        assert!(out.contains("`x`: type + or -"), "{out}");
        assert!(out.contains("leg 1 femur (servo 2)"), "{out}");
    }

    /// `s` keeps the file's numbers; the end of the input stops with what
    /// was measured (told apart from `q`); limits come out in the joint's
    /// own angles.
    #[test]
    fn skip_quit_and_limits() {
        let mut servos = Obedient(BTreeMap::from([(1, 512), (2, 512)]));
        let (m, how, _) = session(
            &["s", "+50", "", "+5", "", "-20", "-20", ""],
            &mut servos,
            true,
        );
        assert_eq!(how, Ended::InputEnded);
        assert!(
            m.is_empty(),
            "stopped before servo 2's limits: nothing whole"
        );
        let mut servos = Obedient(BTreeMap::from([(1, 512), (2, 512)]));
        let lines = ["s", "+50", "", "+5", "", "-40", "", "+80", ""];
        let (m, how, _) = session(&lines, &mut servos, true);
        assert_eq!(how, Ended::Done);
        let (lo, hi) = m[0].limits_deg.unwrap();
        // The zero is 562; the sign step left it at 567, 40 down is 527
        // (−35 ticks from the zero), then 80 up is 607 (+45).
        let tpd = 1024.0 / 300.0;
        assert!(
            (lo + 35.0 / tpd).abs() < 1e-9 && (hi - 45.0 / tpd).abs() < 1e-9,
            "{lo} {hi}"
        );
        assert_eq!(
            key("+101"),
            Err("`+101`: move 1 to 100 ticks at a time".into())
        );
    }
}
