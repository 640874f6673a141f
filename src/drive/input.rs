//! Where a drive's commands come from: a stream read as it comes (stdin,
//! one JSON object a line), a script of timed commands (`--replay`), or
//! the keys ([`super::keys`]). Each is polled between control periods.

use std::io::{BufRead, Read};
use std::sync::mpsc::{self, Receiver, TryRecvError};

use super::Command;

/// What an input gave since it was last polled.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    Command(Command),
    /// A line that is not a command: what is wrong with it, and where.
    Bad(String),
    /// The input is gone, and why.
    Lost(String),
}

/// A source of commands, polled at each control period `period`.
pub trait Input {
    fn poll(&mut self, period: u64) -> Vec<Event>;
    /// Whether the drive keeps to the wall clock for it (a person or a
    /// program steering live), rather than running as fast as it can.
    fn live(&self) -> bool;
}

/// The longest line a stream's command may be, bytes: a line that never
/// ends is read no further than this (and skipped to its end).
const MAX_LINE: usize = 64 << 10;

/// One line into `buf` (without reading more than [`MAX_LINE`] of it into
/// memory): `None` at the end, `Some(false)` for a line too long (the rest
/// of it read and dropped).
fn read_line(from: &mut impl BufRead, buf: &mut Vec<u8>) -> std::io::Result<Option<bool>> {
    let n = from.by_ref().take(MAX_LINE as u64).read_until(b'\n', buf)?;
    if n == 0 {
        return Ok(None);
    }
    if buf.len() < MAX_LINE || buf.ends_with(b"\n") {
        return Ok(Some(true));
    }
    loop {
        let chunk = from.fill_buf()?;
        if chunk.is_empty() {
            return Ok(Some(false));
        }
        match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => {
                from.consume(i + 1);
                return Ok(Some(false));
            }
            None => {
                let len = chunk.len();
                from.consume(len);
            }
        }
    }
}

/// Lines read on a thread of their own as they come, each a command.
pub struct Lines {
    rx: Receiver<Event>,
    done: bool,
}

impl Lines {
    /// Reads `from` (standard input) named `name` in messages.
    pub fn spawn(mut from: impl BufRead + Send + 'static, name: &'static str) -> Lines {
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            for n in 1.. {
                bytes.clear();
                let event = match read_line(&mut from, &mut bytes) {
                    Ok(None) => Event::Lost(format!("{name} ended")),
                    Ok(Some(false)) => Event::Bad(format!(
                        "{name} line {n}: longer than {} KiB, not a command",
                        MAX_LINE >> 10
                    )),
                    Ok(Some(true)) => match std::str::from_utf8(&bytes) {
                        Ok(l) if l.trim().is_empty() => continue,
                        Ok(l) => match Command::parse(l.trim_start_matches('\u{feff}')) {
                            Ok(c) => Event::Command(c),
                            Err(e) => Event::Bad(format!("{name} line {n}: {e}")),
                        },
                        Err(_) => Event::Bad(format!("{name} line {n}: not UTF-8 text")),
                    },
                    Err(e) => Event::Lost(format!("{name} could not be read: {e}")),
                };
                let lost = matches!(event, Event::Lost(_));
                if tx.send(event).is_err() || lost {
                    return;
                }
            }
        });
        Lines { rx, done: false }
    }
}

impl Input for Lines {
    fn poll(&mut self, _period: u64) -> Vec<Event> {
        let mut out = Vec::new();
        while !self.done {
            match self.rx.try_recv() {
                Ok(e) => {
                    self.done = matches!(e, Event::Lost(_));
                    out.push(e);
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => self.done = true,
            }
        }
        out
    }

    fn live(&self) -> bool {
        true
    }
}

/// The latest time a script may give, s: a day.
pub const MAX_SCRIPT_S: f64 = 86_400.0;

/// A script of commands, each at its time (`"t"`, s): what `--record`
/// wrote, or one written by hand. Its end is the input's end.
pub struct Script {
    /// (period, command), in order.
    commands: std::collections::VecDeque<(u64, Command)>,
    ended: bool,
}

impl Script {
    /// Reads a whole script; `period` is the control period, s. A line that
    /// is not a command, or a time before the line above's, is an error
    /// naming the line.
    pub fn read(text: &str, name: &str, period: f64) -> Result<Script, String> {
        let mut commands = std::collections::VecDeque::new();
        let mut last = 0;
        for (n, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let at = |e: String| format!("{name}:{}: {e}", n + 1);
            let c = Command::parse(line.trim_start_matches('\u{feff}')).map_err(at)?;
            if c.t.is_some_and(|t| t > MAX_SCRIPT_S) {
                return Err(at(format!(
                    "`t` {} s is past a day: a script is at most {MAX_SCRIPT_S} s",
                    c.t.unwrap_or(0.0)
                )));
            }
            let k = match c.t {
                Some(t) => (t / period).round() as u64,
                None => last,
            };
            if k < last {
                return Err(at(format!(
                    "`t` {} is before the line above's ({} s)",
                    c.t.unwrap_or(0.0),
                    last as f64 * period
                )));
            }
            last = k;
            commands.push_back((k, c));
        }
        Ok(Script {
            commands,
            ended: false,
        })
    }
}

impl Input for Script {
    fn poll(&mut self, period: u64) -> Vec<Event> {
        let mut out = Vec::new();
        while self.commands.front().is_some_and(|(k, _)| *k <= period) {
            let (_, c) = self.commands.pop_front().expect("a command is due");
            out.push(Event::Command(c));
        }
        if self.commands.is_empty() && !self.ended {
            self.ended = true;
            // The same words from a file or from stdin: a replay's JSON is
            // its recording's, bit for bit.
            out.push(Event::Lost("the script ended".into()));
        }
        out
    }

    fn live(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_script_gives_each_command_at_its_period_and_then_ends() {
        let text = "{\"t\": 0.5, \"forward_mm_s\": 10}\n\n{\"turn_deg_s\": 5}\n{\"t\": 2, \"stand\": true}\n";
        let mut s = Script::read(text, "drive.jsonl", 0.01).unwrap();
        assert_eq!(s.poll(49), vec![]);
        let at_50 = s.poll(50);
        assert_eq!(at_50.len(), 2, "{at_50:?}");
        assert_eq!(s.poll(199), vec![]);
        let end = s.poll(200);
        assert!(
            matches!(&end[..], [Event::Command(c), Event::Lost(_)] if c.stand),
            "{end:?}"
        );
        assert_eq!(s.poll(201), vec![]);
    }

    #[test]
    fn a_script_out_of_order_or_not_json_names_its_line() {
        let e = Script::read("{\"t\": 2}\n{\"t\": 1}\n", "s.jsonl", 0.01)
            .err()
            .unwrap();
        assert_eq!(e, "s.jsonl:2: `t` 1 is before the line above's (2 s)");
        let e = Script::read("{\"t\": 2}\nforward\n", "s.jsonl", 0.01)
            .err()
            .unwrap();
        assert_eq!(
            e,
            "s.jsonl:2: not a JSON object: write one a line, e.g. {\"forward_mm_s\": 10}"
        );
    }

    #[test]
    fn lines_come_as_they_are_read_and_the_end_is_a_loss() {
        let text = b"{\"forward_mm_s\": 10}\nnope\n".to_vec();
        let mut l = Lines::spawn(std::io::Cursor::new(text), "stdin");
        let mut got = Vec::new();
        while !got.iter().any(|e| matches!(e, Event::Lost(_))) {
            got.extend(l.poll(0));
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        assert!(matches!(&got[0], Event::Command(c) if c.forward_mm_s == Some(10.0)));
        assert!(
            matches!(&got[1], Event::Bad(m) if m.starts_with("stdin line 2: not a JSON object"))
        );
        assert_eq!(got[2], Event::Lost("stdin ended".into()));
    }

    #[test]
    fn a_line_that_never_ends_is_skipped_without_holding_it() {
        let mut text = vec![b'x'; 3 * MAX_LINE];
        text.extend(b"\n{\"stand\": true}\n");
        let mut l = Lines::spawn(std::io::Cursor::new(text), "stdin");
        let mut got = Vec::new();
        while !got.iter().any(|e| matches!(e, Event::Lost(_))) {
            got.extend(l.poll(0));
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        assert_eq!(
            got[0],
            Event::Bad("stdin line 1: longer than 64 KiB, not a command".into())
        );
        assert!(matches!(&got[1], Event::Command(c) if c.stand), "{got:?}");
    }
}
