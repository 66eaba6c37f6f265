//! The arm errors of the calibration (`dz`, `mount_rx`, `mount_ry`) applied to the
//! kinematic parameters agree with the same errors written into the geometry file and
//! built from it: the flexure model's definition (the mount frame turns about the base
//! point b_i). For the hexapod, whose chains start l0 = 5 mm up the strut, turning about
//! the chain's first joint instead would be 5 µm off per mrad.

use flexfit_fitter::calibration::GeometricErrors;
use flexfit_fitter::nominal::manipulator::manipulator;
use flexfit_fitter::nominal::{Constants, ModelKind, build};
use flexfit_reference::geometry::GeometryFile;
use std::path::Path;

fn check(file: &str) -> f64 {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../geometry")
        .join(file);
    let g = GeometryFile::read(&path).unwrap();
    let nominal = build(
        &g.geometry,
        g.hash,
        ModelKind::BasicDh,
        Constants::Fit,
        None,
        false,
    )
    .unwrap();
    let errors = GeometricErrors {
        dz: [1e-4, -2e-4, 0.0, 5e-5, 0.0, -1e-4],
        mount_rx: [2e-3, 0.0, -1e-3, 3e-3, 0.0, 1e-3],
        mount_ry: [-1e-3, 2e-3, 0.0, 1e-3, -3e-3, 0.0],
        ..GeometricErrors::default()
    };
    let applied = errors.apply(&nominal.manipulator, &nominal.chain_offsets);
    let from_file = manipulator(&errors.apply_to_geometry(&g.geometry).unwrap(), None).unwrap();
    let mut worst = 0.0f64;
    for i in 0..6 {
        let (a, b) = (&applied.arms[i], &from_file.arms[i]);
        for k in 0..3 {
            worst = worst.max((a.base[k] - b.base[k]).abs());
            for j in 0..3 {
                let d = (a.base_frame[j][k] - b.base_frame[j][k]).abs();
                assert!(d < 1e-15, "{file} arm {}: frame {d:e}", i + 1);
            }
        }
    }
    worst
}

#[test]
fn mount_errors_turn_the_chain_about_the_base_point_as_in_the_geometry_file() {
    // round-off of 0.1 m coordinates: a few 1e-17 m
    for file in ["hexapod.toml", "reference.toml"] {
        let worst = check(file);
        assert!(worst < 1e-15, "{file}: chain bases {worst:e} m apart");
    }
}
