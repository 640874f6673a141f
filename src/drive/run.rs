//! A drive's loop: between two control periods, the input's commands to
//! the driver and the driver's plan to the engine; then the period, the
//! status line, and the wall clock when a simulation is steered live.

use std::io::Write;
use std::time::{Duration, Instant};

use super::input::{Event, Input};
use super::keys::Status;
use super::{Command, Driver};
use crate::rig::Rig;
use crate::run::Outcome;

/// What a drive's loop is given besides the rig and the driver.
pub struct Steering<'a> {
    pub input: &'a mut dyn Input,
    /// The keys' status line.
    pub status: Option<&'a mut Status>,
    /// Every command taken, stamped with its time (`--record`).
    pub record: Option<&'a mut dyn Write>,
    /// Keep to the wall clock: a simulation steered live.
    pub pace: bool,
}

/// Drives `rig` until the driver ends the drive, the run stops (a fall, a
/// fault, Ctrl-C), or the record cannot be written (its error).
pub fn steer(rig: &mut Rig, driver: &mut Driver, mut s: Steering<'_>) -> std::io::Result<()> {
    let wall = Instant::now();
    let period = rig.engine.control_period();
    let mut late = 0;
    loop {
        let k = rig.engine.periods();
        let now = rig.engine.time();
        for event in s.input.poll(k) {
            match event {
                Event::Command(c) => {
                    let taken = driver.apply(&c, now, &mut rig.engine);
                    if let Some(file) = s.record.as_mut() {
                        // To the microsecond (0.1, not 0.09999999999999999):
                        // a replay takes the period nearest its time.
                        let t = (now * 1e6).round() / 1e6;
                        let stamped = Command { t: Some(t), ..c };
                        writeln!(file, "{}", stamped.to_line())?;
                    }
                    if let (Err(e), None) = (taken, &s.status) {
                        crate::errln!("drive: t = {now:.2} s: refused: {e}");
                    }
                }
                Event::Bad(e) => crate::errln!("drive: {e}"),
                Event::Lost(why) => {
                    if s.status.is_none() {
                        crate::errln!("drive: t = {now:.2} s: {why}: standing, then sitting down");
                    }
                    driver.input_lost();
                }
            }
        }
        if !driver.before_period(&mut rig.engine, now) {
            return Ok(());
        }
        rig.period();
        if rig.engine.outcome() != &Outcome::Completed {
            return Ok(());
        }
        if let Some(st) = s.status.as_mut() {
            st.show(driver, &rig.engine, late);
        }
        if s.pace {
            let due = Duration::from_secs_f64(rig.engine.time());
            match due.checked_sub(wall.elapsed()) {
                Some(wait) => std::thread::sleep(wait),
                None if wall.elapsed() - due > Duration::from_secs_f64(period) => late += 1,
                None => {}
            }
        }
    }
}
