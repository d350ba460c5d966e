//! The most instructions one control step can take, per law and joint count: every call of every
//! [`cases`] input counted alone by callgrind, the maximum kept with the input that reached it.
//!
//! The count is the integrator's budget, free of the machine's noise: the same binary on the same
//! inputs executes the same instructions whatever else runs. The `step_budget` binary runs
//! itself under `valgrind --tool=callgrind` ([`count_inside`]), reads the counts back
//! ([`parts`]), keeps each law's worst ([`worst_calls`]), and compares them with the committed
//! figures ([`Budget`]); docs/step-budget.md explains each data-dependent cost.

pub mod cases;
pub mod parts;
pub mod timing;

use cases::{Case, LawName};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs every call of every case between two toggles of callgrind's collection, each followed by
/// a dump: inside `valgrind --tool=callgrind --collect-atstart=no --combine-dumps=yes`, part i
/// of the output then counts call i alone. Natively it just runs the calls.
pub fn count_inside(cases: &[Box<dyn Case>]) {
    for case in cases {
        case.run(&mut |call| {
            crate::callgrind::toggle_collect();
            call();
            crate::callgrind::toggle_collect();
            crate::callgrind::dump_stats();
        });
    }
}

/// Why the calls could not be counted.
#[derive(Debug, thiserror::Error)]
pub enum CountError {
    /// valgrind could not be started.
    #[error("cannot run valgrind ({source}): install it (Debian: apt-get install valgrind)")]
    NoValgrind {
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The program under valgrind failed.
    #[error("valgrind --tool=callgrind {} ended with {status}", program.display())]
    Failed {
        /// The program counted.
        program: PathBuf,
        /// How it ended.
        status: std::process::ExitStatus,
    },
    /// The output file could not be read.
    #[error(transparent)]
    Parts(#[from] parts::PartsError),
    /// The output held another number of counts than calls were made.
    #[error("callgrind wrote {got} counts for {expected} calls")]
    Mismatch {
        /// Counts read.
        got: usize,
        /// Calls made.
        expected: usize,
    },
}

/// Counts every call of `cases` by running `program args` under callgrind (the program must run
/// [`count_inside`] on the same cases), its output in `out_file`; one count per call, in order.
pub fn count_under_callgrind(
    program: &Path,
    args: &[String],
    out_file: &Path,
    cases: &[Box<dyn Case>],
) -> Result<Vec<u64>, CountError> {
    let status = Command::new("valgrind")
        .args(["--tool=callgrind", "--collect-atstart=no", "--combine-dumps=yes", "--dump-instr=no", "--dump-line=no"])
        .arg(format!("--callgrind-out-file={}", out_file.display()))
        .args(["--quiet", "--"])
        .arg(program)
        .args(args)
        .status()
        .map_err(|source| CountError::NoValgrind { source })?;
    if !status.success() {
        return Err(CountError::Failed { program: program.to_owned(), status });
    }
    let counts = parts::dumped_counts(out_file)?;
    let expected: usize = cases.iter().map(|c| c.calls()).sum();
    if counts.len() != expected {
        return Err(CountError::Mismatch { got: counts.len(), expected });
    }
    Ok(counts)
}

/// A law and joint count.
pub type LawAndJoints = (LawName, usize);

/// The most expensive call of one law and joint count.
#[derive(Debug, Clone, PartialEq)]
pub struct WorstCall {
    /// Instructions it executed.
    pub instructions: u64,
    /// Which case (index into the cases) and which of its calls.
    pub case: usize,
    /// The call's index in its case (0: `start`).
    pub call: usize,
    /// Calls counted for this law and joint count.
    pub calls: usize,
    /// The median call's instructions.
    pub median: u64,
}

/// Each law and joint count's most expensive call among `counts` (one per call of `cases`, in
/// order); the first call to reach the maximum is kept.
pub fn worst_calls(cases: &[Box<dyn Case>], counts: &[u64]) -> BTreeMap<LawAndJoints, WorstCall> {
    let mut all: BTreeMap<LawAndJoints, Vec<u64>> = BTreeMap::new();
    let mut worst: BTreeMap<LawAndJoints, WorstCall> = BTreeMap::new();
    let mut next = counts.iter();
    for (index, case) in cases.iter().enumerate() {
        let key = (case.law(), case.joints());
        for call in 0..case.calls() {
            let instructions = *next.next().expect("one count per call");
            all.entry(key).or_default().push(instructions);
            let entry = worst.entry(key).or_insert(WorstCall { instructions, case: index, call, calls: 0, median: 0 });
            if instructions > entry.instructions {
                *entry = WorstCall { instructions, case: index, call, calls: 0, median: 0 };
            }
        }
    }
    for (key, mut counts) in all {
        counts.sort_unstable();
        let entry = worst.get_mut(&key).expect("every key has a worst call");
        entry.calls = counts.len();
        entry.median = counts[counts.len() / 2];
    }
    worst
}

/// The committed worst-case counts (`bench/step-budget.json`): `"<law> <joints>"` → instructions.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Budget {
    /// What the figures count, for whoever opens the file.
    pub note: String,
    /// Worst instructions per call, by `"<law> <joints>"`.
    pub worst_instructions: BTreeMap<String, u64>,
}

/// How far a count may grow over its committed figure before the check fails: 5 %.
pub const ALLOWED_GROWTH: f64 = 0.05;

/// The key of a law and joint count in [`Budget`].
pub fn budget_key((law, joints): LawAndJoints) -> String {
    format!("{} {joints}", law.as_str())
}

impl Budget {
    /// The budget of `worst`.
    pub fn of(worst: &BTreeMap<LawAndJoints, WorstCall>) -> Self {
        Self {
            note: "the most instructions one start or step call executed, counted by callgrind over the edge and \
                   property-generated inputs of bench/src/step_budget/cases.rs (`cargo run --release -p bench --bin \
                   step_budget -- --write bench/step-budget.json`); tests/tests/step_budget.rs fails when one \
                   grows by more than 5 %"
                .into(),
            worst_instructions: worst.iter().map(|(k, w)| (budget_key(*k), w.instructions)).collect(),
        }
    }

    /// One line per law and joint count of `worst` that grew by more than [`ALLOWED_GROWTH`] over
    /// this budget, or that the budget lacks; empty when every count is within it.
    pub fn exceeded(&self, worst: &BTreeMap<LawAndJoints, WorstCall>) -> Vec<String> {
        let mut lines = Vec::new();
        for (key, call) in worst {
            let name = budget_key(*key);
            match self.worst_instructions.get(&name) {
                None => lines.push(format!("{name}: {} instructions, and no committed figure", call.instructions)),
                Some(&committed) if call.instructions as f64 > committed as f64 * (1.0 + ALLOWED_GROWTH) => {
                    lines.push(format!(
                        "{name}: {} instructions, {:.1} % over the committed {committed} (allowed {:.0} %)",
                        call.instructions,
                        (call.instructions as f64 / committed as f64 - 1.0) * 100.0,
                        ALLOWED_GROWTH * 100.0
                    ));
                }
                Some(_) => {}
            }
        }
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_count_over_its_figure_by_more_than_five_percent_is_reported_and_one_within_is_not() {
        let key = (LawName::Ptppc, 6);
        let at =
            |instructions| BTreeMap::from([(key, WorstCall { instructions, case: 0, call: 1, calls: 9, median: 5 })]);
        let budget = Budget::of(&at(1000));
        assert!(budget.exceeded(&at(1050)).is_empty());
        assert!(budget.exceeded(&at(900)).is_empty());
        assert_eq!(
            budget.exceeded(&at(1051)),
            ["ptppc 6: 1051 instructions, 5.1 % over the committed 1000 (allowed 5 %)"]
        );
        let other = BTreeMap::from([((LawName::TraditionalPpc, 8), at(1).remove(&key).unwrap())]);
        assert_eq!(budget.exceeded(&other), ["traditional_ppc 8: 1 instructions, and no committed figure"]);
    }
}
