//! Binary twins of the record files: the rows of a CSV record file again, as binary numbers, in a
//! folder of the run folder ([`DIR`]) that the launcher reads and then removes.
//!
//! A launcher that summarises a run and records its `run.mcap` reads back every row the processes
//! have just written; parsing those numbers from text was most of that work (`docs/performance.md`,
//! "Lockstep end to end"). A twin holds the very values of its CSV's rows (the CSV's text is their
//! shortest round-trip form), so reading it gives what parsing the CSV gives. The processes write
//! twins only when asked (`--binary-twins`, which the launcher gives its local pairs).
//!
//! A twin is its CSV's header line, then each row's numbers in column order as little-endian
//! `f64` ([`TELEMETRY`], [`CONTROLLER_LOG`]) or `u64` ([`TIMING`], whose columns are counts and
//! nanosecond stamps beyond `f64`'s exact integers). Its rows reach it after they have reached the
//! CSV, so it may lag the CSV and, after a kill, hold fewer rows; a reader uses it only when it
//! holds as many whole rows as the process's stats file says the CSV holds.

use std::path::{Path, PathBuf};

/// The twins' folder inside a run folder.
pub const DIR: &str = ".binary-rows";

/// Twin of the plant's `telemetry.csv` (`f64` numbers).
pub const TELEMETRY: &str = "telemetry.f64";

/// Twin of the plant's `timing.csv` (`u64` numbers).
pub const TIMING: &str = "timing.u64";

/// Twin of the controller's `controller.csv` (`f64` numbers, as `controller.f64` of `--f64-log`).
pub const CONTROLLER_LOG: &str = "controller.f64";

/// Where the twin named `twin` (one of the constants above) of the run folder `run_dir` is.
pub fn path(run_dir: &Path, twin: &str) -> PathBuf {
    run_dir.join(DIR).join(twin)
}

/// The twin of the record file `csv` (`"telemetry.csv"`, `"timing.csv"`, `"controller.csv"`),
/// if it has one.
pub fn of_csv(csv: &str) -> Option<&'static str> {
    match csv {
        "telemetry.csv" => Some(TELEMETRY),
        "timing.csv" => Some(TIMING),
        "controller.csv" => Some(CONTROLLER_LOG),
        _ => None,
    }
}

/// Bytes a number of a twin takes: both `f64` and `u64` twins hold 8-byte numbers.
pub const NUMBER_BYTES: usize = 8;
