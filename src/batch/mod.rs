//! Many runs, one table: each run is a child `gait run --json` (ODE keeps
//! global state, so simulations in one process take turns, while processes
//! run side by side). `child` is the protocol between the parent and its
//! children; compare, sweep, converge and optimize are built on it.

pub mod child;
pub mod compare;
pub mod converge;
pub mod launch;
pub mod optimize;
pub mod plan;
pub mod search;
pub mod sweep;
