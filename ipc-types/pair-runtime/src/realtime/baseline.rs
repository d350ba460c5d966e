//! The machine's floor: how late a thread wakes from an absolute 1 ms timer on each CPU a pair
//! uses, measured the way `cyclictest` measures it, before the pair starts.
//!
//! One thread per [`RtRequest`] runs at once, each pinned and raised as its request says (the
//! loops' own placement and policy, applied with [`apply`] and its fallback), and
//! sleeps with `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)` to deadlines 1 ms apart. How
//! long after each deadline the thread runs again is its lateness. A deadline that passed while
//! the thread was held off is not slept for: as `cyclictest` does, the next deadline is the first
//! one still ahead, so a 27 ms stall is one sample of 27 ms, not 27 samples.
//!
//! Nothing in the timed loop allocates: each thread's sample buffer is allocated and written
//! through before its first deadline.

use super::{RtOutcome, RtRequest, apply};
use crate::clock::{monotonic_ns, sleep_until_ns};
use std::time::Duration;
use thiserror::Error;

/// Period of the probe's wakes, ns: the loops' 1 kHz.
pub const PERIOD_NS: u64 = 1_000_000;

/// Shortest probe [`probe`] takes.
pub const MIN_DURATION: Duration = Duration::from_millis(100);

/// Longest probe [`probe`] takes.
pub const MAX_DURATION: Duration = Duration::from_secs(600);

/// Stack each probe thread touches before its first deadline, so that no stack page faults in.
const PREFAULT_STACK_BYTES: usize = 64 * 1024;

/// Time from the start of [`probe`] to the threads' first common deadline: enough to start,
/// pin and raise every thread and write through its buffer.
const START_LEAD_NS: u64 = 50_000_000;

/// Why a probe did not run.
#[derive(Debug, Error)]
pub enum BaselineError {
    /// No thread was asked for.
    #[error("the machine baseline needs at least one CPU to probe, and none was given")]
    NothingToProbe,
    /// The duration is outside [`MIN_DURATION`]..=[`MAX_DURATION`].
    #[error(
        "a machine baseline of {seconds} s is out of range: allowed {} to {} s",
        MIN_DURATION.as_secs_f64(),
        MAX_DURATION.as_secs_f64()
    )]
    DurationOutOfRange {
        /// The duration asked for, s.
        seconds: f64,
    },
    /// The system refused to start a probe thread.
    #[error("cannot start the machine baseline's thread for {}: {source}", target(*.cpu))]
    Spawn {
        /// The CPU the thread was to be pinned to, if any.
        cpu: Option<usize>,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A probe thread panicked (a defect of this module).
    #[error("the machine baseline's thread for {} panicked", target(*.cpu))]
    Panicked {
        /// The CPU the thread was pinned to, if any.
        cpu: Option<usize>,
    },
}

/// "cpu N" or "an unpinned thread", for messages.
fn target(cpu: Option<usize>) -> String {
    cpu.map_or_else(|| "an unpinned thread".to_owned(), |c| format!("cpu {c}"))
}

/// What a probe thread asks for on behalf of the loop that will run where it runs: the loop's
/// own request ([`RtRequest::for_loop`] with the same arguments), except memory locking, which
/// is process-wide and would lock the caller's (the launcher's) pages for the rest of its life;
/// the probe's own buffer is written through instead, and a smaller stack is prefaulted.
pub fn probe_request(enabled: bool, fifo: bool, cpu: usize, priority: u8) -> RtRequest {
    let request = RtRequest::for_loop(enabled, fifo, cpu, priority);
    RtRequest { lock_memory: false, prefault_stack_bytes: if enabled { PREFAULT_STACK_BYTES } else { 0 }, ..request }
}

/// The wake-up lateness one probe thread measured.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ThreadBaseline {
    /// The CPU the thread asked to be pinned to (`None`: unpinned, as loops run with `--no-rt`).
    pub cpu: Option<usize>,
    /// What the real-time settings of the thread's request did.
    pub outcome: RtOutcome,
    /// Lateness of every wake, ns, sorted ascending.
    pub lateness_ns: Vec<u64>,
}

impl ThreadBaseline {
    /// Wakes measured.
    pub fn count(&self) -> u64 {
        self.lateness_ns.len() as u64
    }

    /// The `q` quantile (0 ≤ q ≤ 1) of the lateness, ns, by nearest rank; `None` without
    /// samples.
    pub fn quantile_ns(&self, q: f64) -> Option<u64> {
        quantile(&self.lateness_ns, q)
    }

    /// The largest lateness, ns; `None` without samples.
    pub fn max_ns(&self) -> Option<u64> {
        self.lateness_ns.last().copied()
    }

    /// The scheduling the thread ran under, as obtained (not as asked): "SCHED_FIFO 80",
    /// "SCHED_OTHER, SCHED_FIFO refused", "SCHED_OTHER", with ", unpinned" when the thread was
    /// not to be pinned and ", pinning refused" when it was but could not be.
    pub fn policy(&self) -> String {
        let scheduling = match &self.outcome.fifo {
            Some(Ok(priority)) => format!("SCHED_FIFO {priority}"),
            Some(Err(_)) => "SCHED_OTHER, SCHED_FIFO refused".to_owned(),
            None => "SCHED_OTHER".to_owned(),
        };
        match (self.cpu, &self.outcome.pinning) {
            (None, _) => format!("{scheduling}, unpinned"),
            (Some(_), Some(Err(_))) => format!("{scheduling}, pinning refused"),
            (Some(_), _) => scheduling,
        }
    }
}

/// What [`probe`] measured.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Baseline {
    /// How long the probe ran.
    pub duration: Duration,
    /// One entry per request, in the requests' order.
    pub threads: Vec<ThreadBaseline>,
}

impl Baseline {
    /// One line naming every real-time setting the probe threads were refused, or `None` if
    /// all applied: [`RtOutcome::warning`] of each thread, the same line given once.
    pub fn warning(&self) -> Option<String> {
        let mut lines: Vec<String> = Vec::new();
        for line in self.threads.iter().filter_map(|t| t.outcome.warning()) {
            if !lines.contains(&line) {
                lines.push(line);
            }
        }
        (!lines.is_empty()).then(|| lines.join("; "))
    }
}

/// Runs one probe thread per request at once for `duration` and returns each one's lateness.
/// Blocks for about `duration` (plus 50 ms to start the threads). Stops early, with the wakes
/// measured so far, once [`crate::shutdown::requested`] is set.
///
/// Each thread applies its request with [`apply`]; a refused setting is recorded
/// in its [`ThreadBaseline::outcome`] and the thread measures without it. Build the requests
/// with [`probe_request`] so that memory locking, which is process-wide, stays off.
pub fn probe(requests: &[RtRequest], duration: Duration) -> Result<Baseline, BaselineError> {
    if requests.is_empty() {
        return Err(BaselineError::NothingToProbe);
    }
    if !(MIN_DURATION..=MAX_DURATION).contains(&duration) {
        return Err(BaselineError::DurationOutOfRange { seconds: duration.as_secs_f64() });
    }
    let wakes = wakes_in(duration);
    let first_deadline_ns = monotonic_ns() + START_LEAD_NS;
    let mut handles = Vec::with_capacity(requests.len());
    for request in requests {
        let request = *request;
        let name = format!("baseline-{}", request.cpu.map_or_else(|| "any".to_owned(), |c| c.to_string()));
        let handle = std::thread::Builder::new()
            .name(name)
            .spawn(move || measure(&request, first_deadline_ns, wakes))
            .map_err(|source| BaselineError::Spawn { cpu: request.cpu, source })?;
        handles.push((request.cpu, handle));
    }
    let mut threads = Vec::with_capacity(handles.len());
    for (cpu, handle) in handles {
        threads.push(handle.join().map_err(|_| BaselineError::Panicked { cpu })?);
    }
    Ok(Baseline { duration, threads })
}

/// Number of 1 ms deadlines in `duration` (at least one).
pub fn wakes_in(duration: Duration) -> usize {
    (duration.as_nanos() / u128::from(PERIOD_NS)).max(1) as usize
}

/// The deadline after `deadline_ns` for a thread that woke at `woke_ns`: one period on, or,
/// if the thread woke after that too, the first deadline of the schedule not before `woke_ns`
/// (the schedule `deadline_ns + k · period_ns` never drifts). This is `cyclictest`'s rule
/// (`while (tsgreater(&now, &next)) next += interval`).
pub fn next_deadline(deadline_ns: u64, woke_ns: u64, period_ns: u64) -> u64 {
    let next = deadline_ns + period_ns;
    if woke_ns <= next {
        return next;
    }
    next + (woke_ns - next).div_ceil(period_ns) * period_ns
}

/// The `q` quantile (0 ≤ q ≤ 1, clamped) of ascending `sorted`, by nearest rank: the smallest
/// sample with at least a fraction `q` of all samples at or below it. `None` when empty.
pub fn quantile(sorted: &[u64], q: f64) -> Option<u64> {
    if sorted.is_empty() {
        return None;
    }
    let n = sorted.len();
    let rank = (q.clamp(0.0, 1.0) * n as f64).ceil() as usize;
    Some(sorted[rank.clamp(1, n) - 1])
}

/// One probe thread: apply the request, write through the buffer, then sleep to each deadline
/// and record how late it ran.
fn measure(request: &RtRequest, first_deadline_ns: u64, wakes: usize) -> ThreadBaseline {
    // Written through (not zeroed memory the kernel maps lazily), so no page faults in the loop.
    let mut lateness_ns = vec![u64::MAX; wakes];
    std::hint::black_box(&mut lateness_ns);
    let outcome = apply(request);
    let end_ns = first_deadline_ns + wakes as u64 * PERIOD_NS;
    let mut deadline_ns = first_deadline_ns;
    let mut count = 0;
    while count < wakes && deadline_ns < end_ns {
        sleep_until_ns(deadline_ns);
        let woke_ns = monotonic_ns();
        lateness_ns[count] = woke_ns.saturating_sub(deadline_ns);
        count += 1;
        if crate::shutdown::requested() {
            break;
        }
        deadline_ns = next_deadline(deadline_ns, woke_ns, PERIOD_NS);
    }
    // Back to normal scheduling before the sort: a SCHED_FIFO thread must not compute flat out.
    super::run_at_normal_priority();
    lateness_ns.truncate(count);
    lateness_ns.sort_unstable();
    ThreadBaseline { cpu: request.cpu, outcome, lateness_ns }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_next_deadline_is_one_period_on_after_a_timely_wake() {
        assert_eq!(next_deadline(5_000_000, 5_000_000, PERIOD_NS), 6_000_000);
        assert_eq!(next_deadline(5_000_000, 5_999_999, PERIOD_NS), 6_000_000);
    }

    #[test]
    fn deadlines_missed_during_a_stall_are_skipped_on_the_same_schedule() {
        // Woke exactly at the next deadline: it is still slept for (returning at once).
        assert_eq!(next_deadline(5_000_000, 6_000_000, PERIOD_NS), 6_000_000);
        assert_eq!(next_deadline(5_000_000, 6_000_001, PERIOD_NS), 7_000_000);
        assert_eq!(next_deadline(5_000_000, 7_000_000, PERIOD_NS), 7_000_000);
        // A 27.8 ms stall: 27 deadlines were missed; the schedule keeps its phase.
        let next = next_deadline(5_000_000, 5_000_000 + 27_800_000, PERIOD_NS);
        assert_eq!(next, 33_000_000);
        assert!(next >= 5_000_000 + 27_800_000 && next - PERIOD_NS < 5_000_000 + 27_800_000);
        assert_eq!(next % PERIOD_NS, 0);
    }

    #[test]
    fn quantiles_are_nearest_rank_and_none_without_samples() {
        assert_eq!(quantile(&[], 0.5), None);
        let ramp: Vec<u64> = (1..=1000).collect();
        assert_eq!(quantile(&ramp, 0.5), Some(500));
        assert_eq!(quantile(&ramp, 0.99), Some(990));
        assert_eq!(quantile(&ramp, 0.999), Some(999));
        assert_eq!(quantile(&ramp, 1.0), Some(1000));
        assert_eq!(quantile(&ramp, 0.0), Some(1), "the smallest sample, not an index before it");
        assert_eq!(quantile(&[7], 0.999), Some(7));
        assert_eq!(quantile(&ramp, 2.0), Some(1000), "clamped");
    }

    #[test]
    fn the_wake_count_follows_the_duration_in_whole_periods() {
        assert_eq!(wakes_in(Duration::from_secs(2)), 2000);
        assert_eq!(wakes_in(Duration::from_micros(2_500_700)), 2500);
        assert_eq!(wakes_in(Duration::ZERO), 1);
    }

    #[test]
    fn a_probe_outside_its_duration_range_or_without_threads_is_refused() {
        let request = [probe_request(false, false, 0, 80)];
        let err = probe(&request, Duration::from_secs(601)).unwrap_err();
        assert!(matches!(err, BaselineError::DurationOutOfRange { .. }), "{err}");
        assert_eq!(err.to_string(), "a machine baseline of 601 s is out of range: allowed 0.1 to 600 s");
        assert!(matches!(probe(&[], Duration::from_secs(1)), Err(BaselineError::NothingToProbe)));
    }

    #[test]
    fn the_probe_request_is_the_loops_without_memory_locking() {
        let r = probe_request(true, true, 1, 80);
        assert_eq!((r.cpu, r.fifo_priority, r.lock_memory), (Some(1), Some(80), false));
        let no_fifo = probe_request(true, false, 1, 80);
        assert_eq!((no_fifo.cpu, no_fifo.fifo_priority), (Some(1), None));
        let no_rt = probe_request(false, true, 1, 80);
        assert_eq!(no_rt, RtRequest::none(), "unpinned at normal priority, as the loops run with --no-rt");
    }

    #[test]
    fn a_short_unpinned_probe_measures_about_one_wake_per_millisecond() {
        let b = probe(&[probe_request(false, false, 0, 80)], MIN_DURATION).unwrap();
        let t = &b.threads[0];
        // Not a timing assertion: only that the loop ran and stopped at its planned count.
        assert!(t.count() >= 1 && t.count() <= wakes_in(MIN_DURATION) as u64, "{}", t.count());
        assert!(t.lateness_ns.windows(2).all(|w| w[0] <= w[1]), "sorted");
        assert_eq!(t.policy(), "SCHED_OTHER, unpinned");
        assert_eq!(b.warning(), None);
    }

    #[test]
    fn the_policy_names_what_was_obtained_not_what_was_asked() {
        let mut t = ThreadBaseline {
            cpu: Some(0),
            outcome: RtOutcome { pinning: Some(Ok(0)), fifo: Some(Ok(80)), ..RtOutcome::default() },
            lateness_ns: vec![],
        };
        assert_eq!(t.policy(), "SCHED_FIFO 80");
        t.outcome.fifo = Some(Err("Operation not permitted".into()));
        t.outcome.pinning = Some(Err("cpu 0 is not available".into()));
        assert_eq!(t.policy(), "SCHED_OTHER, SCHED_FIFO refused, pinning refused");
        let twice = Baseline { duration: MIN_DURATION, threads: vec![t.clone(), t] };
        let w = twice.warning().unwrap();
        assert_eq!(w.matches("warning:").count(), 1, "the same refusal is said once: {w}");
    }
}
