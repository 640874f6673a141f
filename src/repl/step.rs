//! The paused simulation of `:step`, `:phase` and `:back`. It goes on from
//! where the last run stopped (the end of the run, or where Ctrl-C stopped
//! it): runs are deterministic, so replaying the run's periods gives its
//! state, and `:back` replays from the start to a phase boundary.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::engine::{Engine, TraceRow};
use crate::hw::imu::ImuSpec;
use crate::lang::Program;
use crate::rig::{Config, Rig};
use crate::run::Segment;

/// A paused simulation for `:step`, `:phase` and `:back`: the last run's
/// program, robot and world (not the session's world now: `:world` after a
/// run does not change the run being stepped through).
pub struct Stepper {
    program: Program,
    robot: crate::robot::Robot,
    world: crate::world::World,
    pub(super) rig: Rig,
    /// Periods at which a phase (or segment) began, in order.
    pub(super) boundaries: Vec<u64>,
    key: (Segment, u16, u16),
}

fn key_of(row: &TraceRow) -> (Segment, u16, u16) {
    (row.segment, row.walk, row.phase)
}

impl Stepper {
    pub(super) fn new(
        program: Program,
        robot: crate::robot::Robot,
        world: crate::world::World,
    ) -> Result<Stepper, String> {
        let rig = rig_in(&program, &robot, &world, false).map_err(|e| e.to_string())?;
        Ok(Stepper {
            program,
            robot,
            world,
            rig,
            boundaries: vec![0],
            key: (Segment::Startup, 0, 0),
        })
    }

    pub(super) fn engine(&self) -> &Engine {
        &self.rig.engine
    }

    /// One control period, noting where a phase begins.
    pub(super) fn advance(&mut self) {
        if self.engine().finished() {
            return;
        }
        self.rig.period();
        if let Some(row) = self.rig.engine.last() {
            let key = key_of(row);
            if key != self.key {
                self.key = key;
                self.boundaries.push(self.rig.engine.periods() - 1);
            }
        }
    }

    /// Runs until `periods` control periods have run, the run ends, or
    /// Ctrl-C sets `stop`; whether it was stopped.
    pub(super) fn advance_to(&mut self, periods: u64, stop: &AtomicBool) -> bool {
        while self.engine().periods() < periods && !self.engine().finished() {
            if stop.swap(false, Ordering::SeqCst) {
                return true;
            }
            self.advance();
        }
        false
    }

    /// Back to where the current phase began; if we are at that very period
    /// already, to where the phase before it began. The state shown after n
    /// periods is that of period n - 1.
    pub(super) fn back(&mut self, stop: &AtomicBool) -> Result<bool, String> {
        let shown = self.engine().periods().saturating_sub(1);
        let before = |b: u64| self.boundaries.iter().rev().copied().find(|&x| x <= b);
        let start = before(shown).unwrap_or(0);
        let target = if start == shown {
            before(start.saturating_sub(1))
                .filter(|_| start > 0)
                .unwrap_or(0)
        } else {
            start
        };
        *self = Stepper::new(self.program.clone(), self.robot.clone(), self.world.clone())?;
        Ok(self.advance_to(target + 1, stop))
    }
}

/// The run of `program` in `world`, as the REPL walks it: the model, or
/// the model beside a plant when the world asks for one.
pub(super) fn rig_in(
    program: &Program,
    robot: &crate::robot::Robot,
    world: &crate::world::World,
    trace: bool,
) -> Result<Rig, crate::Error> {
    let mut config = Config::new(world.clone(), false, false, None, ImuSpec::None, false)?;
    config.trace = trace;
    Rig::build(program, robot, &config)
}

/// The simulation's state in a line: time, segment, phase, feet, error.
pub(super) fn state_line(e: &Engine) -> String {
    let Some(r) = e.last() else {
        return "not started\n".into();
    };
    let contacts: String = r
        .contacts
        .iter()
        .map(|&c| if c { '1' } else { '0' })
        .collect();
    let mut s = format!(
        "t = {:.3} s, {}{}, feet {contacts}, {}",
        r.t,
        r.segment,
        if r.segment == Segment::Walk {
            format!(" {} phase {}", r.walk, r.phase)
        } else {
            String::new()
        },
        d_euc(r)
    );
    if e.finished() {
        s += " (end of the run)";
    }
    s.push('\n');
    s
}

/// `d_euc 3.21 mm`, or why there is none yet.
pub(super) fn d_euc(r: &TraceRow) -> String {
    if r.d_euc.is_finite() {
        format!("d_euc {:.2} mm", r.d_euc * 1e3)
    } else {
        "no support polygon yet (d_euc not defined)".into()
    }
}
