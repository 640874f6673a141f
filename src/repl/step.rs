//! The paused simulation of `:step`, `:phase` and `:back`. It goes on from
//! where the last run stopped (the end of the run, or where Ctrl-C stopped
//! it): runs are deterministic, so replaying the run's periods gives its
//! state, and `:back` replays from the start to a phase boundary.

use std::fmt::Write as _;

use super::commands::fail;
use super::session::{Session, Status};
use crate::engine::{Engine, RunOptions, TraceRow};
use crate::lang::Program;
use crate::run::Segment;

/// A paused simulation for `:step`, `:phase` and `:back`.
pub struct Stepper {
    program: Program,
    robot: crate::robot::Robot,
    world: crate::world::World,
    pub(super) engine: Engine,
    /// Periods at which a phase (or segment) began, in order.
    boundaries: Vec<u64>,
    key: (Segment, u16, u16),
}

fn key_of(row: &TraceRow) -> (Segment, u16, u16) {
    (row.segment, row.walk, row.phase)
}

impl Stepper {
    fn new(
        program: Program,
        robot: crate::robot::Robot,
        world: crate::world::World,
    ) -> Result<Stepper, String> {
        let engine = Engine::new_in(&program, &robot, &world, RunOptions::default())
            .map_err(|e| e.to_string())?;
        Ok(Stepper {
            program,
            robot,
            world,
            engine,
            boundaries: vec![0],
            key: (Segment::Startup, 0, 0),
        })
    }

    /// One control period, noting where a phase begins.
    fn advance(&mut self) {
        if self.engine.finished() {
            return;
        }
        self.engine.period();
        if let Some(row) = self.engine.last() {
            let key = key_of(row);
            if key != self.key {
                self.key = key;
                self.boundaries.push(self.engine.periods() - 1);
            }
        }
    }

    /// Runs until `periods` control periods have run, or the run ends.
    fn advance_to(&mut self, periods: u64) {
        while self.engine.periods() < periods && !self.engine.finished() {
            self.advance();
        }
    }

    /// Back to where the current phase began; if we are at that very period
    /// already, to where the phase before it began. The state shown after n
    /// periods is that of period n - 1.
    fn back(&mut self) -> Result<(), String> {
        let shown = self.engine.periods().saturating_sub(1);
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
        self.advance_to(target + 1);
        Ok(())
    }
}

impl Session {
    /// `:step [N]`, `:phase`, `:back`.
    pub(super) fn step(&mut self, name: &str, rest: &str, out: &mut String) -> Status {
        let n: u64 = match (name, rest.parse()) {
            ("step", Ok(n)) => n,
            ("step", Err(_)) if !rest.is_empty() => {
                return fail(
                    out,
                    format!("`:step` takes a number of control periods, got `{rest}`"),
                )
            }
            _ => 1,
        };
        if self.stepper.is_none() {
            match self.start_stepper(out) {
                Some(s) => self.stepper = Some(s),
                None => return Status::Failed,
            }
        }
        let Some(s) = self.stepper.as_mut() else {
            return Status::Failed;
        };
        let at_end = s.engine.finished();
        match name {
            "step" => s.advance_to(s.engine.periods() + n),
            "phase" => {
                let start = s.boundaries.len();
                while !s.engine.finished() && s.boundaries.len() == start {
                    s.advance();
                }
            }
            _ => {
                if let Err(e) = s.back() {
                    return fail(out, e);
                }
            }
        }
        out.push_str(&state_line(&s.engine));
        if at_end && name != "back" {
            let _ = writeln!(
                out,
                "the run is over: `:back` returns to the phase before, `:run` walks again"
            );
        }
        Status::Ok
    }

    /// A paused simulation of the last run, where that run stopped.
    fn start_stepper(&mut self, out: &mut String) -> Option<Stepper> {
        let Some(program) = self.last_program.clone() else {
            fail(out, "nothing to step through yet: run a walk first");
            return None;
        };
        let a = self.analyze(&self.last_walks.clone(), out)?;
        match Stepper::new(program, a.robot, self.world.clone()) {
            Ok(mut s) => {
                s.advance_to(self.position);
                Some(s)
            }
            Err(e) => {
                fail(out, e);
                None
            }
        }
    }
}

/// The simulation's state in a line: time, segment, phase, feet, error.
fn state_line(e: &Engine) -> String {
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
