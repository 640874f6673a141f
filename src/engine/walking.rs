//! Steps 7–9: footholds from forward kinematics, the walking controller's
//! schedule of swings and the trunk's feed-forward motion, and inverse
//! kinematics for the joint targets.

use nalgebra::{Rotation2, Vector2, Vector3};

use super::footholds::CycleStart;
use super::plan::{Plan, WalkPlan};
use super::State;
use crate::control::{Frame, Swing};
use crate::lang::{LegState, PhaseKind, Walk};
use crate::robot::LEGS;

fn rot2(yaw: f64) -> Rotation2<f64> {
    Rotation2::new(yaw)
}

/// Ground met this far above a swing's planned foothold, m, is a
/// touchdown before its time: 5 mm, five times the contact's give and the
/// trunk's sag within a period, a quarter of the 2 cm steps.
const EARLY_TOUCH_M: f64 = 0.005;

/// tan 30°: the steepest support plane the trunk follows.
const MAX_SUPPORT_SLOPE: f64 = 0.577;

/// The height at (x, y) of the least-squares plane z = a + b·x + c·y
/// through `pts` (their mean height with fewer than three, or when they
/// are on a line).
fn support_height(pts: &[Vector3<f64>], x: f64, y: f64) -> f64 {
    let n = pts.len() as f64;
    let mean = pts.iter().sum::<Vector3<f64>>() / n;
    if pts.len() < 3 {
        return mean.z;
    }
    let (mut sxx, mut sxy, mut syy, mut sxz, mut syz) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for p in pts {
        let d = p - mean;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
        sxz += d.x * d.z;
        syz += d.y * d.z;
    }
    let det = sxx * syy - sxy * sxy;
    if det.abs() < 1e-12 {
        return mean.z;
    }
    let b = (sxz * syy - syz * sxy) / det;
    let c = (syz * sxx - sxz * sxy) / det;
    // Steeper than 30 degrees is no ground the robot stands on: feet nearly
    // in a line, or the robot falling. Their mean height, then.
    if b.hypot(c) > MAX_SUPPORT_SLOPE {
        return mean.z;
    }
    mean.z + b * (x - mean.x) + c * (y - mean.y)
}

impl State {
    /// Takes the trunk's current pose as its target and every foot's
    /// current position as its foothold (all feet are down).
    pub(super) fn capture_pose(&mut self, plan: &Plan) {
        let p = self.model.trunk_position();
        self.trunk_target = Vector3::new(p.x, p.y, plan.stance_height);
        // The trunk faces its target turned by the body's yaw.
        self.last_yaw = self.model.trunk_attitude()[2];
        self.yaw_target = self.last_yaw - self.pose.yaw;
        for i in 0..LEGS {
            self.foothold[i] = self.foot_fk(plan, i);
            self.landed[i] = self.foothold[i];
        }
    }

    /// Step 7: a foot's world position from the model's trunk pose and joint
    /// angles (forward kinematics).
    pub(super) fn foot_fk(&self, plan: &Plan, leg: usize) -> Vector3<f64> {
        let q = self.model.joint_angles()[leg];
        self.model.trunk_position() + self.model.trunk_rotation() * plan.legs[leg].forward(q)
    }

    /// Step 7: a swinging foot is down once it touches the ground while
    /// being put down (from the place phase on), or at the end of its
    /// search below the planned foothold, touched or not.
    ///
    /// Touching is the last physics step's contact, not the period's
    /// debounced one: a foot that reaches the ground at its touchdown time
    /// has touched for a step, not yet for half a period, and searching on
    /// into the ground for another period tilts the trunk a little at every
    /// step (a 20 ms-transition tripod fell after 259 s that way).
    pub(super) fn land_swings(&mut self, plan: &Plan) {
        let now = self.model.feet_in_contact();
        let mut landing = [false; LEGS];
        for (leg, &touching) in now.iter().enumerate() {
            if let Some(s) = self.swing[leg] {
                let lowering = self.t >= s.t_place - 1e-9;
                let touched =
                    lowering && touching && (self.t >= s.t1 - 1e-9 || self.touched_early(&s));
                landing[leg] = touched || self.t >= s.search_end() - 1e-9;
            }
        }
        if landing.contains(&true) {
            let slip = self.slip(plan);
            for leg in (0..LEGS).filter(|&l| landing[l]) {
                self.land(plan, leg, slip);
            }
        }
    }

    /// Whether a foot touching the ground in its place phase has met ground
    /// above its planned foothold (a step up, a bump): it stops there. A
    /// foot that touches within the contact's give of its foothold lands at
    /// touchdown time, as on flat ground.
    fn touched_early(&self, s: &Swing) -> bool {
        s.at(self.t).z > s.to.z + EARLY_TOUCH_M
    }

    /// Steps 7–8 (support): the trunk's height target follows the stance
    /// feet on the ground, its stance height above the plane through their
    /// footholds at the trunk (their mean height with fewer than three). A
    /// foot that ended its search in the air does not count: following it
    /// would lift the trunk, and the other feet off the ground after it.
    pub(super) fn follow_support(&mut self, plan: &Plan) {
        let mut pts = [Vector3::zeros(); LEGS];
        let mut n = 0;
        for leg in 0..LEGS {
            if self.swing[leg].is_none() && self.contacts[leg] {
                pts[n] = self.foothold[leg];
                n += 1;
            }
        }
        if n == 0 {
            return;
        }
        let z = support_height(&pts[..n], self.trunk_target.x, self.trunk_target.y);
        self.trunk_target.z = plan.stance_height + (z - plan.ground_z);
    }

    /// Steps 7–8 for walk `walk` at time `local` from its start: phase
    /// entries, new swings, and the trunk's feed-forward motion. Returns the
    /// phase index.
    pub(super) fn schedule(&mut self, plan: &Plan, walk: usize, local: f64) -> usize {
        let wp = &plan.walks[walk];
        let w = &wp.walk;
        let tc_len = w.cycle_time();
        // After the last cycle, the tail: the start of one more cycle, in
        // which the swings carried across its end land and nothing lifts.
        let last = if wp.tail > 0.0 {
            w.cycles
        } else {
            w.cycles.saturating_sub(1)
        };
        let cycle = ((local / tc_len).floor() as u32).min(last);
        let in_tail = cycle >= w.cycles;
        let tc = local - f64::from(cycle) * tc_len;
        let Some(mut ws) = self.walk else { return 0 };
        if ws.cycle != cycle {
            // The plan's frame moves by the motion of the cycle that ended;
            // the loops learn from it (a drive steers the one starting).
            ws.frame = ws.next;
            let slip = self.learn(plan, &ws.start, &ws.frame);
            let (stride, heading, turn) = wp.motion();
            self.pace_for(plan, walk, heading);
            let nominal = Vector2::new(heading.cos(), heading.sin()) * stride;
            let extra = if in_tail { 0.0 } else { self.heading };
            ws.start = CycleStart {
                from: ws.frame,
                nominal,
                heading: extra,
                slip,
            };
            ws.motion = if in_tail {
                (Vector2::zeros(), 0.0)
            } else {
                (nominal * self.pace, turn + extra)
            };
            ws.next = ws.frame.moved(ws.motion.0, ws.motion.1);
            ws.cycle = cycle;
            ws.phase = 0;
            if !in_tail {
                ws.swings += self.enter_phase(plan, wp, 0, cycle, &ws.next);
            }
        }
        while ws.phase + 1 < w.phases.len() && tc >= w.phases[ws.phase].end - 1e-9 {
            ws.phase += 1;
            if !in_tail {
                ws.swings += self.enter_phase(plan, wp, ws.phase, cycle, &ws.next);
            }
        }
        let phase = &w.phases[ws.phase];
        let (advance, turn) = ws.motion;
        let balance = w.settings.balance;
        // The trunk's feed-forward motion: a standard gait's recovery phase
        // pulls it by the stride (and turn); a balanced gait turns evenly.
        // None in the tail: the walk's cycles have done their stride.
        if in_tail {
            // Feet coming down, the trunk held by the balance controller.
        } else if phase.kind == PhaseKind::Recovery && wp.recovery_per_cycle > 0.0 {
            let f = plan.control_period / wp.recovery_per_cycle;
            let advance = rot2(ws.frame.yaw) * advance * f;
            self.trunk_target.x += advance.x;
            self.trunk_target.y += advance.y;
            self.yaw_target += turn * f;
        } else if wp.recovery_per_cycle == 0.0 && balance {
            self.yaw_target += turn * plan.control_period / tc_len;
        }
        let phase_index = ws.phase;
        self.walk = Some(ws);
        phase_index
    }

    /// Entering phase `k` of cycle `cycle`: every leg it lifts starts its
    /// swing, to its stance foothold in `next`, the feet's frame planned
    /// for the cycle after. Returns how many legs it lifted.
    fn enter_phase(
        &mut self,
        plan: &Plan,
        wp: &WalkPlan,
        k: usize,
        cycle: u32,
        next: &Frame,
    ) -> u32 {
        let w = &wp.walk;
        let walk_start = self.t - self.k as f64 * plan.control_period;
        let cycle_start = walk_start + f64::from(cycle) * w.cycle_time();
        let mut lifted = 0;
        let clearance = wp.clearance();
        for leg in 0..LEGS {
            if w.phases[k].legs[leg] != LegState::Lift {
                continue;
            }
            lifted += 1;
            let from = match self.swing[leg].take() {
                // Lifted again before touchdown was registered: from where
                // it was sent.
                Some(s) => s.at(self.t),
                None => self.foothold[leg],
            };
            let to = next.stance(plan.stance[leg]);
            // The planned foothold is at the height it lifted from; where
            // the ground is higher or lower, touchdown or the search decide.
            let to = Vector3::new(to.x, to.y, from.z);
            // A place past the cycle's end is in the next cycle.
            let n = w.phases.len();
            let place = wp.place_of[k][leg].min(2 * n - 1);
            let (place_cycle, place) = if place < n {
                (cycle_start, place)
            } else {
                (cycle_start + w.cycle_time(), place - n)
            };
            self.swing[leg] = Some(Swing {
                from,
                to,
                t0: cycle_start + w.phases[k].start,
                t_place: place_cycle + w.phases[place].start,
                t1: place_cycle + w.phases[place].end,
                clearance,
                search_depth: w.settings.search_depth,
            });
        }
        lifted
    }

    /// Step 9: joint targets for the feet's targets, against the level trunk
    /// target pose. `walk`: the walk and phase number being walked, for the
    /// report of a clamp. Returns whether some target had to be clamped.
    pub(super) fn inverse_kinematics(&mut self, plan: &Plan, walk: Option<(usize, usize)>) -> bool {
        let inv = rot2(-self.yaw_target);
        // A tilted or turned body: the feet in its own frame. (A level one
        // keeps the plain turn about z, bit for bit as before poses.)
        let p = self.pose;
        let tilted = (p.roll != 0.0 || p.pitch != 0.0 || p.yaw != 0.0)
            .then(|| p.rotation(self.yaw_target).inverse());
        let mut origin = self.trunk_target + Vector3::new(0.0, 0.0, p.height - plan.stance_height);
        if p.shifted() && !self.balance_on {
            // Without the balance controller to hold the CoG off the
            // centroid, the trunk itself moves by the shift.
            let d = inv.inverse() * Vector2::new(p.x, p.y);
            origin += Vector3::new(d.x, d.y, 0.0);
        }
        let mut clamped = false;
        for leg in 0..LEGS {
            let world = match &self.swing[leg] {
                Some(s) => s.at(self.t),
                None => self.foothold[leg],
            };
            let rel = world - origin;
            let local = match &tilted {
                Some(r) => r * rel,
                None => {
                    let xy = inv * Vector2::new(rel.x, rel.y);
                    Vector3::new(xy.x, xy.y, rel.z)
                }
            };
            match plan.legs[leg].inverse(local) {
                Ok(q) => self.targets[leg] = q,
                Err(u) => {
                    self.targets[leg] = u.clamped;
                    clamped = true;
                    if let (Some((i, phase_no)), Some(ws)) = (walk, self.walk.as_mut()) {
                        if !ws.clamp_reported {
                            ws.clamp_reported = true;
                            let w = &plan.walks[i].walk;
                            let span = w
                                .phases
                                .get(phase_no.wrapping_sub(1))
                                .map_or(w.span, |p| p.span);
                            self.report
                                .clamps
                                .push((leg + 1, span, u.reason.to_string()));
                        }
                    }
                }
            }
        }
        clamped
    }

    /// The push a walk's settings apply to the trunk at `local` s into it.
    pub(super) fn push_force(&self, w: &Walk, local: f64) -> Option<Vector3<f64>> {
        let s = &w.settings;
        let active =
            s.push > 0.0 && local >= s.push_at - 1e-9 && local < s.push_at + s.push_duration - 1e-9;
        active.then(|| {
            let dir = self.yaw_target + s.push_direction;
            Vector3::new(dir.cos(), dir.sin(), 0.0) * s.push
        })
    }
}
