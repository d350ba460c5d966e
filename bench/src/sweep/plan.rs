//! A sweep on disk: `sweep.json` (the scenario and the grid), one scenario file per point under
//! `points/`, the model they share, and `commands.txt`, one shell line per point that runs it
//! with `launch` into `runs/<point>`. The direct sweep runs the same commands itself; a batch
//! scheduler runs the lines as they are, from the sweep's folder.

use super::axes::{Axis, Grid};
use super::point_scenario::BaseScenario;
use controller::ControllerScenario;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The definition of a sweep, as `sweep.json` holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepDefinition {
    /// The base scenario file, as given (for the record; the point files are what runs).
    pub scenario: PathBuf,
    /// The `--set` options, as given: the grid is made from them again when the sweep is
    /// opened (a float read back from JSON may differ from the one written in its last bit).
    pub sets: Vec<String>,
    /// The swept keys and their values (for the reader; [`Plan::open`] uses `sets`).
    pub grid: Grid,
    /// The `launch` binary the commands call.
    pub launcher: PathBuf,
}

/// A sweep's folder with its definition.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The sweep's folder; every path in `commands.txt` is relative to it.
    pub dir: PathBuf,
    /// What it sweeps.
    pub definition: SweepDefinition,
}

/// The grid of the `--set` options `sets`.
pub fn grid_of(sets: &[String]) -> Result<Grid, String> {
    let axes = sets.iter().map(|s| Axis::parse(s)).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
    Grid::new(axes).map_err(|e| e.to_string())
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
    /// plant, the controller and the launcher would: nothing is written if one is refused. A
    /// folder that already holds this very sweep is reused (its finished points stay); one
    /// that holds anything else is refused.
    pub fn create(dir: &Path, base: &BaseScenario, sets: &[String], launcher: PathBuf) -> Result<Self, String> {
        let grid = grid_of(sets)?;
        let definition = SweepDefinition { scenario: base.path.clone(), sets: sets.to_vec(), grid, launcher };
        match Self::open(dir) {
            Ok(existing) if existing.definition.sets == definition.sets => {}
            Ok(_) => {
                return Err(format!(
                    "{} holds another sweep (its sweep.json has other keys or values); give another folder, or the same --set options to resume it",
                    dir.display()
                ));
            }
            Err(_) if std::fs::read_dir(dir).is_ok_and(|mut e| e.next().is_some()) => {
                return Err(format!("{} already holds files that are not a sweep; give another folder", dir.display()));
            }
            Err(_) => {}
        }
        let model = base.model_path()?;
        let model_abs = model.canonicalize().map_err(|e| format!("model {}: {e}", model.display()))?;
        let model_name = model_abs.file_name().and_then(|n| n.to_str()).ok_or("the model has no file name")?.to_owned();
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
        let plan = Self { dir: dir.to_path_buf(), definition };
        let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
        let points = dir.join("points");
        std::fs::create_dir_all(&points).map_err(|e| io(&points, e))?;
        std::fs::create_dir_all(dir.join("runs")).map_err(|e| io(dir, e))?;
        std::fs::copy(&model_abs, points.join(&model_name)).map_err(|e| io(&model_abs, e))?;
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

    /// Opens the sweep in `dir` (its `sweep.json`).
    pub fn open(dir: &Path) -> Result<Self, String> {
        let path = dir.join("sweep.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!("{}: {e} (is {} a sweep folder written by sweep --plan?)", path.display(), dir.display())
        })?;
        let definition: SweepDefinition =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let grid = grid_of(&definition.sets).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Self { dir: dir.to_path_buf(), definition: SweepDefinition { grid, ..definition } })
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

    #[test]
    fn shell_quoting_leaves_plain_words_and_quotes_the_rest() {
        assert_eq!(shell_quote("runs/p0001"), "runs/p0001");
        assert_eq!(shell_quote("/a b/launch"), "'/a b/launch'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
    }
}
