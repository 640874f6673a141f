//! Every integration test in one binary: one link instead of fourteen, and
//! the tests of all modules share the test harness's threads. `no_alloc`
//! stays a binary of its own (it installs a counting global allocator).
#![allow(dead_code)]

mod common;

mod baselines;
mod calibrate;
mod diagnostics;
mod docs;
mod drive;
mod duty;
mod families;
mod import;
mod imu;
mod interrupt;
mod lang_bugs;
mod launcher;
mod memory;
mod optimize;
mod outputs;
mod pendulum;
mod per_leg;
mod phase_tables;
mod physics;
mod profile;
mod program;
mod repl;
mod repl_pty;
mod robot_files;
mod robot_mode;
mod robot_pwm;
mod robustness;
mod sdk;
mod soak;
mod stand;
mod sweep;
mod urdf;
mod view;
mod walk;
mod worlds;
