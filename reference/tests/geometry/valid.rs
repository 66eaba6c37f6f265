//! The reference design, the quantities derived from it, and the lossless round trip.

use super::*;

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
        density: None,
        allowable_stress: None,
    });
    spec.torsion_link.material = Some(MaterialSpec {
        youngs_modulus: 1.0 / 3.0 * 6e11,
        poisson_ratio: 0.3,
        density: None,
        allowable_stress: None,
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
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let commented = dir.join("commented.toml");
    let text = format!("# another comment\n{}", reference_text());
    std::fs::write(&commented, &text).unwrap();
    let other = GeometryFile::read(&commented).unwrap_or_else(|e| panic!("{e}"));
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
