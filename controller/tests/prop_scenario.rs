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
//! The plant's readers get the same mutations in `plant/tests/prop_scenario.rs`: both use the
//! mutation model of the dev-only crate `scenario-mutations`. Needs the `scenario`
//! feature (a `[[test]]` entry in `controller/Cargo.toml`). `PROPTEST_CASES` overrides the case count.

use controller::ControllerScenario;
use proptest::prelude::*;
use scenario_mutations::{Mutation, apply, mutation, names_a_place, random_document};

const S1: &str = include_str!("../../scenarios/s1.toml");

/// Tables this reader reads; mutations elsewhere must not change its answer.
fn read_here(table: &str) -> bool {
    table == "controller" || table.starts_with("controller.") || table == "reference"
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
