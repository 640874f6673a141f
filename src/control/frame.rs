//! The feet's frame a walk plans, cycle by cycle (docs/PHYSICS.md,
//! "Footholds from the plan"): an origin and a yaw that put every leg's
//! stance foothold where the plan wants it. Each cycle moves it by the
//! cycle's advance and turns it by the cycle's turn; a leg lifted in a
//! cycle lands on its stance foothold in the frame of the cycle after. The
//! engine and the rehearsal (`lang::rehearse`) plan with it alike.

use nalgebra::{Rotation2, Vector2};

/// The feet's frame: origin, m, and yaw, rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub origin: Vector2<f64>,
    pub yaw: f64,
}

impl Frame {
    /// Where a leg whose stance foothold is `stance` (in the feet's own
    /// frame) stands in this frame.
    pub fn stance(&self, stance: Vector2<f64>) -> Vector2<f64> {
        self.origin + Rotation2::new(self.yaw) * stance
    }

    /// The frame moved by `advance` (in this frame's axes) and turned by
    /// `turn`.
    pub fn moved(&self, advance: Vector2<f64>, turn: f64) -> Frame {
        Frame {
            origin: self.origin + Rotation2::new(self.yaw) * advance,
            yaw: self.yaw + turn,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame moved forward and turned puts each stance foothold where
    /// the language's cycle step (`cycle_steps`) moves it: the two plan
    /// the same footholds.
    #[test]
    fn a_moved_frame_lands_where_the_cycle_steps_go() {
        let robot = crate::robot::Robot::default_hexapod();
        let feet = crate::lang::compile::stance_feet(&robot);
        let (stride, heading, turn) = (0.03, 1.2, 0.2);
        let steps = crate::lang::compile::cycle_steps(&feet, stride, heading, turn);
        let start = Frame {
            origin: Vector2::new(0.4, -0.1),
            yaw: 0.7,
        };
        let next = start.moved(Vector2::new(heading.cos(), heading.sin()) * stride, turn);
        for (i, p) in feet.iter().enumerate() {
            let by_step = start.stance(p + Vector2::new(steps[i][0], steps[i][1]));
            assert!((next.stance(*p) - by_step).norm() < 1e-15, "leg {}", i + 1);
        }
    }
}
