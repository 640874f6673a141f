//! What a run measures: each walk's Table 2 sums from its start to the end
//! of its settle hold, the fall and divergence checks, and the trace row of
//! every period.

use std::time::Instant;

use nalgebra::Vector2;

use super::footholds::CycleStart;
use super::plan::{Plan, Stretch};
use super::{State, WalkState};
use crate::control::balance::BalanceError;
use crate::lang::Span;
use crate::metrics::{Accumulator, WalkMetrics};
use crate::robot::{GRAVITY, LEGS};
use crate::run::{Outcome, Segment, TraceRow, MAX_KEPT_ROWS};
use crate::sim::fall_of;

impl State {
    /// The first period of a stretch.
    pub(super) fn enter(&mut self, plan: &Plan, stretch: Stretch) {
        if let Some((to, rate)) = stretch.pose {
            (self.pose_goal, self.pose_rate) = (to, rate);
        }
        let (Segment::Walk, Some(i)) = (stretch.segment, stretch.walk) else {
            return;
        };
        let w = &plan.walks[i].walk;
        self.apply_settings(&w.settings);
        self.pose_goal = super::pose::Pose::of(&w.settings.body, plan.stance_height);
        self.pose_rate = super::pose::RATE;
        // The footholds and the trunk's target go on from where the last
        // walk or stand left them (the plan's, not where the feet are):
        // captured again here, a landing error would carry into every walk
        // after it (40 one-cycle walks clamped from the 28th).
        let frame = self.feet_frame(plan);
        let yaw = self.model.trunk_attitude()[2];
        let h = w.settings.heading + yaw;
        self.walk = Some(WalkState {
            walk: i,
            pose_yaw0: self.pose.yaw,
            acc: Accumulator::default(),
            start_pos: self.model.trunk_position(),
            heading_world: Vector2::new(h.cos(), h.sin()),
            yaw_turned: 0.0,
            work0: self.model.work(),
            work: self.model.work(),
            clamped: 0,
            clamp_reported: false,
            cycle: u32::MAX,
            phase: 0,
            frame,
            next: frame,
            motion: (Vector2::zeros(), 0.0),
            start: CycleStart {
                from: frame,
                nominal: Vector2::zeros(),
                heading: 0.0,
                slip: None,
            },
            landing_max: 0.0,
            landing_sum: 0.0,
            landings: 0,
            max_target_step: 0.0,
            fast_periods: 0,
            fell: false,
            contact_changes: 0,
            max_slip: 0.0,
            swings: 0,
            t0: self.t,
        });
    }

    /// After the last period of a stretch.
    pub(super) fn leave(&mut self, plan: &Plan, stretch: Stretch) {
        match stretch.segment {
            Segment::Walk => {
                // The last place phase has ended: every foot is down.
                for leg in 0..LEGS {
                    self.land(plan, leg, None);
                }
                if let Some(ws) = self.walk.as_mut() {
                    ws.work = self.model.work();
                }
            }
            Segment::Settle => {
                if let Some(ws) = self.walk.take() {
                    self.close_walk(plan, ws, false);
                }
            }
            // The robot has settled on its feet: the controller's frame
            // starts where they and the trunk are (the one time it is
            // taken from the model).
            Segment::Startup => self.capture_pose(plan),
            Segment::Stand => {}
        }
    }

    /// Why the robot counts as fallen or the model as diverged, if it does.
    pub(super) fn fallen(&self, plan: &Plan) -> Option<String> {
        fall_of(&self.model, &self.world, plan.stance_height)
    }

    /// `step`: the program step being walked; `span`: its phase.
    pub(super) fn fall(&mut self, reason: String, step: Option<usize>, span: Option<Span>) {
        if let Some(ws) = self.walk.as_mut() {
            ws.fell = true;
        }
        self.report.outcome = Outcome::Fell {
            t: self.t,
            reason,
            walk: step,
            span,
        };
    }

    /// The walk's row of Table 2. `interrupted`: the run stopped before the
    /// settle hold ended, so T is the time walked (never more than planned).
    pub(super) fn close_walk(&mut self, plan: &Plan, ws: WalkState, interrupted: bool) {
        let w = &plan.walks[ws.walk].walk;
        let moved = self.model.trunk_position() - ws.start_pos;
        let distance = Vector2::new(moved.x, moved.y).dot(&ws.heading_world);
        let t = if interrupted {
            (self.t - ws.t0).clamp(0.0, w.duration())
        } else {
            w.duration()
        };
        let cycles_walked = if interrupted && w.cycle_time() > 0.0 {
            t / w.cycle_time()
        } else {
            f64::from(w.cycles)
        };
        let work = ws.work - ws.work0;
        let weight = self.model.total_mass() * GRAVITY;
        self.report.walks.push(WalkMetrics {
            gait: w.gait.clone(),
            with: w.with.clone(),
            repetition: w.repetition.iter().map(|r| [r.index, r.of]).collect(),
            file: w.file.display().to_string(),
            cycles: w.cycles,
            duration_s: t,
            distance_mm: distance * 1e3,
            velocity_mm_s: if t > 0.0 { distance * 1e3 / t } else { 0.0 },
            nominal_velocity_mm_s: w.nominal_velocity() * 1e3,
            mean_error_mm: ws.acc.mean_mm(),
            rms_error_mm: ws.acc.rms_mm(),
            area_mm_s: ws.acc.area_mm_s(),
            max_error_mm: ws.acc.max_mm(),
            min_stability_margin_mm: ws.acc.min_margin_mm(),
            turn_deg: (ws.yaw_turned - (self.pose.yaw - ws.pose_yaw0)).to_degrees(),
            energy_j: work.absolute,
            positive_work_j: work.positive,
            electrical_energy_j: work.electrical,
            cost_of_transport: if distance > 0.0 {
                work.electrical / (weight * distance)
            } else {
                0.0
            },
            clamped_periods: ws.clamped,
            contact_changes: ws.contact_changes,
            max_foot_slip_mm: ws.max_slip * 1e3,
            max_landing_error_mm: ws.landing_max * 1e3,
            mean_landing_error_mm: if ws.landings > 0 {
                ws.landing_sum / f64::from(ws.landings) * 1e3
            } else {
                0.0
            },
            stance_drift_mm: self.stance_drift(plan) * 1e3,
            max_target_step_deg: ws.max_target_step.to_degrees(),
            fast_target_periods: ws.fast_periods,
            swings: ws.swings,
            balance: w.settings.balance,
            fell: ws.fell,
            interrupted,
            cycles_walked,
        });
    }

    /// How far the feet stand from their stance, m: the largest horizontal
    /// distance of a foot standing, in the trunk's frame (its yaw less the body's commanded
    /// yaw over the feet, its commanded shift taken out), of a foot from
    /// its stance foothold.
    fn stance_drift(&self, plan: &Plan) -> f64 {
        let trunk = self.model.trunk_position().xy();
        let yaw = self.model.trunk_attitude()[2] - self.pose.yaw;
        let back = nalgebra::Rotation2::new(-yaw);
        let shift = Vector2::new(self.pose.x, self.pose.y);
        let feet = self.model.foot_positions();
        // The feet standing: an interrupted walk has some in the air.
        (0..LEGS)
            .filter(|&i| self.swing[i].is_none())
            .map(|i| (back * (feet[i].xy() - trunk) + shift - plan.stance[i]).norm())
            .fold(0.0, f64::max)
    }

    /// The period's row, as it starts (after steps 1–9).
    pub(super) fn trace_row(
        &mut self,
        segment: Segment,
        phase_no: usize,
        cog: Vector2<f64>,
        e: &Option<BalanceError>,
        attitude: [f64; 3],
    ) {
        let p = self.model.trunk_position();
        let walk_no = self.report.walks.len() + usize::from(self.walk.is_some());
        let (centroid, d, d_euc, margin) = match e {
            Some(e) => (
                [e.centroid.x, e.centroid.y],
                [e.d.x, e.d.y],
                e.d_euc,
                e.margin,
            ),
            None => ([f64::NAN; 2], [f64::NAN; 2], f64::NAN, f64::NAN),
        };
        self.last = Some(TraceRow {
            t: self.t,
            segment,
            walk: if self.walk.is_some() {
                walk_no as u16
            } else {
                0
            },
            phase: phase_no as u16,
            cog: [cog.x, cog.y],
            centroid,
            d,
            d_euc,
            margin,
            trunk: [p.x, p.y, p.z, attitude[0], attitude[1], attitude[2]],
            targets: self.targets,
            angles: self.model.joint_angles(),
            contacts: self.contacts,
            servo: None,
            feet: self.model.foot_positions().map(|f| [f.x, f.y, f.z]),
        });
    }

    /// At the end of a period (also one that stopped the run): its row to
    /// the report's trace and to the sink.
    pub(super) fn emit_row(&mut self) {
        let Some(row) = self.last else { return };
        let started = self.report.profile.is_some().then(Instant::now);
        if self.opts.trace {
            if self.report.trace.len() < MAX_KEPT_ROWS {
                self.report.trace.push(row);
            } else {
                self.report.trace_dropped += 1;
            }
        }
        if let Some(sink) = self.sink.as_mut() {
            sink.row(&row);
        }
        if let (Some(t0), Some(p)) = (started, self.report.profile.as_mut()) {
            p.trace += t0.elapsed();
        }
    }
}
