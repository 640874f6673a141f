//! The robot: its description (TOML), leg kinematics, and its ODE model.
pub mod description;
pub mod kinematics;
pub mod model;

pub use description::{JointKind, Robot, RobotError};
pub use kinematics::{LegGeometry, Reach, Unreachable};
pub use model::{Model, SimSettings};
