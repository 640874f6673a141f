//! Worlds (`worlds/*.toml`): the ground the robot walks on, what it carries
//! and how its servos fail. Loaded and validated like robot files; the
//! flat world is the default.
//!
//! ```toml
//! name = "8 deg slope, uphill"
//! [ground]
//! kind = "slope"          # flat | slope | steps | rough
//! angle_deg = 8.0
//! direction_deg = 90.0    # uphill, counter-clockwise from +x (90: forward)
//! friction = 1.0          # optional: replaces the gait's `friction`
//! [payload]
//! mass_kg = 0.3
//! position_m = [0.03, 0.0, 0.03]   # on the trunk, from its centre, trunk axes
//! [[fault]]
//! leg = 2
//! joint = "femur"         # coxa | femur | tibia | all (the default)
//! kind = "weak"           # weak | compliant | backlash | limp | locked
//! torque_share = 0.3
//! ```

use std::path::Path;

use serde::Deserialize;

use crate::input::toml::{from_toml, locate, read_toml_text, TomlProblem};
use crate::input::{DescriptionError, FileKind};
use crate::robot::LEGS;

/// The ground's shape. Heights are world z, m; the robot starts at the
/// origin.
#[derive(Debug, Clone, PartialEq)]
pub enum Ground {
    /// The plane z = 0.
    Flat,
    /// A plane through the origin rising `angle_deg` towards `direction_deg`.
    Slope { angle_deg: f64, direction_deg: f64 },
    /// Flat, then `count` steps up of `height_m` (to walk down them, walk
    /// back), each `depth_m` deep, the
    /// first `start_m` from the origin towards `direction_deg`; the last
    /// step is a landing that goes on.
    Steps {
        height_m: f64,
        depth_m: f64,
        start_m: f64,
        count: u32,
        direction_deg: f64,
    },
    /// Seeded value noise: heights uniform in ±amplitude/2 on a lattice
    /// `wavelength_m` apart, smoothly interpolated, sampled every
    /// [`ROUGH_SAMPLE_M`] into a heightfield [`ROUGH_HALF_SIZE_M`] around
    /// the origin (flat beyond).
    Rough {
        amplitude_m: f64,
        wavelength_m: f64,
        seed: u64,
    },
}

/// The rough ground's sample spacing, m: a fifth of the foot's 2 cm
/// diameter, so the foot meets the shape and not its facets.
pub const ROUGH_SAMPLE_M: f64 = 0.004;
/// Half the side of the rough ground's square, m: five cycles of the
/// longest shipped stride stay well inside it.
pub const ROUGH_HALF_SIZE_M: f64 = 0.6;

/// Something the trunk carries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    pub mass_kg: f64,
    /// From the trunk's centre, in trunk axes (x across, y along, z up), m.
    pub position_m: [f64; 3],
}

/// How a servo of the plant departs from the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// Its torque limit is `share` of the stall torque.
    Weak { share: f64 },
    /// Its P gain is `share` of the robot file's.
    Compliant { share: f64 },
    /// Free play: within ±half of `rad` of its goal the motor gives no torque.
    Backlash { rad: f64 },
    /// No torque at all: the joint swings free within its limits.
    Limp,
    /// Held at its stance angle whatever it is told.
    Locked,
}

/// A fault of one joint of one leg (0–5, joints 0 coxa, 1 femur, 2 tibia).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    pub leg: usize,
    pub joint: usize,
    pub kind: FaultKind,
}

/// The plant's IMU as it departs from a perfect one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImuError {
    /// Constant offsets of roll and pitch, degrees.
    pub bias_deg: [f64; 2],
    /// Standard deviation of each reading's noise, degrees.
    pub noise_deg: f64,
    pub seed: u64,
}

/// A world: ground, friction, payload, plant faults and the plant's IMU.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub name: String,
    pub ground: Ground,
    /// Foot–ground friction, replacing the gait's `friction` when set.
    pub friction: Option<f64>,
    pub payload: Option<Payload>,
    pub faults: Vec<Fault>,
    /// Whether runs in this world put a plant beside the model (as `--plant`).
    pub plant: bool,
    pub imu: ImuError,
}

impl Default for World {
    fn default() -> Self {
        World::flat()
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WorldFile {
    name: Option<String>,
    #[serde(default)]
    plant: bool,
    ground: Option<GroundFile>,
    payload: Option<PayloadFile>,
    #[serde(default)]
    fault: Vec<FaultFile>,
    imu: Option<ImuFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ImuFile {
    #[serde(default, deserialize_with = "crate::input::toml::exactly")]
    bias_deg: [f64; 2],
    #[serde(default)]
    noise_deg: f64,
    #[serde(default)]
    seed: u64,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct GroundFile {
    #[serde(default = "flat_kind")]
    kind: String,
    friction: Option<f64>,
    angle_deg: Option<f64>,
    direction_deg: Option<f64>,
    height_m: Option<f64>,
    depth_m: Option<f64>,
    start_m: Option<f64>,
    count: Option<u32>,
    amplitude_m: Option<f64>,
    wavelength_m: Option<f64>,
    seed: Option<u64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PayloadFile {
    mass_kg: f64,
    #[serde(deserialize_with = "crate::input::toml::exactly")]
    position_m: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FaultFile {
    leg: i64,
    joint: Option<String>,
    kind: String,
    torque_share: Option<f64>,
    kp_share: Option<f64>,
    backlash_deg: Option<f64>,
}

fn flat_kind() -> String {
    "flat".into()
}

type Problem = (String, String);

fn problem(field: impl Into<String>, text: impl Into<String>) -> Problem {
    (field.into(), text.into())
}

/// `value` if it lies in [lo, hi] (and is finite), else a problem of `field`.
fn within(field: &str, value: Option<f64>, lo: f64, hi: f64, unit: &str) -> Result<f64, Problem> {
    let v = value.ok_or_else(|| problem(field, "is missing"))?;
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(problem(
            field,
            format!(
                "is {}; it must be from {lo} to {hi}{unit}",
                crate::number::readable(v)
            ),
        ))
    }
}

const GROUND_KINDS: &str = "`flat`, `slope`, `steps` or `rough`";
const FAULT_KINDS: &str = "`weak`, `compliant`, `backlash`, `limp` or `locked`";
const JOINTS: [&str; 3] = ["coxa", "femur", "tibia"];

impl GroundFile {
    /// The fields this file sets, by name.
    fn set_fields(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        let opt = [
            ("angle_deg", self.angle_deg.is_some()),
            ("direction_deg", self.direction_deg.is_some()),
            ("height_m", self.height_m.is_some()),
            ("depth_m", self.depth_m.is_some()),
            ("start_m", self.start_m.is_some()),
            ("count", self.count.is_some()),
            ("amplitude_m", self.amplitude_m.is_some()),
            ("wavelength_m", self.wavelength_m.is_some()),
            ("seed", self.seed.is_some()),
        ];
        for (name, set) in opt {
            if set {
                v.push(name);
            }
        }
        v
    }

    fn ground(&self) -> Result<Ground, Problem> {
        let (ground, allowed): (Ground, &[&str]) = match self.kind.as_str() {
            "flat" => (Ground::Flat, &[]),
            "slope" => (
                Ground::Slope {
                    angle_deg: within("ground.angle_deg", self.angle_deg, -30.0, 30.0, " deg")?,
                    direction_deg: self.direction(90.0)?,
                },
                &["angle_deg", "direction_deg"],
            ),
            "steps" => (
                Ground::Steps {
                    height_m: within("ground.height_m", self.height_m, 0.001, 0.1, " m")?,
                    depth_m: within("ground.depth_m", self.depth_m, 0.01, 10.0, " m")?,
                    start_m: within("ground.start_m", self.start_m, 0.0, 10.0, " m")?,
                    count: match self.count {
                        Some(n @ 1..=100) => n,
                        Some(n) => {
                            return Err(problem(
                                "ground.count",
                                format!("is {n}; it must be from 1 to 100"),
                            ))
                        }
                        None => return Err(problem("ground.count", "is missing")),
                    },
                    direction_deg: self.direction(90.0)?,
                },
                &["height_m", "depth_m", "start_m", "count", "direction_deg"],
            ),
            "rough" => (
                Ground::Rough {
                    amplitude_m: within("ground.amplitude_m", self.amplitude_m, 0.0, 0.1, " m")?,
                    wavelength_m: within(
                        "ground.wavelength_m",
                        self.wavelength_m,
                        2.0 * ROUGH_SAMPLE_M,
                        1.0,
                        " m",
                    )?,
                    seed: match self.seed {
                        None => 1,
                        Some(0) => {
                            return Err(problem(
                                "ground.seed",
                                "is 0; seeds start at 1 (`--set seed=0` keeps the file's)",
                            ))
                        }
                        Some(n) => n,
                    },
                },
                &["amplitude_m", "wavelength_m", "seed"],
            ),
            other => {
                return Err(problem(
                    "ground.kind",
                    format!("`{other}` is not a kind of ground; it is one of {GROUND_KINDS}"),
                ))
            }
        };
        if let Some(extra) = self.set_fields().into_iter().find(|f| !allowed.contains(f)) {
            return Err(problem(
                format!("ground.{extra}"),
                format!("is not a field of `{}` ground", self.kind),
            ));
        }
        Ok(ground)
    }

    fn direction(&self, default: f64) -> Result<f64, Problem> {
        within(
            "ground.direction_deg",
            Some(self.direction_deg.unwrap_or(default)),
            -360.0,
            360.0,
            " deg",
        )
    }
}

impl FaultFile {
    /// The faults this entry makes (one per joint it names), or its problem.
    fn faults(&self, k: usize, out: &mut Vec<Fault>) -> Result<(), Problem> {
        let at = |f: &str| format!("fault[{k}].{f}");
        if !(1..=LEGS as i64).contains(&self.leg) {
            return Err(problem(
                at("leg"),
                format!("is {}; legs are numbered 1 to 6", self.leg),
            ));
        }
        let joints: Vec<usize> = match self.joint.as_deref() {
            None | Some("all") => vec![0, 1, 2],
            Some(j) => match JOINTS.iter().position(|n| *n == j) {
                Some(i) => vec![i],
                None => {
                    return Err(problem(
                        at("joint"),
                        format!("`{j}` is not a joint; it is `coxa`, `femur`, `tibia` or `all`"),
                    ))
                }
            },
        };
        let share = |name: &str, v: Option<f64>| within(&at(name), v, 0.0, 1.0, "");
        let (kind, field): (FaultKind, Option<&str>) = match self.kind.as_str() {
            "weak" => (
                FaultKind::Weak {
                    share: share("torque_share", self.torque_share)?,
                },
                Some("torque_share"),
            ),
            "compliant" => (
                FaultKind::Compliant {
                    share: share("kp_share", self.kp_share)?,
                },
                Some("kp_share"),
            ),
            "backlash" => (
                FaultKind::Backlash {
                    rad: within(&at("backlash_deg"), self.backlash_deg, 0.0, 30.0, " deg")?
                        .to_radians(),
                },
                Some("backlash_deg"),
            ),
            "limp" => (FaultKind::Limp, None),
            "locked" => (FaultKind::Locked, None),
            other => {
                return Err(problem(
                    at("kind"),
                    format!("`{other}` is not a fault; it is one of {FAULT_KINDS}"),
                ))
            }
        };
        for (name, set) in [
            ("torque_share", self.torque_share.is_some()),
            ("kp_share", self.kp_share.is_some()),
            ("backlash_deg", self.backlash_deg.is_some()),
        ] {
            if set && Some(name) != field {
                return Err(problem(
                    at(name),
                    format!("is not a field of a `{}` fault", self.kind),
                ));
            }
        }
        let leg = (self.leg - 1) as usize;
        for joint in joints {
            if out.iter().any(|f| f.leg == leg && f.joint == joint) {
                return Err(problem(
                    at("joint"),
                    format!("leg {}'s {} has a fault already", self.leg, JOINTS[joint]),
                ));
            }
            out.push(Fault { leg, joint, kind });
        }
        Ok(())
    }
}

impl World {
    /// The flat floor, nothing carried, no faults.
    pub fn flat() -> World {
        World {
            name: "flat".into(),
            ground: Ground::Flat,
            friction: None,
            payload: None,
            faults: Vec::new(),
            plant: false,
            imu: ImuError::default(),
        }
    }

    pub fn load(path: &Path) -> Result<World, DescriptionError> {
        let text = read_toml_text(path)
            .map_err(|problem| DescriptionError::whole(FileKind::World, path.into(), problem))?;
        World::from_toml_str(&text, path)
    }

    /// Parses and validates TOML text; `path` names the file in errors and
    /// gives the world its name when the file has none.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<World, DescriptionError> {
        let err = |(location, field, problem): TomlProblem| DescriptionError {
            kind: FileKind::World,
            file: path.to_path_buf(),
            location,
            field,
            problem,
        };
        let file: WorldFile = from_toml(text).map_err(err)?;
        World::validate(file, path)
            .map_err(|(field, problem)| err((locate(text, &field), field, problem)))
    }

    fn validate(file: WorldFile, path: &Path) -> Result<World, Problem> {
        let ground_file = file.ground.unwrap_or(GroundFile {
            kind: "flat".into(),
            ..GroundFile::default()
        });
        let ground = ground_file.ground()?;
        let friction = match ground_file.friction {
            None => None,
            Some(f) => Some(within("ground.friction", Some(f), 0.0, 10.0, "")?),
        };
        let payload = match file.payload {
            None => None,
            Some(p) => {
                let mass_kg = within("payload.mass_kg", Some(p.mass_kg), 0.0, 10.0, " kg")?;
                for (i, c) in p.position_m.iter().enumerate() {
                    within(
                        &format!("payload.position_m[{i}]"),
                        Some(*c),
                        -0.5,
                        0.5,
                        " m",
                    )?;
                }
                Some(Payload {
                    mass_kg,
                    position_m: p.position_m,
                })
            }
        };
        let mut faults = Vec::new();
        for (k, f) in file.fault.iter().enumerate() {
            f.faults(k, &mut faults)?;
        }
        let imu = match file.imu {
            None => ImuError::default(),
            Some(i) => {
                for (k, b) in i.bias_deg.iter().enumerate() {
                    within(&format!("imu.bias_deg[{k}]"), Some(*b), -20.0, 20.0, " deg")?;
                }
                ImuError {
                    bias_deg: i.bias_deg,
                    noise_deg: within("imu.noise_deg", Some(i.noise_deg), 0.0, 10.0, " deg")?,
                    seed: i.seed,
                }
            }
        };
        let name = file.name.unwrap_or_else(|| {
            path.file_stem()
                .map_or("world".into(), |s| s.to_string_lossy().into_owned())
        });
        Ok(World {
            name,
            ground,
            friction,
            payload,
            faults,
            plant: file.plant,
            imu,
        })
    }

    /// Whether the ground is rough (the `seed` setting changes it).
    pub fn is_rough(&self) -> bool {
        matches!(self.ground, Ground::Rough { .. })
    }

    /// The same world with the rough ground's seed replaced (the `seed`
    /// setting; 0 keeps the file's).
    pub fn with_seed(&self, seed: u64) -> World {
        let mut w = self.clone();
        if let Ground::Rough { seed: s, .. } = &mut w.ground {
            if seed != 0 {
                *s = seed;
            }
        }
        w
    }

    /// The ground's height at (x, y), m.
    pub fn height(&self, x: f64, y: f64) -> f64 {
        match self.ground {
            Ground::Flat => 0.0,
            Ground::Slope {
                angle_deg,
                direction_deg,
            } => {
                let d = direction_deg.to_radians();
                angle_deg.to_radians().tan() * (x * d.cos() + y * d.sin())
            }
            Ground::Steps {
                height_m,
                depth_m,
                start_m,
                count,
                direction_deg,
            } => {
                let d = direction_deg.to_radians();
                let u = x * d.cos() + y * d.sin();
                let k = ((u - start_m) / depth_m).floor() + 1.0;
                height_m * k.clamp(0.0, f64::from(count))
            }
            Ground::Rough {
                amplitude_m,
                wavelength_m,
                seed,
            } => {
                if x.abs() > ROUGH_HALF_SIZE_M || y.abs() > ROUGH_HALF_SIZE_M {
                    return 0.0;
                }
                rough_height(x, y, amplitude_m, wavelength_m, seed)
            }
        }
    }

    /// The faults of leg `leg` (0–5), per joint.
    pub fn leg_faults(&self, leg: usize) -> [Option<FaultKind>; 3] {
        let mut out = [None; 3];
        for f in self.faults.iter().filter(|f| f.leg == leg) {
            out[f.joint] = Some(f.kind);
        }
        out
    }
}

/// SplitMix64: a well-mixed 64-bit hash of `x` (Steele, Lea and Flood 2014).
pub(crate) fn splitmix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// The lattice value at (i, j): uniform in [−0.5, 0.5).
fn lattice(i: i64, j: i64, seed: u64) -> f64 {
    let h = splitmix(seed ^ splitmix((i as u64) ^ splitmix(j as u64)));
    (h >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

fn rough_height(x: f64, y: f64, amplitude: f64, wavelength: f64, seed: u64) -> f64 {
    let (u, v) = (x / wavelength, y / wavelength);
    let (i, j) = (u.floor(), v.floor());
    let smooth = |t: f64| t * t * (3.0 - 2.0 * t);
    let (fu, fv) = (smooth(u - i), smooth(v - j));
    let (i, j) = (i as i64, j as i64);
    let a = lattice(i, j, seed) * (1.0 - fu) + lattice(i + 1, j, seed) * fu;
    let b = lattice(i, j + 1, seed) * (1.0 - fu) + lattice(i + 1, j + 1, seed) * fu;
    amplitude * (a * (1.0 - fv) + b * fv)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<World, DescriptionError> {
        World::from_toml_str(text, Path::new("w.toml"))
    }

    fn problem_of(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    #[test]
    fn an_empty_file_is_the_flat_world_named_after_the_file() {
        let w = parse("").unwrap();
        assert_eq!(w.name, "w");
        assert!(w.ground == Ground::Flat && w.payload.is_none() && w.faults.is_empty());
    }

    #[test]
    fn a_slope_rises_towards_its_direction() {
        let w = parse("[ground]\nkind = \"slope\"\nangle_deg = 8.0\n").unwrap();
        let rise = 8f64.to_radians().tan();
        assert!((w.height(0.0, 1.0) - rise).abs() < 1e-12);
        assert!(w.height(1.0, 0.0).abs() < 1e-12, "90 deg is forward (+y)");
    }

    #[test]
    fn steps_rise_one_height_per_depth_from_their_start() {
        let w = parse(
            "[ground]\nkind = \"steps\"\nheight_m = 0.02\ndepth_m = 0.1\nstart_m = 0.05\ncount = 3\n",
        )
        .unwrap();
        let at = |y: f64| w.height(0.0, y);
        assert_eq!(at(0.0), 0.0);
        assert_eq!(at(0.049), 0.0);
        assert_eq!(at(0.051), 0.02);
        assert_eq!(at(0.16), 0.04);
        assert_eq!(at(0.26), 0.06);
        assert_eq!(at(5.0), 0.06, "the last step is a landing");
    }

    /// Rough ground stays within ±amplitude/2, changes with the seed, and
    /// repeats for the same one.
    #[test]
    fn rough_ground_is_bounded_and_seeded() {
        let w = parse(
            "[ground]\nkind = \"rough\"\namplitude_m = 0.01\nwavelength_m = 0.05\nseed = 7\n",
        )
        .unwrap();
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for i in -50..50 {
            for j in -50..50 {
                let h = w.height(i as f64 * 0.0123, j as f64 * 0.0071);
                lo = lo.min(h);
                hi = hi.max(h);
            }
        }
        assert!(lo >= -0.005 && hi <= 0.005, "{lo} {hi}");
        assert!(hi - lo > 0.006, "it is rough: {lo} .. {hi}");
        let again = w.with_seed(0);
        assert_eq!(again.height(0.11, 0.07), w.height(0.11, 0.07));
        let other = w.with_seed(8);
        assert_ne!(other.height(0.11, 0.07), w.height(0.11, 0.07));
    }

    #[test]
    fn faults_name_their_leg_and_joints() {
        let w = parse(
            "[[fault]]\nleg = 2\njoint = \"femur\"\nkind = \"weak\"\ntorque_share = 0.3\n\
             [[fault]]\nleg = 5\nkind = \"limp\"\n",
        )
        .unwrap();
        assert_eq!(
            w.leg_faults(1),
            [None, Some(FaultKind::Weak { share: 0.3 }), None]
        );
        assert_eq!(w.leg_faults(4), [Some(FaultKind::Limp); 3]);
        assert_eq!(w.leg_faults(0), [None; 3]);
    }

    #[test]
    fn a_world_may_ask_for_a_plant_with_an_imu_of_its_own() {
        let w = parse("plant = true\n[imu]\nbias_deg = [0.5, -1.0]\nnoise_deg = 0.2\nseed = 3\n")
            .unwrap();
        assert!(w.plant);
        assert_eq!(
            w.imu,
            ImuError {
                bias_deg: [0.5, -1.0],
                noise_deg: 0.2,
                seed: 3
            }
        );
        assert!(!parse("").unwrap().plant);
        assert!(problem_of("[imu]\nnoise_deg = 20.0\n").contains("field `imu.noise_deg`: is 20"));
    }

    #[test]
    fn bad_worlds_name_the_field_and_the_problem() {
        for (text, says) in [
            ("[ground]\nkind = \"ice\"\n", "field `ground.kind`: `ice` is not a kind of ground"),
            ("[ground]\nkind = \"slope\"\n", "field `ground.angle_deg`: is missing"),
            ("[ground]\nkind = \"slope\"\nangle_deg = 45.0\n", "is 45; it must be from -30 to 30 deg"),
            ("[ground]\nkind = \"flat\"\nangle_deg = 5.0\n", "field `ground.angle_deg`: is not a field of `flat` ground"),
            ("[ground]\nkind = \"steps\"\nheight_m = 0.02\ndepth_m = 0.1\nstart_m = 0.0\ncount = 0\n", "field `ground.count`: is 0"),
            ("[[fault]]\nleg = 7\nkind = \"limp\"\n", "w.toml:2:1: field `fault[0].leg`: is 7; legs are numbered 1 to 6"),
            ("[[fault]]\nleg = 1\nkind = \"limp\"\n[[fault]]\n  leg = 8\nkind = \"limp\"\n", "w.toml:5:3: field `fault[1].leg`: is 8"),
            ("name = \"x\"\n\n[ground]\nkind = \"slope\"\nangle_deg = 45.0\n", "w.toml:5:1: field `ground.angle_deg`: is 45"),
            ("[[fault]]\nleg = 1\nkind = \"weak\"\n", "field `fault[0].torque_share`: is missing"),
            ("[[fault]]\nleg = 1\nkind = \"limp\"\ntorque_share = 0.5\n", "is not a field of a `limp` fault"),
            ("[[fault]]\nleg = 1\njoint = \"knee\"\nkind = \"limp\"\n", "`knee` is not a joint"),
            ("[[fault]]\nleg = 1\nkind = \"limp\"\n[[fault]]\nleg = 1\njoint = \"tibia\"\nkind = \"locked\"\n", "leg 1's tibia has a fault already"),
            ("[payload]\nmass_kg = -1.0\nposition_m = [0.0, 0.0, 0.0]\n", "field `payload.mass_kg`: is -1"),
            ("gravity = 3\n", "unknown field `gravity`"),
            ("[ground]\nkind = \"slope\"\nangle_deg = \"steep\"\n", "w.toml:3:13: field `ground.angle_deg`"),
        ] {
            let e = problem_of(text);
            assert!(e.starts_with("world file w.toml"), "{e}");
            assert!(e.contains(says), "{text:?}: {e}");
        }
    }
}
