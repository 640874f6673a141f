//! The trajectory of a foot from lift-off to touchdown (paper §2.2, step 8):
//! it rises and moves towards the new foothold during its lift and carry
//! phases, then comes straight down onto it during its place phase.

use nalgebra::Vector3;
use std::f64::consts::PI;

/// One swing, in world coordinates (foot centre), times in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swing {
    pub from: Vector3<f64>,
    pub to: Vector3<f64>,
    /// Lift-off, start of the place phase, touchdown.
    pub t0: f64,
    pub t_place: f64,
    pub t1: f64,
    /// Height above the straight line from `from` to `to`, m.
    pub clearance: f64,
    /// After `t1`, a foot that has not touched down goes on down at the
    /// place phase's speed, at most this far below `to`, m (the search).
    pub search_depth: f64,
}

/// 0 → 1 with zero slope at both ends.
fn smooth(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    (1.0 - (PI * u).cos()) / 2.0
}

impl Swing {
    /// Where the foot should be at time `t`.
    pub fn at(&self, t: f64) -> Vector3<f64> {
        let ground = |s: f64| self.from + (self.to - self.from) * s;
        if t < self.t_place {
            let span = (self.t_place - self.t0).max(1e-9);
            let u = ((t - self.t0) / span).clamp(0.0, 1.0);
            // Up quickly (a quarter sine over the first 40 %), across smoothly:
            // the foot is clear of the ground before it moves far.
            let up = (u / 0.4).min(1.0);
            let h = self.clearance * (up * PI / 2.0).sin();
            ground(smooth(u)) + Vector3::new(0.0, 0.0, h)
        } else if t <= self.t1 {
            let span = (self.t1 - self.t_place).max(1e-9);
            let u = ((t - self.t_place) / span).clamp(0.0, 1.0);
            self.to + Vector3::new(0.0, 0.0, self.clearance * (1.0 - smooth(u)))
        } else {
            let down = (self.search_speed() * (t - self.t1)).min(self.search_depth);
            self.to - Vector3::new(0.0, 0.0, down)
        }
    }

    /// The search's downward speed: the place phase's mean, m/s (a
    /// millimetre a second at least, so the search ends).
    fn search_speed(&self) -> f64 {
        (self.clearance / (self.t1 - self.t_place).max(1e-9)).max(1e-3)
    }

    /// When the search has reached its depth: the foot lands there, touched
    /// or not (the lowest reach).
    pub fn search_end(&self) -> f64 {
        self.t1 + self.search_depth / self.search_speed()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn swing() -> Swing {
        Swing {
            from: Vector3::new(0.0, 0.0, 0.01),
            to: Vector3::new(0.0, 0.03, 0.01),
            t0: 1.0,
            t_place: 2.0,
            t1: 2.5,
            clearance: 0.025,
            search_depth: 0.0,
        }
    }

    #[test]
    fn starts_and_ends_on_the_footholds_and_peaks_at_clearance() {
        let s = swing();
        assert!((s.at(1.0) - s.from).norm() < 1e-15);
        assert!((s.at(2.5) - s.to).norm() < 1e-15);
        assert!((s.at(3.0) - s.to).norm() < 1e-15, "holds after touchdown");
        // Above the target at clearance when the place phase starts.
        assert!((s.at(2.0) - (s.to + Vector3::new(0.0, 0.0, 0.025))).norm() < 1e-12);
    }

    /// Past touchdown time the foot goes on down at the place phase's speed
    /// (25 mm in 0.5 s) to its search depth, and stays there.
    #[test]
    fn an_untouched_foot_searches_down_to_its_depth() {
        let s = Swing {
            search_depth: 0.03,
            ..swing()
        };
        assert!(
            (s.at(2.7).z - (0.01 - 0.01)).abs() < 1e-12,
            "{:?}",
            s.at(2.7)
        );
        assert!((s.search_end() - 3.1).abs() < 1e-12);
        assert!((s.at(5.0).z - (0.01 - 0.03)).abs() < 1e-12);
        assert_eq!(swing().at(3.0), swing().to, "no search without a depth");
    }

    #[test]
    fn is_continuous_and_never_below_the_ground_line() {
        let s = swing();
        let mut prev = s.at(1.0);
        for k in 1..=1500 {
            let p = s.at(1.0 + k as f64 * 1e-3);
            // 1 ms steps: no jump beyond what 0.1 m/s would cover.
            assert!((p - prev).norm() < 1e-4, "jump at step {k}");
            assert!(p.z >= 0.01 - 1e-12);
            prev = p;
        }
    }
}
