//! The robot: its description (TOML), leg kinematics, and its ODE model.
pub mod actuator;
pub mod description;
pub mod drive_map;
pub mod kinematics;
pub mod servo;
pub mod servo_map;

pub use description::{JointKind, Robot};
pub use kinematics::{LegGeometry, Reach, Unreachable};

/// The legs of a hexapod, numbered 1–6 clockwise from the front right.
pub const LEGS: usize = 6;

/// Per leg (1–6 as 0–5), the coxa, femur and tibia angles, rad.
pub type JointAngles = [[f64; 3]; LEGS];

/// Standard gravity, m/s²: the model's world and the simulated IMU.
pub const GRAVITY: f64 = 9.81;
