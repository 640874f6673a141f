//! Geometry checks on a compiled walk, against the robot: the nominal CoG
//! inside each phase's support polygon (with the static stability margin),
//! and every foothold and swing apex within the leg's reach, over every
//! cycle of the walk.
//!
//! The nominal motion: the CoG is the trunk centre (the robot is symmetric
//! in its stance); with balance on, the trunk moves at constant speed along
//! the cycle (stride and turn spread over the cycle time), as the balance
//! controller makes it follow the feet; with `balance off` it moves only in
//! recovery phases. Feet move from foothold to foothold at their place phase.
//! A leg whose swing crosses the cycle's end is in the air from the cycle's
//! start to its place phase (in the first cycle too, though it stands there:
//! the check is the stricter for it).

use nalgebra::{Isometry2, Point2, Rotation3, Translation2, Vector2, Vector3};

use super::compile::{cycle_steps, stance_feet};
use super::diagnostic::Diagnostic;
use super::program::{LegState, Phase, PhaseKind, Program, Step, Walk};
use super::settings::BodyPose;
use super::span::Span;
use crate::geometry::Polygon;
use crate::robot::Robot;

/// The geometry of every walk. Each walk starts from the nominal stance,
/// so a walk is checked once per statement: the times round a `repeat`
/// compile to the same walk, and find the same.
pub fn verify(program: &Program, robot: &Robot) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    let mut checked = std::collections::HashSet::new();
    let mut refused: Option<BodyPose> = None;
    for step in &program.steps {
        match step {
            // A walk at a pose refused at its `pose` fails with it.
            Step::Walk(w) if refused == Some(w.settings.body) => {}
            Step::Walk(w) if checked.insert(w.span) => verify_walk(w, robot, &mut diags),
            Step::Pose { pose, span, .. } if checked.insert(*span) => {
                let feet = stance_feet(robot);
                let (height, tilt) = body_of(pose, robot);
                let found = pose_unreachable(*span, pose, robot, &feet, height, tilt.as_ref());
                refused = found.is_some().then_some(*pose);
                diags.extend(found);
            }
            _ => {}
        }
    }
    diags
}

/// The first error of the walk's geometry checks (reach, joint limits,
/// support), if it fails them: `gait drive` checks each cycle it walks.
pub fn walk_error(w: &Walk, robot: &Robot) -> Option<String> {
    let mut diags = Vec::new();
    verify_walk(w, robot, &mut diags);
    diags
        .into_iter()
        .find(Diagnostic::is_error)
        .map(|d| d.message)
}

/// The error of a `pose` the robot cannot stand at, if it cannot.
pub fn pose_error(pose: &BodyPose, robot: &Robot, span: Span) -> Option<String> {
    let feet = stance_feet(robot);
    let (height, tilt) = body_of(pose, robot);
    pose_unreachable(span, pose, robot, &feet, height, tilt.as_ref()).map(|d| d.message)
}

/// Whether the walk fails its geometry checks (warnings aside) or its
/// rehearsal.
fn fails(w: &Walk, robot: &Robot) -> bool {
    let mut diags = Vec::new();
    verify_walk(w, robot, &mut diags);
    diags.iter().any(Diagnostic::is_error) || super::rehearse::rehearse(w, robot).is_some()
}

/// Resolution of [`longest_stride`], m: a tenth of a millimetre, the
/// precision the stride is shown with, and far finer than a servo's step.
const STRIDE_RESOLUTION: f64 = 1e-4;

/// When a walk fails its geometry checks or its rehearsal only because of
/// its stride (it passes both with the same phases, turn and cycles at
/// stride zero), the longest stride that passes, m, to a tenth of a
/// millimetre below the boundary, found by bisection over the same checks.
pub fn longest_stride(w: &Walk, robot: &Robot) -> Option<f64> {
    if w.settings.stride <= 0.0 || !fails(w, robot) {
        return None;
    }
    let feet = stance_feet(robot);
    let with = |stride: f64| {
        let mut v = w.clone();
        v.settings.stride = stride;
        v.steps = cycle_steps(&feet, stride, v.settings.heading, v.settings.turn);
        v
    };
    if fails(&with(0.0), robot) {
        return None;
    }
    let (mut fits, mut too_long) = (0.0, w.settings.stride);
    while too_long - fits > STRIDE_RESOLUTION {
        let mid = (fits + too_long) / 2.0;
        if fails(&with(mid), robot) {
            too_long = mid;
        } else {
            fits = mid;
        }
    }
    Some(fits)
}

/// The nominal trunk motion of a walk, precomputed so that each query is
/// O(1): files of many thousands of phases stay linear.
struct Nominal {
    /// Trunk displacement the gait plans per cycle.
    per_cycle: Isometry2<f64>,
    /// How the trunk follows the plan within a cycle.
    mode: Mode,
    /// Recovery time completed before each phase starts, s.
    recovery_before: Vec<f64>,
    recovery_total: f64,
    cycle_time: f64,
}

enum Mode {
    /// Balance on, no recovery: evenly along the cycle.
    Even,
    /// A standard gait: only during its recovery phases.
    Recovery,
    /// Balance off and no recovery: never.
    Still,
}

impl Nominal {
    fn new(w: &Walk) -> Nominal {
        let s = &w.settings;
        let mut recovery_before = Vec::with_capacity(w.phases.len());
        let mut total = 0.0;
        for p in &w.phases {
            recovery_before.push(total);
            if p.kind == PhaseKind::Recovery {
                total += p.duration();
            }
        }
        let mode = if total > 0.0 {
            Mode::Recovery
        } else if s.balance {
            Mode::Even
        } else {
            Mode::Still
        };
        Nominal {
            per_cycle: Isometry2::new(
                Vector2::new(s.heading.cos(), s.heading.sin()) * s.stride,
                s.turn,
            ),
            mode,
            recovery_before,
            recovery_total: total,
            cycle_time: w.cycle_time(),
        }
    }

    /// The trunk pose at time `t` (inside phase `k`) of the cycle that
    /// starts at the planned pose `start`.
    fn trunk(&self, w: &Walk, start: Isometry2<f64>, k: usize, t: f64) -> Isometry2<f64> {
        let fraction = match self.mode {
            Mode::Still => return Isometry2::identity(),
            Mode::Even => t / self.cycle_time,
            Mode::Recovery => {
                let p = &w.phases[k];
                let inside = if p.kind == PhaseKind::Recovery {
                    (t - p.start).max(0.0)
                } else {
                    0.0
                };
                (self.recovery_before[k] + inside) / self.recovery_total
            }
        };
        let d = self.per_cycle.translation.vector * fraction;
        start * Isometry2::new(d, self.per_cycle.rotation.angle() * fraction)
    }
}

fn verify_walk(w: &Walk, robot: &Robot, diags: &mut Vec<Diagnostic>) {
    if w.phases.is_empty() || w.cycle_time() <= 0.0 {
        return;
    }
    let feet = stance_feet(robot);
    let s = &w.settings;
    let nominal = Nominal::new(w);
    let mut planned = Isometry2::identity();
    // World footholds at the start of the current cycle, and after it.
    let mut hold: [Point2<f64>; 6] = feet.map(Point2::from);
    let mut polygon_reported = vec![false; w.phases.len()];
    let (first_lift, shift) = (first_lifts(w), shift_of(&w.settings.body));
    let mut reach_reported = [false; 6];
    let Some((height, tilt)) = standing_pose(w, robot, &feet, diags) else {
        return;
    };
    let cycles = w.cycles.min(10_000);
    for c in 0..cycles {
        let next_pose = planned * nominal.per_cycle;
        let target: [Point2<f64>; 6] = feet.map(|p| next_pose * Point2::from(p));
        for (k, phase) in w.phases.iter().enumerate() {
            for t in [phase.start, phase.end] {
                let pose = nominal.trunk(w, planned, k, t) * shift;
                // Feet down during the phase, where they stand at time t.
                let down: Vec<Vector2<f64>> = (0..6)
                    .filter(|&i| phase.legs[i].on_ground())
                    .map(|i| foothold(&first_lift, i, &hold, &target, k).coords)
                    .collect();
                if !polygon_reported[k] && down.len() >= 3 {
                    let margin = Polygon::hull(&down).margin(pose.translation.vector);
                    if margin < 0.0 {
                        polygon_reported[k] = true;
                        diags.push(
                            Diagnostic::error(phase.span, format!("the centre of gravity is outside the support polygon in this phase (margin {:.1} mm)", crate::number::readable(margin * 1e3)))
                                .label(format!("feet down: {}", legs_text(phase)))
                                .note(format!("in cycle {} of `walk {}`; the robot would tip over", c + 1, w.gait))
                                .help(if both_sides(phase, &feet) {
                                    "the feet down are on both sides of the body: shorten the stride, so that the trunk travels less over them"
                                } else {
                                    "keep feet down on both sides of the body, e.g. a tripod 1-5-3 / 6-2-4"
                                }),
                        );
                    } else if margin < s.margin_warning {
                        polygon_reported[k] = true;
                        diags.push(
                            Diagnostic::warning(
                                phase.span,
                                format!(
                                    "small static stability margin in this phase: {:.1} mm",
                                    margin * 1e3
                                ),
                            )
                            .label(format!("feet down: {}", legs_text(phase)))
                            .note(format!(
                                "below `margin_warning` ({:.1} mm), in cycle {} of `walk {}`",
                                crate::number::readable(s.margin_warning * 1e3),
                                c + 1,
                                w.gait
                            )),
                        );
                    }
                }
                // Every foot on the ground must be within reach of the trunk.
                for (i, reported) in reach_reported.iter_mut().enumerate() {
                    if *reported || !phase.legs[i].on_ground() {
                        continue;
                    }
                    let p = foothold(&first_lift, i, &hold, &target, k);
                    if let Some(why) = out_of_reach(robot, i, pose, tilt.as_ref(), p, -height) {
                        *reported = true;
                        diags.push(reach_error(w, phase, i, c, &why));
                    }
                }
            }
            // The swing apex: halfway between footholds, at clearance height.
            for (i, reported) in reach_reported.iter_mut().enumerate() {
                if *reported || phase.legs[i] != LegState::Lift {
                    continue;
                }
                let mid = Point2::from((hold[i].coords + target[i].coords) / 2.0);
                let pose = nominal.trunk(w, planned, k, (phase.start + phase.end) / 2.0) * shift;
                if let Some(why) =
                    out_of_reach(robot, i, pose, tilt.as_ref(), mid, -height + s.clearance)
                {
                    *reported = true;
                    diags.push(reach_error(w, phase, i, c, &why).note("at the top of its swing"));
                }
            }
        }
        hold = target;
        planned = next_pose;
    }
}

/// The phase in which each leg is first lifted in a cycle (or never).
fn first_lifts(w: &Walk) -> [usize; 6] {
    std::array::from_fn(|i| {
        w.phases
            .iter()
            .position(|p| p.legs[i] == LegState::Lift)
            .unwrap_or(usize::MAX)
    })
}

/// Where leg `i`, on the ground in phase `k`, stands: on its old foothold
/// until it lifts in this cycle, on the new one after (its place phase). A
/// swing across the cycle's end lifts from the old one late in the cycle and
/// puts the leg down on it, a cycle's step on, early in the next: from
/// that place to its lift the leg stands on the old foothold of the cycle.
fn foothold(
    first_lift: &[usize; 6],
    i: usize,
    hold: &[Point2<f64>; 6],
    target: &[Point2<f64>; 6],
    k: usize,
) -> Point2<f64> {
    if first_lift[i] < k {
        target[i]
    } else {
        hold[i]
    }
}

/// Why leg `leg` cannot reach `foot` (on the ground, `z` below the trunk)
/// from the planned trunk pose, the body turned by `tilt` on it.
fn out_of_reach(
    robot: &Robot,
    leg: usize,
    trunk: Isometry2<f64>,
    tilt: Option<&Rotation3<f64>>,
    foot: Point2<f64>,
    z: f64,
) -> Option<String> {
    let local = trunk.inverse() * foot;
    let v = Vector3::new(local.x, local.y, z);
    let v = tilt.map_or(v, |r| r.inverse() * v);
    let g = robot.leg_geometry(leg as u8 + 1);
    g.inverse(v).err().map(|u| u.reason.to_string())
}

/// The walk's body pose (see [`body_of`]), or `None` with the error when no
/// leg can stand in it.
fn standing_pose(
    w: &Walk,
    robot: &Robot,
    feet: &[Vector2<f64>; 6],
    diags: &mut Vec<Diagnostic>,
) -> Option<(f64, Option<Rotation3<f64>>)> {
    let (height, tilt) = body_of(&w.settings.body, robot);
    let found = pose_unreachable(w.span, &w.settings.body, robot, feet, height, tilt.as_ref());
    match found {
        Some(d) => {
            diags.push(d);
            None
        }
        None => Some((height, tilt)),
    }
}

/// A body pose no leg can stand in on its stance foothold: said once, at
/// the walk or the `pose` (`span`), not at every phase.
fn pose_unreachable(
    span: Span,
    body: &BodyPose,
    robot: &Robot,
    feet: &[Vector2<f64>; 6],
    height: f64,
    tilt: Option<&Rotation3<f64>>,
) -> Option<Diagnostic> {
    if tilt.is_none() && body.height.is_none() && body.x.is_none() && body.y.is_none() {
        return None;
    }
    let trunk = Isometry2::identity() * shift_of(body);
    feet.iter().enumerate().find_map(|(i, p)| {
        let why = out_of_reach(robot, i, trunk, tilt, Point2::from(*p), -height)?;
        Some(
            Diagnostic::error(
                span,
                format!("leg {} cannot stand at this body pose: {why}", i + 1),
            )
            .label(pose_text(body, robot))
            .help("bring `body_height`, `body_roll`, `body_pitch` and `body_yaw` nearer the robot's stance"),
        )
    })
}

/// The walk's body pose in words: `body at 250 mm, roll 0°, pitch 0°, yaw 0°`.
fn pose_text(b: &BodyPose, robot: &Robot) -> String {
    let deg = |a: Option<f64>| crate::number::readable(a.unwrap_or(0.0).to_degrees());
    let mut text = format!(
        "body at {} mm, roll {}°, pitch {}°, yaw {}°",
        crate::number::readable(b.height.unwrap_or(robot.stance.trunk_height_m) * 1e3),
        deg(b.roll),
        deg(b.pitch),
        deg(b.yaw)
    );
    if b.x.is_some() || b.y.is_some() {
        let mm = |v: Option<f64>| crate::number::readable(v.unwrap_or(0.0) * 1e3);
        text += &format!(", shifted {} mm across and {} mm along", mm(b.x), mm(b.y));
    }
    text
}

/// The body's shift over its feet, in the trunk's frame: where the checks
/// put the trunk (and the CoG) on the planned pose.
fn shift_of(b: &BodyPose) -> Translation2<f64> {
    let [.., x, y] = b.or_stance(0.0);
    Translation2::new(x, y)
}

/// The walk's body pose as the reach check needs it: the trunk's height
/// over the feet's centres, and its turn when it is not level.
fn body_of(b: &BodyPose, robot: &Robot) -> (f64, Option<Rotation3<f64>>) {
    let [height, roll, pitch, yaw, ..] = b.or_stance(robot.stance.trunk_height_m);
    let height = height - robot.foot.radius_m;
    let tilted = roll != 0.0 || pitch != 0.0 || yaw != 0.0;
    (
        height,
        tilted.then(|| Rotation3::from_euler_angles(roll, pitch, yaw)),
    )
}

fn reach_error(w: &Walk, phase: &Phase, leg: usize, cycle: u32, why: &str) -> Diagnostic {
    let d = Diagnostic::error(
        phase.span,
        format!(
            "leg {} cannot reach its foothold in this phase: {why}",
            leg + 1
        ),
    )
    .label(format!("in cycle {} of `walk {}`", cycle + 1, w.gait));
    if !w.settings.balance && !w.has_recovery() {
        d.help("with `balance off` the trunk moves only in a `recovery` phase; add one, or turn balance on")
    } else if w.settings.body.values().iter().any(Option::is_some) {
        d.help("the walk's body pose takes reach from the legs: bring its `body_` settings, or the `pose` before it, nearer the stance; or shorten the stride")
    } else {
        d.help("shorten the stride, or step more often")
    }
}

/// Whether the feet down in `p` stand on both sides of the body (left and
/// right of its long axis): then no other choice of legs would help.
fn both_sides(p: &Phase, feet: &[Vector2<f64>; 6]) -> bool {
    let down = || (0..6).filter(|&i| p.legs[i].on_ground());
    down().any(|i| feet[i].x > 0.0) && down().any(|i| feet[i].x < 0.0)
}

fn legs_text(p: &Phase) -> String {
    let down: Vec<String> = (0..6)
        .filter(|&i| p.legs[i].on_ground())
        .map(|i| (i + 1).to_string())
        .collect();
    down.join(", ")
}
