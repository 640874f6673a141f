//! Feeds arbitrary bytes to the world file reader, as `--world FILE.toml`
//! reads them: at most `limit::TOML` bytes of UTF-8 (anything else is
//! refused before parsing), parsed and validated. Any panic is a bug; a bad
//! file must be an error. See the README for how to run it.
#![no_main]

use std::path::Path;

use gaitscript::world::World;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() as u64 > gaitscript::input::files::limit::TOML {
        return;
    }
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match World::from_toml_str(text, Path::new("fuzz.toml")) {
        Ok(w) => {
            // What a walk asks of a world first: its ground's heights.
            for (x, y) in [(0.0, 0.0), (0.3, -0.2), (-1.0, 2.0)] {
                let _ = w.height(x, y);
            }
            for leg in 0..6 {
                let _ = w.leg_faults(leg);
            }
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
