//! One way to build a run: from a configuration checked as a whole before
//! anything is built, the engine and what it drives beside its model
//! (nothing, a plant, or the real robot's servo bus) with its IMU source;
//! then the run, period by period or to its end; then each body ended its
//! own way (the robot sits down, or holds after a fault). `gait run`, the
//! REPL and, through `gait run`, every child of compare, sweep, converge and
//! optimize are built here.

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use crate::engine::{self, Body, Engine, Outcome, RunOptions, RunReport};
use crate::hw::imu::ImuSpec;
use crate::hw::robot::{BusSettings, OnFault, RobotLink, Servos};
use crate::lang::Program;
use crate::robot::Robot;
use crate::sim::plant::{Plant, PlantWalk, PlantWalkPlan, Push};
use crate::world::World;
use crate::Error;

/// The real robot's servo bus: where, how fast, and what to do on a fault.
/// `port` is a serial port, or for PCA9685 boards (`servo.family =
/// "pca9685"`) an I2C bus, `/dev/i2c-N`.
#[derive(Debug, Clone)]
pub struct BusConfig {
    pub port: String,
    /// The baud rate, else the robot file's `servo.baud` (a serial bus only).
    pub baud: Option<u32>,
    pub timeout: Duration,
    pub on_fault: OnFault,
    /// `--realtime`: asked for before the bus opens.
    pub realtime: Option<crate::hw::realtime::Realtime>,
}

/// What the engine drives beside its model.
#[derive(Debug, Clone)]
pub enum Beside {
    /// Nothing: the model is the robot.
    Nothing,
    /// A plant: the world's robot in a second simulation, seen by the
    /// controller only through its servos and (with `--imu sim`) its IMU;
    /// the controller's model stands on the flat floor.
    Plant,
    /// Robot mode: the servos on this bus.
    Robot(BusConfig),
}

/// A run's configuration, checked as a whole ([`Config::new`]).
#[derive(Debug, Clone)]
pub struct Config {
    pub world: World,
    pub beside: Beside,
    pub imu: ImuSpec,
    pub profile: bool,
    /// Keep every period's trace row in the report (the REPL's `:plot`,
    /// `:trace`; `gait run` streams them to its outputs instead).
    pub trace: bool,
}

impl Config {
    /// Checks that the parts make one run, before anything is built:
    /// `world_given` (a `--world` named) and `plant` (`--plant`) are for the
    /// simulated robot, `--imu bus` needs the bus, a plant's IMU is `sim` or
    /// `none`. A world with `plant = true` asks for a plant.
    pub fn new(
        world: World,
        world_given: bool,
        plant: bool,
        bus: Option<BusConfig>,
        imu: ImuSpec,
        profile: bool,
    ) -> Result<Config, Error> {
        let usage = |m: &str| Err(Error::Usage(m.into()));
        let on_bus = matches!(imu, ImuSpec::Bus { .. });
        let beside =
            match bus {
                Some(_) if world_given => return usage(
                    "--world is for the simulated robot; in robot mode the world is the real one",
                ),
                Some(_) if plant => return usage(
                    "--plant is for the simulated robot; in robot mode the plant is the real one",
                ),
                Some(b) => Beside::Robot(b),
                None if on_bus => return usage(
                    "--imu bus is a device on the servo bus: it needs robot mode (--robot PORT)",
                ),
                None if plant || world.plant => {
                    if !matches!(imu, ImuSpec::None | ImuSpec::Sim) {
                        return usage("with --plant, --imu is `sim` (the plant's IMU) or `none`");
                    }
                    Beside::Plant
                }
                None => Beside::Nothing,
            };
        Ok(Config {
            world,
            beside,
            imu,
            profile,
            trace: false,
        })
    }

    /// The world the controller's model stands in: the world itself, except
    /// beside a plant (the paper's model, on the flat floor).
    pub fn model_world(&self) -> World {
        match self.beside {
            Beside::Plant => World::flat(),
            _ => self.world.clone(),
        }
    }

    pub fn robot_mode(&self) -> bool {
        matches!(self.beside, Beside::Robot(_))
    }

    pub fn with_plant(&self) -> bool {
        matches!(self.beside, Beside::Plant)
    }
}

/// What the engine drives, owned by the rig.
enum Driven {
    /// Robot mode before [`Rig::start`]: the bus not yet opened.
    Unopened(BusConfig, ImuSpec),
    Nothing,
    Plant(Box<Plant>),
    /// The servos on a serial bus, or on PCA9685 boards.
    Robot(Box<dyn Servos>),
}

/// A run put together: the engine and its body.
pub struct Rig {
    pub engine: Engine,
    driven: Driven,
    robot_mode: bool,
    /// Robot mode: the pose it sits down into at the end.
    sit: crate::robot::JointAngles,
}

/// What a run gave: the engine's report, the plant's walks, the bus's
/// traffic, and how the robot's shutdown went.
pub struct Ran {
    pub report: RunReport,
    pub plant: Option<Vec<PlantWalk>>,
    /// Robot mode: the bus's traffic and the servos' readings (`--json`).
    pub robot_stats: Option<serde_json::Value>,
    /// Robot mode: what the bus carried per period (`--profile`).
    pub bus_cost: Option<String>,
    /// Robot mode: sitting down after the walk (or holding after a fault).
    pub shutdown: Result<(), String>,
    robot_mode: bool,
}

impl Ran {
    /// The process's exit code ([`Outcome::exit_code`]).
    pub fn exit_code(&self) -> i32 {
        self.report.outcome.exit_code(self.robot_mode)
    }

    /// Whether anything fell: the model, or the plant beside it.
    pub fn fell(&self) -> bool {
        self.report.outcome.fell() || self.plant.iter().flatten().any(|w| w.fell)
    }
}

impl Rig {
    /// Builds the engine for `program` on `robot` and what it drives (a
    /// plant is built; the bus is opened by [`Rig::start`]).
    pub fn build(program: &Program, robot: &Robot, config: &Config) -> Result<Rig, Error> {
        let opts = RunOptions {
            trace: config.trace,
            profile: config.profile,
        };
        let mut engine = Engine::new_in(program, robot, &config.model_world(), opts)?;
        let driven = match &config.beside {
            Beside::Nothing => {
                if let Some(imu) = open_imu(&config.imu).map_err(Error::Hardware)? {
                    engine.set_imu(imu);
                }
                Driven::Nothing
            }
            Beside::Plant => {
                let mut plant = plant_for(&engine, program, robot, &config.world)?;
                if config.imu == ImuSpec::Sim {
                    plant = plant.with_imu();
                }
                // The walks' pushes push the plant; the model knows of them
                // only what the IMU tells it.
                engine.set_push_model(false);
                Driven::Plant(Box::new(plant))
            }
            Beside::Robot(bus) => Driven::Unopened(bus.clone(), config.imu.clone()),
        };
        Ok(Rig {
            engine,
            driven,
            robot_mode: config.robot_mode(),
            sit: sit_pose(robot),
        })
    }

    /// Robot mode: opens the bus, checks every servo (and the bus IMU)
    /// before any torque goes on, and stands the robot up over 2 s into the
    /// engine's stance. Nothing to do otherwise.
    pub fn start(&mut self, robot: &Robot) -> Result<(), Error> {
        if let Driven::Unopened(bus, imu) = &self.driven {
            crate::interrupt::catch();
            let link = open_servos(bus, robot, self.engine.control_period(), imu)?;
            self.start_on(link)?;
        }
        Ok(())
    }

    /// Robot mode on servos already opened ([`open_servos`], or a test's on
    /// its own device): their start-up, the stand-up over 2 s into the
    /// engine's stance, then the IMU (unless it is the bus's, attached when
    /// the bus was opened).
    pub fn start_on(&mut self, link: Box<dyn Servos>) -> Result<(), Error> {
        let Driven::Unopened(bus, imu) = &self.driven else {
            return Err(Error::Usage(
                "servos were given to a run that is not in robot mode".into(),
            ));
        };
        let imu = imu.clone();
        let link = stand_up(link, &self.engine, bus.on_fault)?;
        if let Some(imu) = match &imu {
            ImuSpec::Bus { .. } => None,
            spec => open_imu(spec).map_err(Error::Hardware)?,
        } {
            self.engine.set_imu(imu);
        }
        self.driven = Driven::Robot(link);
        Ok(())
    }

    /// Stops the run at the first period after `flag` is set.
    pub fn stop_on(&mut self, flag: &'static AtomicBool) {
        self.engine.stop_on(flag);
    }

    /// One control period, the body driven beside the model.
    pub fn period(&mut self) {
        let Rig { engine, driven, .. } = self;
        let body: Option<&mut dyn Body> = match driven {
            Driven::Nothing | Driven::Unopened(..) => None,
            Driven::Plant(p) => Some(p.as_mut()),
            Driven::Robot(l) => Some(l.body()),
        };
        engine.period_with(body);
    }

    /// With a plant in process: its trunk now, m.
    pub fn plant_trunk(&self) -> Option<[f64; 3]> {
        match &self.driven {
            Driven::Plant(p) => Some(p.trunk_position()),
            _ => None,
        }
    }

    /// Runs to the end and ends the body.
    pub fn run(mut self) -> Ran {
        while !self.engine.finished() {
            self.period();
        }
        self.finish()
    }

    /// The report so far; in robot mode the robot sits down after a
    /// completed run, and holds (or goes limp) after any other.
    pub fn finish(self) -> Ran {
        let Rig {
            engine,
            driven,
            robot_mode,
            sit,
        } = self;
        let report = engine.finish();
        let (plant, robot_stats, bus_cost, shutdown) = match driven {
            Driven::Nothing | Driven::Unopened(..) => (None, None, None, Ok(())),
            Driven::Plant(p) => (Some(p.walks()), None, None, Ok(())),
            Driven::Robot(mut link) => {
                let shutdown = shut_down(link.as_mut(), &report.outcome, &sit);
                (None, Some(link.report()), Some(link.bus_cost()), shutdown)
            }
        };
        Ran {
            report,
            plant,
            robot_stats,
            bus_cost,
            shutdown,
            robot_mode,
        }
    }
}

/// After a completed walk the robot sits down and the torque goes off;
/// after anything else it holds, or goes limp, as `--on-fault` says.
fn shut_down(
    link: &mut dyn Servos,
    outcome: &Outcome,
    sit: &crate::robot::JointAngles,
) -> Result<(), String> {
    if *outcome != Outcome::Completed {
        link.on_fault();
        return Ok(());
    }
    let done = link.shut_down(sit).map_err(|e| e.to_string());
    if done.is_err() {
        link.on_fault();
    }
    done
}

/// The plant of `world` beside `engine`, with each walk's window, heading,
/// settle hold and push.
fn plant_for(
    engine: &Engine,
    program: &Program,
    robot: &Robot,
    world: &World,
) -> Result<Plant, Error> {
    let first = engine::first_settings(program);
    let walks: Vec<_> = engine
        .windows()
        .iter()
        .cloned()
        .zip(program.walks())
        .map(|(window, w)| {
            let s = &w.settings;
            PlantWalkPlan {
                window,
                heading: s.heading,
                settle: s.settle,
                push: Push {
                    force: s.push,
                    at: s.push_at,
                    duration: s.push_duration,
                    direction: s.push_direction,
                },
            }
        })
        .collect();
    Plant::new(
        robot,
        &engine::sim_settings(program),
        &world.with_seed(first.seed),
        engine.control_period(),
        &walks,
    )
}

/// Robot mode's servos for `robot`, opened: on the serial bus at
/// `bus.port` ([`RobotLink`], with `--imu bus`'s IMU attached before any
/// torque goes on), or for `servo.family = "pca9685"` the PCA9685 boards on
/// the I2C bus there ([`crate::hw::pwm::PwmLink`]: no baud rate, no bus
/// IMU). The PCA9685 cannot be read: its stand-up starts from the sit pose.
pub fn open_servos(
    bus: &BusConfig,
    robot: &Robot,
    period: f64,
    imu: &ImuSpec,
) -> Result<Box<dyn Servos>, Error> {
    if let Some(mode) = bus.realtime {
        let granted = crate::hw::realtime::apply();
        crate::errln!("{}", granted.describe());
        if mode == crate::hw::realtime::Realtime::Require && !granted.all() {
            return Err(Error::Hardware(
                "--realtime=require: the system refused it (above); nothing moved".into(),
            ));
        }
    }
    let hardware = |e: crate::hw::fault::BusFault| Error::Hardware(e.to_string());
    if robot.servo.family().wire == crate::hw::family::Wire::Pwm {
        if bus.baud.is_some() {
            return Err(Error::Usage(
                "--baud is for a serial servo bus; PCA9685 boards are on I2C, whose clock \
                 is the kernel's"
                    .into(),
            ));
        }
        if matches!(imu, ImuSpec::Bus { .. }) {
            return Err(Error::Usage(
                "--imu bus is a device on a serial servo bus, and PCA9685 boards have none: \
                 give another --imu (mpu6050:/dev/i2c-1, on the boards' I2C bus, say)"
                    .into(),
            ));
        }
        let link = crate::hw::pwm::open(&bus.port, robot, bus.on_fault, period, &sit_pose(robot))
            .map_err(hardware)?;
        return Ok(Box::new(link));
    }
    let settings = BusSettings {
        baud: bus.baud.unwrap_or(robot.servo.baud),
        timeout: bus.timeout,
    };
    let mut link =
        RobotLink::open(&bus.port, settings, robot, bus.on_fault, period).map_err(hardware)?;
    // The bus IMU answers before any torque goes on.
    if let ImuSpec::Bus { id } = imu {
        link.attach_imu(*id)
            .map_err(|e| Error::Hardware(format!("{e} (no torque was turned on)")))?;
    }
    Ok(Box::new(link))
}

/// Robot mode's start: what the servos need said (the PCA9685's open
/// loop), their start-up, and the stand-up into the engine's stance over
/// 2 s; a fault in either holds or turns the torque off.
fn stand_up(
    mut link: Box<dyn Servos>,
    engine: &Engine,
    on_fault: OnFault,
) -> Result<Box<dyn Servos>, Error> {
    if let Some(note) = link.note() {
        crate::errln!("{note}");
    }
    if let Err(e) = link.start() {
        link.on_fault();
        return Err(Error::Hardware(e.to_string()));
    }
    if let Err(e) = link.move_to(&engine.targets(), 2.0) {
        link.on_fault();
        return Err(Error::Hardware(format!(
            "{e} while standing up; {}",
            on_fault.outcome()
        )));
    }
    Ok(link)
}

/// The joint angles with the trunk resting on the ground, feet where they stand.
pub fn sit_pose(robot: &Robot) -> crate::robot::JointAngles {
    let h = robot.trunk.size_m[2] / 2.0 + 0.005;
    std::array::from_fn(|i| {
        let g = robot.leg_geometry(i as u8 + 1);
        let foot = g.stance_foot(robot.stance.foot_reach_m, h, robot.foot.radius_m);
        g.inverse(foot).unwrap_or_else(|u| u.clamped)
    })
}

/// Opens the IMU a spec names (`None` for `none`): the simulated one on the
/// model's trunk, or a real one through the hardware room.
pub fn open_imu(
    spec: &crate::hw::imu::ImuSpec,
) -> Result<Option<Box<dyn crate::seam::Imu>>, String> {
    match spec {
        crate::hw::imu::ImuSpec::Sim => Ok(Some(Box::new(crate::sim::imu::SimImu::new()))),
        spec => crate::hw::imu::open(spec),
    }
}
