//! The load correction fitted per kind of arm, and in the set-point too where the
//! actuator is inside the strut: each kind's fit against held-out samples of the full
//! flexure model (reference inverse analyses at poses the fit did not see; the samples
//! are the reference solver's set-points minus the improved model's, independent of the
//! fit).

use flexfit_fitter::hinge::fit::{ParityChoice, fit_geometry as fit_hinges};
use flexfit_fitter::hinge::polynomial::Objective;
use flexfit_fitter::nominal::load_correction::{
    LoadCorrectionFit, Sample, Variables, arm_kinds, fit_in, fit_kinds, sample_poses, samples,
};
use flexfit_fitter::nominal::manipulator::manipulator;
use flexfit_fitter::nominal::rounding::round_hinge_fit;
use flexfit_kinematics::{LoadCorrection, Manipulator};
use flexfit_reference::geometry::{Geometry, GeometryFile};
use rand::RngExt;

fn load(path: &str) -> Geometry {
    let path = format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"));
    GeometryFile::read(&path)
        .expect("the geometry loads")
        .geometry
}

/// The improved model (pivot shifts, rounded as the builder rounds them), no correction.
fn improved(g: &Geometry) -> Manipulator {
    let (_, raw) = fit_hinges(
        g,
        Objective::L2,
        ParityChoice::Geometry,
        g.fit().max_error,
        false,
    )
    .expect("the hinges fit");
    let hinges: Vec<_> = raw.iter().map(round_hinge_fit).collect();
    manipulator(g, Some(&hinges)).expect("the parameters")
}

/// `n` poses uniform in the workspace (not the sample box), from a seed of this test's.
fn held_out_poses(g: &Geometry, n: usize) -> Vec<[f64; 6]> {
    let h = g.workspace().half_ranges();
    let mut rng = flexfit_fitter::random::seeded(0x4e1d_0075);
    (0..n)
        .map(|_| std::array::from_fn(|k| (2.0 * rng.random::<f64>() - 1.0) * h[k]))
        .collect()
}

/// Largest |Δr_sample − c(θ, r)| over `held`, m.
fn worst(held: &[Sample], c: &LoadCorrection) -> f64 {
    held.iter().fold(0.0f64, |m, s| {
        m.max((s.correction - c.correction_at(&s.angles, s.set_point)).abs())
    })
}

/// Largest |Δr_sample − c(θ, r)| over the held-out samples of each kind.
fn held_out_errors(fit: &LoadCorrectionFit, held: &[Sample]) -> Vec<f64> {
    fit.kinds
        .iter()
        .map(|k| {
            let own: Vec<Sample> = held
                .iter()
                .filter(|s| k.arms.contains(&s.arm))
                .copied()
                .collect();
            worst(&own, &k.correction)
        })
        .collect()
}

#[test]
fn a_mixed_geometry_gets_one_fit_per_kind_of_arm() {
    let g = load("tests/geometry/mixed-arms.toml");
    assert_eq!(arm_kinds(&g), [0, 0, 0, 1, 1, 1]);
    let m = improved(&g);
    let train = samples(&g, &m, &sample_poses(&g)).expect("the sample poses solve");
    let fit = fit_kinds(&g, &train).expect("the corrections fit");
    assert_eq!(fit.kinds.len(), 2);
    assert_eq!(fit.kinds[0].arms, [0, 1, 2]);
    assert_eq!(fit.kinds[1].arms, [3, 4, 5]);
    for k in &fit.kinds {
        assert_eq!(k.variables, Variables::Angles, "the actuator is first");
        assert_eq!(k.samples, 3 * sample_poses(&g).len());
    }
    let c = fit.arm_corrections();
    assert_eq!(c[0], c[2]);
    assert!(fit.kinds.iter().all(|k| k.alternative.is_none()));
    assert_eq!(c[3], c[5]);
    assert_ne!(c[0], c[3], "the two kinds have their own fits");

    let held = samples(&g, &m, &held_out_poses(&g, 24)).expect("the held-out poses solve");
    let errors = held_out_errors(&fit, &held);
    let largest = held.iter().fold(0.0f64, |a, s| a.max(s.correction.abs()));
    // each kind's fit applied to the other kind's held-out samples
    let crossed = [
        worst(
            &held
                .iter()
                .filter(|s| s.arm < 3)
                .copied()
                .collect::<Vec<_>>(),
            &fit.kinds[1].correction,
        ),
        worst(
            &held
                .iter()
                .filter(|s| s.arm >= 3)
                .copied()
                .collect::<Vec<_>>(),
            &fit.kinds[0].correction,
        ),
    ];
    eprintln!(
        "mixed arms: held-out max error {:.2} / {:.2} nm (own fit), {:.1} / {:.1} nm (the other kind's), |Δr| up to {:.1} nm; on the samples max {:.2} / {:.2} nm",
        errors[0] * 1e9,
        errors[1] * 1e9,
        crossed[0] * 1e9,
        crossed[1] * 1e9,
        largest * 1e9,
        fit.kinds[0].max_residual * 1e9,
        fit.kinds[1].max_residual * 1e9,
    );
    for (k, e) in errors.iter().enumerate() {
        // inside the workspace the fit interpolates: no worse than on its own samples
        // (which reach the corners of the 10 % larger box), and a tenth of the 0.3 µm goal
        assert!(*e <= fit.kinds[k].max_residual, "kind {k}: {e:e}");
        assert!(*e < 0.03e-6, "kind {k}: {e:e}");
        // what it corrects is far larger
        assert!(largest > 10.0 * e, "kind {k}: {largest:e} vs {e:e}");
    }
}

/// Least squares of `samples` on every monomial of total degree 1 … 4 in (θ / s_θ, r / s_r),
/// 209 terms, written here (the kinematics holds at most degree 3 with r): what r could add
/// at the angles' full degree. Returns the largest residual on `samples` and on `held`, m.
fn degree_four_with_r(samples: &[Sample], held: &[Sample]) -> (f64, f64) {
    let s_th = samples
        .iter()
        .flat_map(|s| s.angles)
        .fold(0.0f64, |a, t| a.max(t.abs()));
    let s_r = samples.iter().fold(0.0f64, |a, s| a.max(s.set_point.abs()));
    let mut exponents: Vec<[u32; 6]> = vec![];
    for d in 1..=4u32 {
        let mut e = [0u32; 6];
        fn rec(v: usize, left: u32, e: &mut [u32; 6], out: &mut Vec<[u32; 6]>) {
            if v == 5 {
                e[5] = left;
                out.push(*e);
                return;
            }
            for k in (0..=left).rev() {
                e[v] = k;
                rec(v + 1, left - k, e, out);
            }
        }
        rec(0, d, &mut e, &mut exponents);
    }
    assert_eq!(exponents.len(), 209);
    let row = |s: &Sample| -> Vec<f64> {
        let x: [f64; 6] = std::array::from_fn(|i| {
            if i < 5 {
                s.angles[i] / s_th
            } else {
                s.set_point / s_r
            }
        });
        exponents
            .iter()
            .map(|e| (0..6).map(|i| x[i].powi(e[i] as i32)).product())
            .collect()
    };
    let n = exponents.len();
    let a = nalgebra::DMatrix::from_fn(samples.len(), n, |i, j| row(&samples[i])[j]);
    let b =
        nalgebra::DVector::from_iterator(samples.len(), samples.iter().map(|s| s.correction * 1e6));
    let x = a.svd(true, true).solve(&b, 1e-10).expect("the SVD solves");
    let worst = |set: &[Sample]| {
        set.iter().fold(0.0f64, |m, s| {
            let v: f64 = row(s).iter().zip(x.iter()).map(|(m, c)| m * c).sum();
            m.max((s.correction - v * 1e-6).abs())
        })
    };
    (worst(samples), worst(held))
}

#[test]
fn the_hexapods_correction_weighs_the_set_point() {
    let g = load("geometry/hexapod.toml");
    assert_eq!(arm_kinds(&g), [0; 6]);
    let m = improved(&g);
    let train = samples(&g, &m, &sample_poses(&g)).expect("the sample poses solve");
    let fit = fit_kinds(&g, &train).expect("the correction fits");
    assert_eq!(fit.kinds.len(), 1);
    let k = &fit.kinds[0];
    let held = samples(&g, &m, &held_out_poses(&g, 16)).expect("the held-out poses solve");
    // both candidates, each against the held-out reference samples
    let angles = fit_in(&train, 4, Variables::Angles).unwrap();
    let with_r = fit_in(&train, 3, Variables::AnglesAndSetPoint).unwrap();
    assert!(with_r.has_set_point() && !angles.has_set_point());
    let (angles_train, angles_held) = (worst(&train, &angles), worst(&held, &angles));
    let (r_train, r_held) = (worst(&train, &with_r), worst(&held, &with_r));
    let (r4_train, r4_held) = degree_four_with_r(&train, &held);
    let slope = train.iter().fold(0.0f64, |a, s| {
        a.max(
            with_r
                .correction_and_gradient_at(&s.angles, s.set_point)
                .2
                .abs(),
        )
    });
    let largest = held.iter().fold(0.0f64, |a, s| a.max(s.correction.abs()));
    eprintln!(
        "hexapod: r up to {:.3} mm, |Δr| up to {:.3} nm, max |∂Δr/∂r| {slope:.2e}; largest residual on the samples / held out: θ degree 4 {:.4} / {:.4} nm, (θ, r) degree 3 {:.4} / {:.4} nm, (θ, r) degree 4 (209 terms, test only) {:.4} / {:.4} nm",
        train.iter().fold(0.0f64, |a, s| a.max(s.set_point.abs())) * 1e3,
        largest * 1e9,
        angles_train * 1e9,
        angles_held * 1e9,
        r_train * 1e9,
        r_held * 1e9,
        r4_train * 1e9,
        r4_held * 1e9,
    );
    // each candidate interpolates inside the workspace: no worse than on its samples
    assert!(angles_held <= angles_train, "{angles_held:e}");
    assert!(r_held <= r_train, "{r_held:e}");
    // the kept one is the one with the smaller largest residual, the other recorded
    let (kept, other) = if r_train < angles_train {
        (Variables::AnglesAndSetPoint, Variables::Angles)
    } else {
        (Variables::Angles, Variables::AnglesAndSetPoint)
    };
    assert_eq!(k.variables, kept);
    assert_eq!(k.alternative.map(|a| a.0), Some(other));
    assert_eq!(k.max_residual, angles_train.min(r_train));
    // what the hexapod's correction removes is far larger than what it leaves
    assert!(largest > 10.0 * angles_held.min(r_held), "{largest:e}");
}
