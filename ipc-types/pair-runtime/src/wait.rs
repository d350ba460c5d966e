//! How a process waits for its next sample: the strategies, and the policy that decides, from
//! the clock alone, whether to spin, to sleep until a time (or an event), or to give up.
//!
//! The policy ([`next_action`]) is a pure function of `now`, the expected arrival, the deadline
//! and the learnt wake-up latency, so it is tested without a clock; the endpoint
//! ([`crate::transport::Endpoint::wait_receive`]) carries the actions out. Which strategy the
//! default becomes where the process runs is [`placement`]'s choice, made once at start.

pub mod placement;

pub use placement::{PlacedWait, Placement, SpinDropped, place};
use std::fmt;

/// Longest single sleep, ns: sleeps are sliced so that Ctrl-C is noticed within 50 ms.
pub const MAX_SLEEP_SLICE_NS: u64 = 50_000_000;

/// The strategy's name, as the command line takes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WaitKind {
    /// Spin on the subscriber until data or the deadline.
    BusyPoll,
    /// Sleep in the kernel on the event service until notified.
    Event,
    /// Sleep until shortly before the sample is expected, spin around it, then sleep again.
    SpinThenSleep,
    /// As spin-then-sleep, but each poll of the window first gives the CPU to any other thread
    /// waiting for it (`sched_yield`): for lockstep loops that share CPUs.
    YieldThenSleep,
}

/// How a process waits for its next sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaitStrategy {
    /// Spin on the subscriber until data or the deadline: lowest latency, one core at 100 %.
    BusyPoll,
    /// Sleep in the kernel on the event service until notified: no CPU, but each wake-up of a
    /// halted vCPU costs tens of µs.
    Event,
    /// Sleep on the event until `spin_ns` before the sample is expected, spin until `spin_ns`
    /// after, then sleep on the event again: near busy-poll latency at a fraction of its CPU.
    SpinThenSleep {
        /// Half-width of the spin window around the expected arrival, ns.
        spin_ns: u64,
    },
    /// Spin-then-sleep whose polls yield the CPU (`sched_yield`) to any thread that is waiting
    /// for it: a lockstep loop whose CPU is shared (unpinned, or with other loops, or with its
    /// own peer) thereby hands the CPU to whoever has work, the peer included, instead of
    /// holding it until the scheduler's next tick; alone on its CPU a yield returns at once.
    /// Not for real time: a yield may wait out another thread's whole time slice.
    YieldThenSleep {
        /// Half-width of the window around the expected arrival, ns.
        spin_ns: u64,
    },
}

impl WaitStrategy {
    /// The strategy `kind`, with a spin window of `spin_us` for spin-then-sleep.
    pub fn new(kind: WaitKind, spin_us: u64) -> Self {
        match kind {
            WaitKind::BusyPoll => Self::BusyPoll,
            WaitKind::Event => Self::Event,
            WaitKind::SpinThenSleep => Self::SpinThenSleep { spin_ns: spin_us.saturating_mul(1000) },
            WaitKind::YieldThenSleep => Self::YieldThenSleep { spin_ns: spin_us.saturating_mul(1000) },
        }
    }

    /// This strategy's window with yielding polls (a spinning strategy becomes
    /// [`Self::YieldThenSleep`] with its window; busy-poll with the wake lead's); `Event`, which
    /// never polls, stays as it is.
    pub fn yielding(self) -> Self {
        match self {
            Self::Event | Self::YieldThenSleep { .. } => self,
            Self::BusyPoll => Self::YieldThenSleep { spin_ns: self.wake_lead_ns() },
            Self::SpinThenSleep { spin_ns } => Self::YieldThenSleep { spin_ns },
        }
    }

    /// Whether the polls of this strategy yield the CPU between checks.
    pub fn yields(&self) -> bool {
        matches!(self, Self::YieldThenSleep { .. })
    }

    /// How long before a scheduled wake-up the clock owner should stop sleeping and spin the rest
    /// of the way: a timer wake-up of a halted vCPU costs tens of µs, which a spinning strategy
    /// would otherwise add to every publish. Zero for `Event`, which never spins.
    pub fn wake_lead_ns(&self) -> u64 {
        match self {
            Self::Event => 0,
            Self::BusyPoll => 100_000,
            Self::SpinThenSleep { spin_ns } | Self::YieldThenSleep { spin_ns } => *spin_ns,
        }
    }

    /// The kind of this strategy.
    pub fn kind(&self) -> WaitKind {
        match self {
            Self::BusyPoll => WaitKind::BusyPoll,
            Self::Event => WaitKind::Event,
            Self::SpinThenSleep { .. } => WaitKind::SpinThenSleep,
            Self::YieldThenSleep { .. } => WaitKind::YieldThenSleep,
        }
    }

    /// The name the command line takes.
    pub fn name(&self) -> &'static str {
        match self {
            Self::BusyPoll => "busy-poll",
            Self::Event => "event",
            Self::SpinThenSleep { .. } => "spin-then-sleep",
            Self::YieldThenSleep { .. } => "yield-then-sleep",
        }
    }
}

impl fmt::Display for WaitStrategy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::SpinThenSleep { spin_ns } => write!(f, "spin-then-sleep ({} µs window)", spin_ns / 1000),
            Self::YieldThenSleep { spin_ns } => write!(f, "yield-then-sleep ({} µs window)", spin_ns / 1000),
            other => f.write_str(other.name()),
        }
    }
}

/// What to do next while no sample has arrived.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaitAction {
    /// Check the subscriber again at once.
    Spin,
    /// Give the CPU to any thread waiting for it (`sched_yield`), then check again.
    Yield,
    /// Sleep until this time (`CLOCK_MONOTONIC` ns) or until the peer's event, whichever is first.
    SleepUntil {
        /// Wake-up time, ns.
        until_ns: u64,
        /// Whether this sleep ends before a spin window, so its oversleep is worth learning.
        before_spin_window: bool,
    },
    /// The deadline has passed: stop waiting.
    GiveUp,
}

/// The next step of `strategy` at `now_ns`, for a sample expected at `expected_ns` and given up
/// at `deadline_ns`; `wake_latency_ns` is how late sleeps have been waking (spin-then-sleep starts
/// its spin that much earlier).
pub fn next_action(
    strategy: WaitStrategy,
    now_ns: u64,
    expected_ns: u64,
    deadline_ns: u64,
    wake_latency_ns: u64,
) -> WaitAction {
    if now_ns >= deadline_ns {
        return WaitAction::GiveUp;
    }
    let slice_end = deadline_ns.min(now_ns.saturating_add(MAX_SLEEP_SLICE_NS));
    match strategy {
        WaitStrategy::BusyPoll => WaitAction::Spin,
        WaitStrategy::Event => WaitAction::SleepUntil { until_ns: slice_end, before_spin_window: false },
        WaitStrategy::SpinThenSleep { spin_ns } | WaitStrategy::YieldThenSleep { spin_ns } => {
            let poll = if strategy.yields() { WaitAction::Yield } else { WaitAction::Spin };
            let spin_from = expected_ns.saturating_sub(spin_ns + wake_latency_ns);
            let spin_until = expected_ns.saturating_add(spin_ns);
            if now_ns < spin_from {
                WaitAction::SleepUntil { until_ns: spin_from.min(slice_end), before_spin_window: true }
            } else if now_ns < spin_until {
                poll
            } else {
                WaitAction::SleepUntil { until_ns: slice_end, before_spin_window: false }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const US: u64 = 1_000;
    const STS: WaitStrategy = WaitStrategy::SpinThenSleep { spin_ns: 100 * US };

    #[test]
    fn every_strategy_gives_up_at_the_deadline() {
        for s in [WaitStrategy::BusyPoll, WaitStrategy::Event, STS] {
            assert_eq!(next_action(s, 1000 * US, 900 * US, 1000 * US, 0), WaitAction::GiveUp);
        }
    }

    #[test]
    fn busy_poll_always_spins_and_event_always_sleeps_to_the_deadline_in_slices() {
        assert_eq!(next_action(WaitStrategy::BusyPoll, 0, 1_000_000 * US, 2_000_000 * US, 0), WaitAction::Spin);
        assert_eq!(
            next_action(WaitStrategy::Event, 0, 0, 500 * US, 0),
            WaitAction::SleepUntil { until_ns: 500 * US, before_spin_window: false }
        );
        assert_eq!(
            next_action(WaitStrategy::Event, 0, 0, 10 * MAX_SLEEP_SLICE_NS, 0),
            WaitAction::SleepUntil { until_ns: MAX_SLEEP_SLICE_NS, before_spin_window: false }
        );
    }

    #[test]
    fn spin_then_sleep_sleeps_before_its_window_spins_inside_and_sleeps_after() {
        let expected = 1000 * US;
        let deadline = 1500 * US;
        // Before the window: sleep to its start (expected − spin − learnt latency).
        assert_eq!(
            next_action(STS, 0, expected, deadline, 50 * US),
            WaitAction::SleepUntil { until_ns: 850 * US, before_spin_window: true }
        );
        // Inside [expected − spin − latency, expected + spin): spin.
        for now in [850 * US, 1000 * US, 1099 * US] {
            assert_eq!(next_action(STS, now, expected, deadline, 50 * US), WaitAction::Spin, "at {now}");
        }
        // After the window: sleep on the event until the deadline.
        assert_eq!(
            next_action(STS, 1100 * US, expected, deadline, 50 * US),
            WaitAction::SleepUntil { until_ns: deadline, before_spin_window: false }
        );
    }

    #[test]
    fn yield_then_sleep_has_spin_then_sleeps_window_but_yields_inside_it() {
        let yts = WaitStrategy::YieldThenSleep { spin_ns: 100 * US };
        let (expected, deadline) = (1000 * US, 1500 * US);
        for now in [0, 850 * US, 1000 * US, 1099 * US, 1100 * US, 1500 * US] {
            let spun = next_action(STS, now, expected, deadline, 50 * US);
            let want = if spun == WaitAction::Spin { WaitAction::Yield } else { spun };
            assert_eq!(next_action(yts, now, expected, deadline, 50 * US), want, "at {now}");
        }
        assert_eq!(STS.yielding(), yts);
        assert_eq!(WaitStrategy::BusyPoll.yielding(), yts);
        assert_eq!(WaitStrategy::Event.yielding(), WaitStrategy::Event);
        assert_eq!(yts.wake_lead_ns(), 100 * US);
        assert!(yts.yields() && !STS.yields());
    }

    #[test]
    fn a_window_start_past_the_deadline_is_cut_to_the_deadline() {
        assert_eq!(
            next_action(STS, 0, 10_000 * US, 400 * US, 0),
            WaitAction::SleepUntil { until_ns: 400 * US, before_spin_window: true }
        );
    }

    #[test]
    fn an_expected_time_near_zero_does_not_underflow() {
        assert_eq!(next_action(STS, 5, 10, 1000 * US, 500 * US), WaitAction::Spin);
    }

    #[test]
    fn kinds_and_names_round_trip() {
        for kind in [WaitKind::BusyPoll, WaitKind::Event, WaitKind::SpinThenSleep, WaitKind::YieldThenSleep] {
            let s = WaitStrategy::new(kind, 100);
            assert_eq!(s.kind(), kind);
            assert_eq!(clap::ValueEnum::to_possible_value(&kind).unwrap().get_name(), s.name());
        }
        assert_eq!(WaitStrategy::new(WaitKind::SpinThenSleep, 100), STS);
    }
}
