//! HDR latency histograms in nanoseconds, with the percentile summary every report prints.

use hdrhistogram::Histogram;
use hdrhistogram::serialization::V2DeflateSerializer;
use hdrhistogram::serialization::interval_log::{IntervalLogWriterBuilder, Tag};
use std::io::{self, Write};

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

    /// Writes the percentile distribution in HdrHistogram's `.hgrm` text format (values in µs,
    /// as HdrHistogram's own tools print them), readable by its plotters.
    pub fn write_hgrm(&self, out: &mut impl Write) -> io::Result<()> {
        let h = &self.inner;
        writeln!(out, "{:>12} {:>14} {:>10} {:>14}", "Value", "Percentile", "TotalCount", "1/(1-Percentile)")?;
        writeln!(out)?;
        let mut total = 0u64;
        for v in h.iter_quantiles(5) {
            total += v.count_since_last_iteration();
            let q = v.quantile_iterated_to();
            let value_us = h.highest_equivalent(v.value_iterated_to()) as f64 / 1e3;
            if q < 1.0 {
                writeln!(out, "{value_us:>12.3} {q:>14.12} {total:>10} {:>14.2}", 1.0 / (1.0 - q))?;
            } else {
                writeln!(out, "{value_us:>12.3} {q:>14.12} {total:>10}")?;
            }
        }
        writeln!(out, "#[Mean    = {:>12.3}, StdDeviation   = {:>12.3}]", h.mean() / 1e3, h.stdev() / 1e3)?;
        writeln!(out, "#[Max     = {:>12.3}, Total count    = {:>12}]", h.max() as f64 / 1e3, h.len())?;
        writeln!(out, "#[Buckets = {:>12}, SubBuckets     = {:>12}]", h.buckets(), h.distinct_values())?;
        Ok(())
    }
}

/// Writes named histograms as one HdrHistogram interval log (V2-deflate, base64), one tagged
/// interval per histogram: the format HdrHistogram's Java, Python (`hdrh`), Go and C log readers
/// take. Values are nanoseconds.
pub fn write_interval_log(
    histograms: &[(&str, &LatencyHistogram)],
    duration_s: f64,
    out: &mut impl Write,
) -> io::Result<()> {
    let mut serializer = V2DeflateSerializer::new();
    let mut builder = IntervalLogWriterBuilder::new();
    builder.add_comment("space-arm loop latencies, values in ns, one tagged interval per histogram");
    let mut writer = builder.begin_log_with(out, &mut serializer)?;
    for (name, h) in histograms {
        let tag =
            Tag::new(name).ok_or_else(|| io::Error::other(format!("histogram name {name:?} is not a valid tag")))?;
        writer
            .write_histogram(
                h.histogram(),
                std::time::Duration::ZERO,
                std::time::Duration::from_secs_f64(duration_s.max(0.0)),
                Some(tag),
            )
            .map_err(|e| io::Error::other(e.to_string()))?;
    }
    Ok(())
}

/// Formats nanoseconds for a table: `850 ns`, `12.3 µs`, `1.20 ms`.
pub fn format_ns(ns: u64) -> String {
    match ns {
        0..=9_999 => format!("{ns} ns"),
        10_000..=9_999_999 => format!("{:.1} µs", ns as f64 / 1e3),
        _ => format!("{:.2} ms", ns as f64 / 1e6),
    }
}

/// Why an interval log could not be read by [`read_interval_log`].
#[derive(Debug, thiserror::Error)]
pub enum ReadIntervalLogError {
    /// A line is neither a comment, a header nor an interval.
    #[error(
        "interval log: the line at byte {offset} is not an HdrHistogram interval log line (comments, headers and `[Tag=…,]start,length,max,base64` intervals are)"
    )]
    Line {
        /// Byte offset of the line in the log.
        offset: usize,
    },
    /// An interval's histogram holds a character outside the base64 alphabet.
    #[error("interval log: {character:?} is not base64 (allowed: A-Z, a-z, 0-9, '+', '/' and '=' padding)")]
    Base64 {
        /// The character.
        character: char,
    },
    /// An interval's histogram is not a V2 (or V2-deflate) serialised histogram.
    #[error("interval log: the histogram is not a V2 or V2-deflate histogram: {source}")]
    Histogram {
        /// What the deserializer said.
        #[source]
        source: hdrhistogram::serialization::DeserializeError,
    },
}

/// Reads every tagged histogram of an interval log written by [`write_interval_log`] (or any
/// HdrHistogram V2 interval log): `(tag, histogram)` in file order.
pub fn read_interval_log(log: &[u8]) -> Result<Vec<(String, Histogram<u64>)>, ReadIntervalLogError> {
    use hdrhistogram::serialization::Deserializer;
    use hdrhistogram::serialization::interval_log::{IntervalLogIterator, LogEntry, LogIteratorError};
    let mut out = Vec::new();
    for entry in IntervalLogIterator::new(log) {
        let entry = entry.map_err(|LogIteratorError::ParseError { offset }| ReadIntervalLogError::Line { offset })?;
        if let LogEntry::Interval(interval) = entry {
            let bytes = base64_decode(interval.encoded_histogram())?;
            let h: Histogram<u64> = Deserializer::new()
                .deserialize(&mut bytes.as_slice())
                .map_err(|source| ReadIntervalLogError::Histogram { source })?;
            out.push((interval.tag().map(|t| t.as_str().to_owned()).unwrap_or_default(), h));
        }
    }
    Ok(out)
}

/// Standard-alphabet base64, as interval logs encode histograms.
fn base64_decode(s: &str) -> Result<Vec<u8>, ReadIntervalLogError> {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0);
    for c in s.bytes().filter(|c| *c != b'=') {
        let v = ALPHABET.iter().position(|a| *a == c).ok_or(ReadIntervalLogError::Base64 { character: c as char })?;
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    Ok(out)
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
    fn the_interval_log_deserializes_back_to_the_same_histograms() {
        let mut a = LatencyHistogram::new();
        let mut b = LatencyHistogram::new();
        for v in 1..1000u64 {
            a.record(v * 1000);
            b.record(v * 7);
        }
        let mut buf = Vec::new();
        write_interval_log(&[("round_trip", &a), ("compute", &b)], 40.0, &mut buf).unwrap();
        let seen = read_interval_log(&buf).unwrap();
        assert_eq!(seen.len(), 2);
        assert_eq!(seen[0].0, "round_trip");
        assert_eq!(&seen[0].1, a.histogram());
        assert_eq!((seen[1].0.as_str(), &seen[1].1), ("compute", b.histogram()));
    }

    #[test]
    fn a_log_that_is_not_an_interval_log_is_refused_with_what_was_wrong() {
        let err = read_interval_log(b"not a log\n").unwrap_err();
        assert!(matches!(err, ReadIntervalLogError::Line { offset: 0 }), "{err}");
        let err = read_interval_log(b"Tag=a,0.000,1.000,1.0,HISTF*AA\n").unwrap_err();
        assert!(matches!(err, ReadIntervalLogError::Base64 { character: '*' }), "{err}");
    }

    #[test]
    fn the_hgrm_text_ends_at_the_maximum_with_the_total_count() {
        let mut h = LatencyHistogram::new();
        for v in [1000u64, 2000, 3000, 1_000_000] {
            h.record(v);
        }
        let mut buf = Vec::new();
        h.write_hgrm(&mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert!(text.starts_with("       Value     Percentile TotalCount 1/(1-Percentile)"), "{text}");
        assert!(text.contains("Total count    =            4]"), "{text}");
        let last_row = text.lines().rfind(|l| !l.starts_with('#') && !l.trim().is_empty()).unwrap();
        assert!(last_row.contains("1.000000000000          4"), "{last_row}");
    }

    #[test]
    fn out_of_range_samples_are_clamped_not_lost() {
        let mut h = LatencyHistogram::new();
        h.record(0);
        h.record(u64::MAX);
        assert_eq!(h.percentiles().count, 2);
    }
}
