//! Child processes that never outlive the program that started them.

use std::os::unix::process::CommandExt;
use std::process::Command;

/// Makes the kernel send `command`'s process SIGTERM when the thread that starts it dies (Linux
/// `PR_SET_PDEATHSIG`), so a killed launcher, sweep or benchmark leaves no pair running. SIGTERM,
/// not SIGKILL: every pair process and the bridge stop cleanly on it and write their records.
pub fn end_with_parent(command: &mut Command) -> &mut Command {
    // SAFETY: `pre_exec` runs the closure in the forked child before exec, where only
    // async-signal-safe calls are allowed; it calls only `prctl`, which is, and it reads no
    // memory of the parent (its arguments are constants).
    unsafe {
        command.pre_exec(|| {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM as libc::c_ulong, 0, 0, 0) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        })
    }
}
