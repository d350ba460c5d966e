//! The claims a single run cannot settle, settled by sweeps: where over β × α^∞ the
//! traditional PPC lets q̃ leave the PTPPC's q funnel (S5), whether it oscillates more than the
//! PTPPC before T there, and the lowest control rate at which S4 as printed holds cleanly.

use crate::claims::Claim;
use crate::figures::Figure;
use crate::sampled_data_rule;
use crate::sweep::axes::{Axis, Grid};
use crate::sweep::plan::{Plan, PlanError};
use crate::sweep::plots::{self, PlotError};
use crate::sweep::point_result::PointResult;
use crate::sweep::point_scenario::{BaseScenario, BaseScenarioError, CheckError};
use crate::sweep::runner::{self, RunError};
use crate::sweep::table::{self, ReadTableError};
use bench::sibling_binaries::SiblingError;
use controller::ControllerScenario;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The S5 grid: β of eq. (52) and α^∞, log-spaced, 15 × 15.
pub const S5_GRID: [&str; 2] =
    ["controller.traditional_ppc.decay_rate_per_s=0.02:2:15:log", "controller.funnel_x.steady=0.01:0.5:15:log"];
/// S4 as printed over 1–100 kHz, log-spaced (4 points a decade); the deadline is irrelevant in
/// lockstep but must fit the shortest period.
pub const S4_RATES: [&str; 2] = ["run.period_s=1e-5:1e-3:9:log", "run.deadline_us=5"];

/// The oscillation measures claim (c) compares, by `sweep.csv` column.
const OSCILLATION: [&str; 6] =
    ["overshoot_q", "overshoot_x", "zero_crossings_q", "zero_crossings_x", "total_variation_q", "total_variation_x"];

/// Why a sweep of the report did not give its table.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The base scenario could not be read.
    #[error(transparent)]
    Scenario(#[from] BaseScenarioError),
    /// The `launch` binary could not be found or built.
    #[error(transparent)]
    Launcher(#[from] SiblingError),
    /// The sweep could not be planned.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The sweep could not be run.
    #[error(transparent)]
    Run(#[from] RunError),
    /// Some points failed, or the sweep was interrupted; run the report again to resume.
    #[error("the sweep in {} did not finish: {why}", dir.display())]
    Unfinished {
        /// The sweep folder.
        dir: PathBuf,
        /// The failed points with why, or `interrupted`.
        why: String,
    },
    /// The finished table could not be read.
    #[error(transparent)]
    Table(#[from] ReadTableError),
}

/// Why a claim could not be settled from its sweep's table.
#[derive(Debug, thiserror::Error)]
pub enum SweepClaimError {
    /// `sweep.csv` lacks a column the claim reads.
    #[error("sweep.csv has no column {0}")]
    NoColumn(&'static str),
    /// A figure of the claim could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The swept scenario file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The scenario file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The controller, the plant or the launcher refuses the swept scenario, or its model cannot
    /// be loaded (the sampled-data rule needs its inertias).
    #[error(transparent)]
    Refused(#[from] CheckError),
}

/// The columns of a sweep's table, by name, as [`table::read_columns`] gives them.
pub type Columns = BTreeMap<String, Vec<f64>>;

/// Column `name` of `columns`.
fn column<'c>(columns: &'c Columns, name: &'static str) -> Result<&'c [f64], SweepClaimError> {
    columns.get(name).map(Vec::as_slice).ok_or(SweepClaimError::NoColumn(name))
}

/// Runs (or resumes) the sweep of `scenario` over `sets` in `dir` and returns its plan and
/// columns.
pub fn sweep(scenario: &Path, sets: &[&str], dir: &Path, jobs: usize) -> Result<(Plan, Columns), SweepError> {
    let sets: Vec<String> = sets.iter().map(|s| (*s).to_owned()).collect();
    // Run here, not planned: commands.txt is a by-product, its points need no finishing.
    let plan = Plan::create(dir, &BaseScenario::read(scenario)?, &sets, crate::lockstep::launcher()?, true)?;
    let report = runner::run(&plan, runner::RunOptions { jobs, keep_runs: false, progress: true })?;
    if !report.failed.is_empty() || report.not_run > 0 {
        let why = if report.failed.is_empty() { "interrupted".to_owned() } else { report.failed.join("; ") };
        return Err(SweepError::Unfinished { dir: dir.to_path_buf(), why });
    }
    eprintln!(
        "report: sweep {}: {} points run in {:.0} s ({:.1} points per minute, --jobs {jobs}), {} already done",
        dir.display(),
        report.ran,
        report.wall_s,
        report.ran as f64 / (report.wall_s / 60.0).max(1e-9),
        report.already_done
    );
    let columns = table::read_columns(&report.table)?;
    Ok((plan, columns))
}

/// A short list of values.
fn list(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(", ")
}

/// Claims (a) and (c) from the S5 grid, with their figures drawn into `out`; `s1` is S1's
/// PTPPC run, which (c) compares against.
pub fn s5_claims(
    out: &Path,
    columns: &Columns,
    grid: &Grid,
    s1: &PointResult,
) -> Result<(Vec<Claim>, Vec<Figure>), SweepClaimError> {
    let (beta, alpha) = (&grid.axes[0], &grid.axes[1]);
    let region = format!(
        "β ∈ [{}, {}] 1/s × α^∞ ∈ [{}, {}] rad/s, {} × {} log-spaced",
        beta.values[0],
        beta.values[beta.values.len() - 1],
        alpha.values[0],
        alpha.values[alpha.values.len() - 1],
        beta.values.len(),
        alpha.values.len()
    );
    let a = crossing_claim(columns, grid, &region)?;
    let (c, severer) = oscillation_claim(columns, grid.len(), &region, s1)?;
    let log_usage: Vec<f64> = column(columns, "q_funnel_usage")?.iter().map(|u| u.log10()).collect();
    let severer: Vec<f64> = severer.iter().map(|c| f64::from(*c)).collect();
    let figures = vec![
        heat_figure(
            out,
            (
                "fig21_s5_grid_q_funnel_use.png",
                "Fig. 21 (S5 swept): how much of the PTPPC's q funnel the traditional PPC's q~ used, log10 (above 0: outside)",
            ),
            "S5 swept: log10 of max |q~|/alpha_q (above 0: q~ left the PTPPC's funnel)",
            (beta, alpha),
            &log_usage,
            "log10 use",
        )?,
        heat_figure(
            out,
            (
                "fig22_s5_grid_oscillation.png",
                "Fig. 22 (S5 swept): how many of the six transient oscillation measures exceed S1's PTPPC (6: the claim holds there)",
            ),
            "S5 swept: oscillation measures above S1's PTPPC (of 6)",
            (beta, alpha),
            &severer,
            "measures",
        )?,
    ];
    Ok((vec![a, c], figures))
}

/// Claim (a): where over the grid (β × α^∞) q̃ left the PTPPC's q funnel, in `region`'s words.
fn crossing_claim(columns: &Columns, grid: &Grid, region: &str) -> Result<Claim, SweepClaimError> {
    let (beta, alpha) = (&grid.axes[0], &grid.axes[1]);
    let left = column(columns, "q_left_ptppc_funnel")?;
    let usage = column(columns, "q_funnel_usage")?;
    // Per β, at how many α^∞.
    let per_beta: Vec<usize> = (0..beta.values.len())
        .map(|r| (0..alpha.values.len()).filter(|c| left[r * alpha.values.len() + c] > 0.5).count())
        .collect();
    let total_left: usize = per_beta.iter().sum();
    let all_at: Vec<f64> =
        beta.values.iter().zip(&per_beta).filter(|(_, c)| **c == alpha.values.len()).map(|(b, _)| *b).collect();
    let none_at: Vec<f64> = beta.values.iter().zip(&per_beta).filter(|(_, c)| **c == 0).map(|(b, _)| *b).collect();
    let (worst_i, worst) =
        usage.iter().copied().enumerate().fold((0, f64::NEG_INFINITY), |m, (i, v)| if v > m.1 { (i, v) } else { m });
    let wv = grid.values(worst_i);
    Ok(Claim {
        id: "traditional_ppc_crosses_the_practical_bound_somewhere_on_the_grid",
        statement: "the traditional PPC bounds only x, so some joint error crosses the practical (PTPPC) bound, over β × α^∞",
        scenarios: "S5 swept (fig. 21)",
        measured: if total_left == 0 {
            format!(
                "over {region}: q̃ stayed inside the PTPPC's q funnel at every point (largest use of the funnel {worst:.3})"
            )
        } else {
            format!(
                "over {region}: q̃ left the PTPPC's q funnel at {total_left} of {} points; at every α^∞ for β ∈ {{{}}}, at none for β ∈ {{{}}}; worst max|q̃|/α_q = {worst:.2} at β = {:.3}, α^∞ = {:.3}",
                grid.len(),
                list(&all_at),
                list(&none_at),
                wv[0],
                wv[1]
            )
        },
        holds: total_left > 0,
    })
}

/// Claim (c): each oscillation measure of the `n` points against S1's; with, per point, how
/// many of them exceed S1's.
fn oscillation_claim(
    columns: &Columns,
    n: usize,
    region: &str,
    s1: &PointResult,
) -> Result<(Claim, Vec<u32>), SweepClaimError> {
    let s1_values = [
        s1.overshoot_q,
        s1.overshoot_x,
        s1.zero_crossings_q as f64,
        s1.zero_crossings_x as f64,
        s1.total_variation_q,
        s1.total_variation_x,
    ];
    let mut severer = vec![0u32; n];
    let mut per_measure = Vec::new();
    for (m, name) in OSCILLATION.iter().enumerate() {
        let v = column(columns, name)?;
        let mut count = 0;
        for (i, above) in severer.iter_mut().enumerate() {
            if v[i] > s1_values[m] {
                *above += 1;
                count += 1;
            }
        }
        per_measure.push(format!("{name} {count} (S1 {})", short(s1_values[m])));
    }
    let everywhere = severer.iter().filter(|c| **c as usize == OSCILLATION.len()).count();
    let claim = Claim {
        id: "traditional_ppc_oscillates_more_in_the_transient",
        statement: "under the traditional PPC all states experience a severer oscillation in the transient stage than under the PTPPC",
        scenarios: "S5 swept against S1 (fig. 22)",
        measured: format!(
            "before T = 20 s, over {region}: all six measures (overshoot, zero crossings and total variation of q̃ and of x, summed over joints) exceed S1's PTPPC at {everywhere} of {n} points; points where each one does: {}",
            per_measure.join(", ")
        ),
        holds: everywhere == n,
    };
    Ok((claim, severer))
}

/// Draws a heat map of `values` over `(rows, cols)` into `out` as the figure `(file, caption)`.
fn heat_figure(
    out: &Path,
    (file, caption): (&str, &str),
    title: &str,
    (rows, cols): (&Axis, &Axis),
    values: &[f64],
    label: &str,
) -> Result<Figure, SweepClaimError> {
    plots::heat_map(&out.join(file), title, rows, cols, values, label)?;
    Ok(Figure { file: file.into(), caption: caption.into() })
}

/// A number in a few digits.
fn short(v: f64) -> String {
    if v.fract() == 0.0 { format!("{v}") } else { format!("{v:.3}") }
}

/// Claim (b) from the S4 rate sweep, with its figure drawn into `out`.
pub fn s4_claim(
    out: &Path,
    scenario: &Path,
    columns: &Columns,
    grid: &Grid,
) -> Result<(Claim, Figure), SweepClaimError> {
    let periods = &grid.axes[0].values;
    let (holds, clamps) = (column(columns, "holds")?, column(columns, "funnel_clamps")?);
    let saturated = column(columns, "saturated_steps_after_1s")?;
    let rates: Vec<f64> = periods.iter().map(|h| 1.0 / h).collect();
    let lowest = rates.iter().zip(holds).filter(|(_, h)| **h > 0.5).map(|(r, _)| *r).fold(f64::INFINITY, f64::min);
    let text = std::fs::read_to_string(scenario)
        .map_err(|source| SweepClaimError::Read { path: scenario.to_path_buf(), source })?;
    let s = ControllerScenario::from_toml_str(&text).map_err(CheckError::from)?;
    let alpha = s.controller.funnel_x.steady.0.iter().copied().fold(0.0, f64::max);
    let dir = scenario.parent().map(Path::to_path_buf).unwrap_or_default();
    let joints = sampled_data_rule::joint_inertias_and_gains(&text, &dir)?;
    let predicted = sampled_data_rule::lowest_rate_hz(&joints, s.controller.delta, alpha);
    let duration = plant::run_config::RunConfig::from_toml_str(&text).map_err(CheckError::from)?.duration_s;
    // Of the steps from 1 s on, the share at the limit: a count alone grows with the rate.
    let share: Vec<f64> =
        (0..rates.len()).map(|i| saturated[i] / ((duration - 1.0) * rates[i]).round().max(1.0)).collect();
    let by_rate: Vec<String> = (0..rates.len())
        .map(|i| {
            format!(
                "{:.1} kHz: {} clamps, {} steps at the limit ({:.1} % of those after 1 s)",
                rates[i] / 1000.0,
                clamps[i],
                saturated[i],
                100.0 * share[i]
            )
        })
        .collect();
    let claim = Claim {
        id: "s4_as_printed_holds_at_some_rate_up_to_100_khz",
        statement: "time-varying tracking (eq. 51) with α^T_x = 0.01 holds at some control rate (no clamp, no torque at its limit after the first second)",
        scenarios: "S4 as printed, swept over 1–100 kHz (fig. 23)",
        measured: format!(
            "{}; the c·h/I rule asks for at least {:.1} kHz. By rate: {}",
            if lowest.is_finite() {
                format!("lowest clean rate {:.1} kHz", lowest / 1000.0)
            } else {
                "clean at no rate up to 100 kHz".to_owned()
            },
            predicted / 1000.0,
            by_rate.join("; ")
        ),
        holds: lowest.is_finite(),
    };
    let rate_axis = Axis { key: "control rate (Hz)".into(), values: rates, log: true };
    let file = "fig23_s4_rate_saturation.png";
    plots::line_plot(
        &out.join(file),
        "S4 as printed: share of the steps after 1 s with a torque at its limit",
        &rate_axis,
        &share,
        "share of steps at the limit",
    )?;
    let caption = "Fig. 23 (S4 as printed, swept): share of the steps after the first second with a torque at its limit, by control rate";
    Ok((claim, Figure { file: file.into(), caption: caption.into() }))
}
