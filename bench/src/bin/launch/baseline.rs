//! The machine baseline of a real-time run: before the pairs start, a `cyclictest`-like probe of
//! the CPUs their loops will use, with the loops' placement and policy
//! ([`pair_runtime::realtime::baseline`]); after they started, its files in every run folder
//! ([`bench::machine_baseline`]).

use super::Cli;
use super::pair_process::{Hosts, RunningPair};
use super::placement::Placement;
use bench::machine_baseline::{MeasuredBaseline, format_cpus};
use pair_runtime::console_line;
use pair_runtime::realtime::baseline::{MAX_DURATION, MIN_DURATION, probe, probe_request};
use std::time::Duration;

/// Parses `--baseline-s`: seconds within what the probe takes.
pub fn parse_seconds(text: &str) -> Result<f64, String> {
    let (min, max) = (MIN_DURATION.as_secs_f64(), MAX_DURATION.as_secs_f64());
    match text.trim().parse::<f64>() {
        Ok(s) if (min..=max).contains(&s) => Ok(s),
        Ok(s) => Err(format!("{s} s is out of range: allowed {min} to {max} s")),
        Err(_) => Err(format!("{text:?} is not a number of seconds: allowed {min} to {max} s")),
    }
}

/// Measures the machine baseline, printing one line, unless the run has none: `--no-baseline`,
/// lockstep (a batch computation, not timed), or a pair across two hosts. With `--no-rt` the
/// loops run unpinned at normal priority, and so does one probe thread. Call before the first
/// pair starts; an interrupt during the probe stops the run before anything started.
pub fn measure_before_start(
    cli: &Cli,
    hosts: &Hosts,
    placement: &Placement,
) -> Result<Option<MeasuredBaseline>, String> {
    if cli.no_baseline || cli.lockstep || *hosts != Hosts::Local {
        return Ok(None);
    }
    let requests: Vec<_> = if cli.realtime.no_rt {
        vec![probe_request(false, false, 0, cli.realtime.priority)]
    } else {
        placement
            .used_cpus()
            .into_iter()
            .map(|cpu| probe_request(true, !cli.realtime.no_fifo, cpu, cli.realtime.priority))
            .collect()
    };
    let result = probe(&requests, Duration::from_secs_f64(cli.baseline_s)).map_err(|e| e.to_string())?;
    if pair_runtime::shutdown::requested() {
        return Err("interrupted during the machine baseline; no pair was started".into());
    }
    if let Some(warning) = result.warning() {
        console_line!("launch: machine baseline: {warning}");
    }
    let measured = MeasuredBaseline::from_probe(&result);
    let on = match measured.baseline.cpus.iter().map(|c| c.cpu).collect::<Option<Vec<usize>>>() {
        Some(list) => format!("cpu {}", list.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")),
        None => "an unpinned thread".to_owned(),
    };
    console_line!(
        "launch: machine baseline over {} s on {on} (wake-up lateness of a 1 ms timer; --no-baseline skips it): {}",
        cli.baseline_s,
        format_cpus(&measured.baseline)
    );
    Ok(Some(measured))
}

/// Writes the baseline's files into every pair's run folder (created when the pair started).
/// Returns whether all were written; each failure is said on its own line.
pub fn write_after_start(measured: Option<&MeasuredBaseline>, pairs: &[RunningPair]) -> bool {
    let Some(measured) = measured else { return true };
    let mut ok = true;
    for pair in pairs {
        if let Err(e) = measured.write(&pair.options.run_dir) {
            ok = false;
            console_line!("launch: pair {}: machine baseline: {e}", pair.options.pair);
        }
    }
    ok
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_baseline_length_out_of_range_or_not_a_number_is_refused_with_the_range() {
        assert_eq!(parse_seconds("2"), Ok(2.0));
        assert_eq!(parse_seconds("0.5"), Ok(0.5));
        assert_eq!(parse_seconds("0").unwrap_err(), "0 s is out of range: allowed 0.1 to 600 s");
        assert_eq!(parse_seconds("1e9").unwrap_err(), "1000000000 s is out of range: allowed 0.1 to 600 s");
        assert!(parse_seconds("NaN").unwrap_err().contains("out of range"));
        assert_eq!(parse_seconds("two").unwrap_err(), "\"two\" is not a number of seconds: allowed 0.1 to 600 s");
    }
}
