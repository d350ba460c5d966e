//! The summary of one run: deadline misses, funnel clamps, latency percentiles and, per joint,
//! how the errors behaved against their funnels. Written as `summary.json` and printed as a table.

use crate::control_loss::{ControlLoss, control_loss};
use crate::histogram::{LatencyHistogram, Percentiles, format_ns};
use crate::machine_baseline::ReadBaselineError;
use crate::miss_causes::{MissCauses, MissCausesError, miss_causes};
use crate::run_folder::{Columns, NoColumnError, ReadColumnsError};
use controller::ControllerScenario;
use controller::diagnostics_log::CSV_NAME;
use controller::performance::{DecayProfile, PerformanceFunction};
use ipc_types::JOINT_COUNT;
use pair_runtime::process::stats::{
    BridgeStats, ControllerEnding, ControllerStats, Mode, PlantEnding, PlantStats, StatsReadError, read_json,
};
use pair_runtime::records::RecordFileReport;
use pair_runtime::transport::Stranger;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Names of the latency histograms, in report order.
pub const LATENCY_NAMES: [&str; 5] = ["round_trip", "compute", "sensor_one_way", "torque_one_way", "wake_lateness"];

/// Percentiles of one latency, ns.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
pub struct LatencyPercentiles {
    /// Samples.
    pub count: u64,
    /// Median.
    pub p50: u64,
    /// 99th percentile.
    pub p99: u64,
    /// 99.9th percentile.
    pub p999: u64,
    /// Largest.
    pub max: u64,
}

impl From<Percentiles> for LatencyPercentiles {
    fn from(p: Percentiles) -> Self {
        Self { count: p.count, p50: p.p50, p99: p.p99, p999: p.p999, max: p.max }
    }
}

/// How one joint did.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct JointSummary {
    /// 1-based joint index.
    pub joint: usize,
    /// max |q̃| over t ≥ T, rad; `None` when no step was logged at or after T
    /// ([`Summary::after_t_note`] says why).
    pub worst_abs_q_err_after_t: Option<f64>,
    /// α^T_q: the steady-state half-width of the q funnel (wide side), rad.
    pub bound_q: f64,
    /// max |x| over t ≥ T, rad/s; `None` as above.
    pub worst_abs_x_after_t: Option<f64>,
    /// α^T_x, rad/s.
    pub bound_x: f64,
    /// Time of the last entry of q̃ into its steady-state region D_q (side-aware, δ on the narrow
    /// side); `None` if it ends outside or no step was logged.
    pub settled_at_s: Option<f64>,
    /// Same for x and D_x.
    pub x_settled_at_s: Option<f64>,
    /// max |τ| commanded, N m.
    pub max_abs_tau: f64,
    /// q̃ strictly inside its funnel (−δα, α) or (−α, δα) at every logged step; `None` when the
    /// controller logged no step (it never started).
    pub q_inside_funnel_always: Option<bool>,
    /// x strictly inside its funnel at every logged step; `None` as above.
    pub x_inside_funnel_always: Option<bool>,
    /// q̃ inside D_q at every step from T on; `None` when no step was logged at or after T.
    pub q_inside_steady_region_after_t: Option<bool>,
    /// x inside D_x at every step from T on; `None` as above.
    pub x_inside_steady_region_after_t: Option<bool>,
}

/// What [`summarize`] made of a run: its summary and the latency histograms behind it.
#[derive(Debug)]
pub struct Summarized {
    /// The summary.
    pub summary: Summary,
    /// The latency histograms, by name, from `timing.csv`.
    pub histograms: BTreeMap<&'static str, LatencyHistogram>,
}

/// The summary of one pair's run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Summary {
    /// Pair name.
    pub pair: String,
    /// Real time or lockstep.
    pub mode: Mode,
    /// Control law name.
    pub law: String,
    /// How the plant's loop ended.
    pub plant_ending: PlantEnding,
    /// How the controller's loop ended.
    pub controller_ending: ControllerEnding,
    /// Cycles run.
    pub cycles: u64,
    /// Cycles planned.
    pub cycles_planned: u64,
    /// Control period h, s.
    pub period_s: f64,
    /// Cycles whose torque did not arrive by the deadline (previous torque held), after the
    /// start-up.
    pub deadline_misses: u64,
    /// Why each of them missed: cause → count, summing to `deadline_misses` (see
    /// [`crate::miss_causes`]).
    #[serde(default)]
    pub miss_causes: MissCauses,
    /// Cycles before the controller's first answer: no torque was due yet, so they are not misses.
    #[serde(default)]
    pub startup_cycles: u64,
    /// Cycles on which the plant itself woke later than the deadline (its own overrun; the
    /// controller's deadline then runs from the actual wake-up).
    pub plant_overruns: u64,
    /// Answers that arrived after their cycle's deadline.
    pub late_answers: u64,
    /// Answers that arrived in time but could not be applied (the previous torque was held).
    pub rejected_commands: u64,
    /// Sensor samples the controller skipped because a newer one was queued.
    pub skipped_samples: u64,
    /// Sensor samples that never reached the controller (its queue overflowed).
    pub lost_samples: u64,
    /// Sensor samples of another contract version, dropped unanswered.
    pub version_mismatches: u64,
    /// Real-time cycles run with zero torque while the controller was stalled.
    pub stalled_cycles: u64,
    /// Where the arm was not controlled after the start-up (zero torque instead of a law's
    /// output: a stalled controller, or its safe output for samples it rejected). A run with any
    /// such cycle says so in the table and `launch` exits 4.
    #[serde(default)]
    pub control_lost: ControlLoss,
    /// Whether the controller started (accepted a first sample); without it there are no funnel
    /// results.
    pub controller_started: bool,
    /// Why the "after T" fields are `None`, when they are.
    pub after_t_note: Option<String>,
    /// The law's steps the funnel results cover: rows of `controller.csv` that are steps, not
    /// the safe output answering a rejected sample (whose logged signals are the last step's).
    #[serde(default)]
    pub law_steps: u64,
    /// Funnel clamp events (joints × steps), q and x together.
    pub funnel_clamps: u64,
    /// Prescribed settling time T, s.
    pub settling_time_s: f64,
    /// Latency percentiles by name, ns.
    pub latency_ns: BTreeMap<String, LatencyPercentiles>,
    /// Per-joint results.
    pub joints: Vec<JointSummary>,
    /// Real-time settings the plant got.
    pub plant_realtime: String,
    /// Real-time settings the controller got.
    pub controller_realtime: String,
    /// Wait strategy.
    pub wait: String,
    /// Wall time of the plant's cycle loop, s.
    pub loop_wall_s: f64,
    /// CPU time of the plant process over its loop, as a fraction of the loop's wall time.
    pub plant_cpu_fraction: f64,
    /// CPU time of the controller process over its loop, as a fraction of the loop's wall time.
    pub controller_cpu_fraction: f64,
    /// Record files that do not hold every recorded row, one line each ("telemetry.csv: 2344 of
    /// 10000 rows written (No space left on device …)"); the summary's other fields come from
    /// what the files hold.
    pub incomplete_records: Vec<String>,
    /// Processes that opened the pair's services without being its plant or controller. None of
    /// them could publish (one publisher per direction), so nothing of theirs was answered or
    /// applied.
    pub strangers: Vec<Stranger>,
    /// The machine's wake-up lateness on the pair's CPUs just before the run (`baseline.json`);
    /// `None` without one (`--no-baseline`, lockstep).
    #[serde(default)]
    pub machine_baseline: Option<crate::machine_baseline::MachineBaseline>,
}

/// The latency samples of a run, ns, by name, from its `timing.csv`: wake lateness for every
/// real-time cycle, the four transport/compute latencies for every cycle that was answered. The
/// error names a column the file lacks (`rejected` and `late` may be missing, as in older files).
pub fn latency_samples(timing: &Columns) -> Result<BTreeMap<&'static str, Vec<u64>>, NoColumnError> {
    let col = |n: &str| timing.column(n);
    let (scheduled, wake, publish) = (col("scheduled_ns")?, col("wake_ns")?, col("publish_ns")?);
    let (c_recv, c_send, t_recv, missed) =
        (col("controller_receive_ns")?, col("controller_send_ns")?, col("torque_receive_ns")?, col("missed")?);
    // A rejected command's stamps are not trusted (it may be of another layout). A late answer's
    // are data: its cycle missed, and its round trip belongs in the tail.
    let rejected = col("rejected").unwrap_or_else(|_| vec![0.0; timing.len()]);
    let late = col("late").unwrap_or_else(|_| vec![0.0; timing.len()]);
    let mut out: BTreeMap<&'static str, Vec<u64>> = LATENCY_NAMES.iter().map(|n| (*n, Vec::new())).collect();
    let diff = |a: f64, b: f64| (a - b).max(0.0) as u64;
    let mut push = |name: &'static str, v: u64| out.get_mut(name).expect("named").push(v);
    for i in 0..timing.len() {
        if scheduled[i] > 0.0 {
            push("wake_lateness", diff(wake[i], scheduled[i]));
        }
        if (missed[i] != 0.0 && late[i] == 0.0) || rejected[i] != 0.0 {
            continue;
        }
        push("sensor_one_way", diff(c_recv[i], publish[i]));
        push("compute", diff(c_send[i], c_recv[i]));
        push("torque_one_way", diff(t_recv[i], c_send[i]));
        push("round_trip", diff(t_recv[i], publish[i]));
    }
    Ok(out)
}

/// The latency histograms of a run, from its `timing.csv` (see [`latency_samples`]).
pub fn latency_histograms(timing: &Columns) -> Result<BTreeMap<&'static str, LatencyHistogram>, NoColumnError> {
    Ok(latency_samples(timing)?
        .into_iter()
        .map(|(name, samples)| {
            let mut h = LatencyHistogram::new();
            samples.into_iter().for_each(|v| h.record(v));
            (name, h)
        })
        .collect())
}

/// Whether `e` lies strictly inside the funnel of half-width `alpha` on branch `non_negative`.
fn inside(e: f64, alpha: f64, delta: f64, non_negative: bool) -> bool {
    if non_negative { e > -delta * alpha && e < alpha } else { e > -alpha && e < delta * alpha }
}

/// Why a run's [`Summary`] could not be built by [`summarize`].
#[derive(Debug, thiserror::Error)]
pub enum SummarizeError {
    /// `plant_stats.json` or `controller_stats.json` is missing, was never finished (its process
    /// was killed) or is not the stats file of this version.
    #[error(transparent)]
    Stats(#[from] StatsReadError),
    /// `timing.csv` or `controller.csv` cannot be read.
    #[error(transparent)]
    Records(#[from] ReadColumnsError),
    /// `timing.csv` or `controller.csv` lacks a column the summary is made of.
    #[error(transparent)]
    Column(#[from] NoColumnError),
    /// The deadline misses could not be explained.
    #[error(transparent)]
    MissCauses(#[from] MissCausesError),
    /// `baseline.json` is there but cannot be read.
    #[error(transparent)]
    Baseline(#[from] ReadBaselineError),
}

/// The rows of `controller.csv` that are the law's steps, and their times.
struct LawSteps<'a> {
    log: &'a Columns,
    /// Indexes of the rows that are steps: not the safe output answering a rejected sample,
    /// which repeats the last step's signals and would make a stretch without control look like
    /// one with it.
    rows: Vec<usize>,
    /// Their sample times, s.
    t: Vec<f64>,
}

impl<'a> LawSteps<'a> {
    fn of(log: &'a Columns) -> Result<Self, NoColumnError> {
        let row_status = log.column("status")?;
        let rows = (0..log.len()).filter(|&k| (row_status[k] as u32) & ipc_types::status::REJECTED_MASK == 0).collect();
        let mut steps = Self { log, rows, t: Vec::new() };
        steps.t = steps.column("t_s")?;
        Ok(steps)
    }

    /// Column `name` at the steps.
    fn column(&self, name: &str) -> Result<Vec<f64>, NoColumnError> {
        let column = self.log.column(name)?;
        Ok(self.rows.iter().map(|&k| column[k]).collect())
    }

    /// Whether a step was logged at or after `t_settle`.
    fn any_after(&self, t_settle: f64) -> bool {
        self.t.iter().any(|tk| *tk >= t_settle)
    }
}

/// Why the "after T" results are unknown, when they are: no step, a run that ended before T, or
/// a law whose last step came before T.
fn after_t_note(steps: &LawSteps, t_settle: f64, run_ended_s: f64) -> Option<String> {
    match (steps.rows.is_empty(), steps.any_after(t_settle)) {
        (true, _) => Some("the controller logged no step, so nothing is known of the funnels".to_owned()),
        (false, false) if run_ended_s < t_settle => Some(format!(
            "the run ended at t = {run_ended_s:.3} s, before T = {t_settle} s: nothing is known of the steady-state regions"
        )),
        (false, false) => Some(format!(
            "the law's last step was at t = {:.3} s, before T = {t_settle} s (the run went on to t = {run_ended_s:.3} s without control): nothing is known of the steady-state regions",
            steps.t.last().copied().unwrap_or(0.0)
        )),
        (false, true) => None,
    }
}

/// How joint `i` (0-based) did over the law's `steps`.
fn joint_summary(
    i: usize,
    steps: &LawSteps,
    scenario: &ControllerScenario,
    ctrl: &ControllerStats,
) -> Result<JointSummary, NoColumnError> {
    let c = &scenario.controller;
    let (t_settle, delta, t) = (c.settling_time_s, c.delta, &steps.t);
    let j = i + 1;
    let q_err = steps.column(&format!("q_err_{j}"))?;
    let x = steps.column(&format!("x_{j}"))?;
    let alpha_q_logged = steps.column(&format!("alpha_q_{j}"))?;
    let alpha_x = steps.column(&format!("alpha_x_{j}"))?;
    let tau = steps.column(&format!("tau_{j}"))?;
    // A law without a q funnel (traditional PPC) is judged against the PTPPC's q funnel: the
    // "practical bound" of the paper's comparison.
    let profile = DecayProfile::PrescribedTime { settling_time_s: t_settle, gamma: c.gamma };
    let q_funnel = PerformanceFunction { profile, initial: c.funnel_q.initial.0[i], steady: c.funnel_q.steady.0[i] };
    let (bound_q, bound_x) = (c.funnel_q.steady.0[i], c.funnel_x.steady.0[i]);
    let branch = |side: &[bool]| side.get(i).copied().unwrap_or(true);
    let (qb, xb) = (branch(&ctrl.q_branch_non_negative), branch(&ctrl.x_branch_non_negative));
    let logged = !steps.rows.is_empty();
    let after = logged && steps.any_after(t_settle);
    let mut js = JointSummary {
        joint: j,
        worst_abs_q_err_after_t: after.then_some(0.0),
        bound_q,
        worst_abs_x_after_t: after.then_some(0.0),
        bound_x,
        settled_at_s: logged.then_some(0.0),
        x_settled_at_s: logged.then_some(0.0),
        max_abs_tau: tau.iter().fold(0.0, |m, v| m.max(v.abs())),
        q_inside_funnel_always: logged.then_some(true),
        x_inside_funnel_always: logged.then_some(true),
        q_inside_steady_region_after_t: after.then_some(true),
        x_inside_steady_region_after_t: after.then_some(true),
    };
    let and = |flag: &mut Option<bool>, v: bool| {
        if let Some(f) = flag {
            *f &= v;
        }
    };
    let max = |worst: &mut Option<f64>, v: f64| {
        if let Some(w) = worst {
            *w = w.max(v);
        }
    };
    for k in 0..steps.rows.len() {
        let alpha_q = if alpha_q_logged[k].is_finite() { alpha_q_logged[k] } else { q_funnel.value(t[k]) };
        and(&mut js.q_inside_funnel_always, inside(q_err[k], alpha_q, delta, qb));
        and(&mut js.x_inside_funnel_always, inside(x[k], alpha_x[k], delta, xb));
        let q_steady = inside(q_err[k], bound_q, delta, qb);
        let x_steady = inside(x[k], bound_x, delta, xb);
        let next_t = t.get(k + 1).copied();
        if !q_steady {
            js.settled_at_s = next_t;
        }
        if !x_steady {
            js.x_settled_at_s = next_t;
        }
        if t[k] >= t_settle {
            max(&mut js.worst_abs_q_err_after_t, q_err[k].abs());
            max(&mut js.worst_abs_x_after_t, x[k].abs());
            and(&mut js.q_inside_steady_region_after_t, q_steady);
            and(&mut js.x_inside_steady_region_after_t, x_steady);
        }
    }
    Ok(js)
}

/// Builds the summary of the run in `dir` for `scenario`, with the latency histograms it was made
/// from (for [`write_histograms_of`], so that `timing.csv` is read once).
pub fn summarize(dir: &Path, scenario: &ControllerScenario, pair: &str) -> Result<Summarized, SummarizeError> {
    let plant: PlantStats = read_json(&dir.join("plant_stats.json"))?;
    let ctrl: ControllerStats = read_json(&dir.join("controller_stats.json"))?;
    // The two files are read side by side, from their binary twins where the launcher asked for
    // them: after a lockstep run the reading is most of what the launcher does
    // (docs/performance.md, "Lockstep end to end").
    let timing_rows = RecordFileReport::rows_written_to(&plant.records, "timing.csv");
    let log_rows = RecordFileReport::rows_written_to(&ctrl.records, CSV_NAME);
    let (timing, log) = std::thread::scope(|scope| {
        let log = scope.spawn(|| crate::run_folder::read_controller_log(dir, log_rows));
        let timing = crate::run_folder::read_record(dir, "timing.csv", timing_rows);
        (timing, log.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
    });
    let (timing, log) = (timing?, log?);
    let hist = latency_histograms(&timing)?;
    let steps = LawSteps::of(&log)?;
    let t_settle = scenario.controller.settling_time_s;
    let after_t_note = after_t_note(&steps, t_settle, plant.cycles as f64 * plant.period_s);
    let control_lost = control_loss(&timing, plant.period_s)?;
    let (_, causes) = miss_causes(dir, &timing, plant.deadline_us * 1000)?;
    let joints = (0..JOINT_COUNT).map(|i| joint_summary(i, &steps, scenario, &ctrl)).collect::<Result<Vec<_>, _>>()?;
    let summary = Summary {
        pair: pair.to_owned(),
        mode: plant.mode,
        law: ctrl.law,
        plant_ending: plant.ending,
        controller_ending: ctrl.ending,
        cycles: plant.cycles,
        cycles_planned: plant.cycles_planned,
        period_s: plant.period_s,
        deadline_misses: plant.deadline_misses,
        miss_causes: causes,
        startup_cycles: plant.startup_cycles,
        plant_overruns: plant.plant_overruns,
        late_answers: plant.late_answers,
        rejected_commands: plant.rejected_commands,
        skipped_samples: ctrl.skipped_samples,
        lost_samples: ctrl.lost_samples,
        version_mismatches: ctrl.version_mismatches,
        stalled_cycles: plant.stalled_cycles,
        control_lost,
        controller_started: ctrl.steps > 0,
        after_t_note,
        law_steps: steps.rows.len() as u64,
        funnel_clamps: ctrl.q_clamps.iter().chain(&ctrl.x_clamps).sum(),
        settling_time_s: t_settle,
        latency_ns: hist.iter().map(|(k, h)| ((*k).to_owned(), h.percentiles().into())).collect(),
        joints,
        plant_realtime: plant.realtime,
        controller_realtime: ctrl.realtime,
        wait: plant.wait,
        loop_wall_s: plant.loop_wall_s,
        plant_cpu_fraction: plant.loop_cpu_s / plant.loop_wall_s.max(1e-9),
        controller_cpu_fraction: ctrl.loop_cpu_s / ctrl.loop_wall_s.max(1e-9),
        incomplete_records: plant
            .records
            .iter()
            .chain(&ctrl.records)
            .filter(|r| !r.is_complete())
            .map(|r| r.describe())
            .collect(),
        strangers: plant.strangers,
        machine_baseline: crate::machine_baseline::read(dir)?,
    };
    Ok(Summarized { summary, histograms: hist })
}

/// Why `misses.csv` could not be written by [`write_misses`].
#[derive(Debug, thiserror::Error)]
pub enum WriteMissesError {
    /// `timing.csv` cannot be read.
    #[error(transparent)]
    Timing(#[from] ReadColumnsError),
    /// The misses could not be explained.
    #[error(transparent)]
    MissCauses(#[from] MissCausesError),
    /// The file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
}

/// Writes `misses.csv` into `dir`: every deadline miss of the run with its cause (see
/// [`crate::miss_causes`]), for a deadline of `deadline_ns`.
pub fn write_misses(dir: &Path, deadline_ns: u64) -> Result<(), WriteMissesError> {
    let timing = Columns::read(&dir.join("timing.csv"))?;
    let (misses, _) = miss_causes(dir, &timing, deadline_ns)?;
    crate::miss_causes::write_misses_csv(dir, &misses)
        .map_err(|source| WriteMissesError::Write { path: dir.join("misses.csv"), source })
}

/// Why the histograms could not be written by [`write_histograms`].
#[derive(Debug, thiserror::Error)]
pub enum WriteHistogramsError {
    /// `timing.csv` cannot be read.
    #[error(transparent)]
    Timing(#[from] ReadColumnsError),
    /// `timing.csv` lacks a column of the latencies.
    #[error(transparent)]
    Column(#[from] NoColumnError),
    /// `baseline.json` is there but cannot be read (its histograms go into `histograms.hlog`).
    #[error(transparent)]
    Baseline(#[from] ReadBaselineError),
    /// A histogram file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
}

/// Writes the run's histograms (`<name>.hgrm` each, and `histograms.hlog`) into `dir`, from its
/// `timing.csv`.
pub fn write_histograms(dir: &Path, duration_s: f64) -> Result<(), WriteHistogramsError> {
    let timing = Columns::read(&dir.join("timing.csv"))?;
    write_histograms_of(dir, &latency_histograms(&timing)?, duration_s)
}

/// Writes `hist` (as [`latency_histograms`] made them) into `dir` as [`write_histograms`] does.
pub fn write_histograms_of(
    dir: &Path,
    hist: &BTreeMap<&'static str, LatencyHistogram>,
    duration_s: f64,
) -> Result<(), WriteHistogramsError> {
    let write = |path: PathBuf, fill: &dyn Fn(&mut Vec<u8>) -> std::io::Result<()>| {
        let mut out = Vec::new();
        fill(&mut out)
            .and_then(|()| std::fs::write(&path, out))
            .map_err(|source| WriteHistogramsError::Write { path, source })
    };
    for (name, h) in hist {
        write(dir.join(format!("{name}.hgrm")), &|out| h.write_hgrm(out))?;
    }
    let mut named: Vec<(&str, &LatencyHistogram)> = hist.iter().map(|(k, v)| (*k, v)).collect();
    let baseline = crate::machine_baseline::read_histograms(dir)?;
    named.extend(baseline.iter().map(|(tag, h)| (tag.as_str(), h)));
    write(dir.join("histograms.hlog"), &|out| crate::histogram::write_interval_log(&named, duration_s, out))
}

/// The summary as a human-readable table.
pub fn format_table(s: &Summary) -> String {
    let mut out = header_lines(s);
    out.push_str(&latency_table(&s.latency_ns, |_| ""));
    out.push_str(&format!(
        "  {:<6}{:>14}{:>10}{:>14}{:>10}{:>12}{:>12}  {}\n",
        "joint", "|q~| after T", "bound_q", "|x| after T", "bound_x", "settled at", "max|tau|", "funnels held"
    ));
    if !s.controller_started {
        out.push_str("  the controller never started: no funnel results\n");
        return out;
    }
    s.joints.iter().for_each(|j| out.push_str(&joint_row(j)));
    out.push_str(&footnotes(s));
    out
}

/// The table's lines above the latencies: the run, its misses, start-up, control, settings,
/// records, strangers, loop speed and the machine baseline.
fn header_lines(s: &Summary) -> String {
    let mut out = String::new();
    let lost =
        if s.control_lost.any() { format!(" · CONTROL LOST {:.3} s", s.control_lost.seconds) } else { String::new() };
    out.push_str(&format!(
        "pair {} · {} · {} · {} of {} cycles · deadline misses {} · plant overruns {} · funnel clamps {}{lost} · plant {}, controller {}\n",
        s.pair,
        s.law,
        s.mode,
        s.cycles,
        s.cycles_planned,
        s.deadline_misses,
        s.plant_overruns,
        s.funnel_clamps,
        s.plant_ending,
        s.controller_ending
    ));
    if s.deadline_misses > 0 {
        out.push_str(&format!("  {}\n", crate::miss_causes::format_line(s.deadline_misses, &s.miss_causes)));
    }
    if s.startup_cycles > 0 {
        out.push_str(&format!(
            "  start-up: {} cycle(s) before the controller's first answer (zero torque held; not deadline misses)\n",
            s.startup_cycles
        ));
    }
    if s.control_lost.any() {
        out.push_str(&format!(
            "  {}; the funnel results below cover the law's {} steps only\n",
            s.control_lost, s.law_steps
        ));
    }
    out.push_str(&format!(
        "  plant: {} | controller: {} | wait: {}\n",
        s.plant_realtime, s.controller_realtime, s.wait
    ));
    if !s.incomplete_records.is_empty() {
        out.push_str(&format!(
            "  records incomplete: {}; the summary covers what the files hold\n",
            s.incomplete_records.join("; ")
        ));
    }
    if !s.strangers.is_empty() {
        let list: Vec<String> = s.strangers.iter().map(ToString::to_string).collect();
        out.push_str(&format!(
            "  strangers: {} process(es) not of this pair opened its services ({}); none could publish into them, so none of their samples was answered and none of their commands applied\n",
            s.strangers.len(),
            list.join("; ")
        ));
    }
    out.push_str(&format!(
        "  loop {:.3} s wall ({:.0}× real time) · CPU plant {:.0} %, controller {:.0} % of the loop's wall time\n",
        s.loop_wall_s,
        s.cycles as f64 * s.period_s / s.loop_wall_s.max(1e-9),
        100.0 * s.plant_cpu_fraction,
        100.0 * s.controller_cpu_fraction
    ));
    if let Some(b) = &s.machine_baseline {
        out.push_str(&format!("{}\n", crate::machine_baseline::format_line(b)));
    }
    out
}

/// The latency table: its header, then one row per latency of [`LATENCY_NAMES`] that has
/// samples, each followed by `note(name)`.
fn latency_table(latency_ns: &BTreeMap<String, LatencyPercentiles>, note: impl Fn(&str) -> &'static str) -> String {
    let mut out = format!("  {:<16}{:>10}{:>10}{:>10}{:>10}{:>10}\n", "latency", "count", "p50", "p99", "p99.9", "max");
    for name in LATENCY_NAMES {
        if let Some(p) = latency_ns.get(name).filter(|p| p.count > 0) {
            out.push_str(&format!(
                "  {:<16}{:>10}{:>10}{:>10}{:>10}{:>10}{}\n",
                name.replace('_', " "),
                p.count,
                format_ns(p.p50),
                format_ns(p.p99),
                format_ns(p.p999),
                format_ns(p.max),
                note(name)
            ));
        }
    }
    out
}

/// One joint's row of the table.
fn joint_row(j: &JointSummary) -> String {
    let held = match (j.q_inside_funnel_always, j.x_inside_funnel_always) {
        (Some(true), Some(true)) => "q, x",
        (Some(true), Some(false)) => "q only",
        (Some(false), Some(true)) => "x only",
        (Some(false), Some(false)) => "neither",
        _ => "unknown",
    };
    let after = |v: Option<f64>| v.map_or_else(|| "–".to_owned(), |v| format!("{v:.2e}"));
    format!(
        "  {:<6}{:>14}{:>10}{:>14}{:>10}{:>12}{:>12.3}  {held}\n",
        j.joint,
        after(j.worst_abs_q_err_after_t),
        fit_column(j.bound_q, 10),
        after(j.worst_abs_x_after_t),
        fit_column(j.bound_x, 10),
        j.settled_at_s.map_or("never".to_owned(), |t| format!("{t:.3} s")),
        j.max_abs_tau
    )
}

/// The lines below the joints: stalls, why the "after T" results are unknown, dropped samples.
fn footnotes(s: &Summary) -> String {
    let mut out = String::new();
    if s.stalled_cycles > 0 {
        out.push_str(&format!(
            "  stalled: {} cycles ran with zero torque while the controller was alive but silent\n",
            s.stalled_cycles
        ));
    }
    if let Some(note) = &s.after_t_note {
        out.push_str(&format!("  after T: {note}\n"));
    }
    if s.skipped_samples + s.lost_samples + s.version_mismatches + s.late_answers + s.rejected_commands > 0 {
        out.push_str(&format!(
            "  dropped: {} sensor samples skipped, {} lost, {} of another contract version; {} torque answers late, {} rejected\n",
            s.skipped_samples, s.lost_samples, s.version_mismatches, s.late_answers, s.rejected_commands
        ));
    }
    out
}

/// `v` as written in the scenario when that fits a column of `width` (with a space before it),
/// else in three significant digits: a bound such as 0.1/√2 must not run into the next column.
fn fit_column(v: f64, width: usize) -> String {
    let plain = v.to_string();
    if plain.len() < width { plain } else { format!("{v:.2e}") }
}

/// What one host of a two-host pair (`launch --remote-controller` / `--remote-plant`) can say of
/// its run from its own process's files: the full [`Summary`] needs both processes' files.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct HostSideSummary {
    /// Pair name.
    pub pair: String,
    /// "plant" or "controller": the process that ran on this host.
    pub side: String,
    /// The plant's ending, cycles, misses and latencies (`plant_stats.json`, `timing.csv`), on
    /// the plant's host.
    pub plant: Option<PlantSide>,
    /// The controller's answers, steps and clamps (`controller_stats.json`), on its host.
    pub controller: Option<ControllerSide>,
    /// Record files of this host's process that do not hold every recorded row.
    pub incomplete_records: Vec<String>,
    /// How the two hosts' bridges were linked: "mutual TLS" or "insecure TCP".
    pub link: String,
    /// What this host's bridge carried and refused (`bridge_stats.json`), if it wrote its counts.
    pub bridge: Option<BridgeStats>,
}

/// The plant side of a two-host pair.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PlantSide {
    /// Real time or lockstep.
    pub mode: Mode,
    /// How the plant's loop ended.
    pub plant_ending: PlantEnding,
    /// Cycles run.
    pub cycles: u64,
    /// Cycles planned.
    pub cycles_planned: u64,
    /// Cycles whose torque did not arrive by the deadline.
    pub deadline_misses: u64,
    /// Cycles on which the plant itself woke later than the deadline.
    pub plant_overruns: u64,
    /// Answers that arrived after their cycle's deadline.
    pub late_answers: u64,
    /// Real-time cycles run with zero torque while the controller was stalled.
    pub stalled_cycles: u64,
    /// Latency percentiles by name, ns, from `timing.csv`. The one-way latencies subtract one
    /// host's monotonic clock from the other's: meaningful only when both run on one machine.
    pub latency_ns: BTreeMap<String, LatencyPercentiles>,
}

/// The controller side of a two-host pair.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ControllerSide {
    /// Control law name.
    pub law: String,
    /// How the controller's loop ended.
    pub controller_ending: ControllerEnding,
    /// Samples answered.
    pub answered: u64,
    /// Accepted steps of the law.
    pub steps: u64,
    /// Funnel clamp events (joints × steps), q and x together.
    pub funnel_clamps: u64,
    /// Sensor samples of another contract version, dropped unanswered.
    pub version_mismatches: u64,
}

/// Why a [`HostSideSummary`] could not be built by [`summarize_host_side`].
#[derive(Debug, thiserror::Error)]
pub enum HostSideError {
    /// This side's stats file is missing, was never finished (its process was killed) or is not
    /// the stats file of this version.
    #[error(transparent)]
    Stats(#[from] StatsReadError),
    /// The plant's `timing.csv` cannot be read.
    #[error(transparent)]
    Records(#[from] ReadColumnsError),
    /// The plant's `timing.csv` lacks a column of the latencies.
    #[error(transparent)]
    Column(#[from] NoColumnError),
}

/// The summary of the side of a two-host pair whose process ran in `dir`: the plant's if
/// `plant_here`, else the controller's.
pub fn summarize_host_side(
    dir: &Path,
    pair: &str,
    plant_here: bool,
    link: &str,
) -> Result<HostSideSummary, HostSideError> {
    let (plant, controller, records) = if plant_here {
        let stats: PlantStats = read_json(&dir.join("plant_stats.json"))?;
        let hist = latency_histograms(&Columns::read(&dir.join("timing.csv"))?)?;
        let side = PlantSide {
            mode: stats.mode,
            plant_ending: stats.ending,
            cycles: stats.cycles,
            cycles_planned: stats.cycles_planned,
            deadline_misses: stats.deadline_misses,
            plant_overruns: stats.plant_overruns,
            late_answers: stats.late_answers,
            stalled_cycles: stats.stalled_cycles,
            latency_ns: hist.iter().map(|(k, h)| ((*k).to_owned(), h.percentiles().into())).collect(),
        };
        (Some(side), None, stats.records)
    } else {
        let stats: ControllerStats = read_json(&dir.join("controller_stats.json"))?;
        let side = ControllerSide {
            law: stats.law,
            controller_ending: stats.ending,
            answered: stats.answered,
            steps: stats.steps,
            funnel_clamps: stats.q_clamps.iter().chain(&stats.x_clamps).sum(),
            version_mismatches: stats.version_mismatches,
        };
        (None, Some(side), stats.records)
    };
    Ok(HostSideSummary {
        pair: pair.to_owned(),
        side: if plant_here { "plant" } else { "controller" }.to_owned(),
        plant,
        controller,
        incomplete_records: records.iter().filter(|r| !r.is_complete()).map(|r| r.describe()).collect(),
        link: link.to_owned(),
        bridge: read_json(&dir.join("bridge_stats.json")).ok(),
    })
}

/// The side summary as a human-readable table.
pub fn format_host_side(s: &HostSideSummary) -> String {
    let mut out = String::new();
    if let Some(p) = &s.plant {
        out.push_str(&format!(
            "pair {} · plant side of a two-host pair · {} · {} of {} cycles · deadline misses {} · plant overruns {} · late answers {} · stalled cycles {} · plant {}\n",
            s.pair,
            p.mode,
            p.cycles,
            p.cycles_planned,
            p.deadline_misses,
            p.plant_overruns,
            p.late_answers,
            p.stalled_cycles,
            p.plant_ending
        ));
        let clocks = |name: &str| if name.ends_with("one_way") { "  (two hosts' clocks)" } else { "" };
        out.push_str(&latency_table(&p.latency_ns, clocks));
        out.push_str(
            "  one-way latencies subtract the controller host's monotonic clock from the plant host's: meaningful only on one machine\n",
        );
        out.push_str("  the controller's steps and funnel clamps are in its summary on the controller's host\n");
    }
    if let Some(c) = &s.controller {
        out.push_str(&format!(
            "pair {} · controller side of a two-host pair · {} · answered {} · steps {} · funnel clamps {} · {} of another contract version · controller {}\n",
            s.pair, c.law, c.answered, c.steps, c.funnel_clamps, c.version_mismatches, c.controller_ending
        ));
        out.push_str("  cycles, deadline misses and latencies are in the plant's summary on the plant's host\n");
    }
    if s.link == INSECURE_LINK {
        out.push_str(
            "  link: INSECURE TCP, no authentication: anyone who could reach the port could read and join the pair\n",
        );
    } else {
        out.push_str(&format!("  link: {}\n", s.link));
    }
    match &s.bridge {
        None => out.push_str("  strangers on the link: unknown (the bridge wrote no bridge_stats.json)\n"),
        Some(b) if b.refused() == 0 && b.ignored_bridges.is_empty() => out.push_str("  strangers on the link: none\n"),
        Some(b) => out.push_str(&format!(
            "  strangers on the link: the bridge refused {} payloads (size {}, type {}, version {}, not from its peer {}, out of cycle order {}) and ignored {} other bridges of this pair ({}); none reached the local process\n",
            b.refused(),
            b.refused_size,
            b.refused_type,
            b.refused_version,
            b.refused_stranger,
            b.refused_order,
            b.ignored_bridges.len(),
            b.ignored_bridges.join(", ")
        )),
    }
    if !s.incomplete_records.is_empty() {
        out.push_str(&format!("  records incomplete: {}\n", s.incomplete_records.join("; ")));
    }
    out
}

/// [`HostSideSummary::link`] of a bridge run with `--insecure-tcp`.
pub const INSECURE_LINK: &str = "insecure TCP";

/// [`HostSideSummary::link`] of a bridge run with mutual TLS (the default).
pub const MUTUAL_TLS_LINK: &str = "mutual TLS";

#[cfg(test)]
mod tests {
    use super::fit_column;

    #[test]
    fn a_bound_with_many_digits_does_not_overflow_its_column() {
        assert_eq!(fit_column(0.01, 10), "0.01");
        assert_eq!(fit_column(0.1, 10), "0.1");
        let long = fit_column(0.1 / 2f64.sqrt(), 10);
        assert_eq!(long, "7.07e-2");
        assert!(format!("{long:>10}{:>14}", "–").starts_with("   7.07e-2"), "a space stays between the columns");
    }
}
