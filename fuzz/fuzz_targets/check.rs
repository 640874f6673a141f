//! Feeds arbitrary bytes to the whole gait front end (parse, check, compile,
//! verify, render). Any panic is a bug. See the README for how to run it.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let dir = std::env::temp_dir().join("gaitscript-fuzz-empty");
        let _ = std::fs::create_dir_all(&dir);
        if let Ok(a) = gaitscript::lang::analyze_text("fuzz.gait", text, &dir, &Default::default(), &gaitscript::import::load_robot) {
            assert_eq!(a.program.is_some(), a.errors() == 0);
            let _ = a.render();
        }
    }
});
