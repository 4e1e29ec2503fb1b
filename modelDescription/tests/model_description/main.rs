//! model-description's integration tests, one binary: round trips, XML and rule errors, third-party descriptions, property tests.

mod common;
mod findings;
mod proptest_mutations;
mod proptest_round_trip;
mod round_trip;
mod rule_errors;
mod third_party;
mod xml_errors;
