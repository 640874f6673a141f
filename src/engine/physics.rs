//! Steps 10 and 11: the period's physics steps with its joint targets (and
//! any push), timed stage by stage under `--profile`; then the robot's
//! servos, the fall check and the clock.

use std::time::Instant;

use super::plan::Plan;
use super::{Body, State, Tick};
use crate::run::{Outcome, Segment};

impl State {
    pub(super) fn physics(&mut self, plan: &Plan, tick: Tick, body: Option<&mut dyn Body>) {
        let Tick {
            stretch,
            walk,
            phase_no,
            push,
        } = tick;
        let step_of = |i: usize| plan.walks[i].step;
        for _ in 0..plan.steps_per_period {
            if let (Some(f), true) = (push, self.push_model) {
                self.model.push_trunk(f);
            }
            let stepped = self.physics_step();
            self.debounce.record(&self.model.feet_in_contact());
            if let Err(e) = stepped {
                self.fall(
                    format!("the physics engine failed: {e}"),
                    walk.map(step_of),
                    None,
                );
                return;
            }
        }
        // 11. Robot mode, or a plant: the same targets to the body.
        if let Some(body) = body {
            match body.period(&self.targets) {
                Ok(Some(reading)) => {
                    if let Some(row) = self.last.as_mut() {
                        row.servo = Some(reading);
                    }
                }
                Ok(None) => {}
                Err(fault) => {
                    self.report.outcome = Outcome::Fault { t: self.t, fault };
                    return;
                }
            }
        }
        self.t += plan.control_period;
        // The energy of a walk is its joints' work over T: the settle hold
        // after it is not counted.
        if let (Some(ws), Segment::Walk) = (self.walk.as_mut(), stretch.segment) {
            ws.work = self.model.work();
        }
        if let Some(reason) = self.fallen(plan) {
            let span = walk.and_then(|i| {
                let phases = &plan.walks[i].walk.phases;
                phases.get(phase_no.wrapping_sub(1)).map(|p| p.span)
            });
            self.fall(reason, walk.map(step_of), span);
            return;
        }
        self.k += 1;
        if self.k >= stretch.periods {
            self.leave(plan, stretch);
            self.stretch += 1;
            self.k = 0;
        }
    }

    /// One physics step towards the period's targets, and the joints' power
    /// over it.
    fn physics_step(&mut self) -> Result<(), ode::OdeError> {
        let Some(p) = self.report.profile.as_mut() else {
            return self.model.step(&self.targets);
        };
        let a = Instant::now();
        self.model.drive_and_collide(&self.targets);
        let b = Instant::now();
        let stepped = self.model.advance();
        let c = Instant::now();
        self.model.sample_power();
        p.power += c.elapsed();
        p.collide += b - a;
        p.step += c - b;
        p.physics_steps += 1;
        stepped
    }
}
