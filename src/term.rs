//! Writing to stdout and stderr without panicking when either is closed.
//! `println!` and `eprintln!` panic when the write fails ("failed printing
//! to stderr: Broken pipe", exit 101), which `gait sweep 2>&1 | head` does
//! once `head` has its lines. A message nobody can read any more is not an
//! error, so these macros drop a failed write and the command goes on to
//! its own exit code.

use std::io::Write;

/// Writes to stdout; a failed write (a closed pipe) is dropped.
pub fn out_fmt(args: std::fmt::Arguments<'_>) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_fmt(args).and_then(|()| out.flush());
}

/// Writes to stderr; a failed write (a closed pipe) is dropped.
pub fn err_fmt(args: std::fmt::Arguments<'_>) {
    let _ = std::io::stderr().lock().write_fmt(args);
}

/// `print!` that never panics: see [`crate::term`].
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => { $crate::term::out_fmt(format_args!($($arg)*)) };
}

/// `println!` that never panics: see [`crate::term`].
#[macro_export]
macro_rules! outln {
    () => { $crate::term::out_fmt(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::term::out_fmt(format_args!("{}\n", format_args!($($arg)*))) };
}

/// `eprint!` that never panics: see [`crate::term`].
#[macro_export]
macro_rules! err {
    ($($arg:tt)*) => { $crate::term::err_fmt(format_args!($($arg)*)) };
}

/// `eprintln!` that never panics: see [`crate::term`].
#[macro_export]
macro_rules! errln {
    () => { $crate::term::err_fmt(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::term::err_fmt(format_args!("{}\n", format_args!($($arg)*))) };
}
