//! `gait drive --input keys`: the terminal's keys as they are pressed
//! (crossterm, raw mode), each a command, and a status line redrawn under
//! them. Raw mode ends when the keys are dropped, however the drive ends.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver};
use std::sync::Arc;

use crossterm::event::{self, Event as TermEvent, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use crate::drive::input::{Event, Input};
use crate::drive::{Command, Driver, Mode};
use crate::engine::Engine;

/// A key's step: 5 mm/s, 5 deg/s, 5 mm of body height.
const STEP: f64 = 5.0;

/// The keys, read on a thread of their own, which stops when they are
/// dropped (the REPL reads the terminal again after `:drive`).
pub struct Keys {
    rx: Receiver<Event>,
    stop: Arc<AtomicBool>,
    reader: Option<std::thread::JoinHandle<()>>,
}

impl Keys {
    /// Turns the terminal's raw mode on and starts reading keys;
    /// `stance_mm` is the body's height the keys move from.
    pub fn spawn(stance_mm: f64) -> Result<Keys, String> {
        crossterm::terminal::enable_raw_mode()
            .map_err(|e| format!("the terminal's keys cannot be read one by one: {e}"))?;
        let (tx, rx) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let stopped = Arc::clone(&stop);
        let reader = std::thread::spawn(move || {
            let mut keys = KeySetpoint {
                height: stance_mm,
                ..KeySetpoint::default()
            };
            while !stopped.load(Ordering::SeqCst) {
                // Waits a little at a time, so that it sees the stop.
                let ready = event::poll(std::time::Duration::from_millis(20));
                let event =
                    match ready.and_then(|r| if r { event::read().map(Some) } else { Ok(None) }) {
                        Ok(Some(TermEvent::Key(k))) if k.kind != KeyEventKind::Release => {
                            keys.command(k)
                        }
                        Ok(_) => continue,
                        Err(e) => Some(Event::Lost(format!("the terminal could not be read: {e}"))),
                    };
                let Some(event) = event else { continue };
                let lost = matches!(event, Event::Lost(_));
                if tx.send(event).is_err() || lost {
                    return;
                }
            }
        });
        Ok(Keys {
            rx,
            stop,
            reader: Some(reader),
        })
    }
}

impl Drop for Keys {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(r) = self.reader.take() {
            let _ = r.join();
        }
        let _ = crossterm::terminal::disable_raw_mode();
    }
}

impl Input for Keys {
    fn poll(&mut self, _period: u64) -> Vec<Event> {
        self.rx.try_iter().collect()
    }

    fn live(&self) -> bool {
        true
    }
}

/// What the keys have set so far: each press changes it by a step.
#[derive(Debug, Default)]
struct KeySetpoint {
    forward: f64,
    right: f64,
    turn: f64,
    /// The body's height, mm.
    height: f64,
}

impl KeySetpoint {
    /// The command a key gives, if any.
    fn command(&mut self, k: KeyEvent) -> Option<Event> {
        let mut c = Command::default();
        let ctrl = k.modifiers.contains(KeyModifiers::CONTROL);
        match k.code {
            KeyCode::Char('c') if ctrl => {
                // Raw mode takes Ctrl-C from the terminal: stop as its signal would.
                crate::interrupt::STOP.store(true, Ordering::SeqCst);
                return None;
            }
            // Ctrl-D ends, as at a prompt; other chords are not the keys.
            KeyCode::Char('d') if ctrl => {
                c.sit = true;
                return Some(Event::Command(c));
            }
            _ if ctrl || k.modifiers.contains(KeyModifiers::ALT) => return None,
            KeyCode::Up | KeyCode::Char('w') => self.forward += STEP,
            KeyCode::Down | KeyCode::Char('s') => self.forward -= STEP,
            KeyCode::Right | KeyCode::Char('d') => self.right += STEP,
            KeyCode::Left | KeyCode::Char('a') => self.right -= STEP,
            KeyCode::Char('q') => self.turn += STEP,
            KeyCode::Char('e') => self.turn -= STEP,
            KeyCode::Char(' ') => (self.forward, self.right, self.turn) = (0.0, 0.0, 0.0),
            KeyCode::Char('r') | KeyCode::Char('f') => {
                self.height += if k.code == KeyCode::Char('r') {
                    STEP
                } else {
                    -STEP
                };
                c.height_mm = Some(self.height);
            }
            KeyCode::Char('g') => {
                c.next_gait = true;
                return Some(Event::Command(c));
            }
            KeyCode::Char('t') => {
                (self.forward, self.right, self.turn) = (0.0, 0.0, 0.0);
                c.stand = true;
                return Some(Event::Command(c));
            }
            KeyCode::Char('x') | KeyCode::Esc => {
                c.sit = true;
                return Some(Event::Command(c));
            }
            _ => return None,
        }
        c.forward_mm_s = Some(self.forward);
        c.right_mm_s = Some(self.right);
        c.turn_deg_s = Some(self.turn);
        Some(Event::Command(c))
    }
}

/// The status line: velocity, gait, margin, CoG error, periods late.
#[derive(Default)]
pub struct Status {
    shown: u64,
}

impl Status {
    pub fn new() -> Status {
        Status::default()
    }

    /// Redraws the line every tenth of a second of drive time.
    /// `late`: the periods the simulation has fallen behind the clock.
    pub fn show(&mut self, driver: &Driver, engine: &Engine, late: u64) {
        let k = engine.periods();
        if k < self.shown + 10 {
            return;
        }
        self.shown = k;
        let Some(row) = engine.last() else { return };
        let ([right, forward], turn) = driver.command();
        let mode = match driver.mode() {
            Mode::Drive => "",
            Mode::Stand => " standing",
            Mode::Sit => " sitting down",
        };
        let line = format!(
            "t {:7.2} s  {}{mode}  fwd {forward:+.0} right {right:+.0} mm/s turn {turn:+.0} deg/s  \
             margin {:5.1} mm  d_euc {:4.1} mm  late {}  {}",
            row.t,
            driver.gait(),
            row.margin * 1e3,
            row.d_euc * 1e3,
            late,
            driver.note
        );
        let width = crossterm::terminal::size().map_or(100, |(w, _)| usize::from(w));
        let line: String = line.chars().take(width.saturating_sub(1)).collect();
        let mut err = std::io::stderr();
        let _ = write!(err, "\r{line}\x1b[K");
        let _ = err.flush();
    }
}

impl Drop for Status {
    fn drop(&mut self) {
        let _ = write!(std::io::stderr(), "\r\n");
    }
}
