//! Arm sequences: the actuator element, per-arm sequences, hinge types, the six-DOF and
//! independence checks with their key paths, and the per-arm layout the kinematics uses.
//!
//! Lengths summed by hand are compared to 1e-15 m: the code adds the same terms in
//! another order, so they agree to rounding, not bit for bit.

use super::{MM, assert_error, assert_refusals, edit, fixture, fixture_text, line_of};
use flexfit_reference::geometry::{Geometry, HingeAxis, HingeType, JointKind};
use std::path::PathBuf;

fn example(name: &str) -> Geometry {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../geometry")
        .join(name);
    Geometry::from_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

const TFCH1: &str = "    { kind = \"hinge\", hinge = \"tfch\", axis = \"x\" },   # TFCH1, theta1\n";

#[test]
fn the_reference_arm_has_the_actuator_first_and_its_old_chain_lengths() {
    let g = fixture();
    let layout = g.arm_layout(0);
    assert!(g.is_reference_topology() && g.arms_share_layout());
    assert_eq!(g.non_reference_arm(), None);
    assert_eq!(layout.actuator, 0);
    assert_eq!(layout.joints[0].element, None);
    assert_eq!(layout.l0, 0.0);
    assert_eq!(layout.hinge_thetas, [0, 1, 3, 4]);
    assert_eq!(layout.torsion_theta, 2);
    // the pivots by hand: spacer 5, hinge 9.5 (pivot at half), spacer 3, …
    let h = 9.5 * MM;
    let p1 = 5.0 * MM + 0.5 * h;
    let p2 = 5.0 * MM + h + 3.0 * MM + 0.5 * h;
    let tj = 5.0 * MM + 2.0 * h + 3.0 * MM + 5.0 * MM + 5.0 * MM;
    let p3 = tj + 5.0 * MM + 5.0 * MM + 0.5 * h;
    let p4 = p3 + 0.5 * h + 3.0 * MM + 0.5 * h;
    let total = p4 + 0.5 * h + 5.0 * MM;
    let expect = [p1, p2 - p1, tj - p2, p3 - tj, p4 - p3, total - p4];
    for (k, (a, b)) in layout.chain.iter().zip(expect).enumerate() {
        assert!((a - b).abs() < 1e-15, "l{}: {a} vs {b}", k + 1);
    }
    // the old accessors are arm 1's, bit for bit
    assert_eq!(g.chain_lengths(), layout.chain);
    assert_eq!(g.arm_hinges(), &layout.hinges);
    assert_eq!(
        g.distinct_hinges(),
        vec![("tfch", HingeAxis::X), ("tfch", HingeAxis::Y)]
    );
    // the explicit actuator first means the same
    let t = edit(
        &fixture_text(),
        TFCH1,
        &format!("    {{ kind = \"actuator\" }},\n{TFCH1}"),
    );
    let t = edit(
        &t,
        "    { kind = \"spacer\", length = 5.0e-3 },\n    { kind = \"actuator\" },",
        "    { kind = \"actuator\" },\n    { kind = \"spacer\", length = 5.0e-3 },",
    );
    let explicit = Geometry::from_str(&t, "t.toml").unwrap();
    assert_eq!(explicit.arm_layout(0).chain, layout.chain);
    assert_eq!(explicit.arm_layout(0).actuator, 0);
}

#[test]
fn joint_screws_of_the_reference_arm_are_independent() {
    let g = fixture();
    let l = g.arm_length();
    let s = g.arm_layout(0).screws(l);
    // the actuator's (0, e_z) and the torsion link's (e_z, 0), by hand
    assert_eq!(s.column(0).as_slice(), &[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    assert_eq!(s.column(3).as_slice(), &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    assert!(s.determinant().abs() > 1e-3);
}

#[test]
fn the_hexapod_has_its_actuator_in_the_strut() {
    let g = example("hexapod.toml");
    assert!(!g.is_reference_topology());
    let (arm, joints) = g.non_reference_arm().unwrap();
    assert_eq!(arm, 1);
    assert_eq!(
        joints,
        "hinge(x) hinge(y) actuator torsion_link hinge(x) hinge(y)"
    );
    for i in 0..6 {
        let layout = g.arm_layout(i);
        assert_eq!(layout.actuator, 2);
        assert_eq!(layout.hinge_thetas, [0, 1, 3, 4]);
        assert_eq!(layout.torsion_theta, 2);
        // the pivots by hand, mm: 2 + 3, 2 + 6 + 2 + 3, 16 + 15, 31 + 13 + 5, …
        let z = [5.0, 13.0, 31.0, 49.0, 67.0, 75.0].map(|v| v * MM);
        for (j, z) in layout.joints.iter().zip(z) {
            assert!((j.z - z).abs() < 1e-15, "{j:?} vs {z}");
        }
        assert!((layout.l0 - 5.0 * MM).abs() < 1e-15);
        let l = [8.0, 18.0, 18.0, 18.0, 8.0, 5.0].map(|v| v * MM);
        for (a, b) in layout.chain.iter().zip(l) {
            assert!((a - b).abs() < 1e-15);
        }
        assert!((layout.length - 80.0 * MM).abs() < 1e-15);
        // the strut is 80 mm between its base and attachment points
        let a = &g.arms()[i];
        assert!(((a.attachment - a.base).norm() - 80.0 * MM).abs() < 1e-15);
        assert!(matches!(layout.joints[2].kind, JointKind::Actuator));
    }
}

#[test]
fn the_cross_spring_design_is_the_reference_with_other_hinges() {
    let g = example("cross-spring.toml");
    let r = fixture();
    assert!(g.is_reference_topology());
    let h = g.hinge("cs").unwrap();
    assert_eq!(h.kind, HingeType::CrossSpring);
    assert_eq!(g.chain_lengths(), r.chain_lengths());
    assert_eq!(g.arms(), r.arms());
    let leaves = h.leaves();
    assert_eq!(leaves.len(), 2);
    // side by side along x, (width + gap) / 2 off the mid-plane, on opposite diagonals
    let off = 0.5 * (10.0 + 2.5) * MM;
    assert!((leaves[0].start.x + off).abs() < 1e-18 && (leaves[1].start.x - off).abs() < 1e-18);
    assert!(leaves[0].direction.y > 0.0 && leaves[1].direction.y < 0.0);
    assert!((h.total_width() - 22.5 * MM).abs() < 1e-17);
}

#[test]
fn per_arm_sequences_override_the_shared_one() {
    let text = fixture_text();
    // arm 4 with its hinges in y-then-x order and the actuator in the middle
    let own = "sequence = [\n    { kind = \"spacer\", length = 5.0e-3 },\n    { kind = \"hinge\", hinge = \"tfch\", axis = \"y\" },\n    { kind = \"spacer\", length = 3.0e-3 },\n    { kind = \"hinge\", hinge = \"tfch\", axis = \"x\" },\n    { kind = \"spacer\", length = 5.0e-3 },\n    { kind = \"actuator\" },\n    { kind = \"torsion_link\" },\n    { kind = \"spacer\", length = 5.0e-3 },\n    { kind = \"hinge\", hinge = \"tfch\", axis = \"x\" },\n    { kind = \"spacer\", length = 3.0e-3 },\n    { kind = \"hinge\", hinge = \"tfch\", axis = \"y\" },\n    { kind = \"spacer\", length = 5.0e-3 },\n]\n";
    let arm4 = "z = [-0.5, -0.8660254037844386, 0.0]\n";
    let t = edit(&text, arm4, &format!("{arm4}{own}"));
    let g = Geometry::from_str(&t, "t.toml").unwrap_or_else(|e| panic!("{e}"));
    assert!(!g.arms_share_layout());
    assert_eq!(g.non_reference_arm().unwrap().0, 4);
    let l = g.arm_layout(3);
    assert_eq!(l.actuator, 2);
    assert_eq!(l.hinges[0].axis, HingeAxis::Y);
    assert_eq!(l.joints[2].element, Some(5));
    // the actuator sits where the torsion link starts
    assert_eq!(l.joints[2].z, l.torsion.start_z);
    assert_eq!(g.arm_layout(2), g.arm_layout(0));
    // its errors name the arm's own key path
    let bad = edit(
        &t,
        "axis = \"x\" },\n    { kind = \"spacer\", length = 5.0e-3 },\n    { kind = \"actuator\" }",
        "axis = \"y\" },\n    { kind = \"spacer\", length = 5.0e-3 },\n    { kind = \"actuator\" }",
    );
    let msg = assert_error(&bad, "arms[3].sequence[10].axis", None);
    assert!(msg.contains("arm 4") && msg.contains("3 y-hinges"), "{msg}");
    // and the round trip keeps it
    assert_eq!(
        Geometry::from_str(&g.to_toml_string(), "rt.toml").unwrap(),
        g
    );
}

#[test]
fn actuator_and_dependency_errors_name_the_element() {
    let text = fixture_text();
    let two = edit(
        &text,
        TFCH1,
        &format!("    {{ kind = \"actuator\" }},\n    {{ kind = \"actuator\" }},\n{TFCH1}"),
    );
    let msg = assert_error(
        &two,
        "arm.sequence[2]",
        Some(line_of(&two, TFCH1.trim()) - 1),
    );
    assert!(
        msg.contains("a second actuator") && msg.contains("exactly one"),
        "{msg}"
    );
    assert_refusals(&[
        (
            "{ kind = \"torsion_link\" }",
            "{ kind = \"actuator\", length = 1.0e-3 }, { kind = \"torsion_link\" }",
            "arm.sequence[5].length",
            Some("kind = \"torsion_link\""),
            &["does not apply to a `actuator` element"],
        ),
        // a torsion link for a hinge: two torsion links
        (
            "{ kind = \"hinge\", hinge = \"tfch\", axis = \"x\" },   # TFCH3",
            "{ kind = \"torsion_link\" },   # TFCH3",
            "arm.sequence[7]",
            Some("# TFCH3"),
            &["2 torsion links", "arm's own axis"],
        ),
    ]);
    // five arms: fewer than six DOF
    let start = text.find("[[arms]]   # arm 6").unwrap();
    let end = text.find("# Commanded pose range").unwrap();
    let five = format!("{}{}", &text[..start], &text[end..]);
    let msg = assert_error(&five, "arms", None);
    assert!(msg.contains("not supported yet"), "{msg}");
}

#[test]
fn hinge_types_take_their_own_keys() {
    let text = fixture_text();
    assert_refusals(&[
        (
            "[hinge.tfch]",
            "[hinge.tfch]\ntype = \"wire\"",
            "hinge.tfch.type",
            None,
            &["unknown variant", "cross_spring"],
        ),
        (
            "[hinge.tfch]",
            "[hinge.tfch]\ntype = \"cross_spring\"",
            "hinge.tfch.centre_width",
            None,
            &["does not apply to a hinge of type `cross_spring`"],
        ),
        (
            "gap = 2.5e-3",
            "gap = 2.5e-3\nwidth = 1.0e-2",
            "hinge.tfch.width",
            None,
            &["does not apply to a hinge of type `tfch`"],
        ),
        (
            "centre_width = 1.0e-2",
            "",
            "hinge.tfch.centre_width",
            Some("[hinge.tfch]"),
            &["needs `centre_width`"],
        ),
    ]);
    // a cross-spring without its width
    let t = edit(
        &text,
        "[hinge.tfch]",
        "[hinge.tfch]\ntype = \"cross_spring\"",
    );
    let t = edit(&t, "centre_width = 1.0e-2", "");
    let t = edit(&t, "outer_width = 5.0e-3", "width = -1.0e-3");
    let msg = assert_error(&t, "hinge.tfch.width", Some(line_of(&t, "width = -1.0e-3")));
    assert!(msg.contains("> 0"), "{msg}");
}
