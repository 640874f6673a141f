//! Feeds arbitrary bytes to the URDF import, as `--robot FILE.urdf` reads
//! it: the bytes up to the first NUL are the URDF, those after it (if there
//! is a NUL) the text of its overlay (`FILE.overlay.toml`). Each must be
//! UTF-8 within its file's size limit, as the reader refuses anything else
//! before parsing. Any panic is a bug; a bad file must be an error. See the
//! README for how to run it.
#![no_main]

use std::path::Path;

use gaitscript::input::files::limit;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (urdf, overlay) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    if urdf.len() as u64 > limit::URDF || overlay.is_some_and(|o| o.len() as u64 > limit::TOML) {
        return;
    }
    let Ok(urdf) = std::str::from_utf8(urdf) else {
        return;
    };
    let overlay = match overlay.map(std::str::from_utf8) {
        None => None,
        Some(Ok(o)) => Some((Path::new("fuzz.overlay.toml"), o)),
        Some(Err(_)) => return,
    };
    match gaitscript::import::from_urdf_str(urdf, Path::new("fuzz.urdf"), overlay) {
        Ok((robot, _toml, _notes)) => {
            let _ = robot.total_mass();
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
