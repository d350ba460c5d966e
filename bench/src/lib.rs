//! Launching plant/controller pairs and benchmarking them: the run folder and its summary,
//! latency histograms, the causes of deadline misses, the machine's own baseline, pictures of
//! latency, the records export (`run.mcap`), the step's instruction budget and the helpers of
//! the benchmarks.

pub mod callgrind;
pub mod child_process;
pub mod control_loss;
pub mod font;
pub mod histogram;
pub mod latency_plot;
pub mod machine_baseline;
pub mod mcap_export;
pub mod miss_causes;
pub mod repeats;
pub mod run_folder;
pub mod sibling_binaries;
pub mod step_budget;
pub mod step_timing;
pub mod summary;
pub mod timed_command;
