//! Property: offline replay never panics on any input, and never writes a non-finite torque.
//!
//! Arbitrary bytes, arbitrary bytes behind a valid header, and structured mutations of a valid
//! log (cells replaced by hostile numbers or text, cells and rows deleted, inserted, duplicated or
//! swapped, raw lines inserted, the file truncated, CRLF line ends, a mangled header) go through
//! [`controller::replay::replay`] with the S1 (PTPPC) and S5 (traditional PPC) laws. Each case
//! checks that:
//!
//! * the replay returns `Ok` or an error whose message is not empty (a panic fails the case);
//! * every row it wrote (also before an error) is `t,tau1..tau6,status` with six finite torques
//!   within the scenario's torque limit and a decimal status word, and a row with the safe output's
//!   status bits has zero torque;
//! * on `Ok`, the rows written are exactly `summary.samples`, and `summary.rejected` counts the rows
//!   with a rejection bit;
//! * an unmutated log replays with no rejection.
//!
//! Needs the `scenario` feature (a `[[test]]` entry in `controller/Cargo.toml`).

use controller::replay::{OUTPUT_HEADER, ReplayError, replay};
use controller::{ControlLaw, ControllerScenario};
use ipc_types::status;
use proptest::prelude::*;

const S1: &str = include_str!("../../scenarios/s1.toml");
const S5: &str = include_str!("../../scenarios/s5.toml");
const HEADER: &str = "t,q1,q2,q3,q4,q5,q6";

/// Both scenarios' torque limit, N m.
const TORQUE_LIMIT_NM: f64 = 100.0;

fn law(scenario: &str) -> Box<dyn ControlLaw> {
    ControllerScenario::from_toml_str(scenario).expect("scenario is valid").build().expect("law builds")
}

/// What the output held: rows written and how many had a rejection bit.
struct OutputCheck {
    rows: u64,
    rejected: u64,
}

/// Checks every row `replay` wrote.
fn check_output(output: &[u8]) -> Result<OutputCheck, TestCaseError> {
    let text = std::str::from_utf8(output);
    prop_assert!(text.is_ok(), "the output is not UTF-8");
    let text = text.unwrap();
    let mut lines = text.lines();
    let mut check = OutputCheck { rows: 0, rejected: 0 };
    match lines.next() {
        None => return Ok(check),
        Some(header) => prop_assert_eq!(header, OUTPUT_HEADER.join(",")),
    }
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        prop_assert_eq!(cells.len(), 8, "output row {:?}", line);
        let t = cells[0].parse::<f64>();
        prop_assert!(t.is_ok(), "output t {:?} is not a number", cells[0]);
        let mut tau = [0.0; 6];
        for i in 0..6 {
            let v = cells[i + 1].parse::<f64>();
            prop_assert!(v.is_ok(), "output tau{} {:?} is not a number", i + 1, cells[i + 1]);
            tau[i] = v.unwrap();
            prop_assert!(tau[i].is_finite(), "output row {:?}: tau{} is not finite", line, i + 1);
            prop_assert!(tau[i].abs() <= TORQUE_LIMIT_NM, "output row {:?}: |tau{}| over the limit", line, i + 1);
        }
        let bits = cells[7].parse::<u32>();
        prop_assert!(bits.is_ok(), "output status {:?} is not a decimal u32", cells[7]);
        let bits = bits.unwrap();
        if bits & status::REJECTED_MASK != 0 {
            check.rejected += 1;
            prop_assert_eq!(tau, [0.0; 6], "a rejected row ({:#x}) must carry the safe output", bits);
        }
        check.rows += 1;
    }
    Ok(check)
}

/// Replays `input` with `scenario`'s law and checks the outcome; returns the samples replayed,
/// `None` if the replay stopped with an error.
fn replay_and_check(scenario: &str, input: &[u8]) -> Result<Option<u64>, TestCaseError> {
    let mut law = law(scenario);
    let mut output = Vec::new();
    let result = replay(law.as_mut(), input, &mut output);
    let check = check_output(&output)?;
    match &result {
        Ok(summary) => {
            prop_assert_eq!(summary.samples, check.rows, "rows written");
            prop_assert_eq!(summary.rejected, check.rejected, "rejected rows");
        }
        Err(e) => {
            prop_assert!(!e.to_string().trim().is_empty(), "an error without a message: {:?}", e);
            if let ReplayError::Row { line, .. } = e {
                let input_lines = input.iter().filter(|&&b| b == b'\n').count() as u64 + 1;
                prop_assert!(*line >= 1 && *line <= input_lines + 1, "line {} of {} lines", line, input_lines);
            }
        }
    }
    Ok(result.ok().map(|s| s.samples))
}

/// A smooth approach to the S1 set-point, one row per millisecond: the cells of `rows` rows.
fn valid_rows(rows: usize, start_s: f64) -> Vec<Vec<String>> {
    let target = [30.0f64, 30.0, 30.0, 10.0, 30.0, 15.0].map(f64::to_radians);
    (0..rows)
        .map(|k| {
            let t = start_s + k as f64 * 1e-3;
            let s = 1.0 - (-(k as f64) * 1e-3 / 2.0).exp();
            std::iter::once(t.to_string()).chain(target.iter().map(|qr| (qr * s).to_string())).collect()
        })
        .collect()
}

/// A cell an attacker might write.
fn hostile_cell() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("NaN".to_owned()),
        Just("nan".to_owned()),
        Just("inf".to_owned()),
        Just("-inf".to_owned()),
        Just("infinity".to_owned()),
        Just("1e999".to_owned()),
        Just("-1e999".to_owned()),
        Just("1e-400".to_owned()),
        Just("4.9e-324".to_owned()),
        Just("-0".to_owned()),
        Just("0x10".to_owned()),
        Just("".to_owned()),
        Just("   ".to_owned()),
        Just("\"0.5\"".to_owned()),
        Just("\"0,5\"".to_owned()),
        Just("\"".to_owned()),
        Just("1_000".to_owned()),
        Just("+1.5".to_owned()),
        Just(".5".to_owned()),
        Just("5.".to_owned()),
        Just("1e308".to_owned()),
        Just("-1.7976931348623157e308".to_owned()),
        any::<f64>().prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| format!("{v:e}")),
        any::<i64>().prop_map(|v| v.to_string()),
        "[ -~]{0,12}",
        "\\PC{0,6}",
    ]
}

/// One edit of a log (its rows of cells; row 0 is the header).
#[derive(Debug, Clone)]
enum Edit {
    ReplaceCell(usize, usize, String),
    DeleteCell(usize, usize),
    InsertCell(usize, usize, String),
    DeleteRow(usize),
    DuplicateRow(usize),
    SwapRows(usize, usize),
    InsertRawLine(usize, String),
    RenameHeader(usize, String),
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = any::<prop::sample::Index>();
    prop_oneof![
        6 => (at.clone(), 0usize..7, hostile_cell()).prop_map(|(r, c, v)| Edit::ReplaceCell(r.index(usize::MAX), c, v)),
        1 => (at.clone(), 0usize..7).prop_map(|(r, c)| Edit::DeleteCell(r.index(usize::MAX), c)),
        1 => (at.clone(), 0usize..8, hostile_cell()).prop_map(|(r, c, v)| Edit::InsertCell(r.index(usize::MAX), c, v)),
        1 => at.clone().prop_map(|r| Edit::DeleteRow(r.index(usize::MAX))),
        1 => at.clone().prop_map(|r| Edit::DuplicateRow(r.index(usize::MAX))),
        1 => (at.clone(), at.clone()).prop_map(|(a, b)| Edit::SwapRows(a.index(usize::MAX), b.index(usize::MAX))),
        1 => (at, "\\PC{0,40}").prop_map(|(r, s)| Edit::InsertRawLine(r.index(usize::MAX), s)),
        1 => (0usize..7, prop_oneof![Just("T".to_owned()), Just(" q1 ".to_owned()), Just("q7".to_owned()), Just("".to_owned()), "[a-z0-9]{0,3}"])
            .prop_map(|(c, v)| Edit::RenameHeader(c, v)),
    ]
}

/// Applies `edits` to a header plus `rows`; raw lines are kept as one-cell rows.
fn apply(rows: Vec<Vec<String>>, edits: &[Edit]) -> Vec<Vec<String>> {
    let mut all: Vec<Vec<String>> =
        std::iter::once(HEADER.split(',').map(str::to_owned).collect()).chain(rows).collect();
    for e in edits {
        // Indices are taken modulo the current size, so every edit applies somewhere.
        let n = all.len();
        match e.clone() {
            Edit::ReplaceCell(r, c, v) if n > 1 => {
                let row = &mut all[1 + r % (n - 1)];
                if !row.is_empty() {
                    let i = c % row.len();
                    row[i] = v;
                }
            }
            Edit::DeleteCell(r, c) if n > 1 => {
                let row = &mut all[1 + r % (n - 1)];
                if !row.is_empty() {
                    row.remove(c % row.len());
                }
            }
            Edit::InsertCell(r, c, v) if n > 1 => {
                let row = &mut all[1 + r % (n - 1)];
                let i = c.min(row.len());
                row.insert(i, v);
            }
            Edit::DeleteRow(r) if n > 1 => {
                all.remove(1 + r % (n - 1));
            }
            Edit::DuplicateRow(r) if n > 1 => {
                let i = 1 + r % (n - 1);
                let row = all[i].clone();
                all.insert(i, row);
            }
            Edit::SwapRows(a, b) if n > 2 => all.swap(1 + a % (n - 1), 1 + b % (n - 1)),
            Edit::InsertRawLine(r, s) => all.insert(r % (n + 1), vec![s]),
            Edit::RenameHeader(c, v) if !all[0].is_empty() => {
                let i = c % all[0].len();
                all[0][i] = v;
            }
            _ => {}
        }
    }
    all
}

fn to_text(rows: &[Vec<String>], line_end: &str) -> String {
    rows.iter().map(|r| r.join(",")).collect::<Vec<_>>().join(line_end) + line_end
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..1024)) {
        replay_and_check(S1, &bytes)?;
    }

    #[test]
    fn arbitrary_bytes_behind_a_valid_header_never_panic(
        body in prop_oneof![
            proptest::collection::vec(any::<u8>(), 0..1024),
            "([-+0-9.eEinfaN, \"\\r\\n]{0,40}\n){0,20}".prop_map(String::into_bytes),
        ],
        s5 in any::<bool>(),
    ) {
        let mut input = format!("{HEADER}\n").into_bytes();
        input.extend_from_slice(&body);
        replay_and_check(if s5 { S5 } else { S1 }, &input)?;
    }

    #[test]
    fn mutated_logs_never_panic_nor_write_a_non_finite_torque(
        rows in 1usize..40,
        start_s in prop_oneof![Just(0.0), -1e3..1e3f64],
        edits in proptest::collection::vec(edit(), 0..6),
        crlf in any::<bool>(),
        truncate in proptest::option::of(any::<prop::sample::Index>()),
        s5 in any::<bool>(),
    ) {
        let valid = valid_rows(rows, start_s);
        let mut text = to_text(&apply(valid, &edits), if crlf { "\r\n" } else { "\n" }).into_bytes();
        if let Some(at) = truncate {
            text.truncate(at.index(text.len() + 1));
        }
        let result = replay_and_check(if s5 { S5 } else { S1 }, &text)?;
        if edits.is_empty() && truncate.is_none() {
            prop_assert_eq!(result, Some(rows as u64), "an unmutated log replays every row");
        }
    }

    #[test]
    fn an_unmutated_log_replays_every_row_without_rejection(rows in 1usize..60, start_s in -1e3..1e3f64, s5 in any::<bool>()) {
        let text = to_text(&apply(valid_rows(rows, start_s), &[]), "\n");
        let mut law = law(if s5 { S5 } else { S1 });
        let mut output = Vec::new();
        let summary = replay(law.as_mut(), text.as_bytes(), &mut output);
        prop_assert!(summary.is_ok(), "{:?}", summary);
        let summary = summary.unwrap();
        prop_assert_eq!(summary.samples, rows as u64);
        prop_assert_eq!(summary.rejected, 0);
        prop_assert_eq!(check_output(&output)?.rows, rows as u64);
    }
}
