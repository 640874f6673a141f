//! The plant: the robot as it is, a second ODE world with the world's
//! terrain, payload and faults, beside the controller's own model on the
//! flat floor (the paper's internal model). The controller sees of the
//! plant only what a real robot gives: through the engine's step-11 hook it
//! sends the joint targets and reads one servo a period (position and load),
//! and through the [`Imu`] seam it reads the plant's roll and pitch, with
//! the world's IMU bias and noise. It gets no foot contacts.
//!
//! The plant measures itself as the walk goes: its own CoG against its own
//! support polygon (the truth that the model's Table 2 only estimates), its
//! minimum margin, its distance, and whether it fell.

use std::cell::RefCell;
use std::rc::Rc;

use nalgebra::Vector2;
use serde::Serialize;

use crate::control::{Balance, Debounce};
use crate::engine::fall_of;
use crate::hw::imu::{Imu, ImuInput, SimImu};
use crate::metrics::Accumulator;
use crate::robot::{JointAngles, Model, Robot, SimSettings, LEGS};
use crate::run::{ServoReading, WalkWindow};
use crate::world::World;

/// One walk of the run as the plant lived it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlantWalk {
    pub gait: String,
    /// Mean, RMS and largest distance of the plant's CoG from its support
    /// polygon's centroid over T, mm (Table 2's first columns, on the plant).
    pub mean_error_mm: f64,
    pub rms_error_mm: f64,
    pub max_error_mm: f64,
    /// The plant's smallest static stability margin over T, mm.
    pub min_stability_margin_mm: f64,
    /// The plant trunk's displacement along the walk's heading from the
    /// walk's start to the end of its settle hold, mm (as the model's).
    pub distance_mm: f64,
    /// The plant's largest trunk tilt over T, degrees.
    pub max_tilt_deg: f64,
    pub fell: bool,
}

/// Where a walk is in the run, and its heading.
#[derive(Debug, Clone, Copy)]
struct Window {
    start: f64,
    end: f64,
    /// The end of the settle hold after the walk.
    settled: f64,
    heading: f64,
    push: Push,
}

/// A walk's push (its `push` settings), on the plant's trunk.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Push {
    /// N; 0: none.
    pub force: f64,
    /// From the walk's start, s.
    pub at: f64,
    pub duration: f64,
    /// Counter-clockwise from the trunk's heading, rad.
    pub direction: f64,
}

/// One walk of the run, for the plant: where it is, its heading (rad), its
/// settle hold (s) and its push.
#[derive(Debug, Clone)]
pub struct PlantWalkPlan {
    pub window: WalkWindow,
    pub heading: f64,
    pub settle: f64,
    pub push: Push,
}

#[derive(Debug, Clone, Default)]
struct Sums {
    /// The plant's Table 2 sums over T.
    acc: Accumulator,
    max_tilt: f64,
    start_xy: Option<Vector2<f64>>,
    end_xy: Vector2<f64>,
}

/// The plant and what it has measured.
pub struct Plant {
    model: Model,
    world: World,
    steps: u32,
    period: f64,
    t: f64,
    stance_height: f64,
    debounce: Debounce,
    windows: Vec<(String, Window)>,
    sums: Vec<Sums>,
    fell: Option<String>,
    next_read: usize,
    ids: Vec<u8>,
}

/// The plant, shared by its two seams (the hook and the IMU).
pub type SharedPlant = Rc<RefCell<Plant>>;

impl Plant {
    /// The plant of `robot` in `world`, stepping `settings.dt` with
    /// `period`-s control periods; `walks` are the run's walks.
    pub fn new(
        robot: &Robot,
        settings: &SimSettings,
        world: &World,
        period: f64,
        walks: &[PlantWalkPlan],
    ) -> Result<Plant, crate::Error> {
        let model = Model::build_in(robot, settings, world)?;
        let windows: Vec<(String, Window)> = walks
            .iter()
            .map(|p| {
                let w = &p.window;
                let end = w.start + w.cycle_time * f64::from(w.cycles);
                (
                    w.gait.clone(),
                    Window {
                        start: w.start,
                        end,
                        settled: end + p.settle,
                        heading: p.heading,
                        push: p.push,
                    },
                )
            })
            .collect();
        let sums = vec![Sums::default(); windows.len()];
        Ok(Plant {
            model,
            world: world.clone(),
            steps: (period / settings.dt).round().max(1.0) as u32,
            period,
            t: 0.0,
            stance_height: robot.stance.trunk_height_m,
            debounce: Debounce::default(),
            windows,
            sums,
            fell: None,
            next_read: 0,
            ids: (0..3 * LEGS)
                .map(|k| {
                    robot
                        .servo
                        .map
                        .iter()
                        .find(|s| usize::from(s.leg) == k / 3 + 1 && s.joint.index() == k % 3)
                        .map_or(k as u8 + 1, |s| s.id)
                })
                .collect(),
        })
    }

    /// One control period of the plant towards `targets`: its physics, its
    /// measures, and one servo's reading (in turn). Fails once it has fallen.
    pub fn period(&mut self, targets: &JointAngles) -> Result<ServoReading, String> {
        if let Some(why) = &self.fell {
            return Err(why.clone());
        }
        let push = self.push_now();
        for _ in 0..self.steps {
            if let Some(f) = push {
                self.model.push_trunk(f);
            }
            self.model
                .step(targets)
                .map_err(|e| format!("the plant's physics failed: {e}"))?;
            self.debounce.record(&self.model.feet_in_contact());
        }
        self.t += self.period;
        self.measure();
        if let Some(why) = &self.fell {
            return Err(why.clone());
        }
        let k = self.next_read % (3 * LEGS);
        self.next_read += 1;
        let angles = self.model.joint_angles();
        Ok(ServoReading {
            id: self.ids[k],
            angle: angles[k / 3][k % 3],
            load: self.model.joint_load(k / 3, k % 3),
            voltage: 12.0,
            temperature: 40.0,
        })
    }

    /// The push on the trunk in the period starting now, if a walk's push
    /// is on (as the engine times it: from the walk's start, in periods).
    fn push_now(&self) -> Option<nalgebra::Vector3<f64>> {
        let (_, w) = self
            .windows
            .iter()
            .find(|(_, w)| self.t >= w.start - 1e-9 && self.t < w.end - 1e-9)?;
        let (p, local) = (w.push, self.t - w.start);
        let on = p.force > 0.0 && local >= p.at - 1e-9 && local < p.at + p.duration - 1e-9;
        on.then(|| {
            let dir = self.model.trunk_attitude()[2] + p.direction;
            nalgebra::Vector3::new(dir.cos(), dir.sin(), 0.0) * p.force
        })
    }

    fn measure(&mut self) {
        let contacts = self.debounce.take();
        let cog3 = self.model.cog();
        let cog = Vector2::new(cog3.x, cog3.y);
        let positions = self.model.foot_positions();
        let feet: Vec<Vector2<f64>> = positions
            .iter()
            .zip(contacts)
            .filter(|(_, c)| *c)
            .map(|(p, _)| Vector2::new(p.x, p.y))
            .collect();
        let p = self.model.trunk_position();
        let tilt = self.model.tilt().to_degrees();
        if let Some(why) = fall_of(&self.model, &self.world, self.stance_height) {
            self.fell = Some(format!("the plant fell at t = {:.2} s: {why}", self.t));
        }
        let (t, period) = (self.t, self.period);
        for ((_, w), s) in self.windows.iter().zip(&mut self.sums) {
            if t <= w.start + 1e-9 || t > w.settled + 1e-9 {
                continue;
            }
            let xy = Vector2::new(p.x, p.y);
            s.start_xy.get_or_insert(xy);
            s.end_xy = xy;
            if t > w.end + 1e-9 {
                continue;
            }
            s.max_tilt = s.max_tilt.max(tilt);
            if let Some(e) = Balance::error(cog, &feet) {
                s.acc.sample(e.d_euc, e.margin, period);
            }
        }
    }

    /// The walks as the plant lived them, so far.
    pub fn walks(&self) -> Vec<PlantWalk> {
        self.windows
            .iter()
            .zip(&self.sums)
            .filter(|(_, s)| s.start_xy.is_some())
            .map(|((gait, w), s)| {
                let d = s.end_xy - s.start_xy.unwrap_or(s.end_xy);
                PlantWalk {
                    gait: gait.clone(),
                    mean_error_mm: s.acc.mean_mm(),
                    rms_error_mm: s.acc.rms_mm(),
                    max_error_mm: s.acc.max_mm(),
                    min_stability_margin_mm: s.acc.min_margin_mm(),
                    distance_mm: (d.x * w.heading.cos() + d.y * w.heading.sin()) * 1e3,
                    max_tilt_deg: s.max_tilt,
                    fell: self.fell.is_some() && self.t <= w.end + 1e-9,
                }
            })
            .collect()
    }

    /// Why the plant fell, if it did.
    pub fn fell(&self) -> Option<&str> {
        self.fell.as_deref()
    }
}

/// The plant's IMU: a sensor fixed to its trunk (through the same filter as
/// `--imu sim`), plus the world's bias and noise.
pub struct PlantImu {
    plant: SharedPlant,
    sensor: SimImu,
    bias: [f64; 2],
    noise: f64,
    state: u64,
}

impl PlantImu {
    pub fn new(plant: SharedPlant) -> PlantImu {
        let imu = plant.borrow().world.imu;
        PlantImu {
            plant,
            sensor: SimImu::new(),
            bias: imu.bias_deg.map(f64::to_radians),
            noise: imu.noise_deg.to_radians(),
            state: imu.seed,
        }
    }

    /// A standard normal deviate (the sum of twelve uniforms, less six):
    /// deterministic from the world's seed.
    fn gaussian(&mut self) -> f64 {
        let mut sum = 0.0;
        for _ in 0..12 {
            self.state = crate::world::splitmix(self.state);
            sum += (self.state >> 11) as f64 / (1u64 << 53) as f64;
        }
        sum - 6.0
    }
}

impl Imu for PlantImu {
    fn read(&mut self, _model: &ImuInput, dt: f64) -> Result<[f64; 2], String> {
        let input = ImuInput::of(&self.plant.borrow().model);
        let [roll, pitch] = self.sensor.read(&input, dt)?;
        let (nr, np) = (self.gaussian(), self.gaussian());
        Ok([
            roll + self.bias[0] + self.noise * nr,
            pitch + self.bias[1] + self.noise * np,
        ])
    }
}
