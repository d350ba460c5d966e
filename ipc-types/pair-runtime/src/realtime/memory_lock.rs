//! Memory locking that is honest under `RLIMIT_MEMLOCK`.
//!
//! `mlockall(MCL_CURRENT | MCL_FUTURE)` succeeds under a finite limit as long as what is mapped
//! *now* fits, and from then on every mapping that would cross the limit fails: the allocator
//! aborts the process later, far from the cause. So `MCL_FUTURE` is used only where the limit
//! cannot be crossed (`CAP_IPC_LOCK`, or an unlimited limit). Under a finite limit the process
//! locks its current pages only, after it has preallocated everything the loop touches and opened
//! its ports, and only if they fit; otherwise it skips locking and says what it would need.
//!
//! The kernel's own rule (`mm/mlock.c`): `mlockall(MCL_CURRENT)` is refused with `ENOMEM` unless
//! the process's whole virtual size (`VmSize`) fits the limit or it holds `CAP_IPC_LOCK`.

use std::fmt;

/// Linux capability number of `CAP_IPC_LOCK` (`linux/capability.h`).
const CAP_IPC_LOCK: u32 = 14;

/// What the process may lock, read from the system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LockLimits {
    /// `RLIMIT_MEMLOCK` soft limit in bytes; `None` when unlimited.
    pub limit_bytes: Option<u64>,
    /// Whether `CAP_IPC_LOCK` is in the effective set (the limit then does not apply).
    pub cap_ipc_lock: bool,
}

impl LockLimits {
    /// Reads the limit (`getrlimit`) and the effective capabilities (`/proc/self/status`).
    pub fn of_this_process() -> Self {
        let mut rlim = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
        // SAFETY: `rlim` is a valid, writable rlimit.
        let rc = unsafe { libc::getrlimit(libc::RLIMIT_MEMLOCK, &mut rlim) };
        let limit_bytes = if rc != 0 {
            Some(0)
        } else if rlim.rlim_cur == libc::RLIM_INFINITY {
            None
        } else {
            Some(rlim.rlim_cur)
        };
        let cap_ipc_lock = proc_status_field("CapEff")
            .and_then(|hex| u64::from_str_radix(&hex, 16).ok())
            .is_some_and(|caps| caps & (1 << CAP_IPC_LOCK) != 0);
        Self { limit_bytes, cap_ipc_lock }
    }
}

/// How the memory is to be locked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LockPlan {
    /// No limit applies: lock current and future pages.
    CurrentAndFuture,
    /// A finite limit covers what is mapped now: lock current pages only, so no later mapping
    /// can fail because of the lock.
    CurrentOnly,
    /// What is mapped now exceeds the limit: do not lock.
    Skip {
        /// The limit, bytes.
        limit_bytes: u64,
        /// What locking would need (the process's virtual size), bytes.
        needed_bytes: u64,
    },
}

/// Decides how to lock, given the limits and the bytes mapped now (`VmSize`).
pub fn plan(limits: LockLimits, mapped_bytes: u64) -> LockPlan {
    match limits.limit_bytes {
        _ if limits.cap_ipc_lock => LockPlan::CurrentAndFuture,
        None => LockPlan::CurrentAndFuture,
        Some(limit) if mapped_bytes <= limit => LockPlan::CurrentOnly,
        Some(limit_bytes) => LockPlan::Skip { limit_bytes, needed_bytes: mapped_bytes },
    }
}

/// Why memory was not locked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LockRefusal {
    /// The mapped size exceeds `RLIMIT_MEMLOCK`; locking was not attempted.
    OverLimit {
        /// The limit, bytes.
        limit_bytes: u64,
        /// What locking would need, bytes.
        needed_bytes: u64,
    },
    /// `mlockall` itself failed.
    Failed {
        /// The OS error.
        reason: String,
        /// The limit in force, bytes (`None`: unlimited).
        limit_bytes: Option<u64>,
    },
}

/// Rounds bytes up to whole KiB, the unit `ulimit -l` and `limits.conf` take.
fn kib(bytes: u64) -> u64 {
    bytes.div_ceil(1024)
}

impl fmt::Display for LockRefusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const HOW: &str = "`memlock` in /etc/security/limits.conf, or grant CAP_IPC_LOCK";
        match self {
            Self::OverLimit { limit_bytes, needed_bytes } => write!(
                f,
                "the process maps {} KiB but RLIMIT_MEMLOCK allows {} KiB; raise it to at least {} KiB with \
                 `ulimit -l {}`, {HOW}",
                kib(*needed_bytes),
                kib(*limit_bytes),
                kib(*needed_bytes),
                kib(*needed_bytes)
            ),
            Self::Failed { reason, limit_bytes } => {
                let limit = limit_bytes.map_or_else(|| "unlimited".to_owned(), |b| format!("{} KiB", kib(b)));
                write!(f, "mlockall failed: {reason} (RLIMIT_MEMLOCK {limit}); raise `ulimit -l`, {HOW}")
            }
        }
    }
}

/// How memory ended up locked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Locked {
    /// Current and future pages (`MCL_CURRENT | MCL_FUTURE`).
    CurrentAndFuture,
    /// Pages mapped at the time of the call (`MCL_CURRENT`); later allocations are not locked.
    CurrentOnly,
}

/// Locks the process's memory as [`plan`] decides for this process now.
///
/// Call it after everything the loop touches is allocated and prefaulted and the ports are open:
/// under a finite limit only what is mapped at the time of the call is locked.
pub fn lock() -> Result<Locked, LockRefusal> {
    let limits = LockLimits::of_this_process();
    let mapped = proc_status_field("VmSize").and_then(|v| parse_kib(&v)).unwrap_or(u64::MAX);
    let (flags, locked) = match plan(limits, mapped) {
        LockPlan::Skip { limit_bytes, needed_bytes } => {
            return Err(LockRefusal::OverLimit { limit_bytes, needed_bytes });
        }
        LockPlan::CurrentAndFuture => (libc::MCL_CURRENT | libc::MCL_FUTURE, Locked::CurrentAndFuture),
        LockPlan::CurrentOnly => (libc::MCL_CURRENT, Locked::CurrentOnly),
    };
    // SAFETY: mlockall has no memory-safety preconditions.
    if unsafe { libc::mlockall(flags) } == 0 {
        Ok(locked)
    } else {
        Err(LockRefusal::Failed {
            reason: std::io::Error::last_os_error().to_string(),
            limit_bytes: limits.limit_bytes,
        })
    }
}

/// The value of `field:` in `/proc/self/status`, trimmed.
fn proc_status_field(field: &str) -> Option<String> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status.lines().find_map(|line| {
        let (name, value) = line.split_once(':')?;
        (name == field).then(|| value.trim().to_owned())
    })
}

/// Parses `/proc` sizes such as `123456 kB` into bytes.
fn parse_kib(value: &str) -> Option<u64> {
    value.strip_suffix("kB")?.trim().parse::<u64>().ok().map(|k| k * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIB: u64 = 1024 * 1024;

    #[test]
    fn future_pages_are_locked_only_where_no_limit_can_be_crossed() {
        let capable = LockLimits { limit_bytes: Some(8 * MIB), cap_ipc_lock: true };
        assert_eq!(plan(capable, 500 * MIB), LockPlan::CurrentAndFuture);
        let unlimited = LockLimits { limit_bytes: None, cap_ipc_lock: false };
        assert_eq!(plan(unlimited, 500 * MIB), LockPlan::CurrentAndFuture);
    }

    #[test]
    fn a_finite_limit_locks_current_pages_when_they_fit_and_skips_otherwise() {
        let debian_default = LockLimits { limit_bytes: Some(8 * MIB), cap_ipc_lock: false };
        assert_eq!(plan(debian_default, 6 * MIB), LockPlan::CurrentOnly);
        assert_eq!(plan(debian_default, 8 * MIB), LockPlan::CurrentOnly);
        assert_eq!(
            plan(debian_default, 8 * MIB + 1),
            LockPlan::Skip { limit_bytes: 8 * MIB, needed_bytes: 8 * MIB + 1 }
        );
    }

    #[test]
    fn the_refusal_names_the_limit_the_size_needed_and_how_to_raise_it() {
        let text = LockRefusal::OverLimit { limit_bytes: 8 * MIB, needed_bytes: 150 * MIB + 10 }.to_string();
        assert!(text.contains("maps 153601 KiB but RLIMIT_MEMLOCK allows 8192 KiB"), "{text}");
        assert!(text.contains("`ulimit -l 153601`"), "{text}");
        assert!(text.contains("/etc/security/limits.conf") && text.contains("CAP_IPC_LOCK"), "{text}");
    }

    #[test]
    fn proc_sizes_parse_from_kib() {
        assert_eq!(parse_kib("123 kB"), Some(123 * 1024));
        assert_eq!(parse_kib("123"), None);
        assert!(proc_status_field("VmSize").and_then(|v| parse_kib(&v)).is_some_and(|b| b > 0));
    }
}
