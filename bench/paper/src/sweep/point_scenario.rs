//! One point's scenario file: the base scenario with the swept keys set, checked by the same
//! parsers the plant, the controller and the launcher use, so that a sweep refuses a bad point
//! before any point runs.

use controller::ControllerScenario;
use plant::config::PlantConfig;
use plant::error::ScenarioFileError;
use plant::run_config::RunConfig;
use plant::scenario_file::{BoundedReadError, MAX_SCENARIO_FILE_BYTES, read_bounded_file};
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

/// Why a bounded read of `path` (a file of `what`, e.g. a scenario) failed, as a message.
pub fn bounded_read_message(what: &str, path: &Path, limit: u64, e: BoundedReadError) -> String {
    let shown = path.display().to_string();
    match e {
        BoundedReadError::Io(reason) => format!("cannot read {what} {shown}: {reason}"),
        BoundedReadError::NotARegularFile(kind) if limit == MAX_SCENARIO_FILE_BYTES => {
            ScenarioFileError::NotARegularFile { path: shown, kind }.to_string()
        }
        BoundedReadError::TooLarge(size) if limit == MAX_SCENARIO_FILE_BYTES => {
            ScenarioFileError::TooLarge { path: shown, size, limit }.to_string()
        }
        BoundedReadError::NotARegularFile(kind) => {
            format!("{what} {shown} is {kind}, not a regular file; allowed: a regular file of at most {limit} bytes")
        }
        BoundedReadError::TooLarge(size) => format!("{what} {shown} is {size} bytes; allowed: at most {limit} bytes"),
    }
}

/// Sets `key` (a dotted path) in `table` to `value`. The key must already be in the file: a
/// sweep over a key the scenario does not name would silently sweep nothing if the key were
/// misspelt. Integers stay integers (the value must then be whole), and an array of numbers (a
/// per-joint value) gets `value` in every element.
pub fn set_key(table: &mut toml::Table, key: &str, value: f64) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let (leaf, tables) = parts.split_last().ok_or_else(|| format!("{key:?} is not a dotted path"))?;
    let mut node = table;
    for (depth, part) in tables.iter().enumerate() {
        node = node
            .get_mut(*part)
            .and_then(toml::Value::as_table_mut)
            .ok_or_else(|| format!("{key}: the scenario has no table [{}]", parts[..=depth].join(".")))?;
    }
    let slot = node
        .get_mut(*leaf)
        .ok_or_else(|| format!("{key}: the scenario does not set this key; add it to the scenario file first"))?;
    let whole = |v: f64| -> Result<toml::Value, String> {
        if v.fract() == 0.0 && v.abs() < 9e15 {
            Ok(toml::Value::Integer(v as i64))
        } else {
            Err(format!("{key} is an integer in the scenario; {v} is not a whole number"))
        }
    };
    let replace = |old: &toml::Value| -> Result<toml::Value, String> {
        match old {
            toml::Value::Integer(_) => whole(value),
            toml::Value::Float(_) => Ok(toml::Value::Float(value)),
            other => Err(format!("{key} is a {} in the scenario; only numbers can be swept", other.type_str())),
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

impl BaseScenario {
    /// Reads and parses `path`: a regular file of at most [`MAX_SCENARIO_FILE_BYTES`], read
    /// with the plant's bounded reader, so that `/dev/zero` or a FIFO is refused at once as
    /// `launch` refuses it.
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = read_bounded_file(path, MAX_SCENARIO_FILE_BYTES)
            .map_err(|e| bounded_read_message("scenario file", path, MAX_SCENARIO_FILE_BYTES, e))?;
        let table = text.parse().map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Self { path: path.to_path_buf(), hash: content_hash(text.as_bytes()), table })
    }

    /// The model file the scenario names, resolved against the scenario's folder.
    pub fn model_path(&self) -> Result<PathBuf, String> {
        let model = self
            .table
            .get("plant")
            .and_then(|p| p.get("model"))
            .and_then(toml::Value::as_str)
            .ok_or_else(|| format!("{}: [plant] model is not set", self.path.display()))?;
        let dir = self.path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(dir.join(model))
    }

    /// The text of the point with `keys` set to `values`, its model named `model` (a path
    /// relative to where the point's file will be), checked as every process checks it.
    pub fn point_text(&self, keys: &[&str], values: &[f64], model: &str, model_dir: &Path) -> Result<String, String> {
        let mut table = self.table.clone();
        for (key, value) in keys.iter().zip(values) {
            set_key(&mut table, key, *value).map_err(|e| {
                if e.contains("has no table") || e.contains("does not set") {
                    format!("{e}\n  keys the scenario sets: {}", numeric_keys(&self.table).join(", "))
                } else {
                    e
                }
            })?;
        }
        if let Some(plant) = table.get_mut("plant").and_then(toml::Value::as_table_mut) {
            plant.insert("model".into(), toml::Value::String(model.to_owned()));
        }
        let text = toml::to_string(&table).map_err(|e| e.to_string())?;
        check(&text, model_dir)?;
        Ok(text)
    }
}

/// Parses `text` as the controller, the plant and the run configuration do, and loads its model
/// from `model_dir`: what `launch` would refuse, refused here.
pub fn check(text: &str, model_dir: &Path) -> Result<(), String> {
    ControllerScenario::from_toml_str(text).map_err(|e| e.to_string())?;
    let plant = PlantConfig::from_toml_str(text).map_err(|e| e.to_string())?;
    plant.load_model::<6>(model_dir).map_err(|e| e.to_string())?;
    RunConfig::from_toml_str(text).map_err(|e| e.to_string())?.validate().map_err(|e| e.to_string())?;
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
        let mut t = table();
        assert!(set_key(&mut t, "run.period", 1.0).unwrap_err().contains("does not set"));
        assert!(set_key(&mut t, "plant.model", 1.0).unwrap_err().contains("no table [plant]"));
        assert!(set_key(&mut t, "controller.law", 1.0).unwrap_err().contains("only numbers"));
        assert!(set_key(&mut t, "run.deadline_us", 2.5).unwrap_err().contains("whole number"));
        assert_eq!(numeric_keys(&t), vec!["controller.k", "run.deadline_us", "run.period_s"]);
    }
}
