#![allow(clippy::needless_range_loop)]
//! FK(IK(p)) = p, exact neutral pose, ε ≡ 0 reduction, Newton convergence.

mod common;

use common::*;
use flexfit_kinematics::{Model, Pose};
use proptest::prelude::*;

const MODELS: [Model; 3] = [Model::FirstOrder, Model::BasicDh, Model::ImprovedDh];

fn unit6() -> impl Strategy<Value = [f64; 6]> {
    prop::array::uniform6(-1.0f64..=1.0)
}

/// The 64 corners of the workspace box.
fn corners() -> impl Iterator<Item = Pose> {
    (0..64u32).map(|n| {
        workspace_pose(core::array::from_fn(|k| {
            if (n >> k) & 1 == 1 { 1.0 } else { -1.0 }
        }))
    })
}

fn assert_round_trip(model: Model, p: &Pose) -> Result<(), TestCaseError> {
    let m = reference();
    let a = m
        .inverse(model, p)
        .map_err(|e| TestCaseError::fail(format!("{model:?} inverse: {e}")))?;
    let q = m
        .forward(model, &a)
        .map_err(|e| TestCaseError::fail(format!("{model:?} forward: {e}")))?;
    let (pa, qa) = (p.to_array(), q.to_array());
    for k in 0..6 {
        prop_assert!(
            (pa[k] - qa[k]).abs() <= 1e-12,
            "{model:?}: component {k} of FK(IK(p)) is off by {:e} (p = {p:?})",
            (pa[k] - qa[k]).abs()
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn forward_inverts_inverse(u in unit6()) {
        let p = workspace_pose(u);
        for model in MODELS {
            assert_round_trip(model, &p)?;
        }
    }

    #[test]
    fn improved_with_zero_shift_is_basic_bit_for_bit(u in unit6()) {
        let p = workspace_pose(u);
        let basic = reference().inverse_with_stats(Model::BasicDh, &p).unwrap();
        let improved = reference_ideal().inverse_with_stats(Model::ImprovedDh, &p).unwrap();
        for i in 0..6 {
            for k in 0..6 {
                prop_assert_eq!(basic.joints[i][k].to_bits(), improved.joints[i][k].to_bits());
            }
        }
        let fb = reference().forward(Model::BasicDh, &basic.actuators).unwrap();
        let fi = reference_ideal().forward(Model::ImprovedDh, &basic.actuators).unwrap();
        for (x, y) in fb.to_array().iter().zip(fi.to_array()) {
            prop_assert_eq!(x.to_bits(), y.to_bits());
        }
    }

    /// ≤ 3 Newton iterations, and the solved joints put every arm's chain
    /// (multiplied out independently) on the pose to 1e-13 m.
    #[test]
    fn newton_converges_in_three_iterations(u in unit6()) {
        let p = workspace_pose(u);
        let goal = pose_4x4(&p);
        for model in [Model::BasicDh, Model::ImprovedDh] {
            let m = reference();
            let s = m.inverse_with_stats(model, &p).unwrap();
            for i in 0..6 {
                prop_assert!(s.iterations[i] <= 3, "{model:?} arm {}: {} iterations", i + 1, s.iterations[i]);
                let t = chain_4x4(&m.arms[i], model == Model::ImprovedDh, &s.joints[i]);
                let (pos, rot) = max_diff(&t, &goal);
                prop_assert!(pos <= 1e-13 && rot <= 1e-12, "{model:?} arm {}: pos {pos:e} m, rot {rot:e}", i + 1);
            }
        }
    }
}

#[test]
fn workspace_corners_round_trip_and_converge() {
    let m = reference();
    for p in corners() {
        for model in MODELS {
            assert_round_trip(model, &p).unwrap();
        }
        for model in [Model::BasicDh, Model::ImprovedDh] {
            let s = m.inverse_with_stats(model, &p).unwrap();
            assert!(
                s.iterations.iter().all(|&n| n <= 3),
                "{model:?} {p:?}: {:?}",
                s.iterations
            );
            let f = m.forward_with_stats(model, &s.actuators).unwrap();
            assert!(
                f.iterations <= 6,
                "{model:?} forward: {} iterations",
                f.iterations
            );
        }
    }
}

#[test]
fn neutral_pose_is_exactly_zero() {
    for (m, label) in [(reference(), "pivot shift"), (reference_ideal(), "ideal")] {
        for model in MODELS {
            let s = m.inverse_with_stats(model, &Pose::NEUTRAL).unwrap();
            assert_eq!(s.actuators, [0.0; 6], "{label} {model:?}");
            assert_eq!(s.joints, [[0.0; 6]; 6], "{label} {model:?}");
            assert_eq!(s.iterations, [0; 6], "{label} {model:?}");
            let f = m.forward_with_stats(model, &[0.0; 6]).unwrap();
            assert_eq!(f.pose, Pose::NEUTRAL, "{label} {model:?}");
            assert_eq!(f.iterations, 0);
        }
    }
}

/// Rounding in the geometry constants (as a generated crate has them) must
/// not break the exact neutral pose.
#[test]
fn neutral_pose_is_exactly_zero_with_rounded_constants() {
    let mut m = reference();
    for arm in &mut m.arms {
        for v in arm.base.iter_mut().chain(arm.attach.iter_mut()) {
            *v = f64::from_bits(v.to_bits() ^ 1); // one ulp off
        }
    }
    for model in MODELS {
        assert_eq!(
            m.inverse(model, &Pose::NEUTRAL).unwrap(),
            [0.0; 6],
            "{model:?}"
        );
    }
}

/// A real geometric offset (1 µm of base position) is not rounding noise: the
/// chain models then need a set-point at the neutral pose. (The first-order
/// model measures elongation from the given geometry, so it stays at 0.)
#[test]
fn neutral_pose_sees_a_real_base_offset() {
    let mut m = reference();
    let z = m.arms[0].frame[2];
    for k in 0..3 {
        m.arms[0].base[k] -= 1e-6 * z[k];
    }
    assert_eq!(
        m.inverse(Model::FirstOrder, &Pose::NEUTRAL).unwrap(),
        [0.0; 6]
    );
    for model in [Model::BasicDh, Model::ImprovedDh] {
        let a = m.inverse(model, &Pose::NEUTRAL).unwrap();
        assert!((a[0] - 1e-6).abs() < 1e-15, "{model:?}: {a:?}");
        assert_eq!(&a[1..], &[0.0; 5], "{model:?}");
    }
}
