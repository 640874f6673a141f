//! `gait stand`: the robot settles from its build pose and holds its stance.

use serde::Serialize;

use crate::robot::Robot;
use crate::sim::{Model, SimSettings};
use crate::world::World;
use crate::Error;

/// The settling time left out of the figures: the run's start-up.
pub const SETTLE_S: f64 = crate::run::STARTUP_S;

/// Trunk heights over a stand, mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Heights {
    /// The stance height the robot file asks for.
    pub nominal: f64,
    /// At t = 0, as built (feet just above the ground).
    pub start: f64,
    /// At t = `SETTLE_S`.
    pub settled: f64,
    /// Lowest and highest from `SETTLE_S` on.
    pub min: f64,
    pub max: f64,
    pub end: f64,
}

/// What `gait stand --json` prints (documented in the README).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StandReport {
    pub robot: String,
    /// The world's name (`flat` by default).
    pub world: String,
    pub seconds: f64,
    pub trunk_height_mm: Heights,
    /// Feet touching the ground at the end.
    pub feet_in_contact: usize,
    /// Largest trunk tilt from `SETTLE_S` on, degrees.
    pub max_tilt_deg: f64,
    /// Largest hinge anchor separation at the end, mm (solver joint error).
    pub max_joint_error_mm: f64,
    /// Ctrl-C or SIGTERM stopped the stand: `seconds` is the time stood.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
}

/// Stands `robot` for `seconds` of simulated time with its stance as target.
pub fn stand(robot: &Robot, settings: &SimSettings, seconds: f64) -> Result<StandReport, Error> {
    stand_in(robot, settings, &World::flat(), seconds)
}

/// As [`stand`], in `world`; heights are above the ground under the trunk.
pub fn stand_in(
    robot: &Robot,
    settings: &SimSettings,
    world: &World,
    seconds: f64,
) -> Result<StandReport, Error> {
    if !(seconds.is_finite() && seconds > SETTLE_S) {
        return Err(Error::Usage(format!(
            "--seconds must be a number above {SETTLE_S} (the settling time), got {}",
            crate::number::readable(seconds)
        )));
    }
    let mut model = Model::build_in(robot, settings, world)?;
    let targets = model.joint_angles();
    let mm = |m: f64| m * 1e3;
    let height = |model: &Model| {
        let p = model.trunk_position();
        mm(p.z - world.height(p.x, p.y))
    };
    let start = height(&model);
    let steps = (seconds / settings.dt).round() as usize;
    let settle_steps = (SETTLE_S / settings.dt).round() as usize;
    let (mut settled, mut min, mut max, mut tilt) =
        (start, f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    let mut stood = steps;
    for k in 1..=steps {
        if crate::interrupt::requested() {
            stood = k - 1;
            break;
        }
        model.step(&targets)?;
        let z = height(&model);
        if !z.is_finite() {
            return Err(Error::Diverged(format!(
                "the simulation diverged at t = {:.3} s (trunk height is {z})",
                k as f64 * settings.dt
            )));
        }
        if k == settle_steps {
            settled = z;
        }
        if k >= settle_steps {
            min = min.min(z);
            max = max.max(z);
            tilt = tilt.max(model.tilt().to_degrees());
        }
    }
    let end = height(&model);
    if stood < settle_steps {
        // Stopped while settling: the figures are the stand's last height.
        (settled, min, max) = (end, end, end);
    }
    Ok(StandReport {
        robot: robot.name.clone(),
        world: world.name.clone(),
        seconds: if stood == steps {
            seconds
        } else {
            stood as f64 * settings.dt
        },
        trunk_height_mm: Heights {
            nominal: mm(robot.stance.trunk_height_m),
            start,
            settled,
            min,
            max,
            end,
        },
        feet_in_contact: model.feet_in_contact().iter().filter(|&&c| c).count(),
        max_tilt_deg: tilt,
        max_joint_error_mm: mm(model.max_joint_error()),
        interrupted: stood < steps,
    })
}

impl StandReport {
    /// The human-readable summary `gait stand` prints.
    pub fn to_text(&self) -> String {
        let h = &self.trunk_height_mm;
        format!(
            "{} stood {:.1} s{}\n  trunk height  nominal {:.1} mm, start {:.1}, settled {:.1}, \
             range {:.1}..{:.1}, end {:.1} mm\n  feet down     {} of 6\n  max tilt      {:.3} deg\n",
            self.robot,
            self.seconds,
            if self.interrupted {
                " (interrupted)"
            } else {
                ""
            },
            h.nominal, h.start, h.settled, h.min, h.max, h.end,
            self.feet_in_contact, self.max_tilt_deg
        )
    }
}
