//! Footholds from the walk's plan (docs/PHYSICS.md, "Footholds from the
//! plan"). A walk plans a frame for the feet ([`Frame`]), cycle by cycle,
//! in the controller's own frame (the one the joint targets are worked out
//! in): it starts under the footholds, and each cycle moves it by the
//! cycle's advance and turn. A leg lifted in a cycle lands on its stance
//! foothold in the frame of the cycle after it, wherever it or any other
//! foot landed before, so a landing's error is gone one step later instead
//! of adding up over a long walk; the height alone comes from touchdown.
//!
//! The model's world and the controller's frame part by what the robot
//! slips: a rigid motion ([`Slip`]) read from the feet standing. Nothing in
//! the plan is moved by it (the joint targets are the same in either
//! frame, so a push or a slip stretches no leg), but two slow loops,
//! bounded, read it once a cycle so that the walk goes as far and as
//! straight as planned: the pace (the advance's share of the stride's) and
//! the heading (a turn added against the yaw slipped).

use nalgebra::{Rotation2, Vector2};

use super::plan::Plan;
use super::{wrap, State};
use crate::control::Frame;
use crate::robot::LEGS;

/// The share of a cycle's shortfall (how much less than the stride's
/// advance the feet standing really went) that raises the next cycles'
/// advance. A foot lands where the trunk as it is puts it, and the trunk
/// lags its target a little while it moves, so a walking robot falls short
/// of its plan by about the same share every cycle: 3.6 % on the tripod at
/// 10 mm/s. A quarter a cycle learns it within ten cycles; a half learnt
/// it in five, but took a step onto the 2 cm steps (docs/WORLDS.md) for a
/// 10 % shortfall and walked the next cycles 5 % short (any gain in (0, 2)
/// converges). Each cycle's reading counts at most [`MAX_PACE`].
const PACE_GAIN: f64 = 0.25;

/// The most the pace may add to or take from the stride: 10 %, three times
/// the tripod's shortfall. A push or a slip is not the walk's to make up in
/// a cycle: that would stretch the legs.
const MAX_PACE: f64 = 0.1;

/// The share of a cycle's yaw slip turned back at the next cycles, as
/// [`PACE_GAIN`] is for the advance.
const HEADING_GAIN: f64 = 0.25;

/// The most the heading loop may add to a cycle's turn, rad: 1°, forty
/// times the tripod's slip (4.8° over 200 cycles without it).
const MAX_HEADING: f64 = 0.017_453_292_519_943_295;

/// How far a walk's heading may be from the one the pace was learnt at
/// for the pace to hold: 10°. Each gait falls short by its own share in
/// each direction (the tripod 3.6 % forward, and sideways by other
/// shares: a square's side to the right walked 8 % long on the forward
/// pace).
const PACE_HEADING: f64 = 0.174_532_925_199_432_95;

/// A standing foot this far from where the other feet standing say it
/// should be is not where it was put, and does not tell the slip: 15 mm.
/// The tripod's feet land within 4 mm of their footholds, but the crab's,
/// walking sideways, slide up to 9 mm while they stand (at 5 mm its feet
/// never agreed and its pace was never learnt); a limp leg's foot drags
/// 100 mm and more.
const OUTLIER_M: f64 = 0.015;

/// How the model's world sits on the controller's frame at the feet
/// standing: a point `p` of the frame is at `rotation(yaw) (p − about) +
/// to`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Slip {
    pub about: Vector2<f64>,
    pub to: Vector2<f64>,
    pub yaw: f64,
}

impl Slip {
    fn point(&self, p: Vector2<f64>) -> Vector2<f64> {
        Rotation2::new(self.yaw) * (p - self.about) + self.to
    }
}

/// What a cycle planned, for the loops at the next cycle's start: the
/// frame it started from, the stride's advance in that frame (without the
/// pace), the turn the heading loop added, and the slip then.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CycleStart {
    pub from: Frame,
    pub nominal: Vector2<f64>,
    pub heading: f64,
    pub slip: Option<Slip>,
}

impl State {
    /// The feet's frame under the footholds: at the trunk's target
    /// yaw, the origin that puts the legs' stance footholds nearest to them
    /// (least squares: their mean offset). A walk's plan starts from it.
    pub(super) fn feet_frame(&self, plan: &Plan) -> Frame {
        let r = Rotation2::new(self.yaw_target);
        let sum: Vector2<f64> = (0..LEGS)
            .map(|i| self.foothold[i].xy() - r * plan.stance[i])
            .sum();
        Frame {
            origin: sum / LEGS as f64,
            yaw: self.yaw_target,
        }
    }

    /// Where the model's world sits on the controller's frame, read from
    /// the feet standing (those down, and those lifting only now): the yaw
    /// the trunk slipped by against its target (the body's own yaw taken
    /// out; the trunk stands on those feet), about the centroid of their
    /// footholds, onto the centroid of where they stand. A foot far from
    /// where the others say is left out (a limp leg drags, a foot slides
    /// off a step): the offsets are taken about the one nearest the rest.
    /// None without two feet that agree.
    pub(super) fn slip(&self, plan: &Plan) -> Option<Slip> {
        let mut pairs = [None; LEGS];
        for (j, pair) in pairs.iter_mut().enumerate() {
            let standing = match self.swing[j] {
                None => true,
                Some(s) => s.t0 >= self.t - 1e-9,
            };
            if standing {
                let hold = self.swing[j].map_or(self.foothold[j], |s| s.from).xy();
                *pair = Some((hold, self.foot_fk(plan, j).xy()));
            }
        }
        // Fixed arrays: this runs in the tick, which allocates nothing.
        let offset = |x: &Option<(Vector2<f64>, Vector2<f64>)>| x.map(|(p, q)| q - p);
        let spread = |d: Vector2<f64>| -> f64 {
            pairs
                .iter()
                .filter_map(offset)
                .map(|o| (o - d).norm())
                .sum()
        };
        let middle = pairs
            .iter()
            .filter_map(offset)
            .min_by(|a, b| spread(*a).total_cmp(&spread(*b)))?;
        let (mut about, mut to, mut n) = (Vector2::zeros(), Vector2::zeros(), 0.0);
        for (p, q) in pairs.iter().flatten() {
            if (q - p - middle).norm() < OUTLIER_M {
                about += p;
                to += q;
                n += 1.0;
            }
        }
        if n < 2.0 {
            return None;
        }
        Some(Slip {
            about: about / n,
            to: to / n,
            yaw: wrap(self.model.trunk_attitude()[2] - self.pose.yaw - self.yaw_target),
        })
    }

    /// A swinging foot is down: its foothold is the one its swing planned,
    /// at the height where kinematics puts it (touchdown, or the search's
    /// end, found the ground). How far it landed from where it was sent,
    /// against the feet standing (`slip`), is measured, never planned from.
    pub(super) fn land(&mut self, plan: &Plan, leg: usize, slip: Option<Slip>) {
        let Some(s) = self.swing[leg].take() else {
            return;
        };
        let at = self.foot_fk(plan, leg);
        if let (Some(slip), Some(ws)) = (slip, self.walk.as_mut()) {
            let miss = (at.xy() - slip.point(s.to.xy())).norm();
            ws.landing_max = ws.landing_max.max(miss);
            ws.landing_sum += miss;
            ws.landings += 1;
        }
        self.landed[leg] = at;
        self.foothold[leg] = nalgebra::Vector3::new(s.to.x, s.to.y, at.z);
    }

    /// At a cycle's start of plan walk `walk`, heading `heading`: the pace
    /// and the heading loop start again where the gait or the heading is
    /// not the one they were learnt on.
    pub(super) fn pace_for(&mut self, plan: &Plan, walk: usize, heading: f64) {
        let same = self.pace_of.is_some_and(|(w, h)| {
            plan.walks[w].walk.gait == plan.walks[walk].walk.gait
                && wrap(h - heading).abs() < PACE_HEADING
        });
        if !same {
            (self.pace, self.heading) = (1.0, 0.0);
            self.pace_of = Some((walk, heading));
        }
    }

    /// At a cycle's start, after the cycle `was` that ended at `now` (the
    /// frame it planned for this one): how far and how far round the feet
    /// really went against the stride's advance, learnt into the pace and
    /// the heading ([`PACE_GAIN`], [`HEADING_GAIN`]). Returns the slip now.
    pub(super) fn learn(&mut self, plan: &Plan, was: &CycleStart, now: &Frame) -> Option<Slip> {
        let slip = self.slip(plan);
        if let (Some(a), Some(b)) = (was.slip, slip) {
            let len = was.nominal.norm();
            if len > 1e-4 {
                let dir = Rotation2::new(was.from.yaw + a.yaw) * was.nominal / len;
                let went = (b.point(now.origin) - a.point(was.from.origin)).dot(&dir);
                let short = (1.0 - went / len).clamp(-MAX_PACE, MAX_PACE);
                self.pace = (self.pace + PACE_GAIN * short).clamp(1.0 - MAX_PACE, 1.0 + MAX_PACE);
            }
            // The yaw slipped is against the turn planned, the loop's own
            // included: against the walk's, the robot turned by both.
            let turned = wrap(b.yaw - a.yaw) + was.heading;
            self.heading = (self.heading - HEADING_GAIN * turned).clamp(-MAX_HEADING, MAX_HEADING);
        }
        slip
    }
}
