//! Real-time setup of a 1 kHz process: memory locking, stack prefaulting, timer slack, core
//! pinning and SCHED_FIFO, each applied where permitted.
//!
//! Every step that the system refuses is recorded, and [`RtOutcome::warning`] turns the refusals
//! into one line, so an unprivileged user still runs everything and is told once what they lack.
//!
//! Call [`apply`] after everything the loop touches is allocated and prefaulted and the ports are
//! open: under a finite `RLIMIT_MEMLOCK` only the pages mapped at that moment are locked (see
//! [`memory_lock`]).

pub mod baseline;
pub mod memory_lock;

pub use memory_lock::{LockRefusal, Locked};
use std::fmt;

/// What to apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RtRequest {
    /// Lock the process's pages in RAM (`mlockall`), so no page fault stalls the loop: current
    /// and future pages where no limit applies, current pages where a finite limit covers them
    /// ([`memory_lock::plan`]).
    pub lock_memory: bool,
    /// Bytes of stack to touch up front (with memory locked, they then stay resident).
    pub prefault_stack_bytes: usize,
    /// Pin the calling thread to this CPU.
    pub cpu: Option<usize>,
    /// Run the calling thread under SCHED_FIFO at this priority (1–99).
    pub fifo_priority: Option<u8>,
    /// Set the thread's timer slack to 1 ns (normal threads otherwise wake up to 50 µs late).
    pub tight_timer_slack: bool,
}

impl RtRequest {
    /// Everything on: memory locked, 512 KiB stack prefaulted, pinned to `cpu`, SCHED_FIFO at
    /// `priority`, 1 ns timer slack.
    pub fn full(cpu: usize, priority: u8) -> Self {
        Self {
            lock_memory: true,
            prefault_stack_bytes: 512 * 1024,
            cpu: Some(cpu),
            fifo_priority: Some(priority),
            tight_timer_slack: true,
        }
    }

    /// What a loop process asks for: nothing but the timer slack when `enabled` is false,
    /// everything otherwise, except SCHED_FIFO when `fifo` is false (lockstep runs are batch
    /// computations; a FIFO thread computing flat out would starve the machine).
    pub fn for_loop(enabled: bool, fifo: bool, cpu: usize, priority: u8) -> Self {
        match (enabled, fifo) {
            (false, _) => Self::none(),
            (true, true) => Self::full(cpu, priority),
            (true, false) => Self { fifo_priority: None, ..Self::full(cpu, priority) },
        }
    }

    /// Nothing but the tight timer slack (harmless and unprivileged).
    pub fn none() -> Self {
        Self { lock_memory: false, prefault_stack_bytes: 0, cpu: None, fifo_priority: None, tight_timer_slack: true }
    }
}

/// What each step did: `Ok(description)` or `Err(reason)`; `None` when not requested.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RtOutcome {
    /// mlockall.
    pub lock_memory: Option<Result<Locked, LockRefusal>>,
    /// Core pinning.
    pub pinning: Option<Result<usize, String>>,
    /// SCHED_FIFO.
    pub fifo: Option<Result<u8, String>>,
    /// Timer slack.
    pub timer_slack: Option<Result<(), String>>,
}

impl RtOutcome {
    /// One line naming every refused setting and what to do about it, or `None` if all applied.
    pub fn warning(&self) -> Option<String> {
        let mut refused = Vec::new();
        if let Some(Err(e)) = &self.lock_memory {
            refused.push(format!("memory locking ({e})"));
        }
        if let Some(Err(e)) = &self.pinning {
            refused.push(format!("core pinning ({e})"));
        }
        if let Some(Err(e)) = &self.fifo {
            refused.push(format!("SCHED_FIFO ({e})"));
        }
        if let Some(Err(e)) = &self.timer_slack {
            refused.push(format!("timer slack ({e})"));
        }
        (!refused.is_empty())
            .then(|| format!("warning: real-time settings refused, running without them: {}", refused.join("; ")))
    }
}

impl fmt::Display for RtOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let show = |r: &Option<Result<String, String>>| match r {
            None => "off".to_owned(),
            Some(Ok(s)) => s.clone(),
            Some(Err(_)) => "refused".to_owned(),
        };
        let mlock = self.lock_memory.as_ref().map(|r| {
            r.clone().map_err(|e| e.to_string()).map(|locked| match locked {
                Locked::CurrentAndFuture => "locked".to_owned(),
                Locked::CurrentOnly => "locked (pages mapped at start)".to_owned(),
            })
        });
        let pin = self.pinning.as_ref().map(|r| r.clone().map(|c| format!("cpu {c}")));
        let fifo = self.fifo.as_ref().map(|r| r.clone().map(|p| format!("SCHED_FIFO {p}")));
        write!(f, "memory {}, pinning {}, scheduling {}", show(&mlock), show(&pin), show(&fifo))
    }
}

fn errno_message() -> String {
    std::io::Error::last_os_error().to_string()
}

/// Touches `bytes` of stack so the pages are mapped (and, after mlockall, resident).
#[inline(never)]
fn prefault_stack(bytes: usize) {
    const CHUNK: usize = 64 * 1024;
    fn touch(remaining: usize) {
        let mut buf = [0u8; CHUNK];
        std::hint::black_box(&mut buf);
        if remaining > CHUNK {
            touch(remaining - CHUNK);
        }
    }
    touch(bytes);
}

/// The CPUs the calling thread may run on (its affinity mask, which the processes it starts
/// inherit), in ascending order; `0 .. available_parallelism` if the mask cannot be read.
pub fn allowed_cpus() -> Vec<usize> {
    let mut ids: Vec<usize> = core_affinity::get_core_ids().unwrap_or_default().into_iter().map(|c| c.id).collect();
    if ids.is_empty() {
        ids = (0..std::thread::available_parallelism().map_or(1, |n| n.get())).collect();
    }
    ids.sort_unstable();
    ids
}

/// Applies `request` to the calling thread (memory locking is process-wide).
pub fn apply(request: &RtRequest) -> RtOutcome {
    let mut outcome = RtOutcome::default();
    // The stack first, so that locking current pages covers it.
    if request.prefault_stack_bytes > 0 {
        prefault_stack(request.prefault_stack_bytes);
    }
    if request.lock_memory {
        outcome.lock_memory = Some(memory_lock::lock());
    }
    if request.tight_timer_slack {
        // SAFETY: PR_SET_TIMERSLACK takes an unsigned long value and no pointers.
        let rc = unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong, 0, 0, 0) };
        outcome.timer_slack = Some(if rc == 0 { Ok(()) } else { Err(errno_message()) });
    }
    if let Some(cpu) = request.cpu {
        let available = core_affinity::get_core_ids().unwrap_or_default();
        outcome.pinning = Some(match available.iter().find(|c| c.id == cpu) {
            Some(core) if core_affinity::set_for_current(*core) => Ok(cpu),
            Some(_) => Err(format!("setting the affinity to cpu {cpu} failed")),
            None => Err(format!(
                "cpu {cpu} is not available; allowed: {:?}",
                available.iter().map(|c| c.id).collect::<Vec<_>>()
            )),
        });
    }
    if let Some(priority) = request.fifo_priority {
        use thread_priority::ThreadPriority;
        use thread_priority::unix::{
            RealtimeThreadSchedulePolicy, ThreadSchedulePolicy, set_thread_priority_and_policy, thread_native_id,
        };
        let result = ThreadPriority::try_from(priority).map_err(|e| format!("{e:?}")).and_then(|p| {
            set_thread_priority_and_policy(
                thread_native_id(),
                p,
                ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
            )
            .map_err(|e| match e {
                thread_priority::Error::OS(code) => fifo_refusal(priority, code),
                other => other.to_string(),
            })
        });
        outcome.fifo = Some(result.map(|_| priority));
    }
    outcome
}

/// Why `SCHED_FIFO` at `priority` was refused with OS error `code`, naming the limit in force and
/// how to raise it.
fn fifo_refusal(priority: u8, code: i32) -> String {
    let mut rlim = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: `rlim` is a valid, writable rlimit.
    let limit = if unsafe { libc::getrlimit(libc::RLIMIT_RTPRIO, &mut rlim) } != 0 {
        "unknown".to_owned()
    } else if rlim.rlim_cur == libc::RLIM_INFINITY {
        "unlimited".to_owned()
    } else {
        rlim.rlim_cur.to_string()
    };
    format!(
        "{}; RLIMIT_RTPRIO allows {limit}; run as root, grant CAP_SYS_NICE, or raise it to {priority} with \
         `ulimit -r {priority}` or `rtprio` in /etc/security/limits.conf",
        std::io::Error::from_raw_os_error(code)
    )
}

/// Puts the calling thread back under normal scheduling (`SCHED_OTHER`). Threads inherit their
/// creator's policy, so a helper thread started by a `SCHED_FIFO` loop (a reporter, a writer)
/// calls this first: it must never compete with the loop it serves. Lowering needs no privilege.
pub fn run_at_normal_priority() {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: pid 0 is the calling thread; `param` is a valid sched_param for SCHED_OTHER.
    unsafe { libc::sched_setscheduler(0, libc::SCHED_OTHER, &param) };
}

/// For a helper thread started by the loop's thread (a record writer): normal priority, and
/// every CPU allowed rather than the loop's core, so it never competes with the loop there.
pub fn run_in_background() {
    run_at_normal_priority();
    // SAFETY: a zeroed cpu_set_t is a valid empty set; CPU_SET writes within it; pid 0 is the
    // calling thread and the size passed is the set's size.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        let cpus = libc::sysconf(libc::_SC_NPROCESSORS_ONLN).clamp(1, libc::CPU_SETSIZE as libc::c_long) as usize;
        for cpu in 0..cpus {
            libc::CPU_SET(cpu, &mut set);
        }
        libc::sched_setaffinity(0, size_of::<libc::cpu_set_t>(), &set);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_become_one_warning_line_and_successes_none() {
        let all_ok = RtOutcome {
            lock_memory: Some(Ok(Locked::CurrentAndFuture)),
            pinning: Some(Ok(1)),
            fifo: Some(Ok(80)),
            timer_slack: Some(Ok(())),
        };
        assert_eq!(all_ok.warning(), None);
        assert_eq!(all_ok.to_string(), "memory locked, pinning cpu 1, scheduling SCHED_FIFO 80");
        let refused = RtOutcome {
            fifo: Some(Err(fifo_refusal(80, libc::EPERM))),
            lock_memory: Some(Err(LockRefusal::OverLimit { limit_bytes: 8 << 20, needed_bytes: 9 << 20 })),
            ..all_ok
        };
        let w = refused.warning().unwrap();
        assert!(w.starts_with("warning: real-time settings refused"), "{w}");
        assert!(w.contains("SCHED_FIFO (Operation not permitted") && w.contains("`ulimit -r 80`"), "{w}");
        assert!(w.contains("memory locking (the process maps 9216 KiB"), "{w}");
        assert_eq!(w.lines().count(), 1);
    }

    #[test]
    fn pinning_to_a_cpu_that_does_not_exist_is_refused_with_the_allowed_ones() {
        let outcome = apply(&RtRequest { cpu: Some(100_000), ..RtRequest::none() });
        let err = outcome.pinning.unwrap().unwrap_err();
        assert!(err.contains("cpu 100000 is not available; allowed"), "{err}");
    }
}
