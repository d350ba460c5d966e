//! SIGINT, SIGTERM and SIGHUP as a flag the 1 kHz loops poll, so Ctrl-C, a `kill` or a closed
//! terminal stops both processes cleanly and each still writes what it recorded.
//!
//! The handler only stores to an atomic (async-signal-safe); no thread is started. iceoryx2's own
//! signal handling is disabled on our nodes so there is one owner of these signals.
//!
//! A SIGHUP that the process inherited as ignored (`nohup`, or a parent that set `SIG_IGN`) stays
//! ignored: whoever started the run asked for it to outlive the terminal. Ignored signals stay
//! ignored across `exec`, so the launcher's processes inherit the same choice.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    REQUESTED.store(true, Ordering::Relaxed);
}

/// Installs the handler for SIGINT, SIGTERM and SIGHUP (a hang-up of the terminal must not kill
/// the pair before it has written its records), except for a SIGHUP this process inherited as
/// ignored ([`sighup_ignored`]), which stays ignored. Idempotent.
pub fn install_handler() {
    let keep_sighup_ignored = sighup_ignored();
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        if signal == libc::SIGHUP && keep_sighup_ignored {
            continue;
        }
        // SAFETY: `action` is a live local: zeroed (a valid sigaction), with an `extern "C"`
        // handler that only stores to an atomic (async-signal-safe) and an emptied mask;
        // sigaction copies it, and the null old-action pointer asks for nothing back.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as *const () as libc::sighandler_t;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
}

/// Whether SIGHUP is ignored (`SIG_IGN`) in this process now, as `nohup` leaves it. Queried
/// without changing the disposition (a null new action).
pub fn sighup_ignored() -> bool {
    // SAFETY: `current` is a live, writable local (all-zero is a valid sigaction); with a null
    // new action sigaction only writes the current disposition into it.
    unsafe {
        let mut current: libc::sigaction = std::mem::zeroed();
        libc::sigaction(libc::SIGHUP, std::ptr::null(), &mut current) == 0 && current.sa_sigaction == libc::SIG_IGN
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `f` with SIGHUP's disposition set to `to`, then restores all three signals' (so
    /// that Ctrl-C still ends the test binary).
    fn with_sighup(to: libc::sighandler_t, f: impl FnOnce()) {
        let signals = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];
        // SAFETY: `saved`, `slot` and `action` are live locals (all-zero is a valid sigaction);
        // each sigaction call reads its new action (none when null) and writes the old one into
        // a non-null `slot`, and `saved` puts back the three dispositions read first.
        unsafe {
            let mut saved: [libc::sigaction; 3] = std::mem::zeroed();
            for (signal, slot) in signals.iter().zip(saved.iter_mut()) {
                libc::sigaction(*signal, std::ptr::null(), slot);
            }
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = to;
            libc::sigaction(libc::SIGHUP, &action, std::ptr::null_mut());
            f();
            for (signal, slot) in signals.iter().zip(saved.iter()) {
                libc::sigaction(*signal, slot, std::ptr::null_mut());
            }
        }
    }

    fn sighup_disposition() -> libc::sighandler_t {
        // SAFETY: `current` is a live, writable local (all-zero is a valid sigaction); with a null
        // new action sigaction only writes the current disposition into it.
        unsafe {
            let mut current: libc::sigaction = std::mem::zeroed();
            libc::sigaction(libc::SIGHUP, std::ptr::null(), &mut current);
            current.sa_sigaction
        }
    }

    // One test for both cases: signal dispositions are process-wide, so two tests would race.
    #[test]
    fn an_inherited_ignored_sighup_stays_ignored_and_a_default_one_is_handled() {
        with_sighup(libc::SIG_IGN, || {
            assert!(sighup_ignored());
            install_handler();
            assert_eq!(sighup_disposition(), libc::SIG_IGN, "nohup's SIG_IGN was replaced");
        });
        with_sighup(libc::SIG_DFL, || {
            assert!(!sighup_ignored());
            install_handler();
            assert_eq!(sighup_disposition(), on_signal as *const () as libc::sighandler_t);
        });
    }
}
