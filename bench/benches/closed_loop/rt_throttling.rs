//! The kernel's real-time throttling (`/proc/sys/kernel/sched_rt_runtime_us`): SCHED_FIFO threads
//! may use 950 ms of each second, after which a spinning FIFO loop is stalled for 50 ms. Disabled
//! only when asked (`--disable-rt-throttling`), only as root, and restored when the guard drops.

const KNOB: &str = "/proc/sys/kernel/sched_rt_runtime_us";

/// Restores the previous setting on drop.
pub struct ThrottlingDisabled {
    previous: String,
}

/// Disables RT throttling for the guard's lifetime, or says why it could not.
pub fn disable() -> Result<ThrottlingDisabled, String> {
    let previous = std::fs::read_to_string(KNOB).map_err(|e| format!("cannot read {KNOB}: {e}"))?;
    std::fs::write(KNOB, "-1").map_err(|e| format!("cannot write {KNOB} (needs root): {e}"))?;
    println!("  (RT throttling disabled: {KNOB} = -1, was {})", previous.trim());
    Ok(ThrottlingDisabled { previous })
}

impl Drop for ThrottlingDisabled {
    fn drop(&mut self) {
        match std::fs::write(KNOB, self.previous.trim()) {
            Ok(()) => println!("  (RT throttling restored: {KNOB} = {})", self.previous.trim()),
            Err(e) => eprintln!("warning: could not restore {KNOB} to {}: {e}", self.previous.trim()),
        }
    }
}
