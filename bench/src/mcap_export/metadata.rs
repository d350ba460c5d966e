//! The metadata records: `run` (mode, law, time base, pair, cycles, period, versions, notes),
//! `scenario` (the scenario file's TOML text) and `realtime` (what each process got).

use super::clock::Clock;
use super::writer::Out;
use super::{ExportError, RunInfo};
use pair_runtime::process::stats::{ControllerStats, PlantStats, StatsReadError, read_json};
use std::collections::BTreeMap;
use std::path::Path;

/// The stats files of a run, either of which may be missing or unfinished (its error then).
struct Stats {
    plant: Result<PlantStats, StatsReadError>,
    controller: Result<ControllerStats, StatsReadError>,
}

/// The text of a value that could not be read.
fn unknown(e: &impl std::fmt::Display) -> String {
    format!("unknown ({e})")
}

/// Writes the three records. `messages` are the counts per topic; a scenario file that cannot be
/// read is noted in `notes`, which the `run` record then carries.
pub(super) fn write(
    out: &mut Out,
    dir: &Path,
    info: &RunInfo,
    clock: &Clock,
    messages: &BTreeMap<String, u64>,
    notes: &mut Vec<String>,
) -> Result<(), ExportError> {
    let stats = Stats {
        plant: read_json::<PlantStats>(&dir.join("plant_stats.json")),
        controller: read_json::<ControllerStats>(&dir.join("controller_stats.json")),
    };
    let scenario_text = std::fs::read_to_string(&info.scenario).unwrap_or_else(|e| {
        notes.push(format!("scenario {}: cannot read ({e})", info.scenario.display()));
        String::new()
    });
    let run = run_record(info, clock, &stats, &scenario_text, messages, notes);
    let scenario =
        BTreeMap::from([("path".to_owned(), info.scenario.display().to_string()), ("toml".to_owned(), scenario_text)]);
    for (name, metadata) in [("run", run), ("scenario", scenario), ("realtime", realtime_record(&stats))] {
        out.metadata(name, metadata)?;
    }
    Ok(())
}

/// The `run` record.
fn run_record(
    info: &RunInfo,
    clock: &Clock,
    stats: &Stats,
    scenario_text: &str,
    messages: &BTreeMap<String, u64>,
    notes: &[String],
) -> BTreeMap<String, String> {
    let (plant, controller) = (&stats.plant, &stats.controller);
    let law = match controller {
        Ok(c) => c.law.clone(),
        Err(e) => match scenario_law(scenario_text) {
            Some(law) => format!("{law} (from the scenario; controller_stats.json: {e})"),
            None => unknown(e),
        },
    };
    let mut run = BTreeMap::from([
        ("pair".to_owned(), info.pair.clone()),
        ("mode".to_owned(), if info.lockstep { "lockstep" } else { "realtime" }.to_owned()),
        ("law".to_owned(), law),
        ("time_base".to_owned(), clock.base.name().to_owned()),
        ("time_base_description".to_owned(), clock.base.description().to_owned()),
        ("period_ns".to_owned(), info.period_ns.to_string()),
        ("period_s".to_owned(), (info.period_ns as f64 / 1e9).to_string()),
        ("cycles_planned".to_owned(), info.cycles_planned.to_string()),
        ("cycles".to_owned(), plant.as_ref().map_or_else(unknown, |p| p.cycles.to_string())),
        ("plant_ending".to_owned(), plant.as_ref().map_or_else(unknown, |p| p.ending.to_string())),
        ("controller_ending".to_owned(), controller.as_ref().map_or_else(unknown, |c| c.ending.to_string())),
        ("bench_version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
        ("mcap_library".to_owned(), mcap::LIBRARY_IDENTIFIER.to_owned()),
        ("mcap_crate_version".to_owned(), mcap_crate_version().to_owned()),
        ("contract_version".to_owned(), ipc_types::CONTRACT_VERSION.to_string()),
        ("log_time_extrapolated_cycles".to_owned(), clock.extrapolated.to_string()),
        ("notes".to_owned(), notes.join("; ")),
    ]);
    run.extend(messages.iter().map(|(topic, n)| (format!("messages {topic}"), n.to_string())));
    run
}

/// The `realtime` record: the real-time settings and the wait each process got.
fn realtime_record(stats: &Stats) -> BTreeMap<String, String> {
    let (plant, controller) = (&stats.plant, &stats.controller);
    BTreeMap::from([
        ("plant".to_owned(), plant.as_ref().map_or_else(unknown, |p| p.realtime.clone())),
        ("plant_wait".to_owned(), plant.as_ref().map_or_else(unknown, |p| p.wait.clone())),
        ("controller".to_owned(), controller.as_ref().map_or_else(unknown, |c| c.realtime.clone())),
        ("controller_wait".to_owned(), controller.as_ref().map_or_else(unknown, |c| c.wait.clone())),
    ])
}

/// `0.26.0` of `mcap-rust/0.26.0`.
fn mcap_crate_version() -> &'static str {
    mcap::LIBRARY_IDENTIFIER.rsplit('/').next().unwrap_or(mcap::LIBRARY_IDENTIFIER)
}

/// `controller.law` of the scenario's TOML text.
fn scenario_law(text: &str) -> Option<String> {
    let value: toml::Table = text.parse().ok()?;
    value.get("controller")?.get("law")?.as_str().map(str::to_owned)
}
