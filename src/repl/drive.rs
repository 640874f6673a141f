//! `:drive`: the session's gaits steered with the keys (crate::drive), on
//! the session's simulated robot and world, until `x` or Esc; then the
//! prompt again, with the drive's walks as the last run.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::sync::atomic::Ordering;

use super::commands::fail;
use super::locate;
use super::session::{Session, Status};
use crate::drive::keys::{Keys, Status as Line};
use crate::drive::{gaits, steer, Driver, Steering};
use crate::lang::Program;

impl Session {
    /// `:drive`
    pub(super) fn drive(&mut self, rest: &str, out: &mut String) -> Status {
        if !rest.is_empty() {
            return fail(out, "`:drive` takes nothing: it drives the session's gaits");
        }
        if !std::io::stdin().is_terminal() {
            return fail(out, "`:drive` reads the keys: it needs a terminal");
        }
        let text = self.source(&[]);
        let compiled = gaits::compile(locate::WHOLE, &text, &self.dir, &self.options());
        let (analysis, walks) = match compiled {
            Ok(c) => c,
            Err(e) => return fail(out, e),
        };
        let walks = match walks {
            Some(w) if !w.is_empty() => w,
            Some(_) => return fail(out, "no gait to drive: define one, or `:load` a file"),
            None => {
                out.push_str(&analysis.render());
                return Status::Failed;
            }
        };
        let program = Program {
            settings: walks[0].settings.clone(),
            steps: Vec::new(),
        };
        let mut rig = match self.rig(&program, &analysis.robot, true) {
            Ok(r) => r,
            Err(e) => return fail(out, e),
        };
        let stance = analysis.robot.stance.trunk_height_m * 1e3;
        let mut keys = match Keys::spawn(stance) {
            Ok(k) => k,
            Err(e) => return fail(out, e),
        };
        // In raw mode Ctrl-C is a key: the keys set the flag the rig stops on.
        crate::interrupt::STOP.store(false, Ordering::SeqCst);
        rig.stop_on(&crate::interrupt::STOP);
        let mut driver = Driver::new(analysis.robot.clone(), walks, None);
        let mut line = Line::new();
        let steering = Steering {
            input: &mut keys,
            status: Some(&mut line),
            record: None,
            pace: true,
        };
        // Nothing is recorded: the loop cannot fail.
        let _ = steer(&mut rig, &mut driver, steering);
        drop(line);
        drop(keys);
        crate::interrupt::STOP.store(false, Ordering::SeqCst);
        let ran = rig.finish();
        let _ = writeln!(
            out,
            "drove {} cycle{} of {}; {} commands",
            driver.tally.cycles,
            if driver.tally.cycles == 1 { "" } else { "s" },
            driver.gait_names().join(", "),
            driver.tally.commands
        );
        if !ran.report.walks.is_empty() {
            out.push_str(&crate::report::table(&ran.report.walks, false));
        }
        self.last_report = Some(ran.report);
        Status::Ok
    }
}
