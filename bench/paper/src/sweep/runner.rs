//! Running a planned sweep here, `jobs` points at a time, and collecting the results of a
//! sweep whose points were run elsewhere. Both end with the same `sweep.csv`.

use super::lock::{FolderLock, LOCK_WAIT, LockError};
use super::plan::Plan;
use super::point_result::{PointResult, PointResultError};
use super::table::{SweepTable, TableError, index_of, row_line};
use bench::summary::LATENCY_NAMES;
use controller::ConfigError;
use pair_runtime::shutdown;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Files of a point's run folder that a finished point loses unless the records are kept: the
/// per-cycle records, which its row has been computed from (hundreds of MB a point at high
/// rates; the controller's answer timing was left behind, 1.8 MB a 40 s point, until
/// 2026-12-22), and the histograms made from them. The summary and both processes' stats stay.
fn bulky_files() -> impl Iterator<Item = String> {
    let records = [
        "telemetry.csv",
        controller::diagnostics_log::CSV_NAME,
        controller::diagnostics_log::F64_ROWS_NAME,
        "timing.csv",
        "controller_timing.csv",
        "histograms.hlog",
    ]
    .map(str::to_owned);
    records.into_iter().chain(LATENCY_NAMES.iter().map(|n| format!("{n}.hgrm")))
}

/// Removes point `i`'s [`bulky_files`] (those already gone are no error).
fn drop_records(plan: &Plan, i: usize) {
    let dir = plan.run_folder(i).join("pair0");
    bulky_files().for_each(|f| {
        let _ = std::fs::remove_file(dir.join(f));
    });
}

/// How a sweep runs.
#[derive(Debug, Clone, Copy)]
pub struct RunOptions {
    /// Points run at once.
    pub jobs: usize,
    /// Keep every point's records (by default only the summary and stats stay).
    pub keep_runs: bool,
    /// Draw a progress bar.
    pub progress: bool,
}

/// What a run of the sweep did.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Points that had their row from an earlier run.
    pub already_done: usize,
    /// Points run now.
    pub ran: usize,
    /// Points that failed, with why.
    pub failed: Vec<String>,
    /// Points not run because the sweep was interrupted.
    pub not_run: usize,
    /// Wall time of this run, s.
    pub wall_s: f64,
    /// `sweep.csv`.
    pub table: PathBuf,
}

/// Why a point's launcher could not be started.
#[derive(Debug, thiserror::Error)]
pub enum SpawnError {
    /// The run folder left by an interrupted run of the point could not be removed.
    #[error("cannot remove {}: {source}", folder.display())]
    ClearFolder {
        /// The point's run folder.
        folder: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The point's log file could not be created.
    #[error("cannot create {}: {source}", log.display())]
    Log {
        /// The log file.
        log: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The launcher could not be started.
    #[error("cannot start {}: {source}", launcher.display())]
    Start {
        /// The launcher.
        launcher: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
}

/// Why a point that ran gave no row.
#[derive(Debug, thiserror::Error)]
pub enum PointRowError {
    /// Its scenario file cannot be read back.
    #[error(transparent)]
    Scenario(#[from] ConfigError),
    /// Its run folder gives no results.
    #[error(transparent)]
    Results(#[from] PointResultError),
}

/// Why a sweep could not be run (a point that fails is not one: it is reported and run again
/// next time).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The folder's lock could not be taken or handed on.
    #[error(transparent)]
    Lock(#[from] LockError),
    /// `sweep.csv` could not be resumed or written.
    #[error(transparent)]
    Table(#[from] TableError),
    /// The progress bar's template was refused.
    #[error("the progress bar: {0}")]
    Progress(#[from] indicatif::style::TemplateError),
    /// A point's launcher could not be started.
    #[error("{point}: {source}")]
    Spawn {
        /// The point's name.
        point: String,
        /// Why.
        source: SpawnError,
    },
    /// Whether a point's launcher has ended could not be asked.
    #[error("{point}: cannot wait for its launcher: {source}")]
    Wait {
        /// The point's name.
        point: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
}

/// Why the results of a sweep run elsewhere could not be collected.
#[derive(Debug, thiserror::Error)]
pub enum CollectError {
    /// The folder's lock could not be taken.
    #[error(transparent)]
    Lock(#[from] LockError),
    /// `sweep.csv` could not be written.
    #[error(transparent)]
    Table(#[from] TableError),
}

/// The default number of points run at once: one per core. A lockstep pair has one process at
/// work at any instant and the points' processes, unpinned, yield their CPU while they wait
/// (`pair_runtime::wait::place`), so a pair needs about one core: on 2 cores, 2 points at once
/// ran 1.6 times as many points a minute as 1, and 3 or 4 no more than 2
/// (docs/performance.md, "Lockstep pairs that share CPUs").
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The CPUs of each of `jobs` points run at once, two of its own each, when the CPUs this
/// process may run on (`allowed`, as its affinity mask lists them) leave two for every point;
/// `None` otherwise: points that share CPUs run unpinned, since a pair pinned to one CPU each
/// showed no consistent gain (docs/decisions/0025-sweep-points-pinned-only-with-two-cpus-each.md).
pub fn point_cpus(jobs: usize, allowed: &[usize]) -> Option<Vec<[usize; 2]>> {
    (jobs >= 1 && 2 * jobs <= allowed.len()).then(|| (0..jobs).map(|k| [allowed[2 * k], allowed[2 * k + 1]]).collect())
}

/// The last non-empty line of a log file, for an error message.
fn last_line(path: &Path) -> String {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| t.lines().rev().find(|l| !l.trim().is_empty()).map(str::to_owned))
        .unwrap_or_else(|| "(no output)".into())
}

/// Starts point `i`'s launcher, its loops pinned to `cpus` if given, told by the kernel to stop
/// (SIGTERM) if the sweep dies; with `drop_records`, as [`Plan::launch_args`] says.
fn spawn(plan: &Plan, i: usize, cpus: Option<[usize; 2]>, drop_records: bool) -> Result<Child, SpawnError> {
    let folder = plan.run_folder(i);
    // A folder left by an interrupted run of this point: the launcher never reuses one.
    if folder.exists() {
        std::fs::remove_dir_all(&folder).map_err(|source| SpawnError::ClearFolder { folder, source })?;
    }
    let log_path = plan.dir.join(plan.log_name(i));
    let log_error = |source| SpawnError::Log { log: log_path.clone(), source };
    let log = std::fs::File::create(&log_path).map_err(log_error)?;
    let mut cmd = Command::new(&plan.definition.launcher);
    cmd.current_dir(&plan.dir).args(plan.launch_args(i, cpus, drop_records)).stdin(Stdio::null());
    cmd.stdout(log.try_clone().map_err(log_error)?).stderr(log);
    bench::child_process::end_with_parent(&mut cmd);
    cmd.spawn().map_err(|source| SpawnError::Start { launcher: plan.definition.launcher.clone(), source })
}

/// Reads point `i`'s results from its run folder.
fn result_of(plan: &Plan, i: usize) -> Result<PointResult, PointRowError> {
    let scenario = plan.point_scenario(i)?;
    Ok(PointResult::read(&plan.run_folder(i).join("pair0"), &scenario)?)
}

/// The folder's lock: the plan's if it holds it, else taken now into `slot`.
fn held_lock<'a>(plan: &'a Plan, slot: &'a mut Option<FolderLock>) -> Result<&'a FolderLock, LockError> {
    match &plan.lock {
        Some(lock) => Ok(lock),
        None => Ok(slot.insert(FolderLock::take(&plan.dir, LOCK_WAIT)?)),
    }
}

/// Runs every point of `plan` that `sweep.csv` does not hold yet, holding the folder's lock
/// (the plan's, or taken now) and letting every process started inherit it: a second sweep
/// started in the same folder by mistake is refused, and a sweep resumed right after a kill
/// waits for the killed one's runs to end rather than deleting a folder one of them still
/// writes.
pub fn run(plan: &Plan, options: RunOptions) -> Result<RunReport, RunError> {
    let started = Instant::now();
    let mut taken = None;
    held_lock(plan, &mut taken)?.inherit()?;
    let grid = plan.grid();
    let mut table = SweepTable::resume(&plan.dir, grid)?;
    let already_done = table.len();
    let mut pending: VecDeque<usize> = (0..grid.len()).filter(|i| !table.has(*i)).collect();
    let bar = indicatif::ProgressBar::new(pending.len() as u64);
    if options.progress {
        bar.set_style(indicatif::ProgressStyle::with_template(
            "{bar:30} {pos}/{len} points, {elapsed} elapsed, ETA {eta} {msg}",
        )?);
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    shutdown::install_handler();
    let jobs = options.jobs.max(1);
    // Each running point holds a job slot, and with `point_cpus` that slot's two CPUs.
    let slot_cpus = point_cpus(jobs, &pair_runtime::realtime::allowed_cpus());
    let mut free_slots: Vec<usize> = (0..jobs).rev().collect();
    let mut running: Vec<(usize, Child, usize)> = Vec::new();
    let (mut ran, mut failed) = (0, Vec::new());
    // Fills the free job slots from the pending points.
    let fill_slots = |pending: &mut VecDeque<usize>,
                      free_slots: &mut Vec<usize>,
                      running: &mut Vec<(usize, Child, usize)>|
     -> Result<(), RunError> {
        while !free_slots.is_empty() && !shutdown::requested() {
            let Some(i) = pending.pop_front() else { break };
            let slot = free_slots.pop().expect("checked non-empty");
            let cpus = slot_cpus.as_ref().map(|c| c[slot]);
            let child = spawn(plan, i, cpus, !options.keep_runs)
                .map_err(|source| RunError::Spawn { point: grid.point_name(i), source })?;
            running.push((i, child, slot));
        }
        Ok(())
    };
    while !pending.is_empty() || !running.is_empty() {
        fill_slots(&mut pending, &mut free_slots, &mut running)?;
        let mut ended = Vec::new();
        let mut k = 0;
        while k < running.len() {
            let (i, child, _) = &mut running[k];
            let status = child.try_wait().map_err(|source| RunError::Wait { point: grid.point_name(*i), source })?;
            let Some(status) = status else {
                k += 1;
                continue;
            };
            let (i, _, slot) = running.swap_remove(k);
            free_slots.push(slot);
            ended.push((i, status));
        }
        // The next points start before the ended ones' rows are read (each reads the point's
        // log), so that no job slot stands idle meanwhile.
        if !ended.is_empty() {
            fill_slots(&mut pending, &mut free_slots, &mut running)?;
        }
        for (i, status) in ended {
            let name = grid.point_name(i);
            bar.inc(1);
            if !status.success() {
                let log = plan.dir.join(plan.log_name(i));
                failed.push(format!("{name}: the launcher ended with {status}: {}", last_line(&log)));
                continue;
            }
            match result_of(plan, i) {
                Ok(result) => {
                    table.insert(i, &result)?;
                    ran += 1;
                    if !options.keep_runs {
                        drop_records(plan, i);
                    }
                }
                Err(e) => failed.push(format!("{name}: {e}")),
            }
        }
        if shutdown::requested() {
            // The launchers got the same signal from the terminal, or get it now; their
            // points are left out and run again next time.
            for (_, child, _) in &running {
                // SAFETY: kill(2) on a child's pid, which is ours until we reap it.
                unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
            }
            for (_, child, _) in &mut running {
                let _ = child.wait();
            }
            running.clear();
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    bar.finish_and_clear();
    let not_run = pending.len();
    let path = table.finish()?;
    Ok(RunReport { already_done, ran, failed, not_run, wall_s: started.elapsed().as_secs_f64(), table: path })
}

/// What collecting found.
#[derive(Debug, Clone)]
pub struct CollectReport {
    /// Points with results.
    pub found: usize,
    /// Points without a finished run (their names).
    pub missing: Vec<String>,
    /// `sweep.csv`.
    pub table: PathBuf,
}

/// Why a planned point could not be finished (`sweep --finish-point`).
#[derive(Debug, thiserror::Error)]
pub enum FinishPointError {
    /// The plan has no point of that name.
    #[error("{} has no point {name:?}: its points are p0001 to {last}", dir.display())]
    NoSuchPoint {
        /// The plan's folder.
        dir: PathBuf,
        /// The name given.
        name: String,
        /// Its last point's name.
        last: String,
    },
    /// Its run gave no row.
    #[error("{name}: {source}")]
    Row {
        /// The point.
        name: String,
        /// Why.
        source: PointRowError,
    },
    /// Its row could not be made into a line.
    #[error(transparent)]
    Table(#[from] TableError),
    /// The row file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
}

/// Finishes planned point `name` after its launch: computes its row of `sweep.csv` from its run
/// folder into the folder's `row.csv` (through a temporary file, so that `--collect` never reads
/// half of it), then removes the per-cycle records the row came from, as the direct sweep does
/// (`bulky_files`). Points finish side by side: nothing but the point's own folder is written,
/// and the sweep's lock is not taken. Returns the row file.
pub fn finish_point(plan: &Plan, name: &str) -> Result<PathBuf, FinishPointError> {
    let grid = plan.grid();
    let i = index_of(grid, name).ok_or_else(|| FinishPointError::NoSuchPoint {
        dir: plan.dir.clone(),
        name: name.to_owned(),
        last: grid.point_name(grid.len().saturating_sub(1)),
    })?;
    let result = result_of(plan, i).map_err(|source| FinishPointError::Row { name: name.to_owned(), source })?;
    let line = row_line(grid, i, &result)?;
    let path = plan.row_file(i);
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, line)
        .and_then(|()| std::fs::rename(&tmp, &path))
        .map_err(|source| FinishPointError::Write { path: path.clone(), source })?;
    drop_records(plan, i);
    Ok(path)
}

/// Gathers the results of every point whose run folder holds a finished run into `sweep.csv`,
/// holding the folder's lock while it writes: the row a finished point left (`row.csv`), or,
/// for a point run with its records kept, the row computed from them.
pub fn collect(plan: &Plan) -> Result<CollectReport, CollectError> {
    let mut taken = None;
    held_lock(plan, &mut taken)?;
    let grid = plan.grid();
    let mut table = SweepTable::new(&plan.dir, grid);
    let mut missing = Vec::new();
    for i in 0..grid.len() {
        let name = grid.point_name(i);
        if let Ok(line) = std::fs::read_to_string(plan.row_file(i)) {
            if line.starts_with(&format!("{name},")) && line.ends_with('\n') && line.lines().count() == 1 {
                table.insert_line(i, line)?;
            } else {
                missing.push(format!("{name} ({} is not one row of it)", plan.row_file(i).display()));
            }
            continue;
        }
        if !plan.run_folder(i).join("pair0/summary.json").exists() {
            missing.push(name);
            continue;
        }
        match result_of(plan, i) {
            Ok(result) => table.insert(i, &result)?,
            Err(e) => missing.push(format!("{name} ({e})")),
        }
    }
    let found = table.len();
    let path = table.finish()?;
    Ok(CollectReport { found, missing, table: path })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_are_pinned_only_where_each_has_two_cpus_of_its_own() {
        assert_eq!(point_cpus(1, &[0, 1]), Some(vec![[0, 1]]));
        assert_eq!(point_cpus(2, &[0, 1, 2, 3]), Some(vec![[0, 1], [2, 3]]));
        assert_eq!(point_cpus(1, &[4, 6, 7]), Some(vec![[4, 6]]), "the CPUs of the sweep's own mask");
        assert_eq!(point_cpus(2, &[0, 1]), None, "two points on two CPUs share them, unpinned");
        assert_eq!(point_cpus(3, &[0, 1, 2, 3]), None);
        assert_eq!(point_cpus(1, &[0]), None);
    }
}
