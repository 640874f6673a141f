//! A walk rehearsed before it is walked: the walking controller's own
//! plan (each swing from its foothold to its stance foothold in the feet's
//! frame of the cycle after, [`Frame`], on the same [`Swing`] curves, lifted
//! and placed in the same phases), the trunk moved as the balance
//! controller moves it (each period by its gains towards the support
//! polygon's centroid, the CoG taken at the trunk) or as a standard gait's
//! recovery pulls it, and every leg's inverse kinematics at every control
//! period of two cycles (or the walk's one). The geometry check (`verify`) looks at the phases'
//! ends against a trunk that moves evenly; a foot can leave its reach, or
//! pass over its coxa's axis, in between (walking sideways, the middle
//! legs' swings do), and the balanced trunk lags and sways. `gait check`
//! runs it as its second pass, and `gait drive` on every cycle it walks.

use nalgebra::{Rotation3, Vector2, Vector3};

use super::program::{LegState, PhaseKind, Walk};
use crate::control::{Balance, Frame, Swing};
use crate::robot::{Robot, LEGS};

/// The first leg that leaves its reach or limits in two cycles of `w` (or
/// its one) at its body pose, and why, if one does.
pub fn rehearse(w: &Walk, robot: &Robot) -> Option<String> {
    let dt = w.settings.control_period;
    let tc = w.cycle_time();
    if tc <= 0.0 || dt <= 0.0 {
        return None;
    }
    let legs: [_; LEGS] = std::array::from_fn(|i| robot.leg_geometry(i as u8 + 1));
    let stance = super::compile::stance_feet(robot);
    let ground = robot.foot.radius_m;
    let [height, roll, pitch, body_yaw, shift_x, shift_y] =
        w.settings.body.or_stance(robot.stance.trunk_height_m);
    let shift = Vector2::new(shift_x, shift_y);
    let at_ground = |p: Vector2<f64>| Vector3::new(p.x, p.y, ground);
    let mut foothold: [Vector3<f64>; LEGS] = std::array::from_fn(|i| at_ground(stance[i]));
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
    // Two cycles (the second starts from where the first left the feet),
    // or the walk's one.
    let periods = (f64::from(w.cycles.clamp(1, 2)) * tc / dt).round() as u64;
    let (kx, ky) = s.gains();
    let balance = Balance { kx, ky };
    let follows = s.balance && recovery == 0.0;
    // The trunk where the balance controller holds it: the CoG (at the
    // trunk) the body's shift off the centroid.
    let mut trunk = shift;
    let n = w.phases.len();
    let mut phase_seen = usize::MAX;
    let start = Frame {
        origin: Vector2::zeros(),
        yaw: 0.0,
    };
    for k in 0..periods {
        let t = k as f64 * dt;
        let cycle = (t / tc).floor();
        let tc_in = t - cycle * tc;
        let frame = (0..cycle as u32).fold(start, |f, _| f.moved(advance, s.turn));
        let next = frame.moved(advance, s.turn);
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
                    let to = at_ground(next.stance(stance[leg]));
                    swing[leg] = Some(lift(w, leg, phase, cycle * tc, foothold[leg], to));
                }
            }
        }
        let yaw = frame.yaw + s.turn * moved(tc_in);
        let xy = if follows {
            // Steps 3-6 on the feet down: the trunk after the CoG.
            let down: Vec<Vector2<f64>> = (0..LEGS)
                .filter(|&l| swing[l].is_none_or(|sw| t < sw.t0 - 1e-9))
                .map(|l| foothold[l].xy())
                .collect();
            if let Some(e) = Balance::error(trunk - shift, &down) {
                trunk += balance.correction(&e);
            }
            trunk
        } else {
            frame.moved(advance * moved(tc_in), 0.0).origin + shift
        };
        let origin = Vector3::new(xy.x, xy.y, height);
        let body = Rotation3::from_euler_angles(roll, pitch, yaw + body_yaw).inverse();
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
            if let Err(u) = legs[leg].inverse(body * (at - origin)) {
                return Some(format!(
                    "leg {} leaves its reach {:.2} s into cycle {}: {}",
                    leg + 1,
                    tc_in,
                    cycle as u32 + 1,
                    u.reason
                ));
            }
        }
    }
    None
}

/// The swing of `leg` lifted in `phase` of the cycle starting at `start` s
/// from `from` to `to`, put down in its place phase (in the next cycle, for
/// a swing across the cycle's end).
fn lift(
    w: &Walk,
    leg: usize,
    phase: usize,
    start: f64,
    from: Vector3<f64>,
    to: Vector3<f64>,
) -> Swing {
    let n = w.phases.len();
    let (place, later) = (1..=n)
        .map(|j| ((phase + j) % n, phase + j >= n))
        .find(|&(j, _)| w.phases[j].legs[leg] == LegState::Place)
        .unwrap_or((phase, false));
    let placed = start + if later { w.cycle_time() } else { 0.0 };
    Swing {
        from,
        to,
        t0: start + w.phases[phase].start,
        t_place: placed + w.phases[place].start,
        t1: placed + w.phases[place].end,
        clearance: w.settings.clearance,
        search_depth: 0.0,
    }
}
