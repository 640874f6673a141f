//! The simulation: the robot's ODE model (what the controller reasons on,
//! and what a plant stands in the world with), the plant beside the model
//! (in process, or behind the emulated wire), and `gait stand`.

pub mod bench;
pub mod model;
pub mod plant;
pub mod servo;
pub mod stand;

pub use model::{fall_of, Model, SimSettings, Work};
