#![allow(clippy::needless_range_loop)]
//! Arms of other joint sequences (the actuator inside the strut, hinge(y)
//! before hinge(x)) on a hexapod layout, against chains, strut lengths and
//! round trips computed here.

mod common;

use common::*;
use flexfit_kinematics::{ArmSequence, Error, Joint, Manipulator, Model, Pose};

const SEQUENCES: [ArmSequence; 3] = [STRUT_XY, STRUT_YX, BASE_YX];

/// Joint vectors of size r ≤ 1 mm, |θ| ≤ 20 mrad.
fn joint_vectors(rng: &mut Rng, n: usize) -> Vec<[f64; 6]> {
    (0..n)
        .map(|_| {
            let mut q = [0.0; 6];
            q[0] = 1e-3 * rng.sym();
            for k in 1..6 {
                q[k] = 20e-3 * rng.sym();
            }
            q
        })
        .collect()
}

/// The mirror pose an arm reaches at `q`, from the independent 4×4 product.
fn pose_of(m: &Manipulator, i: usize, shift: bool, q: &[f64; 6]) -> Pose {
    let t = sequence_4x4(&m.arms[i], shift, q);
    let rot = [
        [t[0][0], t[0][1], t[0][2]],
        [t[1][0], t[1][1], t[1][2]],
        [t[2][0], t[2][1], t[2][2]],
    ];
    Pose::from_rotation([t[0][3], t[1][3], t[2][3]], &rot).unwrap()
}

/// Pick q, make the pose by the product, solve the inverse: q comes back, and
/// every other arm's solved joints reach the same pose through the product.
fn recovers_joints(model: Model, load: bool) {
    let shift = model == Model::ImprovedDh;
    let mut rng = Rng::new(14);
    for seq in SEQUENCES {
        let mut m = hexapod(seq);
        if load {
            m = with_load_correction(&m);
        }
        m.validate().unwrap();
        for (n, q) in joint_vectors(&mut rng, 8).iter().enumerate() {
            let i = n % 6;
            let mut chain_q = *q;
            let pose = pose_of(&m, i, shift, &chain_q);
            let s = m.inverse_with_stats(model, &pose).unwrap();
            // the set-point is the chain's r plus the load correction at θ
            let th = [q[1], q[2], q[3], q[4], q[5]];
            let dr = if shift {
                m.arms[i].load_correction.correction(&th)
            } else {
                0.0
            };
            assert!(
                (s.actuators[i] - (q[0] + dr)).abs() < 1e-12,
                "{seq:?} arm {} r {} vs {}",
                i + 1,
                s.actuators[i],
                q[0] + dr
            );
            for k in 1..6 {
                assert!(
                    (s.joints[i][k] - q[k]).abs() < 1e-12,
                    "{seq:?} arm {} θ{k} {} vs {}",
                    i + 1,
                    s.joints[i][k],
                    q[k]
                );
            }
            for j in 0..6 {
                chain_q = s.joints[j];
                let th: [f64; 5] = core::array::from_fn(|k| chain_q[k + 1]);
                if shift {
                    chain_q[0] -= m.arms[j].load_correction.correction(&th);
                }
                let t = sequence_4x4(&m.arms[j], shift, &chain_q);
                let (pos, rot) = max_diff(&t, &pose_4x4(&pose));
                assert!(
                    pos < 1e-13 && rot < 1e-12,
                    "{seq:?} arm {}: {pos:e} {rot:e}",
                    j + 1
                );
            }
        }
    }
}

#[test]
fn basic_dh_inverse_recovers_the_joints_of_an_independent_chain_product() {
    recovers_joints(Model::BasicDh, false);
}

#[test]
fn improved_dh_inverse_recovers_the_joints_with_pivot_shifts_on_every_hinge() {
    recovers_joints(Model::ImprovedDh, false);
}

#[test]
fn improved_dh_inverse_adds_the_load_correction_of_the_recovered_angles() {
    recovers_joints(Model::ImprovedDh, true);
}

#[test]
fn the_chain_transform_of_any_sequence_is_the_independent_product() {
    let mut rng = Rng::new(5);
    for seq in SEQUENCES {
        let m = hexapod(seq);
        for (n, q) in joint_vectors(&mut rng, 6).iter().enumerate() {
            for shift in [false, true] {
                let (rot, t) = m.arms[n].chain_transform(shift, q).unwrap();
                let e = sequence_4x4(&m.arms[n], shift, q);
                for r in 0..3 {
                    assert!((t[r] - e[r][3]).abs() < 1e-15, "{seq:?}");
                    for c in 0..3 {
                        assert!((rot[r][c] - e[r][c]).abs() < 1e-15, "{seq:?}");
                    }
                }
            }
        }
    }
}

/// forward(inverse(p)) = p at the 64 corners of the hexapod's workspace, and
/// inverse(forward(a)) = a, for both chain models (the improved with a load
/// correction).
#[test]
fn forward_inverts_inverse_at_the_workspace_corners() {
    for seq in SEQUENCES {
        let plain = hexapod(seq);
        let loaded = with_load_correction(&plain);
        for (model, m) in [(Model::BasicDh, plain), (Model::ImprovedDh, loaded)] {
            let mut worst = [0.0f64; 2];
            for c in 0..64u32 {
                let u = core::array::from_fn(|k| if (c >> k) & 1 == 1 { 1.0 } else { -1.0 });
                let p = hexapod_pose(u);
                let a = m.inverse(model, &p).unwrap();
                let f = m.forward_with_stats(model, &a).unwrap();
                assert!(
                    f.iterations <= 8,
                    "{seq:?} {model:?}: {} iterations",
                    f.iterations
                );
                let (pa, fa) = (p.to_array(), f.pose.to_array());
                for k in 0..6 {
                    worst[k / 3] = worst[k / 3].max((pa[k] - fa[k]).abs());
                }
                let back = m.inverse(model, &f.pose).unwrap();
                for i in 0..6 {
                    assert!((back[i] - a[i]).abs() < 1e-12, "{seq:?} {model:?}");
                }
            }
            assert!(
                worst[0] < 1e-12 && worst[1] < 1e-12,
                "{seq:?} {model:?}: {:e} m {:e} rad",
                worst[0],
                worst[1]
            );
        }
    }
}

/// The first-order model: with the actuator inside the strut, the change of
/// the distance between the universal joints' pivots on either side of it
/// (the Gough–Stewart strut length); with it at the base, |p′ − b| − |p − b|.
#[test]
fn first_order_is_the_strut_length_change_in_closed_form() {
    let mut rng = Rng::new(8);
    for seq in SEQUENCES {
        let m = hexapod(seq);
        for _ in 0..20 {
            // the rotation by Rodrigues' formula about a random axis, here
            let w: [f64; 3] = core::array::from_fn(|_| 10e-3 * rng.sym());
            let t: [f64; 3] = core::array::from_fn(|_| 1e-3 * rng.sym());
            let rot = rodrigues(w);
            let pose = Pose::from_rotation(t, &rot).unwrap();
            let r = m.inverse(Model::FirstOrder, &pose).unwrap();
            for (i, arm) in m.arms.iter().enumerate() {
                let z = arm.base_frame[2];
                let at = |s: f64| -> [f64; 3] { core::array::from_fn(|k| arm.base[k] + s * z[k]) };
                let l = arm.lengths;
                // the joints' places along the strut: the universal joints'
                // inner pivots (the hinges next to the actuator)
                let (lower, upper) = match seq.joints {
                    [Joint::Actuator, ..] => (arm.base, arm.attach),
                    // joint 2 and joint 5 in both strut sequences
                    _ => (at(l[0]), at(l[0] + l[1] + l[2] + l[3])),
                };
                let moved: [f64; 3] = core::array::from_fn(|k| {
                    t[k] + (0..3).map(|j| rot[k][j] * upper[j]).sum::<f64>()
                });
                let dist = |a: [f64; 3], b: [f64; 3]| {
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
                };
                let expected = dist(moved, lower) - dist(upper, lower);
                assert!(
                    (r[i] - expected).abs() < 1e-16,
                    "{seq:?} arm {}: {} vs {expected}",
                    i + 1,
                    r[i]
                );
            }
            // and the first-order forward model inverts it
            let f = m.forward(Model::FirstOrder, &r).unwrap();
            let (pa, fa) = (pose.to_array(), f.to_array());
            for k in 0..6 {
                assert!((pa[k] - fa[k]).abs() < 1e-12, "{seq:?}");
            }
        }
    }
}

fn rodrigues(w: [f64; 3]) -> [[f64; 3]; 3] {
    let a = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let u = w.map(|v| v / a);
    let (s, c) = a.sin_cos();
    let k = [[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]];
    core::array::from_fn(|i| {
        core::array::from_fn(|j| {
            let id = if i == j { 1.0 } else { 0.0 };
            id + s * k[i][j] + (1.0 - c) * (u[i] * u[j] - id)
        })
    })
}

/// Five arms of the reference sequence and one other take the general path
/// for all six: it gives the specialised path's set-points for the reference
/// arms (a cross-check of the two implementations, not an independent one).
#[test]
fn the_general_path_agrees_with_the_specialised_one() {
    let fast = with_load_correction(&reference());
    let mut mixed = fast;
    mixed.arms[5].sequence = BASE_YX;
    assert!(fast.is_reference_sequence() && !mixed.is_reference_sequence());
    for p in corners_then_random(80, &mut Rng::new(2)) {
        for model in [Model::BasicDh, Model::ImprovedDh] {
            let a = fast.inverse_with_stats(model, &p).unwrap();
            let b = mixed.inverse_with_stats(model, &p).unwrap();
            for i in 0..5 {
                assert!((a.actuators[i] - b.actuators[i]).abs() < 1e-13, "{model:?}");
                for k in 1..6 {
                    assert!((a.joints[i][k] - b.joints[i][k]).abs() < 1e-12);
                }
            }
        }
    }
}

#[test]
fn an_invalid_sequence_is_refused_by_validate_and_fails_cleanly() {
    let mut m = hexapod(STRUT_XY);
    m.arms[2].sequence.joints[3] = Joint::HingeX;
    assert_eq!(
        m.validate(),
        Err(Error::InvalidParameter {
            arm: 3,
            what: "the sequence needs exactly one torsion link"
        })
    );
    // without a torsion link the arm cannot turn about its axis: singular
    let p = hexapod_pose([0.3, -0.2, 0.1, 0.5, -0.4, 0.6]);
    for model in [Model::BasicDh, Model::ImprovedDh] {
        assert!(matches!(
            m.inverse(model, &p),
            Err(Error::SingularJacobian { arm: Some(3), .. })
        ));
    }
}

/// f32 parameters and arithmetic track f64 for a sequence of the general path.
#[test]
fn f32_tracks_f64_for_a_strut_sequence() {
    let m = with_load_correction(&hexapod(STRUT_YX));
    let m32 = manipulator_f32(&m);
    let mut worst = 0.0f64;
    for c in 0..64u32 {
        let u = core::array::from_fn(|k| if (c >> k) & 1 == 1 { 1.0 } else { -1.0 });
        let p = hexapod_pose(u);
        let p32 = Pose::from_array(p.to_array().map(|v| v as f32));
        for model in [Model::FirstOrder, Model::BasicDh, Model::ImprovedDh] {
            let a = m.inverse(model, &p).unwrap();
            let a32 = m32.inverse(model, &p32).unwrap();
            for i in 0..6 {
                worst = worst.max((a[i] - a32[i] as f64).abs());
            }
            let f32_pose = m32.forward(model, &a32).unwrap();
            for (x, y) in p32.to_array().iter().zip(f32_pose.to_array()) {
                assert!((x - y).abs() < 2e-6, "{model:?}: {x} vs {y}");
            }
        }
    }
    assert!(worst < 5e-8, "{worst:e} m");
}
