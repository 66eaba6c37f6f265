//! Calls one kinematics function N times over 64 workspace poses of the
//! reference design, for instruction counting with callgrind:
//! `count <first|basic|improved|forward>[6][L][P][Y] <N>` (6: degree-6 fits, L: with a
//! load correction, P: the inverse through `Prepared`, Y: every arm with hinge(y)
//! before hinge(x), which takes the general path); the difference of two runs
//! with different N is the cost of the extra calls.

use flexfit_kinematics::{
    ArmParams, ArmSequence, HingeShift, LoadCorrection, MAX_TERMS, Manipulator, Model, Pose,
    Prepared,
};
use std::hint::black_box;

// The fixture is the tests' common one written out: including `tests/common` here
// changes the example's inlining and moves the instruction counts (0.4 %) with the
// library unchanged, which would break the counts' comparability across versions.

/// The reference design of the benchmark (cross-spring-sized pivot shift).
fn reference() -> Manipulator {
    let mut x = [[0.0; MAX_TERMS]; 3];
    x[1][1] = 7.005e-6;
    x[1][2] = -2.028e-7;
    x[1][3] = 3e-5;
    x[2][1] = -3.25e-9;
    x[2][2] = -1.6e-3;
    let mut y = [[0.0; MAX_TERMS]; 3];
    for i in 0..MAX_TERMS {
        y[0][i] = -x[1][i];
        y[2][i] = x[2][i];
    }
    let hinge = |c| HingeShift {
        coefficients: c,
        degree: 3,
        range: [-0.35, 0.35],
        ..HingeShift::IDEAL
    };
    let hinges = [hinge(x), hinge(y), hinge(x), hinge(y)];
    let azimuth: [f64; 6] = [90.0, 30.0, 210.0, 150.0, 330.0, 270.0];
    Manipulator {
        arms: core::array::from_fn(|i| {
            let (s, c) = azimuth[i].to_radians().sin_cos();
            let p = [0.025 * c, 0.025 * s, 0.0];
            let (xa, z) = if i & 1 == 0 {
                ([c, s, 0.0], [0.0, 0.0, 1.0])
            } else {
                ([0.0, 0.0, 1.0], [-s, c, 0.0])
            };
            let y = [
                z[1] * xa[2] - z[2] * xa[1],
                z[2] * xa[0] - z[0] * xa[2],
                z[0] * xa[1] - z[1] * xa[0],
            ];
            ArmParams {
                base: core::array::from_fn(|k| p[k] - 0.074 * z[k]),
                attach: p,
                frame: [xa, y, z],
                base_frame: [xa, y, z],
                lengths: [9.75e-3, 12.5e-3, 14.75e-3, 14.75e-3, 12.5e-3, 9.75e-3],
                hinges,
                load_correction: LoadCorrection::NONE,
                sequence: ArmSequence::REFERENCE,
            }
        }),
    }
}

/// The reference design with the generated crate's degree-6 fits.
fn reference6() -> Manipulator {
    let mut x = [[0.0; MAX_TERMS]; 3];
    x[1][1] = -1.85844187098e-9;
    x[1][3] = -0.00079148800887;
    x[1][5] = 0.000103135624841;
    x[2][2] = 0.00158324402966;
    x[2][4] = -0.000342922629825;
    x[2][6] = 3.85422278442e-5;
    let mut y = [[0.0; MAX_TERMS]; 3];
    for i in 0..MAX_TERMS {
        y[0][i] = -x[1][i];
        y[2][i] = x[2][i];
    }
    let hinge = |c| HingeShift {
        coefficients: c,
        degree: 6,
        range: [-0.35, 0.35],
        ..HingeShift::IDEAL
    };
    let mut m = reference();
    for arm in &mut m.arms {
        arm.hinges = [hinge(x), hinge(y), hinge(x), hinge(y)];
    }
    m
}

fn poses() -> Vec<Pose> {
    let half = [2.5e-3, 2.5e-3, 0.5e-3, 45e-3, 45e-3, 10e-3];
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    (0..64)
        .map(|_| {
            Pose::from_array(core::array::from_fn(|k| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                half[k] * (2.0 * (state >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
            }))
        })
        .collect()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_default();
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(640);
    // a trailing Y gives every arm hinge(y) before hinge(x) (actuator, y, x,
    // torsion link, y, x): the general path on the same layout
    let general = what.ends_with('Y');
    let what = what.trim_end_matches('Y');
    let prepared = what.ends_with('P');
    let what = what.trim_end_matches('P');
    // a trailing L adds a degree-4 load correction of realistic size
    let loaded = what.ends_with('L');
    let what = what.trim_end_matches('L');
    let mut m = if what.ends_with('6') {
        reference6()
    } else {
        reference()
    };
    if loaded {
        let mut s = LoadCorrection {
            degree: 4,
            inverse_scale: 5.0,
            ..LoadCorrection::NONE
        };
        for (k, c) in s.coefficients.iter_mut().enumerate() {
            *c = 3e-7 * (1.7 * k as f64 + 0.3).sin();
        }
        for a in &mut m.arms {
            a.load_correction = s;
        }
    }
    let what = what.trim_end_matches('6');
    if general {
        use flexfit_kinematics::Joint::{Actuator, HingeX, HingeY, Torsion};
        for a in &mut m.arms {
            a.sequence = ArmSequence {
                joints: [Actuator, HingeY, HingeX, Torsion, HingeY, HingeX],
            };
            a.hinges = [a.hinges[1], a.hinges[0], a.hinges[3], a.hinges[2]];
        }
    }
    let poses = poses();
    let p = Prepared::new(&m);
    let setpoints: Vec<_> = poses
        .iter()
        .map(|p| m.inverse(Model::ImprovedDh, p).unwrap())
        .collect();
    let mut acc = 0.0;
    for i in 0..n {
        let k = i % poses.len();
        acc += match what {
            "first" => m.inverse(Model::FirstOrder, black_box(&poses[k])).unwrap()[0],
            "basic" => m.inverse(Model::BasicDh, black_box(&poses[k])).unwrap()[0],
            "improved" if prepared => {
                p.inverse(Model::ImprovedDh, black_box(&poses[k])).unwrap()[0]
            }
            "improved" => m.inverse(Model::ImprovedDh, black_box(&poses[k])).unwrap()[0],
            "forward" => {
                m.forward(Model::ImprovedDh, black_box(&setpoints[k]))
                    .unwrap()
                    .x
            }
            _ => 0.0,
        };
    }
    println!("{acc:e}");
}
