//! A sweep on disk: `sweep.json` (the scenario and the grid), one scenario file per point under
//! `points/`, the model they share, and `commands.txt`, one shell line per point that runs it
//! with `launch` into `runs/<point>`. The direct sweep runs the same commands itself; a batch
//! scheduler runs the lines as they are, from the sweep's folder.

use super::axes::{Axis, AxisError, Grid};
use super::lock::{FolderLock, LOCK_WAIT, LockError};
use super::point_scenario::{BaseScenario, InputFileError, NoModelError, PointError, content_hash, read_input_file};
use controller::{ConfigError, ControllerScenario};
use plant::model::limits::MAX_URDF_FILE_BYTES;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Largest `sweep.json` read, bytes (16 MiB; one of the largest grid is a few MB).
const MAX_SWEEP_JSON_BYTES: u64 = 16 << 20;

/// The definition of a sweep, as `sweep.json` holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepDefinition {
    /// The base scenario file, as given (for the record; the point files are what runs).
    pub scenario: PathBuf,
    /// The hash of the base scenario's bytes ([`content_hash`]); `None` in a `sweep.json`
    /// written before it was recorded. A sweep resumes only from the same content.
    #[serde(default)]
    pub scenario_hash: Option<String>,
    /// The model file the scenario names, as an absolute path (for the record).
    #[serde(default)]
    pub model: Option<PathBuf>,
    /// The hash of the model file's bytes; a sweep resumes only with the same model.
    #[serde(default)]
    pub model_hash: Option<String>,
    /// The `--set` options, as given: the grid is made from them again when the sweep is
    /// opened (a float read back from JSON may differ from the one written in its last bit).
    pub sets: Vec<String>,
    /// The swept keys and their values (for the reader; [`Plan::open`] uses `sets`).
    pub grid: Grid,
    /// The `launch` binary the commands call, as an absolute path.
    pub launcher: PathBuf,
}

impl SweepDefinition {
    /// Why a folder holding the sweep `self` cannot be resumed as the sweep `new`: what differs
    /// among the axes, the scenario's content and the model's content. Empty if it can.
    fn differences(&self, new: &Self) -> Vec<String> {
        let mut out = Vec::new();
        if self.sets != new.sets {
            out.push(format!(
                "its sweep.json has other --set options ({}) than this sweep ({})",
                self.sets.join(" "),
                new.sets.join(" ")
            ));
        }
        let hash = |h: &Option<String>| h.clone().unwrap_or_else(|| "no hash recorded".into());
        match &self.scenario_hash {
            Some(h) if Some(h) == new.scenario_hash.as_ref() => {}
            Some(_) => out.push(format!(
                "it was made from scenario {} ({}), and this sweep's scenario {} ({}) differs",
                self.scenario.display(),
                hash(&self.scenario_hash),
                new.scenario.display(),
                hash(&new.scenario_hash)
            )),
            None => out.push(format!(
                "its sweep.json records no hash of its scenario {} (an older sweep), so it cannot be told to be this one's",
                self.scenario.display()
            )),
        }
        let model =
            |m: &Option<PathBuf>| m.as_ref().map_or_else(|| "(not recorded)".into(), |p| p.display().to_string());
        match &self.model_hash {
            Some(h) if Some(h) == new.model_hash.as_ref() => {}
            _ => out.push(format!(
                "it was made with model {} ({}), and this sweep's model {} ({}) differs",
                model(&self.model),
                hash(&self.model_hash),
                model(&new.model),
                hash(&new.model_hash)
            )),
        }
        out
    }
}

/// A sweep's folder with its definition.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The sweep's folder; every path in `commands.txt` is relative to it.
    pub dir: PathBuf,
    /// What it sweeps.
    pub definition: SweepDefinition,
    /// The folder's `sweep.lock`, when this plan holds it ([`Plan::create`] takes it before it
    /// writes; [`Plan::open`] does not, and the runner takes it then).
    pub lock: Option<Arc<FolderLock>>,
    /// The `sweep` binary each line of `commands.txt` finishes its point with
    /// (`sweep --finish-point`: the row computed, the per-cycle records dropped); none when the
    /// plan keeps every point's records (`--keep-runs`) or was opened rather than created.
    pub finisher: Option<PathBuf>,
}

/// Why a launcher path was refused.
#[derive(Debug, thiserror::Error)]
pub enum LauncherError {
    /// The path is empty.
    #[error("the launcher path is empty; give the path of the launch binary (e.g. target/release/launch)")]
    Empty,
    /// A bare name that is on no folder of `PATH`.
    #[error("the launcher {} is not on PATH; give its path (e.g. ./{} or target/release/launch)", given.display(), given.display())]
    NotOnPath {
        /// The name given.
        given: PathBuf,
    },
    /// The path does not lead to anything (or cannot be resolved).
    #[error("the launcher {} cannot be found ({source}); give the path of the launch binary (e.g. target/release/launch)", given.display())]
    NotFound {
        /// The path given.
        given: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The path leads to something that is not a file (a folder, …).
    #[error("the launcher {} ({}) is not a file; give the launch binary", given.display(), absolute.display())]
    NotAFile {
        /// The path given.
        given: PathBuf,
        /// Where it leads.
        absolute: PathBuf,
    },
    /// The file may not be executed by this process.
    #[error("the launcher {} ({}) is not executable; give the launch binary", given.display(), absolute.display())]
    NotExecutable {
        /// The path given.
        given: PathBuf,
        /// Where it leads.
        absolute: PathBuf,
    },
}

/// Why a sweep could not be planned into its folder.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The `--set` options do not make a grid.
    #[error(transparent)]
    Grid(#[from] AxisError),
    /// No `sweep` binary beside the launcher to finish each planned point with.
    #[error(
        "{} is not an executable file: each line of commands.txt finishes its point with the sweep binary beside the launcher (its row computed, its per-cycle records dropped); give --keep-runs to keep every point's records instead",
        path.display()
    )]
    NoFinisher {
        /// Where it was looked for.
        path: PathBuf,
    },
    /// The launcher was refused.
    #[error(transparent)]
    Launcher(#[from] LauncherError),
    /// The base scenario names no model.
    #[error(transparent)]
    NoModel(#[from] NoModelError),
    /// The model the scenario names cannot be found.
    #[error("model {}: {source}", path.display())]
    ModelNotFound {
        /// The model's path, as the scenario names it.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The model file could not be read, or is not a regular file of an allowed size.
    #[error(transparent)]
    ModelRead(#[from] InputFileError),
    /// The model's path ends in no file name that is text.
    #[error("the model {} has no file name", path.display())]
    ModelName {
        /// The model's path.
        path: PathBuf,
    },
    /// A point of the grid would be refused by the pair; nothing was written.
    #[error("point {point} ({at}) is refused: {source}")]
    PointRefused {
        /// The point's name, e.g. `p0003`.
        point: String,
        /// Its swept keys and values, e.g. `run.period_s = 0.001`.
        at: String,
        /// Why (boxed: a refusal is rare and its reasons are large).
        source: Box<PointError>,
    },
    /// The folder's lock could not be taken.
    #[error(transparent)]
    Lock(#[from] LockError),
    /// The folder holds another sweep (other options, scenario or model).
    #[error("{} holds another sweep: {}; give another folder, or remove {}", dir.display(), differences.join("; "), dir.display())]
    AnotherSweep {
        /// The sweep folder.
        dir: PathBuf,
        /// What differs, one sentence each.
        differences: Vec<String>,
    },
    /// The folder holds files but no sweep.
    #[error("{} already holds files that are not a sweep; give another folder", dir.display())]
    NotASweepFolder {
        /// The folder.
        dir: PathBuf,
    },
    /// A file or folder of the plan could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The definition could not be written as JSON.
    #[error("cannot write sweep.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// Why a sweep folder could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// `sweep.json` could not be read.
    #[error("{source} (is {} a sweep folder written by sweep --plan?)", dir.display())]
    Read {
        /// The folder.
        dir: PathBuf,
        /// Why.
        source: InputFileError,
    },
    /// `sweep.json` is not a sweep's definition.
    #[error("{}: {source}", path.display())]
    Json {
        /// `sweep.json`.
        path: PathBuf,
        /// What the JSON reader said.
        source: serde_json::Error,
    },
    /// The `--set` options it records do not make a grid (an edited `sweep.json`).
    #[error("{}: {source}", path.display())]
    Grid {
        /// `sweep.json`.
        path: PathBuf,
        /// Why.
        source: AxisError,
    },
}

/// The grid of the `--set` options `sets`.
pub fn grid_of(sets: &[String]) -> Result<Grid, AxisError> {
    let axes = sets.iter().map(|s| Axis::parse(s)).collect::<Result<Vec<_>, _>>()?;
    Grid::new(axes)
}

/// The launcher `given` as an absolute path with symbolic links resolved, so that
/// `commands.txt` runs from the sweep's folder and the direct sweep (which runs its points
/// there) finds it. A bare name is looked up on `PATH`, as a shell would.
pub fn resolve_launcher(given: &Path) -> Result<PathBuf, LauncherError> {
    use std::os::unix::ffi::OsStrExt;
    if given.as_os_str().is_empty() {
        return Err(LauncherError::Empty);
    }
    let path = if given.as_os_str().as_bytes().contains(&b'/') {
        given.to_path_buf()
    } else {
        std::env::var_os("PATH")
            .and_then(|paths| std::env::split_paths(&paths).map(|d| d.join(given)).find(|p| is_executable(p)))
            .ok_or_else(|| LauncherError::NotOnPath { given: given.to_path_buf() })?
    };
    let absolute =
        path.canonicalize().map_err(|source| LauncherError::NotFound { given: given.to_path_buf(), source })?;
    if !absolute.is_file() {
        return Err(LauncherError::NotAFile { given: given.to_path_buf(), absolute });
    }
    if !is_executable(&absolute) {
        return Err(LauncherError::NotExecutable { given: given.to_path_buf(), absolute });
    }
    Ok(absolute)
}

/// Whether `path` is a file this process may execute.
fn is_executable(path: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c) = std::ffi::CString::new(path.as_os_str().as_bytes()) else { return false };
    // SAFETY: access(2) on a NUL-terminated path that outlives the call.
    path.is_file() && unsafe { libc::access(c.as_ptr(), libc::X_OK) } == 0
}

/// Quotes `s` for a POSIX shell.
fn shell_quote(s: &str) -> String {
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "/._-+=:".contains(c)) {
        s.to_owned()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The text of every point of `grid` from `base`, its model `model_name` read from `model_dir`,
/// each checked as the pair's processes check it: the first point refused stops the plan.
fn point_texts(grid: &Grid, base: &BaseScenario, model_name: &str, model_dir: &Path) -> Result<Vec<String>, PlanError> {
    let keys: Vec<&str> = grid.axes.iter().map(|a| a.key.as_str()).collect();
    (0..grid.len())
        .map(|i| {
            let values = grid.values(i);
            base.point_text(&keys, &values, model_name, model_dir).map_err(|source| {
                let at: Vec<String> = keys.iter().zip(&values).map(|(k, v)| format!("{k} = {v}")).collect();
                PlanError::PointRefused { point: grid.point_name(i), at: at.join(", "), source: Box::new(source) }
            })
        })
        .collect()
}

impl Plan {
    /// Writes the sweep of `base` over `grid` into `dir`, after checking every point as the
    /// plant, the controller and the launcher would: nothing is written if one is refused. The
    /// folder's `sweep.lock` is taken before anything in it is written (a live sweep there is
    /// refused, naming its pid) and is held by the plan returned. A folder that already holds
    /// this very sweep (the same `--set` options, scenario content and model content) is
    /// reused, its finished points kept; one that holds anything else is refused, naming what
    /// differs. The launcher is resolved to an absolute path ([`resolve_launcher`]). Unless
    /// `keep_runs`, each line of `commands.txt` also finishes its point with the `sweep` beside
    /// the launcher ([`Plan::finisher`]).
    pub fn create(
        dir: &Path,
        base: &BaseScenario,
        sets: &[String],
        launcher: PathBuf,
        keep_runs: bool,
    ) -> Result<Self, PlanError> {
        let grid = grid_of(sets)?;
        let launcher = resolve_launcher(&launcher)?;
        let finisher = match launcher.with_file_name("sweep") {
            _ if keep_runs => None,
            path if is_executable(&path) => Some(path),
            path => return Err(PlanError::NoFinisher { path }),
        };
        let model = base.model_path()?;
        let model_abs = model.canonicalize().map_err(|source| PlanError::ModelNotFound { path: model, source })?;
        let model_text = read_input_file("model file", &model_abs, MAX_URDF_FILE_BYTES)?;
        let model_name = model_abs
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| PlanError::ModelName { path: model_abs.clone() })?
            .to_owned();
        let definition = SweepDefinition {
            scenario: base.path.clone(),
            scenario_hash: Some(base.hash.clone()),
            model: Some(model_abs.clone()),
            model_hash: Some(content_hash(model_text.as_bytes())),
            sets: sets.to_vec(),
            grid,
            launcher,
        };
        // Every point checked before anything is written (its model read from where it is now).
        let model_dir = model_abs.parent().unwrap_or(Path::new("/")).to_path_buf();
        let texts = point_texts(&definition.grid, base, &model_name, &model_dir)?;
        // From here on the folder is written: only by the holder of its lock.
        let lock = FolderLock::take(dir, LOCK_WAIT)?;
        match Self::open(dir) {
            Ok(existing) => {
                let differences = existing.definition.differences(&definition);
                if !differences.is_empty() {
                    return Err(PlanError::AnotherSweep { dir: dir.to_path_buf(), differences });
                }
            }
            Err(_) if std::fs::read_dir(dir).is_ok_and(|e| e.flatten().any(|e| e.file_name() != "sweep.lock")) => {
                return Err(PlanError::NotASweepFolder { dir: dir.to_path_buf() });
            }
            Err(_) => {}
        }
        let plan = Self { dir: dir.to_path_buf(), definition, lock: Some(Arc::new(lock)), finisher };
        plan.write(&model_name, &model_text, &texts)?;
        Ok(plan)
    }

    /// Writes the plan's files: the model (the bytes hashed are the bytes the points run with),
    /// the points' scenario files `texts`, `commands.txt` and, last, `sweep.json`.
    fn write(&self, model_name: &str, model_text: &str, texts: &[String]) -> Result<(), PlanError> {
        let write = |path: PathBuf, bytes: &[u8]| {
            std::fs::write(&path, bytes).map_err(|source| PlanError::Write { path, source })
        };
        let create = |path: PathBuf| std::fs::create_dir_all(&path).map_err(|source| PlanError::Write { path, source });
        let points = self.dir.join("points");
        create(points.clone())?;
        create(self.dir.join("runs"))?;
        write(points.join(model_name), model_text.as_bytes())?;
        let mut commands = String::new();
        for (i, text) in texts.iter().enumerate() {
            write(self.point_file(i), text.as_bytes())?;
            commands.push_str(&self.command_line(i));
            commands.push('\n');
        }
        write(self.dir.join("commands.txt"), commands.as_bytes())?;
        let json = serde_json::to_string_pretty(&self.definition)?;
        write(self.dir.join("sweep.json"), (json + "\n").as_bytes())
    }

    /// Opens the sweep in `dir` (its `sweep.json`), without taking its lock.
    pub fn open(dir: &Path) -> Result<Self, OpenError> {
        let path = dir.join("sweep.json");
        let text = read_input_file("sweep file", &path, MAX_SWEEP_JSON_BYTES)
            .map_err(|source| OpenError::Read { dir: dir.to_path_buf(), source })?;
        let definition: SweepDefinition =
            serde_json::from_str(&text).map_err(|source| OpenError::Json { path: path.clone(), source })?;
        let grid = grid_of(&definition.sets).map_err(|source| OpenError::Grid { path, source })?;
        Ok(Self {
            dir: dir.to_path_buf(),
            definition: SweepDefinition { grid, ..definition },
            lock: None,
            finisher: None,
        })
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.definition.grid
    }

    /// Point `i`'s scenario file.
    pub fn point_file(&self, i: usize) -> PathBuf {
        self.dir.join("points").join(format!("{}.toml", self.grid().point_name(i)))
    }

    /// Point `i`'s scenario, as its processes read it.
    pub fn point_scenario(&self, i: usize) -> Result<ControllerScenario, ConfigError> {
        ControllerScenario::from_file(&self.point_file(i))
    }

    /// The folder `launch` writes point `i` into (it holds `pair0/`).
    pub fn run_folder(&self, i: usize) -> PathBuf {
        self.dir.join("runs").join(self.grid().point_name(i))
    }

    /// The launcher's arguments for point `i`, relative to the sweep's folder. Lockstep, so
    /// that the result does not depend on the machine's load; without run.mcap, which a sweep
    /// does not read. With `cpus`, two CPUs of the point's own, its loops are pinned there as a
    /// lone lockstep run's are (`--cpus`, `--no-fifo`: pinning and memory locking, no
    /// SCHED_FIFO); without, as when several points share the machine's cores, nothing is
    /// pinned and the default wait's polls yield the CPU to the other points' processes
    /// (docs/performance.md, "Lockstep pairs that share CPUs"). With `drop_records` (the point's
    /// per-cycle records are removed once its row is computed) the plant writes no
    /// `telemetry.csv`, which the row is not computed from, and the controller writes its log
    /// in binary rows (`controller.f64`), which are read back without parsing.
    pub fn launch_args(&self, i: usize, cpus: Option<[usize; 2]>, drop_records: bool) -> Vec<String> {
        let name = self.grid().point_name(i);
        let mut args = vec![format!("points/{name}.toml"), "--lockstep".into()];
        match cpus {
            Some([a, b]) => args.extend(["--no-fifo".into(), "--cpus".into(), format!("{a},{b}")]),
            None => args.push("--no-rt".into()),
        }
        args.extend(["--no-progress".into(), "--no-mcap".into()]);
        if drop_records {
            args.extend(["--no-telemetry".into(), "--f64-log".into()]);
        }
        args.extend(["--out".into(), format!("runs/{name}")]);
        args
    }

    /// The log file of point `i`'s launcher, relative to the sweep's folder.
    pub fn log_name(&self, i: usize) -> String {
        format!("runs/{}.log", self.grid().point_name(i))
    }

    /// Point `i`'s line of `commands.txt`: its launch, then, with a [`Plan::finisher`], its
    /// row computed and its per-cycle records dropped once the launch has succeeded. Unpinned:
    /// how many lines run at once, and on which machine, is the batch scheduler's choice.
    pub fn command_line(&self, i: usize) -> String {
        let mut words = vec![shell_quote(&self.definition.launcher.to_string_lossy())];
        // A line that finishes its point drops its records, as a direct sweep does.
        words.extend(self.launch_args(i, None, self.finisher.is_some()).iter().map(|a| shell_quote(a)));
        let log = shell_quote(&self.log_name(i));
        let launch = format!("{} > {log} 2>&1", words.join(" "));
        match &self.finisher {
            None => launch,
            Some(sweep) => format!(
                "{launch} && {} --finish-point . {} >> {log} 2>&1",
                shell_quote(&sweep.to_string_lossy()),
                self.grid().point_name(i)
            ),
        }
    }

    /// The file a finished planned point leaves its row of `sweep.csv` in.
    pub fn row_file(&self, i: usize) -> PathBuf {
        self.run_folder(i).join("row.csv")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn definition(scenario: &str, scenario_hash: Option<&str>, model_hash: Option<&str>) -> SweepDefinition {
        let sets = vec!["controller.xi=0.6,0.7".to_owned()];
        SweepDefinition {
            scenario: scenario.into(),
            scenario_hash: scenario_hash.map(str::to_owned),
            model: Some("/m/arm.urdf".into()),
            model_hash: model_hash.map(str::to_owned),
            grid: grid_of(&sets).unwrap(),
            sets,
            launcher: "/bin/launch".into(),
        }
    }

    #[test]
    fn a_sweep_resumes_only_with_the_same_axes_scenario_content_and_model_content() {
        let old = definition("a.toml", Some("fnv1a64:1"), Some("fnv1a64:2"));
        // Another file name with the same content is the same sweep.
        assert!(old.differences(&definition("b.toml", Some("fnv1a64:1"), Some("fnv1a64:2"))).is_empty());
        let other = old.differences(&definition("b.toml", Some("fnv1a64:9"), Some("fnv1a64:2")));
        assert_eq!(other.len(), 1, "{other:?}");
        assert!(other[0].contains("scenario a.toml (fnv1a64:1)") && other[0].contains("b.toml (fnv1a64:9)"));
        let model = old.differences(&definition("a.toml", Some("fnv1a64:1"), Some("fnv1a64:8")));
        assert!(model.len() == 1 && model[0].contains("model /m/arm.urdf"), "{model:?}");
        let mut axes = definition("a.toml", Some("fnv1a64:1"), Some("fnv1a64:2"));
        axes.sets = vec!["controller.xi=0.6".into()];
        assert!(old.differences(&axes)[0].contains("other --set options"));
        // A sweep.json from before the hashes were recorded cannot be told to be this sweep.
        let older = definition("a.toml", None, None);
        assert_eq!(older.differences(&old).len(), 2);
    }

    #[test]
    fn a_launcher_is_made_absolute_or_refused() {
        let sh = resolve_launcher(Path::new("sh")).unwrap();
        assert!(sh.is_absolute(), "{}", sh.display());
        let e = resolve_launcher(Path::new("./no-such-launcher")).unwrap_err().to_string();
        assert!(e.contains("cannot be found"), "{e}");
        let plain = std::env::temp_dir().join(format!("sweep-launcher-unit-{}", std::process::id()));
        std::fs::write(&plain, "not a program\n").unwrap();
        let e = resolve_launcher(&plain).unwrap_err().to_string();
        std::fs::remove_file(&plain).unwrap();
        assert!(e.contains("not executable"), "{e}");
        assert!(resolve_launcher(Path::new("/")).unwrap_err().to_string().contains("not a file"));
    }

    #[test]
    fn shell_quoting_leaves_plain_words_and_quotes_the_rest() {
        assert_eq!(shell_quote("runs/p0001"), "runs/p0001");
        assert_eq!(shell_quote("/a b/launch"), "'/a b/launch'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
    }
}
