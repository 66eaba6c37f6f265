//! Every class of invalid input: each error names the file, the key and where it is.

use super::*;

#[test]
fn bad_lengths() {
    let text = fixture_text();
    let line = line_of(&text, "height = 9.5e-3");
    for bad in ["0.0", "-9.5e-3", "nan", "inf", "-0.0"] {
        let t = edit(&text, "height = 9.5e-3", &format!("height = {bad}"));
        assert_error(&t, "hinge.tfch.height", Some(line));
    }
    let spacer = "{ kind = \"spacer\", length = 3.0e-3 }";
    assert_refusals(&[
        (
            "thickness = 1.0e-4",
            "thickness = -1.0e-3",
            "hinge.tfch.thickness",
            Some("thickness = 1.0e-4"),
            &[],
        ),
        (
            "centre_width = 1.0e-2",
            "centre_width = -1.0e-3",
            "hinge.tfch.centre_width",
            Some("centre_width = 1.0e-2"),
            &[],
        ),
        (
            "outer_width = 5.0e-3",
            "outer_width = -1.0e-3",
            "hinge.tfch.outer_width",
            Some("outer_width = 5.0e-3"),
            &[],
        ),
        (
            "length = 1.0e-2             # m",
            "length = 0.0",
            "torsion_link.length",
            Some("length = 1.0e-2 "),
            &[],
        ),
        (
            "j = 7.2e-14",
            "j = nan",
            "torsion_link.j",
            Some("j = 7.2e-14"),
            &[],
        ),
        // spacers inside the inline sequence array: the line of the element
        (
            spacer,
            "{ kind = \"spacer\", length = -3.0e-3 }",
            "arm.sequence[2].length",
            Some("length = 3.0e-3"),
            &["-0.003"],
        ),
        (
            spacer,
            "{ kind = \"spacer\" }",
            "arm.sequence[2].length",
            Some("length = 3.0e-3"),
            &[],
        ),
    ]);
}

#[test]
fn bad_angles_and_fractions() {
    let text = fixture_text();
    for (key, good, bad_values) in [
        (
            "crossing_angle_deg",
            "90.0",
            ["0.0", "180.0", "-10.0", "200.0", "nan"],
        ),
        (
            "crossing_fraction",
            "0.5",
            ["0.0", "1.0", "-0.5", "1.5", "nan"],
        ),
    ] {
        let written = format!("{key} = {good}");
        let line = line_of(&text, &written);
        for bad in bad_values {
            let t = edit(&text, &written, &format!("{key} = {bad}"));
            assert_error(&t, &format!("hinge.tfch.{key}"), Some(line));
        }
    }
}

#[test]
fn intersecting_leaves() {
    assert_refusals(&[
        (
            "gap = 2.5e-3",
            "gap = 0.0",
            "hinge.tfch.gap",
            Some("gap = 2.5e-3"),
            &["intersect"],
        ),
        (
            "gap = 2.5e-3",
            "gap = -1.0e-3",
            "hinge.tfch.gap",
            Some("gap = 2.5e-3"),
            &["intersect"],
        ),
        // a slot narrower than the leaf
        (
            "gap = 2.5e-3",
            "gap = 5.0e-5",
            "hinge.tfch.gap",
            Some("gap = 2.5e-3"),
            &[],
        ),
    ]);
    // A "leaf" thicker than it is wide.
    let t = edit(&fixture_text(), "thickness = 1.0e-4", "thickness = 2.0e-3");
    let t = edit(&t, "outer_width = 5.0e-3", "outer_width = 1.0e-3");
    assert_error(&t, "hinge.tfch.thickness", None);
}

#[test]
fn material_and_ranges() {
    assert_refusals(&[
        (
            "poisson_ratio = 0.3",
            "poisson_ratio = 0.5",
            "material.poisson_ratio",
            Some("poisson_ratio = 0.3"),
            &[],
        ),
        (
            "youngs_modulus = 200.0e9",
            "youngs_modulus = 0.0",
            "material.youngs_modulus",
            Some("youngs_modulus = 200.0e9"),
            &[],
        ),
        (
            "gap = 2.5e-3",
            "gap = 2.5e-3\nmaterial = { youngs_modulus = 2e11, poisson_ratio = -1.0 }",
            "hinge.tfch.material.poisson_ratio",
            None,
            &[],
        ),
        (
            "c = 1.0e-2",
            "c = 0.0",
            "workspace.c",
            Some("c = 1.0e-2"),
            &[],
        ),
        (
            "points = 81",
            "points = 80",
            "fit.points",
            Some("points = 81"),
            &[],
        ),
        (
            "range = 0.3490658503988659",
            "range = 2.0",
            "fit.range",
            Some("range = 0.349"),
            &[],
        ),
        (
            "max_error = 1.0e-9",
            "max_error = 0.0",
            "fit.max_error",
            Some("max_error = 1.0e-9"),
            &[],
        ),
        (
            "max_degree = 15",
            "max_degree = 0",
            "fit.max_degree",
            Some("max_degree = 15"),
            &[],
        ),
        (
            "l2 = 5.5e-2",
            "l2 = 1.0e-2",
            "measurement.l2",
            Some("l2 = 5.5e-2"),
            &[],
        ),
        (
            "noise_psd2 = 1.11e-6",
            "noise_psd2 = -1.0",
            "measurement.noise_psd2",
            Some("noise_psd2"),
            &[],
        ),
        ("dz = 0.0", "dz = nan", "arms[0].dz", Some("dz = 0.0"), &[]),
    ]);
}

#[test]
fn unknown_keys() {
    let text = fixture_text();
    let msg = assert_added_line_refused("gap = 2.5e-3", "colour = \"blue\"", "hinge.tfch.colour");
    assert!(msg.contains("unknown field"), "{msg}");
    // In the fourth [[arms]] entry.
    let arm4 = "z = [-0.5, -0.8660254037844386, 0.0]";
    assert_added_line_refused(arm4, "spin = 1.0", "arms[3].spin");
    // An unknown table.
    let t = format!("{text}\n[extras]\nfoo = 1\n");
    assert_error(&t, "extras", None);
    // Inside an inline table of the sequence.
    assert_refusals(&[(
        "{ kind = \"torsion_link\" }",
        "{ kind = \"torsion_link\", twist = 1 }",
        "arm.sequence[5].twist",
        Some("kind = \"torsion_link\""),
        &[],
    )]);
}

#[test]
fn missing_keys() {
    let text = fixture_text();
    assert_refusals(&[
        (
            "gap = 2.5e-3",
            "",
            "hinge.tfch.gap",
            None,
            &["missing field"],
        ),
        (
            "x = [0.0, 0.0, 1.0]\nz = [-0.5, -0.8660254037844386, 0.0]",
            "z = [-0.5, -0.8660254037844386, 0.0]",
            "arms[3].x",
            None,
            &[],
        ),
        (
            "hinge = \"tfch\", axis = \"x\" },   # TFCH1",
            "hinge = \"tfch\" },   # TFCH1",
            "arm.sequence[1].axis",
            Some("# TFCH1"),
            &[],
        ),
    ]);
    let start = text.find("[fit]").unwrap();
    let end = text.find("# Two-PSD").unwrap();
    let t = format!("{}{}", &text[..start], &text[end..]);
    assert_error(&t, "fit", None);
}

#[test]
fn wrong_types_and_values() {
    assert_refusals(&[
        (
            "height = 9.5e-3",
            "height = \"9.5 mm\"",
            "hinge.tfch.height",
            Some("height = 9.5e-3"),
            &[],
        ),
        (
            "x = [0.0, 1.0, 0.0]",
            "x = [0.0, 1.0]",
            "arms[0].x",
            Some("x = [0.0, 1.0, 0.0]"),
            &[],
        ),
        (
            "axis = \"y\" },   # TFCH2",
            "axis = \"z\" },   # TFCH2",
            "arm.sequence[3].axis",
            Some("# TFCH2"),
            &[],
        ),
        (
            "kind = \"torsion_link\"",
            "kind = \"spring\"",
            "arm.sequence[5].kind",
            Some("kind = \"torsion_link\""),
            &[],
        ),
        (
            "points = 81",
            "points = -81",
            "fit.points",
            Some("points = 81"),
            &[],
        ),
    ]);
    // Integers are accepted for floats.
    let t = edit(
        &fixture_text(),
        "youngs_modulus = 200.0e9",
        "youngs_modulus = 200000000000",
    );
    assert_eq!(Geometry::from_str(&t, "t.toml").unwrap(), fixture());
}

#[test]
fn wrong_topology() {
    let text = fixture_text();
    assert_refusals(&[
        // TFCH2 about x instead of y: three parallel x-hinges, the third is named
        (
            "axis = \"y\" },   # TFCH2",
            "axis = \"x\" },   # TFCH2",
            "arm.sequence[7].axis",
            Some("# TFCH3"),
            &[
                "dependent",
                "3 x-hinges",
                "element 1",
                "element 3",
                "element 7",
            ],
        ),
        // missing the last hinge: fewer than six DOF
        (
            "    { kind = \"hinge\", hinge = \"tfch\", axis = \"y\" },   # TFCH4, theta5\n",
            "",
            "arm.sequence",
            Some("sequence = ["),
            &[
                "4 rotational joints",
                "fewer than six DOF",
                "not supported yet",
            ],
        ),
        // an unknown hinge type, and an unused one
        (
            "hinge = \"tfch\", axis = \"x\" },   # TFCH3",
            "hinge = \"tfhc\", axis = \"x\" },   # TFCH3",
            "arm.sequence[7].hinge",
            Some("# TFCH3"),
            &["tfhc"],
        ),
        (
            "[torsion_link]",
            "[hinge.spare]\nheight = 9.5e-3\ncrossing_angle_deg = 90.0\ncrossing_fraction = 0.5\nthickness = 1.0e-4\ncentre_width = 1.0e-2\nouter_width = 5.0e-3\ngap = 2.5e-3\n\n[torsion_link]",
            "hinge.spare",
            Some("[torsion_link]"),
            &[],
        ),
        // a spacer with a hinge axis
        (
            "{ kind = \"spacer\", length = 3.0e-3 }",
            "{ kind = \"spacer\", length = 3.0e-3, axis = \"x\" }",
            "arm.sequence[2].axis",
            None,
            &[],
        ),
    ]);
    // No torsion link: four rotational joints, refused on the sequence.
    let t = edit(
        &text,
        "    { kind = \"torsion_link\" },                        # theta3\n",
        "",
    );
    let msg = assert_error(&t, "arm.sequence", Some(line_of(&t, "sequence = [")));
    assert!(msg.contains("4 rotational joints"), "{msg}");
    let kinds: Vec<ArmElementKind> = fixture()
        .spec()
        .arm
        .sequence
        .iter()
        .map(|e| e.kind)
        .collect();
    assert_eq!(
        kinds
            .iter()
            .filter(|k| **k == ArmElementKind::Spacer)
            .count(),
        6
    );
}

#[test]
fn wrong_arm_count() {
    let text = fixture_text();
    let start = text.find("[[arms]]   # arm 6").unwrap();
    let end = text.find("# Commanded pose range").unwrap();
    let five = format!("{}{}", &text[..start], &text[end..]);
    let msg = assert_error(&five, "arms", Some(line_of(&text, "[[arms]]   # arm 1")));
    assert!(
        msg.contains("exactly 6") && msg.contains("found 5"),
        "{msg}"
    );
    let arm6 = &text[start..end];
    let seven = format!("{}{arm6}{}", &text[..end], &text[end..]);
    let msg = assert_error(&seven, "arms", None);
    assert!(msg.contains("found 7"), "{msg}");
}

#[test]
fn bad_frames() {
    let text = fixture_text();
    let arm4_x = "x = [0.0, 0.0, 1.0]\nz = [-0.5, -0.8660254037844386, 0.0]";
    assert_refusals(&[
        // not unit length
        (
            arm4_x,
            "x = [0.0, 0.0, 1.001]\nz = [-0.5, -0.8660254037844386, 0.0]",
            "arms[3].x",
            Some(arm4_x),
            &["arm 4", "orthonormal"],
        ),
        // not perpendicular
        (
            arm4_x,
            "x = [0.0, 0.0, 1.0]\nz = [-0.5, -0.8660254037844386, 1.0e-6]",
            "arms[3].x",
            Some(arm4_x),
            &["x·z"],
        ),
        // NaN in a frame vector
        (
            arm4_x,
            "x = [0.0, nan, 1.0]\nz = [-0.5, -0.8660254037844386, 0.0]",
            "arms[3].x",
            Some(arm4_x),
            &[],
        ),
    ]);
    // Rounded to fewer digits but within 1e-9: accepted and orthonormalised.
    let t = edit(
        &text,
        arm4_x,
        "x = [0.0, 0.0, 1.0]\nz = [-0.5, -0.86602540378, 0.0]",
    );
    let g = Geometry::from_str(&t, "t.toml").unwrap();
    let r = g.arms()[3].rotation;
    assert!((r.transpose() * r - Matrix3::identity()).amax() <= 1e-15);
    // A left-handed explicit y.
    let msg = assert_added_line_refused(arm4_x, "y = [0.8660254037844386, -0.5, 0.0]", "arms[3].y");
    assert!(msg.contains("left-handed"), "{msg}");
    // A base in millimetres by mistake.
    assert_added_line_refused(arm4_x, "base = [15.0, 76.6, 0.0]", "arms[3].base");
    // The right-handed explicit y is accepted.
    let t = edit(
        &text,
        arm4_x,
        &format!("{arm4_x}\ny = [-0.8660254037844386, 0.5, 0.0]"),
    );
    Geometry::from_str(&t, "t.toml").unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn malformed_toml() {
    let text = fixture_text();
    let line = line_of(&text, "gap = 2.5e-3");
    // (replacement, what, how many lines after the edit the parser may stop)
    for (bad, what, slack) in [
        ("gap = 2.5e-3.0", "bad number", 0),
        ("gap = ", "missing value", 1),
        ("gap 2.5e-3", "missing =", 0),
        // The array swallows the following lines until `[torsion_link]`.
        ("gap = [2.5e-3", "unclosed array", 10),
    ] {
        let t = edit(&text, "gap = 2.5e-3", bad);
        let e = error_of(&t);
        let msg = e.to_string();
        assert!(matches!(e, GeometryError::Syntax { .. }), "{what}: {msg}");
        let loc = e
            .location()
            .unwrap_or_else(|| panic!("{what}: no location: {msg}"));
        assert!(
            loc.line >= line && loc.line <= line + slack,
            "{what}: {msg}"
        );
        assert!(
            msg.starts_with(&format!(
                "test.toml:{}:{}: malformed TOML",
                loc.line, loc.column
            )),
            "{what}: {msg}"
        );
    }
    // A duplicate key is a TOML error too.
    let t = edit(&text, "gap = 2.5e-3", "gap = 2.5e-3\ngap = 2.5e-3");
    let e = error_of(&t);
    assert!(matches!(e, GeometryError::Syntax { .. }), "{e}");
    assert_eq!(e.location().unwrap().line, line + 1, "{e}");
}

#[test]
fn missing_file() {
    let e = Geometry::from_path(std::path::Path::new("/nonexistent/geometry.toml")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/geometry.toml: cannot read"),
        "{e}"
    );
}
