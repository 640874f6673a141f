//! A cycle rehearsed before it is walked: the walking controller's own
//! swings (the same [`Swing`] curves, lifted and placed in the same
//! phases), the trunk moved as the balance controller moves it (each
//! period by its gains towards the support polygon's centroid, the CoG
//! taken at the trunk), and every leg's inverse kinematics at every
//! control period of two cycles. The language's check
//! looks at the phases' ends; a foot can leave its reach, or pass over its
//! coxa's axis, in between (walking sideways, the middle legs' swings do).

use nalgebra::{Rotation2, Rotation3, Vector2, Vector3};

use crate::control::{Balance, Swing};
use crate::engine::Pose;
use crate::lang::{LegState, PhaseKind, Walk};
use crate::robot::{Robot, LEGS};

/// The first leg that leaves its reach or limits in two cycles of `w` at
/// `pose`, and why, if one does.
pub fn rehearse(w: &Walk, robot: &Robot, pose: &Pose) -> Option<String> {
    let dt = w.settings.control_period;
    let tc = w.cycle_time();
    if tc <= 0.0 || dt <= 0.0 {
        return None;
    }
    let legs: [_; LEGS] = std::array::from_fn(|i| robot.leg_geometry(i as u8 + 1));
    let ground = robot.foot.radius_m;
    let mut foothold: [Vector3<f64>; LEGS] = std::array::from_fn(|i| {
        let f = robot.stance_foot(i as u8 + 1);
        Vector3::new(f.x, f.y, ground)
    });
    let mut swing: [Option<Swing>; LEGS] = [None; LEGS];
    let s = &w.settings;
    let advance = Vector2::new(s.heading.cos(), s.heading.sin()) * s.stride;
    let recovery: f64 = w
        .phases
        .iter()
        .filter(|p| p.kind == PhaseKind::Recovery)
        .map(|p| p.duration())
        .sum();
    // How far through its cycle's motion the trunk is at `tc_in` s.
    let moved = |tc_in: f64| -> f64 {
        if recovery == 0.0 {
            return if s.balance { tc_in / tc } else { 0.0 };
        }
        let done: f64 = w
            .phases
            .iter()
            .filter(|p| p.kind == PhaseKind::Recovery)
            .map(|p| (tc_in.min(p.end) - p.start).max(0.0))
            .sum();
        done / recovery
    };
    let periods = (2.0 * tc / dt).round() as u64;
    let (kx, ky) = s.gains();
    let balance = Balance { kx, ky };
    let follows = s.balance && recovery == 0.0;
    let mut trunk = Vector2::zeros();
    let n = w.phases.len();
    let mut phase_seen = usize::MAX;
    for k in 0..periods {
        let t = k as f64 * dt;
        let cycle = (t / tc).floor();
        let tc_in = t - cycle * tc;
        let cycle_yaw = s.turn * cycle;
        let base = Rotation2::new(cycle_yaw) * advance * cycle;
        let phase = w
            .phases
            .iter()
            .position(|p| tc_in < p.end - 1e-9)
            .unwrap_or(n - 1);
        let index = cycle as usize * n + phase;
        if index != phase_seen {
            phase_seen = index;
            for leg in 0..LEGS {
                if w.phases[phase].legs[leg] == LegState::Lift {
                    swing[leg] = Some(lift(w, leg, phase, cycle * tc, foothold[leg], cycle_yaw));
                }
            }
        }
        let yaw = cycle_yaw + s.turn * moved(tc_in);
        let xy = if follows {
            // Steps 3-6 on the feet down: the trunk after the CoG.
            let down: Vec<Vector2<f64>> = (0..LEGS)
                .filter(|&l| swing[l].is_none_or(|sw| t < sw.t0 - 1e-9))
                .map(|l| foothold[l].xy())
                .collect();
            if let Some(e) = Balance::error(trunk, &down) {
                trunk += balance.correction(&e);
            }
            trunk
        } else {
            base + Rotation2::new(cycle_yaw) * advance * moved(tc_in)
        };
        let origin = Vector3::new(xy.x, xy.y, pose.height);
        let frame = Rotation3::from_euler_angles(pose.roll, pose.pitch, yaw + pose.yaw).inverse();
        for leg in 0..LEGS {
            let at = match swing[leg] {
                Some(sw) if t < sw.t1 - 1e-9 => sw.at(t),
                Some(sw) => {
                    foothold[leg] = sw.to;
                    swing[leg] = None;
                    sw.to
                }
                None => foothold[leg],
            };
            if let Err(u) = legs[leg].inverse(frame * (at - origin)) {
                return Some(format!(
                    "leg {} {} {:.2} s into the cycle",
                    leg + 1,
                    u.reason,
                    tc_in
                ));
            }
        }
    }
    None
}

/// The swing of `leg` lifted in `phase` of the cycle starting at `start` s
/// from `from`, as the walking controller plans it: to its step turned by
/// the cycle's yaw, put down in its place phase (in the next cycle, for a
/// swing across the cycle's end).
fn lift(w: &Walk, leg: usize, phase: usize, start: f64, from: Vector3<f64>, yaw: f64) -> Swing {
    let n = w.phases.len();
    let d = Rotation2::new(yaw) * Vector2::new(w.steps[leg][0], w.steps[leg][1]);
    let (place, later) = (1..=n)
        .map(|j| ((phase + j) % n, phase + j >= n))
        .find(|&(j, _)| w.phases[j].legs[leg] == LegState::Place)
        .unwrap_or((phase, false));
    let placed = start + if later { w.cycle_time() } else { 0.0 };
    Swing {
        from,
        to: Vector3::new(from.x + d.x, from.y + d.y, from.z),
        t0: start + w.phases[phase].start,
        t_place: placed + w.phases[place].start,
        t1: placed + w.phases[place].end,
        clearance: w.settings.clearance,
        search_depth: 0.0,
    }
}
