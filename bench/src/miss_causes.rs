//! Why each deadline miss happened, from both processes' records: the plant's `timing.csv` and
//! the controller's `controller_timing.csv`, joined by cycle. Every missed cycle gets exactly one
//! cause, so the counts sum to the deadline misses; start-up cycles (before the controller's
//! first answer) are not misses and get none.
//!
//! The causes, checked in this order for a missed cycle k:
//!
//! 1. `no_answer_stalled`: the plant applied zero torque, the controller was alive but silent
//!    past the stall timeout.
//! 2. `plant_not_running` (woke late): the plant itself woke later than the deadline. Its
//!    overdue cycles then come in a burst, and a controller that expects samples a period apart
//!    answers the newest: the plant's stall, not the controller's.
//! 3. The controller answered k, late (its record for k exists):
//!    - `compute`: its step took more than half the deadline (send − receive);
//!    - `plant_not_running`: the plant's wait for the answer was kept from running longer than
//!      the answer's trip back took;
//!    - `answer_late_in_transit`: the trip back (send → the plant took it) took longer than
//!      the trip there;
//!    - `controller_not_running`: otherwise the controller took the sample late: its process
//!      was not running when the sample came (its wait's longest stall says by how much).
//! 4. The controller never answered k:
//!    - `skipped`: the sample arrived but the controller passed it over for a newer one (after a
//!      stall it answers only the newest);
//!    - `lost`: the sample never reached the controller (its queue overflowed, oldest first);
//!    - `no_answer`: the controller answered nothing after k (it stopped, or is gone).

use crate::run_folder::{Columns, NoColumnError, ReadColumnsError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Why the misses of a run could not be explained by [`miss_causes`].
#[derive(Debug, thiserror::Error)]
pub enum MissCausesError {
    /// `timing.csv` or `controller_timing.csv` lacks a column the causes are read from.
    #[error(transparent)]
    Column(#[from] NoColumnError),
    /// `controller_timing.csv` is there but cannot be read (a missing one is no error: the
    /// controller's causes are then unknown).
    #[error(transparent)]
    ControllerRecords(#[from] ReadColumnsError),
}

/// Why one missed cycle missed: see the [module](self) documentation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum MissCause {
    /// Zero torque: the controller was alive but silent past the stall timeout.
    NoAnswerStalled,
    /// The controller's step took more than half the deadline.
    Compute,
    /// The plant itself was kept from running (woke late, or its answer wait stalled).
    PlantNotRunning,
    /// The answer's trip back took longer than the sample's trip there.
    AnswerLateInTransit,
    /// The controller took the sample late: its process was not running.
    ControllerNotRunning,
    /// The controller passed the sample over for a newer one.
    Skipped,
    /// The sample never reached the controller (its queue overflowed).
    Lost,
    /// The controller answered nothing after this cycle.
    NoAnswer,
}

impl MissCause {
    /// The cause's name in `summary.json` and `misses.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Self::NoAnswerStalled => "no_answer_stalled",
            Self::Compute => "compute",
            Self::PlantNotRunning => "plant_not_running",
            Self::AnswerLateInTransit => "answer_late_in_transit",
            Self::ControllerNotRunning => "controller_not_running",
            Self::Skipped => "skipped",
            Self::Lost => "lost",
            Self::NoAnswer => "no_answer",
        }
    }

    /// How the summary table says it.
    fn phrase(self) -> &'static str {
        match self {
            Self::NoAnswerStalled => "no answer (controller stalled)",
            Self::Compute => "by compute",
            Self::PlantNotRunning => "plant not running",
            Self::AnswerLateInTransit => "answer late in transit",
            Self::ControllerNotRunning => "controller not running",
            Self::Skipped => "skipped for a newer sample",
            Self::Lost => "lost (queue overflowed)",
            Self::NoAnswer => "no answer (controller ended)",
        }
    }
}

/// One missed cycle and what explains it (`misses.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Miss {
    /// The cycle.
    pub cycle: u64,
    /// Its cause.
    pub cause: MissCause,
    /// How late the plant woke, ns.
    pub plant_wake_lateness_ns: u64,
    /// Sample published → controller took it, ns (when it answered).
    pub sensor_ns: Option<u64>,
    /// Controller took the sample → sent the answer, ns (when it answered).
    pub compute_ns: Option<u64>,
    /// Answer sent → the plant took it, ns (when the late answer came within the plant's window).
    pub torque_ns: Option<u64>,
    /// The longest stall of the controller's wait for this sample, ns (when it answered).
    pub controller_stall_ns: Option<u64>,
    /// The longest stall of the plant's wait for the answer, ns.
    pub plant_stall_ns: u64,
}

/// The causes of a run's deadline misses, for `summary.json`.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct MissCauses {
    /// Cause name → missed cycles; sums to the run's deadline misses.
    pub counts: BTreeMap<String, u64>,
    /// The longest the controller was kept from running in a miss it explains, ns.
    pub worst_controller_not_running_ns: u64,
    /// The longest the plant was kept from running in a miss it explains, ns.
    pub worst_plant_not_running_ns: u64,
    /// The longest time from a skipped sample's publication to the controller's taking the newer
    /// one that replaced it, ns: how long the controller was away when it skipped.
    pub worst_skipped_delay_ns: u64,
    /// The controller's largest compute time over every answer, ns, and the budget it is held
    /// to (half the deadline).
    pub max_compute_ns: u64,
    /// Half the deadline, ns: the compute share above which a miss is the controller's compute.
    pub compute_budget_ns: u64,
    /// Whether the controller's records (`controller_timing.csv`) were there; without them the
    /// misses the controller answered late are all `controller_not_running` at best guess.
    pub controller_records: bool,
}

/// The controller's answers by cycle: (cycle, receive, send, skipped before, lost before, stall).
struct Answers {
    rows: Vec<[u64; 6]>,
}

impl Answers {
    fn read(dir: &Path) -> Result<Option<Self>, MissCausesError> {
        let path = dir.join("controller_timing.csv");
        if !path.exists() {
            return Ok(None);
        }
        let c = Columns::read(&path)?;
        let cols: Vec<Vec<f64>> = ["cycle", "receive_ns", "send_ns", "skipped_before", "lost_before", "wait_stall_ns"]
            .iter()
            .map(|n| c.column(n))
            .collect::<Result<_, _>>()?;
        let mut rows: Vec<[u64; 6]> = (0..c.len()).map(|i| std::array::from_fn(|j| cols[j][i] as u64)).collect();
        rows.sort_by_key(|r| r[0]);
        Ok(Some(Self { rows }))
    }

    /// The index of the first answer to a cycle ≥ `cycle`.
    fn first_at_or_after(&self, cycle: u64) -> usize {
        self.rows.partition_point(|r| r[0] < cycle)
    }
}

/// Every missed cycle of the run in `dir` with its cause, and their counts, for a deadline of
/// `deadline_ns`; `timing` is the run's `timing.csv`.
pub fn miss_causes(dir: &Path, timing: &Columns, deadline_ns: u64) -> Result<(Vec<Miss>, MissCauses), MissCausesError> {
    let col = |n: &str| timing.column(n);
    let optional = |n: &str| timing.column(n).unwrap_or_else(|_| vec![0.0; timing.len()]);
    let (cycle, scheduled, wake, publish) = (col("cycle")?, col("scheduled_ns")?, col("wake_ns")?, col("publish_ns")?);
    let (t_recv, missed, stalled) = (col("torque_receive_ns")?, col("missed")?, col("stalled")?);
    let (late, startup, plant_stall) = (optional("late"), optional("startup"), optional("answer_wait_stall_ns"));
    let answers = Answers::read(dir)?;
    let budget = deadline_ns / 2;
    let mut causes = MissCauses {
        compute_budget_ns: budget,
        controller_records: answers.is_some(),
        max_compute_ns: answers
            .as_ref()
            .map_or(0, |a| a.rows.iter().map(|r| r[2].saturating_sub(r[1])).max().unwrap_or(0)),
        ..MissCauses::default()
    };
    let mut misses = Vec::new();
    for i in 0..timing.len() {
        if missed[i] == 0.0 || startup[i] != 0.0 {
            continue;
        }
        let k = cycle[i] as u64;
        let lateness = if scheduled[i] > 0.0 { (wake[i] - scheduled[i]).max(0.0) as u64 } else { 0 };
        let mut miss = Miss {
            cycle: k,
            cause: MissCause::NoAnswer,
            plant_wake_lateness_ns: lateness,
            sensor_ns: None,
            compute_ns: None,
            torque_ns: None,
            controller_stall_ns: None,
            plant_stall_ns: plant_stall[i] as u64,
        };
        // The controller's answer to k, or else its first answer after k.
        let answer = answers.as_ref().and_then(|a| a.rows.get(a.first_at_or_after(k)));
        miss.cause = if stalled[i] != 0.0 {
            MissCause::NoAnswerStalled
        } else if lateness > deadline_ns {
            MissCause::PlantNotRunning
        } else {
            match answer {
                Some(r) if r[0] == k => {
                    let sensor = (r[1] as f64 - publish[i]).max(0.0) as u64;
                    let compute = r[2].saturating_sub(r[1]);
                    let torque = (late[i] != 0.0).then(|| (t_recv[i] - r[2] as f64).max(0.0) as u64);
                    miss.sensor_ns = Some(sensor);
                    miss.compute_ns = Some(compute);
                    miss.torque_ns = torque;
                    miss.controller_stall_ns = Some(r[5]);
                    if compute > budget {
                        MissCause::Compute
                    } else if torque.is_some_and(|t| t > sensor && miss.plant_stall_ns > t / 2) {
                        MissCause::PlantNotRunning
                    } else if torque.is_some_and(|t| t > sensor) {
                        MissCause::AnswerLateInTransit
                    } else {
                        MissCause::ControllerNotRunning
                    }
                }
                Some(r) => {
                    // Of the cycles between the previous answer and this one, the newest
                    // `skipped_before` arrived and were passed over; the older never came.
                    if k >= r[0].saturating_sub(r[3]) {
                        let delay = (r[1] as f64 - publish[i]).max(0.0) as u64;
                        causes.worst_skipped_delay_ns = causes.worst_skipped_delay_ns.max(delay);
                        MissCause::Skipped
                    } else {
                        MissCause::Lost
                    }
                }
                None => MissCause::NoAnswer,
            }
        };
        match miss.cause {
            MissCause::ControllerNotRunning => {
                let by = miss.controller_stall_ns.unwrap_or(0).max(miss.sensor_ns.unwrap_or(0));
                causes.worst_controller_not_running_ns = causes.worst_controller_not_running_ns.max(by);
            }
            MissCause::PlantNotRunning => {
                let by = lateness.max(miss.plant_stall_ns);
                causes.worst_plant_not_running_ns = causes.worst_plant_not_running_ns.max(by);
            }
            _ => {}
        }
        *causes.counts.entry(miss.cause.name().to_owned()).or_default() += 1;
        misses.push(miss);
    }
    Ok((misses, causes))
}

/// The summary table's line on the misses, e.g. "deadline misses 35: 18 controller not running
/// (up to 9.1 ms), 15 skipped for a newer sample, 2 lost (queue overflowed); 0 by compute (max 32
/// µs of a 250 µs budget)".
pub fn format_line(deadline_misses: u64, c: &MissCauses) -> String {
    let order = [
        MissCause::ControllerNotRunning,
        MissCause::PlantNotRunning,
        MissCause::NoAnswerStalled,
        MissCause::Skipped,
        MissCause::Lost,
        MissCause::AnswerLateInTransit,
        MissCause::NoAnswer,
    ];
    let mut parts = Vec::new();
    for cause in order {
        let n = c.counts.get(cause.name()).copied().unwrap_or(0);
        if n == 0 {
            continue;
        }
        let detail = match cause {
            MissCause::ControllerNotRunning => {
                format!(" (up to {})", crate::histogram::format_ns(c.worst_controller_not_running_ns))
            }
            MissCause::PlantNotRunning => {
                format!(" (up to {})", crate::histogram::format_ns(c.worst_plant_not_running_ns))
            }
            MissCause::Skipped => {
                format!(
                    " (the newer one taken up to {} after it)",
                    crate::histogram::format_ns(c.worst_skipped_delay_ns)
                )
            }
            _ => String::new(),
        };
        parts.push(format!("{n} {}{detail}", cause.phrase()));
    }
    let compute = c.counts.get(MissCause::Compute.name()).copied().unwrap_or(0);
    let causes = if parts.is_empty() { String::new() } else { format!("{}; ", parts.join(", ")) };
    let note =
        if c.controller_records { "" } else { " (no controller_timing.csv: causes on the controller's side unknown)" };
    format!(
        "deadline misses {deadline_misses}: {causes}{compute} by compute (max {} of a {} budget){note}",
        crate::histogram::format_ns(c.max_compute_ns),
        crate::histogram::format_ns(c.compute_budget_ns)
    )
}

/// Writes `misses.csv` into `dir`: one row per missed cycle with its cause and the stamps that
/// explain it (empty where unknown).
pub fn write_misses_csv(dir: &Path, misses: &[Miss]) -> std::io::Result<()> {
    use std::fmt::Write as _;
    let opt = |v: Option<u64>| v.map_or(String::new(), |v| v.to_string());
    let mut text = String::from(
        "cycle,cause,plant_wake_lateness_ns,sensor_ns,compute_ns,torque_ns,controller_stall_ns,plant_stall_ns\n",
    );
    for m in misses {
        let _ = writeln!(
            text,
            "{},{},{},{},{},{},{},{}",
            m.cycle,
            m.cause.name(),
            m.plant_wake_lateness_ns,
            opt(m.sensor_ns),
            opt(m.compute_ns),
            opt(m.torque_ns),
            opt(m.controller_stall_ns),
            m.plant_stall_ns
        );
    }
    std::fs::write(dir.join("misses.csv"), text)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run folder with the given timing rows (cycle, scheduled, wake, publish, torque receive,
    /// missed, stalled, late, startup, plant stall) and controller rows (cycle, receive, send,
    /// skipped before, lost before, stall).
    fn folder(name: &str, timing: &[[u64; 10]], answers: &[[u64; 6]]) -> (std::path::PathBuf, Columns) {
        let dir = std::env::temp_dir().join(format!("miss-causes-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut t = String::from(
            "cycle,scheduled_ns,wake_ns,publish_ns,torque_receive_ns,missed,stalled,late,startup,answer_wait_stall_ns\n",
        );
        for r in timing {
            t.push_str(&r.map(|v| v.to_string()).join(","));
            t.push('\n');
        }
        std::fs::write(dir.join("timing.csv"), t).unwrap();
        let mut c = String::from("cycle,receive_ns,send_ns,skipped_before,lost_before,wait_stall_ns\n");
        for r in answers {
            c.push_str(&r.map(|v| v.to_string()).join(","));
            c.push('\n');
        }
        std::fs::write(dir.join("controller_timing.csv"), c).unwrap();
        let columns = Columns::read(&dir.join("timing.csv")).unwrap();
        (dir, columns)
    }

    const MS: u64 = 1_000_000;

    #[test]
    fn each_miss_gets_the_cause_its_stamps_show_and_the_counts_sum_to_the_misses() {
        let deadline = 500_000;
        // Cycle k is scheduled at k ms; publish 5 µs after the wake.
        let at = |k: u64| k * MS + 10 * MS;
        let timing = [
            // 0: start-up (no answer yet).
            [0, at(0), at(0), at(0) + 5_000, 0, 1, 0, 0, 1, 0],
            // 1: answered in time.
            [1, at(1), at(1), at(1) + 5_000, at(1) + 40_000, 0, 0, 0, 0, 0],
            // 2: controller took the sample 4 ms late (its wait stalled 4 ms).
            [2, at(2), at(2), at(2) + 5_000, 0, 1, 0, 0, 0, 0],
            // 3: the step took 700 µs.
            [3, at(3), at(3), at(3) + 5_000, 0, 1, 0, 0, 0, 0],
            // 4 and 5: no answer; the controller answered 6 after skipping 5 (4 was lost).
            [4, at(4), at(4), at(4) + 5_000, 0, 1, 0, 0, 0, 0],
            [5, at(5), at(5), at(5) + 5_000, 0, 1, 0, 0, 0, 0],
            [6, at(6), at(6), at(6) + 5_000, at(6) + 30_000, 0, 0, 0, 0, 0],
            // 7: the plant woke 2 ms late.
            [7, at(7), at(7) + 2 * MS, at(7) + 2 * MS + 5_000, 0, 1, 0, 0, 0, 0],
            // 8: the answer was sent in 20 µs but the plant took it 3 ms later (late, in window).
            [8, at(8), at(8), at(8) + 5_000, at(8) + 3 * MS, 1, 0, 1, 0, 0],
            // 9: stalled; 10: nothing after.
            [9, at(9), at(9), at(9) + 5_000, 0, 1, 1, 0, 0, 0],
            [10, at(10), at(10), at(10) + 5_000, 0, 1, 0, 0, 0, 0],
        ];
        let answers = [
            [1, at(1) + 10_000, at(1) + 20_000, 0, 0, 100],
            [2, at(2) + 4 * MS, at(2) + 4 * MS + 10_000, 0, 0, 4 * MS],
            [3, at(3) + 10_000, at(3) + 710_000, 0, 0, 100],
            [6, at(6) + 10_000, at(6) + 20_000, 1, 1, 100],
            [7, at(7) + 3 * MS, at(7) + 3 * MS + 10_000, 0, 0, 100],
            [8, at(8) + 10_000, at(8) + 20_000, 0, 0, 100],
        ];
        let (dir, timing) = folder("each", &timing, &answers);
        let (misses, causes) = miss_causes(&dir, &timing, deadline).unwrap();
        let got: Vec<(u64, &str)> = misses.iter().map(|m| (m.cycle, m.cause.name())).collect();
        assert_eq!(
            got,
            [
                (2, "controller_not_running"),
                (3, "compute"),
                (4, "lost"),
                (5, "skipped"),
                (7, "plant_not_running"),
                (8, "answer_late_in_transit"),
                (9, "no_answer_stalled"),
                (10, "no_answer"),
            ]
        );
        assert_eq!(causes.counts.values().sum::<u64>(), 8, "every miss but the start-up");
        assert_eq!(causes.worst_controller_not_running_ns, 4 * MS);
        assert_eq!(causes.max_compute_ns, 700_000);
        let line = format_line(8, &causes);
        assert!(line.starts_with("deadline misses 8: 1 controller not running (up to 4000.0 µs)"), "{line}");
        assert!(line.contains("1 by compute (max 700.0 µs of a 250.0 µs budget)"), "{line}");
        write_misses_csv(&dir, &misses).unwrap();
        let written = std::fs::read_to_string(dir.join("misses.csv")).unwrap();
        assert_eq!(written.lines().count(), 9);
        assert!(written.lines().nth(1).unwrap().starts_with("2,controller_not_running,0,3995000,10000,,4000000,0"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
