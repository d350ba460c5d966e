//! From instructions to time on this machine: one chosen call timed natively, with its caches
//! warm (the case just ran up to it) and cold (a buffer larger than the last-level cache written
//! right before it), so that a count converts to a time at a measured rate on that very path.

use super::cases::Case;
use crate::repeats::median;
use std::time::Instant;

/// Bytes written between a cold call and the one before it: more than any last-level cache of
/// the machines this runs on, so the law's state and code are evicted.
const EVICTION_BYTES: usize = 64 << 20;

/// The times of one call, ns.
#[derive(Debug, Clone, PartialEq)]
pub struct CallTimes {
    /// Median over the warm repetitions.
    pub warm_median_ns: f64,
    /// Median over the cold repetitions.
    pub cold_median_ns: f64,
    /// Slowest cold repetition.
    pub cold_max_ns: f64,
    /// Median of two `Instant::now()` reads back to back, already subtracted from the above.
    pub clock_ns: f64,
}

/// Times call `call` of `case`: `warm` repetitions with the case run up to it just before, and
/// `cold` repetitions with 64 MiB (`EVICTION_BYTES`) written just before it.
pub fn time_call(case: &dyn Case, call: usize, warm: usize, cold: usize) -> CallTimes {
    let clock_ns = median(
        (0..1001)
            .map(|_| {
                let start = Instant::now();
                std::hint::black_box(Instant::now());
                start.elapsed().as_nanos() as f64
            })
            .collect(),
    );
    let mut buffer = vec![0u8; EVICTION_BYTES];
    let run = |evict: bool, buffer: &mut Vec<u8>| {
        let (mut index, mut ns) = (0, 0.0);
        case.run(&mut |f| {
            if index == call {
                if evict {
                    // A write per cache line, each depending on the last, so none is skipped.
                    let mut carry = 0u8;
                    for line in buffer.chunks_mut(64) {
                        line[0] = line[0].wrapping_add(carry);
                        carry = line[0];
                    }
                    std::hint::black_box(&buffer);
                }
                let start = Instant::now();
                f();
                ns = start.elapsed().as_nanos() as f64;
            } else {
                f();
            }
            index += 1;
        });
        (ns - clock_ns).max(0.0)
    };
    let warm_times: Vec<f64> = (0..warm.max(1)).map(|_| run(false, &mut buffer)).collect();
    let cold_times: Vec<f64> = (0..cold.max(1)).map(|_| run(true, &mut buffer)).collect();
    let cold_max_ns = cold_times.iter().copied().fold(0.0, f64::max);
    CallTimes { warm_median_ns: median(warm_times), cold_median_ns: median(cold_times), cold_max_ns, clock_ns }
}

/// The CPU's nominal clock, GHz, as `/proc/cpuinfo` gives it (a VM reports its host's nominal
/// rate, not the current one); `None` where it does not.
pub fn nominal_ghz() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("cpu MHz"))?;
    line.split(':').nth(1)?.trim().parse::<f64>().ok().map(|mhz| mhz / 1000.0)
}
