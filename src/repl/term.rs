//! Writing to the terminal. A session appends what it prints to a `String`;
//! the driver writes it out after each input. A closed stdout (`gait repl |
//! head`) is not an error: the output is dropped, never a panic.

use std::io::Write;

/// Writes `out` to stdout, flushes, and empties `out`.
pub fn flush(out: &mut String) {
    let mut stdout = std::io::stdout().lock();
    let _ = stdout.write_all(out.as_bytes());
    let _ = stdout.flush();
    out.clear();
}

/// Writes `error: MSG` to stderr; a closed stderr drops it.
pub fn error(msg: impl std::fmt::Display) {
    let mut stderr = std::io::stderr().lock();
    let _ = writeln!(stderr, "error: {msg}");
}
