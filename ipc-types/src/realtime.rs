//! Real-time setup of a 1 kHz process: memory locking, stack prefaulting, timer slack, core
//! pinning and SCHED_FIFO, each applied where permitted.
//!
//! Every step that the system refuses is recorded, and [`RtOutcome::warning`] turns the refusals
//! into one line, so an unprivileged user still runs everything and is told once what they lack.

use std::fmt;

/// What to apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RtRequest {
    /// Lock current and future pages in RAM (`mlockall`), so no page fault stalls the loop.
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
    pub lock_memory: Option<Result<(), String>>,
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
            refused.push(format!("memory locking ({e}; raise `ulimit -l` or grant CAP_IPC_LOCK)"));
        }
        if let Some(Err(e)) = &self.pinning {
            refused.push(format!("core pinning ({e})"));
        }
        if let Some(Err(e)) = &self.fifo {
            refused.push(format!("SCHED_FIFO ({e}; run as root, grant CAP_SYS_NICE or set `ulimit -r`)"));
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
        let mlock = self.lock_memory.as_ref().map(|r| r.clone().map(|_| "locked".to_owned()));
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

/// Applies `request` to the calling thread (memory locking is process-wide).
pub fn apply(request: &RtRequest) -> RtOutcome {
    let mut outcome = RtOutcome::default();
    if request.lock_memory {
        // SAFETY: mlockall has no memory-safety preconditions.
        let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        outcome.lock_memory = Some(if rc == 0 { Ok(()) } else { Err(errno_message()) });
    }
    if request.prefault_stack_bytes > 0 {
        prefault_stack(request.prefault_stack_bytes);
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
            .map_err(|e| format!("{e:?}"))
        });
        outcome.fifo = Some(result.map(|_| priority));
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_become_one_warning_line_and_successes_none() {
        let all_ok = RtOutcome {
            lock_memory: Some(Ok(())),
            pinning: Some(Ok(1)),
            fifo: Some(Ok(80)),
            timer_slack: Some(Ok(())),
        };
        assert_eq!(all_ok.warning(), None);
        assert_eq!(all_ok.to_string(), "memory locked, pinning cpu 1, scheduling SCHED_FIFO 80");
        let refused = RtOutcome { fifo: Some(Err("EPERM".into())), ..all_ok };
        let w = refused.warning().unwrap();
        assert!(w.starts_with("warning: real-time settings refused") && w.contains("SCHED_FIFO (EPERM"));
        assert_eq!(w.lines().count(), 1);
    }

    #[test]
    fn pinning_to_a_cpu_that_does_not_exist_is_refused_with_the_allowed_ones() {
        let outcome = apply(&RtRequest { cpu: Some(100_000), ..RtRequest::none() });
        let err = outcome.pinning.unwrap().unwrap_err();
        assert!(err.contains("cpu 100000 is not available; allowed"), "{err}");
    }
}
