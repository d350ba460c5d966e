//! Shared pieces of the benchmarks and the launcher: latency histograms and their reports.

pub mod claims;
pub mod control_loss;
pub mod figures;
pub mod histogram;
pub mod latency_plot;
pub mod lockstep;
pub mod machine_baseline;
pub mod mcap_export;
pub mod miss_causes;
pub mod plots;
pub mod run_folder;
pub mod sampled_data_rule;
pub mod step_timing;
pub mod summary;
pub mod sweep;
pub mod sweep_claims;
