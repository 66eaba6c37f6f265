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
    for (key, line_text) in [
        ("thickness", "thickness = 1.0e-4"),
        ("centre_width", "centre_width = 1.0e-2"),
        ("outer_width", "outer_width = 5.0e-3"),
    ] {
        let t = edit(&text, line_text, &format!("{key} = -1.0e-3"));
        assert_error(
            &t,
            &format!("hinge.tfch.{key}"),
            Some(line_of(&text, line_text)),
        );
    }
    let t = edit(&text, "length = 1.0e-2             # m", "length = 0.0");
    assert_error(
        &t,
        "torsion_link.length",
        Some(line_of(&text, "length = 1.0e-2 ")),
    );
    let t = edit(&text, "j = 7.2e-14", "j = nan");
    assert_error(&t, "torsion_link.j", Some(line_of(&text, "j = 7.2e-14")));
    // Spacers inside the inline sequence array: line of the element.
    let t = edit(
        &text,
        "{ kind = \"spacer\", length = 3.0e-3 }",
        "{ kind = \"spacer\", length = -3.0e-3 }",
    );
    let msg = assert_error(
        &t,
        "arm.sequence[2].length",
        Some(line_of(&text, "length = 3.0e-3")),
    );
    assert!(msg.contains("-0.003"), "{msg}");
    let t = edit(
        &text,
        "{ kind = \"spacer\", length = 3.0e-3 }",
        "{ kind = \"spacer\" }",
    );
    assert_error(
        &t,
        "arm.sequence[2].length",
        Some(line_of(&text, "length = 3.0e-3")),
    );
}

#[test]
fn bad_angles_and_fractions() {
    let text = fixture_text();
    let line = line_of(&text, "crossing_angle_deg = 90.0");
    for bad in ["0.0", "180.0", "-10.0", "200.0", "nan"] {
        let t = edit(
            &text,
            "crossing_angle_deg = 90.0",
            &format!("crossing_angle_deg = {bad}"),
        );
        assert_error(&t, "hinge.tfch.crossing_angle_deg", Some(line));
    }
    let line = line_of(&text, "crossing_fraction = 0.5");
    for bad in ["0.0", "1.0", "-0.5", "1.5", "nan"] {
        let t = edit(
            &text,
            "crossing_fraction = 0.5",
            &format!("crossing_fraction = {bad}"),
        );
        assert_error(&t, "hinge.tfch.crossing_fraction", Some(line));
    }
}

#[test]
fn intersecting_leaves() {
    let text = fixture_text();
    let line = line_of(&text, "gap = 2.5e-3");
    for bad in ["0.0", "-1.0e-3"] {
        let t = edit(&text, "gap = 2.5e-3", &format!("gap = {bad}"));
        let msg = assert_error(&t, "hinge.tfch.gap", Some(line));
        assert!(msg.contains("intersect"), "{msg}");
    }
    // A slot narrower than the leaf.
    let t = edit(&text, "gap = 2.5e-3", "gap = 5.0e-5");
    assert_error(&t, "hinge.tfch.gap", Some(line));
    // A "leaf" thicker than it is wide.
    let t = edit(&text, "thickness = 1.0e-4", "thickness = 2.0e-3");
    let t = edit(&t, "outer_width = 5.0e-3", "outer_width = 1.0e-3");
    assert_error(&t, "hinge.tfch.thickness", None);
}

#[test]
fn material_and_ranges() {
    let text = fixture_text();
    let t = edit(&text, "poisson_ratio = 0.3", "poisson_ratio = 0.5");
    assert_error(
        &t,
        "material.poisson_ratio",
        Some(line_of(&text, "poisson_ratio = 0.3")),
    );
    let t = edit(&text, "youngs_modulus = 200.0e9", "youngs_modulus = 0.0");
    assert_error(
        &t,
        "material.youngs_modulus",
        Some(line_of(&text, "youngs_modulus = 200.0e9")),
    );
    let t = edit(
        &text,
        "gap = 2.5e-3",
        "gap = 2.5e-3\nmaterial = { youngs_modulus = 2e11, poisson_ratio = -1.0 }",
    );
    assert_error(&t, "hinge.tfch.material.poisson_ratio", None);
    let t = edit(&text, "c = 1.0e-2", "c = 0.0");
    assert_error(&t, "workspace.c", Some(line_of(&text, "c = 1.0e-2")));
    let t = edit(&text, "points = 81", "points = 80");
    assert_error(&t, "fit.points", Some(line_of(&text, "points = 81")));
    let t = edit(&text, "range = 0.3490658503988659", "range = 2.0");
    assert_error(&t, "fit.range", Some(line_of(&text, "range = 0.349")));
    let t = edit(&text, "max_error = 1.0e-9", "max_error = 0.0");
    assert_error(
        &t,
        "fit.max_error",
        Some(line_of(&text, "max_error = 1.0e-9")),
    );
    let t = edit(&text, "max_degree = 15", "max_degree = 0");
    assert_error(
        &t,
        "fit.max_degree",
        Some(line_of(&text, "max_degree = 15")),
    );
    let t = edit(&text, "l2 = 5.5e-2", "l2 = 1.0e-2");
    assert_error(&t, "measurement.l2", Some(line_of(&text, "l2 = 5.5e-2")));
    let t = edit(&text, "noise_psd2 = 1.11e-6", "noise_psd2 = -1.0");
    assert_error(
        &t,
        "measurement.noise_psd2",
        Some(line_of(&text, "noise_psd2")),
    );
    let t = edit(&text, "dz = 0.0", "dz = nan");
    assert_error(&t, "arms[0].dz", Some(line_of(&text, "dz = 0.0")));
}

#[test]
fn unknown_keys() {
    let text = fixture_text();
    let t = edit(&text, "gap = 2.5e-3", "gap = 2.5e-3\ncolour = \"blue\"");
    let msg = assert_error(
        &t,
        "hinge.tfch.colour",
        Some(line_of(&text, "gap = 2.5e-3") + 1),
    );
    assert!(msg.contains("unknown field"), "{msg}");
    // In the fourth [[arms]] entry.
    let arm4 = "z = [-0.5, -0.8660254037844386, 0.0]";
    let t = edit(&text, arm4, &format!("{arm4}\nspin = 1.0"));
    assert_error(&t, "arms[3].spin", Some(line_of(&text, arm4) + 1));
    // An unknown table.
    let t = format!("{text}\n[extras]\nfoo = 1\n");
    assert_error(&t, "extras", None);
    // Inside an inline table of the sequence.
    let t = edit(
        &text,
        "{ kind = \"torsion_link\" }",
        "{ kind = \"torsion_link\", twist = 1 }",
    );
    assert_error(
        &t,
        "arm.sequence[5].twist",
        Some(line_of(&text, "kind = \"torsion_link\"")),
    );
}

#[test]
fn missing_keys() {
    let text = fixture_text();
    let t = edit(&text, "gap = 2.5e-3", "");
    let msg = assert_error(&t, "hinge.tfch.gap", None);
    assert!(msg.contains("missing field"), "{msg}");
    let arm4 = "x = [0.0, 0.0, 1.0]\nz = [-0.5, -0.8660254037844386, 0.0]";
    let t = edit(&text, arm4, "z = [-0.5, -0.8660254037844386, 0.0]");
    assert_error(&t, "arms[3].x", None);
    let start = text.find("[fit]").unwrap();
    let end = text.find("# Two-PSD").unwrap();
    let t = format!("{}{}", &text[..start], &text[end..]);
    assert_error(&t, "fit", None);
    let t = edit(
        &text,
        "hinge = \"tfch\", axis = \"x\" },   # TFCH1",
        "hinge = \"tfch\" },   # TFCH1",
    );
    assert_error(&t, "arm.sequence[1].axis", Some(line_of(&text, "# TFCH1")));
}

#[test]
fn wrong_types_and_values() {
    let text = fixture_text();
    let t = edit(&text, "height = 9.5e-3", "height = \"9.5 mm\"");
    assert_error(
        &t,
        "hinge.tfch.height",
        Some(line_of(&text, "height = 9.5e-3")),
    );
    let t = edit(&text, "x = [0.0, 1.0, 0.0]", "x = [0.0, 1.0]");
    assert_error(&t, "arms[0].x", Some(line_of(&text, "x = [0.0, 1.0, 0.0]")));
    let t = edit(
        &text,
        "axis = \"y\" },   # TFCH2",
        "axis = \"z\" },   # TFCH2",
    );
    assert_error(&t, "arm.sequence[3].axis", Some(line_of(&text, "# TFCH2")));
    let t = edit(&text, "kind = \"torsion_link\"", "kind = \"spring\"");
    assert_error(
        &t,
        "arm.sequence[5].kind",
        Some(line_of(&text, "kind = \"torsion_link\"")),
    );
    let t = edit(&text, "points = 81", "points = -81");
    assert_error(&t, "fit.points", Some(line_of(&text, "points = 81")));
    // Integers are accepted for floats.
    let t = edit(
        &text,
        "youngs_modulus = 200.0e9",
        "youngs_modulus = 200000000000",
    );
    assert_eq!(Geometry::from_str(&t, "t.toml").unwrap(), fixture());
}

#[test]
fn wrong_topology() {
    let text = fixture_text();
    // TFCH2 about x instead of y.
    let t = edit(
        &text,
        "axis = \"y\" },   # TFCH2",
        "axis = \"x\" },   # TFCH2",
    );
    let msg = assert_error(&t, "arm.sequence[3]", Some(line_of(&text, "# TFCH2")));
    assert!(msg.contains("hinge(x) [spacer...] hinge(y)"), "{msg}");
    assert!(
        msg.contains("found: spacer hinge(x) spacer hinge(x)"),
        "{msg}"
    );
    // No torsion link.
    let t = edit(
        &text,
        "    { kind = \"torsion_link\" },                        # theta3\n",
        "",
    );
    let msg = assert_error(&t, "arm.sequence[6]", Some(line_of(&t, "# TFCH3")));
    assert!(msg.contains("unexpected hinge(x) at element 6"), "{msg}");
    // Missing the last hinge.
    let t = edit(
        &text,
        "    { kind = \"hinge\", hinge = \"tfch\", axis = \"y\" },   # TFCH4, theta5\n",
        "",
    );
    let msg = assert_error(&t, "arm.sequence", Some(line_of(&text, "sequence = [")));
    assert!(msg.contains("4 of the 5 joints"), "{msg}");
    // Unknown hinge type, and an unused one.
    let t = edit(
        &text,
        "hinge = \"tfch\", axis = \"x\" },   # TFCH3",
        "hinge = \"tfhc\", axis = \"x\" },   # TFCH3",
    );
    let msg = assert_error(&t, "arm.sequence[7].hinge", Some(line_of(&text, "# TFCH3")));
    assert!(msg.contains("tfhc"), "{msg}");
    let t = edit(
        &text,
        "[torsion_link]",
        "[hinge.spare]\nheight = 9.5e-3\ncrossing_angle_deg = 90.0\ncrossing_fraction = 0.5\nthickness = 1.0e-4\ncentre_width = 1.0e-2\nouter_width = 5.0e-3\ngap = 2.5e-3\n\n[torsion_link]",
    );
    assert_error(&t, "hinge.spare", Some(line_of(&text, "[torsion_link]")));
    // A spacer with a hinge axis.
    let t = edit(
        &text,
        "{ kind = \"spacer\", length = 3.0e-3 }",
        "{ kind = \"spacer\", length = 3.0e-3, axis = \"x\" }",
    );
    assert_error(&t, "arm.sequence[2].axis", None);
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
    let line = line_of(&text, arm4_x);
    // Not unit length.
    let t = edit(
        &text,
        arm4_x,
        "x = [0.0, 0.0, 1.001]\nz = [-0.5, -0.8660254037844386, 0.0]",
    );
    let msg = assert_error(&t, "arms[3].x", Some(line));
    assert!(
        msg.contains("arm 4") && msg.contains("orthonormal"),
        "{msg}"
    );
    // Not perpendicular.
    let t = edit(
        &text,
        arm4_x,
        "x = [0.0, 0.0, 1.0]\nz = [-0.5, -0.8660254037844386, 1.0e-6]",
    );
    let msg = assert_error(&t, "arms[3].x", Some(line));
    assert!(msg.contains("x·z"), "{msg}");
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
    let t = edit(
        &text,
        arm4_x,
        &format!("{arm4_x}\ny = [0.8660254037844386, -0.5, 0.0]"),
    );
    let msg = assert_error(&t, "arms[3].y", Some(line + 2));
    assert!(msg.contains("left-handed"), "{msg}");
    // The right-handed explicit y is accepted.
    let t = edit(
        &text,
        arm4_x,
        &format!("{arm4_x}\ny = [-0.8660254037844386, 0.5, 0.0]"),
    );
    Geometry::from_str(&t, "t.toml").unwrap_or_else(|e| panic!("{e}"));
    // A base in millimetres by mistake.
    let t = edit(
        &text,
        arm4_x,
        &format!("{arm4_x}\nbase = [15.0, 76.6, 0.0]"),
    );
    assert_error(&t, "arms[3].base", Some(line + 2));
    // NaN in a frame vector.
    let t = edit(
        &text,
        arm4_x,
        "x = [0.0, nan, 1.0]\nz = [-0.5, -0.8660254037844386, 0.0]",
    );
    assert_error(&t, "arms[3].x", Some(line));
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
