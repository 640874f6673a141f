//! Ctrl-C and SIGTERM: one flag for the whole process, set by the signal and
//! read at the end of each control period (the engine), before each servo's
//! start-up write (robot mode), and between evaluations (optimize). A run
//! that sees it stops there, keeps what it did, and exits 130.

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C or SIGTERM once [`catch`] is called; a child run also sets it
/// when its parent goes away ([`watch_parent`]).
pub static STOP: AtomicBool = AtomicBool::new(false);

/// Makes Ctrl-C and SIGTERM set [`STOP`] instead of ending the process. A
/// second call keeps the first handler.
pub fn catch() {
    let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst));
}

/// Whether a stop was asked for.
pub fn requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// A child run of compare, sweep, converge or optimize: its parent holds the
/// other end of its standard input and never writes to it, so the read ends
/// when the parent ends, however it ended (SIGKILL included), and the run
/// stops as if interrupted.
pub fn watch_parent() {
    std::thread::spawn(|| {
        let mut sink = [0u8; 64];
        let mut stdin = std::io::stdin().lock();
        loop {
            match std::io::Read::read(&mut stdin, &mut sink) {
                Ok(0) | Err(_) => break,
                Ok(_) => {}
            }
        }
        STOP.store(true, Ordering::SeqCst);
    });
}
