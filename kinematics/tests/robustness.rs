#![allow(clippy::needless_range_loop)]
//! No input panics: arbitrary bit patterns give Ok with finite numbers or Err.

mod common;

use common::*;
use flexfit_kinematics::{Manipulator, Model, Pose};
use proptest::prelude::*;

const MODELS: [Model; 3] = [Model::FirstOrder, Model::BasicDh, Model::ImprovedDh];

fn check_inverse(m: &Manipulator, p: &Pose) {
    for model in MODELS {
        if let Ok(s) = m.inverse_with_stats(model, p) {
            assert!(s.actuators.iter().all(|v| v.is_finite()), "{model:?} {p:?}");
            assert!(
                s.joints.iter().flatten().all(|v| v.is_finite()),
                "{model:?} {p:?}"
            );
        }
    }
}

fn check_forward(m: &Manipulator, a: &[f64; 6]) {
    for model in MODELS {
        if let Ok(s) = m.forward_with_stats(model, a) {
            assert!(
                s.pose.to_array().iter().all(|v| v.is_finite()),
                "{model:?} {a:?}"
            );
            assert!(
                s.joints.iter().flatten().all(|v| v.is_finite()),
                "{model:?} {a:?}"
            );
        }
    }
}

/// Bit patterns biased toward the interesting ones: specials, huge, tiny,
/// subnormal, and plausible magnitudes.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>().prop_map(f64::from_bits),
        prop::sample::select(vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            1e300,
            -1e300,
            1e-300,
            std::f64::consts::PI,
            1.0,
            -1.0,
        ]),
        -1e-2f64..1e-2,
        -10.0f64..10.0,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn inverse_never_panics_on_bit_patterns(bits in prop::array::uniform6(any::<u64>())) {
        check_inverse(&reference(), &Pose::from_array(bits.map(f64::from_bits)));
    }

    #[test]
    fn forward_never_panics_on_bit_patterns(bits in prop::array::uniform6(any::<u64>())) {
        check_forward(&reference(), &bits.map(f64::from_bits));
    }

    #[test]
    fn inverse_never_panics_on_special_values(v in prop::array::uniform6(any_f64())) {
        check_inverse(&reference(), &Pose::from_array(v));
    }

    #[test]
    fn forward_never_panics_on_special_values(v in prop::array::uniform6(any_f64())) {
        check_forward(&reference(), &v);
    }

    /// Corrupted parameters (any single number replaced by an arbitrary bit
    /// pattern, or an absurd degree) still never panic.
    #[test]
    fn corrupted_parameters_never_panic(
        arm in 0usize..6,
        field in 0usize..40,
        bits in any::<u64>(),
        degree in any::<usize>(),
        u in prop::array::uniform6(-1.0f64..=1.0),
    ) {
        let mut m = reference();
        let x = f64::from_bits(bits);
        let a = &mut m.arms[arm];
        match field {
            0..=2 => a.base[field] = x,
            3..=5 => a.attach[field - 3] = x,
            6..=14 => a.frame[(field - 6) / 3][(field - 6) % 3] = x,
            15..=23 => a.base_frame[(field - 15) / 3][(field - 15) % 3] = x,
            24..=29 => a.lengths[field - 24] = x,
            30..=33 => a.hinges[field - 30].coefficients[(bits % 3) as usize][(bits % 16) as usize] = x,
            34..=35 => a.hinges[field - 34].range[(bits % 2) as usize] = x,
            _ => a.hinges[field - 36].degree = degree,
        }
        let _ = m.validate();
        let p = workspace_pose(u);
        check_inverse(&m, &p);
        if let Ok(s) = reference().inverse(Model::ImprovedDh, &p) {
            check_forward(&m, &s);
        }
    }
}

proptest! {
    /// Arms of other sequences (the general path), valid or not, with
    /// arbitrary poses and set-points, never panic.
    #[test]
    fn any_sequence_never_panics(
        joints in prop::array::uniform6(0u8..4),
        v in prop::array::uniform6(any_f64()),
        u in prop::array::uniform6(-1.0f64..=1.0),
    ) {
        use flexfit_kinematics::Joint;
        let all = [Joint::Actuator, Joint::HingeX, Joint::HingeY, Joint::Torsion];
        let mut m = with_load_correction(&hexapod(STRUT_YX));
        m.arms[1].sequence.joints = joints.map(|j| all[j as usize]);
        let _ = m.validate();
        check_inverse(&m, &Pose::from_array(v));
        check_inverse(&m, &hexapod_pose(u));
        check_forward(&m, &v);
        if let Ok(s) = hexapod(STRUT_YX).inverse(Model::ImprovedDh, &hexapod_pose(u)) {
            check_forward(&m, &s);
        }
    }
}

#[test]
fn far_outside_the_workspace_is_an_error_not_a_panic() {
    let m = reference();
    for p in [
        Pose::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        Pose::new(0.0, 0.0, 1e300, 0.0, 0.0, 0.0),
        Pose::new(0.0, 0.0, 0.0, 3.0, 0.0, 0.0),
        Pose::new(0.05, -0.05, 0.05, 1.0, 1.0, 1.0),
        Pose::new(1e-310, -1e-310, 5e-324, 1e-320, 0.0, -0.0),
    ] {
        check_inverse(&m, &p);
    }
    for model in [Model::BasicDh, Model::ImprovedDh] {
        assert!(
            m.inverse(model, &Pose::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0))
                .is_err()
        );
    }
    for a in [
        [1.0; 6],
        [1e300; 6],
        [-0.07, 0.07, -0.07, 0.07, -0.07, 0.07],
        [5e-324; 6],
    ] {
        check_forward(&m, &a);
    }
    assert!(m.forward(Model::ImprovedDh, &[1.0; 6]).is_err());
}
