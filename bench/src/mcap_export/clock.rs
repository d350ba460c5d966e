//! The log time of each cycle: simulated time in lockstep, the plant's wake-up in real time.

use super::RunInfo;

/// Which clock the log times are on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum TimeBase {
    /// t_k = k·h, ns.
    Simulated,
    /// The plant's `CLOCK_MONOTONIC` wake-up of the cycle, ns.
    Monotonic,
}

impl TimeBase {
    /// The name the `run` metadata record gives it.
    pub(super) fn name(self) -> &'static str {
        match self {
            Self::Simulated => "simulated",
            Self::Monotonic => "clock_monotonic",
        }
    }

    /// What the `run` metadata record says of it.
    pub(super) fn description(self) -> &'static str {
        match self {
            Self::Simulated => {
                "log_time = publish_time = the cycle's simulated time t_k = k*h in ns (cycle k of timing.csv and controller.csv, row k of telemetry.csv)"
            }
            Self::Monotonic => {
                "log_time = publish_time = the plant's CLOCK_MONOTONIC wake-up of the cycle in ns (wake_ns of timing.csv; the controller's row of cycle k gets the plant's wake-up of cycle k)"
            }
        }
    }
}

/// Log times of the cycles.
pub(super) struct Clock {
    /// The clock of the log times.
    pub(super) base: TimeBase,
    period_ns: u64,
    /// The latest cycle with a wake-up, and that wake-up.
    anchor: Option<(u64, u64)>,
    /// The last log time given.
    pub(super) last: Option<u64>,
    /// Cycles whose wake-up was not in `timing.csv` (estimated from the nearest one, k·h apart).
    pub(super) extrapolated: u64,
    /// Cycles that came out of order and were given the previous log time.
    held: u64,
}

impl Clock {
    /// The clock of the run `info`; `have_timing` is whether `timing.csv` has a row.
    pub(super) fn new(info: &RunInfo, have_timing: bool, notes: &mut Vec<String>) -> Self {
        let base = if info.lockstep {
            TimeBase::Simulated
        } else if have_timing {
            TimeBase::Monotonic
        } else {
            notes.push("real time without timing.csv rows: log times are simulated times k*h".to_owned());
            TimeBase::Simulated
        };
        Self { base, period_ns: info.period_ns, anchor: None, last: None, extrapolated: 0, held: 0 }
    }

    /// Log time of cycle `k`; `timing` is the current `timing.csv` row's (cycle, wake_ns).
    pub(super) fn log_time(&mut self, k: u64, timing: Option<(u64, u64)>) -> u64 {
        let h = self.period_ns;
        let t = match self.base {
            TimeBase::Simulated => k.saturating_mul(h),
            TimeBase::Monotonic => match timing {
                Some((cycle, wake)) if cycle == k => {
                    self.anchor = Some((k, wake));
                    wake
                }
                peeked => {
                    self.extrapolated += 1;
                    match self.anchor.or(peeked) {
                        Some((c, wake)) if k >= c => wake.saturating_add((k - c).saturating_mul(h)),
                        Some((c, wake)) => wake.saturating_sub((c - k).saturating_mul(h)),
                        None => k.saturating_mul(h),
                    }
                }
            },
        };
        // Log times never go back: a reader may rely on the order.
        let t = match self.last {
            Some(last) if t < last => {
                self.held += 1;
                last
            }
            _ => t,
        };
        self.last = Some(t);
        t
    }

    /// Notes the cycles whose log time was estimated or held.
    pub(super) fn note(&self, notes: &mut Vec<String>) {
        if self.extrapolated > 0 {
            notes.push(format!(
                "{} cycle(s) without a timing.csv row: their log times are the nearest wake-up ± whole periods",
                self.extrapolated
            ));
        }
        if self.held > 0 {
            notes.push(format!("{} cycle(s) out of order: given the previous log time", self.held));
        }
    }
}
