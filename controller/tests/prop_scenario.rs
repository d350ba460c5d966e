//! Property: reading a scenario's `[controller]` and `[reference]` tables never panics, and every
//! refusal says where the problem is.
//!
//! Input to [`ControllerScenario::from_toml_str`]:
//!
//! * arbitrary strings, and random documents built from the scenario's own tables and keys with
//!   random values: the result is `Ok` or an error whose message is not empty and names a key, a
//!   table or a line and column;
//! * one structured mutation of `scenarios/s1.toml` (a value replaced by a random number, string,
//!   array, boolean, date or inline table; a line deleted; a random or known key inserted; a random
//!   or known table header inserted): an error must name the mutated key or its table (for a
//!   deleted table header, the table or one of its keys; for an inserted header, that table or one
//!   of the keys it captured). Mutations of the tables the controller does not read (`[plant]`,
//!   `[run]`) and of comments must leave it `Ok`, unless they break the TOML itself;
//! * several mutations at once: never a panic, and never an empty message.
//!
//! The plant's readers get the same mutations in `plant/tests/prop_scenario.rs` (the two files
//! share the mutation model by copy: neither crate depends on the other). Needs the `scenario`
//! feature (a `[[test]]` entry in `controller/Cargo.toml`). `PROPTEST_CASES` overrides the case count.

use controller::ControllerScenario;
use proptest::prelude::*;

const S1: &str = include_str!("../../scenarios/s1.toml");

/// Tables this reader reads; mutations elsewhere must not change its answer.
fn read_here(table: &str) -> bool {
    table == "controller" || table.starts_with("controller.") || table == "reference"
}

// ---------------------------------------------------------------------------------------------
// The mutation model (the same in plant/tests/prop_scenario.rs).
// ---------------------------------------------------------------------------------------------

/// Every table and key a scenario file may have, for inserted keys and tables and for random
/// documents.
const KNOWN_TABLES: [&str; 9] = [
    "controller",
    "controller.funnel_q",
    "controller.funnel_x",
    "controller.td",
    "controller.traditional_ppc",
    "reference",
    "plant",
    "run",
    "controller.funnel_q.initial",
];
const KNOWN_KEYS: [&str; 38] = [
    "law",
    "delta",
    "gamma",
    "xi",
    "k",
    "settling_time_s",
    "torque_limit_nm",
    "funnel_q",
    "funnel_x",
    "td",
    "traditional_ppc",
    "initial",
    "steady",
    "p0",
    "p1",
    "p2",
    "s1",
    "s2",
    "substeps",
    "decay_rate_per_s",
    "kind",
    "q_rad",
    "q_deg",
    "amplitude_rad",
    "angular_frequency_rad_s",
    "phase_rad",
    "offset_rad",
    "model",
    "base_attitude_pd",
    "base_kp_nm_per_rad",
    "base_kd_nms_per_rad",
    "disturbance",
    "disturbance_amplitude_nm",
    "disturbance_frequency_hz",
    "gravity_mps2",
    "initial_q_rad",
    "duration_s",
    "period_s",
];

/// One line of the scenario file: where it is and what it is.
#[derive(Debug, Clone)]
enum Line {
    /// `[table]`.
    Header(String),
    /// `key = value` inside `table` (empty: the top level).
    KeyValue { table: String, key: String },
    /// A comment or a blank line.
    Other { table: String },
}

fn classify(text: &str) -> Vec<Line> {
    let mut table = String::new();
    text.lines()
        .map(|l| {
            let t = l.trim();
            if t.starts_with('[') {
                table = t.trim_start_matches('[').split(']').next().unwrap_or("").trim().to_owned();
                Line::Header(table.clone())
            } else if !t.starts_with('#') && t.contains('=') {
                Line::KeyValue { table: table.clone(), key: t.split('=').next().unwrap().trim().to_owned() }
            } else {
                Line::Other { table: table.clone() }
            }
        })
        .collect()
}

/// The names by which a message may point at `table`: its dotted path and its last part.
fn table_names(table: &str) -> Vec<String> {
    if table.is_empty() {
        return Vec::new();
    }
    let mut names = vec![table.to_owned()];
    if let Some(last) = table.rsplit('.').next() {
        names.push(last.to_owned());
    }
    names
}

/// The keys of `table`'s section starting after line `header`.
fn section_keys(lines: &[Line], header: usize) -> Vec<String> {
    lines[header + 1..]
        .iter()
        .take_while(|l| !matches!(l, Line::Header(_)))
        .filter_map(|l| match l {
            Line::KeyValue { key, .. } => Some(key.clone()),
            _ => None,
        })
        .collect()
}

/// A TOML value, rendered as TOML text.
fn toml_value() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        any::<i64>().prop_map(|v| v.to_string()),
        (-1000i64..1000).prop_map(|v| v.to_string()),
        any::<f64>().prop_filter_map("finite", |v| v.is_finite().then(|| format!("{v:?}"))),
        (-10.0..10.0f64).prop_map(|v| format!("{v:?}")),
        prop_oneof![
            Just("nan"),
            Just("+nan"),
            Just("-nan"),
            Just("inf"),
            Just("+inf"),
            Just("-inf"),
            Just("0"),
            Just("-0.0"),
            Just("1e-320"),
            Just("1e308"),
            Just("1e309"),
            Just("99999999999999999999"),
            Just("0x7fffffff"),
            Just("0o17"),
            Just("0b101"),
            Just("1_000.5"),
            Just("true"),
            Just("false"),
            Just("1979-05-27T07:32:00Z"),
            Just("07:32:00"),
        ]
        .prop_map(str::to_owned),
        "\\PC{0,16}".prop_map(|s| basic_string(&s)),
        "[^'\\n\\r\\x7f\\x00-\\x08\\x0a-\\x1f]{0,12}".prop_map(|s| format!("'{s}'")),
        prop_oneof![Just("\"ptppc\""), Just("\"traditional_ppc\""), Just("\"set_point\""), Just("\"sinusoid\"")]
            .prop_map(str::to_owned),
    ];
    leaf.prop_recursive(2, 16, 8, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..8).prop_map(|v| format!("[{}]", v.join(", "))),
            proptest::collection::vec((key_name(), inner), 0..3).prop_map(|kv| {
                let body: Vec<String> = kv.into_iter().map(|(k, v)| format!("{k} = {v}")).collect();
                format!("{{ {} }}", body.join(", "))
            }),
        ]
    })
}

/// A TOML basic string holding `s`.
fn basic_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || c as u32 == 0x7f => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A key: a known one (to provoke duplicates and misplaced keys) or a random bare key.
fn key_name() -> impl Strategy<Value = String> {
    prop_oneof![
        2 => proptest::sample::select(&KNOWN_KEYS[..]).prop_map(str::to_owned),
        2 => "[a-z][a-z0-9_]{1,10}",
        1 => "[A-Za-z0-9_-]{1,6}",
    ]
}

/// A table name: a known one (a duplicate), one below a known one, or a random one.
fn table_name() -> impl Strategy<Value = String> {
    prop_oneof![
        2 => proptest::sample::select(&KNOWN_TABLES[..]).prop_map(str::to_owned),
        1 => (proptest::sample::select(&KNOWN_TABLES[..]), "[a-z][a-z0-9_]{0,8}").prop_map(|(t, s)| format!("{t}.{s}")),
        2 => "[a-z][a-z0-9_]{0,8}",
    ]
}

/// One edit of the scenario file. Line indices are taken modulo the file's length.
#[derive(Debug, Clone)]
enum Mutation {
    /// The value of a `key = value` line replaced.
    Replace { line: prop::sample::Index, value: String },
    /// A line deleted.
    Delete { line: prop::sample::Index },
    /// `key = value` inserted after a line.
    InsertKey { after: prop::sample::Index, key: String, value: String },
    /// `[table]` inserted after a line.
    InsertTable { after: prop::sample::Index, table: String },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let at = any::<prop::sample::Index>();
    prop_oneof![
        4 => (at.clone(), toml_value()).prop_map(|(line, value)| Mutation::Replace { line, value }),
        2 => at.clone().prop_map(|line| Mutation::Delete { line }),
        2 => (at.clone(), key_name(), toml_value()).prop_map(|(after, key, value)| Mutation::InsertKey { after, key, value }),
        1 => (at, table_name()).prop_map(|(after, table)| Mutation::InsertTable { after, table }),
    ]
}

/// What a mutation changed, for judging the reader's answer.
#[derive(Debug, Default)]
struct Applied {
    text: String,
    /// Names an error must mention one of (empty: no expectation beyond a non-empty message).
    subjects: Vec<String>,
    /// The tables whose content changed (empty string: the top level). `None`: unknown, as after
    /// inserting or deleting a header, which moves keys between tables.
    touched: Option<Vec<String>>,
}

fn apply(text: &str, m: &Mutation) -> Applied {
    let lines = classify(text);
    let mut raw: Vec<String> = text.lines().map(str::to_owned).collect();
    let n = raw.len();
    match m {
        Mutation::Replace { line, value } => {
            // Only `key = value` lines are replaced; pick the nearest one at or after the index.
            let start = line.index(n);
            let Some(i) = (0..n).map(|d| (start + d) % n).find(|&i| matches!(lines[i], Line::KeyValue { .. })) else {
                return Applied { text: text.to_owned(), ..Applied::default() };
            };
            let Line::KeyValue { table, key } = &lines[i] else { unreachable!() };
            raw[i] = format!("{key} = {value}");
            let mut subjects = table_names(table);
            subjects.push(key.clone());
            Applied { text: raw.join("\n"), subjects, touched: Some(vec![table.clone()]) }
        }
        Mutation::Delete { line } => {
            let i = line.index(n);
            raw.remove(i);
            let text = raw.join("\n");
            match &lines[i] {
                Line::KeyValue { table, key } => {
                    let mut subjects = table_names(table);
                    subjects.push(key.clone());
                    Applied { text, subjects, touched: Some(vec![table.clone()]) }
                }
                Line::Header(table) => {
                    let mut subjects = table_names(table);
                    subjects.extend(section_keys(&lines, i));
                    Applied { text, subjects, touched: None }
                }
                Line::Other { .. } => Applied { text, subjects: Vec::new(), touched: Some(Vec::new()) },
            }
        }
        Mutation::InsertKey { after, key, value } => {
            let i = after.index(n + 1); // insert before line i (i == n: at the end)
            let table = if i == 0 {
                String::new()
            } else {
                match &lines[i - 1] {
                    Line::Header(t) => t.clone(),
                    Line::KeyValue { table, .. } | Line::Other { table } => table.clone(),
                }
            };
            raw.insert(i, format!("{key} = {value}"));
            let mut subjects = table_names(&table);
            subjects.push(key.clone());
            Applied { text: raw.join("\n"), subjects, touched: Some(vec![table]) }
        }
        Mutation::InsertTable { after, table } => {
            let i = after.index(n + 1);
            raw.insert(i, format!("[{table}]"));
            // Any part of the new path may collide with an existing key or table.
            let mut subjects = table_names(table);
            subjects.extend(table.split('.').map(str::to_owned));
            // The keys it captured: those after it up to the next header.
            subjects.extend(lines[i..].iter().take_while(|l| !matches!(l, Line::Header(_))).filter_map(|l| match l {
                Line::KeyValue { key, .. } => Some(key.clone()),
                _ => None,
            }));
            Applied { text: raw.join("\n"), subjects, touched: None }
        }
    }
}

/// Whether a message points somewhere: a name in backticks, the TOML parser's line and column, or
/// a known table or key as a whole word (`controller.xi`, `[plant] substeps`, `reference: …`).
fn names_a_place(message: &str) -> bool {
    message.contains('`')
        || (message.contains("line ") && message.contains("column"))
        || message
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .any(|word| KNOWN_KEYS.contains(&word) || KNOWN_TABLES.contains(&word))
}

/// A random document of the scenario's own tables and keys (and a few others), one table a line
/// group, random values.
fn random_document() -> impl Strategy<Value = String> {
    let entry = (key_name(), toml_value());
    let section = (proptest::option::weighted(0.9, table_name()), proptest::collection::vec(entry, 0..8));
    proptest::collection::vec(section, 0..6).prop_map(|sections| {
        let mut text = String::new();
        for (table, entries) in sections {
            if let Some(t) = table {
                text.push_str(&format!("[{t}]\n"));
            }
            for (k, v) in entries {
                text.push_str(&format!("{k} = {v}\n"));
            }
        }
        text
    })
}

// ---------------------------------------------------------------------------------------------
// The controller's reader.
// ---------------------------------------------------------------------------------------------

/// Runs the reader and checks the message of any refusal; returns whether it accepted.
fn read(text: &str) -> Result<Result<(), String>, TestCaseError> {
    match ControllerScenario::from_toml_str(text) {
        Ok(_) => Ok(Ok(())),
        Err(e) => {
            let message = e.to_string();
            prop_assert!(!message.trim().is_empty(), "an empty message for {:?}", e);
            Ok(Err(message))
        }
    }
}

#[test]
fn s1_itself_is_accepted() {
    ControllerScenario::from_toml_str(S1).expect("S1 is valid");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics_and_every_error_names_a_place(text in prop_oneof!["\\PC{0,200}", "(.|\n){0,200}", "[\\[\\]a-z_.=\"' 0-9\n#{},-]{0,300}"]) {
        if let Err(message) = read(&text)? {
            prop_assert!(names_a_place(&message), "the error names no key, table or line: {:?}\n--- input ---\n{}", message, text);
        }
    }

    #[test]
    fn random_documents_never_panic_and_every_error_names_a_place(text in random_document()) {
        if let Err(message) = read(&text)? {
            prop_assert!(names_a_place(&message), "the error names no key, table or line: {:?}\n--- input ---\n{}", message, text);
        }
    }

    #[test]
    fn one_mutation_of_s1_is_refused_naming_its_key_or_table_or_accepted(m in mutation()) {
        let applied = apply(S1, &m);
        let result = read(&applied.text)?;
        if let Err(message) = &result {
            prop_assert!(
                applied.subjects.is_empty() || applied.subjects.iter().any(|s| message.contains(s.as_str())),
                "the error names none of {:?}: {:?}\n--- mutation {:?} ---\n{}",
                applied.subjects, message, m, applied.text
            );
        }
        // Edits of comments, or of values in tables this reader does not read, change nothing.
        let unread_value = matches!(m, Mutation::Replace { .. })
            && applied.touched.as_ref().is_some_and(|t| t.iter().all(|t| !read_here(t)));
        let comment = applied.touched.as_ref().is_some_and(Vec::is_empty);
        // (Unless the edit broke the TOML itself, which every reader must refuse.)
        let still_toml = toml::from_str::<toml::Table>(&applied.text).is_ok();
        if (unread_value && still_toml) || comment {
            prop_assert_eq!(&result, &Ok(()), "mutation {:?} of a table not read here\n{}", m, applied.text);
        }
    }

    #[test]
    fn several_mutations_of_s1_never_panic(ms in proptest::collection::vec(mutation(), 1..6)) {
        let mut text = S1.to_owned();
        for m in &ms {
            text = apply(&text, m).text;
        }
        if let Err(message) = read(&text)? {
            prop_assert!(names_a_place(&message), "the error names no key, table or line: {:?}\n{}", message, text);
        }
    }
}
