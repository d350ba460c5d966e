//! HDR latency histograms in nanoseconds, with the percentile summary every report prints.

use hdrhistogram::Histogram;

/// Highest value a latency histogram tracks, ns (10 s); larger samples are clamped to it.
pub const MAX_TRACKABLE_NS: u64 = 10_000_000_000;

/// A latency histogram: 1 ns to 10 s at 3 significant digits (≤ 0.1 % value error).
#[derive(Debug, Clone)]
pub struct LatencyHistogram {
    inner: Histogram<u64>,
}

/// Percentiles of one histogram, ns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Percentiles {
    /// Number of samples.
    pub count: u64,
    /// Median.
    pub p50: u64,
    /// 99th percentile.
    pub p99: u64,
    /// 99.9th percentile.
    pub p999: u64,
    /// 99.99th percentile.
    pub p9999: u64,
    /// Largest sample.
    pub max: u64,
}

impl Default for LatencyHistogram {
    fn default() -> Self {
        Self::new()
    }
}

impl LatencyHistogram {
    /// An empty histogram. Allocates once, here; recording never allocates.
    pub fn new() -> Self {
        Self { inner: Histogram::new_with_bounds(1, MAX_TRACKABLE_NS, 3).expect("static bounds are valid") }
    }

    /// Records one sample, clamped into [1 ns, 10 s]. Real-time safe: no allocation.
    #[inline]
    pub fn record(&mut self, ns: u64) {
        self.inner.saturating_record(ns.clamp(1, MAX_TRACKABLE_NS));
    }

    /// The summary percentiles.
    pub fn percentiles(&self) -> Percentiles {
        let h = &self.inner;
        Percentiles {
            count: h.len(),
            p50: h.value_at_quantile(0.50),
            p99: h.value_at_quantile(0.99),
            p999: h.value_at_quantile(0.999),
            p9999: h.value_at_quantile(0.9999),
            max: h.max(),
        }
    }

    /// The underlying histogram, for serialisation.
    pub fn histogram(&self) -> &Histogram<u64> {
        &self.inner
    }
}

/// Formats nanoseconds for a table: `850 ns`, `12.3 µs`, `1.20 ms`.
pub fn format_ns(ns: u64) -> String {
    match ns {
        0..=9_999 => format!("{ns} ns"),
        10_000..=9_999_999 => format!("{:.1} µs", ns as f64 / 1e3),
        _ => format!("{:.2} ms", ns as f64 / 1e6),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_a_uniform_ramp_are_where_they_should_be() {
        let mut h = LatencyHistogram::new();
        for v in 1..=10_000u64 {
            h.record(v);
        }
        let p = h.percentiles();
        assert_eq!(p.count, 10_000);
        assert!((p.p50 as i64 - 5_000).abs() <= 5, "{p:?}");
        assert!((p.p99 as i64 - 9_900).abs() <= 10, "{p:?}");
        assert!((p.max as i64 - 10_000).abs() <= 10, "{p:?}");
    }

    #[test]
    fn out_of_range_samples_are_clamped_not_lost() {
        let mut h = LatencyHistogram::new();
        h.record(0);
        h.record(u64::MAX);
        assert_eq!(h.percentiles().count, 2);
    }
}
