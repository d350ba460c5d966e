//! The one clock both processes stamp samples with: `CLOCK_MONOTONIC`, in nanoseconds.
//!
//! Both processes read the same system-wide clock, so a difference of stamps taken in two
//! processes is a true one-way latency.

/// `CLOCK_MONOTONIC` now, ns. Real-time safe: a vDSO call, no syscall, no allocation.
#[inline]
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// CPU time this process has used so far (all its threads), ns: `CLOCK_PROCESS_CPUTIME_ID`,
/// the same figure `/proc/PID/stat` reports as utime + stime, at nanosecond resolution.
pub fn process_cpu_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid, writable timespec; the process CPU clock always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Wall and CPU time of a stretch of work, started with [`LoopClock::start`].
#[derive(Debug, Clone, Copy)]
pub struct LoopClock {
    wall_ns: u64,
    cpu_ns: u64,
}

impl LoopClock {
    /// Starts measuring.
    pub fn start() -> Self {
        Self { wall_ns: monotonic_ns(), cpu_ns: process_cpu_ns() }
    }

    /// (wall, process CPU) since the start, s.
    pub fn elapsed_s(&self) -> (f64, f64) {
        ((monotonic_ns() - self.wall_ns) as f64 / 1e9, (process_cpu_ns() - self.cpu_ns) as f64 / 1e9)
    }
}

/// Sleeps until `CLOCK_MONOTONIC` reaches `deadline_ns` (absolute, so periods do not drift),
/// resuming after signal interruptions. Returns at once if the deadline has passed.
pub fn sleep_until_ns(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: `ts` is a valid timespec; a null remainder is allowed with TIMER_ABSTIME.
        let rc =
            unsafe { libc::clock_nanosleep(libc::CLOCK_MONOTONIC, libc::TIMER_ABSTIME, &ts, std::ptr::null_mut()) };
        if rc != libc::EINTR {
            return;
        }
        if crate::shutdown::requested() {
            return;
        }
    }
}

/// Sleeps until `lead_ns` before `deadline_ns`, then spins to it: wakes on time even where the
/// kernel's wake-up of an idle CPU is slow. Returns at once if the deadline has passed.
pub fn sleep_then_spin_until_ns(deadline_ns: u64, lead_ns: u64) {
    sleep_until_ns(deadline_ns.saturating_sub(lead_ns));
    while monotonic_ns() < deadline_ns {
        std::hint::spin_loop();
    }
}

/// How late timed sleeps wake up on this machine, learnt as they happen, so that sleeps meant
/// to end before a spin window can start that much earlier. On a VM a halted vCPU can take far
/// longer to wake than a fixed spin lead covers (`docs/real-time.md`, "Open questions").
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WakeLatency {
    /// Exponentially weighted mean of observed oversleep, ns (weight 1/8 per sample).
    mean_ns: u64,
}

/// Cap on the learnt oversleep, ns: beyond this a wake-up was a stall, not a habit.
const MAX_LEARNT_OVERSLEEP_NS: u64 = 500_000;

impl WakeLatency {
    /// The current estimate, ns.
    pub fn estimate_ns(&self) -> u64 {
        self.mean_ns
    }

    /// Records that a sleep aimed at `target_ns` returned at `woke_ns`.
    #[inline]
    pub fn observe(&mut self, target_ns: u64, woke_ns: u64) {
        let late = woke_ns.saturating_sub(target_ns).min(MAX_LEARNT_OVERSLEEP_NS) as i64;
        let mean = self.mean_ns as i64;
        self.mean_ns = (mean + (late - mean) / 8).max(0) as u64;
    }

    /// [`sleep_then_spin_until_ns`] with the sleep ending `lead_ns` plus the learnt oversleep
    /// before the deadline.
    pub fn sleep_then_spin_until_ns(&mut self, deadline_ns: u64, lead_ns: u64) {
        self.sleep_then_spin_until_ns_then(deadline_ns, lead_ns, || {});
    }

    /// [`sleep_then_spin_until_ns`](Self::sleep_then_spin_until_ns), calling `on_spin` once
    /// between the sleep and the spin: the place to prepare what is due at the deadline.
    pub fn sleep_then_spin_until_ns_then(&mut self, deadline_ns: u64, lead_ns: u64, on_spin: impl FnOnce()) {
        let target = deadline_ns.saturating_sub(lead_ns + self.mean_ns);
        if target > monotonic_ns() {
            sleep_until_ns(target);
            self.observe(target, monotonic_ns());
        }
        on_spin();
        while monotonic_ns() < deadline_ns {
            std::hint::spin_loop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_is_monotonic_and_an_absolute_sleep_reaches_its_deadline() {
        let a = monotonic_ns();
        let deadline = a + 2_000_000;
        sleep_until_ns(deadline);
        let b = monotonic_ns();
        assert!(b >= deadline, "woke {} ns early", deadline - b);
        sleep_until_ns(a); // in the past: returns at once
        assert!(monotonic_ns() >= b);
        let c = monotonic_ns() + 1_000_000;
        sleep_then_spin_until_ns(c, 200_000);
        assert!(monotonic_ns() >= c);
        let mut wake = WakeLatency::default();
        let d = monotonic_ns() + 1_000_000;
        wake.sleep_then_spin_until_ns(d, 100_000);
        assert!(monotonic_ns() >= d);
    }

    #[test]
    fn the_learnt_oversleep_follows_observations_and_ignores_stalls() {
        let mut w = WakeLatency::default();
        for _ in 0..100 {
            w.observe(1_000, 1_000 + 160_000);
        }
        assert!((w.estimate_ns() as i64 - 160_000).abs() < 2_000, "{}", w.estimate_ns());
        w.observe(0, 10_000_000_000);
        assert!(w.estimate_ns() <= 160_000 + MAX_LEARNT_OVERSLEEP_NS / 8);
        for _ in 0..200 {
            w.observe(5, 0); // woke early (by an event): counts as no oversleep
        }
        assert!(w.estimate_ns() < 1_000);
    }
}
