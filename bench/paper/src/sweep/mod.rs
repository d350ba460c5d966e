//! Sweeps: a scenario run through the real pair in lockstep at every point of a grid over its
//! keys, each point's results one row of `sweep.csv`, with heat maps and line plots of them.
//!
//! - [`axes`] — the keys and values swept (`--set KEY=a:b:n[:log]`), and the grid.
//! - [`point_scenario`] — one point's scenario file, checked as the processes check it.
//! - [`plan`] — the sweep on disk (`sweep.json`, `points/`, `commands.txt`).
//! - [`lock`] — `sweep.lock`, one sweep at a time in a folder.
//! - [`runner`] — runs the points N at a time, resuming an interrupted sweep.
//! - [`point_result`] — what one point's run folder gives.
//! - [`table`] — `sweep.csv`.
//! - [`plots`] — heat maps (two swept keys) and line plots (one).
//!
//! How to run one, on one machine or a batch scheduler, and what the paper's sweeps found:
//! `docs/reproducing-the-paper.md`, "Sweeps".

pub mod axes;
pub mod lock;
pub mod plan;
pub mod plots;
pub mod point_result;
pub mod point_scenario;
pub mod runner;
pub mod table;
