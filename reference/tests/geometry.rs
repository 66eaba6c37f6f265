//! Tests of the geometry file: the checked-in reference design, the derived
//! quantities, every class of invalid input, and the lossless round trip.

use std::path::PathBuf;

use flexfit_reference::geometry::{
    ArmElementKind, Geometry, GeometryError, GeometryFile, HingeAxis, LeafRole, MaterialSpec,
    fnv1a64,
};
use nalgebra::{Matrix3, Vector3};

fn reference_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../geometry/reference.toml")
}

fn reference_text() -> String {
    std::fs::read_to_string(reference_path()).expect("geometry/reference.toml is checked in")
}

fn reference() -> Geometry {
    Geometry::from_path(&reference_path()).unwrap_or_else(|e| panic!("{e}"))
}

/// The text the invalid-input tests edit: a frozen copy of the reference
/// design, so retuning `geometry/reference.toml` does not break them.
fn fixture_text() -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/geometry/base.toml");
    std::fs::read_to_string(path).expect("fixture tests/data/geometry/base.toml")
}

fn fixture() -> Geometry {
    Geometry::from_str(&fixture_text(), "base.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// `text` with the first occurrence of `from` replaced by `to` (which must exist).
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(
        text.contains(from),
        "fixture edit: `{from}` not in the file"
    );
    text.replacen(from, to, 1)
}

/// 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text.find(needle).expect("needle present");
    text[..at].matches('\n').count() + 1
}

/// Loads `text` and returns the error, which must exist.
fn error_of(text: &str) -> GeometryError {
    match Geometry::from_str(text, "test.toml") {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

/// The error for `text` names the file, `path`, and (when `line` is given)
/// the line as `test.toml:LINE:COL`.
fn assert_error(text: &str, path: &str, line: Option<usize>) -> String {
    let e = error_of(text);
    let msg = e.to_string();
    assert!(msg.starts_with("test.toml"), "no file name in: {msg}");
    assert!(msg.contains(path), "key path `{path}` missing from: {msg}");
    assert_eq!(e.path(), Some(path), "path() of: {msg}");
    if let Some(line) = line {
        let loc = e
            .location()
            .unwrap_or_else(|| panic!("no location in: {msg}"));
        assert_eq!(loc.line, line, "line in: {msg}");
        assert!(
            msg.contains(&format!("test.toml:{}:{}", loc.line, loc.column)),
            "line:col missing from: {msg}"
        );
    }
    msg
}

const MM: f64 = 1e-3;

#[test]
fn reference_file_loads() {
    let g = reference();
    assert_eq!(g.arms().len(), 6);
    assert_eq!(g.hinge_types().len(), 1);
    let h = g.hinge("tfch").expect("hinge type tfch");
    assert_eq!(h.height, 9.5 * MM);
    assert_eq!(h.crossing_angle_deg, 90.0);
    assert_eq!(h.crossing_fraction, 0.5);
    assert_eq!(g.material().youngs_modulus, 200e9);
    assert_eq!(g.material().poisson_ratio, 0.3);
    assert_eq!(g.hinge_material("tfch"), Some(g.material()));
    let t = g.torsion_link();
    assert_eq!(
        (t.length, t.area, t.iy, t.iz, t.j),
        (0.01, 2.31e-6, 1.61e-12, 1.61e-12, 7.2e-14)
    );
    let w = g.workspace().half_ranges();
    assert_eq!(w, [2.5e-3, 2.5e-3, 0.5e-3, 45e-3, 45e-3, 10e-3]);
    assert_eq!(g.fit().range, 20f64.to_radians());
    assert_eq!(g.fit().points, 81);
    assert_eq!(g.fit().max_error, 1e-9);
    let m = g.measurement().expect("reference has [measurement]");
    assert_eq!(m.laser_offset, [0.01, 0.0, 0.0]);
    assert_eq!((m.l1, m.l2, m.phi_z1, m.phi_z2), (0.015, 0.055, 0.0, 0.0));
    assert_eq!(
        (m.psd_half_size, m.noise_psd1, m.noise_psd2),
        (5e-3, 0.83e-6, 1.11e-6)
    );
    assert_eq!(m.encoder_resolution, 1.25e-6);
    assert_eq!(
        g.distinct_hinges(),
        vec![("tfch", HingeAxis::X), ("tfch", HingeAxis::Y)]
    );
}

#[test]
fn chain_lengths_of_the_reference() {
    let g = reference();
    let expected = [9.75, 12.5, 14.75, 14.75, 12.5, 9.75].map(|l| l * MM);
    for (k, (l, e)) in g.chain_lengths().iter().zip(expected).enumerate() {
        assert!((l - e).abs() <= 1e-15, "l{} = {l:?}, expected {e:?}", k + 1);
    }
    assert!(
        (g.arm_length() - 0.074).abs() <= 1e-15,
        "{:?}",
        g.arm_length()
    );
    let sum: f64 = g.chain_lengths().iter().sum();
    assert!((sum - g.arm_length()).abs() <= 1e-15);

    let hinges = g.arm_hinges();
    let axes: Vec<HingeAxis> = hinges.iter().map(|h| h.axis).collect();
    assert_eq!(
        axes,
        [HingeAxis::X, HingeAxis::Y, HingeAxis::X, HingeAxis::Y]
    );
    let pivots = [9.75, 22.25, 51.75, 64.25].map(|z| z * MM);
    for (h, p) in hinges.iter().zip(pivots) {
        assert_eq!(h.name, "tfch");
        assert!((h.pivot_z - p).abs() <= 1e-15);
        assert!((h.top_z - h.base_z - 9.5 * MM).abs() <= 1e-15);
    }
    let t = g.torsion_placement();
    assert!((t.start_z - 32.0 * MM).abs() <= 1e-15);
    assert!((t.joint_z - 37.0 * MM).abs() <= 1e-15);
    assert!((t.end_z - 42.0 * MM).abs() <= 1e-15);
}

#[test]
fn arm_frames_and_points() {
    let g = reference();
    let s3 = 3f64.sqrt() / 2.0;
    let phis = [90.0, 30.0, 210.0, 150.0, 330.0, 270.0f64];
    for (i, (arm, phi)) in g.arms().iter().zip(phis).enumerate() {
        let r = arm.rotation;
        assert!(
            (r.transpose() * r - Matrix3::identity()).amax() <= 1e-15,
            "arm {}",
            i + 1
        );
        assert!(
            (r.determinant() - 1.0).abs() <= 1e-15,
            "arm {} right-handed",
            i + 1
        );
        assert!((arm.y() - arm.z().cross(&arm.x())).amax() <= 1e-16);
        let (s, c) = phi.to_radians().sin_cos();
        let p = Vector3::new(c, s, 0.0) * 0.025;
        // 1e-16: the trigonometry here, not the file, is the less accurate side.
        assert!((arm.attachment - p).amax() <= 1e-16, "p_{}", i + 1);
        let (x, z) = if i % 2 == 0 {
            (Vector3::new(c, s, 0.0), Vector3::z())
        } else {
            (Vector3::z(), Vector3::new(-s, c, 0.0))
        };
        assert!((arm.x() - x).amax() <= 1e-15, "x_{}", i + 1);
        assert!((arm.z() - z).amax() <= 1e-15, "z_{}", i + 1);
        let b = arm.attachment - arm.z() * 0.074;
        assert!((arm.base - b).amax() <= 1e-15, "b_{}", i + 1);
        assert_eq!(arm.base, arm.base_nominal, "dz = 0");
        assert_eq!(arm.base_rotation, arm.rotation, "no mounting rotation");
    }
    // Spot checks against hand-written values.
    let a1 = &g.arms()[0];
    assert_eq!(a1.y(), Vector3::new(-1.0, 0.0, 0.0));
    let a2 = &g.arms()[1];
    // Correctly rounded file values are kept bit for bit.
    assert_eq!(a2.y(), Vector3::new(s3, 0.5, 0.0));
    assert_eq!(a2.z(), Vector3::new(-0.5, s3, 0.0));
    for (arm, spec) in g.arms().iter().zip(&g.spec().arms) {
        assert_eq!(arm.x(), Vector3::from(spec.x));
        assert_eq!(arm.z(), Vector3::from(spec.z));
    }
}

#[test]
fn tfch_leaf_geometry() {
    let g = reference();
    let h = g.hinge("tfch").unwrap();
    let height = 9.5 * MM;
    assert!((h.half_angle() - std::f64::consts::FRAC_PI_4).abs() <= 1e-16);
    assert!((h.leaf_length() - height * 2f64.sqrt()).abs() <= 1e-17);
    assert_eq!(h.pivot(), Vector3::new(0.0, 0.0, height / 2.0));
    assert!((h.total_width() - 25.0 * MM).abs() <= 1e-17);

    let leaves = h.leaves();
    let roles: Vec<LeafRole> = leaves.iter().map(|l| l.role).collect();
    assert_eq!(
        roles,
        [
            LeafRole::Centre,
            LeafRole::OuterMinusX,
            LeafRole::OuterPlusX
        ]
    );
    let offsets = [0.0, -10.0 * MM, 10.0 * MM];
    let widths = [10.0 * MM, 5.0 * MM, 5.0 * MM];
    for (l, (off, w)) in leaves.iter().zip(offsets.iter().zip(widths)) {
        assert!((l.length - height * 2f64.sqrt()).abs() <= 1e-17);
        assert!(((l.end - l.start).norm() - l.length).abs() <= 1e-17);
        assert!((l.direction - (l.end - l.start) / l.length).amax() <= 1e-15);
        assert_eq!(l.start.z, 0.0);
        assert!((l.end.z - height).abs() <= 1e-18);
        assert!((l.width_offset - off).abs() <= 1e-18);
        assert_eq!(l.start.x, l.width_offset);
        assert_eq!(l.end.x, l.width_offset);
        assert_eq!(l.width, w);
        assert_eq!(l.thickness, 0.1 * MM);
        assert_eq!(l.width_direction, Vector3::x());
        // Right-handed beam frame (axis, width, thickness).
        let frame = Matrix3::from_columns(&[l.direction, l.width_direction, l.thickness_direction]);
        assert!((frame.transpose() * frame - Matrix3::identity()).amax() <= 1e-15);
        assert!((frame.determinant() - 1.0).abs() <= 1e-15);
        // 45° inclination to the arm axis.
        assert!((l.direction.z - std::f64::consts::FRAC_1_SQRT_2).abs() <= 1e-16);
    }
    // The outer leaves on the other diagonal: mirror images in y.
    assert!((leaves[0].direction.y + leaves[1].direction.y).abs() <= 1e-16);
    // Clear gap between the centre leaf and each outer leaf along x.
    let edge_gap = (leaves[2].width_offset - leaves[2].width / 2.0)
        - (leaves[0].width_offset + leaves[0].width / 2.0);
    assert!((edge_gap - 2.5 * MM).abs() <= 1e-18);

    for outer in [&leaves[1], &leaves[2]] {
        let (z, s, t) = cross_yz(&leaves[0], outer);
        assert!((z - height / 2.0).abs() <= 1e-17, "crossing height {z:?}");
        assert!(
            (s - 0.5).abs() <= 1e-15 && (t - 0.5).abs() <= 1e-15,
            "{s} {t}"
        );
    }
}

/// Intersects the centre lines of two leaves projected on the hinge y–z plane:
/// returns (z of the crossing, fraction along `a`, fraction along `b`).
fn cross_yz(
    a: &flexfit_reference::geometry::Leaf,
    b: &flexfit_reference::geometry::Leaf,
) -> (f64, f64, f64) {
    // a.start + s (a.end - a.start) = b.start + t (b.end - b.start), in (y, z).
    let (da, db) = (a.end - a.start, b.end - b.start);
    let rhs = b.start - a.start;
    let det = da.y * (-db.z) - (-db.y) * da.z;
    let s = (rhs.y * (-db.z) - (-db.y) * rhs.z) / det;
    let t = (da.y * rhs.z - da.z * rhs.y) / det;
    let y = a.start.y + s * da.y;
    assert!(y.abs() <= 1e-17, "crossing off the hinge axis: y = {y:?}");
    (a.start.z + s * da.z, s, t)
}

#[test]
fn leaf_geometry_for_other_angles_and_fractions() {
    let text = edit(
        &fixture_text(),
        "crossing_fraction = 0.5",
        "crossing_fraction = 0.127",
    );
    let text = edit(
        &text,
        "crossing_angle_deg = 90.0",
        "crossing_angle_deg = 60.0",
    );
    let g = Geometry::from_str(&text, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    let h = g.hinge("tfch").unwrap();
    let height = 9.5 * MM;
    let alpha = 30f64.to_radians();
    assert!((h.leaf_length() - height / alpha.cos()).abs() <= 1e-17);
    let leaves = h.leaves();
    let (z, s, t) = cross_yz(&leaves[0], &leaves[1]);
    assert!((z - 0.127 * height).abs() <= 1e-17);
    assert!((s - 0.127).abs() <= 1e-15 && (t - 0.127).abs() <= 1e-15);
    // The base clamp is centred on the hinge axis.
    assert!((leaves[0].start.y + leaves[1].start.y).abs() <= 1e-18);
    // l1 = spacer + f H.
    assert!((g.chain_lengths()[0] - (5.0 * MM + 0.127 * height)).abs() <= 1e-17);
}

#[test]
fn y_hinge_is_the_x_hinge_rotated_about_z() {
    let g = reference();
    let [h1, h2, ..] = g.arm_hinges();
    assert_eq!(h1.rotation(), Matrix3::identity());
    let r = h2.rotation();
    assert_eq!(r * Vector3::x(), Vector3::y(), "hinge x -> arm y");
    assert_eq!(r * Vector3::y(), -Vector3::x(), "hinge y -> arm -x");
    assert_eq!(r * Vector3::z(), Vector3::z());
    let pivot = g.hinge("tfch").unwrap().pivot();
    assert!((h2.to_arm(&pivot) - Vector3::new(0.0, 0.0, h2.pivot_z)).amax() <= 1e-18);
}

#[test]
fn calibration_offsets_convention() {
    let text = fixture_text();
    // Arm 2 (index 1) gets dz and both mounting rotations.
    let arm2 = "z = [-0.5, 0.8660254037844386, 0.0]\ndz = 0.0\nmount_rx = 0.0\nmount_ry = 0.0";
    let text = edit(
        &text,
        arm2,
        "z = [-0.5, 0.8660254037844386, 0.0]\ndz = 1.5e-4\nmount_rx = 2.0e-3\nmount_ry = -3.0e-3",
    );
    let g = Geometry::from_str(&text, "test.toml").unwrap();
    let a = &g.arms()[1];
    assert_eq!((a.dz, a.mount_rx, a.mount_ry), (1.5e-4, 2.0e-3, -3.0e-3));
    assert!((a.base - (a.base_nominal + a.z() * 1.5e-4)).amax() <= 1e-18);
    assert!((a.base_nominal - (a.attachment - a.z() * 0.074)).amax() <= 1e-15);
    let (sx, cx) = 2.0e-3f64.sin_cos();
    let (sy, cy) = (-3.0e-3f64).sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cx, -sx, 0.0, sx, cx);
    let ry = Matrix3::new(cy, 0.0, sy, 0.0, 1.0, 0.0, -sy, 0.0, cy);
    assert!((a.base_rotation - a.rotation * rx * ry).amax() <= 1e-16);
    // The attachment frame stays nominal.
    assert!((a.rotation.transpose() * a.rotation - Matrix3::identity()).amax() <= 1e-15);
    // Other arms untouched.
    assert_eq!(g.arms()[0], fixture().arms()[0]);
}

#[test]
fn round_trip_is_lossless() {
    let g = reference();
    let text = g.to_toml_string();
    let back =
        Geometry::from_str(&text, "round-trip.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(back, g);
    assert_eq!(back.to_toml_string(), text, "writing is deterministic");

    // A calibrated copy with awkward values, optional keys and overrides.
    let mut spec = g.spec().clone();
    spec.arms[0].dz = 1.234_567_890_123_456_7e-4;
    spec.arms[1].mount_rx = -0.1 - 0.2; // not 0.3: must survive exactly
    spec.arms[2].mount_ry = f64::MIN_POSITIVE;
    spec.arms[3].y = Some([0.0, 0.0, 0.0]);
    let y4 = g.arms()[3].y();
    spec.arms[3].y = Some([y4.x, y4.y, y4.z]);
    let b5 = g.arms()[4].base_nominal;
    spec.arms[4].base = Some([b5.x + 1e-7, b5.y, b5.z + 1.0 / 3.0 * 1e-6]);
    spec.hinge.get_mut("tfch").unwrap().material = Some(MaterialSpec {
        youngs_modulus: 193e9,
        poisson_ratio: 0.29,
    });
    spec.torsion_link.material = Some(MaterialSpec {
        youngs_modulus: 1.0 / 3.0 * 6e11,
        poisson_ratio: 0.3,
    });
    let m = spec.measurement.as_mut().unwrap();
    m.l1 = 0.015 + 1e-3 / 3.0;
    m.phi_z2 = 8.5e-3;
    let calibrated = Geometry::new(spec).unwrap_or_else(|e| panic!("{e}"));
    let text = calibrated.to_toml_string();
    let back =
        Geometry::from_str(&text, "calibrated.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(back, calibrated);
    assert_eq!(
        back.spec().arms[1].mount_rx.to_bits(),
        (-0.1f64 - 0.2).to_bits()
    );
    assert_ne!(calibrated.to_toml_string(), g.to_toml_string());
    assert_eq!(
        calibrated.hinge_material("tfch").unwrap().youngs_modulus,
        193e9
    );

    // Without the optional [measurement] table.
    let mut spec = g.spec().clone();
    spec.measurement = None;
    let g2 = Geometry::new(spec).unwrap();
    let back = Geometry::from_str(&g2.to_toml_string(), "x.toml").unwrap();
    assert_eq!(back, g2);
    assert!(back.measurement().is_none());
}

#[test]
fn fnv1a64_matches_the_published_test_vectors() {
    assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
}

#[test]
fn a_geometry_file_carries_the_hash_of_its_bytes() {
    let file = GeometryFile::read(reference_path()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(file.path, reference_path());
    assert_eq!(file.hash, fnv1a64(reference_text().as_bytes()));
    assert_eq!(file.geometry, reference());
    // A comment is part of the file: it changes the hash, not the geometry.
    let dir = std::env::temp_dir().join(format!("flexfit-geometry-hash-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let commented = dir.join("commented.toml");
    let text = format!("# another comment\n{}", reference_text());
    std::fs::write(&commented, &text).unwrap();
    let other = GeometryFile::read(&commented).unwrap_or_else(|e| panic!("{e}"));
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(other.hash, fnv1a64(text.as_bytes()));
    assert_ne!(other.hash, file.hash);
    assert_eq!(other.geometry, file.geometry);
}

#[test]
fn in_memory_validation_names_the_key() {
    let mut spec = reference().into_spec();
    spec.arms[3].z = [0.0, 0.0, 2.0];
    let e = Geometry::new(spec).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("<in-memory geometry>: arms[3].z:"), "{msg}");
    assert!(e.location().is_none());
}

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
