//! Fuzzing the scenario parser: no input, however broken, makes it panic.
//!
//! Two sources of input: arbitrary strings, and the files of `scenarios/` mutated (a span
//! deleted, a token inserted, a number replaced by an extreme value), which get much deeper into
//! the checks than random text does. A mutated file that still parses is also planned, on a small
//! lattice under an expansion limit, so that the values the checks let through cannot make the
//! planner panic either. docs/results/performance.md records a long run: set `PROPTEST_CASES` to make this one
//! longer (`PROPTEST_CASES=100000 cargo test --release --test scenario_fuzz`).

#![cfg(feature = "scenario")]

use covplan::scenario::{Problem, ScenarioError};
use proptest::prelude::*;

/// The scenario files, read once.
fn seeds() -> Vec<String> {
    covplan::scenario::files_in(std::path::Path::new("scenarios"))
        .expect("the scenarios folder")
        .iter()
        .map(|path| std::fs::read_to_string(path).expect("a readable scenario"))
        .collect()
}

/// Values that test the edges of every range.
const TOKENS: &[&str] = &[
    "0",
    "-0.0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "4294967296",
    "9223372036854775807",
    "-9223372036854775808",
    "360",
    "361",
    "\"inf\"",
    "\"\"",
    "[]",
    "[[]]",
    "[1, 2]",
    "[[1, 2], [3]]",
    "{}",
    "true",
    "\"lra\"",
    "\"x\"",
    "=",
    "[",
    "]",
    "\n",
    "[[obstacles]]",
    "[planner]",
    "polygon = { vertices = [[0, 0], [0, 0], [0, 0]] }",
    "é",
    "\u{0}",
];

/// One edit of a text.
#[derive(Clone, Debug)]
enum Edit {
    /// Remove the bytes `[at, at + len)` (clamped to character boundaries).
    Delete { at: usize, len: usize },
    /// Insert a token at `at`.
    Insert { at: usize, token: usize },
    /// Replace the `nth` number of the text by a token.
    Replace { nth: usize, token: usize },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0..40_usize).prop_map(|(at, len)| Edit::Delete { at, len }),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(at, token)| Edit::Insert { at, token }),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(nth, token)| Edit::Replace { nth, token }),
    ]
}

/// The largest character boundary of `text` at or below `at`.
fn boundary(text: &str, at: usize) -> usize {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

fn apply(text: &mut String, edit: &Edit) {
    match *edit {
        Edit::Delete { at, len } => {
            let start = boundary(text, at % (text.len() + 1));
            let end = boundary(text, start + len);
            text.replace_range(start..end, "");
        }
        Edit::Insert { at, token } => {
            let at = boundary(text, at % (text.len() + 1));
            text.insert_str(at, TOKENS[token]);
        }
        Edit::Replace { nth, token } => {
            let numbers: Vec<(usize, usize)> = number_spans(text);
            if !numbers.is_empty() {
                let (start, end) = numbers[nth % numbers.len()];
                text.replace_range(start..end, TOKENS[token]);
            }
        }
    }
}

/// The byte spans of the numbers in `text` (digits, with a sign, point or exponent).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_digit() {
            let start = if i > 0 && bytes[i - 1] == b'-' {
                i - 1
            } else {
                i
            };
            let mut end = i;
            while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'.') {
                end += 1;
            }
            spans.push((start, end));
            i = end;
        } else {
            i += 1;
        }
    }
    spans
}

/// Parses `text`; if it is a scenario, plans it when its lattice is small. Panics only if the
/// code under test does.
fn exercise(text: &str) {
    let Ok(mut problem) = Problem::from_toml(text, "fuzz.toml") else {
        return;
    };
    let (resolution, headings, x, y) = problem.lattice_spec();
    let cells = ((x[1] - x[0]) / resolution + 1.0)
        * ((y[1] - y[0]) / resolution + 1.0)
        * f64::from(headings);
    if cells <= 20_000.0 {
        problem.planning.limits.max_expansions = Some(200);
        let _ = problem.solve(true);
    }
}

proptest! {
    /// Arbitrary text is an error, never a panic.
    #[test]
    fn arbitrary_text_does_not_panic(text in "\\PC{0,400}") {
        exercise(&text);
    }

    /// Scenario files with up to eight random edits are errors or scenarios, never panics.
    #[test]
    fn mutated_scenarios_do_not_panic(seed in any::<usize>(), edits in prop::collection::vec(edit(), 1..8)) {
        let seeds = seeds();
        let mut text = seeds[seed % seeds.len()].clone();
        for edit in &edits {
            apply(&mut text, edit);
        }
        exercise(&text);
    }
}

/// The mutation fuzzer reaches the value checks, not only the TOML parser: replacing a number
/// by an extreme value is usually caught as out of range.
#[test]
fn mutations_reach_the_range_checks() {
    let text = std::fs::read_to_string("scenarios/three-link.toml").expect("a scenario");
    let mut out_of_range = 0;
    for nth in 0..number_spans(&text).len() {
        let mut mutated = text.clone();
        apply(&mut mutated, &Edit::Replace { nth, token: 2 }); // "-1"
        if let Err(ScenarioError::OutOfRange { .. }) = Problem::from_toml(&mutated, "t.toml") {
            out_of_range += 1;
        }
    }
    assert!(out_of_range >= 5, "only {out_of_range} range errors");
}
