//! Feeds arbitrary bytes to the trace reader, as `gait view TRACE.csv`
//! reads them: UTF-8 text (anything else is refused before reading), read
//! back into rows, then the checks and the frames `gait view` makes of
//! them against the default robot on the flat floor. Any panic is a bug; a
//! bad trace must be an error. See the README for how to run it.
#![no_main]

use std::sync::OnceLock;

use gaitscript::report::{trace, view};
use gaitscript::robot::Robot;
use gaitscript::world::World;
use libfuzzer_sys::fuzz_target;

fn robot() -> &'static Robot {
    static ROBOT: OnceLock<Robot> = OnceLock::new();
    ROBOT.get_or_init(Robot::default_hexapod)
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match trace::read(text) {
        Ok(t) if !t.rows.is_empty() => {
            let robot = robot();
            let _ = view::foot_mismatch(&t.rows, robot);
            let _ = view::ground_mismatch(&t.rows, &World::flat(), robot.foot.radius_m);
            let _ = view::period(&t.rows);
            let frames = view::Frames::of(&t.rows);
            let _ = frames.dropped_warning();
        }
        Ok(_) => {}
        Err(e) => {
            let _ = e.problem.len();
        }
    }
});
