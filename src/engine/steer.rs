//! `gait drive`'s hold on a run: the plan grows as the drive goes. Between
//! two periods the driver may steer the walk under way at a cycle's start
//! (that cycle's stride, heading, turn and clearance), end it there, end a
//! stand, append steps, and move the body's pose. A walk steered this way
//! stays one cycle longer than its cycles so far, so it never ends before
//! the driver says.

use super::plan::Steer;
use super::pose::Pose;
use super::Engine;
use crate::lang::settings::BodyPose;
use crate::lang::Step;
use crate::run::Segment;

impl Engine {
    /// What the coming period belongs to (`None`: the plan has run out).
    pub fn segment(&self) -> Option<Segment> {
        self.plan.stretches.get(self.st.stretch).map(|s| s.segment)
    }

    /// The cycle (1 or later) of the walk under way whose first period is
    /// the coming one, if it is one: where the driver may steer or end it.
    pub fn cycle_starting(&self) -> Option<u32> {
        self.starting().map(|(_, c)| c)
    }

    /// The plan's walk under way and [`Engine::cycle_starting`]'s cycle.
    fn starting(&self) -> Option<(usize, u32)> {
        let stretch = self.plan.stretches.get(self.st.stretch)?;
        let (Segment::Walk, Some(i)) = (stretch.segment, stretch.walk) else {
            return None;
        };
        let ws = self.st.walk.as_ref()?;
        if self.st.k == 0 {
            return None;
        }
        let w = &self.plan.walks[i].walk;
        let local = self.st.k as f64 * self.plan.control_period;
        let cycle = (local / w.cycle_time()).floor() as u32;
        (cycle != ws.cycle && cycle < w.cycles).then_some((i, cycle))
    }

    /// At a cycle's start ([`Engine::cycle_starting`]): that cycle's
    /// motion. The walk is kept a cycle longer than the one starting.
    pub fn steer(&mut self, steer: Steer) {
        let Some((i, c)) = self.starting() else {
            return;
        };
        self.plan.walks[i].steer = Some(steer);
        if self.plan.walks[i].walk.cycles < c + 2 {
            self.set_cycles(i, c + 2);
        }
    }

    /// At a cycle's start: the walk ends there (its carried swings land in
    /// its tail, then its settle hold).
    pub fn end_walk(&mut self) {
        let Some((i, c)) = self.starting() else {
            return;
        };
        self.set_cycles(i, c);
        let Engine { plan, st } = self;
        let stretch = plan.stretches[st.stretch];
        if st.k >= stretch.periods {
            st.leave(plan, stretch);
            st.stretch += 1;
            st.k = 0;
        }
    }

    /// Ends the stand, settle hold or start-up under way now.
    pub fn cut(&mut self) {
        let Engine { plan, st } = self;
        if let Some(&stretch) = plan.stretches.get(st.stretch) {
            if stretch.segment != Segment::Walk {
                st.leave(plan, stretch);
                st.stretch += 1;
                st.k = 0;
            }
        }
    }

    /// Appends a step after those planned.
    pub fn push_step(&mut self, step: &Step) {
        let left: u64 = self.plan.stretches[self.st.stretch.min(self.plan.stretches.len())..]
            .iter()
            .map(|s| s.periods)
            .sum::<u64>()
            .saturating_sub(self.st.k);
        let t = self.st.t + left as f64 * self.plan.control_period;
        self.plan.push(step, t);
    }

    /// Moves the body's commanded pose towards `pose` at the pose's rates
    /// ([`super::pose::RATE`]), from the coming period on.
    pub fn set_pose(&mut self, pose: &BodyPose) {
        self.st.pose_goal = Pose::of(pose, self.plan.stance_height);
        self.st.pose_rate = super::pose::RATE;
        self.plan.end_pose = self.st.pose_goal;
    }

    /// The walk under way (plan walk `i`, the current stretch) planned to
    /// `cycles`.
    fn set_cycles(&mut self, i: usize, cycles: u32) {
        let wp = &mut self.plan.walks[i];
        wp.walk.cycles = cycles;
        let seconds = wp.walk.duration() + wp.tail;
        let periods = self.plan.periods(seconds);
        self.plan.stretches[self.st.stretch].periods = periods;
        self.plan.windows[i].cycles = cycles;
    }

    /// Stretches planned after the one under way.
    pub fn stretches_after(&self) -> usize {
        self.plan
            .stretches
            .len()
            .saturating_sub(self.st.stretch + 1)
    }
}
