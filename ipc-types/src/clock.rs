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
    }
}
