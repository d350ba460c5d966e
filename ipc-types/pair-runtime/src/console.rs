//! Whole lines to stderr. The plant, the controller and the launcher share one terminal (or one
//! pipe), and `eprintln!` writes a formatted line in several `write` calls when it has several
//! arguments, so lines of two processes interleave mid-line. A line formatted first and written
//! with one `write` (atomic on a pipe up to `PIPE_BUF`, 4096 bytes) stays whole.
//!
//! Not for the 1 kHz path: it allocates and makes a syscall.

use std::io::Write;

/// Writes `args` and a newline to stderr in one `write` call.
pub fn write_line(args: std::fmt::Arguments<'_>) {
    let mut line = args.to_string();
    line.push('\n');
    let _ = std::io::stderr().write_all(line.as_bytes());
}

/// `eprintln!` that writes the whole line at once: see [`write_line`].
#[macro_export]
macro_rules! console_line {
    ($($arg:tt)*) => {
        $crate::console::write_line(format_args!($($arg)*))
    };
}
