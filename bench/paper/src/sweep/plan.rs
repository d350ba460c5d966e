//! A sweep on disk: `sweep.json` (the scenario and the grid), one scenario file per point under
//! `points/`, the model they share, and `commands.txt`, one shell line per point that runs it
//! with `launch` into `runs/<point>`. The direct sweep runs the same commands itself; a batch
//! scheduler runs the lines as they are, from the sweep's folder.

use super::axes::{Axis, Grid};
use super::lock::{FolderLock, LOCK_WAIT};
use super::point_scenario::{BaseScenario, bounded_read_message, content_hash};
use controller::ControllerScenario;
use plant::model::limits::MAX_URDF_FILE_BYTES;
use plant::scenario_file::read_bounded_file;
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
}

/// The grid of the `--set` options `sets`.
pub fn grid_of(sets: &[String]) -> Result<Grid, String> {
    let axes = sets.iter().map(|s| Axis::parse(s)).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
    Grid::new(axes).map_err(|e| e.to_string())
}

/// The launcher `given` as an absolute path with symbolic links resolved, so that
/// `commands.txt` runs from the sweep's folder and the direct sweep (which runs its points
/// there) finds it. A bare name is looked up on `PATH`, as a shell would.
pub fn resolve_launcher(given: &Path) -> Result<PathBuf, String> {
    use std::os::unix::ffi::OsStrExt;
    let shown = given.display();
    if given.as_os_str().is_empty() {
        return Err(
            "the launcher path is empty; give the path of the launch binary (e.g. target/release/launch)".into()
        );
    }
    let path = if given.as_os_str().as_bytes().contains(&b'/') {
        given.to_path_buf()
    } else {
        std::env::var_os("PATH")
            .and_then(|paths| std::env::split_paths(&paths).map(|d| d.join(given)).find(|p| is_executable(p)))
            .ok_or_else(|| {
                format!("the launcher {shown} is not on PATH; give its path (e.g. ./{shown} or target/release/launch)")
            })?
    };
    let absolute = path.canonicalize().map_err(|e| {
        format!("the launcher {shown} cannot be found ({e}); give the path of the launch binary (e.g. target/release/launch)")
    })?;
    if !absolute.is_file() {
        return Err(format!("the launcher {shown} ({}) is not a file; give the launch binary", absolute.display()));
    }
    if !is_executable(&absolute) {
        return Err(format!("the launcher {shown} ({}) is not executable; give the launch binary", absolute.display()));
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

impl Plan {
    /// Writes the sweep of `base` over `grid` into `dir`, after checking every point as the
    /// plant, the controller and the launcher would: nothing is written if one is refused. The
    /// folder's `sweep.lock` is taken before anything in it is written (a live sweep there is
    /// refused, naming its pid) and is held by the plan returned. A folder that already holds
    /// this very sweep (the same `--set` options, scenario content and model content) is
    /// reused, its finished points kept; one that holds anything else is refused, naming what
    /// differs. The launcher is resolved to an absolute path ([`resolve_launcher`]).
    pub fn create(dir: &Path, base: &BaseScenario, sets: &[String], launcher: PathBuf) -> Result<Self, String> {
        let grid = grid_of(sets)?;
        let launcher = resolve_launcher(&launcher)?;
        let model = base.model_path()?;
        let model_abs = model.canonicalize().map_err(|e| format!("model {}: {e}", model.display()))?;
        let model_text = read_bounded_file(&model_abs, MAX_URDF_FILE_BYTES)
            .map_err(|e| bounded_read_message("model file", &model_abs, MAX_URDF_FILE_BYTES, e))?;
        let model_name = model_abs.file_name().and_then(|n| n.to_str()).ok_or("the model has no file name")?.to_owned();
        let definition = SweepDefinition {
            scenario: base.path.clone(),
            scenario_hash: Some(base.hash.clone()),
            model: Some(model_abs.clone()),
            model_hash: Some(content_hash(model_text.as_bytes())),
            sets: sets.to_vec(),
            grid,
            launcher,
        };
        let keys: Vec<&str> = definition.grid.axes.iter().map(|a| a.key.as_str()).collect();
        // Every point checked before anything is written (its model read from where it is now).
        let model_dir = model_abs.parent().unwrap_or(Path::new("/")).to_path_buf();
        let mut texts = Vec::with_capacity(definition.grid.len());
        for i in 0..definition.grid.len() {
            let values = definition.grid.values(i);
            let text = base.point_text(&keys, &values, &model_name, &model_dir).map_err(|e| {
                let at: Vec<String> = keys.iter().zip(&values).map(|(k, v)| format!("{k} = {v}")).collect();
                format!("point {} ({}) is refused: {e}", definition.grid.point_name(i), at.join(", "))
            })?;
            texts.push(text);
        }
        // From here on the folder is written: only by the holder of its lock.
        let lock = FolderLock::take(dir, LOCK_WAIT)?;
        match Self::open(dir) {
            Ok(existing) => {
                let differences = existing.definition.differences(&definition);
                if !differences.is_empty() {
                    return Err(format!(
                        "{} holds another sweep: {}; give another folder, or remove {}",
                        dir.display(),
                        differences.join("; "),
                        dir.display()
                    ));
                }
            }
            Err(_) if std::fs::read_dir(dir).is_ok_and(|e| e.flatten().any(|e| e.file_name() != "sweep.lock")) => {
                return Err(format!("{} already holds files that are not a sweep; give another folder", dir.display()));
            }
            Err(_) => {}
        }
        let plan = Self { dir: dir.to_path_buf(), definition, lock: Some(Arc::new(lock)) };
        let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
        let points = dir.join("points");
        std::fs::create_dir_all(&points).map_err(|e| io(&points, e))?;
        std::fs::create_dir_all(dir.join("runs")).map_err(|e| io(dir, e))?;
        // The bytes hashed are the bytes the points run with.
        let model_copy = points.join(&model_name);
        std::fs::write(&model_copy, &model_text).map_err(|e| io(&model_copy, e))?;
        let mut commands = String::new();
        for (i, text) in texts.iter().enumerate() {
            let file = plan.point_file(i);
            std::fs::write(&file, text).map_err(|e| io(&file, e))?;
            commands.push_str(&plan.command_line(i));
            commands.push('\n');
        }
        let commands_file = dir.join("commands.txt");
        std::fs::write(&commands_file, commands).map_err(|e| io(&commands_file, e))?;
        let json = serde_json::to_string_pretty(&plan.definition).map_err(|e| e.to_string())?;
        std::fs::write(dir.join("sweep.json"), json + "\n").map_err(|e| io(dir, e))?;
        Ok(plan)
    }

    /// Opens the sweep in `dir` (its `sweep.json`), without taking its lock.
    pub fn open(dir: &Path) -> Result<Self, String> {
        let path = dir.join("sweep.json");
        let text = read_bounded_file(&path, MAX_SWEEP_JSON_BYTES).map_err(|e| {
            format!(
                "{} (is {} a sweep folder written by sweep --plan?)",
                bounded_read_message("sweep file", &path, MAX_SWEEP_JSON_BYTES, e),
                dir.display()
            )
        })?;
        let definition: SweepDefinition =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let grid = grid_of(&definition.sets).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Self { dir: dir.to_path_buf(), definition: SweepDefinition { grid, ..definition }, lock: None })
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
    pub fn point_scenario(&self, i: usize) -> Result<ControllerScenario, String> {
        ControllerScenario::from_file(&self.point_file(i)).map_err(|e| e.to_string())
    }

    /// The folder `launch` writes point `i` into (it holds `pair0/`).
    pub fn run_folder(&self, i: usize) -> PathBuf {
        self.dir.join("runs").join(self.grid().point_name(i))
    }

    /// The launcher's arguments for point `i`, relative to the sweep's folder. Lockstep, so
    /// that the result does not depend on the machine's load; without real-time settings,
    /// since several points may share the machine's cores; without run.mcap, which a sweep
    /// does not read. The default wait (spin-then-sleep) is kept: one point per two cores at a
    /// time with it is the fastest way through a sweep on this VM (README, "Sweeps").
    pub fn launch_args(&self, i: usize) -> Vec<String> {
        let name = self.grid().point_name(i);
        vec![
            format!("points/{name}.toml"),
            "--lockstep".into(),
            "--no-rt".into(),
            "--no-progress".into(),
            "--no-mcap".into(),
            "--out".into(),
            format!("runs/{name}"),
        ]
    }

    /// The log file of point `i`'s launcher, relative to the sweep's folder.
    pub fn log_name(&self, i: usize) -> String {
        format!("runs/{}.log", self.grid().point_name(i))
    }

    /// Point `i`'s line of `commands.txt`.
    pub fn command_line(&self, i: usize) -> String {
        let mut words = vec![shell_quote(&self.definition.launcher.to_string_lossy())];
        words.extend(self.launch_args(i).iter().map(|a| shell_quote(a)));
        format!("{} > {} 2>&1", words.join(" "), shell_quote(&self.log_name(i)))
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
        let e = resolve_launcher(Path::new("./no-such-launcher")).unwrap_err();
        assert!(e.contains("cannot be found"), "{e}");
        let plain = std::env::temp_dir().join(format!("sweep-launcher-unit-{}", std::process::id()));
        std::fs::write(&plain, "not a program\n").unwrap();
        let e = resolve_launcher(&plain).unwrap_err();
        std::fs::remove_file(&plain).unwrap();
        assert!(e.contains("not executable"), "{e}");
        assert!(resolve_launcher(Path::new("/")).unwrap_err().contains("not a file"));
    }

    #[test]
    fn shell_quoting_leaves_plain_words_and_quotes_the_rest() {
        assert_eq!(shell_quote("runs/p0001"), "runs/p0001");
        assert_eq!(shell_quote("/a b/launch"), "'/a b/launch'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
    }
}
