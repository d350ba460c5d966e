//! The machine's floor beside the pair's numbers: the wake-up lateness of a 1 ms timer on each
//! CPU the pair uses, measured by `launch` just before the pair starts
//! ([`pair_runtime::realtime::baseline::probe`]).
//!
//! A run folder holds it as `baseline.json` (the percentiles per CPU, and the histograms' buckets
//! so that [`read_histograms`] rebuilds them exactly for `histograms.hlog`) and as one
//! `baseline_<cpu>.hgrm` per CPU, in the same percentile-distribution format as the loop's own
//! `<name>.hgrm` files. `summary.json` carries the percentiles ([`MachineBaseline`]) and the
//! table one line ([`format_line`]).

use crate::histogram::{LatencyHistogram, format_ns};
use pair_runtime::realtime::baseline::{Baseline, PERIOD_NS, ThreadBaseline};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Name of the file in a run folder.
pub const FILE_NAME: &str = "baseline.json";

/// The machine's wake-up lateness before a run, per CPU probed.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct MachineBaseline {
    /// How long the probe ran, s.
    pub seconds: f64,
    /// Period of its timer, ns (1 ms).
    pub period_ns: u64,
    /// One entry per probe thread: each CPU the run's loops were placed on, or one unpinned
    /// thread when they were not pinned (`--no-rt`).
    pub cpus: Vec<CpuBaseline>,
}

/// The wake-up lateness of one probe thread, ns.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Eq)]
pub struct CpuBaseline {
    /// The CPU the thread was pinned to; `None` for an unpinned thread.
    pub cpu: Option<usize>,
    /// The scheduling it got ("SCHED_FIFO 80", "SCHED_OTHER, SCHED_FIFO refused", …).
    pub policy: String,
    /// Wakes measured.
    pub count: u64,
    /// Median lateness.
    pub p50_ns: u64,
    /// 99th percentile.
    pub p99_ns: u64,
    /// 99.9th percentile.
    pub p999_ns: u64,
    /// Largest.
    pub max_ns: u64,
}

impl CpuBaseline {
    /// The histogram's tag in `histograms.hlog`, and its file's stem: `baseline_cpu0`, or
    /// `baseline_unpinned`.
    pub fn tag(&self) -> String {
        self.cpu.map_or_else(|| "baseline_unpinned".to_owned(), |c| format!("baseline_cpu{c}"))
    }

    /// "cpu 0", or "any cpu" for an unpinned thread.
    fn label(&self) -> String {
        self.cpu.map_or_else(|| "any cpu".to_owned(), |c| format!("cpu {c}"))
    }
}

/// `baseline.json`: the baseline, and each histogram's non-empty buckets.
#[derive(Debug, Serialize, Deserialize)]
struct BaselineFile {
    #[serde(flatten)]
    baseline: MachineBaseline,
    /// (value ns, count) of every non-empty bucket of each CPU's histogram, in `cpus` order.
    histograms: Vec<Vec<(u64, u64)>>,
}

/// Why `baseline.json` could not be read.
#[derive(Debug, Error)]
pub enum ReadBaselineError {
    /// The file exists but could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a baseline this version wrote.
    #[error("{} is not a machine baseline: {source}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        #[source]
        source: serde_json::Error,
    },
}

/// Why the baseline's files could not be written.
#[derive(Debug, Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteBaselineError {
    /// The file.
    pub path: PathBuf,
    /// What the system said.
    #[source]
    pub source: std::io::Error,
}

/// The histogram of one probe thread's samples.
fn histogram_of(thread: &ThreadBaseline) -> LatencyHistogram {
    let mut h = LatencyHistogram::new();
    thread.lateness_ns.iter().for_each(|v| h.record(*v));
    h
}

/// A probe's result, measured in the run folders' form, with each CPU's histogram.
#[derive(Debug, Clone)]
pub struct MeasuredBaseline {
    /// The percentiles, as `summary.json` carries them.
    pub baseline: MachineBaseline,
    /// Each CPU's histogram, in `baseline.cpus` order.
    pub histograms: Vec<LatencyHistogram>,
}

impl MeasuredBaseline {
    /// The probe's result as percentiles (exact, from the sorted samples) and histograms.
    pub fn from_probe(probe: &Baseline) -> Self {
        let cpus = probe
            .threads
            .iter()
            .map(|t| CpuBaseline {
                cpu: t.cpu,
                policy: t.policy(),
                count: t.count(),
                p50_ns: t.quantile_ns(0.5).unwrap_or(0),
                p99_ns: t.quantile_ns(0.99).unwrap_or(0),
                p999_ns: t.quantile_ns(0.999).unwrap_or(0),
                max_ns: t.max_ns().unwrap_or(0),
            })
            .collect();
        Self {
            baseline: MachineBaseline { seconds: probe.duration.as_secs_f64(), period_ns: PERIOD_NS, cpus },
            histograms: probe.threads.iter().map(histogram_of).collect(),
        }
    }

    /// Writes `baseline.json` and one `baseline_<cpu>.hgrm` per CPU into `dir` (which must
    /// exist). `baseline.json` is written to a temporary name and renamed, so that a full disk
    /// leaves no half-written baseline for [`read`] to refuse.
    pub fn write(&self, dir: &Path) -> Result<(), WriteBaselineError> {
        for (cpu, h) in self.baseline.cpus.iter().zip(&self.histograms) {
            let path = dir.join(format!("{}.hgrm", cpu.tag()));
            let mut out = Vec::new();
            h.write_hgrm(&mut out)
                .and_then(|()| std::fs::write(&path, out))
                .map_err(|source| WriteBaselineError { path: path.clone(), source })?;
        }
        let file = BaselineFile {
            baseline: self.baseline.clone(),
            histograms: self
                .histograms
                .iter()
                .map(|h| h.histogram().iter_recorded().map(|v| (v.value_iterated_to(), v.count_at_value())).collect())
                .collect(),
        };
        let path = dir.join(FILE_NAME);
        let partial = dir.join(format!("{FILE_NAME}.partial"));
        let text = serde_json::to_string(&file).map_err(std::io::Error::other);
        text.and_then(|t| std::fs::write(&partial, t + "\n"))
            .and_then(|()| std::fs::rename(&partial, &path))
            .map_err(|source| WriteBaselineError { path, source })
    }
}

/// Reads `dir/baseline.json`, both its parts; `None` when there is none.
fn read_file(dir: &Path) -> Result<Option<BaselineFile>, ReadBaselineError> {
    let path = dir.join(FILE_NAME);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(ReadBaselineError::Read { path, source }),
    };
    serde_json::from_str(&text).map(Some).map_err(|source| ReadBaselineError::Parse { path, source })
}

/// The machine baseline of the run in `dir`, or `None` when it has none (`--no-baseline`,
/// lockstep, a run across two hosts, or a run folder from before baselines).
pub fn read(dir: &Path) -> Result<Option<MachineBaseline>, ReadBaselineError> {
    Ok(read_file(dir)?.map(|f| f.baseline))
}

/// The baseline's histograms of the run in `dir`, tagged as [`CpuBaseline::tag`], for
/// `histograms.hlog`; empty when the run has no baseline.
pub fn read_histograms(dir: &Path) -> Result<Vec<(String, LatencyHistogram)>, ReadBaselineError> {
    let Some(file) = read_file(dir)? else { return Ok(Vec::new()) };
    Ok(file
        .baseline
        .cpus
        .iter()
        .zip(&file.histograms)
        .map(|(cpu, buckets)| {
            let mut h = LatencyHistogram::new();
            for (value, count) in buckets {
                for _ in 0..*count {
                    h.record(*value);
                }
            }
            (cpu.tag(), h)
        })
        .collect())
}

/// Each CPU's percentiles on one line: `cpu 0 (SCHED_FIFO 80) p50 2.1 µs p99 14 µs p99.9 80 µs
/// max 27.80 ms | cpu 1 …`.
pub fn format_cpus(b: &MachineBaseline) -> String {
    let one = |c: &CpuBaseline| {
        if c.count == 0 {
            return format!("{} ({}) no wake measured", c.label(), c.policy);
        }
        format!(
            "{} ({}) p50 {} p99 {} p99.9 {} max {}",
            c.label(),
            c.policy,
            format_ns(c.p50_ns),
            format_ns(c.p99_ns),
            format_ns(c.p999_ns),
            format_ns(c.max_ns)
        )
    };
    b.cpus.iter().map(one).collect::<Vec<_>>().join(" | ")
}

/// The summary table's line: what the machine itself did to a thread that only sleeps, so that
/// a late wake or a miss of the pair can be read against it.
pub fn format_line(b: &MachineBaseline) -> String {
    format!(
        "  machine baseline (wake-up lateness of a {} ms timer, {} s before the run): {}",
        b.period_ns as f64 / 1e6,
        b.seconds,
        format_cpus(b)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use pair_runtime::realtime::RtOutcome;
    use std::time::Duration;

    fn probe_result() -> Baseline {
        let thread = |cpu, samples: Vec<u64>| ThreadBaseline {
            cpu,
            outcome: RtOutcome { pinning: cpu.map(Ok), fifo: Some(Ok(80)), ..RtOutcome::default() },
            lateness_ns: samples,
        };
        let mut stalled: Vec<u64> = (1..=1999).map(|i| 2_000 + i).collect();
        stalled.push(27_800_000);
        Baseline {
            duration: Duration::from_secs(2),
            threads: vec![thread(Some(0), stalled), thread(Some(1), (0..2000).map(|i| 5_000 + i).collect())],
        }
    }

    #[test]
    fn the_files_read_back_to_the_same_percentiles_and_histograms() {
        let dir = std::env::temp_dir().join(format!("machine-baseline-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(read(&dir).unwrap().is_none(), "no baseline.json: none");
        assert!(read_histograms(&dir).unwrap().is_empty());
        let measured = MeasuredBaseline::from_probe(&probe_result());
        measured.write(&dir).unwrap();
        let back = read(&dir).unwrap().unwrap();
        assert_eq!(back, measured.baseline);
        assert_eq!((back.cpus[0].count, back.cpus[0].p50_ns, back.cpus[0].max_ns), (2000, 3_000, 27_800_000));
        assert_eq!(back.cpus[0].policy, "SCHED_FIFO 80");
        let hists = read_histograms(&dir).unwrap();
        assert_eq!(hists.iter().map(|(t, _)| t.as_str()).collect::<Vec<_>>(), ["baseline_cpu0", "baseline_cpu1"]);
        for ((_, rebuilt), original) in hists.iter().zip(&measured.histograms) {
            assert_eq!(rebuilt.histogram(), original.histogram());
        }
        let hgrm = std::fs::read_to_string(dir.join("baseline_cpu1.hgrm")).unwrap();
        assert!(hgrm.contains("Total count    =         2000]"), "{hgrm}");
        assert!(!dir.join("baseline.json.partial").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_baseline_json_that_is_not_one_is_refused_with_its_path() {
        let dir = std::env::temp_dir().join(format!("machine-baseline-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(FILE_NAME), "{\"seconds\": 2}").unwrap();
        let err = read(&dir).unwrap_err();
        assert!(matches!(err, ReadBaselineError::Parse { .. }), "{err}");
        assert!(err.to_string().contains("baseline.json is not a machine baseline"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_table_line_gives_each_cpu_its_percentiles_and_policy() {
        let b = MeasuredBaseline::from_probe(&probe_result()).baseline;
        let line = format_line(&b);
        assert!(
            line.starts_with("  machine baseline (wake-up lateness of a 1 ms timer, 2 s before the run): cpu 0 (SCHED_FIFO 80) p50 3000 ns p99 3980 ns p99.9 3998 ns max 27.80 ms | cpu 1 "),
            "{line}"
        );
        assert_eq!(line.lines().count(), 1);
        let unpinned = CpuBaseline { cpu: None, policy: "SCHED_OTHER, unpinned".into(), count: 0, ..b.cpus[0].clone() };
        assert_eq!(unpinned.tag(), "baseline_unpinned");
        let none = MachineBaseline { cpus: vec![unpinned], ..b };
        assert!(
            format_cpus(&none).ends_with("any cpu (SCHED_OTHER, unpinned) no wake measured"),
            "{}",
            format_cpus(&none)
        );
    }
}
