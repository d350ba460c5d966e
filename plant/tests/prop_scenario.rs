//! Property: the plant's scenario readers, [`PlantConfig::from_toml_str`] (`[plant]`) and
//! [`RunConfig::from_toml_str`] (`[run]`), never panic, and every refusal says where the problem
//! is.
//!
//! The same inputs as the controller's `controller/tests/prop_scenario.rs` (both use the mutation
//! model of the dev-only crate `scenario-mutations`):
//!
//! * arbitrary strings and random documents of the scenario's tables and keys: `Ok`, or an error
//!   whose message is not empty and names a key, a table or a line and column;
//! * one structured mutation of `scenarios/s1.toml` (a value replaced by a random number, string,
//!   array, boolean, date or inline table; a line deleted; a key or a table header inserted): an
//!   error must name the mutated key or its table (for a deleted header, the table or one of its
//!   keys; for an inserted header, any part of its path or a key it captured). A value replaced in
//!   a table the reader does not read, or a comment deleted, must leave it `Ok` (unless the TOML
//!   itself broke);
//! * several mutations at once: never a panic, never an empty message.
//!
//! `PROPTEST_CASES` overrides the case count.

use plant::config::PlantConfig;
use plant::run_config::RunConfig;
use proptest::prelude::*;
use scenario_mutations::{Mutation, apply, mutation, names_a_place, random_document};

const S1: &str = include_str!("../../scenarios/s1.toml");

// ---------------------------------------------------------------------------------------------
// The plant's readers.
// ---------------------------------------------------------------------------------------------

/// The two readers: which tables each reads, and what it answered (a refusal's message).
#[derive(Debug, Clone, Copy)]
enum Reader {
    Plant,
    Run,
}

const READERS: [Reader; 2] = [Reader::Plant, Reader::Run];

impl Reader {
    fn reads(self, table: &str) -> bool {
        match self {
            Reader::Plant => table == "plant",
            Reader::Run => table == "run",
        }
    }

    /// Runs the reader and checks that a refusal has a message.
    fn read(self, text: &str) -> Result<Result<(), String>, TestCaseError> {
        let message = match self {
            Reader::Plant => PlantConfig::from_toml_str(text).err().map(|e| e.to_string()),
            Reader::Run => RunConfig::from_toml_str(text).err().map(|e| e.to_string()),
        };
        match message {
            None => Ok(Ok(())),
            Some(message) => {
                prop_assert!(!message.trim().is_empty(), "{:?}: an empty message", self);
                Ok(Err(message))
            }
        }
    }
}

fn every_error_names_a_place(text: &str) -> Result<(), TestCaseError> {
    for reader in READERS {
        if let Err(message) = reader.read(text)? {
            prop_assert!(
                names_a_place(&message),
                "{:?}: the error names no key, table or line: {:?}\n--- input ---\n{}",
                reader,
                message,
                text
            );
        }
    }
    Ok(())
}

#[test]
fn s1_itself_is_accepted_by_both_readers() {
    PlantConfig::from_toml_str(S1).expect("S1's [plant] is valid");
    RunConfig::from_toml_str(S1).expect("S1's [run] is valid");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics_and_every_error_names_a_place(text in prop_oneof!["\\PC{0,200}", "(.|\n){0,200}", "[\\[\\]a-z_.=\"' 0-9\n#{},-]{0,300}"]) {
        every_error_names_a_place(&text)?;
    }

    #[test]
    fn random_documents_never_panic_and_every_error_names_a_place(text in random_document()) {
        every_error_names_a_place(&text)?;
    }

    #[test]
    fn one_mutation_of_s1_is_refused_naming_its_key_or_table_or_accepted(m in mutation()) {
        let applied = apply(S1, &m);
        let still_toml = toml::from_str::<toml::Table>(&applied.text).is_ok();
        for reader in READERS {
            let result = reader.read(&applied.text)?;
            if let Err(message) = &result {
                prop_assert!(
                    applied.subjects.is_empty() || applied.subjects.iter().any(|s| message.contains(s.as_str())),
                    "{:?}: the error names none of {:?}: {:?}\n--- mutation {:?} ---\n{}",
                    reader, applied.subjects, message, m, applied.text
                );
            }
            // Edits of comments, or of values in tables this reader does not read, change nothing
            // (unless the edit broke the TOML itself, which every reader must refuse).
            let unread_value = matches!(m, Mutation::Replace { .. })
                && applied.touched.as_ref().is_some_and(|t| t.iter().all(|t| !reader.reads(t)));
            let comment = applied.touched.as_ref().is_some_and(Vec::is_empty);
            if (unread_value && still_toml) || comment {
                prop_assert_eq!(&result, &Ok(()), "{:?}: mutation {:?} of a table not read here\n{}", reader, m, applied.text);
            }
        }
    }

    #[test]
    fn several_mutations_of_s1_never_panic(ms in proptest::collection::vec(mutation(), 1..6)) {
        let mut text = S1.to_owned();
        for m in &ms {
            text = apply(&text, m).text;
        }
        every_error_names_a_place(&text)?;
    }
}
