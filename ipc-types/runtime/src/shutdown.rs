//! SIGINT, SIGTERM and SIGHUP as a flag the 1 kHz loops poll, so Ctrl-C, a `kill` or a closed
//! terminal stops both processes cleanly and each still writes what it recorded.
//!
//! The handler only stores to an atomic (async-signal-safe); no thread is started. iceoryx2's own
//! signal handling is disabled on our nodes so there is one owner of these signals.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    REQUESTED.store(true, Ordering::Relaxed);
}

/// Installs the handler for SIGINT, SIGTERM and SIGHUP (a hang-up of the terminal must not kill
/// the pair before it has written its records). Idempotent.
pub fn install_handler() {
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        // SAFETY: a zeroed sigaction with an `extern "C"` handler that only touches an atomic is
        // a valid disposition; sigaction copies it.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as *const () as libc::sighandler_t;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
}

/// Whether SIGINT, SIGTERM or SIGHUP arrived. Real-time safe: one relaxed atomic load.
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Sets the flag as if a signal had arrived (for orderly stops initiated in-process).
pub fn request() {
    REQUESTED.store(true, Ordering::Relaxed);
}
