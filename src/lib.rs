//! gaitscript: a gait scripting interpreter for six-legged robots, balanced
//! by an ODE model running alongside the walk. See the README for the
//! architecture; the unsafe code lives in the `ode` and `ode-sys` crates.
#![forbid(unsafe_code)]

pub mod batch;
pub mod cli;
pub mod control;
pub mod drive;
pub mod engine;
pub mod error;
pub mod geometry;
pub mod hw;
pub mod import;
pub mod input;
pub mod interrupt;
pub mod lang;
pub mod metrics;
pub mod number;
pub mod repl;
pub mod report;
pub mod rig;
pub mod robot;
pub mod run;
pub mod seam;
pub mod sim;
pub mod term;
pub mod world;

pub use error::Error;
