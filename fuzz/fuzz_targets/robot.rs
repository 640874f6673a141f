//! Feeds arbitrary bytes to the robot file reader, as `--robot FILE.toml`
//! reads them: at most `limit::TOML` bytes of UTF-8 (anything else is
//! refused before parsing), parsed and validated. Any panic is a bug; a bad
//! file must be an error. See the README for how to run it.
#![no_main]

use std::path::Path;

use gaitscript::robot::Robot;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() as u64 > gaitscript::input::files::limit::TOML {
        return;
    }
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match Robot::from_toml_str(text, Path::new("fuzz.toml")) {
        Ok(r) => exercise(&r),
        Err(e) => {
            let _ = e.to_string();
        }
    }
});

/// What every run asks of a robot once it is loaded.
fn exercise(r: &Robot) {
    let _ = r.total_mass();
    for n in 1..=6 {
        let _ = r.leg_geometry(n);
        let _ = r.stance_foot(n);
        for j in 0..3 {
            let _ = r.limits_rad(n, j);
        }
    }
}
