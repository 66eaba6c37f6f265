//! Counts, sizes and file lengths beyond what the geometry file may hold: each is
//! refused while reading, with the key and line, instead of panicking, exhausting
//! memory or surfacing later as a misleading error.

use super::common::{sparse_file, within};
use super::*;
use flexfit_reference::geometry::{MAX_ARM_ELEMENTS, MAX_FILE_BYTES, MAX_FIT_POINTS};
use std::time::Duration;

#[test]
fn fit_points_beyond_the_sweep_bound_name_the_key_and_the_limit() {
    let text = fixture_text();
    let line = line_of(&text, "points = 81");
    // the largest i64 used to pass validation and then panic with "capacity overflow"
    for points in ["9223372036854775807", "100000001", "100003"] {
        let t = edit(&text, "points = 81", &format!("points = {points}"));
        let msg = assert_error(&t, "fit.points", Some(line));
        assert!(msg.contains("at most 100001"), "{msg}");
        assert!(msg.contains("MAX_FIT_POINTS"), "{msg}");
    }
    assert_eq!(MAX_FIT_POINTS, 100_001);
    let t = edit(&text, "points = 81", "points = 100001");
    let g = Geometry::from_str(&t, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(g.fit().points, MAX_FIT_POINTS);
}

#[test]
fn a_huge_spacer_is_refused_where_it_is_written_not_reported_as_a_zero_length_member() {
    let msg = assert_refusals(&[(
        "{ kind = \"spacer\", length = 3.0e-3 }",
        "{ kind = \"spacer\", length = 1.0e300 }",
        "arm.sequence[2].length",
        Some("length = 3.0e-3"),
        &["at most 1e1 m", "MAX_LENGTH"],
    )])
    .remove(0);
    assert!(!msg.contains("zero"), "{msg}");
}

#[test]
fn a_leaf_thinner_than_a_micrometre_is_refused_at_its_key() {
    assert_refusals(&[(
        "thickness = 1.0e-4",
        "thickness = 1.0e-7",
        "hinge.tfch.thickness",
        Some("thickness = 1.0e-4"),
        &["at least 1e-6 m", "MIN_LENGTH"],
    )]);
}

#[test]
fn coordinates_and_sections_out_of_scale_name_their_keys() {
    assert_refusals(&[
        (
            "attachment = [0.0, 0.025, 0.0]",
            "attachment = [0.0, 1.0e300, 0.0]",
            "arms[0].attachment",
            Some("attachment = [0.0, 0.025, 0.0]"),
            &["1e300"],
        ),
        (
            "iy = 1.61e-12 ",
            "iy = 1.0e300 ",
            "torsion_link.iy",
            Some("iy = 1.61e-12 "),
            &["MAX_LENGTH^4"],
        ),
        (
            "youngs_modulus = 200.0e9",
            "youngs_modulus = 1.0e300",
            "material.youngs_modulus",
            Some("youngs_modulus = 200.0e9"),
            &["MAX_YOUNGS_MODULUS"],
        ),
    ]);
}

#[test]
fn an_arm_of_too_many_elements_is_refused() {
    let spacers = "{ kind = \"spacer\", length = 1.0e-5 },\n".repeat(MAX_ARM_ELEMENTS);
    assert_refusals(&[(
        "sequence = [\n",
        &format!("sequence = [\n{spacers}"),
        "arm.sequence",
        Some("sequence = ["),
        &["MAX_ARM_ELEMENTS"],
    )]);
}

#[test]
fn an_endless_or_huge_file_is_refused_after_the_limit() {
    within(Duration::from_secs(30), || {
        let e = GeometryFile::read("/dev/zero").unwrap_err();
        assert!(matches!(e, GeometryError::TooLarge { .. }), "{e}");
        let msg = e.to_string();
        assert!(msg.starts_with("/dev/zero: "), "{msg}");
        assert!(msg.contains(&MAX_FILE_BYTES.to_string()), "{msg}");
        let e = Geometry::from_path(std::path::Path::new("/dev/zero")).unwrap_err();
        assert!(matches!(e, GeometryError::TooLarge { .. }), "{e}");

        // a sparse 10 GB file: only the first MAX_FILE_BYTES + 1 bytes are read
        let tmp = tempfile::tempdir().unwrap();
        let big = sparse_file(tmp.path(), "big.toml", 10_000_000_000);
        let e = GeometryFile::read(&big).unwrap_err();
        assert!(matches!(e, GeometryError::TooLarge { .. }), "{e}");
        assert!(e.to_string().contains("big.toml"), "{e}");
    });
}

#[test]
fn a_file_that_is_not_text_says_where_the_bad_byte_is() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let bin = dir.join("binary.toml");
    std::fs::write(&bin, b"[material]\nyoungs_modulus = \xff\n").unwrap();
    let e = GeometryFile::read(&bin).unwrap_err();
    assert!(matches!(e, GeometryError::Io { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("binary.toml"), "{msg}");
    assert!(
        msg.contains("not UTF-8 text") && msg.contains("2:18"),
        "{msg}"
    );
}
