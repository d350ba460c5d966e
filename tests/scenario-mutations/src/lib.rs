//! The mutation model of the scenario-file property tests and fuzz targets: random TOML values,
//! keys and tables drawn from the scenario's own, one structured edit of a scenario file
//! ([`Mutation`], [`apply`]) with the names a refusal must mention, random documents, and the
//! rule a refusal's message must meet ([`names_a_place`]).
//!
//! Dev-only: the controller's and the plant's `tests/prop_scenario.rs` and `tests/fuzz/` use it,
//! so every reader of a scenario file is tried with the same inputs.

use proptest::prelude::*;

/// Names a message may cite that are neither keys nor tables: a key not in [`KNOWN_KEYS`]
/// (`deadline_us`) and the values of the choice keys (`law`, `kind`).
pub const OTHER_NAMES: [&str; 4] = ["deadline_us", "ptppc", "set_point", "sinusoid"];

/// Every table a scenario file may have, for inserted tables and for random
/// documents.
pub const KNOWN_TABLES: [&str; 9] = [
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
/// Every key a scenario file may have, for inserted keys and random documents.
pub const KNOWN_KEYS: [&str; 38] = [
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
pub enum Line {
    /// `[table]`.
    Header(String),
    /// `key = value` inside `table` (empty: the top level).
    KeyValue {
        /// The table it is in.
        table: String,
        /// Its key.
        key: String,
    },
    /// A comment or a blank line.
    Other {
        /// The table it is in.
        table: String,
    },
}

/// Every line of `text`, classified, with the table it is in.
pub fn classify(text: &str) -> Vec<Line> {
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
pub fn table_names(table: &str) -> Vec<String> {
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
pub fn section_keys(lines: &[Line], header: usize) -> Vec<String> {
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
pub fn toml_value() -> impl Strategy<Value = String> {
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
pub fn key_name() -> impl Strategy<Value = String> {
    prop_oneof![
        2 => proptest::sample::select(&KNOWN_KEYS[..]).prop_map(str::to_owned),
        2 => "[a-z][a-z0-9_]{1,10}",
        1 => "[A-Za-z0-9_-]{1,6}",
    ]
}

/// A table name: a known one (a duplicate), one below a known one, or a random one.
pub fn table_name() -> impl Strategy<Value = String> {
    prop_oneof![
        2 => proptest::sample::select(&KNOWN_TABLES[..]).prop_map(str::to_owned),
        1 => (proptest::sample::select(&KNOWN_TABLES[..]), "[a-z][a-z0-9_]{0,8}").prop_map(|(t, s)| format!("{t}.{s}")),
        2 => "[a-z][a-z0-9_]{0,8}",
    ]
}

/// One edit of the scenario file. Line indices are taken modulo the file's length.
#[derive(Debug, Clone)]
pub enum Mutation {
    /// The value of a `key = value` line replaced.
    Replace {
        /// Which line (the nearest `key = value` line at or after it).
        line: prop::sample::Index,
        /// The new value, as TOML text.
        value: String,
    },
    /// A line deleted.
    Delete {
        /// Which line.
        line: prop::sample::Index,
    },
    /// `key = value` inserted after a line.
    InsertKey {
        /// Before which line (the file's length: at the end).
        after: prop::sample::Index,
        /// The key.
        key: String,
        /// Its value, as TOML text.
        value: String,
    },
    /// `[table]` inserted after a line.
    InsertTable {
        /// Before which line.
        after: prop::sample::Index,
        /// The table's dotted name.
        table: String,
    },
}

/// One random [`Mutation`].
pub fn mutation() -> impl Strategy<Value = Mutation> {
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
pub struct Applied {
    /// The mutated text.
    pub text: String,
    /// Names an error must mention one of (empty: no expectation beyond a non-empty message).
    pub subjects: Vec<String>,
    /// The tables whose content changed (empty string: the top level). `None`: unknown, as after
    /// inserting or deleting a header, which moves keys between tables.
    pub touched: Option<Vec<String>>,
}

/// Applies `m` to `text`.
pub fn apply(text: &str, m: &Mutation) -> Applied {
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
pub fn names_a_place(message: &str) -> bool {
    message.contains('`')
        || (message.contains("line ") && message.contains("column"))
        || message
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .any(|word| KNOWN_KEYS.contains(&word) || KNOWN_TABLES.contains(&word) || OTHER_NAMES.contains(&word))
}

/// A random document of the scenario's own tables and keys (and a few others), one table a line
/// group, random values.
pub fn random_document() -> impl Strategy<Value = String> {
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
