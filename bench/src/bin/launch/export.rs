//! `launch --export-mcap RUN_DIR [SCENARIO]`: writes `run.mcap` for a run folder that has none
//! (a run with `--no-mcap`, or one whose launcher was killed before it wrote the file), from the
//! folder's records and stats files, and runs nothing.
//!
//! What [`RunInfo`] needs comes from the folder: mode, period and planned cycles from
//! `plant_stats.json`, the pair's name from `summary.json`. The scenario's path is recorded
//! nowhere in the folder, so it is given as the launcher's scenario argument (default
//! `scenarios/s1.toml`, as for a run) and checked against the folder: its law must be the one
//! `controller_stats.json` names and its period the plant's.

use bench::mcap_export::{FILE_NAME, RunInfo, write_run_mcap};
use controller::ControllerScenario;
use controller::config::LawKind;
use pair_runtime::console_line;
use pair_runtime::process::stats::{ControllerStats, Mode, PlantStats, read_json};
use pair_runtime::records::reserved::is_placeholder;
use plant::run_config::RunConfig;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Files without which the folder is not a run folder the exporter can use.
const NEEDED: [&str; 3] = ["telemetry.csv", "timing.csv", "plant_stats.json"];

/// Writes `dir/run.mcap`. `scenario` is the scenario the run used (default
/// `scenarios/s1.toml`); `pair` names the pair when `summary.json` does not (its launcher was
/// killed). Errors (exit 2) are for a folder or scenario that cannot give a true file; a file that
/// cannot be written is exit 1.
pub fn export_mcap(dir: &Path, scenario: Option<&Path>, pair: Option<&str>) -> Result<ExitCode, String> {
    let info = run_info(dir, scenario, pair)?;
    match write_run_mcap(dir, &info) {
        Ok(written) => {
            let messages: Vec<String> = written.messages.iter().map(|(topic, n)| format!("{topic} {n}")).collect();
            console_line!(
                "launch: wrote {} ({} bytes; pair {}, scenario {}, {} mode; messages {}; {} attachment(s))",
                written.path.display(),
                written.bytes,
                info.pair,
                info.scenario.display(),
                if info.lockstep { "lockstep" } else { "real-time" },
                messages.join(", "),
                written.attachments.len()
            );
            for note in &written.notes {
                console_line!("launch: note: {note}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            console_line!("launch: error: {e}");
            Ok(ExitCode::from(1))
        }
    }
}

/// What the exporter needs beyond the folder, from the folder's files and the given scenario.
fn run_info(dir: &Path, scenario: Option<&Path>, pair: Option<&str>) -> Result<RunInfo, String> {
    let meta = std::fs::metadata(dir).map_err(|e| format!("--export-mcap {}: {e}", dir.display()))?;
    if !meta.is_dir() {
        return Err(format!("--export-mcap {}: not a folder; give a run folder (e.g. runs/s1-…/pair0)", dir.display()));
    }
    let mcap = dir.join(FILE_NAME);
    if mcap.symlink_metadata().is_ok() {
        return Err(format!("{} already exists; remove it to write it again", mcap.display()));
    }
    let missing: Vec<&str> = NEEDED.iter().copied().filter(|f| !dir.join(f).is_file()).collect();
    if !missing.is_empty() {
        // The launcher's --out folder holds one folder per pair.
        if dir.join("pair0").is_dir() {
            return Err(format!(
                "{} holds one folder per pair: give one of them, e.g. --export-mcap {}",
                dir.display(),
                dir.join("pair0").display()
            ));
        }
        return Err(format!(
            "{} is not a run folder the export can use: {} missing (needed: {})",
            dir.display(),
            missing.join(", "),
            NEEDED.join(", ")
        ));
    }
    let plant = read_json::<PlantStats>(&dir.join("plant_stats.json"))
        .map_err(|e| format!("{e}; the run's mode, period and planned cycles are known only from it"))?;

    let scenario = scenario.map_or_else(|| PathBuf::from("scenarios/s1.toml"), Path::to_path_buf);
    if !scenario.is_file() {
        return Err(format!(
            "scenario file {} not found; give the scenario the run used with --scenario FILE",
            scenario.display()
        ));
    }
    check_scenario(dir, &scenario, &plant)?;

    Ok(RunInfo {
        pair: pair_name(dir, pair)?,
        scenario,
        lockstep: plant.mode == Mode::Lockstep,
        period_ns: (plant.period_s * 1e9).round() as u64,
        cycles_planned: plant.cycles_planned,
        // The file the summary reads too (`run_folder::read_controller_log`).
        controller_log_binary: dir.join(controller::diagnostics_log::F64_ROWS_NAME).exists(),
    })
}

/// Refuses a scenario the folder shows the run did not use (another law or period), since
/// run.mcap would then carry the wrong scenario's text under the run's records.
fn check_scenario(dir: &Path, scenario: &Path, plant: &PlantStats) -> Result<(), String> {
    let run_config = RunConfig::from_toml_file(scenario).map_err(|e| e.to_string())?;
    let plant_ns = (plant.period_s * 1e9).round() as u64;
    if run_config.period_ns() != plant_ns {
        return Err(format!(
            "scenario {} has a period of {} s, but the run in {} had {} s (plant_stats.json): give the scenario the run used",
            scenario.display(),
            run_config.period_s,
            dir.display(),
            plant.period_s
        ));
    }
    let law = match ControllerScenario::from_file(scenario).map_err(|e| e.to_string())?.controller.law {
        LawKind::Ptppc => "ptppc",
        LawKind::TraditionalPpc => "traditional_ppc",
    };
    // A killed controller never finished its stats file: then only the period is checked.
    if let Ok(stats) = read_json::<ControllerStats>(&dir.join("controller_stats.json"))
        && stats.law != law
    {
        return Err(format!(
            "scenario {} runs law {law}, but the run in {} ran {} (controller_stats.json): give the scenario the run used",
            scenario.display(),
            dir.display(),
            stats.law
        ));
    }
    Ok(())
}

/// The pair's name: `summary.json`'s, else `--pair`, else the folder's name (said on the console).
fn pair_name(dir: &Path, given: Option<&str>) -> Result<String, String> {
    let path = dir.join("summary.json");
    let recorded = std::fs::read_to_string(&path)
        .ok()
        .filter(|text| !is_placeholder(text))
        .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
        .and_then(|summary| summary.get("pair").and_then(|p| p.as_str()).map(str::to_owned));
    match (recorded, given) {
        (Some(recorded), Some(given)) if recorded != given => {
            Err(format!("--pair {given}, but {} names the pair {recorded}: leave --pair out", path.display()))
        }
        (Some(recorded), _) => Ok(recorded),
        (None, Some(given)) if !given.trim().is_empty() => Ok(given.to_owned()),
        (None, Some(_)) => Err("--pair is empty: give the pair's name, or leave --pair out".into()),
        (None, None) => {
            let name = dir.canonicalize().ok().and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()));
            let name = name.unwrap_or_else(|| "unknown".to_owned());
            console_line!(
                "launch: {} does not name the pair (its launcher did not finish it); naming it {name} after the folder (--pair NAME gives another)",
                path.display()
            );
            Ok(name)
        }
    }
}
