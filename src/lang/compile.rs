//! Checked gaits to a [`Program`]: phase times, each leg's step per cycle.

use nalgebra::{Rotation2, Vector2};

use super::check::{Checked, CheckedStep};
use super::program::{Phase, Program, Step, Walk};
use super::settings::BodyPose;
use super::span::Sources;
use crate::robot::Robot;

/// The nominal stance foothold of every leg, trunk frame (x, y), m.
pub fn stance_feet(robot: &Robot) -> [Vector2<f64>; 6] {
    std::array::from_fn(|i| {
        let f = robot.stance_foot(i as u8 + 1);
        Vector2::new(f.x, f.y)
    })
}

/// Each leg's foothold displacement over one cycle, in the trunk frame at
/// the cycle's start: the trunk advances by `stride` along `heading` and
/// turns by `turn`, and every foot lands where its stance foothold is
/// relative to that new trunk pose.
pub fn cycle_steps(
    feet: &[Vector2<f64>; 6],
    stride: f64,
    heading: f64,
    turn: f64,
) -> [[f64; 2]; 6] {
    let advance = Vector2::new(heading.cos(), heading.sin()) * stride;
    let rot = Rotation2::new(turn);
    feet.map(|p| {
        let d = advance + rot * p - p;
        [d.x, d.y]
    })
}

pub fn compile(checked: &Checked, robot: &Robot, sources: &Sources) -> Program {
    let feet = stance_feet(robot);
    // The pose the `pose` statements so far give: what a walk's settings
    // leave out of its pose.
    let mut posed = BodyPose::default();
    let steps = checked
        .steps
        .iter()
        .map(|s| match *s {
            CheckedStep::Stand { seconds, span, .. } => Step::Stand { seconds, span },
            CheckedStep::Pose {
                pose,
                seconds,
                span,
                ..
            } => {
                posed = pose.over(&posed);
                Step::Pose {
                    pose: posed,
                    seconds,
                    span,
                }
            }
            CheckedStep::Walk {
                gait,
                cycles,
                span,
                ref variant,
                ref with,
                ref repetition,
            } => {
                let g = variant.as_deref().unwrap_or(&checked.gaits[gait]);
                let mut t = 0.0;
                let phases = g
                    .phases
                    .iter()
                    .map(|p| {
                        let start = t;
                        t += p.duration;
                        Phase {
                            start,
                            end: t,
                            kind: p.kind,
                            legs: p.legs,
                            span: p.span,
                            line: sources.line_col(p.span.file, p.span.start).0,
                        }
                    })
                    .collect();
                let mut st = g.settings.clone();
                st.body = st.body.over(&posed);
                Step::Walk(Walk {
                    gait: g.name.clone(),
                    file: sources.path(g.span.file).to_path_buf(),
                    cycles,
                    settings: st.clone(),
                    phases,
                    steps: cycle_steps(&feet, st.stride, st.heading, st.turn),
                    span,
                    gait_span: g.span,
                    with: with.clone(),
                    repetition: repetition.clone(),
                })
            }
        })
        .collect();
    Program {
        settings: checked.file_settings.clone(),
        steps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_steps_are_the_stride_along_the_heading() {
        let feet = stance_feet(&Robot::default_hexapod());
        for s in cycle_steps(&feet, 0.03, std::f64::consts::FRAC_PI_2, 0.0) {
            assert!(s[0].abs() < 1e-15 && (s[1] - 0.03).abs() < 1e-15);
        }
    }

    #[test]
    fn turning_in_place_moves_each_foot_along_its_circle() {
        let feet = stance_feet(&Robot::default_hexapod());
        let turn = 10f64.to_radians();
        for (p, s) in feet.iter().zip(cycle_steps(&feet, 0.0, 0.0, turn)) {
            let moved = p + Vector2::new(s[0], s[1]);
            assert!((moved.norm() - p.norm()).abs() < 1e-12, "same radius");
            let angle = p.perp(&moved).atan2(p.dot(&moved));
            assert!((angle - turn).abs() < 1e-12);
        }
    }
}
