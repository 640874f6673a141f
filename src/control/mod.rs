//! The controllers above the joints: the balance controller (trunk target
//! from the CoG error), the feet's frame a walk plans its footholds in, the
//! swing trajectory of a lifted foot, and contact debouncing. The joint P controllers live with the model
//! (`robot::model`), and the walking schedule with the engine.
pub mod attitude;
pub mod balance;
pub mod contacts;
pub mod frame;
pub mod swing;

pub use balance::Balance;
pub use contacts::Debounce;
pub use frame::Frame;
pub use swing::Swing;
