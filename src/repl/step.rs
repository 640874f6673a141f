//! The paused simulation of `:step`, `:phase` and `:back`.

use std::fmt::Write as _;

use super::session::{Session, Status};
use crate::engine::{Engine, RunOptions, TraceRow};
use crate::lang::Program;

/// A paused simulation for `:step`, `:phase` and `:back`.
pub struct Stepper {
    program: Program,
    robot: crate::robot::Robot,
    pub(super) engine: Engine,
    /// Periods at which a phase (or segment) began, in order.
    boundaries: Vec<u64>,
    key: (u8, u16, u16),
}

fn key_of(row: &TraceRow) -> (u8, u16, u16) {
    (row.segment, row.walk, row.phase)
}

impl Session {
    pub(super) fn step(&mut self, name: &str, rest: &str, out: &mut String) -> Status {
        if self.stepper.is_none() {
            let Some(program) = self.last_program.clone() else {
                let _ = writeln!(out, "error: nothing to step through yet: run a walk first");
                return Status::Failed;
            };
            let Some(a) = self.analyze(&self.last_walks.clone(), out) else {
                return Status::Failed;
            };
            match Engine::new(&program, &a.robot, RunOptions::default()) {
                Ok(engine) => {
                    self.stepper = Some(Stepper {
                        program,
                        robot: a.robot,
                        engine,
                        boundaries: vec![0],
                        key: (0, 0, 0),
                    })
                }
                Err(e) => {
                    let _ = writeln!(out, "error: {e}");
                    return Status::Failed;
                }
            }
        }
        let s = self.stepper.as_mut().expect("made above");
        match name {
            "step" => {
                let n: u64 = match rest.parse() {
                    Ok(n) => n,
                    Err(_) if rest.is_empty() => 1,
                    Err(_) => {
                        let _ = writeln!(
                            out,
                            "error: `:step` takes a number of control periods, got `{rest}`"
                        );
                        return Status::Failed;
                    }
                };
                for _ in 0..n {
                    advance(s);
                }
            }
            "phase" => {
                let start = s.boundaries.len();
                while !s.engine.finished() && s.boundaries.len() == start {
                    advance(s);
                }
            }
            _ => {
                // Back to where the current phase began; if we are at that
                // very period already, to where the phase before it began.
                // The state shown after n periods is that of period n - 1.
                let shown = s.engine.periods().saturating_sub(1);
                let start = s
                    .boundaries
                    .iter()
                    .rev()
                    .copied()
                    .find(|&b| b <= shown)
                    .unwrap_or(0);
                let target = if start == shown {
                    s.boundaries
                        .iter()
                        .rev()
                        .copied()
                        .find(|&b| b < start)
                        .unwrap_or(0)
                } else {
                    start
                };
                let Ok(engine) = Engine::new(&s.program, &s.robot, RunOptions::default()) else {
                    return Status::Failed;
                };
                s.engine = engine;
                s.boundaries = vec![0];
                s.key = (0, 0, 0);
                while s.engine.periods() < target + 1 {
                    advance(s);
                }
            }
        }
        out.push_str(&state_line(&s.engine));
        Status::Ok
    }
}

fn advance(s: &mut Stepper) {
    if s.engine.finished() {
        return;
    }
    s.engine.period();
    if let Some(row) = s.engine.last() {
        let key = key_of(row);
        if key != s.key {
            s.key = key;
            s.boundaries.push(s.engine.periods() - 1);
        }
    }
}

fn state_line(e: &Engine) -> String {
    let Some(r) = e.last() else {
        return "not started\n".into();
    };
    const SEGMENTS: [&str; 4] = ["start-up", "walk", "settle", "stand"];
    let contacts: String = r
        .contacts
        .iter()
        .map(|&c| if c { '1' } else { '0' })
        .collect();
    let mut s = format!(
        "t = {:.3} s, {}{}, feet {contacts}, d_euc {:.2} mm",
        r.t,
        SEGMENTS[usize::from(r.segment.min(3))],
        if r.segment == 1 {
            format!(" {} phase {}", r.walk, r.phase)
        } else {
            String::new()
        },
        r.d_euc * 1e3
    );
    if e.finished() {
        s += " (end of the run)";
    }
    s.push('\n');
    s
}
