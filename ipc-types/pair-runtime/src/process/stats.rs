//! The stats files each process writes into its run folder and the launcher reads back:
//! `plant_stats.json` and `controller_stats.json`. One typed struct each, serde both ways, so
//! writer and reader cannot drift apart.

use crate::records::RecordFileReport;
use crate::records::reserved::is_placeholder;
use crate::transport::Stranger;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Whether the plant ran against the wall clock or waited for every torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Against the wall clock, with a deadline per cycle.
    Realtime,
    /// Waiting for every torque, as fast as the pair can go.
    Lockstep,
}

/// Why the plant's loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlantEnding {
    /// All cycles ran.
    Completed,
    /// SIGINT or SIGTERM.
    Interrupted,
    /// The controller's node died or left.
    ControllerGone,
    /// The controller refused to start (initial condition outside its funnels).
    ControllerRefusedStart,
    /// Lockstep: the controller's process was alive but did not answer within the stall timeout.
    ControllerStalled,
    /// The plant itself failed (a simulation step or its transport; the console says why). The
    /// records hold every cycle before the failure.
    Failed,
}

/// Why the controller's loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ControllerEnding {
    /// The plant flagged its last sample and it was answered.
    LastSample,
    /// SIGINT or SIGTERM.
    Interrupted,
    /// The plant's node died or left without a last sample.
    PlantGone,
    /// No first sample within the connect timeout.
    NeverConnected,
    /// The first sample violated the law's initial conditions.
    StartRefused,
    /// The controller's transport failed (the console says why). The records hold every step
    /// before the failure.
    Failed,
}

impl std::fmt::Display for Mode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Realtime => "realtime",
            Self::Lockstep => "lockstep",
        })
    }
}

impl std::fmt::Display for PlantEnding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

impl std::fmt::Display for ControllerEnding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

/// `plant_stats.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantStats {
    /// How the loop ended.
    pub ending: PlantEnding,
    /// Real time or lockstep.
    pub mode: Mode,
    /// Cycles run.
    pub cycles: u64,
    /// Cycles planned.
    pub cycles_planned: u64,
    /// Control period h, s.
    pub period_s: f64,
    /// Deadline after each wake-up, µs.
    pub deadline_us: u64,
    /// Cycles with no answer by the deadline (the previous torque was held).
    pub deadline_misses: u64,
    /// Cycles before the controller's first answer (the start-up): no torque was due yet, so
    /// they are not deadline misses.
    #[serde(default)]
    pub startup_cycles: u64,
    /// Cycles on which the plant itself woke later than the deadline.
    pub plant_overruns: u64,
    /// Answers that arrived after their cycle's deadline (dropped).
    pub late_answers: u64,
    /// Answers that arrived in time but could not be applied (wrong contract version or a
    /// non-finite torque; the previous torque was held).
    pub rejected_commands: u64,
    /// Cycles whose command reported a funnel clamp.
    pub funnel_clamp_cycles: u64,
    /// Cycles whose command was the controller's safe output.
    pub safe_output_cycles: u64,
    /// Real time: cycles run with zero torque because the controller was alive but had not
    /// answered for longer than the stall timeout.
    pub stalled_cycles: u64,
    /// Wait strategy name.
    pub wait: String,
    /// Real-time settings obtained.
    pub realtime: String,
    /// Wall time of the cycle loop, s.
    pub loop_wall_s: f64,
    /// CPU time the process used during the cycle loop (all threads), s.
    pub loop_cpu_s: f64,
    /// How complete `telemetry.csv` and `timing.csv` are.
    #[serde(default)]
    pub records: Vec<RecordFileReport>,
    /// Processes seen on the pair's services that are not the pair's (none could publish).
    #[serde(default)]
    pub strangers: Vec<Stranger>,
}

/// `controller_stats.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerStats {
    /// Control law name.
    pub law: String,
    /// How the loop ended.
    pub ending: ControllerEnding,
    /// Samples answered.
    pub answered: u64,
    /// Steps logged to `controller.csv`.
    pub logged: u64,
    /// Steps answered but not logged (the log was full).
    pub log_dropped: u64,
    /// Samples skipped because a newer one was already queued.
    pub skipped_samples: u64,
    /// Samples that never reached the controller: gaps in the cycle numbers not explained by
    /// skipping (the subscriber's queue overflowed and dropped the oldest).
    pub lost_samples: u64,
    /// Samples of another contract version, dropped unanswered.
    pub version_mismatches: u64,
    /// Accepted steps of the law.
    pub steps: u64,
    /// Per joint, steps on which θ_q was clamped into Ω.
    pub q_clamps: Vec<u64>,
    /// Per joint, steps on which θ_x was clamped into Ω.
    pub x_clamps: Vec<u64>,
    /// Samples rejected as non-finite.
    pub rejected_non_finite: u64,
    /// Samples rejected as out of order.
    pub rejected_out_of_order: u64,
    /// Re-synchronisations of the law's clock after a pause longer than its longest sample
    /// interval (see `controller::tracking::RESYNC_SAMPLES`).
    #[serde(default)]
    pub resyncs: u64,
    /// Steps with a torque at its limit.
    pub saturated_steps: u64,
    /// The funnels' δ.
    pub delta: f64,
    /// Per joint, whether the q funnel's wide side is positive.
    pub q_branch_non_negative: Vec<bool>,
    /// Per joint, whether the x funnel's wide side is positive.
    pub x_branch_non_negative: Vec<bool>,
    /// Real-time settings obtained.
    pub realtime: String,
    /// Wait strategy name.
    pub wait: String,
    /// Wall time of the control loop, s (from the first wait to the last answer).
    pub loop_wall_s: f64,
    /// CPU time the process used during the control loop (all threads), s.
    pub loop_cpu_s: f64,
    /// How complete `controller.csv` is.
    #[serde(default)]
    pub records: Vec<RecordFileReport>,
}

/// `bridge_stats.json`: what one host's bridge of a two-host pair carried and refused.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BridgeStats {
    /// "plant" or "controller": the side this bridge stood in for, on its host.
    pub side: String,
    /// The zenoh session id of the other side's bridge it was bound to, if it ever saw one.
    pub peer: Option<String>,
    /// Samples sent to the other side.
    pub to_remote: u64,
    /// Samples handed to the local process.
    pub to_local: u64,
    /// Payloads of the wrong size, refused.
    pub refused_size: u64,
    /// Payloads without this contract's type name, refused.
    pub refused_type: u64,
    /// Samples of another contract version, refused.
    pub refused_version: u64,
    /// Payloads not under the bound peer's key (another session's), refused.
    pub refused_stranger: u64,
    /// Samples out of the pair's cycle order (replays, answers to no sample sent), refused.
    pub refused_order: u64,
    /// Session ids of other bridges of the other side that appeared and were ignored.
    pub ignored_bridges: Vec<String>,
}

impl BridgeStats {
    /// Payloads refused, for every reason.
    pub fn refused(&self) -> u64 {
        self.refused_size + self.refused_type + self.refused_version + self.refused_stranger + self.refused_order
    }
}

/// Writes `value` as pretty JSON to `path`.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    std::fs::write(path, text + "\n")
}

/// Why a stats file could not be read ([`read_json`]).
#[derive(Debug, Error)]
pub enum StatsReadError {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The file still holds the room its process reserved: it never finished it.
    #[error(
        "{}: its process never finished it (it was killed, or is still running); the CSV records beside it hold what was written until then",
        path.display()
    )]
    Unfinished {
        /// The file.
        path: PathBuf,
    },
    /// The file is not the JSON of the expected stats.
    #[error("{}: {source}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What serde found wrong.
        #[source]
        source: serde_json::Error,
    },
}

/// Reads a stats file written by [`write_json`] or a [`crate::records::ReservedFile`], naming
/// the file in the error (and saying so when its process never finished it).
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, StatsReadError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| StatsReadError::Read { path: path.to_path_buf(), source })?;
    if is_placeholder(&text) {
        return Err(StatsReadError::Unfinished { path: path.to_path_buf() });
    }
    serde_json::from_str(&text).map_err(|source| StatsReadError::Parse { path: path.to_path_buf(), source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endings_and_modes_are_written_as_the_words_the_summary_shows() {
        assert_eq!(serde_json::to_string(&PlantEnding::ControllerGone).unwrap(), "\"ControllerGone\"");
        assert_eq!(serde_json::to_string(&Mode::Lockstep).unwrap(), "\"lockstep\"");
    }

    #[test]
    fn a_stats_file_its_process_never_finished_is_named_as_such() {
        let dir = std::env::temp_dir().join(format!("stats-placeholder-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("plant_stats.json");
        let _reserved = crate::records::ReservedFile::create(&path, 1024).unwrap();
        let err = read_json::<PlantStats>(&path).unwrap_err().to_string();
        assert!(err.contains("plant_stats.json: its process never finished it"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn plant_stats_round_trip() {
        let stats = PlantStats {
            ending: PlantEnding::Completed,
            mode: Mode::Realtime,
            cycles: 10,
            cycles_planned: 10,
            period_s: 1e-3,
            deadline_us: 500,
            deadline_misses: 1,
            startup_cycles: 0,
            plant_overruns: 0,
            late_answers: 0,
            rejected_commands: 0,
            funnel_clamp_cycles: 0,
            safe_output_cycles: 0,
            stalled_cycles: 0,
            wait: "event".into(),
            realtime: "off".into(),
            loop_wall_s: 0.01,
            loop_cpu_s: 0.001,
            records: vec![RecordFileReport {
                file: "telemetry.csv".into(),
                rows_recorded: 10,
                rows_written: 4,
                error: Some("No space left on device (os error 28)".into()),
            }],
            strangers: vec![Stranger { pid: 7, node: String::new(), services: vec!["space_arm/p/sensor".into()] }],
        };
        let text = serde_json::to_string(&stats).unwrap();
        assert_eq!(serde_json::from_str::<PlantStats>(&text).unwrap(), stats);
    }
}
