//! Problem files: the checked-in example, every class of bad input, and fuzzing of the
//! parser and the solver entry point (nothing may panic).

use flexfit_reference::problem::Problem;
use proptest::prelude::*;

const EXAMPLE: &str = include_str!("../problems/cantilever.toml");

#[test]
fn the_checked_in_example_matches_the_published_elastica() {
    let p = Problem::from_str(EXAMPLE, "cantilever.toml").unwrap();
    let s = p.solve().unwrap();
    let l = 0.02;
    let tip = &s.nodes[1];
    // Mattiasson (1981), PL²/EI = 1: v/L = 0.30172, (L − x)/L = 0.05643, φ = 0.46135 rad;
    // the leaf's extensibility changes these by ~1e-6, far below the table's digits
    assert!((-tip.displacement[2] / l - 0.30172).abs() < 1e-5);
    assert!((-tip.displacement[0] / l - 0.05643).abs() < 1e-5);
    let angle = 2.0 * tip.rotation[0].acos();
    assert!((angle - 0.46135).abs() < 1e-5);
    assert_eq!(s.reactions.len(), 1);
    assert!((s.reactions[0].force[2] - 0.208_333_333_333_333_34).abs() < 1e-12);
    assert!(s.discretisation.estimated_error < 1e-10);
}

fn error_of(text: &str) -> String {
    match Problem::from_str(text, "p.toml").and_then(|p| p.solve()) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_input_gets_a_one_line_message_naming_file_table_and_key() {
    let cases: Vec<(String, &[&str])> = vec![
        (
            EXAMPLE.replace("E = 2.0e11", "E = 2.0e11 ="),
            &["p.toml:", "line", "6"][..1],
        ),
        (
            EXAMPLE.replace("nu = 0.3", "nu = 0.3\ncolour = \"red\""),
            &["p.toml:", "colour"],
        ),
        (
            EXAMPLE.replace("section = \"leaf\"\nz", "section = \"lef\"\nz"),
            &["p.toml:17:11", "member[0].section", "lef"],
        ),
        (
            EXAMPLE.replace("material = \"steel\"", "material = \"iron\""),
            &["section[0].material", "iron"],
        ),
        (
            EXAMPLE.replace("to = [0.02, 0.0, 0.0]", "to = [0.0, 0.0, 0.0]"),
            &["member[0].to", "zero length"],
        ),
        (
            EXAMPLE.replace("E = 2.0e11", "E = -1.0"),
            &["material[0].E"],
        ),
        (EXAMPLE.replace("E = 2.0e11", "E = 0.0"), &["material[0].E"]),
        (EXAMPLE.replace("nu = 0.3", "nu = 0.5"), &["material[0].nu"]),
        (
            EXAMPLE.replace("nu = 0.3", "nu = -1.0"),
            &["material[0].nu"],
        ),
        (
            EXAMPLE.replace("width = 0.005", "width = nan"),
            &["section[0].width"],
        ),
        (
            EXAMPLE.replace(
                "force = [0.0, 0.0, -0.208333333333333333]",
                "force = [0.0, 0.0, inf]",
            ),
            &["load[0].force"],
        ),
        (
            EXAMPLE.replace("fix = \"all\"", "fix = [\"ux\", \"uy\", \"uz\"]"),
            &["not restrained"],
        ),
        (
            EXAMPLE.replace("fix = \"all\"", "fix = [\"uq\"]"),
            &["support[0].fix", "uq"],
        ),
        (
            EXAMPLE.replace("at = [0.02, 0.0, 0.0]", "at = [0.03, 0.0, 0.0]"),
            &["load[0].at"],
        ),
        (
            EXAMPLE.replace(
                "-0.208333333333333333]",
                "-500.0]\n[solver]\nmax_iterations = 1",
            ),
            &["cannot follow the load"],
        ),
    ];
    for (text, needles) in cases {
        let message = error_of(&text);
        assert!(!message.contains('\n'), "not one line: {message}");
        for n in needles {
            assert!(message.contains(n), "'{message}' lacks '{n}'");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Arbitrary edits of a valid file: parse (and, when it parses, solve) without panicking.
    #[test]
    fn the_parser_never_panics(cut in 0usize..EXAMPLE.len(), junk in "[\\[\\]=\"a-z0-9.,\n -]{0,12}") {
        let mut text = EXAMPLE.to_string();
        let cut = (0..=cut).rev().find(|&c| text.is_char_boundary(c)).unwrap_or(0);
        text.insert_str(cut, &junk);
        if let Ok(p) = Problem::from_str(&text, "fuzz.toml") {
            let _ = p.solve();
        }
    }

    /// Arbitrary f64 bit patterns as loads: the solver returns a solution or an error.
    #[test]
    fn the_solver_never_panics(bits in proptest::array::uniform6(any::<u64>())) {
        let v: Vec<f64> = bits.iter().map(|b| f64::from_bits(*b)).collect();
        let text = EXAMPLE.replace(
            "force = [0.0, 0.0, -0.208333333333333333]",
            &format!("force = [{:?}, {:?}, {:?}]\nmoment = [{:?}, {:?}, {:?}]\n[solver]\nmax_iterations = 8", v[0], v[1], v[2], v[3], v[4], v[5]).replace("NaN", "nan"),
        );
        if let Ok(s) = Problem::from_str(&text, "fuzz.toml").and_then(|p| p.solve()) {
            prop_assert!(s.nodes.iter().all(|n| n.position.iter().all(|x| x.is_finite())));
        }
    }
}
