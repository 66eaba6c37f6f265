//! Counts, sizes and file lengths beyond what a problem file may hold: each is refused
//! while reading, naming the file, line:column and key, and promptly.

mod common;

use common::{EXAMPLE_PROBLEM as EXAMPLE, sparse_file, within};
use flexfit_reference::problem::{
    MAX_COORDINATE, MAX_ELEMENTS, MAX_FILE_BYTES, MAX_ITERATIONS, MAX_LOAD_STEPS,
    MAX_TABLE_ENTRIES, Problem,
};
use std::time::Duration;

/// The message for `text`, which must fail to parse, within a generous time bound.
fn parse_error(text: &str) -> String {
    let e = within(Duration::from_secs(10), || {
        Problem::from_str(text, "p.toml")
    })
    .expect_err("the file must be refused");
    let message = e.to_string();
    assert!(!message.contains('\n'), "not one line: {message}");
    message
}

/// `text` is refused with a message that holds every one of `needles`.
fn assert_refused(text: &str, needles: &[&str]) -> String {
    let message = parse_error(text);
    for needle in needles {
        assert!(message.contains(needle), "'{message}' lacks '{needle}'");
    }
    message
}

#[test]
fn a_billion_elements_is_refused_at_the_key_instead_of_running_without_end() {
    let text = EXAMPLE.replace(
        "z = [0.0, 0.0, 1.0]",
        "z = [0.0, 0.0, 1.0]\nelements = 1000000000",
    );
    assert_refused(
        &text,
        &[
            "p.toml:19:12",
            "member[0].elements",
            "1..=512",
            "MAX_ELEMENTS",
            "1000000000",
        ],
    );
    assert_eq!(MAX_ELEMENTS, 512);
    let text = EXAMPLE.replace("z = [0.0, 0.0, 1.0]", "z = [0.0, 0.0, 1.0]\nelements = 512");
    Problem::from_str(&text, "p.toml").unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn solver_counts_beyond_their_bounds_name_the_key() {
    for (key, bound, name) in [
        ("steps", MAX_LOAD_STEPS, "MAX_LOAD_STEPS"),
        ("max_iterations", MAX_ITERATIONS, "MAX_ITERATIONS"),
    ] {
        let text = format!("{EXAMPLE}\n[solver]\n{key} = {}\n", bound + 1);
        assert_refused(&text, &[&format!("solver.{key}"), name]);
    }
}

#[test]
fn coordinates_too_large_for_the_node_tolerance_are_refused_not_called_zero_length() {
    let text = EXAMPLE
        .replace("from = [0.0, 0.0, 0.0]", "from = [1.0e300, 0.0, 0.0]")
        .replace("to = [0.02, 0.0, 0.0]", "to = [1.0e300, 0.0, 0.0]");
    let message = assert_refused(
        &text,
        &["p.toml:15:8", "member[0].from", "MAX_COORDINATE", "1e300"],
    );
    assert!(!message.contains("zero length"), "{message}");
    let text = EXAMPLE.replace(
        "width = 0.005",
        &format!("width = {:e}", 2.0 * MAX_COORDINATE),
    );
    assert_refused(&text, &["section[0].width", "MAX_COORDINATE"]);
}

#[test]
fn a_table_with_too_many_entries_is_refused() {
    let load = "\n[[load]]\nat = [0.02, 0.0, 0.0]\nforce = [0.0, 0.0, -1e-6]\n";
    let text = format!("{EXAMPLE}{}", load.repeat(MAX_TABLE_ENTRIES));
    assert_refused(&text, &["load[10000]", "MAX_TABLE_ENTRIES"]);
}

#[test]
fn an_endless_or_huge_file_is_refused_after_the_limit() {
    within(Duration::from_secs(30), || {
        let message = Problem::from_path(std::path::Path::new("/dev/zero"))
            .unwrap_err()
            .to_string();
        assert!(message.starts_with("/dev/zero: "), "{message}");
        assert!(message.contains(&MAX_FILE_BYTES.to_string()), "{message}");
        let tmp = tempfile::tempdir().unwrap();
        let big = sparse_file(tmp.path(), "big.toml", 10_000_000_000);
        let message = Problem::from_path(&big).unwrap_err().to_string();
        assert!(
            message.contains("big.toml") && message.contains("MAX_FILE_BYTES"),
            "{message}"
        );
    });
}
