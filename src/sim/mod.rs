//! The simulation: the robot's ODE model (what the controller reasons on,
//! and what a plant stands in the world with), the plant beside the model
//! (in process, or behind the emulated wire), and `gait stand`.

pub mod bench;
mod ground;
pub mod imu;
pub mod model;
pub mod plant;
pub mod servo_row;
pub mod stand;

pub use model::{fall_of, Model, SimSettings, Work};
