//! One point's scenario file: the base scenario with the swept keys set, checked by the same
//! parsers the plant, the controller and the launcher use, so that a sweep refuses a bad point
//! before any point runs.

use controller::{ConfigError, ControllerScenario};
use ipc_types::JOINT_COUNT;
use plant::config::PlantConfig;
use plant::error::{ModelLoadError, PlantConfigError};
use plant::run_config::{RunConfig, RunConfigError};
use scenario_file::ScenarioFileError;
use scenario_file::{BoundedReadError, MAX_SCENARIO_FILE_BYTES, read_bounded_file};
use std::path::{Path, PathBuf};

/// The scenario a sweep starts from.
#[derive(Debug, Clone)]
pub struct BaseScenario {
    /// The file it was read from.
    pub path: PathBuf,
    /// The hash of its bytes ([`content_hash`]): a resumed sweep must have been made from the
    /// same content.
    pub hash: String,
    table: toml::Table,
}

/// The hash a sweep records of its scenario's and its model's bytes: 64-bit FNV-1a, as
/// `fnv1a64:<16 hex digits>`. It tells an edited or another file from the one a sweep folder
/// was made from (no real hash crate is in the workspace; this one is not meant to resist a
/// forger, only to notice a change).
pub fn content_hash(bytes: &[u8]) -> String {
    const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let hash = bytes.iter().fold(OFFSET_BASIS, |h, b| (h ^ u64::from(*b)).wrapping_mul(PRIME));
    format!("fnv1a64:{hash:016x}")
}

/// Why one of a sweep's input files (its scenario, its model, its `sweep.json`) could not be
/// read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputFileError {
    /// The operating system refused (missing file, permissions, …), or the text is not UTF-8.
    #[error("cannot read {what} {}: {reason}", path.display())]
    Io {
        /// What the file is, e.g. `model file`.
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// The reason.
        reason: String,
    },
    /// A scenario file that is not a regular file or is too large, refused with the words the
    /// pair's processes use.
    #[error(transparent)]
    Scenario(ScenarioFileError),
    /// Not a regular file (a folder, a FIFO, a device, …); it was not opened.
    #[error("{what} {} is {kind}, not a regular file; allowed: a regular file of at most {limit} bytes", path.display())]
    NotARegularFile {
        /// What the file is, e.g. `model file`.
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// What it is instead, e.g. `a FIFO (named pipe)`.
        kind: &'static str,
        /// The largest size allowed, bytes.
        limit: u64,
    },
    /// Larger than allowed.
    #[error("{what} {} is {size} bytes; allowed: at most {limit} bytes", path.display())]
    TooLarge {
        /// What the file is, e.g. `model file`.
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// Its size, bytes.
        size: u64,
        /// The largest size allowed, bytes.
        limit: u64,
    },
}

/// Reads `path`, a `what` (e.g. `model file`) of at most `limit` bytes, with the plant's
/// bounded reader: a FIFO or `/dev/zero` is refused at once. With [`MAX_SCENARIO_FILE_BYTES`]
/// (a scenario file) a refusal reads as the pair's processes word it.
pub fn read_input_file(what: &'static str, path: &Path, limit: u64) -> Result<String, InputFileError> {
    read_bounded_file(path, limit).map_err(|e| {
        let (shown, path) = (path.display().to_string(), path.to_path_buf());
        match e {
            BoundedReadError::Io(reason) => InputFileError::Io { what, path, reason },
            BoundedReadError::NotARegularFile(kind) if limit == MAX_SCENARIO_FILE_BYTES => {
                InputFileError::Scenario(ScenarioFileError::NotARegularFile { path: shown, kind })
            }
            BoundedReadError::TooLarge(size) if limit == MAX_SCENARIO_FILE_BYTES => {
                InputFileError::Scenario(ScenarioFileError::TooLarge { path: shown, size, limit })
            }
            BoundedReadError::NotARegularFile(kind) => InputFileError::NotARegularFile { what, path, kind, limit },
            BoundedReadError::TooLarge(size) => InputFileError::TooLarge { what, path, size, limit },
        }
    })
}

/// Why a swept key could not be set in a scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetKeyError {
    /// The key is not a dotted path.
    #[error("{key:?} is not a dotted path")]
    NotADottedPath {
        /// The key given.
        key: String,
    },
    /// A table on the key's path is not in the scenario.
    #[error("{key}: the scenario has no table [{table}]")]
    NoTable {
        /// The key given.
        key: String,
        /// The first table on its path that is missing.
        table: String,
    },
    /// The scenario does not set the key (a sweep sets only keys the file already has).
    #[error("{key}: the scenario does not set this key; add it to the scenario file first")]
    NotSet {
        /// The key given.
        key: String,
    },
    /// The key is an integer and the value is not whole.
    #[error("{key} is an integer in the scenario; {value} is not a whole number")]
    NotWhole {
        /// The key given.
        key: String,
        /// The value it was to take.
        value: f64,
    },
    /// The key is not a number (nor an array of numbers).
    #[error("{key} is a {kind} in the scenario; only numbers can be swept")]
    NotANumber {
        /// The key given.
        key: String,
        /// Its TOML type, e.g. `string`.
        kind: &'static str,
    },
}

impl SetKeyError {
    /// Whether the key is not in the scenario at all (rather than of the wrong kind).
    pub fn is_unknown_key(&self) -> bool {
        matches!(self, Self::NoTable { .. } | Self::NotSet { .. })
    }
}

/// Sets `key` (a dotted path) in `table` to `value`. The key must already be in the file: a
/// sweep over a key the scenario does not name would silently sweep nothing if the key were
/// misspelt. Integers stay integers (the value must then be whole), and an array of numbers (a
/// per-joint value) gets `value` in every element.
pub fn set_key(table: &mut toml::Table, key: &str, value: f64) -> Result<(), SetKeyError> {
    let parts: Vec<&str> = key.split('.').collect();
    let (leaf, tables) = parts.split_last().ok_or_else(|| SetKeyError::NotADottedPath { key: key.to_owned() })?;
    let mut node = table;
    for (depth, part) in tables.iter().enumerate() {
        node = node
            .get_mut(*part)
            .and_then(toml::Value::as_table_mut)
            .ok_or_else(|| SetKeyError::NoTable { key: key.to_owned(), table: parts[..=depth].join(".") })?;
    }
    let slot = node.get_mut(*leaf).ok_or_else(|| SetKeyError::NotSet { key: key.to_owned() })?;
    let whole = |v: f64| -> Result<toml::Value, SetKeyError> {
        if v.fract() == 0.0 && v.abs() < 9e15 {
            Ok(toml::Value::Integer(v as i64))
        } else {
            Err(SetKeyError::NotWhole { key: key.to_owned(), value: v })
        }
    };
    let replace = |old: &toml::Value| -> Result<toml::Value, SetKeyError> {
        match old {
            toml::Value::Integer(_) => whole(value),
            toml::Value::Float(_) => Ok(toml::Value::Float(value)),
            other => Err(SetKeyError::NotANumber { key: key.to_owned(), kind: other.type_str() }),
        }
    };
    let new = match &*slot {
        toml::Value::Array(items) => toml::Value::Array(items.iter().map(replace).collect::<Result<Vec<_>, _>>()?),
        other => replace(other)?,
    };
    *slot = new;
    Ok(())
}

/// Every numeric key of `table` as a dotted path (what `--set` may name).
pub fn numeric_keys(table: &toml::Table) -> Vec<String> {
    fn walk(prefix: &str, table: &toml::Table, out: &mut Vec<String>) {
        for (k, v) in table {
            let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            match v {
                toml::Value::Table(t) => walk(&path, t, out),
                toml::Value::Integer(_) | toml::Value::Float(_) => out.push(path),
                toml::Value::Array(a) if a.iter().all(|x| x.is_integer() || x.is_float()) && !a.is_empty() => {
                    out.push(path)
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    walk("", table, &mut out);
    out
}

/// Why the base scenario of a sweep could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BaseScenarioError {
    /// The file could not be read, or is not a regular file of at most
    /// [`MAX_SCENARIO_FILE_BYTES`].
    #[error(transparent)]
    Read(#[from] InputFileError),
    /// The file is not TOML.
    #[error("{}: {source}", path.display())]
    Parse {
        /// The scenario file.
        path: PathBuf,
        /// What the TOML parser said.
        source: toml::de::Error,
    },
}

/// The base scenario names no model (`[plant] model`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: [plant] model is not set", path.display())]
pub struct NoModelError {
    /// The scenario file.
    pub path: PathBuf,
}

/// Why a point's scenario is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PointError {
    /// A swept key is not in the scenario; the keys it does set are listed.
    #[error("{source}\n  keys the scenario sets: {known}")]
    UnknownKey {
        /// Which key, and where it stopped.
        source: SetKeyError,
        /// The numeric keys the scenario sets, comma-separated.
        known: String,
    },
    /// A swept key cannot take its value (not a number, or not whole for an integer).
    #[error(transparent)]
    Value(SetKeyError),
    /// The point's scenario could not be written as TOML.
    #[error("cannot write the point's scenario: {0}")]
    Serialize(#[from] toml::ser::Error),
    /// A process of the pair would refuse the point.
    #[error(transparent)]
    Check(#[from] CheckError),
}

/// Why a scenario's text would be refused by a process of the pair.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckError {
    /// The controller refuses it.
    #[error(transparent)]
    Controller(#[from] ConfigError),
    /// The plant refuses its `[plant]` table.
    #[error(transparent)]
    Plant(#[from] PlantConfigError),
    /// The plant cannot load its model.
    #[error(transparent)]
    Model(#[from] ModelLoadError),
    /// The launcher refuses its `[run]` table.
    #[error(transparent)]
    Run(#[from] RunConfigError),
}

impl BaseScenario {
    /// Reads and parses `path`: a regular file of at most [`MAX_SCENARIO_FILE_BYTES`], read
    /// with the plant's bounded reader, so that `/dev/zero` or a FIFO is refused at once as
    /// `launch` refuses it.
    pub fn read(path: &Path) -> Result<Self, BaseScenarioError> {
        let text = read_input_file("scenario file", path, MAX_SCENARIO_FILE_BYTES)?;
        let table = text.parse().map_err(|source| BaseScenarioError::Parse { path: path.to_path_buf(), source })?;
        Ok(Self { path: path.to_path_buf(), hash: content_hash(text.as_bytes()), table })
    }

    /// The model file the scenario names, resolved against the scenario's folder.
    pub fn model_path(&self) -> Result<PathBuf, NoModelError> {
        let model = self
            .table
            .get("plant")
            .and_then(|p| p.get("model"))
            .and_then(toml::Value::as_str)
            .ok_or_else(|| NoModelError { path: self.path.clone() })?;
        let dir = self.path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(dir.join(model))
    }

    /// The text of the point with `keys` set to `values`, its model named `model` (a path
    /// relative to where the point's file will be), checked as every process checks it.
    pub fn point_text(
        &self,
        keys: &[&str],
        values: &[f64],
        model: &str,
        model_dir: &Path,
    ) -> Result<String, PointError> {
        let mut table = self.table.clone();
        for (key, value) in keys.iter().zip(values) {
            set_key(&mut table, key, *value).map_err(|source| {
                if source.is_unknown_key() {
                    PointError::UnknownKey { source, known: numeric_keys(&self.table).join(", ") }
                } else {
                    PointError::Value(source)
                }
            })?;
        }
        if let Some(plant) = table.get_mut("plant").and_then(toml::Value::as_table_mut) {
            plant.insert("model".into(), toml::Value::String(model.to_owned()));
        }
        let text = toml::to_string(&table)?;
        check(&text, model_dir)?;
        Ok(text)
    }
}

/// Parses `text` as the controller, the plant and the run configuration do, and loads its model
/// from `model_dir`: what `launch` would refuse, refused here.
pub fn check(text: &str, model_dir: &Path) -> Result<(), CheckError> {
    ControllerScenario::from_toml_str(text)?;
    let plant = PlantConfig::from_toml_str(text)?;
    plant.load_model::<JOINT_COUNT>(model_dir)?;
    RunConfig::from_toml_str(text)?.validate()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> toml::Table {
        "[run]\nperiod_s = 0.001\ndeadline_us = 500\n[controller]\nk = [1.0, 2.0]\nlaw = \"ptppc\"\n".parse().unwrap()
    }

    #[test]
    fn floats_integers_and_arrays_are_set() {
        let mut t = table();
        set_key(&mut t, "run.period_s", 1e-4).unwrap();
        set_key(&mut t, "run.deadline_us", 50.0).unwrap();
        set_key(&mut t, "controller.k", 3.0).unwrap();
        assert_eq!(t["run"]["period_s"].as_float(), Some(1e-4));
        assert_eq!(t["run"]["deadline_us"].as_integer(), Some(50));
        assert_eq!(t["controller"]["k"].as_array().unwrap().len(), 2);
        assert_eq!(t["controller"]["k"][1].as_float(), Some(3.0));
    }

    #[test]
    fn the_content_hash_is_fnv1a_64() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(content_hash(b""), "fnv1a64:cbf29ce484222325");
        assert_eq!(content_hash(b"a"), "fnv1a64:af63dc4c8601ec8c");
        assert_eq!(content_hash(b"foobar"), "fnv1a64:85944171f73967e8");
    }

    #[test]
    fn unknown_keys_strings_and_fractional_integers_are_refused() {
        let refusal = |key: &str, value: f64| set_key(&mut table(), key, value).unwrap_err().to_string();
        assert!(refusal("run.period", 1.0).contains("does not set"));
        assert!(refusal("plant.model", 1.0).contains("no table [plant]"));
        assert!(refusal("controller.law", 1.0).contains("only numbers"));
        assert!(refusal("run.deadline_us", 2.5).contains("whole number"));
        assert_eq!(numeric_keys(&table()), vec!["controller.k", "run.deadline_us", "run.period_s"]);
    }
}
