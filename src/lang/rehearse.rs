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

/// The most steps a rehearsal takes: two cycles of 100 s at 10 ms.
const MAX_STEPS: f64 = 20_000.0;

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
    // Recovery time done before each phase starts, s: the trunk's share of
    // its cycle's motion at any time, in O(1).
    let mut recovery_before = Vec::with_capacity(w.phases.len());
    let mut recovery = 0.0;
    for p in &w.phases {
        recovery_before.push(recovery);
        if p.kind == PhaseKind::Recovery {
            recovery += p.duration();
        }
    }
    // How far through its cycle's motion the trunk is at `tc_in` s, in
    // phase `k`.
    let moved = |tc_in: f64, k: usize| -> f64 {
        if recovery == 0.0 {
            return if s.balance { tc_in / tc } else { 0.0 };
        }
        let p = &w.phases[k];
        let inside = if p.kind == PhaseKind::Recovery {
            (tc_in - p.start).max(0.0)
        } else {
            0.0
        };
        (recovery_before[k] + inside) / recovery
    };
    // Two cycles (the second starts from where the first left the feet),
    // or the walk's one, every control period; a cycle of hours in steps
    // of at most MAX_STEPS in all (the balance controller's pull over the
    // periods a step stands for is taken whole).
    let span = f64::from(w.cycles.clamp(1, 2)) * tc;
    let per = (span / dt / MAX_STEPS).ceil().max(1.0);
    let step = dt * per;
    let periods = (span / step).round() as u64;
    let (kx, ky) = s.gains();
    let balance = Balance { kx, ky };
    let follows = s.balance && recovery == 0.0;
    // The trunk where the balance controller holds it: the CoG (at the
    // trunk) the body's shift off the centroid.
    let mut trunk = shift;
    let n = w.phases.len();
    let mut at_cycle = f64::NAN;
    let mut phase = 0;
    let mut frame = Frame {
        origin: Vector2::zeros(),
        yaw: 0.0,
    };
    for k in 0..periods {
        let t = k as f64 * step;
        let cycle = (t / tc).floor();
        let tc_in = t - cycle * tc;
        let mut entered = cycle != at_cycle;
        if entered {
            if !at_cycle.is_nan() {
                frame = frame.moved(advance, s.turn);
            }
            at_cycle = cycle;
            phase = 0;
        }
        let next = frame.moved(advance, s.turn);
        loop {
            if entered {
                for leg in 0..LEGS {
                    if w.phases[phase].legs[leg] == LegState::Lift {
                        let to = at_ground(next.stance(stance[leg]));
                        swing[leg] = Some(lift(w, leg, phase, cycle * tc, foothold[leg], to));
                    }
                }
            }
            if phase + 1 < n && tc_in >= w.phases[phase].end - 1e-9 {
                phase += 1;
                entered = true;
            } else {
                break;
            }
        }
        let yaw = frame.yaw + s.turn * moved(tc_in, phase);
        let xy = if follows {
            // Steps 3-6 on the feet down: the trunk after the CoG.
            let down: Vec<Vector2<f64>> = (0..LEGS)
                .filter(|&l| swing[l].is_none_or(|sw| t < sw.t0 - 1e-9))
                .map(|l| foothold[l].xy())
                .collect();
            if let Some(e) = Balance::error(trunk - shift, &down) {
                if per == 1.0 {
                    trunk += balance.correction(&e);
                } else {
                    // `per` periods of the pull: the error shrinks by
                    // (1 − k) a period on each axis.
                    let keep = |k: f64| (1.0 - k).powf(per);
                    trunk -= Vector2::new(e.d.x * (1.0 - keep(kx)), e.d.y * (1.0 - keep(ky)));
                }
            }
            trunk
        } else {
            frame.moved(advance * moved(tc_in, phase), 0.0).origin + shift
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
